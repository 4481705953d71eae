"""Grid studies: hydrofmu plants as the turbine-governors of generators in an ANDES grid (TOML).

A grid study names an ANDES case, the generators whose turbine-governor a hydrofmu plant
replaces, each plant's FMUs and parameters, ANDES's own disturbances and the run::

    name = "kundur_hydro"
    description = "Kundur's two-area system, generator 3 a hydro plant; generator 2 trips"
    case = "kundur/kundur_full.xlsx"  # a case shipped with ANDES, or a file beside the study
    stop_time = 20.0                  # s
    step = 0.005                      # communication step, s; ANDES's fixed time step too
    remove = [{ device = "Toggle", idx = 1 }]   # devices of the case left out (its own event)

    [[units]]                 # one hydrofmu plant; the generator's governor is left out
    name = "hydro3"
    generator = 3             # ANDES idx of the synchronous generator
    components = { governor = "governor_mechanical", turbine = "turbine_surge_tank" }
    [units.parameters.governor]
    Rt = 0.45

    [[events]]                # an ANDES event device, its fields named as ANDES names them
    device = "Toggle"
    model = "GENROU"
    dev = 2
    t = 1.0

A PSS/E case is named by its files instead of ``case``: ``raw = "case.raw"`` (the power flow)
and ``dyr = "case.dyr"`` (its dynamic records), beside the study or shipped with ANDES, which
reads them. ``dyr_units`` makes hydro units of the ``.dyr``'s own records, each the FMU that
``hydrofmu dyr`` builds from the same record, CON for CON, started at its generator's
power-flow power on its machine base::

    dyr_units = "all-hydro"          # every hydro record hydrofmu reads; or a list of
                                     # machines ["1232 H", ...] (bus and machine id), or
                                     # { models = ["HYGOV"] }
    hygov_as = "pss/e"               # or "andes": see below
    remove_models = ["REGCA1"]       # every device of these ANDES models left out

A ``[[units]]`` table naming the generator of one of those records (``generator = "1232 H"``)
takes its place: a detailed plant started at that generator's power. ``hygov_as = "andes"``
pairs each HYGOV record's FMU with an ANDES HYGOV of the same equations for ``--andes-models``:
ANDES's HYGOV has no Tr and runs Tw and Dt on the system base, so ANDES is given Tw and Dt
divided by Sn/Sb and the FMU the record's parameters with Tr = (Sn/Sb) / r
(:mod:`hydrofmu.grid.andes_hygov`): a validation of the FMUs on the same case. A HYGOV4
record is paired with ANDES's HYGOV4 so too (:mod:`hydrofmu.grid.andes_hygov4`).

A unit is a governor and a turbine-conduit model (wired by port name: ``gate``), or one
governor-turbine model (``hygov``); ``plant = "FILE"`` takes the components and parameters
of a plant file (its rotor is ANDES's generator and is left out). ``andes_hygov = { R = ...,
... }`` instead of components makes the unit hydrofmu's HYGOV with the parameters under which
it has the equations of ANDES's HYGOV with these (:mod:`hydrofmu.grid.andes_hygov`), so a
study can be run once with the FMU and once with ANDES's own model.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ..params import ParameterError
from ..exchange.toml import find_shipped, read_toml, reject_unknown_keys
from ..registry import REGISTRY
from .units import FROM_CASE, HydroUnit, Machine, parse_machine

GRID_STUDY_DIR = Path(__file__).resolve().parent / "studies"
"""The shipped grid studies (``hydrofmu grid NAME``)."""

EVENT_DEVICES = ("Toggle", "Alter", "Fault")
"""ANDES's event devices: a generator or line trip (Toggle), a changed value such as a load
(Alter), a bus fault (Fault)."""


@dataclass(frozen=True)
class GridStudy:
    name: str
    description: str
    case: str
    """an ANDES case: a path, or a name under ANDES's ``cases`` folder (a PSS/E case: its .raw)"""
    stop_time: float
    step: float
    units: tuple[HydroUnit, ...]
    events: tuple[dict[str, Any], ...] = ()
    """ANDES event devices: ``device`` (Toggle, Alter, Fault) and the device's fields"""
    remove: tuple[tuple[str, int | str], ...] = ()
    """(ANDES model, idx) of the case's devices to leave out"""
    source: str = ""
    dyr: str = ""
    """a PSS/E case's dynamic records (.dyr), read by ANDES with the .raw of ``case``"""
    remove_models: tuple[str, ...] = ()
    """ANDES models whose every device is left out"""


def find_grid_study(name_or_path: str | Path) -> Path:
    """A shipped grid study by name, or a study file by path."""
    return find_shipped(name_or_path, GRID_STUDY_DIR, "grid study", "grid studies")


def _number(where: str, value, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{where} = {value!r}: expected a number")
    if positive and not value > 0:
        raise ParameterError(f"{where} = {value!r}: expected a number > 0")
    return float(value)


def _idx(where: str, value) -> int | str:
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        raise ParameterError(f"{where} = {value!r}: expected an ANDES idx (a whole number or "
                             "a name, as in the case file)")
    return value


def _generator(where: str, value, psse: bool) -> int | str | Machine:
    """A unit's generator: in a PSS/E case a machine ``"BUS ID"``, else an ANDES idx."""
    return parse_machine(where, value) if psse else _idx(where, value)


def _components(where: str, entry: Mapping[str, Any], source: Path
                ) -> tuple[dict[str, str], dict[str, dict[str, float]]]:
    """The unit's components and parameters: given, or from its plant file."""
    components: dict[str, str] = {}
    parameters: dict[str, dict[str, float]] = {}
    if "plant" in entry:
        from ..exchange.parameter_files import load_plant_file

        beside = source.parent / str(entry["plant"])  # a file beside the study, or shipped
        plant = load_plant_file(beside if beside.exists() else str(entry["plant"]))
        for role, parameter_set in plant.components().items():
            if role == "rotor":  # the grid's generator is the rotor
                continue
            components[role] = parameter_set.model
            parameters[role] = parameter_set.parameters.as_dict()
    given = entry.get("components", {})
    if not isinstance(given, dict):
        raise ParameterError(f"{where}: components = {given!r}: expected a table "
                             "{ name = \"model key\", ... }")
    for name, key in given.items():
        if key not in REGISTRY:
            raise ParameterError(f"{where}: components.{name} = {key!r}: not a model; "
                                 f"models: {', '.join(REGISTRY)}")
        components[name] = key
    if not components:
        raise ParameterError(f"{where}: no components: give components, plant or andes_hygov")
    values = entry.get("parameters", {})
    if not isinstance(values, dict):
        raise ParameterError(f"{where}: parameters = {values!r}: expected "
                             "[units.parameters.COMPONENT] tables")
    for name, table in values.items():
        if name not in components:
            raise ParameterError(f"{where}: [units.parameters.{name}]: no component {name!r}")
        if not isinstance(table, dict):
            raise ParameterError(f"{where}: parameters.{name} = {table!r}: expected a table")
        model = REGISTRY[components[name]].model
        known = [f.name for f, _ in model.Parameters.fields()]
        for key, value in table.items():
            if key not in known:
                raise ParameterError(f"{where}: parameters.{name}.{key}: not a parameter of "
                                     f"{model.__name__}; expected one of {', '.join(known)}")
            parameters.setdefault(name, {})[key] = _number(
                f"{where}: parameters.{name}.{key}", value)
    for name, table in parameters.items():
        cls = REGISTRY[components[name]].model.Parameters
        fixed = sorted(set(table) & set(FROM_CASE))
        if fixed and "plant" not in entry:
            raise ParameterError(f"{where}: parameters.{name}.{fixed[0]}: the operating point "
                                 "comes from the power flow (the generator's power); leave it "
                                 "out")
        table = {k: v for k, v in table.items() if k not in FROM_CASE}
        parameters[name] = table
        # checked at a gate the governor can hold; the power flow sets the real one at run
        point = {"gate_0": table.get("GMIN", cls().GMIN)} if "gate_0" in _fields(cls) else {}
        try:
            cls(**table, **point)
        except (ParameterError, TypeError) as error:
            raise ParameterError(f"{where}: parameters.{name}: {error}") from None
    return components, parameters


def _fields(cls) -> set[str]:
    return {f.name for f, _ in cls.fields()}


def _check_unit_ports(where: str, components: Mapping[str, str]) -> None:
    """One component gives ``mech_power``; none is a rotor (ANDES's generator is the rotor)."""
    producers = [name for name, key in components.items()
                 if "mech_power" in {p.name for p in REGISTRY[key].model.outputs}]
    if len(producers) != 1:
        raise ParameterError(f"{where}: expected exactly one component with the output "
                             f"mech_power (the generator's mechanical power); found "
                             f"{len(producers)}" + (f": {', '.join(producers)}" if producers
                                                    else ""))
    for name, key in components.items():
        if "speed" in {p.name for p in REGISTRY[key].model.outputs}:
            raise ParameterError(f"{where}: components.{name} = {key!r} computes a speed: the "
                                 "generator in the grid is the unit's rotor; leave it out")


def _unit(where: str, entry, source: Path, names: set[str], psse: bool) -> HydroUnit:
    from .andes_hygov import ANDES_HYGOV_PARAMETERS

    if not isinstance(entry, dict):
        raise ParameterError(f"{where}: expected a [[units]] table")
    reject_unknown_keys(entry, {"name", "generator", "components", "parameters", "plant",
                                "andes_hygov"}, where)
    for key in ("name", "generator"):
        if key not in entry:
            raise ParameterError(f"{where}: missing key {key}")
    name = str(entry["name"])
    if not name.isidentifier() or name in names:
        raise ParameterError(f"{where}: name = {entry['name']!r}: expected a new name made of "
                             "letters, digits and _ (it prefixes the unit's columns)")
    generator = _generator(f"{where}: generator", entry["generator"], psse)
    if "andes_hygov" in entry:
        if set(entry) & {"components", "plant", "parameters"}:
            raise ParameterError(f"{where}: andes_hygov is a whole unit: give it without "
                                 "components, plant or parameters")
        table = entry["andes_hygov"]
        if not isinstance(table, dict):
            raise ParameterError(f"{where}: andes_hygov = {table!r}: expected a table")
        reject_unknown_keys(table, ANDES_HYGOV_PARAMETERS, f"{where}: andes_hygov")
        values = {key: _number(f"{where}: andes_hygov.{key}", value)
                  for key, value in table.items()}
        return HydroUnit(name, generator, {"hygov": "hygov"}, andes_hygov=values)
    components, parameters = _components(where, entry, source)
    _check_unit_ports(where, components)
    return HydroUnit(name, generator, components, parameters)


def _event(where: str, entry, stop_time: float) -> dict[str, Any]:
    if not isinstance(entry, dict) or "device" not in entry:
        raise ParameterError(f"{where}: expected an [[events]] table with device = one of "
                             f"{', '.join(EVENT_DEVICES)} and that device's fields")
    if entry["device"] not in EVENT_DEVICES:
        raise ParameterError(f"{where}: device = {entry['device']!r}: expected one of "
                             f"{', '.join(EVENT_DEVICES)}")
    times = [key for key in ("t", "tf", "tc") if key in entry]
    if not times:
        raise ParameterError(f"{where}: no time: a {entry['device']} needs "
                             + ("tf (fault) and tc (cleared)" if entry["device"] == "Fault"
                                else "t"))
    for key in times:
        time = _number(f"{where}: {key}", entry[key])
        if not 0 <= time < stop_time:
            raise ParameterError(f"{where}: {key} = {time!r}: expected a time in "
                                 f"[0, {stop_time:g}) s, within the run")
    return dict(entry)


def _case_files(path: Path, table: Mapping[str, Any]) -> tuple[str, str]:
    """(case, dyr): an ANDES case, or a PSS/E case's .raw and .dyr; a file beside the study,
    or one shipped with ANDES (checked when the study runs)."""
    def beside(name: str) -> str:
        there = path.parent / name
        return str(there) if there.exists() else name

    given = [key for key in ("case", "raw") if key in table]
    if len(given) != 1:
        raise ParameterError(f"{path}: expected case = \"FILE\" (an ANDES case) or raw = "
                             "\"FILE.raw\" with dyr = \"FILE.dyr\" (a PSS/E case)"
                             + (", not both" if len(given) > 1 else ""))
    if "dyr" in table and "raw" not in table:
        raise ParameterError(f"{path}: dyr goes with raw (a PSS/E case), not with case")
    case = beside(str(table[given[0]]))
    return case, beside(str(table["dyr"])) if "dyr" in table else ""


def _dyr_units(path: Path, table: Mapping[str, Any], dyr: str) -> list[HydroUnit]:
    from ..exchange.dyr import read_dyr_file
    from .andes_files import shipped_file
    from .dyr_units import HYGOV_AS, record_unit, select_records

    hygov_as = table.get("hygov_as", "pss/e")
    if hygov_as not in HYGOV_AS:
        raise ParameterError(f"{path}: hygov_as = {hygov_as!r}: expected one of "
                             f"{', '.join(HYGOV_AS)}")
    if "dyr_units" not in table:
        if "hygov_as" in table:
            raise ParameterError(f"{path}: hygov_as without dyr_units: it says how the .dyr's "
                                 "HYGOV and HYGOV4 records become units")
        return []
    if not dyr:
        raise ParameterError(f"{path}: dyr_units needs a PSS/E case: raw = \"FILE.raw\" and "
                             "dyr = \"FILE.dyr\"")
    dyr_path = Path(shipped_file(dyr, f"{path}: dyr"))
    records = select_records(f"{path}", dyr_path, read_dyr_file(dyr_path), table["dyr_units"])
    if not records:
        raise ParameterError(f"{path}: dyr_units = {table['dyr_units']!r}: no hydro record of "
                             f"{dyr_path} is chosen")
    return [record_unit(record, hygov_as) for record in records]


def load_grid_study(name_or_path: str | Path) -> GridStudy:
    """Read and check a grid study; errors name the file and the key. ANDES is not needed
    here (but to find a case file shipped with it): the case and the devices are checked when
    the study runs."""
    path = find_grid_study(name_or_path)
    table = read_toml(path, "grid study")
    reject_unknown_keys(table, {"name", "description", "case", "raw", "dyr", "dyr_units",
                                "hygov_as", "stop_time", "step", "units", "events", "remove",
                                "remove_models"}, str(path))
    for key in ("stop_time", "step"):
        if key not in table:
            raise ParameterError(f"{path}: missing key {key}")
    case, dyr = _case_files(path, table)
    stop_time = _number(f"{path}: stop_time", table["stop_time"], positive=True)
    step = _number(f"{path}: step", table["step"], positive=True)
    if abs(round(stop_time / step) * step - stop_time) > 1e-9 * stop_time:
        raise ParameterError(f"{path}: stop_time = {stop_time:g} s is not a whole number of "
                             f"steps of {step:g} s")
    from_records = _dyr_units(path, table, dyr)
    listed = table.get("units", [])
    if not isinstance(listed, list) or not (listed or from_records):
        raise ParameterError(f"{path}: units: expected one or more [[units]] tables"
                             + (", or dyr_units" if dyr else ""))
    units: list[HydroUnit] = []
    for i, entry in enumerate(listed):
        units.append(_unit(f"{path}: units[{i}]", entry, path,
                           {u.name for u in units + from_records}, psse="raw" in table))
    generators = [u.generator for u in units]
    if len(set(generators)) != len(generators):
        raise ParameterError(f"{path}: units: a generator is named twice: "
                             f"{', '.join(map(str, generators))}")
    # a [[units]] table on the generator of a record takes that record's place (a detailed plant)
    units = [u for u in from_records if u.generator not in generators] + units
    events = table.get("events", [])
    if not isinstance(events, list):
        raise ParameterError(f"{path}: events: expected [[events]] tables")
    remove = []
    for i, entry in enumerate(table.get("remove", [])):
        where = f"{path}: remove[{i}]"
        if not isinstance(entry, dict) or set(entry) != {"device", "idx"}:
            raise ParameterError(f"{where}: expected {{ device = \"ANDES model\", idx = ... }}")
        remove.append((str(entry["device"]), _idx(f"{where}: idx", entry["idx"])))
    remove_models = table.get("remove_models", [])
    if not isinstance(remove_models, list) or not all(isinstance(m, str) for m in remove_models):
        raise ParameterError(f"{path}: remove_models = {remove_models!r}: expected a list of "
                             "ANDES model names")
    return GridStudy(
        name=str(table.get("name", path.stem)), description=str(table.get("description", "")),
        case=case, stop_time=stop_time, step=step, units=tuple(units), remove=tuple(remove),
        source=str(path), dyr=dyr, remove_models=tuple(remove_models),
        events=tuple(_event(f"{path}: events[{i}]", e, stop_time)
                     for i, e in enumerate(events)))
