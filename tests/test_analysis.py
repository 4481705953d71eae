"""Small-signal analysis against the paper's numbers, eq. 24, the nonlinear models and the
FMUs."""
from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydrofmu.analysis.frequency import margins
from hydrofmu.analysis.linearize import state_space
from hydrofmu.analysis.transfer import (classical_turbine, governor_speed_to_gate, loop, pid,
                                        rotor, travelling_wave_turbine, turbine_gate_to_power)
from hydrofmu.master.cosim import CoSimulation
from hydrofmu.registry import REGISTRY

TW, H, TE = 2.0, 4.0, 1.0  # the paper's examples (sec. 3.0, Table 1)


@pytest.mark.parametrize("K, crossover, margin", [(2, 0.28, 45.8), (3, 0.47, 22.2),
                                                   (4, 0.71, 0.0)])
def test_figs_11_12_proportional_governor(K, crossover, margin):
    """Fig. 11's labels. The phase margins agree to the printed decimal; the crossovers come
    out 0.275, 0.464, 0.707 rad/s against the printed 0.28, 0.47, 0.71, within 0.01 rad/s (the
    printed 0.47 is not 0.464 rounded, but the printed 22.2 deg is the margin at 0.464:
    at 0.47 it would be 21.6 deg)."""
    m = margins(loop(lambda s: K, classical_turbine(TW), rotor(H)))
    assert len(m.crossovers) == 1
    assert m.crossover == pytest.approx(crossover, abs=0.01)
    assert round(m.phase_margin, 1) == pytest.approx(margin, abs=0.051)


@pytest.mark.parametrize("gains, turbine, margin", [
    ((2.0, 0.25, 0.0), "lumped", 19.5), ((2.0, 0.25, 0.0), "travelling", 18.1),
    ((3.2, 0.48, 2.13), "lumped", 20.0), ((3.2, 0.48, 2.13), "travelling", 13.8)])
def test_table_1_phase_margins(gains, turbine, margin):
    """Table 1: H 4 s, Tw 2 s, Te 1 s, PI and PID (no permanent droop in the loop, as in
    Fig. 10), lumped (eq. 8) and travelling-wave (exact tanh) hydraulics."""
    hydraulics = classical_turbine(TW) if turbine == "lumped" else travelling_wave_turbine(TW,
                                                                                          TE)
    m = margins(loop(pid(*gains), hydraulics, rotor(H)))
    assert round(m.phase_margin, 1) == margin
    if gains[2] and turbine == "travelling":
        assert round(m.crossover, 2) == 0.54  # the one frequency the scan shows


def test_margins_of_a_delayed_integrator_are_exact():
    """L = K exp(-tau s) / s: the crossover is K, the phase margin 90 deg - tau K, the phase
    crossover pi / (2 tau) with the gain margin -20 log10(K / w) there (closed forms; the
    search's roots are to 1e-12 rad/s, so 1e-9 holds)."""
    K, tau = 0.8, 0.6
    m = margins(lambda s: K * np.exp(-tau * s) / s)
    assert m.crossovers == pytest.approx((K,), abs=1e-9)
    assert m.phase_margin == pytest.approx(90.0 - np.degrees(tau * K), abs=1e-9)
    assert m.phase_crossover == pytest.approx(np.pi / (2 * tau), abs=1e-9)
    assert m.gain_margin_db == pytest.approx(-20 * np.log10(K * 2 * tau / np.pi), abs=1e-9)


def test_margins_through_a_sharp_resonance():
    """L = K w0^2 / (s (s^2 + 2 zeta w0 s + w0^2)) with zeta 0.0005 and a peak |L| of 2: the
    phase falls through -180 deg exactly at w0, the gain margin there is -20 log10(K / (2
    zeta w0)) = -6.02 dB, and |L| = 1 at K and on both flanks of the peak (closed forms, to
    1e-9). |L| exceeds 1 over 0.17 % of frequency about w0, less than the 0.58 % between the
    search's coarse frequencies: only the refined grid finds the flanks."""
    zeta, w0 = 0.0005, 5.0
    K = 4 * zeta * w0

    def tf(s):
        return K * w0 ** 2 / (s * (s * s + 2 * zeta * w0 * s + w0 ** 2))

    m = margins(tf)
    assert m.phase_crossover == pytest.approx(w0, abs=1e-9)
    assert m.gain_margin_db == pytest.approx(-20 * np.log10(K / (2 * zeta * w0)), abs=1e-9)
    assert len(m.crossovers) == 3  # K at low frequency, then both flanks of the peak
    for wc in m.crossovers:
        assert abs(tf(1j * wc)) == pytest.approx(1.0, abs=1e-9)
    assert m.phase_margins[0] == pytest.approx(90.0 - np.degrees(np.arctan2(
        2 * zeta * w0 * m.crossovers[0], w0 ** 2 - m.crossovers[0] ** 2)), abs=1e-9)


def test_margins_equal_those_of_a_dense_grid():
    """The refined search grid gives Table 1's loops the margins that a grid of a million
    frequencies, linearly interpolated, gives: to 1e-6 deg and 1e-6 dB (the dense grid's
    interpolation error is about 3e-7)."""
    from hydrofmu.analysis.frequency import W_MAX, W_MIN, magnitude_phase

    w = np.logspace(np.log10(W_MIN), np.log10(W_MAX), 1_000_000)
    for gains in ((2.0, 0.25, 0.0), (3.2, 0.48, 2.13)):
        for hydraulics in (classical_turbine(TW), travelling_wave_turbine(TW, TE)):
            tf = loop(pid(*gains), hydraulics, rotor(H))
            m = margins(tf)
            magnitude, phase = magnitude_phase(tf, w)
            i = np.flatnonzero(np.diff(np.sign(np.log(magnitude))))[0]
            assert m.phase_margin == pytest.approx(180 + np.interp(m.crossover, w, phase),
                                                   abs=1e-6)
            j = np.flatnonzero(phase <= -180)[0]
            assert m.phase_crossover == pytest.approx(
                np.interp(-180, phase[j - 1:j + 1][::-1], w[j - 1:j + 1][::-1]), rel=1e-6)
            assert w[i] <= m.crossover <= w[i + 1]


def test_eq24_error_of_ignoring_travelling_waves():
    """The per-unit error of the lumped head-flow relation, |Zo tanh(Te s) - Tw s| / |Tw s|,
    approaches Te^2 w^2 / 3 for small Te w."""
    for te_w in (0.01, 0.05, 0.1):
        w = te_w / TE
        s = 1j * w
        exact = abs((TW / TE) * np.tanh(TE * s) - TW * s) / abs(TW * s)
        assert exact == pytest.approx(te_w ** 2 / 3, rel=te_w ** 2)


ODE_TURBINES = ["turbine_inelastic", "turbine_linear", "turbine_linear_classical",
                "turbine_surge_tank"]


@pytest.mark.parametrize("key", ODE_TURBINES)
def test_linearised_turbines_agree_with_their_impedance_form(key):
    """Two derivations: the numerical Jacobian of the model's equations and the conduit
    impedance algebra of hydrofmu.analysis.transfer, at G0 = 0.8."""
    model = REGISTRY[key].model()
    u0 = (0.8, 1.0, *(p.start for p in model.inputs[2:]))
    numeric = state_space(model, u0).transfer("gate", "mech_power")
    analytic = turbine_gate_to_power(REGISTRY[key].model(), 0.8)
    for w in (0.005, 0.05, 0.5, 5.0):
        assert numeric(1j * w) == pytest.approx(analytic(1j * w), rel=1e-6)


@pytest.mark.parametrize("key", ["governor_mechanical", "governor_enhanced", "governor_pid",
                                 "governor_proportional"])
def test_linearised_governors_agree_with_their_transfer_functions(key):
    model = REGISTRY[key].model()
    numeric = state_space(model).transfer("speed", "gate")
    analytic = governor_speed_to_gate(REGISTRY[key].model())
    for w in (0.005, 0.05, 0.5, 5.0):
        assert -numeric(1j * w) == pytest.approx(analytic(1j * w), rel=1e-6)


ODE_MODELS = [k for k, e in REGISTRY.items() if e.model.has_ode]


@pytest.mark.parametrize("key", ODE_MODELS)
def test_linear_and_nonlinear_agree_for_small_steps(key):
    """A 1e-4 step on the first input: the nonlinear response and that of the state-space
    model differ by O(step^2), here below 1 % of the response."""
    model = REGISTRY[key].model()
    ss = state_space(model)
    du = np.zeros(len(model.inputs))
    du[0] = 1e-4
    u = tuple(ss.u0 + du)
    times = np.linspace(0, 20, 201)
    if ss.A.size:
        dx = solve_ivp(lambda t, x: ss.A @ x + ss.B @ du, (0, 20), np.zeros(ss.A.shape[0]),
                       t_eval=times, rtol=1e-10, atol=1e-14, method="LSODA").y.T
    else:
        dx = np.zeros((times.size, 0))
    linear = np.array([ss.C @ d + ss.D @ du for d in dx])
    x = tuple(ss.x0)
    y0 = np.array(model.output(x, tuple(ss.u0)))
    nonlinear = [np.array(model.output(x, u)) - y0]
    for _ in times[1:]:
        x = model.advance(x, u, 0.1)
        nonlinear.append(np.array(model.output(x, u)) - y0)
    nonlinear = np.array(nonlinear)
    scale = max(np.max(np.abs(linear)), 1e-12)
    assert np.max(np.abs(nonlinear - linear)) < 0.01 * scale


def _measured_response(fmu_path, inputs, output, w, start_values=None, periods=4):
    """Gain and phase from a co-simulated sinusoidal injection (least squares over whole
    periods after one period to settle). The input is held over each 10 ms step, so its
    effective time is the middle of the step."""
    step, amplitude = 0.01, 1e-3
    period = 2 * np.pi / w
    stop = round((periods + 1) * period / step) * step
    name, base = inputs
    with CoSimulation({"m": fmu_path}, {"m": start_values or {}}) as simulation:
        signal = {f"m.{name}": lambda t: base + amplitude * np.sin(w * t)}
        result = simulation.run(stop, step, signals=signal)
    t_out = result.time[1:]
    t_in = t_out - step / 2
    keep = t_out >= period
    y = result[f"m.{output}"][1:][keep]
    basis = np.column_stack([np.ones(keep.sum()), np.sin(w * t_in[keep]), np.cos(w * t_in[keep])])
    _, a, b = np.linalg.lstsq(basis, y, rcond=None)[0]
    return complex(a, b) / amplitude


@pytest.mark.parametrize("key", ["turbine_inelastic", "turbine_travelling_wave",
                                 "turbine_surge_tank", "turbine_surge_tank_elastic",
                                 "turbine_characteristics"])
@pytest.mark.parametrize("w", [0.1, 0.5, 2.0])
def test_fmu_frequency_response_matches_the_linearised_one(fmu_paths, key, w):
    """Aim of the issue: 2 % in magnitude and 2 degrees in phase, 0.05 to 2 rad/s. Measured
    worst: 1.0 % and 0.5 deg (the method of characteristics at 2 rad/s, 10 segments)."""
    measured = _measured_response(fmu_paths[key], ("gate", 0.9), "mech_power", w)
    expected = turbine_gate_to_power(REGISTRY[key].model(), 0.9)(1j * w)
    assert abs(measured) == pytest.approx(abs(expected), rel=0.02)
    assert np.degrees(np.angle(measured / expected)) == pytest.approx(0.0, abs=2.0)


@pytest.mark.parametrize("w", [0.05, 0.5, 2.0])
def test_governor_fmu_frequency_response(fmu_paths, w):
    measured = _measured_response(fmu_paths["governor_mechanical"], ("speed", 1.0), "gate", w,
                                  periods=3)
    expected = -governor_speed_to_gate(REGISTRY["governor_mechanical"].model())(1j * w)
    assert abs(measured) == pytest.approx(abs(expected), rel=0.02)
    assert np.degrees(np.angle(measured / expected)) == pytest.approx(0.0, abs=2.0)


def test_closed_loop_eigenvalues_are_the_roots_of_one_plus_l():
    """The default plant (Fig. 13 governor, Fig. 2 turbine, rotor): the eigenvalues of the
    connected linearisation are roots of 1 + L(s), L the product of the blocks' transfer
    functions (turbine damping and load folded into the rotor), and all are stable."""
    from hydrofmu.analysis.linearize import loop_state_space
    from hydrofmu.models.governors.mechanical import MechanicalHydraulicGovernor
    from hydrofmu.models.machines.rotor import RotorIsolatedLoad
    from hydrofmu.models.conduits.turbine import InelasticTurbine

    governor, turbine, unit = MechanicalHydraulicGovernor(), InelasticTurbine(), \
        RotorIsolatedLoad()
    A, _ = loop_state_space({"governor": governor, "turbine": turbine, "rotor": unit})
    eigenvalues = np.linalg.eigvals(A)
    assert np.all(eigenvalues.real < 0)
    gate = governor.p.gate_0
    open_loop = loop(governor_speed_to_gate(MechanicalHydraulicGovernor()),
                     turbine_gate_to_power(InelasticTurbine(), gate),
                     rotor(unit.p.H, turbine.p.D * gate))
    for value in eigenvalues:
        assert abs(1 + open_loop(value)) < 1e-5 * (1 + abs(open_loop(value)))


def test_paper_command_writes_report_and_json(tmp_path):
    from hydrofmu.cli import main
    import json

    assert main(["paper", "--no-fmus", "--out", str(tmp_path)]) == 0
    report = (tmp_path / "report.md").read_text()
    row = re.search(r"\| PID, travelling wave \| ([\d.]+) \| [\d.]+ \| ([\d.]+) \| [\d.]+ \|",
                    report)
    assert tuple(map(float, row.groups())) == (0.54, 13.8)  # the paper's printed numbers
    numbers = json.loads((tmp_path / "figures.json").read_text())
    ours = numbers["table1"]["PID, travelling wave"]
    # ours, to the digits the paper prints
    assert (round(ours["crossover"], 2), round(ours["phase_margin"], 1)) == (0.54, 13.8)
    assert round(numbers["table1"]["PI, lumped"]["phase_margin"], 1) == 19.5
    for name in ("fig11", "fig12", "fig14", "fig16", "fig17", "fig19"):
        assert (tmp_path / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    settings = report.split("## Plants and governors of each figure")[1]
    assert "- Fig. 14: the Fig. 13 governor" in settings
    assert "Time domain" not in settings and "Figs. 25-28" not in report  # not run


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_several_inelastic_penstocks_impedance_form_agrees_with_linearisation(n):
    from hydrofmu.analysis.transfer import unit_gate_to_power
    from hydrofmu.models.conduits.penstocks import penstock_family

    numeric = state_space(penstock_family(n, False)()).transfer("gate_1", "mech_power_1")
    analytic = unit_gate_to_power(penstock_family(n, False)(), 1)
    for w in (0.005, 0.05, 0.5, 5.0):
        assert numeric(1j * w) == pytest.approx(analytic(1j * w), rel=1e-6)


@pytest.mark.parametrize("n", [1, 3])
def test_several_elastic_penstocks_tend_to_the_inelastic_ones(n):
    """At low frequency the elastic model's exact response approaches the inelastic one,
    the difference of the order of eq. 24's (Te w)^2 / 3 for the long tunnel."""
    from hydrofmu.analysis.transfer import unit_gate_to_power
    from hydrofmu.models.conduits.penstocks import penstock_family

    elastic = unit_gate_to_power(penstock_family(n, True)(), 1)
    inelastic = unit_gate_to_power(penstock_family(n, False)(), 1)
    te_t = penstock_family(n, True)().p.Te_t
    for w in (0.003, 0.01, 0.03):
        difference = abs(elastic(1j * w) / inelastic(1j * w) - 1)
        assert difference < (te_t * w) ** 2 / 3


def test_several_elastic_penstocks_fmu_frequency_response(fmu_paths):
    """One unit of two, at 0.1 rad/s, away from the tunnel's resonances (its round trip is
    6.4 s), where the injection settles: measured 0.04 % and 0.03 deg."""
    from hydrofmu.analysis.transfer import unit_gate_to_power

    measured = _measured_response(fmu_paths["penstocks_elastic_2"], ("gate_1", 0.9),
                                  "mech_power_1", 0.1)
    expected = unit_gate_to_power(REGISTRY["penstocks_elastic_2"].model(), 1)(0.1j)
    assert abs(measured) == pytest.approx(abs(expected), rel=0.02)
    assert np.degrees(np.angle(measured / expected)) == pytest.approx(0.0, abs=2.0)


# ------------------------------------------------------------------ the report's Bode plots
@pytest.mark.parametrize("name", ["fig11", "fig14", "fig16", "fig17", "fig19"])
def test_bode_plots_in_db_with_the_phase_around_the_crossovers(name):
    """Magnitude in dB, the unwrapped phase on an axis that shows every curve's highest
    phase, -180 deg and the phase at each gain crossover, but not the -1200 deg the
    travelling waves' unwrapped phase reaches at 10 rad/s; the range is written on the plot."""
    from hydrofmu.analysis.frequency import magnitude_phase
    from hydrofmu.analysis.paper import W, bode_figure, bode_plots

    bode = bode_plots()[name]
    figure = bode_figure(bode)
    mag_axis, phase_axis = figure.axes
    assert mag_axis.get_ylabel() == "magnitude [dB]"
    bottom, top = phase_axis.get_ylim()
    curves = [line for line in mag_axis.get_lines() if not line.get_label().startswith("_")]
    assert len(curves) == len(bode.curves)
    highest = -np.inf
    for line, tf in zip(curves, bode.curves.values()):
        magnitude, phase = magnitude_phase(tf, W)
        assert np.allclose(line.get_ydata(), 20 * np.log10(magnitude))
        highest = max(highest, phase.max())
        if bode.loops:
            m = margins(tf)
            assert m.crossovers
            for pm in m.phase_margins:
                assert bottom <= min(-180.0, pm - 180.0) - 10
    assert highest + 10 <= top < highest + 10 + 45  # a little above the highest phase
    assert bottom >= -270  # not the -1000 deg and more of the unwrapped travelling waves
    if bode.loops:
        assert bottom <= -180 - 10
    assert f"phase shown from {bottom:g} to {top:g} deg" in phase_axis.texts[0].get_text()


def test_fig17_phase_axis_runs_from_minus_225_to_minus_135_deg():
    """The loops' phases peak at -154 deg and cross 0 dB at -160 to -166 deg (margins 13.8
    to 20.0 deg): the axis ends 45 deg below -180, one step above the peak; the legend gives
    each loop's margin."""
    from hydrofmu.analysis.paper import bode_figure, bode_plots

    figure = bode_figure(bode_plots()["fig17"])
    assert figure.axes[1].get_ylim() == (-225.0, -135.0)
    assert "clipped" in figure.axes[1].texts[0].get_text()
    labels = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    assert "PID, travelling wave: PM 13.8 deg at 0.535 rad/s" in labels


def test_the_phase_range_follows_a_negative_margin():
    """An unstable loop's crossover below -180 deg stays on the axis."""
    from hydrofmu.analysis.paper import phase_range

    phase = np.linspace(-90.0, -1000.0, 50)
    assert phase_range([phase], [-150.0]) == (-225.0, -45.0)
    assert phase_range([phase], [-230.0]) == (-270.0, -45.0)
    assert phase_range([np.linspace(0.0, -60.0, 5)], []) == (-90.0, 45.0)


# ------------------------------------------------------------------ the report's settings
def test_the_report_states_the_plant_and_governor_of_every_figure():
    """Generated from the scenarios and the models' defaults: every component of every run
    with all its parameters, those the scenario sets in bold (Fig. 22's solved gate among
    them), and the frequency-domain examples' gains."""
    from hydrofmu.analysis.report import frequency_domain_settings, time_domain_settings
    from hydrofmu.master.figures import FIGURES, figure_scenarios
    from hydrofmu.registry import REGISTRY

    text = "\n".join(time_domain_settings())
    blocks = text.split("\n- ")
    assert len(blocks) == len(FIGURES)
    for block, name in zip(blocks, FIGURES):
        assert FIGURES[name].title in block
        for scenario in figure_scenarios(name).values():
            assert f"scenario `{scenario.name}`" in block
            for component, key in scenario.components.items():
                line = next(x for x in block.splitlines() if x.strip().startswith(
                    f"- {component}: `{key}`"))
                for f, _ in REGISTRY[key].model.Parameters.fields():
                    assert f" {f.name} = " in line or f"**{f.name} = " in line, (name, f.name)
    fig26 = blocks[list(FIGURES).index("fig26")]
    assert "**MXBGCR = -0.05 pu/s**, **GBUF = 0.15 pu**" in fig26
    assert "Rt = 0.45 pu, TR = 8 s" in fig26  # the Appendix defaults, not in the scenario
    gate = figure_scenarios("fig22")["no surge tank"].parameters["governor"]["gate_0"]
    assert f"**gate_0 = {gate:.4g} pu**" in text and "**gate_0 = 0.762 pu**" in text
    assert "initial input **gate = 0.762 pu**" in text  # Figs. 20-21, governor off
    frequency = "\n".join(frequency_domain_settings())
    assert "Rp = 0.05 pu, Rt = 0.45 pu, TR = 8 s, Tp = 0.02 s, Tg = 0.5 s." in frequency
    assert "PID KP = 3.2 pu, KI = 0.48 1/s, KD = 2.13 s" in frequency
    assert "K = 2, 3, 4" in frequency and "Te = 1 s" in frequency
