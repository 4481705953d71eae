"""The two engines of the co-simulation master give the same results, to the last bit: every
shipped scenario and every scenario of the paper's figures, an input signal, a failing FMU (its
message and the rows before it). The native engine is chosen when every FMU is native, and the
fmpy engine otherwise, with the reason."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hydrofmu.master.cosim import CoSimulation, SimulationError
from hydrofmu.master.figures import FIGURES, figure_scenarios
from hydrofmu.master.run import scenario_fmus
from hydrofmu.master.scenario import SCENARIO_DIR, load_scenario

SCENARIOS = sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))
_SHIPPED = [load_scenario(name) for name in SCENARIOS]
FIGURE_SCENARIOS = sorted((figure, label) for figure in FIGURES
                          for label, scenario in figure_scenarios(figure).items()
                          if scenario not in _SHIPPED)
"""the figures' scenarios that are not shipped ones as they are (Fig. 22's short-term model,
started at the power of the plant with a surge tank)"""


def run(fmus, start_values, engine, *args, **kwargs):
    with CoSimulation(fmus, start_values, engine=engine) as simulation:
        assert simulation.engine == engine, simulation.engine_reason
        return simulation.run(*args, **kwargs)


def both_engines(scenario, fmu_dir):
    fmus = scenario_fmus(scenario, fmu_dir)
    return [run(fmus, scenario.start_values(), engine, scenario.stop_time, scenario.step,
                scenario.events) for engine in ("fmpy", "native")]


def identical(a, b) -> bool:
    return a.names == b.names and a.data.shape == b.data.shape and \
        a.data.tobytes() == b.data.tobytes()


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_shipped_scenario_is_the_same_to_the_bit_on_both_engines(fmu_dir, name):
    fmpy, native = both_engines(load_scenario(name), fmu_dir)
    assert identical(fmpy, native)
    assert np.ptp(fmpy.data[:, 1:], axis=0).max() > 0  # something moved: not two flat runs


@pytest.mark.parametrize("figure,label", FIGURE_SCENARIOS)
def test_every_figure_is_the_same_to_the_bit_on_both_engines(fmu_dir, figure, label):
    fmpy, native = both_engines(figure_scenarios(figure)[label], fmu_dir)
    assert identical(fmpy, native)


def test_an_input_signal_is_the_same_on_both_engines(fmu_paths):
    """A sinusoidal injection (as the Bode measurements make) set at every step."""
    fmus = {"governor": fmu_paths["governor_mechanical"]}
    signal = {"governor.speed": lambda t: 1.0 + 1e-3 * np.sin(2.0 * t)}
    fmpy, native = (run(fmus, {}, engine, 10.0, 0.01, signals=signal)
                    for engine in ("fmpy", "native"))
    assert identical(fmpy, native)
    assert np.ptp(fmpy["governor.gate"]) > 1e-5


def test_a_signal_is_evaluated_before_the_run_on_both_engines(fmu_paths):
    """A signal that reads the plant (which a signal cannot do: its function is called at every
    communication point before the run) gives the same run on both engines, not a feedback
    loop on one of them and a constant on the other."""
    fmus = {"governor": fmu_paths["governor_mechanical"]}
    results = []
    for engine in ("fmpy", "native"):
        with CoSimulation(fmus, engine=engine) as simulation:
            def reading(t, simulation=simulation):
                return 1.0 + 0.05 * simulation.output("governor.gate") * (t > 1.0)
            results.append(simulation.run(10.0, 0.01, signals={"governor.speed": reading}))
    assert identical(*results)


def test_a_late_start_time_is_the_same_to_the_bit_on_both_engines(fmu_paths):
    """Communication points t0 + n h that do not round as n h does (t0 = 3.7 s, h = 10 ms),
    and an event at a time between them."""
    from hydrofmu.master.scenario import Event

    fmus = {"governor": fmu_paths["governor_mechanical"], "turbine":
            fmu_paths["turbine_inelastic"], "rotor": fmu_paths["rotor_isolated"]}
    events = [Event(time=4.123, component="rotor", input="load_change", value=0.1)]
    fmpy, native = (run(fmus, {}, engine, 13.7, 0.01, events, start_time=3.7)
                    for engine in ("fmpy", "native"))
    assert identical(fmpy, native) and fmpy.time[0] == 3.7 and len(fmpy.time) == 1001
    assert np.ptp(fmpy["rotor.speed"]) > 1e-3


def test_a_failing_fmu_is_reported_alike_with_the_same_partial_rows(fmu_paths):
    """The rotor stalls (its mechanical power set to 0 at full load): both engines stop at
    the same step with the same message (the FMU's own words) and keep the same rows."""
    fmus = {"rotor": fmu_paths["rotor_isolated"]}
    failures = []
    for engine in ("fmpy", "native"):
        with pytest.raises(SimulationError) as failure:
            run(fmus, {}, engine, 20.0, 0.01, signals={"rotor.mech_power": lambda t: 0.0})
        failures.append(failure.value)
    fmpy, native = failures
    assert "fell below 0.05 pu" in str(native) and str(fmpy) == str(native)
    assert len(native.partial.time) > 100 and identical(fmpy.partial, native.partial)


def test_an_event_refused_by_the_fmu_is_reported_alike(fmu_paths):
    """An event that sets an input to a value the FMU refuses (a NaN speed) fails the
    fmi2SetReal of that event, named alike by both engines."""
    from hydrofmu.master.scenario import Event

    fmus = {"governor": fmu_paths["governor_mechanical"]}
    events = [Event(time=0.5, component="governor", input="speed", value=float("nan"))]
    messages = []
    for engine in ("fmpy", "native"):
        with pytest.raises(SimulationError) as failure:
            run(fmus, {}, engine, 1.0, 0.01, events)
        messages.append(str(failure.value))
        assert len(failure.value.partial.time) == 51  # t = 0 .. 0.5 s, before the event
    assert messages[0] == messages[1] and "setting speed = nan failed at t = 0.5 s" in messages[0]


def test_the_engine_is_chosen_and_the_choice_explained(fmu_paths, python_fmu_paths):
    with CoSimulation({"g": fmu_paths["governor_mechanical"]}) as simulation:
        assert (simulation.engine, simulation.engine_reason) == \
            ("native", "every FMU is a native hydrofmu FMU")
    mixed = {"g": fmu_paths["governor_mechanical"], "r": python_fmu_paths["rotor_isolated"]}
    with CoSimulation(mixed) as simulation:
        assert simulation.engine == "fmpy"
        assert simulation.engine_reason.startswith("r: not a native hydrofmu FMU")
    with pytest.raises(SimulationError, match="the native engine cannot run this system: r: "
                                              "not a native hydrofmu FMU"):
        CoSimulation(mixed, engine="native")
    with pytest.raises(SimulationError, match="engine = 'c': expected one of auto, native, fmpy"):
        CoSimulation(mixed, engine="c")


def test_without_a_compiler_the_fmpy_engine_runs_and_says_why(fmu_paths, tmp_path,
                                                              monkeypatch):
    from hydrofmu.master import library

    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", "no-such-compiler")
    monkeypatch.setenv("PATH", str(tmp_path))  # no cc, no gcc
    monkeypatch.setattr(library, "installed_library", lambda: None)  # nor at install
    library.engine_library.cache_clear()
    try:
        with CoSimulation({"g": fmu_paths["governor_mechanical"]}) as simulation:
            assert simulation.engine == "fmpy"
            assert "no C compiler" in simulation.engine_reason
    finally:
        library.engine_library.cache_clear()
    assert not any(Path(tmp_path).glob("cache/*.so"))


def test_the_install_compiled_the_engine():
    """``pip install`` compiles the master's C (setup.py) from these sources, and the master
    loads that library, not one compiled on first use."""
    from hydrofmu.master import library

    installed = library.installed_library()
    assert installed is not None, "the install did not compile the native engine"
    assert library._load(installed) is not None, \
        f"{installed} was compiled from other sources: reinstall (pip install -e .)"
    library.engine_library.cache_clear()
    assert Path(library.engine_library()._name) == installed


def test_a_library_of_another_engine_source_is_not_loaded(tmp_path, monkeypatch):
    """An installed library compiled from other sources (an editable install whose C has
    changed) is passed over: the library is compiled from these sources into the cache."""
    import importlib.machinery
    import subprocess

    from hydrofmu.fmu.toolchain import fmi_headers
    from hydrofmu.master import library

    stale = tmp_path / f"_engine{importlib.machinery.EXTENSION_SUFFIXES[0]}"
    subprocess.run(["cc", "-std=c99", "-shared", "-fPIC", f"-I{fmi_headers()}",
                    '-DHF_ENGINE_SOURCE="0123456789abcdef"', *map(str, library.SOURCES), "-o",
                    str(stale)], check=True)
    monkeypatch.setattr(library, "installed_library", lambda: stale)
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "cache"))
    assert library._load(stale) is None
    library.engine_library.cache_clear()
    try:
        loaded = Path(library.engine_library()._name)
    finally:
        library.engine_library.cache_clear()
    assert loaded == tmp_path / "cache" / f"hydrofmu_engine_{library.source_hash()}.so"


def test_the_commands_report_and_take_the_engine(fmu_dir, tmp_path, capsys, monkeypatch):
    """``simulate`` says which engine ran; ``--engine fmpy`` runs the other one, and the two
    CSVs are the same file."""
    from hydrofmu.cli import main
    from hydrofmu.master.engine_names import ENGINE_VARIABLE

    monkeypatch.delenv(ENGINE_VARIABLE, raising=False)
    written = []
    for engine in ("auto", "fmpy"):
        out = tmp_path / engine
        assert main(["simulate", "load_increase", "--fmu-dir", str(fmu_dir), "--out", str(out),
                     "--no-plot", "--engine", engine]) == 0
        written.append((out / "load_increase.csv").read_bytes())
        monkeypatch.delenv(ENGINE_VARIABLE, raising=False)  # main() set it for its workers
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].endswith("(native engine)") and lines[1].endswith("(fmpy engine)"), lines
    assert written[0] == written[1]


def test_a_wrong_engine_in_the_environment_is_named(fmu_paths, monkeypatch):
    monkeypatch.setenv("HYDROFMU_ENGINE", "fast")
    with pytest.raises(SimulationError, match="HYDROFMU_ENGINE = 'fast': expected one of auto, "
                                              "native, fmpy"):
        CoSimulation({"g": fmu_paths["governor_mechanical"]})


def test_a_sweep_task_runs_a_batch_of_cases():
    """About eight batches per worker, consecutive, every case once."""
    from hydrofmu.sweep.runner import batches

    cases = list(range(200))
    for workers in (1, 2, 7):
        parts = batches(cases, workers)
        assert [c for part in parts for c in part] == cases
        assert len(parts) <= 8 * workers and len(parts) >= min(200, 8 * workers) - workers
    assert batches(cases[:3], 2) == [[0], [1], [2]]


def test_ctrl_c_during_a_native_run_keeps_the_rows_computed(fmu_paths, monkeypatch):
    """A Ctrl-C (here SIGINT from a timer, 0.2 s after the C loop starts) lands while the loop
    runs: Python takes it when the loop hands back (every CHUNK steps), and the rows computed
    are kept whole."""
    import signal

    from hydrofmu.master.engine import NativeLoop

    stepping = NativeLoop.run

    def interrupted_soon(self, *args):
        signal.setitimer(signal.ITIMER_REAL, 0.2)
        return stepping(self, *args)

    monkeypatch.setattr(NativeLoop, "run", interrupted_soon)
    fmus = {"governor": fmu_paths["governor_mechanical"], "turbine":
            fmu_paths["turbine_inelastic"], "rotor": fmu_paths["rotor_isolated"]}
    previous = signal.signal(signal.SIGALRM, lambda *_: signal.raise_signal(signal.SIGINT))
    try:
        with pytest.raises(KeyboardInterrupt) as caught:
            run(fmus, {}, "native", 2e4, 0.01)  # 2e6 steps: some 2 s
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    kept = caught.value.partial
    assert 4096 <= len(kept.time) < 2_000_001 and not np.isnan(kept.data).any()
    assert np.array_equal(kept.time, np.arange(len(kept.time)) * 0.01)


class _InterruptingLog(list):
    """An FMU's log whose first message comes with a Ctrl-C, as a Ctrl-C that lands while the
    FMU logs (the callback is the only Python a native loop runs)."""

    def append(self, text):
        import signal

        if not self:
            signal.raise_signal(signal.SIGINT)
        super().append(text)


@pytest.mark.parametrize("engine", ["fmpy", "native"])
def test_a_ctrl_c_that_lands_in_an_fmus_log_callback_is_not_lost(fmu_paths, engine):
    """The governor logs when its demand passes GMAX (a speed of 0.9 pu from t = 1 s); a Ctrl-C
    then, inside the log callback, used to be printed by ctypes and dropped, and the run went
    on. It stops the run at the next step (fmpy) or chunk (native), the rows kept."""
    from hydrofmu.master.scenario import Event

    events = [Event(time=1.0, component="governor", input="speed", value=0.9)]
    from hydrofmu.master import cosim

    with CoSimulation({"governor": fmu_paths["governor_mechanical"]}, engine=engine) as sim:
        sim.messages = cosim._LOG_SINKS[sim._log_key] = _InterruptingLog()
        with pytest.raises(KeyboardInterrupt) as caught:
            sim.run(200.0, 0.01, events)
    kept = caught.value.partial
    assert 100 < len(kept.time) < 20_001 and not np.isnan(kept.data).any()
    assert sim.messages and "GMIN or GMAX" in sim.messages[0]


def test_a_ctrl_c_in_an_fmus_log_outside_the_stepping_loop_is_not_lost(fmu_paths,
                                                                       monkeypatch):
    """Initialisation, outside the loops' Interrupts: the governor refuses Tg = -1 s and logs
    why, and a Ctrl-C comes inside that log callback. ctypes used to print it ("Exception
    ignored", a traceback) and drop it, and the run failed as the FMU's error; the Ctrl-C is
    the user's, and is what the run ends with."""
    import sys

    from hydrofmu.master import cosim

    ignored = []
    monkeypatch.setattr(sys, "unraisablehook", ignored.append)  # where ctypes reports it
    with CoSimulation({"governor": fmu_paths["governor_mechanical"]},
                      {"governor": {"Tg": -1.0}}) as sim:
        sim.messages = cosim._LOG_SINKS[sim._log_key] = _InterruptingLog()
        with pytest.raises(KeyboardInterrupt):
            sim.run(1.0, 0.01)
    assert ignored == []


@pytest.mark.parametrize("engine", ["fmpy", "native"])
def test_a_ctrl_c_and_then_a_failure_end_the_run_as_a_ctrl_c(fmu_paths, engine):
    """A Ctrl-C (in the governor's log, as its demand passes GMAX soon after 1 s) and then a
    failure (a NaN speed at 10 s) before the loop looks for it, as the native engine looks
    every 4096 steps: the user stopped the run, which a sweep must not count as a failed case
    and go on. The fmpy engine stops at the Ctrl-C's step, the native at the failure's."""
    from hydrofmu.master import cosim
    from hydrofmu.master.scenario import Event

    events = [Event(time=1.0, component="governor", input="speed", value=0.9),
              Event(time=10.0, component="governor", input="speed", value=float("nan"))]
    with CoSimulation({"governor": fmu_paths["governor_mechanical"]}, engine=engine) as sim:
        sim.messages = cosim._LOG_SINKS[sim._log_key] = _InterruptingLog()
        with pytest.raises(KeyboardInterrupt) as caught:
            sim.run(15.0, 0.01, events)
    rows = len(caught.value.partial.time)
    assert 100 < rows < 1001 if engine == "fmpy" else rows == 1001


def test_a_ctrl_c_while_the_engine_is_chosen_frees_the_loaded_fmus(fmu_paths, tmp_path,
                                                                     monkeypatch):
    """Choosing the native engine may compile it (a second or so): a Ctrl-C then leaves no
    instance loaded and no extracted FMU behind."""
    from hydrofmu.master import cosim

    def compiling(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cosim, "engine_library", compiling)
    with pytest.raises(KeyboardInterrupt):
        CoSimulation({"governor": fmu_paths["governor_mechanical"]}, unzip_root=tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_the_ctrl_c_block_leaves_a_handler_it_could_not_put_back(monkeypatch):
    """Where the SIGINT handler was installed from C (a program embedding Python), Python sees
    None and could not restore it: Interrupts leaves it alone rather than replace it for good
    (every later Ctrl-C recorded in a block long gone)."""
    import signal

    from hydrofmu.master.results import Interrupts

    installed = []
    monkeypatch.setattr(signal, "getsignal", lambda number: None)
    monkeypatch.setattr(signal, "signal", lambda *args: installed.append(args))
    with Interrupts():
        pass
    assert installed == []
