"""Build pythonfmu FMUs: the Python model itself inside the FMU (``--backend python``).

Each FMU is a zip written here (not by pythonfmu's builder, which imports the script into the
building process) with

* ``modelDescription.xml`` from the model's variable table (units, ranges, initial, structure),
  as for the native flavour;
* ``binaries/linux64/<identifier>.so``: the status shim (``shim.c``), compiled for this FMU's
  variable layout; ``pythonfmu-export.so``: pythonfmu's binary, which the shim loads; and
  ``hydrofmu-python.so`` (``python_start.c``), which makes the Python the FMU runs in ready;
* ``documentation/index.html``: equations, ports, parameters (unit, value, range, meaning);
* ``resources/``: the generated slave script, pythonfmu's Python runtime, a copy of the part of
  the hydrofmu package an FMU runs (:data:`RUNTIME_FILES`) under a name unique to its content
  (``_hydrofmu_<hash>``), so FMUs from different builds or versions never run each other's
  code in one process, and ``python.txt``: the Python the FMU needs
  (:func:`~hydrofmu.backends.pythonfmu.python_runtime.python_requirements`).

A pythonfmu FMU runs Python code, on Linux x86-64 (the shim is built for it). In a Python host
(fmpy, libcosimpy, mosaik) it runs in the host's interpreter, which must be new enough
(:mod:`~hydrofmu.backends.pythonfmu.python_runtime`) and have numpy and scipy; in any other
host (a C program, a simulation tool) it starts the interpreter it was built with, which must
still be there.

This module imports pythonfmu, an optional dependency (``pip install "hydrofmu[pythonfmu]"``):
nothing else in hydrofmu imports it.
"""
from __future__ import annotations

import hashlib
import sysconfig
import tempfile
import uuid
from pathlib import Path
from typing import Mapping

import pythonfmu

from ... import __version__
from ...fmu.documentation import documentation_html
from ...fmu.model_description import model_description
from ...fmu.packing import DEFAULT_STEP, DEFAULT_STOP, fmu_path, write_fmu
from ...fmu.compile_cache import Compilation, compile_cached
from ...fmu.toolchain import BuildError, compiler, fmi_headers
from ...fmu.variables import STATUS_VR, variable_table
from ...registry import entry
from .python_runtime import python_requirements, python_version, running_text

PACKAGE_DIR = Path(__file__).resolve().parents[2]
"""The hydrofmu package, whose runtime part every pythonfmu FMU carries."""
BACKEND_DIR = Path(__file__).resolve().parent
PYTHONFMU_DIR = Path(pythonfmu.__file__).resolve().parent
PYTHONFMU_BINARY = PYTHONFMU_DIR / "resources" / "binaries" / "linux64" / "libpythonfmu-export.so"

RUNTIME_FILES = ("__init__.py", "params.py", "units.py", "plant.py", "tuning.py", "data/*.toml",
                 "models/*.py", "models/*/*.py", "fmu/__init__.py", "fmu/variables.py",
                 "backends/__init__.py", "backends/pythonfmu/__init__.py",
                 "backends/pythonfmu/adapter.py")
"""The part of the package an FMU runs: models and the adapter (no master, no build code)."""


def package_files() -> list[Path]:
    """The files of the hydrofmu package that every pythonfmu FMU carries."""
    return sorted({p for pattern in RUNTIME_FILES for p in PACKAGE_DIR.glob(pattern)})


def runtime_modules() -> list[str]:
    """Dotted names (relative to the package) of the Python modules an FMU carries."""
    names = []
    for path in package_files():
        if path.suffix == ".py":
            parts = path.relative_to(PACKAGE_DIR).with_suffix("").parts
            names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return [n for n in names if n]


def package_hash() -> str:
    """A short hash of the package's content and version: the embedded package's name."""
    digest = hashlib.sha256(__version__.encode())
    for path in package_files():
        digest.update(str(path.relative_to(PACKAGE_DIR)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def shim_compilation(*, last_real_vr: int, input_vrs: list[int],
                     integer_output_vr: int = -1) -> Compilation:
    """The compiler's run that makes the status shim for one FMU's variable layout."""
    first, last = (min(input_vrs), max(input_vrs)) if input_vrs else (1, 0)
    if input_vrs and input_vrs != list(range(first, last + 1)):
        raise BuildError(f"input value references {input_vrs} are not contiguous")
    return Compilation(
        compiler=compiler(), flags=("-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Werror",
                                    f"-DHYDROFMU_STATUS_VR={STATUS_VR}",
                                    f"-DHYDROFMU_LAST_REAL_VR={last_real_vr}",
                                    f"-DHYDROFMU_FIRST_INPUT_VR={first}",
                                    f"-DHYDROFMU_LAST_INPUT_VR={last}",
                                    f"-DHYDROFMU_INTEGER_OUTPUT_VR={integer_output_vr}"),
        include_dirs=(fmi_headers(), BACKEND_DIR), sources=(BACKEND_DIR / "shim.c",),
        libraries=("-ldl", "-lm", "-pthread"), target="pythonfmu shim linux64")


def compile_shim(output: Path, *, last_real_vr: int, input_vrs: list[int],
                 integer_output_vr: int = -1) -> None:
    """Compile the status shim for one FMU's variable layout (from the compile cache where it
    holds it)."""
    compile_cached(shim_compilation(last_real_vr=last_real_vr, input_vrs=input_vrs,
                                    integer_output_vr=integer_output_vr),
                   output, "compiling the FMU binary")


def starter_compilation() -> Compilation:
    """The compiler's run that makes ``python_start.c`` against this interpreter's headers
    (for the layout of its start configuration; the library links no Python)."""
    include = Path(sysconfig.get_paths()["include"])
    if not (include / "Python.h").exists():
        raise BuildError(f"Python.h not found in {include}: a pythonfmu FMU's binary is "
                         f"compiled against the headers of the Python it runs (install "
                         f"this Python's development files, e.g. python{python_version()}-dev)")
    return Compilation(
        compiler=compiler(), flags=("-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                                    "-Werror", "-fvisibility=hidden"),
        include_dirs=(include,), sources=(BACKEND_DIR / "python_start.c",),
        libraries=("-ldl", "-pthread"), target="pythonfmu python starter linux64")


def compile_python_starter(output: Path) -> None:
    """Compile ``python_start.c`` (:func:`starter_compilation`), from the compile cache where
    it holds it."""
    compile_cached(starter_compilation(), output, "compiling the FMU binary")


def slave_script(*, identifier: str, package: str, model_module: str, model_class: str,
                 parameter_values: Mapping[str, float]) -> str:
    """The generated pythonfmu script of one FMU.

    It imports every module of the embedded package up front: FMUs of one build share the
    package (same content, same name), and a host may delete the folder of the FMU that first
    imported it (fmpy does, after a simulation), so nothing may be left to import lazily.
    """
    values = ",\n".join(f"        {name!r}: {value!r}" for name, value in parameter_values.items())
    eager = "".join(f"import {package}.{name}  # noqa: F401\n" for name in runtime_modules())
    return (f'"""{identifier}: generated by hydrofmu {__version__}; do not edit."""\n'
            "import ctypes\n\n"
            "# pythonfmu's binary executes this file at every fmi2Instantiate and then releases a\n"
            "# reference to this module's namespace that it never took (findClass in\n"
            "# PySlaveInstance.cpp); without this compensating reference the namespace is freed\n"
            "# and the next instantiation crashes the process.\n"
            "ctypes.pythonapi.Py_IncRef(ctypes.py_object(globals()))\n"
            f"{eager}"
            f"from {package}.backends.pythonfmu.adapter import ModelSlave\n"
            f"from {package}.{model_module} import {model_class}\n\n\n"
            f"class {identifier}(ModelSlave):\n"
            f"    model_class = {model_class}\n"
            f"    parameter_values = {{\n{values},\n    }}\n")


def build_python_fmu(key: str, dest: str | Path = "fmus",
                     parameter_values: Mapping[str, float] | None = None) -> Path:
    """Build the pythonfmu FMU of registry model ``key`` into ``dest``; returns its path.

    ``parameter_values`` override the defaults (the Appendix plant) as start values; they are
    validated first, with the model's own errors.
    """
    spec = entry(key)
    model = spec.model
    params = model.Parameters(**dict(parameter_values or {}))
    table = variable_table(model, params)
    digest = package_hash()
    package = f"_hydrofmu_{digest}"
    script = slave_script(identifier=spec.identifier, package=package,
                          model_module=model.__module__.split(".", 1)[1],
                          model_class=model.__name__, parameter_values=params.as_dict())
    script_hash = hashlib.sha256(script.encode()).hexdigest()[:8]
    module = f"{spec.identifier}_{digest}_{script_hash}"
    guid = uuid.uuid5(uuid.NAMESPACE_URL, f"hydrofmu:{module}")
    running = f"{running_text()} (a pythonfmu FMU)."
    xml = model_description(
        identifier=spec.identifier, guid=guid, table=table, version=__version__,
        description=f"{spec.summary}; paper: {model.figure}. A pythonfmu FMU: it "
                    f"{running_text()}.",
        generation_tool=f"hydrofmu {__version__} (pythonfmu {pythonfmu.__version__})",
        step_size=DEFAULT_STEP, stop_time=DEFAULT_STOP)
    target = fmu_path(key, dest)
    with tempfile.TemporaryDirectory(prefix="hydrofmu_build_") as temp:
        shim = Path(temp) / f"{spec.identifier}.so"
        starter = Path(temp) / "hydrofmu-python.so"
        compile_python_starter(starter)
        reals = [v.vr for v in table if v.kind != "status"]
        integer_outputs = [v.vr for v in table if v.integer and v.kind == "output"]
        if len(integer_outputs) > 1:
            raise BuildError(f"{key}: the status shim handles one Integer output, not "
                             f"{len(integer_outputs)}")
        compile_shim(shim, last_real_vr=max(reals),
                     input_vrs=[v.vr for v in table if v.kind == "input"],
                     integer_output_vr=integer_outputs[0] if integer_outputs else -1)
        write_fmu(target, [
            ("modelDescription.xml", xml),
            ("documentation/index.html", documentation_html(spec, params, running=running)),
            (f"binaries/linux64/{spec.identifier}.so", shim),
            ("binaries/linux64/pythonfmu-export.so", PYTHONFMU_BINARY),
            ("binaries/linux64/hydrofmu-python.so", starter),
            ("resources/slavemodule.txt", module),
            ("resources/python.txt", python_requirements()),
            (f"resources/{module}.py", script),
            *((f"resources/pythonfmu/{path.name}", path)
              for path in sorted(PYTHONFMU_DIR.glob("*.py"))),
            *((f"resources/{package}/{path.relative_to(PACKAGE_DIR)}", path)
              for path in package_files()),
        ])
    return target
