"""The compile cache (hydrofmu.fmu.compile_cache): a second build compiles nothing and gives
the same FMU, any change of what a binary is made from compiles it again, two processes
building one FMU at once compile it once, and a cache entry that is not whole is never used.

Compilations are counted with a compiler wrapper (``CC``) that logs each call and runs the
system's compiler; every compilation of a binary has ``-shared``, the wrapper's other calls
(``--version``, ``-E -v``, ``-print-prog-name``) are the cache asking what the compiler is."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
import uuid
import zipfile
from pathlib import Path

import pytest
from fmpy.validation import validate_fmu

from hydrofmu.backends.build import build, build_fmu
from hydrofmu.fmu import compile_cache
from hydrofmu.fmu.compile_cache import Compilation, compile_cached, compiled_files
from hydrofmu.fmu.toolchain import BuildError, windows_compiler

ROOT = Path(__file__).resolve().parent.parent
SYSTEM_CC = shutil.which("cc") or shutil.which("gcc")


def wrapper(folder: Path, name: str = "cc", real: str = SYSTEM_CC, wait_for: Path | None = None,
            version: str | None = None) -> Path:
    """A compiler that logs ``<python's pid> <arguments>`` to ``folder/log`` and runs
    ``real``; with ``wait_for``, a compilation waits until that file exists; with
    ``version``, ``--version`` prints that instead."""
    folder.mkdir(parents=True, exist_ok=True)
    script = folder / name
    wait = (f'case " $* " in *" -shared "*) while [ ! -e "{wait_for}" ]; do sleep 0.05; done;; '
            "esac\n" if wait_for else "")
    fake = (f'if [ "$1" = "--version" ]; then echo "{version}"; exit 0; fi\n'
            if version else "")
    script.write_text(f'#!/bin/sh\necho "$PPID $*" >> "{folder / "log"}"\n{fake}{wait}'
                      f'exec "{real}" "$@"\n')
    script.chmod(0o755)
    return script


def compilations(folder: Path, pid: int | None = None) -> list[str]:
    """The wrapper's compilations (of a process ``pid``, or of all)."""
    log = folder / "log"
    lines = log.read_text().splitlines() if log.exists() else []
    return [line for line in lines if " -shared " in f"{line} "
            and (pid is None or line.split()[0] == str(pid))]


@pytest.fixture
def counted(tmp_path, monkeypatch) -> Path:
    """An empty cache and a counting ``CC``; the Windows compiler counted too where there
    is one. Returns the wrapper's folder."""
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "cache"))
    folder = tmp_path / "wrapper"
    monkeypatch.setenv("CC", str(wrapper(folder)))
    mingw = windows_compiler()
    if mingw:
        monkeypatch.setenv("HYDROFMU_MINGW", str(wrapper(folder, "mingw", mingw)))
    return folder


def members(fmu: Path) -> dict[str, tuple[bytes, int]]:
    """Each member's content and file mode; the model description without its
    ``generationDateAndTime``, the one thing two fresh builds differ in."""
    with zipfile.ZipFile(fmu) as archive:
        found = {info.filename: (archive.read(info), info.external_attr >> 16)
                 for info in archive.infolist()}
    xml, mode = found["modelDescription.xml"]
    found["modelDescription.xml"] = (re.sub(rb' generationDateAndTime="[^"]*"', b"", xml), mode)
    return found


def binaries_of(kind: str) -> int:
    """How many binaries one FMU of ``kind`` compiles."""
    return {"native": 2 if windows_compiler() else 1, "python": 2}[kind]


# ------------------------------------------------------------------ a second build
@pytest.mark.parametrize("backend, fmi", [("native", 2), ("native", 3), ("python", 2)])
def test_a_second_build_compiles_nothing_and_gives_the_same_fmu(counted, tmp_path, backend,
                                                                 fmi):
    first = build_fmu("governor_mechanical", tmp_path / "first", backend=backend,
                      fmi_version=fmi)
    assert len(compilations(counted)) == binaries_of(backend)
    second = build_fmu("governor_mechanical", tmp_path / "second", backend=backend,
                       fmi_version=fmi)
    assert len(compilations(counted)) == binaries_of(backend)  # none more
    assert members(second) == members(first)  # every file, byte for byte, and its mode
    assert validate_fmu(str(second)) == []


def test_a_build_compiles_the_binaries_its_fmus_share_once(counted, tmp_path):
    """Every pythonfmu FMU carries the same Python starter: one build of several compiles it
    once (and a shim for each)."""
    keys = ["governor_mechanical", "turbine_inelastic", "rotor_isolated"]
    build(keys, tmp_path / "fmus", backend="python", workers=1)
    compiled = compilations(counted)
    assert sum("python_start.c" in line for line in compiled) == 1
    assert sum("shim.c" in line for line in compiled) == len(keys)


def test_fmus_built_at_once_are_the_fmus_built_one_by_one(tmp_path, monkeypatch):
    """Each with its own cache, so that both compile (the Linux binaries: the Windows ones
    are compiled by the same code)."""
    keys = ["governor_mechanical", "turbine_inelastic", "rotor_isolated"]
    monkeypatch.setenv("HYDROFMU_MINGW", "no-such-mingw")
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "serial-cache"))
    serial = build(keys, tmp_path / "serial", workers=1)
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "parallel-cache"))  # compiled anew
    parallel = build(keys, tmp_path / "parallel", workers=3)
    assert [p.name for p in parallel] == [p.name for p in serial]
    for one, other in zip(serial, parallel):
        assert members(one) == members(other), one.name


# ------------------------------------------------------------------ what makes a binary
def test_changed_parameter_values_compile_again(counted, tmp_path):
    build_fmu("governor_mechanical", tmp_path / "a")
    build_fmu("governor_mechanical", tmp_path / "b", {"Tg": 0.3})  # in the generated headers
    assert len(compilations(counted)) == 2 * binaries_of("native")
    build_fmu("governor_mechanical", tmp_path / "c", {"Tg": 0.3})
    assert len(compilations(counted)) == 2 * binaries_of("native")


def _project(folder: Path) -> dict[str, Path]:
    """A small C library: main.c includes "local.h" (beside it, and a decoy of the same name
    in the -I folder, which the compiler does not take) and <deep.h> (in the -I folder),
    which includes "deeper.h"."""
    (folder / "src").mkdir(parents=True)
    (folder / "include").mkdir()
    files = {"main.c": folder / "src" / "main.c", "local.h": folder / "src" / "local.h",
             "decoy": folder / "include" / "local.h", "deep.h": folder / "include" / "deep.h",
             "deeper.h": folder / "include" / "deeper.h"}
    files["main.c"].write_text('#include "local.h"\n#include <deep.h>\n'
                               "int answer(void) { return LOCAL + DEEP; }\n")
    files["local.h"].write_text("#define LOCAL 1\n")
    files["decoy"].write_text("#define LOCAL 1000\n")
    files["deep.h"].write_text('#include "deeper.h"\n#define DEEP DEEPER\n')
    files["deeper.h"].write_text("#define DEEPER 2\n")
    return files


def _out(folder: Path, run: str) -> Path:
    """The binary of one run, in a folder of its own: the cache keys the file's name (a DLL
    names itself), so every run writes the same name."""
    (folder / run).mkdir(parents=True, exist_ok=True)
    return folder / run / "lib.so"


def _compilation(folder: Path, compiler: str, flags=("-O2",), target="fmi2 linux64"):
    return Compilation(compiler=compiler, flags=("-shared", "-fPIC", *flags),
                       include_dirs=(folder / "include",), sources=(folder / "src" / "main.c",),
                       libraries=(), target=target)


CHANGES = {
    "the source": lambda f: f["main.c"].write_text(f["main.c"].read_text() + "\n"),
    "a header beside it": lambda f: f["local.h"].write_text("#define LOCAL 3\n"),
    "a header it includes": lambda f: f["deep.h"].write_text(
        f["deep.h"].read_text() + "/* changed */\n"),
    "a header included by a header": lambda f: f["deeper.h"].write_text("#define DEEPER 4\n"),
}


@pytest.mark.parametrize("change", CHANGES)
def test_a_changed_file_compiles_again(tmp_path, monkeypatch, change):
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "cache"))
    files = _project(tmp_path / "project")
    cc = str(wrapper(tmp_path / "wrapper"))
    compilation = _compilation(tmp_path / "project", cc)
    assert not compile_cached(compilation, _out(tmp_path, "one"), "test")
    assert compile_cached(compilation, _out(tmp_path, "two"), "test")  # nothing changed: cached
    CHANGES[change](files)
    assert not compile_cached(compilation, _out(tmp_path, "three"), "test")
    assert len(compilations(tmp_path / "wrapper")) == 2


def test_a_header_the_compiler_does_not_take_is_not_part_of_the_key(tmp_path, monkeypatch):
    """The decoy "local.h" in the -I folder comes after the one beside main.c, as for the
    compiler; and the key holds no path, only what the files say."""
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "cache"))
    files = _project(tmp_path / "project")
    compilation = _compilation(tmp_path / "project", SYSTEM_CC)
    assert not compile_cached(compilation, _out(tmp_path, "one"), "test")
    files["decoy"].write_text("#define LOCAL 2000\n")
    assert compile_cached(compilation, _out(tmp_path, "two"), "test")
    shutil.copytree(tmp_path / "project", tmp_path / "copy")  # the same files elsewhere
    assert compile_cached(_compilation(tmp_path / "copy", SYSTEM_CC), _out(tmp_path, "3"), "test")


@pytest.mark.parametrize("change", ["flags", "target", "compiler version", "output name"])
def test_a_changed_command_compiles_again(tmp_path, monkeypatch, change):
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "cache"))
    _project(tmp_path / "project")
    cc = str(wrapper(tmp_path / "wrapper", version="cc 1.0"))
    assert not compile_cached(_compilation(tmp_path / "project", cc), _out(tmp_path, "a"),
                              "test")
    assert compile_cached(_compilation(tmp_path / "project", cc), _out(tmp_path, "b"), "test")
    output = _out(tmp_path, "c")
    if change == "flags":
        compilation = _compilation(tmp_path / "project", cc, flags=("-O1",))
    elif change == "target":
        compilation = _compilation(tmp_path / "project", cc, target="fmi3 x86_64-linux")
    elif change == "compiler version":  # the same compiler file, saying another version
        compilation = _compilation(tmp_path / "project",
                                   str(wrapper(tmp_path / "wrapper", version="cc 1.0.1")))
    else:
        compilation, output = _compilation(tmp_path / "project", cc), tmp_path / "c" / "other.so"
    assert not compile_cached(compilation, output, "test")


@pytest.mark.parametrize("fmi", [2, 3])
def test_every_file_the_compiler_reads_is_in_the_key(tmp_path, fmi):
    """For every native model, FMI version and platform, and the pythonfmu binaries, each
    file the compiler's own dependency list (``-M``) names is among the files the key
    hashes."""
    from hydrofmu.backends.native.build import compilation, generated_headers, native_source
    from hydrofmu.backends.pythonfmu.build import shim_compilation, starter_compilation
    from hydrofmu.registry import REGISTRY, entry

    runs = ([starter_compilation(), shim_compilation(last_real_vr=10, input_vrs=[1, 2])]
            if fmi == 2 else [])
    for key in REGISTRY:
        spec = entry(key)
        headers, _ = generated_headers(spec, spec.model.Parameters(), uuid.uuid4(),
                                       native_source(spec), fmi)
        folder = tmp_path / key
        folder.mkdir()
        for name, text in headers.items():
            (folder / name).write_text(text)
        for windows in ((False, True) if windows_compiler() else (False,)):
            runs.append(compilation(native_source(spec), folder, windows, fmi))
    for run in runs:
        _, system = compile_cache.compiler_identity(run.compiler)
        hashed = {os.path.realpath(path) for _, path, _ in compiled_files(run, system) if path}
        command = [run.compiler, *run.flags, *(f"-I{f}" for f in run.include_dirs), "-M",
                   *map(str, run.sources)]
        rules = subprocess.run(command, capture_output=True, text=True, check=True).stdout
        read = {os.path.realpath(word) for word in rules.replace("\\\n", " ").split()
                if not word.endswith(":")}
        assert read <= hashed, (run.sources, sorted(read - hashed))


def test_a_computed_include_is_compiled_without_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "cache"))
    files = _project(tmp_path / "project")
    files["main.c"].write_text('#define HEADER "local.h"\n#include HEADER\n'
                               "int answer(void) { return LOCAL; }\n")
    cc = str(wrapper(tmp_path / "wrapper"))
    for run in ("one", "two"):
        assert not compile_cached(_compilation(tmp_path / "project", cc), _out(tmp_path, run),
                                  "test")
    assert len(compilations(tmp_path / "wrapper")) == 2
    assert not (tmp_path / "cache" / "compiled").exists()


# ------------------------------------------------------------------ errors and bad entries
def test_no_compiler_is_the_error_it_was(tmp_path, monkeypatch):
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", "no-such-compiler")
    monkeypatch.setenv("PATH", str(tmp_path))  # no cc, no gcc
    with pytest.raises(BuildError, match="no C compiler found"):
        build_fmu("governor_mechanical", tmp_path / "fmus")


def test_a_failed_compilation_is_an_error_every_time_and_is_not_kept(tmp_path, monkeypatch):
    monkeypatch.setenv("HYDROFMU_CACHE", str(tmp_path / "cache"))
    files = _project(tmp_path / "project")
    files["main.c"].write_text("int answer(void) { return MISSING; }\n")
    for _ in range(2):
        with pytest.raises(BuildError, match="test failed"):
            compile_cached(_compilation(tmp_path / "project", SYSTEM_CC), tmp_path / "a.so",
                           "test")
    assert not list((tmp_path / "cache").rglob("*.bin"))


def _only_entry(cache: Path) -> Path:
    entries = list(cache.rglob("*.bin"))
    assert len(entries) == 1, entries
    return entries[0]


DAMAGE = {
    "truncated": lambda data: data[:len(data) // 2],
    "empty": lambda data: b"",
    "a byte changed": lambda data: data[:-100] + bytes([data[-100] ^ 1]) + data[-99:],
    "another format": lambda data: data.replace(b"binary 1\n", b"binary 0\n", 1),
}


@pytest.mark.parametrize("damage", DAMAGE)
def test_an_entry_that_is_not_whole_is_never_used(counted, tmp_path, monkeypatch, damage):
    monkeypatch.setenv("HYDROFMU_MINGW", "no-such-mingw")  # the Linux binary alone
    build_fmu("governor_mechanical", tmp_path / "first")
    entry = _only_entry(tmp_path / "cache")
    entry.write_bytes(DAMAGE[damage](entry.read_bytes()))
    second = build_fmu("governor_mechanical", tmp_path / "second")
    assert len(compilations(counted)) == 2  # compiled again
    assert members(second) == members(tmp_path / "first" / second.name)
    third = build_fmu("governor_mechanical", tmp_path / "third")  # the entry was replaced
    assert len(compilations(counted)) == 2 and members(third) == members(second)


def test_a_cache_that_cannot_be_written_is_no_error(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv("HYDROFMU_CACHE", str(blocker / "cache"))  # a folder inside a file
    folder = tmp_path / "wrapper"
    monkeypatch.setenv("CC", str(wrapper(folder)))
    monkeypatch.setenv("HYDROFMU_MINGW", "no-such-mingw")
    for dest in ("a", "b"):
        assert validate_fmu(str(build_fmu("governor_mechanical", tmp_path / dest))) == []
    assert len(compilations(folder)) == 2


# ------------------------------------------------------------------ processes at once
BUILD = ("import sys; from hydrofmu.backends.build import build_fmu; "
         "print(build_fmu('governor_mechanical', sys.argv[1]))")


def test_two_processes_building_one_fmu_at_once_compile_it_once(tmp_path):
    """The first process's compilation waits until the test releases it; meanwhile the
    second asks what the compiler is (its last question before it takes the key's lock)
    and is given a second in which, without the lock, it would compile too."""
    release = tmp_path / "release"
    folder = tmp_path / "wrapper"
    environment = {**os.environ, "HYDROFMU_CACHE": str(tmp_path / "cache"),
                   "CC": str(wrapper(folder, wait_for=release)),
                   "HYDROFMU_MINGW": "no-such-mingw",
                   "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}

    def start(name):
        return subprocess.Popen([sys.executable, "-c", BUILD, str(tmp_path / name)],
                                env=environment, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)

    def wait_for(condition, what):
        deadline = time.monotonic() + 120
        while not condition():
            assert time.monotonic() < deadline, f"timed out waiting for {what}"
            time.sleep(0.05)

    first = start("first")
    try:
        wait_for(lambda: compilations(folder, first.pid), "the first compilation")
        second = start("second")
        try:
            log = folder / "log"
            wait_for(lambda: any(line.startswith(f"{second.pid} -print-prog-name=ld")
                                 for line in log.read_text().splitlines()),
                     "the second process to ask what the compiler is")
            time.sleep(1.0)
            assert compilations(folder, second.pid) == []
            release.write_text("")
            results = [process.communicate(timeout=120) for process in (first, second)]
        finally:
            second.kill()
    finally:
        release.write_text("")
        first.kill()
    assert first.returncode == 0 and second.returncode == 0, results
    assert len(compilations(folder)) == 1
    fmus = [Path(out.strip()) for out, _ in results]
    assert members(fmus[0]) == members(fmus[1])
    assert all(validate_fmu(str(fmu)) == [] for fmu in fmus)
