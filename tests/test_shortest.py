"""The compiled CSV writer (hydrofmu/master/c/shortest.c) writes the bytes that the Python
writer, :func:`~hydrofmu.master.results.shortest` (Python's ``repr``, a whole number without
``.0``), writes: every shipped scenario's CSV, and millions of drawn doubles of every kind
(every bit pattern, the values of a simulation, short binary fractions whose decimal tails are
exact and end in ties, powers of two whose rounding interval is lopsided, large integers,
subnormals, infinities, NaNs, signed zeros), with 128-bit products and with the 32-bit halves
that a compiler without them uses."""
from __future__ import annotations

import ctypes
import io

import numpy as np
import pytest

from hydrofmu.fmu.toolchain import compiler
from hydrofmu.master import library as compiled
from hydrofmu.master.cosim import CoSimulation
from hydrofmu.master.results import Result, shortest, write_rows
from hydrofmu.master.run import scenario_fmus
from hydrofmu.master.scenario import SCENARIO_DIR, load_scenario

SCENARIOS = sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def python_text(data: np.ndarray) -> bytes:
    """The reference: each value by :func:`shortest`, as the writer of every release so far."""
    return "".join(",".join(map(shortest, row)) + "\n" for row in data.tolist()).encode()


def compiled_text(library, data: np.ndarray) -> bytes:
    data = np.ascontiguousarray(data, dtype=np.float64)
    buffer = ctypes.create_string_buffer(max(1, data.size) * library.hf_shortest_max())
    written = library.hf_shortest_rows(data.ctypes.data, data.shape[0], data.shape[1], buffer)
    return buffer.raw[:written]


def drawn_doubles(seed: int) -> np.ndarray:
    """Some 1.9 million doubles, of the kinds whose shortest text is hard to get right."""
    rng = np.random.default_rng(seed)
    kinds = [
        rng.integers(0, 2 ** 64, 600_000, dtype=np.uint64).view(np.float64),  # any bit pattern
        rng.normal(0.8, 0.3, 300_000),                        # per-unit signals
        rng.uniform(0, 600, 300_000).round(2),                 # times t0 + n h
        # short decimals
        np.round(rng.uniform(-1e6, 1e6, 200_000)) / 10.0 ** rng.integers(0, 16, 200_000),
        # k / 2^n: exact decimal tails, whose last digit is a 5 (ties to even)
        rng.integers(1, 2 ** 20, 200_000) / 2.0 ** rng.integers(0, 70, 200_000),
        # integers from 2^53 on, where the gap between doubles is 2, 4, ... and whole
        # candidates of fewer digits tie
        (rng.integers(2 ** 53, 2 ** 63, 200_000, dtype=np.uint64) & ~np.uint64(0xff))
        .astype(np.float64) * 2.0 ** rng.integers(0, 40, 200_000),
        # the smallest numbers, subnormals among them
        rng.integers(1, 2 ** 53, 100_000, dtype=np.uint64).view(np.float64),
    ]
    exponents = np.arange(-1074, 1024)
    powers = np.ldexp(1.0, exponents)   # a lopsided interval: half the gap below
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, -np.nan, 5e-324, -5e-324,
                        2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
                        1e16, 9999999999999998.0, 1e-4, 9.999999999999999e-05, 1e-5, 0.1, 0.2,
                        0.3, 1 / 3, 2 / 3, 1e22, 1e23, 9.5e-5, 123456789012345680.0])
    values = np.concatenate(kinds + [powers, np.nextafter(powers, 0),
                                     np.nextafter(powers, np.inf), -powers, special])
    return np.concatenate([values, np.zeros((-len(values)) % 8)]).reshape(-1, 8)


@pytest.mark.parametrize("seed", [1, 2])
def test_drawn_doubles_are_written_as_python_writes_them(seed):
    data = drawn_doubles(seed)
    assert compiled_text(compiled.engine_library(), data) == python_text(data)


def test_without_128_bit_integers_the_digits_are_the_same(tmp_path):
    """The 32-bit halves of a compiler without ``unsigned __int128`` (MSVC)."""
    library_path = tmp_path / "shortest_no_int128.so"
    import subprocess

    subprocess.run([compiler(), "-std=c99", "-O2", "-shared", "-fPIC", "-Wall", "-Wextra",
                    "-Werror", "-DHF_NO_INT128", str(compiled.FOLDER / "shortest.c"), "-o",
                    str(library_path)], check=True)
    library = ctypes.CDLL(str(library_path))
    library.hf_shortest_rows.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t,
                                         ctypes.c_void_p]
    library.hf_shortest_rows.restype = ctypes.c_size_t
    library.hf_shortest_max.restype = ctypes.c_size_t
    nothing = ctypes.create_string_buffer(64)
    assert library.hf_shortest_rows(np.ones(1).ctypes.data, 1, 1, nothing) == 0, \
        "wrote before it had its tables"
    powers, inverses = compiled.shortest_tables(125, 326, 342)
    assert library.hf_shortest_tables((ctypes.c_uint64 * len(powers))(*powers),
                                      ctypes.c_size_t(326),
                                      (ctypes.c_uint64 * len(inverses))(*inverses),
                                      ctypes.c_size_t(342))
    data = drawn_doubles(3)[:150_000]
    assert compiled_text(library, data) == python_text(data)


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_shipped_scenario_csv_is_the_bytes_of_the_python_writer(fmu_dir, tmp_path,
                                                                      name):
    scenario = load_scenario(name)
    with CoSimulation(scenario_fmus(scenario, fmu_dir), scenario.start_values()) as simulation:
        result = simulation.run(scenario.stop_time, scenario.step, scenario.events)
    written = result.to_csv(tmp_path / f"{name}.csv").read_bytes()
    assert written == (",".join(result.names) + "\n").encode() + python_text(result.data)
    assert Result.from_csv(tmp_path / f"{name}.csv").data.tobytes() == result.data.tobytes()


def test_without_the_compiled_library_the_python_writer_writes_the_same(monkeypatch):
    data = drawn_doubles(4)[:20_000]
    fast = io.BytesIO()
    write_rows(fast, data)

    def unavailable():
        raise compiled.EngineUnavailable("no C compiler")

    import hydrofmu.master.results as results

    monkeypatch.setattr(results, "engine_library", unavailable)
    slow = io.BytesIO()
    write_rows(slow, data)
    assert fast.getvalue() == slow.getvalue() == python_text(data)


def test_the_tables_are_the_powers_of_five_to_125_bits():
    """Spot checks of shortest_tables: 5^0, 5^1 and 5^325 cut to 125 bits, every entry of
    125 bits, and the inverse of 5^341."""
    powers, inverses = compiled.shortest_tables(125, 326, 342)
    whole = [powers[2 * i] | powers[2 * i + 1] << 64 for i in range(326)]
    assert whole[0] == 1 << 124 and whole[1] == 5 << 122
    assert whole[325] == 5 ** 325 >> ((5 ** 325).bit_length() - 125)
    assert all(w.bit_length() == 125 for w in whole)
    inverse = inverses[2 * 341] | inverses[2 * 341 + 1] << 64
    assert inverse == (1 << ((5 ** 341).bit_length() - 1 + 125)) // 5 ** 341 + 1
