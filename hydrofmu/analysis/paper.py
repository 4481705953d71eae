"""Reproduce the report: ``hydrofmu paper`` writes PNGs, a Markdown report putting hydrofmu's
numbers beside the paper's with the plant and governor of every figure
(:mod:`hydrofmu.analysis.report`), and a JSON file with every computed figure.

Frequency-domain figures come from :mod:`hydrofmu.analysis` (Figs. 11, 12, 14, 16, 17, 19,
Table 1, eq. 24); the time-domain figures (20-22, 24-28) are co-simulated with the built FMUs.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ..master.figures import FIGURES, run_figure, simulate_rejections, write_rejection_table
from ..exchange.atomic import atomic_path
from ..models.governors.mechanical import MechanicalHydraulicGovernorParameters
from .examples import CONTROLLERS, FIG16_RP, H, PAPER_FIG11, PAPER_TABLE1, TE, TW
from .frequency import TransferFunction, magnitude_phase, margins
from .report import report
from .transfer import classical_turbine, loop, pid, rotor, travelling_wave_turbine

W = np.logspace(-2, 1, 600)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(figure, path: Path) -> Path:
    with atomic_path(path) as temp:
        figure.savefig(temp, dpi=110, format="png")
    _plt().close(figure)
    return path


PHASE_STEP = 45.0
"""deg: the phase axis of a Bode plot ends on whole multiples of this"""
PHASE_CLEARANCE = 10.0
"""deg: at least this much room between the axis ends and the phases they must show"""


def phase_range(phases: list[np.ndarray], crossover_phases: list[float]) -> tuple[float, float]:
    """Phase axis of a Bode plot [deg]: from a little above the highest phase down to a bit
    below -180 deg and every phase at a gain crossover (or the lowest phase, if higher), in
    whole steps of PHASE_STEP. An unwrapped phase may run on to -1000 deg and more at high
    frequencies (the travelling wave's tanh); what matters for stability lies around -180 deg
    at the crossovers, so the curves beyond are clipped."""
    highest = max(float(p.max()) for p in phases)
    lowest = min(float(p.min()) for p in phases)
    needed = min([-180.0, *crossover_phases])
    top = PHASE_STEP * math.ceil((highest + PHASE_CLEARANCE) / PHASE_STEP)
    bottom = PHASE_STEP * max(math.floor((lowest - PHASE_CLEARANCE) / PHASE_STEP),
                              math.floor((needed - PHASE_CLEARANCE) / PHASE_STEP))
    return bottom, top


@dataclass(frozen=True)
class Bode:
    """A Bode plot of the report: its curves, and whether they are open loops (then their
    gain crossovers and phase margins are marked)."""

    title: str
    curves: dict[str, TransferFunction]
    loops: bool = False


def bode_plots() -> dict[str, Bode]:
    """The report's frequency-domain figures, by file name."""
    g = MechanicalHydraulicGovernorParameters()
    forward = lambda s: 1 / (g.Tg * s * (1 + g.Tp * s))  # noqa: E731
    feedback = lambda s: g.Rp + g.Rt * g.TR * s / (1 + g.TR * s)  # noqa: E731
    pi_controller = pid(*CONTROLLERS["PI"])
    return {
        "fig11": Bode("Fig. 11: open loop with proportional governor",
                      {f"K = {k}": loop(lambda s, k=k: k, classical_turbine(TW), rotor(H))
                       for k in PAPER_FIG11}, loops=True),
        "fig14": Bode("Fig. 14: governor of Fig. 13 (Appendix settings)",
                      {"forward g1": forward, "inverse feedback 1/h1": lambda s: 1 / feedback(s),
                       "closed g1 / (1 + g1 h1)":
                           lambda s: forward(s) / (1 + forward(s) * feedback(s))}),
        "fig16": Bode(f"Fig. 16: PI control (KP {CONTROLLERS['PI'][0]:g}, "
                      f"KI {CONTROLLERS['PI'][1]:g}, Rp {FIG16_RP:g})",
                      {"KP + KI/s": pi_controller, "1/Rp": lambda s: 1 / FIG16_RP + 0j,
                       "closed": lambda s: pi_controller(s) / (1 + FIG16_RP * pi_controller(s))}),
        "fig17": Bode("Fig. 17 and Table 1: governor loops, PI and PID",
                      {f"{c}, {h}": loop(pid(*CONTROLLERS[c]), classical_turbine(TW)
                                         if h == "lumped" else travelling_wave_turbine(TW, TE),
                                         rotor(H))
                       for c in ("PI", "PID") for h in ("lumped", "travelling wave")},
                      loops=True),
        "fig19": Bode(f"Fig. 19: dPm/dG, Tw = {TW:g} s, Te = {TE:g} s",
                      {"lumped (eq. 8)": classical_turbine(TW),
                       "travelling wave": travelling_wave_turbine(TW, TE)}),
    }


def bode_figure(bode: Bode):
    """The matplotlib figure of a Bode plot: magnitude [dB] and unwrapped phase [deg] over
    W, the phase axis limited by :func:`phase_range` (stated on the plot); for open loops,
    each gain crossover marked with its phase margin."""
    plt = _plt()
    figure, (mag_axis, phase_axis) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    phases, crossover_phases = [], []
    for label, tf in bode.curves.items():
        mag, phase = magnitude_phase(tf, W)
        phases.append(phase)
        found = margins(tf) if bode.loops else None
        if found is not None and found.crossovers:
            label += ": " + ", ".join(f"PM {pm:.1f} deg at {wc:.3f} rad/s" for wc, pm in
                                      zip(found.crossovers, found.phase_margins))
        line, = mag_axis.semilogx(W, 20.0 * np.log10(mag), label=label)
        phase_axis.semilogx(W, phase, color=line.get_color(), label=label)
        for wc, pm in zip(found.crossovers, found.phase_margins) if found else ():
            crossover_phases.append(pm - 180.0)
            for axis in (mag_axis, phase_axis):
                axis.axvline(wc, color=line.get_color(), linestyle=":", linewidth=0.8)
            phase_axis.plot([wc, wc], [-180.0, pm - 180.0], color=line.get_color(),
                            linewidth=2.5, solid_capstyle="butt")
    bottom, top = phase_range(phases, crossover_phases)
    phase_axis.set_ylim(bottom, top)
    phase_axis.set_yticks(np.arange(bottom, top + PHASE_STEP / 2, PHASE_STEP))
    clipped = any(p.min() < bottom or p.max() > top for p in phases)
    phase_axis.text(0.01, 0.03, f"phase shown from {bottom:g} to {top:g} deg"
                    + ("; the curves beyond are clipped" if clipped else ""),
                    transform=phase_axis.transAxes, fontsize=7)
    mag_axis.axhline(0.0, color="k", linewidth=0.6)
    phase_axis.axhline(-180.0, color="k", linewidth=0.6)
    mag_axis.set_ylabel("magnitude [dB]")
    phase_axis.set_ylabel("phase [deg]")
    phase_axis.set_xlabel("frequency [rad/s]")
    for axis in (mag_axis, phase_axis):
        axis.grid(True, which="both", alpha=0.3)
    mag_axis.legend(fontsize=7)
    if bode.loops:
        mag_axis.set_title("dotted: gain crossovers; bars on the phase: the phase margins",
                           fontsize=7)
    figure.suptitle(bode.title, fontsize=10)
    figure.tight_layout()
    return figure


def fig12_responses(gains=(2, 3, 4), stop=20.0) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Mechanical power after a unit step of electrical power in the loop of Fig. 10 (eq. 8
    turbine at G0 = 1, rotor 1/(2Hs), governor dG = -K dw), by integrating its ODEs."""
    times = np.linspace(0, stop, 801)
    out = {}
    for k in gains:
        def rhs(t, x, k=k):
            lag, dw = x  # turbine flow lag (T2 = Tw/2) and speed deviation
            gate = -k * dw
            power = 3 * lag - 2 * gate  # (1 - Tw s)/(1 + Tw s/2) at G0 = 1
            return ((gate - lag) / (TW / 2), (power - 1.0) / (2 * H))

        solution = solve_ivp(rhs, (0, stop), (0.0, 0.0), t_eval=times, rtol=1e-9, atol=1e-12)
        lag, dw = solution.y
        out[k] = (times, 3 * lag + 2 * k * dw)
    return out


def compute() -> dict:
    """Every frequency-domain number of the report, computed here."""
    results: dict = {"fig11": {}, "table1": {}, "eq24": []}
    for k in PAPER_FIG11:
        m = margins(loop(lambda s, k=k: k, classical_turbine(TW), rotor(H)))
        results["fig11"][k] = {"crossover": m.crossover, "phase_margin": m.phase_margin,
                               "paper": PAPER_FIG11[k]}
    for (controller, hydraulics), paper in PAPER_TABLE1.items():
        turbine = classical_turbine(TW) if hydraulics == "lumped" else \
            travelling_wave_turbine(TW, TE)
        m = margins(loop(pid(*CONTROLLERS[controller]), turbine, rotor(H)))
        results["table1"][f"{controller}, {hydraulics}"] = {
            "crossover": m.crossover, "phase_margin": m.phase_margin,
            "gain_margin_db": m.gain_margin_db, "paper": paper}
    for te_w in (0.05, 0.1, 0.2, 0.5, 1.0):
        s = 1j * te_w / TE
        exact = abs((TW / TE) * np.tanh(TE * s) - TW * s) / abs(TW * s)
        results["eq24"].append({"Te_w": te_w, "exact": float(exact), "estimate": te_w ** 2 / 3})
    return results


def reproduce(out_dir: str | Path = "out/paper", fmu_dir: str | Path | None = "fmus",
              written: Callable[[Path], None] | None = None) -> Path:
    """Write the PNGs, ``report.md`` and ``figures.json``; time-domain figures need the built
    FMUs in ``fmu_dir`` (None skips them). ``written`` is told of each PNG once it is whole.

    Ctrl-C keeps the PNGs written (each is whole) and raises a KeyboardInterrupt naming them;
    the report and figures.json, which need every figure, are then not written."""
    out = Path(out_dir)
    pngs: list[Path] = []

    def keep(path: Path) -> Path:
        pngs.append(path)
        if written is not None:
            written(path)
        return path

    try:
        results = compute()
        bodes = bode_plots()
        keep(_save(bode_figure(bodes["fig11"]), out / "fig11.png"))
        plt = _plt()
        figure, axis = plt.subplots(figsize=(8, 4))
        for k, (t, power) in fig12_responses().items():
            axis.plot(t, power, label=f"K = {k}")
        axis.set(xlabel="time [s]", ylabel="mechanical power / electrical power step",
                 title="Fig. 12: response to a step of electrical power")
        axis.grid(True, alpha=0.3)
        axis.legend()
        keep(_save(figure, out / "fig12.png"))
        for name in ("fig14", "fig16", "fig17", "fig19"):
            keep(_save(bode_figure(bodes[name]), out / f"{name}.png"))
        rejections = None
        if fmu_dir is not None:
            for name in FIGURES:
                keep(run_figure(name, fmu_dir, out)[1])
            rejections = simulate_rejections(fmu_dir, out / "rejections")
            write_rejection_table(rejections, out / "rejections")
    except KeyboardInterrupt:
        names = ", ".join(p.stem for p in pngs)
        raise KeyboardInterrupt(f"{len(pngs)} figures written in {out}"
                                + (f" ({names})" if names else "")
                                + "; report.md and figures.json not written") from None
    with atomic_path(out / "figures.json") as temp:
        temp.write_text(json.dumps(results, indent=2, default=float) + "\n")
    with atomic_path(out / "report.md") as temp:
        temp.write_text(report(results, pngs, rejections))
    return out / "report.md"
