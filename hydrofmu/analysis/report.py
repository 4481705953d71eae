"""The Markdown report of ``hydrofmu paper``: hydrofmu's numbers beside the paper's, and the
plant and governor settings every figure was computed with.

The settings are generated from what the figures use (the frequency-domain constants of
:mod:`hydrofmu.analysis.paper`, the scenarios and the models' parameter defaults and
metadata), so they cannot drift from the runs.
"""
from __future__ import annotations

import math
from pathlib import Path

from ..master.figures import (FIGURES, REJECTION_COLUMNS, Rejection, figure_scenarios,
                               rejection_cells)
from ..master.scenario import Scenario
from ..models.governors.mechanical import MechanicalHydraulicGovernorParameters
from ..models.governors.pid import PIDGovernorParameters
from ..params import Parameters
from ..registry import REGISTRY
from .examples import CONTROLLERS, FIG16_RP, H, PAPER_FIG11, TE, TW

PAPER_REJECTIONS = {
    "fig25": "Total gate closure of the Appendix plant. Near closure the inelastic "
             "simulations of scroll-case head and penstock flow no longer apply (replaced by a "
             "steady-state penstock); surge chamber levels and tunnel flows are not affected, "
             "nor is frequency control, turbine power being practically zero at such small "
             "gates.",
    "fig26": "Buffered closing once the gate is below 0.15 pu: overpressures and pressure "
             "pulsations significantly reduced, at the expense of a larger overspeed.",
    "fig27": "Relief valve with a -0.01 closing rate: both overpressures and overspeed "
             "significantly improved.",
    "fig28": "Jet deflector with a -0.5 closing rate; the gate closing rate reduced to a tenth "
             "of Fig. 25's, reducing overpressures, while the jet deflector manages to control "
             "speed.",
}
"""What the paper's sec. 4.4 says of each total load rejection (it gives no values)"""


def _value(value: float, unit: str) -> str:
    return f"{value:.4g}" + ("" if unit == "1" else f" {unit}")


def parameter_text(parameters: Parameters, given: set[str] = frozenset(),
                   only: tuple[str, ...] | None = None) -> str:
    """``name = value unit`` of every parameter (or those in ``only``), units from the
    metadata; those in ``given`` (set by a scenario) in bold."""
    cells = []
    for f, info in parameters.fields():
        if only is not None and f.name not in only:
            continue
        text = f"{f.name} = {_value(getattr(parameters, f.name), info.unit)}"
        cells.append(f"**{text}**" if f.name in given else text)
    return ", ".join(cells)


def _gains(kp: float, ki: float, kd: float) -> str:
    """A PI or PID controller's gains, units from the Fig. 15 governor's metadata."""
    units = {f.name: info.unit for f, info in PIDGovernorParameters.fields()}
    return ", ".join(f"{name} = {_value(value, units[name])}" for name, value in
                     (("KP", kp), ("KI", ki), ("KD", kd)) if value or name != "KD")


def scenario_text(scenario: Scenario) -> list[str]:
    """One line per component: its model, the figure it implements, its parameters and the
    initial values the scenario gives its undriven inputs."""
    lines = []
    for name, key in scenario.components.items():
        model = REGISTRY[key].model
        given = scenario.parameters.get(name, {})
        inputs = scenario.inputs.get(name, {})
        units = {port.name: port.unit for port in model.inputs}
        lines.append(f"  - {name}: `{key}`, {model.figure}: "
                     + parameter_text(model.Parameters(**given), set(given))
                     + "".join(f"; initial input **{port} = {_value(value, units[port])}**"
                               for port, value in inputs.items()))
    return lines


def frequency_domain_settings() -> list[str]:
    """The ideal plant and governor settings of Figs. 11-19 and Table 1."""
    gains = ", ".join(f"{k:g}" for k in PAPER_FIG11)
    pid = {c: _gains(*values) for c, values in CONTROLLERS.items()}
    governor = parameter_text(MechanicalHydraulicGovernorParameters(),
                              only=("Rp", "Rt", "TR", "Tp", "Tg"))
    return [
        f"- Figs. 11-12: proportional governor K = {gains} (Fig. 10); ideal turbine of eq. 8 "
        f"at G0 = 1 with Tw = {TW:g} s; rotor 1/(2 H s) with H = {H:g} s, no damping.",
        f"- Fig. 14: the Fig. 13 governor, unsaturated, at the Appendix settings: "
        f"{governor}.",
        f"- Fig. 16: PI controller {pid['PI']}, permanent droop "
        + parameter_text(MechanicalHydraulicGovernorParameters(Rp=FIG16_RP), only=("Rp",))
        + ".",
        f"- Fig. 17 and Table 1: PI {pid['PI']}; PID {pid['PID']}; no permanent droop in the "
        f"loop (Fig. 10); ideal turbine at G0 = 1 with Tw = {TW:g} s, lumped (eq. 8) or with "
        f"travelling waves (Te = {TE:g} s, exact tanh); H = {H:g} s.",
        f"- Fig. 19: ideal turbine at G0 = 1, Tw = {TW:g} s, lumped (eq. 8) and with "
        f"travelling waves, Te = {TE:g} s.",
    ]


def time_domain_settings() -> list[str]:
    """Every time-domain figure's scenarios with every component's parameters."""
    lines = []
    for name, figure in FIGURES.items():
        lines.append(f"- {figure.title}"
                     + (" (both start at the same mechanical power: the second's initial "
                        "gate gate_0 is solved for the first's)"
                        if figure.same_initial_power else ""))
        for label, scenario in figure_scenarios(name).items():
            lines.append(f"  - {label or 'run'}: scenario `{scenario.name}`")
            lines += ["  " + line for line in scenario_text(scenario)]
    return lines


def rejection_lines(rejections: list[Rejection]) -> list[str]:
    """The Figs. 25-28 table: our figures, their change against Fig. 25, the paper's words."""
    reference = next(r for r in rejections if r.figure == "fig25")
    lines = ["| figure | devices | " + " | ".join(REJECTION_COLUMNS)
             + " | against Fig. 25 | the paper (sec. 4.4) |",
             "|---" * (4 + len(REJECTION_COLUMNS)) + "|"]
    for r in rejections:
        if r is reference:
            against = "(the reference)"
        else:
            speed = r.figures["peak_overspeed"] - reference.figures["peak_overspeed"]
            head = r.figures["peak_head"] - reference.figures["peak_head"]
            bound = ">= " if math.isnan(r.figures["time_of_peak_head"]) else ""
            against = f"overspeed {speed:+.4f} pu, peak head {bound}{head:+.4f} pu"
        lines.append(f"| {r.figure} | {r.devices} | " + " | ".join(rejection_cells(r))
                     + f" | {against} | {PAPER_REJECTIONS[r.figure]} |")
    return lines


def report(results: dict, pngs: list[Path], rejections: list[Rejection] | None) -> str:
    """The Markdown report; the time-domain parts when the rejections were run."""
    lines = ["# hydrofmu reproduction of the IEEE WG report (1992)", "",
             f"## Figs. 11-12: proportional governor, Tw = {TW:g} s, H = {H:g} s", "",
             "| K | crossover, paper [rad/s] | hydrofmu | phase margin, paper [deg] | hydrofmu |",
             "|---|---|---|---|---|"]
    for k, r in results["fig11"].items():
        lines.append(f"| {k} | {r['paper'][0]} | {r['crossover']:.3f} | {r['paper'][1]} | "
                     f"{r['phase_margin']:.1f} |")
    lines += ["", f"## Table 1: governor loop stability, H = {H:g} s, Tw = {TW:g} s, "
              f"Te = {TE:g} s", "",
              "| controller, hydraulics | crossover, paper [rad/s] | hydrofmu | "
              "phase margin, paper [deg] | hydrofmu | gain margin [dB] |",
              "|---|---|---|---|---|---|"]
    for name, r in results["table1"].items():
        paper_w = "unreadable in the scan" if r["paper"][0] is None else r["paper"][0]
        gm = "-" if r["gain_margin_db"] is None else f"{r['gain_margin_db']:.1f}"
        lines.append(f"| {name} | {paper_w} | {r['crossover']:.3f} | {r['paper'][1]} | "
                     f"{r['phase_margin']:.1f} | {gm} |")
    lines += ["", "## Eq. 24: error of ignoring travelling waves, ~ Te^2 w^2 / 3", "",
              "| Te w | exact relative error | estimate |", "|---|---|---|"]
    for r in results["eq24"]:
        lines.append(f"| {r['Te_w']} | {r['exact']:.5f} | {r['estimate']:.5f} |")
    if rejections is not None:
        stop = max(r.stop_time for r in rejections)
        lines += ["", "## Figs. 25-28: total load rejection", "",
                  "The paper gives no values for these figures, only the statements quoted "
                  "beside ours. A peak or minimum that falls on the last sample is not "
                  f"reached by the end of the run (t = {stop:g} s, as the paper's figures): "
                  "the value is then a bound (>=, <=).", "", *rejection_lines(rejections)]
    lines += ["", "## Plants and governors of each figure", "",
              "Frequency domain (the paper's ideal examples, sec. 3.0 and 4.1):", "",
              *frequency_domain_settings()]
    if rejections is not None:
        lines += ["", "Time domain (co-simulated FMUs; every parameter of every component, in "
                  "bold those the scenario sets, the others the model's defaults: the "
                  "Appendix plant):", "", *time_domain_settings()]
    lines += ["", "## Figures", ""] + [f"![{p.stem}]({p.name})" for p in pngs]
    return "\n".join(lines) + "\n"
