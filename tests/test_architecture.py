"""Structural rules the FMUs depend on, checked on the source."""
from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

from hydrofmu.fmi.build import PACKAGE_DIR, _package_files, _runtime_modules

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


@pytest.mark.parametrize("folder", ["models"])
def test_models_import_neither_pythonfmu_nor_fmpy(folder):
    for path in sorted((PACKAGE_DIR / folder).glob("*.py")):
        for module, level in _imports(path):
            assert level > 0 or module.split(".")[0] not in ("pythonfmu", "fmpy"), (path, module)


def test_fmu_runtime_is_self_contained():
    """Every relative import of a module an FMU carries resolves to another carried module."""
    carried = {"", *_runtime_modules()}
    for path in _package_files():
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
                                        and p.suffix not in (".py", ".pyc")
                                        and "__pycache__" not in p.parts),
                         ids=lambda p: str(p.relative_to(PACKAGE_DIR)))
def test_every_data_file_of_the_package_is_installed(path):
    """An installed hydrofmu (pip install ., not the source tree the tests import) builds
    native FMUs from its C files and reads its TOML files: each must be in package-data (the
    C files were not, and `hydrofmu build` failed after `pip install .`)."""
    relative = path.relative_to(PACKAGE_DIR)
    assert any(_matches(relative, p) for p in _package_data_patterns()), relative
