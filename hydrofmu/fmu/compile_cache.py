"""The compile cache: every binary hydrofmu compiles for an FMU (a native FMU's library for
FMI 2.0 and 3.0, for Linux and Windows; a pythonfmu FMU's shim and Python starter) is kept on
disk under a key that hashes everything the binary is made from, so that ``hydrofmu build``,
the tests' fixtures and parallel test workers compile each binary once. The FMU itself is
still assembled at every build (its zip is cheap to write): a cached binary is the file the
same compilation would give, so the FMU is what a fresh build gives.

The key (:func:`compile_key`) hashes

* the compiler: its resolved path and ``--version``; the assembler and linker it runs
  (``-print-prog-name``), each resolved, with its ``--version``; its own include search path
  (``-E -v``); and the environment variables gcc reads paths from (``CPATH``...);
* the command: every flag and definition, in order, the libraries, and the target (FMI
  version and platform) the caller names;
* the content of every source and of every header included from it, transitively, found as
  the compiler finds them (a quoted name in the including file's folder first, then in the
  ``-I`` folders in order, then in the compiler's), the generated headers and the system's
  headers included.

Paths are not part of the key, only contents, so two copies of hydrofmu (an installed one and
a source tree) share entries. What it does not hash: the static libraries the compiler links
in (libgcc, the C runtime's import libraries), which come with the compiler's version. A file
that includes by macro (``#include NAME``), which no scan can follow, is compiled uncached.

The cache is ``HYDROFMU_CACHE``, else ``$XDG_CACHE_HOME/hydrofmu``, else
``~/.cache/hydrofmu`` (:func:`cache_folder`, the native engine's too), entries in
``compiled/``. Each entry is one file: a line naming the format, a line with the SHA-256 and
length of the binary, then the binary; it is written to a temporary file and renamed into
place (whole or not at all), and read only if its digest and length match (a truncated or
corrupt entry is compiled again and replaced). A lock per key (``fcntl.flock``, between
processes and between threads) makes two builds of the same binary compile it once: the
second waits and then reads the first's entry. Where there is no ``fcntl`` (Windows) they
both compile, and the last rename wins. A cache that cannot be written (a read-only home) is
no error: the binary is compiled as without it.
"""
from __future__ import annotations

import contextlib
import hashlib
import os
import re
import shutil
import subprocess
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence

from .toolchain import run_compiler

try:
    import fcntl
except ImportError:  # Windows: no lock; the entries are still written whole
    fcntl = None

CACHE_VARIABLE = "HYDROFMU_CACHE"
FORMAT = b"hydrofmu compiled binary 1"
"""The first line of every entry; a change of the format or of what the key hashes changes it."""
COMPILER_VARIABLES = ("CPATH", "C_INCLUDE_PATH", "LIBRARY_PATH", "COMPILER_PATH",
                      "GCC_EXEC_PREFIX")
"""The environment variables gcc takes include and library folders or its programs from."""


def cache_folder() -> Path:
    """hydrofmu's cache: ``HYDROFMU_CACHE``, else ``$XDG_CACHE_HOME/hydrofmu``, else
    ``~/.cache/hydrofmu``."""
    if os.environ.get(CACHE_VARIABLE):
        return Path(os.environ[CACHE_VARIABLE])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "hydrofmu"


@dataclass(frozen=True)
class Compilation:
    """One compiler run that makes one binary: ``compiler flags -I... sources -o OUTPUT
    libraries``. ``target`` names what is built for (``fmi2 linux64``), which the key holds
    too."""

    compiler: str
    flags: tuple[str, ...]
    include_dirs: tuple[Path, ...]
    sources: tuple[Path, ...]
    libraries: tuple[str, ...]
    target: str

    def command(self, output: Path) -> list[str]:
        """The compiler's command line that writes the binary to ``output``."""
        return [self.compiler, *self.flags, *(f"-I{folder}" for folder in self.include_dirs),
                *map(str, self.sources), "-o", str(output), *self.libraries]


class Uncacheable(Exception):
    """The key of a compilation cannot be made (the compiler does not say what it is, or a
    file includes by macro): it is compiled without the cache."""


# ------------------------------------------------------------------ what the compiler is
_compilers: dict[tuple, tuple[str, tuple[Path, ...]]] = {}
_compilers_lock = threading.Lock()


def _output(command: list[str]) -> str:
    """Standard output and error of a command that must succeed; Uncacheable otherwise."""
    try:
        result = subprocess.run(command, capture_output=True, text=True, timeout=60,
                                stdin=subprocess.DEVNULL)
    except (OSError, subprocess.SubprocessError) as error:
        raise Uncacheable(f"{' '.join(command)}: {error}") from None
    if result.returncode != 0:
        raise Uncacheable(f"{' '.join(command)} exited {result.returncode}")
    return result.stdout + result.stderr


def _tool(compiler: str, name: str) -> str:
    """The program ``name`` (``as``, ``ld``) the compiler runs, resolved, with its version."""
    program = _output([compiler, f"-print-prog-name={name}"]).strip()
    resolved = shutil.which(program) or program
    try:
        version = _output([resolved, "--version"])
    except Uncacheable:
        version = "(no --version)"
    return f"{name}: {os.path.realpath(resolved)}\n{version}"


def compiler_identity(compiler: str) -> tuple[str, tuple[Path, ...]]:
    """(the text that identifies ``compiler``, its own include folders), asked of it once
    per process for each state of its file and of the environment it reads."""
    path = os.path.realpath(compiler)
    stat = os.stat(path)
    memo = (path, stat.st_ino, stat.st_size, stat.st_mtime_ns,
            *(os.environ.get(name) for name in COMPILER_VARIABLES))
    with _compilers_lock:
        if memo in _compilers:
            return _compilers[memo]
    search = _output([compiler, "-E", "-v", "-x", "c", os.devnull, "-o", os.devnull])
    folders = []
    inside = False
    for line in search.splitlines():
        if line.startswith("#include <...> search starts here"):
            inside = True
        elif line.startswith("End of search list"):
            break
        elif inside and line.startswith(" "):
            folders.append(Path(os.path.normpath(line.strip())))
    if not folders:
        raise Uncacheable(f"{compiler} does not list its include folders")
    text = "\n".join([f"compiler: {path}", _output([compiler, "--version"]),
                      _tool(compiler, "as"), _tool(compiler, "ld"),
                      *(f"{name}={os.environ.get(name)}" for name in COMPILER_VARIABLES)])
    with _compilers_lock:
        _compilers[memo] = (text, tuple(folders))
    return text, tuple(folders)


# ------------------------------------------------------------------ what is compiled
_INCLUDE = re.compile(rb"^[ \t]*#[ \t]*(include_next|include|import)\b[ \t]*(.*)$",
                      re.MULTILINE)
_system_files: dict[tuple, tuple[str, list]] = {}
_system_lock = threading.Lock()


def _scan(path: str, system: bool) -> tuple[str, list[tuple[str, str, str]]]:
    """(SHA-256 of the file, its includes as (directive, "quote" or "angle", name)). A
    system header's scan is kept for the process, by its file's state; the project's files
    are read every time."""
    memo = None
    if system:
        stat = os.stat(path)
        memo = (path, stat.st_ino, stat.st_size, stat.st_mtime_ns)
        with _system_lock:
            if memo in _system_files:
                return _system_files[memo]
    with open(path, "rb") as stream:
        data = stream.read()
    includes = []
    for directive, rest in _INCLUDE.findall(data):
        rest = rest.strip()
        if rest[:1] == b'"' and b'"' in rest[1:]:
            includes.append((directive.decode(), "quote", rest[1:rest.index(b'"', 1)].decode()))
        elif rest[:1] == b"<" and b">" in rest:
            includes.append((directive.decode(), "angle", rest[1:rest.index(b">")].decode()))
        elif not system:  # a system header's computed include is the compiler's own business
            raise Uncacheable(f"{path}: #{directive.decode()} {rest.decode(errors='replace')}"
                              " cannot be followed")
    result = (hashlib.sha256(data).hexdigest(), includes)
    if memo is not None:
        with _system_lock:
            _system_files[memo] = result
    return result


_system_names: dict[str, bool] = {}


def _is_file(path: str, system: bool) -> bool:
    """Whether ``path`` is a file; kept for the process in the compiler's own folders."""
    if not system:
        return os.path.isfile(path)
    if (found := _system_names.get(path)) is None:
        found = _system_names[path] = os.path.isfile(path)
    return found


def compiled_files(compilation: Compilation,
                   system_dirs: Sequence[Path]) -> list[tuple[str, str | None, str]]:
    """(name, path, SHA-256) of every source of ``compilation`` and every file included from it,
    transitively, as the compiler would find them: a quoted name in the including file's
    folder, then in the ``-I`` folders, then in ``system_dirs``; a name in angle brackets in
    the ``-I`` folders, then ``system_dirs``; ``#include_next`` every file of the name in any
    folder (more than is included, never less). A name found nowhere is listed as missing
    (the compiler then fails, or it is under a condition that is false), with no path and
    "missing" for its digest."""
    user = [(os.path.abspath(folder), False) for folder in compilation.include_dirs]
    system = [(os.path.normpath(folder), True) for folder in system_dirs]
    inside = tuple(folder + os.sep for folder, _ in system)
    listed: list[tuple[str, str | None, str]] = []
    seen: set[str] = set()
    pending = [(os.path.abspath(source), Path(source).name) for source in compilation.sources]
    while pending:
        path, name = pending.pop(0)
        if path in seen:
            continue
        seen.add(path)
        in_system = path.startswith(inside)
        digest, includes = _scan(path, in_system)
        listed.append((name, path, digest))
        for directive, kind, included in includes:
            folders = ([(os.path.dirname(path), in_system)] if kind == "quote" else []) \
                + user + system
            found = []
            for folder, is_system in folders:
                candidate = os.path.join(folder, included)
                if _is_file(candidate, is_system):
                    found.append(os.path.normpath(candidate))
                    if directive != "include_next":
                        break
            if not found:
                listed.append((included, None, "missing"))
            pending += [(f, included) for f in found]
    return listed


def compile_key(compilation: Compilation, name: str) -> str:
    """The SHA-256 of everything that determines the binary of ``compilation`` written as a
    file called ``name`` (a DLL names itself in its export table; see the module's
    description); Uncacheable if it cannot be made."""
    identity, system_dirs = compiler_identity(compilation.compiler)
    lines = [FORMAT.decode(), f"target: {compilation.target}", f"output: {name}", identity,
             "flags: " + " ".join(compilation.flags),
             f"include folders: {len(compilation.include_dirs)}",
             "libraries: " + " ".join(compilation.libraries),
             *(f"file: {name} {digest}"
               for name, _, digest in compiled_files(compilation, system_dirs))]
    try:
        return hashlib.sha256("\n".join(lines).encode()).hexdigest()
    except UnicodeEncodeError as error:
        raise Uncacheable(str(error)) from None


# ------------------------------------------------------------------ entries
def _entry(key: str) -> Path:
    return cache_folder() / "compiled" / key[:2] / f"{key}.bin"


def read_entry(path: Path) -> bytes | None:
    """The binary an entry holds, or None if there is none or it is not whole."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    first = data.find(b"\n")
    second = data.find(b"\n", first + 1)
    if first < 0 or second < 0 or data[:first] != FORMAT:
        return None
    try:
        digest, length = data[first + 1:second].decode("ascii").split(" ")
        length = int(length)
    except ValueError:
        return None
    binary = data[second + 1:]
    if len(binary) != length or hashlib.sha256(binary).hexdigest() != digest:
        return None
    return binary


def write_entry(path: Path, binary: bytes) -> None:
    """Write an entry whole or not at all (a temporary file beside it, then renamed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(FORMAT + b"\n")
            stream.write(f"{hashlib.sha256(binary).hexdigest()} {len(binary)}\n".encode())
            stream.write(binary)
        os.replace(temporary, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    """Hold the key's lock (a file beside its entry) while the body runs; without fcntl or
    where the cache cannot be written, run the body unlocked."""
    stream = None
    if fcntl is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            stream = open(path.with_suffix(".lock"), "a")
            fcntl.flock(stream.fileno(), fcntl.LOCK_EX)
        except OSError:
            if stream is not None:
                stream.close()
            stream = None
    try:
        yield
    finally:
        if stream is not None:
            stream.close()  # releases the lock


def _umask() -> int:
    """The process's umask, read without setting it where the system says it (Linux): setting
    and restoring it would change it for a moment in every thread."""
    with contextlib.suppress(OSError, ValueError, StopIteration):
        with open("/proc/self/status") as status:
            return int(next(line for line in status if line.startswith("Umask:")).split()[1], 8)
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _restore(binary: bytes, output: Path) -> None:
    """Write a cached binary where the compiler would have, with the mode it gives."""
    output.write_bytes(binary)
    os.chmod(output, 0o777 & ~_umask())


def compile_cached(compilation: Compilation, output: Path, what: str) -> bool:
    """Make ``output`` as ``compilation`` would, from the cache if it holds the binary, else
    by compiling it (a BuildError naming ``what`` if that fails) and keeping it. Returns
    whether the binary came from the cache."""
    try:
        entry = _entry(compile_key(compilation, output.name))
    except (Uncacheable, OSError):
        run_compiler(compilation.command(output), what)
        return False
    if (binary := read_entry(entry)) is not None:
        _restore(binary, output)
        return True
    with _locked(entry):
        if (binary := read_entry(entry)) is not None:  # compiled while this one waited
            _restore(binary, output)
            return True
        run_compiler(compilation.command(output), what)
        with contextlib.suppress(OSError):  # a cache that cannot be written is no error
            write_entry(entry, output.read_bytes())
    return False
