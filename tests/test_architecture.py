"""Structural rules the FMUs depend on, checked on the source."""
from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

from hydrofmu.backends.pythonfmu.build import PACKAGE_DIR, package_files, runtime_modules

SOURCES = sorted(PACKAGE_DIR.rglob("*.py"))


def _imports(path: Path):
    """(module, level) of every import statement in a file."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, 0
        elif isinstance(node, ast.ImportFrom):
            yield node.module or "", node.level


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE_DIR)))
def test_package_imports_itself_only_relatively(path):
    """FMUs carry the package under another name: an absolute self-import would escape it."""
    for module, level in _imports(path):
        assert not (level == 0 and module.split(".")[0] == "hydrofmu"), (path, module)


LAYERS = (
    ("units",),
    ("params",),
    ("plant", "tuning"),
    ("models",),
    ("registry",),
    ("exchange", "fmu"),
    ("backends",),
    ("master",),
    ("analysis",),
    ("sweep",),
    ("grid",),
    ("federation",),
    ("cli",),
    ("__main__",),
)
"""The package's layers, lowest first (as the README's "How it is built" draws them): a module
imports only from its own part or from a lower layer, never from its own layer's other parts
(``exchange`` and ``fmu`` know nothing of each other; ``grid`` runs its studies over many
cases with ``sweep``'s runner and table). The package's
``__init__`` (its version) is below them all."""

SUBLAYERS = {
    "models": (("shared",), ("conduits",), ("governors", "machines"), ("utility",)),
    "backends": (("native", "pythonfmu"), ("build",)),
}
"""Inside a part, the same rule between its sub-parts: the models' shared pieces below the
kinds (conduits, then governors and the rotor, then the PSS/E and PSLF units that use both);
each backend apart, and the one build entry above them."""
SHARED = {"models": ("base", "limits", "ranges", "schematic")}
"""The modules directly in a part that make its sub-part ``shared``."""


def _module_name(path: Path, root: Path = PACKAGE_DIR.parent) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(path): path for path in SOURCES}


def _targets(name: str, path: Path, modules):
    """(line, module) of each hydrofmu module the file of module ``name`` imports, anywhere in
    it (function-level imports too): ``from .x import y`` is module ``x.y`` where that is one
    of ``modules``, else ``x``."""
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = ".".join(package[:len(package) - node.level + 1]
                            + ([node.module] if node.module else []))
            for alias in node.names:
                yield node.lineno, (f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules
                                    else base)


def _rank(name: str) -> tuple[int, int]:
    """(layer, sub-layer) of a module; a part not in LAYERS fails, so a new one is placed."""
    parts = name.split(".")[1:]
    if not parts:
        return (-1, 0)
    layer = next((i for i, layer in enumerate(LAYERS) if parts[0] in layer), None)
    assert layer is not None, f"{name}: {parts[0]} is in no layer of LAYERS; place it there"
    sub = 0
    if parts[0] in SUBLAYERS and len(parts) > 1:
        sub = next((i for i, group in enumerate(SUBLAYERS[parts[0]])
                    if _part(name)[1] in group), None)
        assert sub is not None, f"{name}: {parts[1]} is in no sub-layer of {parts[0]}"
    return (layer, sub)


def _part(name: str) -> tuple[str, ...]:
    """The part a module belongs to, and its sub-part where the part has sub-layers."""
    parts = name.split(".")[1:]
    if not parts or parts[0] not in SUBLAYERS or len(parts) < 2:
        return tuple(parts[:1])
    return (parts[0], "shared" if parts[1] in SHARED.get(parts[0], ()) else parts[1])


def _violations(modules) -> list[str]:
    found = []
    for name, path in modules.items():
        for line, target in _targets(name, path, modules):
            if _part(target) == _part(name):
                continue
            if not _rank(target) < _rank(name):
                found.append(f"{name}:{line} imports {target} "
                             f"(layer {_rank(target)}, against the direction from "
                             f"{_rank(name)})")
    return found


def _cycles(modules) -> list[list[str]]:
    """The import cycles among the package's modules (strongly connected components of more
    than one module, or a module importing itself), by Tarjan's algorithm."""
    graph = {name: {t for _, t in _targets(name, path, modules) if t in modules}
             for name, path in modules.items()}
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in graph[v]:
                cycles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return cycles


def test_imports_run_one_way():
    """No module imports against the direction of LAYERS and SUBLAYERS."""
    assert _violations(MODULES) == []


def test_no_import_cycle_anywhere_in_the_package():
    assert _cycles(MODULES) == []


def test_the_checks_find_what_they_look_for(tmp_path):
    """The checks above fail on a package that breaks them: a conduit model importing the
    master, another importing a governor (a higher sub-layer), two modules of one part
    importing each other, and a part placed in no layer."""
    conduits = tmp_path / "hydrofmu" / "models" / "conduits"
    conduits.mkdir(parents=True)
    (conduits / "a.py").write_text("from ...master.cosim import CoSimulation\nfrom . import b\n")
    (conduits / "b.py").write_text("from .a import x\nfrom ..governors.mechanical import y\n")
    fake = {"hydrofmu.models.conduits.a": conduits / "a.py",
            "hydrofmu.models.conduits.b": conduits / "b.py"}
    assert [v.split(" (")[0] for v in _violations(fake)] == [
        "hydrofmu.models.conduits.a:1 imports hydrofmu.master.cosim",
        "hydrofmu.models.conduits.b:2 imports hydrofmu.models.governors.mechanical"]
    assert _cycles(fake) == [["hydrofmu.models.conduits.a", "hydrofmu.models.conduits.b"]]
    with pytest.raises(AssertionError, match="elsewhere is in no layer"):
        _rank("hydrofmu.elsewhere.module")


def test_models_import_neither_pythonfmu_nor_fmpy():
    for path in sorted((PACKAGE_DIR / "models").rglob("*.py")):
        for module, level in _imports(path):
            assert level > 0 or module.split(".")[0] not in ("pythonfmu", "fmpy"), (path, module)


def test_only_the_pythonfmu_backend_imports_pythonfmu():
    """pythonfmu is optional: nothing outside ``backends/pythonfmu`` may import it."""
    backend = PACKAGE_DIR / "backends" / "pythonfmu"
    for path in SOURCES:
        if backend in path.parents:
            continue
        for module, level in _imports(path):
            assert level > 0 or module.split(".")[0] != "pythonfmu", (path, module)


def test_fmu_runtime_is_self_contained():
    """Every relative import of a module an FMU carries resolves to another carried module."""
    carried = {"", *runtime_modules()}
    for path in package_files():
        if path.suffix != ".py":
            continue
        parts = list(path.relative_to(PACKAGE_DIR).with_suffix("").parts)
        package = parts[:-1]
        for module, level in _imports(path):
            if level == 0:  # the standard library, or what the importing machine must have
                top = module.split(".")[0]
                assert top in sys.stdlib_module_names or top in ("pythonfmu", "numpy",
                                                                 "scipy"), (path, module)
                continue
            base = package[:len(package) - (level - 1)] if level > 1 else package
            target = ".".join(base + ([module] if module else []))
            assert target in carried or target.rsplit(".", 1)[0] in carried, (path, target)


def _package_data_patterns() -> list[str]:
    import tomllib

    pyproject = tomllib.loads((PACKAGE_DIR.parent / "pyproject.toml").read_text())
    return pyproject["tool"]["setuptools"]["package-data"]["hydrofmu"]


def _matches(relative: Path, pattern: str) -> bool:
    """Whether a path inside the package matches a package-data pattern, folder by folder."""
    from fnmatch import fnmatchcase

    parts = pattern.split("/")
    return len(parts) == len(relative.parts) and all(map(fnmatchcase, relative.parts, parts))


@pytest.mark.parametrize("path", sorted(p for p in PACKAGE_DIR.rglob("*") if p.is_file()
                                        and p.suffix not in (".py", ".pyc", ".so", ".pyd")
                                        and "__pycache__" not in p.parts),
                         ids=lambda p: str(p.relative_to(PACKAGE_DIR)))
def test_every_data_file_of_the_package_is_installed(path):
    """An installed hydrofmu (pip install ., not the source tree the tests import) builds
    native FMUs from its C files and reads its TOML files: each must be in package-data (the
    C files were not, and `hydrofmu build` failed after `pip install .`)."""
    relative = path.relative_to(PACKAGE_DIR)
    assert any(_matches(relative, p) for p in _package_data_patterns()), relative
