"""Build native FMUs: the model's C mirror compiled into the FMU's binary, no Python inside.

Each FMU is a zip with

* ``modelDescription.xml`` from the model's variable table, as for the pythonfmu flavour, with
  Model Exchange beside Co-Simulation for every model with an ODE form;
* ``binaries/linux64/<identifier>.so``: the generic FMI layer (``src/fmi2Functions.c``) over
  the instance (``src/instance.c``), the model's C file (``models/<native>.c``) and the shared
  helpers (``src/base.c``), compiled with the generated ``config.h``, ``variables.h`` and
  ``model_defaults.h`` (:mod:`hydrofmu.backends.native.headers`). It depends on the C
  library and libm only;
* ``binaries/win64/<identifier>.dll``: the same sources cross-compiled for Windows x86-64 with
  the mingw-w64 cross compiler (Debian: ``apt-get install gcc-mingw-w64-x86-64``; or
  ``HYDROFMU_MINGW``), when it is there; the DLL needs the Windows C runtime (msvcrt) and
  kernel32 only. Without the cross compiler the FMU carries Linux binaries alone;
* ``documentation/index.html``;
* ``sources/``: everything the binary is compiled from, in one flat folder (the C files
  ``<SourceFiles>`` lists, the headers they include, the generated ``config.h``,
  ``variables.h`` and ``model_defaults.h``, and the FMI headers), so a team on another
  platform compiles the FMU itself: ``cc -shared -fPIC -Isources sources/*.c -lm``.

An FMI 3.0 FMU (``fmi_version=3``) is the same model file and instance under the FMI 3.0 layer
(``src/fmi3Functions.c``), with the FMI 3.0 model description, the binaries in
``binaries/x86_64-linux`` and ``binaries/x86_64-windows``, and ``sources/buildDescription.xml``.

Building needs a C compiler (``cc``, or ``CC``); the importing machine needs nothing but the FMU.

The C is compiled with the same flags for both platforms; the results agree to 1e-12, not to
the last bit, since the two C libraries' ``pow``, ``exp`` and ``tanh`` may round differently.
"""
from __future__ import annotations

import hashlib
import re
import tempfile
import uuid
from pathlib import Path
from typing import Mapping

from ... import __version__
from ...fmu.documentation import documentation_html
from ...fmu.model_description import model_description
from ...fmu.model_description_fmi3 import build_description, model_description_fmi3
from ...fmu.packing import DEFAULT_STEP, DEFAULT_STOP, fmu_path, write_fmu
from ...fmu.compile_cache import Compilation, compile_cached
from ...fmu.toolchain import BuildError, compiler, fmi_headers, windows_compiler
from ...fmu.variables import own, variable_table
from ...registry import Entry, entry
from .headers import config_header, model_defaults_header, parameter_infos, variables_header

NATIVE_DIR = Path(__file__).resolve().parent
INCLUDE_DIR = NATIVE_DIR / "include"
"""The generic layer's headers: the model interface, the instance, the shared helpers."""
SOURCE_DIR = NATIVE_DIR / "src"
"""The generic layer: the FMI 2.0 and 3.0 functions over one instance, the shared helpers."""
MODELS_DIR = NATIVE_DIR / "models"
"""One C file per model (its equations) and the headers that models share."""
RUNNING = "needs nothing but this FMU: the model is compiled C in its binary (a native FMU)."
FMI_VERSIONS = (2, 3)
PLATFORMS = {2: ("linux64", "win64"), 3: ("x86_64-linux", "x86_64-windows")}
"""The binaries/ folders of Linux and Windows x86-64, by FMI version."""


def library_sources(fmi_version: int = 2) -> tuple[str, ...]:
    """The C files every native FMU compiles besides its model file: the FMI layer of its
    version, the instance and the shared helpers."""
    if fmi_version not in FMI_VERSIONS:
        raise BuildError(f"FMI version {fmi_version!r}: expected one of 2, 3")
    return (f"fmi{fmi_version}Functions.c", "instance.c", "base.c")


C_FLAGS = ("-std=c99", "-O2", "-shared", "-ffp-contract=off", "-fno-builtin-pow", "-Wall",
           "-Wextra", "-Werror")
"""So that the C arithmetic rounds as Python's does: no fused multiply-add (-ffp-contract=off),
and ``pow(x, 2.0)`` (Python's ``x ** 2``) is the C library's pow, as in CPython, not ``x * x``
(-fno-builtin-pow)."""


def native_source(spec: Entry) -> Path:
    """The model's C file; a BuildError if the model has none."""
    stem = own(spec.model, "native")
    if not stem:
        raise BuildError(f"{spec.key}: the model has no native (C) implementation yet; build it "
                         "with --backend python")
    path = MODELS_DIR / f"{stem}.c"
    if not path.exists():
        raise BuildError(f"{spec.key}: its C file {path} is missing")
    return path


def has_native(key: str) -> bool:
    """Whether the model of registry key ``key`` has a C implementation."""
    return bool(own(entry(key).model, "native"))


def sources(model_file: Path, fmi_version: int = 2) -> list[Path]:
    """The C files compiled into a model's binary."""
    return [SOURCE_DIR / name for name in library_sources(fmi_version)] + [model_file]


_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def source_files(model_file: Path, generated: Mapping[str, str],
                 fmi_version: int = 2) -> dict[str, str | Path]:
    """The FMU's ``sources/``: file name -> its content (generated text) or the file to copy;
    the C files first, then every header they include, followed transitively."""
    folders = [INCLUDE_DIR, MODELS_DIR, fmi_headers()]
    files: dict[str, str | Path] = {path.name: path for path in sources(model_file,
                                                                      fmi_version)}
    pending = list(files.values())
    while pending:
        content = pending.pop()
        text = content if isinstance(content, str) else content.read_text()
        for name in _INCLUDE.findall(text):
            if name in files:
                continue
            if name in generated:
                files[name] = generated[name]
            else:
                found = next((folder / name for folder in folders if (folder / name).exists()),
                             None)
                if found is None:
                    raise BuildError(f"{model_file.name}: included file {name} not found")
                files[name] = found
            pending.append(files[name])
    return files


def generated_headers(spec: Entry, params, guid: uuid.UUID, model_file: Path,
                      fmi_version: int = 2) -> tuple[dict[str, str], list]:
    """(``config.h``, ``variables.h`` and ``model_defaults.h`` texts, the variable table) for
    one FMU whose C file is ``model_file``."""
    model = spec.model
    table = variable_table(model, params, model_exchange=model.has_ode,
                           fmi_version=fmi_version)
    token = "{" + str(guid) + "}"
    try:
        defaults = model_defaults_header(identifier=spec.identifier, model_file=model_file.name,
                                         model_text=model_file.read_text(), table=table,
                                         model_exchange=model.has_ode)
    except ValueError as error:
        raise BuildError(f"{spec.key}: {error}") from None
    headers = {
        "config.h": config_header(identifier=spec.identifier, token=token, model=model,
                                  label=model.Parameters.label, table=table,
                                  model_exchange=model.has_ode),
        "variables.h": variables_header(identifier=spec.identifier, model=model, table=table,
                                        infos=parameter_infos(params)),
        "model_defaults.h": defaults,
    }
    return headers, table


def compilation(model_file: Path, generated: Path, windows: bool = False,
                fmi_version: int = 2) -> Compilation:
    """The compiler's run that makes a model's binary, its generated headers in the folder
    ``generated``: for Linux, or (``windows``) a win64 DLL with the cross compiler, the C
    runtime of libgcc linked in."""
    flags = ([*C_FLAGS, "-static-libgcc", "-D__USE_MINGW_ANSI_STDIO=1"] if windows
             else [*C_FLAGS, "-fPIC", "-fvisibility=hidden"])
    return Compilation(
        compiler=windows_compiler() if windows else compiler(), flags=tuple(flags),
        include_dirs=(generated, INCLUDE_DIR, MODELS_DIR, fmi_headers()),
        sources=tuple(sources(model_file, fmi_version)), libraries=("-lm",),
        target=f"fmi{fmi_version} {PLATFORMS[fmi_version][windows]}")


def compile_binary(spec: Entry, model_file: Path, headers: Mapping[str, str], output: Path,
                   windows: bool = False, fmi_version: int = 2) -> None:
    """Compile the model's binary (:func:`compilation`) with its generated headers, from the
    compile cache where it holds this binary (:mod:`hydrofmu.fmu.compile_cache`)."""
    with tempfile.TemporaryDirectory(prefix="hydrofmu_native_") as temp:
        for name, text in headers.items():
            Path(temp, name).write_text(text)
        compile_cached(compilation(model_file, Path(temp), windows, fmi_version), output,
                       f"{spec.key}: compiling the native FMU")


def _guid(spec: Entry, params, model_file: Path, fmi_version: int) -> uuid.UUID:
    """A GUID (FMI 3.0: instantiation token) that changes with the sources, the parameters,
    the FMI version and hydrofmu's version."""
    digest = hashlib.sha256(
        f"{__version__}:{spec.identifier}:{params!r}:fmi{fmi_version}".encode())
    for path in (sources(model_file, fmi_version) + sorted(INCLUDE_DIR.glob("*.h"))
                 + sorted(MODELS_DIR.glob("*.h"))):
        digest.update(path.read_bytes())
    return uuid.uuid5(uuid.NAMESPACE_URL, f"hydrofmu-native:{digest.hexdigest()}")


def build_native_fmu(key: str, dest: str | Path = "fmus",
                     parameter_values: Mapping[str, float] | None = None,
                     fmi_version: int = 2) -> Path:
    """Build the native FMU (FMI ``fmi_version``, 2 or 3) of registry model ``key`` into
    ``dest``; returns its path.

    ``parameter_values`` override the defaults (the Appendix plant) as start values; they are
    validated first, with the model's own errors.
    """
    library_sources(fmi_version)  # a BuildError for a version there is no layer for
    spec = entry(key)
    params = spec.model.Parameters(**dict(parameter_values or {}))
    target = fmu_path(key, dest)
    write_native_fmu(spec, params, native_source(spec), target, fmi_version)
    return target


def write_native_fmu(spec: Entry, params, model_file: Path, target: Path,
                     fmi_version: int = 2) -> None:
    """Write the native FMU (FMI ``fmi_version``) of a model (a registry entry, or one made up
    as the benchmark's do-nothing floor) whose C file is ``model_file``."""
    model = spec.model
    guid = _guid(spec, params, model_file, fmi_version)
    headers, table = generated_headers(spec, params, guid, model_file, fmi_version)
    carried = source_files(model_file, headers, fmi_version)
    c_files = [name for name in carried if name.endswith(".c")]
    kinds = "co-simulation and model exchange" if model.has_ode else "co-simulation only"
    text = dict(identifier=spec.identifier, table=table, version=__version__,
                description=f"{spec.summary}; paper: {model.figure}. A native FMU ({kinds}): "
                            "compiled C, needs nothing on the importing machine.",
                generation_tool=f"hydrofmu {__version__} (native C)", step_size=DEFAULT_STEP,
                stop_time=DEFAULT_STOP, model_exchange=model.has_ode)
    if fmi_version == 3:
        xml = model_description_fmi3(token=guid, **text)
        extra = [("sources/buildDescription.xml", build_description(spec.identifier, c_files))]
    else:
        xml = model_description(
            guid=guid, native=True, source_files=c_files,
            event_indicators=len(model.switches) if model.has_ode else 0, **text)
        extra = []
    linux, windows = PLATFORMS[fmi_version]
    with tempfile.TemporaryDirectory(prefix="hydrofmu_build_") as temp:
        binary = Path(temp) / f"{spec.identifier}.so"
        compile_binary(spec, model_file, headers, binary, fmi_version=fmi_version)
        dll = Path(temp) / f"{spec.identifier}.dll"
        if windows_compiler():
            compile_binary(spec, model_file, headers, dll, windows=True,
                           fmi_version=fmi_version)
        write_fmu(target, [
            ("modelDescription.xml", xml),
            ("documentation/index.html", documentation_html(spec, params, running=RUNNING,
                                                          interfaces=True,
                                                          fmi_version=fmi_version)),
            (f"binaries/{linux}/{spec.identifier}.so", binary),
            *([(f"binaries/{windows}/{spec.identifier}.dll", dll)] if dll.exists() else []),
            *((f"sources/{name}", content) for name, content in carried.items()),
            *extra,
        ])
