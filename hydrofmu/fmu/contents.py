"""What a built FMU carries, read from the FMU itself: FMI version, interfaces, platforms."""
from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree


@dataclass(frozen=True)
class FmuContents:
    path: Path
    fmi_version: str
    interfaces: tuple[str, ...]
    """CS (co-simulation) and/or ME (model exchange)"""
    platforms: tuple[str, ...]
    """the binaries/ folders (linux64, win64, ...)"""
    flavour: str
    """native (needs nothing) or pythonfmu (needs Python where it runs)"""
    sources: bool

    def line(self) -> str:
        """One line: FMI version, interfaces, platforms, flavour, sources."""
        return (f"FMI {self.fmi_version}, {'+'.join(self.interfaces)}, "
                f"{' '.join(self.platforms)}, {self.flavour}"
                + (", sources" if self.sources else ""))


def fmu_contents(path: str | Path) -> FmuContents:
    """Read an FMU's model description and file list; ValueError naming the file if it is no
    FMU."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as fmu:
            names = fmu.namelist()
            root = ElementTree.fromstring(fmu.read("modelDescription.xml"))
    except (OSError, KeyError, zipfile.BadZipFile, ElementTree.ParseError) as error:
        raise ValueError(f"{path}: not a readable FMU ({error})") from None
    interfaces = tuple(short for tag, short in (("CoSimulation", "CS"), ("ModelExchange", "ME"))
                       if root.find(tag) is not None)
    needs_tool = any(root.find(tag).get("needsExecutionTool") == "true"
                     for tag in ("CoSimulation", "ModelExchange") if root.find(tag) is not None)
    platforms = tuple(sorted({name.split("/")[1] for name in names
                              if name.startswith("binaries/") and name.count("/") >= 2
                              and not name.endswith("/")}))
    return FmuContents(path=path, fmi_version=root.get("fmiVersion", "?"),
                       interfaces=interfaces, platforms=platforms,
                       flavour="pythonfmu" if needs_tool else "native",
                       sources=any(name.startswith("sources/") for name in names))
