"""Plant data sheets in physical units, and their conversion to the paper's per-unit system.

The per-unit system is that of sec. 2.1 of the report:

* head base ``h_base`` = static head = lake level - tail level [m];
* flow base ``q_base`` = turbine flow with the gate fully open (G = 1) at head ``h_base`` [m3/s];
  the data sheet gives one point of the turbine characteristic (rated flow, head and gate), and
  the turbine law ``q = G sqrt(h)`` (eq. 4) carries it to G = 1, h = h_base;
* gate 1 = maximum opening; power base = generator MVA rating.

Derived constants of a conduit of length L, area A, wave speed a, loss coefficient f:
``Tw = L q_base / (g A h_base)`` (eq. 3), ``Te = L / a`` (eq. 11), ``Zo = Tw / Te`` (eq. 10),
``f_pu = f q_base**2 / h_base``. Surge chamber: ``Cs = As h_base / q_base`` (eq. 14). Turbine
gain ``At`` by eq. 6. Nothing here is typed in: every constant comes from the data sheet.

Note: the per-unit values quoted in the paper's examples (Tw = 1.83 s, At = 1.004, G0 = 0.762)
do not follow exactly from its own Appendix numbers; hydrofmu derives them from the data.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

from .params import ParameterError, Parameters, parameter

GRAVITY = 9.81
"""Acceleration due to gravity [m/s2], as used by the paper."""

APPENDIX_PLANT_FILE = Path(__file__).parent / "data" / "appendix_plant.toml"


@dataclass(frozen=True)
class GeneratorData(Parameters):
    label = "generator data"
    rated_mva: float = parameter(unit="MVA", description="generator rating, the power base", gt=0)
    inertia_constant: float = parameter(unit="s", description="inertia constant H of the unit",
                                        gt=0)


@dataclass(frozen=True)
class TurbineData(Parameters):
    label = "turbine data"
    rated_power: float = parameter(unit="MW", description="turbine rated power", gt=0)
    rated_flow: float = parameter(unit="m3/s", description="turbine flow at rated load", gt=0)
    rated_head: float = parameter(unit="m", description="head at the turbine at rated load",
                                  gt=0)
    rated_gate: float = parameter(unit="pu", description="gate opening at rated load",
                                  gt=0, le=1)
    no_load_flow: float = parameter(unit="m3/s", description="no-load flow (fixed losses)",
                                    ge=0)
    damping: float = parameter(unit="pu/pu", description="turbine speed damping D", ge=0)

    def check_consistency(self) -> None:
        if self.no_load_flow >= self.rated_flow:
            self.fail(f"no_load_flow = {self.no_load_flow} m3/s must be below rated_flow = "
                      f"{self.rated_flow} m3/s")


@dataclass(frozen=True)
class ReservoirData(Parameters):
    label = "reservoir data"
    lake_level: float = parameter(unit="m", description="headwater (lake) level")
    tail_level: float = parameter(unit="m", description="tailwater level")

    def check_consistency(self) -> None:
        if not self.tail_level < self.lake_level:
            self.fail(f"tail_level = {self.tail_level} m must be below lake_level = "
                      f"{self.lake_level} m (the static head must be positive)")


@dataclass(frozen=True)
class ConduitData(Parameters):
    label = "conduit data"
    length: float = parameter(unit="m", description="conduit length", gt=0)
    area: float = parameter(unit="m2", description="cross-section area", gt=0)
    wave_speed: float = parameter(unit="m/s", description="pressure wave speed", gt=0)
    loss_coefficient: float = parameter(unit="m/(m3/s)2",
                                        description="friction head loss = f Q^2", ge=0)


@dataclass(frozen=True)
class SurgeChamberData(Parameters):
    label = "surge chamber data"
    area: float = parameter(unit="m2", description="surge chamber cross-section", gt=0)
    orifice_loss_coefficient: float = parameter(unit="m/(m3/s)2",
                                                description="orifice head loss = fo Q|Q|", ge=0)


@dataclass(frozen=True)
class PlantDataSheet:
    """A hydro plant in physical units, as the paper's Appendix gives it."""

    name: str
    source: str = field(compare=False)
    generator: GeneratorData
    turbine: TurbineData
    reservoir: ReservoirData
    penstock: ConduitData
    tunnel: ConduitData | None
    surge_chamber: SurgeChamberData | None
    governor: Mapping[str, Any]
    """Governor settings as read (validated by the governor model that uses them)."""

    def __post_init__(self) -> None:
        static_head = self.reservoir.lake_level - self.reservoir.tail_level
        if self.turbine.rated_head > static_head:
            raise ParameterError(
                f"{self.source}: turbine rated_head = {self.turbine.rated_head} m exceeds the "
                f"static head lake_level - tail_level = {static_head:g} m")


_SECTIONS = {"generator": GeneratorData, "turbine": TurbineData, "reservoir": ReservoirData,
             "penstock": ConduitData, "tunnel": ConduitData, "surge_chamber": SurgeChamberData}
_OPTIONAL = {"tunnel", "surge_chamber", "governor"}


def data_sheet_from_table(table: Mapping[str, Any], source: str, name: str) -> PlantDataSheet:
    """A data sheet from its TOML sections (every value with its unit)."""
    unknown = set(table) - set(_SECTIONS) - {"name", "governor"}
    if unknown:
        raise ParameterError(f"{source}: unknown section(s) {', '.join(sorted(unknown))}; "
                             f"expected {', '.join(['name', *_SECTIONS, 'governor'])}")
    sections = {}
    for key, cls in _SECTIONS.items():
        if key not in table:
            if key not in _OPTIONAL:
                raise ParameterError(f"{source}: missing section [{key}]")
            sections[key] = None
            continue
        prefix = f"{source} [{key}]"
        try:
            missing = [f.name for f, _ in cls.fields() if f.name not in table[key]]
            if missing:
                raise ParameterError(f"missing value(s) {', '.join(missing)}")
            sections[key] = cls.from_mapping(table[key], source=prefix)
        except ParameterError as error:
            message = str(error)
            raise ParameterError(message if message.startswith(prefix)
                                 else f"{prefix}: {message}") from None
    return PlantDataSheet(name=str(table.get("name", name)), source=source,
                          governor=dict(table.get("governor", {})), **sections)


def data_sheet_table(sheet: PlantDataSheet) -> dict[str, Any]:
    """The TOML sections of a data sheet (inverse of :func:`data_sheet_from_table`)."""
    table: dict[str, Any] = {"name": sheet.name}
    for key in _SECTIONS:
        section = getattr(sheet, key)
        if section is not None:
            table[key] = {f.name: {"value": getattr(section, f.name), "unit": info.unit}
                          for f, info in section.fields()}
    if sheet.governor:
        table["governor"] = dict(sheet.governor)
    return table


@dataclass(frozen=True)
class ConduitPerUnit:
    """Per-unit constants of one conduit (sec. 2.1)."""

    Tw: float
    """water starting time [s] (eq. 3)"""
    Te: float
    """wave travel time [s] (eq. 11)"""
    Zo: float
    """surge impedance [pu] (eq. 10)"""
    f: float
    """friction loss coefficient [pu head / pu flow^2]"""


@dataclass(frozen=True)
class PerUnitPlant:
    """The per-unit constants of a plant, derived from its data sheet."""

    h_base: float
    """head base = static head [m]"""
    q_base: float
    """flow base = flow at G = 1 and h = h_base [m3/s]"""
    p_base: float
    """power base = generator rating [MVA]"""
    penstock: ConduitPerUnit
    tunnel: ConduitPerUnit | None
    Cs: float | None
    """surge tank storage constant [s] (eq. 14)"""
    f_orifice: float | None
    """surge tank orifice loss coefficient [pu]"""
    At: float
    """turbine gain (eq. 6)"""
    q_nl: float
    """no-load flow [pu]"""
    h_rated: float
    """head at the turbine at rated load [pu]"""
    q_rated: float
    """flow at rated load [pu]"""
    gate_rated: float
    """gate opening at rated load [pu]"""
    D: float
    """turbine damping [pu/pu]"""
    H: float
    """inertia constant [s]"""


def conduit_per_unit(conduit: ConduitData, h_base: float, q_base: float) -> ConduitPerUnit:
    """Tw, Te, Zo and per-unit friction of one conduit (eqs. 3, 10, 11)."""
    Tw = conduit.length * q_base / (GRAVITY * conduit.area * h_base)
    Te = conduit.length / conduit.wave_speed
    return ConduitPerUnit(Tw=Tw, Te=Te, Zo=Tw / Te,
                          f=conduit.loss_coefficient * q_base ** 2 / h_base)


def per_unit(sheet: PlantDataSheet) -> PerUnitPlant:
    """Convert a data sheet to the paper's per-unit constants (sec. 2.1, eqs. 3-6, 10-14)."""
    turbine = sheet.turbine
    h_base = sheet.reservoir.lake_level - sheet.reservoir.tail_level
    h_rated = turbine.rated_head / h_base
    # Turbine law q = G sqrt(h) through the rated point gives the flow at G = 1, h = 1.
    q_base = turbine.rated_flow / (turbine.rated_gate * math.sqrt(h_rated))
    q_rated = turbine.rated_flow / q_base
    q_nl = turbine.no_load_flow / q_base
    At = (turbine.rated_power / sheet.generator.rated_mva) / (h_rated * (q_rated - q_nl))
    tunnel = sheet.tunnel and conduit_per_unit(sheet.tunnel, h_base, q_base)
    chamber = sheet.surge_chamber
    return PerUnitPlant(
        h_base=h_base, q_base=q_base, p_base=sheet.generator.rated_mva,
        penstock=conduit_per_unit(sheet.penstock, h_base, q_base), tunnel=tunnel,
        Cs=chamber and chamber.area * h_base / q_base,
        f_orifice=chamber and chamber.orifice_loss_coefficient * q_base ** 2 / h_base,
        At=At, q_nl=q_nl, h_rated=h_rated, q_rated=q_rated, gate_rated=turbine.rated_gate,
        D=turbine.damping, H=sheet.generator.inertia_constant)


@lru_cache(maxsize=1)
def appendix_plant() -> PlantDataSheet:
    """The paper's Appendix sample plant (the defaults of every model), shipped as a data
    sheet (users' data sheets are read by :func:`hydrofmu.exchange.parameter_files.load_data_sheet`,
    with errors naming file and key)."""
    with APPENDIX_PLANT_FILE.open("rb") as stream:
        table = tomllib.load(stream)
    return data_sheet_from_table(table, str(APPENDIX_PLANT_FILE), APPENDIX_PLANT_FILE.stem)


@lru_cache(maxsize=1)
def appendix_per_unit() -> PerUnitPlant:
    """Per-unit constants of the Appendix plant."""
    return per_unit(appendix_plant())
