"""Parameter files: one model's parameter set, or a whole plant, as TOML with units.

A **parameter set** names its model and gives every parameter with its unit::

    model = "governor_mechanical"

    [parameters]
    Rp = { value = 0.05, unit = "pu" }
    TR = { value = 8.0, unit = "s" }

A **plant** holds a data sheet (the sections of ``hydrofmu/data/appendix_plant.toml``), the
models of its conduits, governor and rotor with their parameters, and the operating point::

    name = "my plant"
    [data_sheet.generator]
    rated_mva = { value = 100.0, unit = "MVA" }
    ...
    [conduit]
    model = "turbine_surge_tank"
    [conduit.parameters]
    Cs = { value = 150.0, unit = "s" }
    [governor]
    model = "governor_mechanical"
    [rotor]
    model = "rotor_isolated"
    [operating_point]
    gate = { value = 0.9, unit = "pu" }

Parameters a plant file leaves out follow from its data sheet (``from_plant``); the governor's
``gate_0`` is the operating point's gate. Writing leaves out every parameter that follows from
the data sheet, so that each number is in the file once: a changed data sheet changes every
parameter derived from it, and the ``[*.parameters]`` tables hold only the values set apart
from the data sheet. Reading validates with the models' own errors, each prefixed by the file
and the table. Writing gives every value in full precision (Python's ``repr``), so that reading
a written file returns exactly what was written. A value may be given in any unit of its
quantity (``{ value = 1525.6, unit = "ft" }`` for a length in m), converted on reading.

Plants ship in ``hydrofmu/plants/`` (:data:`PLANT_DIR`): ``appendix`` is the Appendix plant as
one unit (:func:`appendix_unit`); :func:`load_plant_file` takes their name as well as a path.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ..params import ParameterError, Parameters
from ..plant import PlantDataSheet, appendix_plant, data_sheet_from_table, data_sheet_table
from ..registry import REGISTRY
from .atomic import atomic_path
from .toml import find_shipped, read_toml, reject_unknown_keys, to_toml

ROLES = ("conduit", "governor", "rotor")
PLANT_DIR = Path(__file__).resolve().parents[1] / "plants"
"""The shipped plant files, written by ``tools/make_plants.py`` (:func:`write_shipped_plants`)."""


@dataclass(frozen=True)
class ParameterSet:
    model: str
    """registry key"""
    parameters: Parameters


@dataclass(frozen=True)
class Plant:
    name: str
    data_sheet: PlantDataSheet
    conduit: ParameterSet
    governor: ParameterSet
    rotor: ParameterSet

    def components(self) -> dict[str, ParameterSet]:
        """The plant's models by role (a scenario's component names)."""
        return {"turbine": self.conduit, "governor": self.governor, "rotor": self.rotor}


def _write(path: str | Path, table: Mapping[str, Any], comment: str) -> Path:
    header = "".join(f"# {line}".rstrip() + "\n" for line in comment.splitlines())
    with atomic_path(path) as temp:
        temp.write_text(header + to_toml(table))
    return Path(path)


def _with_units(params: Parameters) -> dict[str, dict[str, Any]]:
    return {f.name: {"value": getattr(params, f.name), "unit": info.unit}
            for f, info in params.fields()}


# ------------------------------------------------------------------ data sheets
def load_data_sheet(path: str | Path) -> PlantDataSheet:
    """Read a plant data sheet (TOML, every value with its unit, as
    ``hydrofmu/data/appendix_plant.toml``); errors name file and key."""
    return data_sheet_from_table(read_toml(path, "plant data sheet"), str(path), Path(path).stem)


# ------------------------------------------------------------------ parameter sets
def _model_parameters(key: str, values: Mapping[str, Any], source: str,
                      base: Parameters | None = None) -> ParameterSet:
    cls = REGISTRY[key].model.Parameters
    if base is not None:  # values not given keep the base's
        values = {**_with_units(base), **values}
    return ParameterSet(key, cls.from_mapping(values, source=source))


def save_parameter_set(path: str | Path, parameter_set: ParameterSet) -> Path:
    return _write(path, {"model": parameter_set.model,
                         "parameters": _with_units(parameter_set.parameters)},
                  f"hydrofmu parameter set of {parameter_set.model}")


def load_parameter_set(path: str | Path) -> ParameterSet:
    table = read_toml(path, "parameter file")
    _refuse_data_sheet(table, path)
    reject_unknown_keys(table, {"model", "parameters"}, str(path))
    if "model" not in table:
        raise ParameterError(f"{path}: missing key 'model'")
    if table["model"] not in REGISTRY:
        raise ParameterError(f"{path}: model = {table['model']!r}: unknown model; expected one "
                             f"of {', '.join(REGISTRY)}")
    return _model_parameters(table["model"], table.get("parameters", {}),
                             f"{path} [parameters]")


# ------------------------------------------------------------------ plants
def plant_from_sheet(sheet: PlantDataSheet, conduit: str = "turbine_inelastic",
                     governor: str = "governor_mechanical", rotor: str = "rotor_isolated",
                     gate: float | None = None) -> Plant:
    """A plant of the given models, every parameter from the data sheet (``from_plant``)."""
    sets = {}
    for role, key in (("conduit", conduit), ("governor", governor), ("rotor", rotor)):
        if key not in REGISTRY:
            raise ParameterError(f"{role}: unknown model {key!r}")
        params = REGISTRY[key].model.Parameters.from_plant(sheet)
        if role == "governor" and gate is not None:
            params = type(params)(**{**params.as_dict(), "gate_0": gate})
        sets[role] = ParameterSet(key, params)
    return Plant(sheet.name, sheet, **sets)


def save_plant(path: str | Path, plant: Plant, comment: str | None = None) -> Path:
    """Write a plant file: the data sheet, each model with the parameters that do not follow
    from the data sheet, the operating point; ``comment`` (lines) heads the file."""
    table: dict[str, Any] = {"name": plant.name, "data_sheet": data_sheet_table(plant.data_sheet)}
    table["data_sheet"].pop("name", None)
    gate = plant.governor.parameters.as_dict().get("gate_0")
    for role in ROLES:
        parameter_set = getattr(plant, role)
        derived = REGISTRY[parameter_set.model].model.Parameters.from_plant(plant.data_sheet)
        own = {key: entry for key, entry in _with_units(parameter_set.parameters).items()
               if entry["value"] != getattr(derived, key)
               and not (role == "governor" and key == "gate_0")}  # the operating point's
        table[role] = {"model": parameter_set.model, **({"parameters": own} if own else {})}
    if gate is not None:
        table["operating_point"] = {"gate": {"value": gate, "unit": "pu"}}
    return _write(path, table, comment or f"hydrofmu plant: {plant.name}")


def _refuse_data_sheet(table: Mapping[str, Any], path: str | Path) -> None:
    """A data sheet given for a plant file or a parameter set: an error saying what to do."""
    if "data_sheet" in table or "model" in table or not {"generator", "turbine"} & set(table):
        return
    raise ParameterError(
        f"{path}: a plant data sheet, not a plant file: a plant file holds a data sheet as "
        "[data_sheet.generator], [data_sheet.turbine], ... and the plant's models as [conduit], "
        "[governor] and [rotor] (their parameters follow from the data sheet); give the "
        f"shipped plant 'appendix' ({PLANT_DIR / 'appendix.toml'}), or copy it and replace its "
        "[data_sheet.*] sections by this file's")


def find_plant(name_or_path: str | Path) -> Path:
    """A shipped plant by name (``appendix``), or a file by path (a parameter set or a plant
    file: whether it exists is for the reader to say). A name is a bare word: no folder."""
    return find_shipped(name_or_path, PLANT_DIR, "plant", "plants")


def load_plant_file(name_or_path: str | Path) -> Plant:
    """Read a plant file, or a shipped plant by name (:func:`find_plant`)."""
    path = find_plant(name_or_path)
    table = read_toml(path, "plant file")
    _refuse_data_sheet(table, path)
    reject_unknown_keys(table, {"name", "data_sheet", *ROLES, "operating_point"}, str(path))
    if "data_sheet" not in table:
        raise ParameterError(f"{path}: missing table [data_sheet]")
    name = str(table.get("name", Path(path).stem))
    sheet = data_sheet_from_table(table["data_sheet"], f"{path} [data_sheet]", name)
    gate = None
    if "operating_point" in table:
        point = table["operating_point"]
        if set(point) != {"gate"} or not isinstance(point["gate"], Mapping) or \
                point["gate"].get("unit") != "pu" or "value" not in point["gate"]:
            raise ParameterError(f"{path} [operating_point]: expected gate = "
                                 "{ value = <number>, unit = \"pu\" }")
        gate = point["gate"]["value"]
    defaults = {"conduit": "turbine_inelastic", "governor": "governor_mechanical",
                "rotor": "rotor_isolated"}
    sets = {}
    for role in ROLES:
        entry = table.get(role, {})
        reject_unknown_keys(entry, {"model", "parameters"}, f"{path} [{role}]")
        key = entry.get("model", defaults[role])
        source = f"{path} [{role}.parameters]"
        if key not in REGISTRY:
            raise ParameterError(f"{path} [{role}]: model = {key!r}: unknown model; expected "
                                 f"one of {', '.join(REGISTRY)}")
        try:
            base = REGISTRY[key].model.Parameters.from_plant(sheet)
        except ParameterError as error:
            raise ParameterError(f"{path} [{role}]: {error}") from None
        values = dict(entry.get("parameters", {}))
        if role == "governor" and gate is not None and "gate_0" in base.as_dict():
            values.setdefault("gate_0", {"value": gate, "unit": "pu"})
        sets[role] = _model_parameters(key, values, source, base)
    return Plant(name, sheet, **sets)


# ------------------------------------------------------------------ shipped plants
def appendix_unit() -> Plant:
    """The shipped plant ``appendix``: the Appendix plant whole, with its tunnel, surge chamber
    and penstock (Fig. 5, ``turbine_surge_tank``), the Fig. 13 governor with the Appendix
    settings and the rotor on an isolated load, at the rated gate of the data sheet."""
    return plant_from_sheet(appendix_plant(), "turbine_surge_tank", "governor_mechanical",
                            "rotor_isolated")


SHIPPED_PLANTS = {"appendix": (appendix_unit, """\
The paper's Appendix sample plant (hydrofmu/data/appendix_plant.toml) as one unit: tunnel,
surge chamber and penstock (Fig. 5), the Fig. 13 governor, the rotor on an isolated load, at
the rated gate. Written by tools/make_plants.py; the tests hold it to the data sheet.

  hydrofmu ssp appendix               an SSP package of the plant
  hydrofmu build --params appendix    its three FMUs, in fmus/appendix/

Every model parameter follows from [data_sheet]: for another plant, copy this file and change
its data sheet (any unit of a quantity: ft, ft3/s, ...). To set a parameter apart from the
data sheet, add it to the model's table, e.g. [conduit.parameters] Cs = { value = 150.0,
unit = "s" }; hydrofmu doc MODEL lists a model's parameters.""")}
"""Shipped plant name -> (the plant, the comment heading its file)."""


def write_shipped_plants(folder: str | Path = PLANT_DIR) -> list[Path]:
    """Write every shipped plant file (``<name>.toml``) into ``folder``."""
    return [save_plant(Path(folder) / f"{name}.toml", make(), comment)
            for name, (make, comment) in SHIPPED_PLANTS.items()]
