"""Hydro units from a PSS/E case's own records: each hydro turbine-governor record of the
``.dyr`` that hydrofmu reads (:mod:`hydrofmu.exchange.dyr`) becomes the unit whose FMU
``hydrofmu dyr`` builds from the same record, CON for CON; its operating point (the power,
and HYGOV4's machine base) comes from the case's power flow when the study runs.

A HYGOV record also gives the parameters of ANDES's HYGOV reading the same record (ANDES's
``.dyr`` reader takes R, r, Tr, Tf, Tg, VELM, GMAX, GMIN, TW as Tw, At, Dturb as Dt and qNL),
which ``--andes-models`` runs in the unit's place; with ``hygov_as = "andes"``, ANDES's HYGOV
and the FMU are given the parameters under which both have the same equations
(:func:`hydrofmu.grid.andes_hygov.andes_parameters`: the record's, but for Tr), and a HYGOV4
record (which ANDES does not read) is paired with ANDES's HYGOV4 in the same way
(:func:`hydrofmu.grid.andes_hygov4.andes_hygov4_parameters`: the record's as they are)."""
from __future__ import annotations

from pathlib import Path

from ..exchange.dyr import RECORD_CONS, DyrFile, DyrRecord, fmu_names
from ..params import ParameterError
from .units import FROM_CASE, HydroUnit, Machine, parse_machine

HYGOV_AS = ("pss/e", "andes")
"""how a HYGOV record becomes hydrofmu's HYGOV: PSS/E's meaning, or ANDES's"""

ANDES_READS = {"HYGOV": {"R": "R", "r": "r", "Tr": "Tr", "Tf": "Tf", "Tg": "Tg",
                         "VELM": "VELM", "GMAX": "GMAX", "GMIN": "GMIN", "Tw": "TW",
                         "At": "At", "Dt": "Dturb", "qNL": "qNL"}}
"""the hydro records ANDES's .dyr reader takes: each ANDES parameter and the CON it reads"""
ANDES_TWINS = ("HYGOV", "HYGOV4")
"""the hydro records ANDES has a model of, which ``hygov_as = "andes"`` pairs with it"""


def machine_of(record: DyrRecord) -> Machine:
    return Machine(record.bus, record.machine.strip())


def select_records(where: str, dyr_path: Path, dyr: DyrFile, selection) -> list[DyrRecord]:
    """The records ``dyr_units`` names: ``"all-hydro"``, a list of machines ``"BUS ID"``, or
    ``{ models = [...] }``."""
    records = dyr.records
    if selection == "all-hydro":
        return list(records)
    if isinstance(selection, dict) and set(selection) == {"models"} and \
            isinstance(selection["models"], list):
        models = [str(m).upper() for m in selection["models"]]
        unknown = [m for m in models if m not in RECORD_CONS]
        if unknown:
            raise ParameterError(f"{where}: dyr_units.models: {unknown[0]!r} is not a hydro "
                                 f"model hydrofmu reads; expected some of "
                                 f"{', '.join(RECORD_CONS)}")
        return [r for r in records if r.model in models]
    if isinstance(selection, list) and selection:
        by_machine = {machine_of(r): r for r in records}
        chosen = []
        for i, entry in enumerate(selection):
            machine = parse_machine(f"{where}: dyr_units[{i}]", entry)
            if machine not in by_machine:
                known = ", ".join(f"{m} ({r.model})" for m, r in by_machine.items())
                raise ParameterError(f"{where}: dyr_units[{i}] = {entry!r}: no hydro record "
                                     f"of that machine in {dyr_path}; its hydro records: "
                                     f"{known or 'none'}")
            chosen.append(by_machine[machine])
        return chosen
    raise ParameterError(f"{where}: dyr_units = {selection!r}: expected \"all-hydro\", a list "
                         "of machines [\"BUS ID\", ...] or { models = [\"HYGOV\", ...] }")


def record_unit(record: DyrRecord, hygov_as: str) -> HydroUnit:
    """The unit of one record: its FMU's model and parameters (the operating point left to
    the power flow), and, for a record ANDES also reads, the ANDES parameters it stands for."""
    parameter_set, = record.parameter_sets
    key = parameter_set.model
    values = {k: v for k, v in parameter_set.parameters.as_dict().items()
              if k not in FROM_CASE}
    reads = ANDES_READS.get(record.model)
    matched = record.model in ANDES_TWINS and hygov_as == "andes"
    return HydroUnit(
        name=fmu_names(record)[0].removesuffix(".fmu"), generator=machine_of(record),
        components={key: key}, parameters={key: values},
        andes_hygov=({name: record.cons[con] for name, con in reads.items()}
                     if reads and not matched else None),
        hygov_from_andes=False, matched_record=values if matched else None,
        matched_model=record.model if matched else "",
        record=f"{record.model} at line {record.line}")
