"""The units of a grid study: a hydrofmu plant on one generator, which a PSS/E case names by
its bus and machine id."""
from __future__ import annotations

from dataclasses import dataclass, field

from ..params import ParameterError

FROM_CASE = ("gate_0", "Pm_0", "MBASE")
"""Parameters a unit takes from the case: the governor's initial gate or the governor-turbine's
initial power, from the power flow, and HYGOV4's machine base, the generator's rating."""


@dataclass(frozen=True)
class Machine:
    """A generator of a PSS/E case by its bus number and machine id (ANDES names its devices
    itself): ``"1232 H"`` in a study."""
    bus: int
    id: str

    def __str__(self) -> str:
        return f"{self.bus} {self.id}"


@dataclass(frozen=True)
class HydroUnit:
    """A hydrofmu plant driving one generator's mechanical power."""
    name: str
    generator: int | str | Machine
    """the ANDES idx of the synchronous generator, or its machine in a PSS/E case"""
    components: dict[str, str]
    """component name -> model key (wired by port name)"""
    parameters: dict[str, dict[str, float]] = field(default_factory=dict)
    andes_hygov: dict[str, float] | None = None
    """the ANDES HYGOV parameters (machine base) this unit is compared with, if any: with
    ``--andes-models`` ANDES's own HYGOV with these runs in its place"""
    hygov_from_andes: bool = True
    """with ``andes_hygov``: the FMU takes the parameters under which it has ANDES's equations
    (not ``parameters``)"""
    matched_record: dict[str, float] | None = None
    """a record's parameters (its model's meaning) that ANDES's model of the same name is made
    to have on this unit's machine (``hygov_as = "andes"``): with ``--andes-models`` ANDES's
    model runs in the unit's place with the parameters under which both have the same
    equations (:mod:`~hydrofmu.grid.andes_hygov`, :mod:`~hydrofmu.grid.andes_hygov4`)"""
    matched_model: str = ""
    """the ANDES model of ``matched_record``: HYGOV or HYGOV4"""
    record: str = ""
    """the .dyr record it comes from (``HYGOV at line 55``), if any"""


def parse_machine(where: str, value) -> Machine:
    """``"1232 H"``: a bus number and a machine id."""
    parts = value.split() if isinstance(value, str) else []
    if len(parts) != 2 or not parts[0].isdigit():
        raise ParameterError(f"{where} = {value!r}: expected a machine of the .dyr as "
                             "\"BUS ID\" (its bus number and machine id, e.g. \"1232 H\")")
    return Machine(int(parts[0]), parts[1])
