"""The ordered registry of models: one entry drives the FMU build, the docs and the CLI."""
from __future__ import annotations

from dataclasses import dataclass

from .models.base import Model
from .models.conduits.characteristics import Characteristics
from .models.governors.enhanced import EnhancedGovernor
from .models.governors.mechanical import MechanicalHydraulicGovernor
from .models.utility.hygov import Hygov
from .models.utility.hygov4 import Hygov4
from .models.utility.ieeeg2 import Ieeeg2
from .models.utility.ieeeg3 import Ieeeg3
from .models.utility.ieeeg3_turbine import Ieeeg3Turbine
from .models.conduits.linear_turbine import ClassicalLinearTurbine, LinearTurbine
from .models.conduits.penstocks import penstock_family
from .models.governors.pid import PIDGovernor
from .models.utility.pidgov import Pidgov
from .models.governors.proportional import ProportionalGovernor
from .models.machines.rotor import RotorIsolatedLoad
from .models.conduits.surge_tank import SurgeTankTurbine
from .models.conduits.surge_tank_elastic import SurgeTankElasticTurbine
from .models.conduits.travelling_wave import TravellingWaveTurbine
from .models.conduits.turbine import InelasticTurbine
from .models.utility.wehgov import Wehgov
from .models.utility.wpidhy import Wpidhy


@dataclass(frozen=True)
class Entry:
    key: str
    """name on the command line and in scenario files"""
    model: type[Model]
    identifier: str
    """FMI model identifier and FMU file name"""
    summary: str


def _penstocks(n: int, kind: str) -> str:
    """``1 elastic penstock and turbine``, ``2 elastic penstocks and turbines``."""
    return (f"1 {kind} penstock and turbine" if n == 1
            else f"{n} {kind} penstocks and turbines")


REGISTRY: dict[str, Entry] = {e.key: e for e in (
    Entry("turbine_inelastic", InelasticTurbine, "HydroTurbineInelastic",
          "Nonlinear turbine, inelastic water column (Fig. 2)"),
    Entry("turbine_linear", LinearTurbine, "HydroTurbineLinear",
          "Turbine linearised about its initial operating point (Fig. 3, eq. 7)"),
    Entry("turbine_linear_classical", ClassicalLinearTurbine, "HydroTurbineLinearClassical",
          "Classical linear turbine, ideal and lossless (eq. 8)"),
    Entry("turbine_ieeeg3", Ieeeg3Turbine, "HydroTurbineIEEEG3",
          "PSS/E IEEEG3's linearised turbine, coefficients A11..A23 fixed at every gate"),
    Entry("turbine_travelling_wave", TravellingWaveTurbine, "HydroTurbineTravellingWave",
          "Nonlinear turbine on an elastic penstock, travelling waves (Fig. 4)"),
    Entry("turbine_surge_tank", SurgeTankTurbine, "HydroTurbineSurgeTank",
          "Turbine, penstock, surge tank and tunnel, inelastic (Fig. 5)"),
    Entry("turbine_surge_tank_elastic", SurgeTankElasticTurbine,
          "HydroTurbineSurgeTankElastic",
          "Surge tank and tunnel inelastic, penstock elastic (Fig. 6)"),
    *(Entry(f"penstocks_inelastic_{n}", penstock_family(n, False),
            f"HydroPenstocksInelastic{n}",
            f"{_penstocks(n, 'inelastic')} from one tunnel (Fig. 8)")
      for n in range(1, 5)),
    *(Entry(f"penstocks_elastic_{n}", penstock_family(n, True), f"HydroPenstocksElastic{n}",
            f"{_penstocks(n, 'elastic')} from one elastic tunnel (Fig. 9)")
      for n in range(1, 5)),
    Entry("turbine_characteristics", Characteristics, "HydroTurbineCharacteristics",
          "Tunnel, surge chamber, penstock and turbine by the method of characteristics, "
          "with relief valve and jet deflector (Fig. 23)"),
    Entry("governor_mechanical", MechanicalHydraulicGovernor, "HydroGovernorMechanical",
          "Mechanical-hydraulic governor with transient droop (Fig. 13)"),
    Entry("governor_enhanced", EnhancedGovernor, "HydroGovernorEnhanced",
          "Enhanced governor: gate buffering, relief valve, jet deflector (Fig. 18)"),
    Entry("governor_pid", PIDGovernor, "HydroGovernorPID",
          "PI/PID governor with pilot and servo dynamics, droop on gate or power (Fig. 15)"),
    Entry("governor_proportional", ProportionalGovernor, "HydroGovernorProportional",
          "Proportional governor, for the analysis of Figs. 10-12 (sec. 3.0)"),
    Entry("hygov", Hygov, "HydroHYGOV",
          "PSS/E HYGOV governor-turbine, PSS/E parameters and meaning"),
    Entry("hygov4", Hygov4, "HydroHYGOV4",
          "PSLF hygov4 (CGMES GovHydro4) dashpot governor-turbine, Francis/Pelton form, PSLF "
          "parameters and meaning"),
    Entry("ieeeg2", Ieeeg2, "HydroIEEEG2",
          "PSS/E IEEEG2 (IEEE type 2) linear governor-turbine, PSS/E parameters and meaning"),
    Entry("pidgov", Pidgov, "HydroPIDGOV",
          "PSS/E PIDGOV PID governor-turbine, gate-power curve, PSS/E parameters and meaning"),
    Entry("wehgov", Wehgov, "HydroWEHGOV",
          "PSS/E WEHGOV (Woodward electric hydro) PID governor-turbine with flow and power "
          "tables, PSS/E parameters and meaning"),
    Entry("ieeeg3", Ieeeg3, "HydroIEEEG3",
          "PSS/E IEEEG3 (IEEE type 3) governor-turbine: pilot rate limits, non-windup gate, "
          "transient droop, turbine A11..A23; PSS/E parameters and meaning"),
    Entry("wpidhy", Wpidhy, "HydroWPIDHY",
          "PSS/E WPIDHY (Woodward PID hydro) governor-turbine, PSS/E parameters and meaning"),
    Entry("rotor_isolated", RotorIsolatedLoad, "RotorIsolatedLoad",
          "Rotor swing equation with an isolated, frequency-sensitive load"),
)}


def entry(key: str) -> Entry:
    """The registry entry of a model key; the error lists the known keys."""
    try:
        return REGISTRY[key]
    except KeyError:
        raise KeyError(f"unknown model {key!r}; known models: {', '.join(REGISTRY)}") from None
