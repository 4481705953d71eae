"""Build FMUs from the registry: ``hydrofmu build [MODEL ...] [--backend native|python]``.

Two flavours share the variable table, the model description and the documentation:


* ``native`` (:mod:`hydrofmu.native.build`): the model's C mirror compiled into the FMU, which
  any FMI host loads with nothing else installed; co-simulation and model exchange;
* ``python``: a pythonfmu FMU that runs the Python model itself (a team may change the model
  code in Python), described below.

``auto``, the default, builds the native FMU of every model that has a C implementation and
the pythonfmu FMU of the others.

Each pythonfmu FMU is a zip written here (not by pythonfmu's builder, which imports the script
into the building process) with

* ``modelDescription.xml`` from the model's variable table (units, ranges, initial, structure);
* ``binaries/linux64/<identifier>.so``: the status shim (``shim.c``), compiled for this FMU's
  variable layout; ``pythonfmu-export.so``: pythonfmu's binary, which the shim loads; and
  ``hydrofmu-python.so`` (``python_start.c``), which makes the Python the FMU runs in ready;
* ``documentation/index.html``: equations, ports, parameters (unit, value, range, meaning);
* ``resources/``: the generated slave script, pythonfmu's Python runtime, a copy of the
  hydrofmu package under a name unique to its content (``_hydrofmu_<hash>``), so FMUs from
  different builds or versions never run each other's code in one process, and
  ``python.txt``: the Python the FMU needs
  (:func:`~hydrofmu.fmi.python_runtime.python_requirements`).

A pythonfmu FMU runs Python code, on Linux x86-64 (the shim is built for it). In a Python host
(fmpy, libcosimpy, mosaik) it runs in the host's interpreter, which must be new enough
(:mod:`~hydrofmu.fmi.python_runtime`) and have numpy and scipy; in any other host (a C program,
a simulation tool) it starts the interpreter it was built with, which must still be there.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sysconfig
import tempfile
import uuid
import zipfile
from pathlib import Path
from typing import Iterable, Mapping

import pythonfmu

from .. import __version__
from ..registry import REGISTRY, entry
from .documentation import documentation_html
from .model_description import model_description
from .python_runtime import python_requirements, python_version, running_text
from .variables import STATUS_VR, variable_table

PACKAGE_DIR = Path(__file__).resolve().parent.parent
FMI_DIR = Path(__file__).resolve().parent
PYTHONFMU_DIR = Path(pythonfmu.__file__).resolve().parent
PYTHONFMU_BINARY = PYTHONFMU_DIR / "resources" / "binaries" / "linux64" / "libpythonfmu-export.so"
DEFAULT_STEP = 0.01
DEFAULT_STOP = 60.0


class BuildError(RuntimeError):
    """An FMU could not be built (the message says which and why)."""


RUNTIME_FILES = ("__init__.py", "params.py", "units.py", "plant.py", "tuning.py", "data/*.toml",
                 "models/*.py", "fmi/__init__.py", "fmi/adapter.py", "fmi/variables.py")
"""The part of the package an FMU runs: models and the adapter (no harness, no build code)."""


def _package_files() -> list[Path]:
    """The files of the hydrofmu package that every FMU carries."""
    return sorted({p for pattern in RUNTIME_FILES for p in PACKAGE_DIR.glob(pattern)})


def _runtime_modules() -> list[str]:
    """Dotted names (relative to the package) of the Python modules an FMU carries."""
    names = []
    for path in _package_files():
        if path.suffix == ".py":
            parts = path.relative_to(PACKAGE_DIR).with_suffix("").parts
            names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return [n for n in names if n]


def package_hash() -> str:
    """A short hash of the package's content and version: the embedded package's name."""
    digest = hashlib.sha256(__version__.encode())
    for path in _package_files():
        digest.update(str(path.relative_to(PACKAGE_DIR)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def fmi_headers() -> Path:
    """The folder of the FMI 2.0.1 and 3.0 standard headers (the Modelica Association's,
    2-clause BSD licence, as fmpy ships them), which every C file of hydrofmu compiles with:
    the native FMUs, the pythonfmu shim, the master's native engine (at install too)."""
    return FMI_DIR / "include"


def compiler() -> str:
    """The C compiler to use: ``CC``, else ``cc``, else ``gcc``."""
    found = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if found is None:
        raise BuildError("no C compiler found (set CC, or install gcc): an FMU's binary is "
                         "compiled at build time")
    return found


def _compile(command: list[str]) -> None:
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"compiling the FMU binary failed:\n{' '.join(command)}\n"
                         f"{result.stderr}")


def compile_shim(output: Path, *, last_real_vr: int, input_vrs: list[int],
                 integer_output_vr: int = -1) -> None:
    """Compile the status shim for one FMU's variable layout."""
    first, last = (min(input_vrs), max(input_vrs)) if input_vrs else (1, 0)
    if input_vrs and input_vrs != list(range(first, last + 1)):
        raise BuildError(f"input value references {input_vrs} are not contiguous")
    _compile([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Werror",
               f"-I{fmi_headers()}", f"-I{FMI_DIR}", f"-DHYDROFMU_STATUS_VR={STATUS_VR}",
               f"-DHYDROFMU_LAST_REAL_VR={last_real_vr}", f"-DHYDROFMU_FIRST_INPUT_VR={first}",
               f"-DHYDROFMU_LAST_INPUT_VR={last}",
               f"-DHYDROFMU_INTEGER_OUTPUT_VR={integer_output_vr}", str(FMI_DIR / "shim.c"),
               "-o", str(output), "-ldl", "-lm", "-pthread"])


def compile_python_starter(output: Path) -> None:
    """Compile ``python_start.c`` against this interpreter's headers (for the layout of its
    start configuration; the library links no Python)."""
    include = Path(sysconfig.get_paths()["include"])
    if not (include / "Python.h").exists():
        raise BuildError(f"Python.h not found in {include}: a pythonfmu FMU's binary is "
                         f"compiled against the headers of the Python it runs (install "
                         f"this Python's development files, e.g. python{python_version()}-dev)")
    _compile([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra", "-Werror",
              "-fvisibility=hidden", f"-I{include}", str(FMI_DIR / "python_start.c"),
              "-o", str(output), "-ldl", "-pthread"])


def slave_script(*, identifier: str, package: str, model_module: str, model_class: str,
                 parameter_values: Mapping[str, float]) -> str:
    """The generated pythonfmu script of one FMU.

    It imports every module of the embedded package up front: FMUs of one build share the
    package (same content, same name), and a host may delete the folder of the FMU that first
    imported it (fmpy does, after a simulation), so nothing may be left to import lazily.
    """
    values = ",\n".join(f"        {name!r}: {value!r}" for name, value in parameter_values.items())
    eager = "".join(f"import {package}.{name}  # noqa: F401\n" for name in _runtime_modules())
    return (f'"""{identifier}: generated by hydrofmu {__version__}; do not edit."""\n'
            "import ctypes\n\n"
            "# pythonfmu's binary executes this file at every fmi2Instantiate and then releases a\n"
            "# reference to this module's namespace that it never took (findClass in\n"
            "# PySlaveInstance.cpp); without this compensating reference the namespace is freed\n"
            "# and the next instantiation crashes the process.\n"
            "ctypes.pythonapi.Py_IncRef(ctypes.py_object(globals()))\n"
            f"{eager}"
            f"from {package}.fmi.adapter import ModelSlave\n"
            f"from {package}.{model_module} import {model_class}\n\n\n"
            f"class {identifier}(ModelSlave):\n"
            f"    model_class = {model_class}\n"
            f"    parameter_values = {{\n{values},\n    }}\n")


BACKENDS = ("auto", "native", "python")


def backend_of(key: str, backend: str = "auto") -> str:
    """The flavour ``backend`` gives model ``key``: ``native`` or ``python``."""
    from ..native.build import has_native

    if backend not in BACKENDS:
        raise BuildError(f"backend {backend!r}: expected one of {', '.join(BACKENDS)}")
    if backend == "auto":
        return "native" if has_native(key) else "python"
    return backend


def build_fmu(key: str, dest: str | Path = "fmus",
              parameter_values: Mapping[str, float] | None = None,
              backend: str = "auto", fmi_version: int = 2) -> Path:
    """Build the FMU (FMI ``fmi_version``) of registry model ``key`` into ``dest`` in the
    flavour ``backend`` gives it; returns the FMU's path. FMI 3.0 FMUs are native only."""
    if backend_of(key, backend) == "native":
        from ..native.build import build_native_fmu

        return build_native_fmu(key, dest, parameter_values, fmi_version)
    if fmi_version != 2:
        raise BuildError(f"{key}: a pythonfmu FMU is FMI 2.0 only (pythonfmu writes no FMI "
                         f"{fmi_version} binary); build FMI {fmi_version} with the native "
                         "backend")
    return build_python_fmu(key, dest, parameter_values)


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
            ("documentation/index.html", documentation_html(spec, params)),
            (f"binaries/linux64/{spec.identifier}.so", shim),
            ("binaries/linux64/pythonfmu-export.so", PYTHONFMU_BINARY),
            ("binaries/linux64/hydrofmu-python.so", starter),
            ("resources/slavemodule.txt", module),
            ("resources/python.txt", python_requirements()),
            (f"resources/{module}.py", script),
            *((f"resources/pythonfmu/{path.name}", path)
              for path in sorted(PYTHONFMU_DIR.glob("*.py"))),
            *((f"resources/{package}/{path.relative_to(PACKAGE_DIR)}", path)
              for path in _package_files()),
        ])
    return target


def write_fmu(target: Path, members: Iterable[tuple[str, str | bytes | Path]]) -> None:
    """Write the FMU zip ``target`` whole or not at all: each member is a name in the zip and
    its content (text, bytes, or a file to copy)."""
    partial = target.parent / f".{target.name}.partial"
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        stream = open(partial, "wb")
    except OSError as error:  # named by the FMU asked for, not the temporary file
        raise OSError(error.errno, f"cannot write here: {error.strerror}", str(target)) from None
    try:
        with stream, zipfile.ZipFile(stream, "w", zipfile.ZIP_DEFLATED) as fmu:
            for name, content in members:
                if isinstance(content, Path):
                    fmu.write(content, name)
                else:
                    fmu.writestr(name, content)
        os.replace(partial, target)
    finally:
        partial.unlink(missing_ok=True)


def fmu_path(key: str, folder: str | Path) -> Path:
    """Where ``hydrofmu build`` puts the FMU of registry model ``key`` in ``folder``."""
    return Path(folder) / f"{entry(key).identifier}.fmu"


def build(keys: Iterable[str] | None = None, dest: str | Path = "fmus",
          backend: str = "auto") -> list[Path]:
    """Build the named FMUs (all registered ones by default)."""
    return [build_fmu(key, dest, backend=backend)
            for key in (list(keys) if keys else list(REGISTRY))]


def build_missing(keys: Iterable[str], dest: str | Path = "fmus",
                  backend: str = "auto") -> list[Path]:
    """Build those of the named FMUs that ``dest`` does not hold yet."""
    missing = sorted({key for key in keys if not fmu_path(key, dest).exists()})
    return [build_fmu(key, dest, backend=backend) for key in missing]
