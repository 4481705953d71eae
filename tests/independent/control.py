"""The paper's speed controls, the rotor and the Fig. 2 turbine, written afresh for the tests.

Nothing here imports hydrofmu: the blocks are transcribed from the block diagrams of the IEEE
Working Group report (IEEE Trans. Power Systems 7(1), 1992) and the per-unit constants are
derived from the Appendix data sheet (``hydrofmu/data/appendix_plant.toml``, read as plain
TOML). Two methods:

* **time stepping**: every block is a plain fixed-step loop (classical Runge-Kutta with a
  small step, ``SUB_STEP``) with its own limiter logic; :func:`run_loop` wires blocks as a
  co-simulation master does (Jacobi: every block sees the others' outputs of the last
  communication point, held over the step);
* **closed forms**: the linear parts as transfer functions (``scipy.signal``), for small
  signals that reach no limit, and the swing equation's exact solutions for a load step.

The readings of the diagrams, block by block (the scan of the figures is hard to read; where
the figure leaves a detail open the choice is said):

Fig. 10, proportional:  ``G = G_set + K (w_ref - w) + dL_ref``, held inside [GMIN, GMAX].

Fig. 13, mechanical-hydraulic with transient droop (sec. 3.1): the speed error less the droop
feedbacks drives a two-stage servo whose output is the gate velocity, ``v = e / (Tg (1 + Tp
s))`` (servo gain Q = 1/Tg, pilot valve Tp); the velocity is clipped to [MXGTCR, MXGTOR] and
integrated to the gate, which stops at GMIN / GMAX and leaves the limit as soon as the velocity
reverses (no wind-up). Feedbacks: permanent droop ``Rp (G - G_set)`` and transient droop
``Rt TR s / (1 + TR s) G`` (the dashpot), written here as a washout state ``y`` with
``dy/dt = Rt dG/dt - y / TR``.

Fig. 15, PID with pilot and servo dynamics (sec. 3.2): ``e = (w_ref - w) - Rp (G - G_set)``,
controller ``KP + KI/s + KD s/(1 + Td s)``, pilot servo ``1/(1 + Tp s)``, additional servo
``1/(1 + Ta s)``, gate servo a position loop ``1/(1 + Tg s)`` whose velocity is clipped to
[MXGTCR, MXGTOR], gate in [GMIN, GMAX]; the integrator holds while the gate is on a limit and
the error pushes it further (the figure does not show the anti-wind-up; a choice).

Fig. 18, enhanced (sec. 3.3): Fig. 13 plus buffered gate rates [MXBGCR, MXBGOR] once the gate
is below the buffer opening GBUF (sec. 4.4: "applied after gate opening is less than 0.15
pu"); a relief valve that opens as fast as the gate closes, up to RVLMAX, and otherwise closes
at RVLVCR (eq. 22: it keeps the penstock discharge "fairly constant"); a jet deflector moved
by the same servo velocity within [MXJDCR, MXJDOR] and [GMIN, GMAX], starting at the gate (the
edge of the jet). With a deflector the droop feedbacks take the opening the runner sees,
``min(G, DEF)`` (not legible in the figure; a choice).

Rotor (the studies' other side): ``2 H dw/dt = (Pm - Pe) / w``, ``Pe = breaker (L0 + dL) (1 +
D_load (w - 1))``, ``L0`` balancing the initial mechanical power.

Fig. 2 turbine (sec. 2.1, eqs. 2-6, 22-23): ``Tw dq/dt = 1 - h - f_p q^2``, the penstock
discharging through gate and relief valve ``q = (G + RV) sqrt(h)``, runner flow ``q min(G,
DEF) / (G + RV)``, ``Pm = At h (q_runner - q_nl) - D G (w - 1)``.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy import optimize, signal

DATA_SHEET = Path(__file__).resolve().parents[2] / "hydrofmu" / "data" / "appendix_plant.toml"
GRAVITY = 9.81  # m/s2
SUB_STEP = 1e-3
"""s: the RK4 step of every reference block (Tp / 20 for the Appendix pilot valve)."""


def _sheet() -> dict:
    with DATA_SHEET.open("rb") as file:
        return tomllib.load(file)


def _value(sheet: dict, section: str, key: str) -> float:
    return float(sheet[section][key]["value"])


# ------------------------------------------------------------------ integration
def rk4(derivatives, x: list[float], dt: float) -> list[float]:
    """One classical Runge-Kutta step of ``dx/dt = derivatives(x)``."""
    k1 = derivatives(x)
    k2 = derivatives([a + 0.5 * dt * b for a, b in zip(x, k1)])
    k3 = derivatives([a + 0.5 * dt * b for a, b in zip(x, k2)])
    k4 = derivatives([a + dt * b for a, b in zip(x, k3)])
    return [a + dt / 6.0 * (b + 2.0 * c + 2.0 * d + e) for a, b, c, d, e in zip(x, k1, k2, k3, k4)]


def clip(value: float, low: float, high: float) -> float:
    return low if value < low else high if value > high else value


def held_rate(rate: float, position: float, low: float, high: float) -> float:
    """The velocity of a position that stops at its limits without wind-up: zero while it sits
    on a limit and the velocity points further out."""
    if (position >= high and rate > 0.0) or (position <= low and rate < 0.0):
        return 0.0
    return rate


def sub_steps(h: float, dt: float = SUB_STEP) -> tuple[int, float]:
    n = max(1, math.ceil(h / dt - 1e-9))
    return n, h / n


# ------------------------------------------------------------------ settings
@dataclass(frozen=True)
class GovernorSettings:
    """The Fig. 13 / Fig. 18 names. The Fig. 13 data come from the data sheet
    (:func:`appendix_governor`); the devices are off unless switched on, with sec. 4.4's
    values where it gives them (buffer below 0.15 pu, relief valve closing at -0.01 pu/s,
    deflector at +-0.5 pu/s)."""

    Rp: float
    Rt: float
    TR: float
    Tp: float
    Tg: float
    MXGTOR: float
    MXGTCR: float
    GMAX: float
    GMIN: float
    gate_0: float
    MXBGOR: float
    MXBGCR: float
    GBUF: float = 0.15
    RVLVCR: float = -0.01
    RVLMAX: float = 0.0
    MXJDOR: float = 0.5
    MXJDCR: float = -0.5
    JDEF: float = 0.0


def appendix_governor(**changes) -> GovernorSettings:
    """The Appendix governor data (its [governor] table and the rated gate), then ``changes``;
    the buffered rates default to the unbuffered ones (no buffering)."""
    sheet = _sheet()
    values = {key: float(entry["value"]) for key, entry in sheet["governor"].items()}
    values["gate_0"] = _value(sheet, "turbine", "rated_gate")
    values["MXBGOR"], values["MXBGCR"] = values["MXGTOR"], values["MXGTCR"]
    return replace(GovernorSettings(**values), **changes)


@dataclass(frozen=True)
class PIDSettings:
    Rp: float
    KP: float
    KI: float
    KD: float = 0.0
    Td: float = 0.05
    Tp: float = 0.02
    Ta: float = 0.1
    Tg: float = 0.5
    MXGTOR: float = 0.1
    MXGTCR: float = -0.1
    GMAX: float = 1.0
    GMIN: float = 0.0
    gate_0: float = 0.9
    droop_on_power: float = 0.0


@dataclass(frozen=True)
class TurbineSettings:
    Tw: float
    f_p: float
    At: float
    q_nl: float
    D: float


def appendix_turbine() -> TurbineSettings:
    """Fig. 2 constants of the Appendix penstock and turbine, from the physical data (sec. 2.1):
    head base = static head, flow base = the flow at G = 1 and that head (the rated point
    carried there by q = G sqrt(h)), ``Tw = L Q_base / (g A H_base)`` (eq. 3), ``f_p = f
    Q_base^2 / H_base``, ``At`` by eq. 6."""
    s = _sheet()
    h_base = _value(s, "reservoir", "lake_level") - _value(s, "reservoir", "tail_level")
    h_rated = _value(s, "turbine", "rated_head") / h_base
    q_rated_m3s = _value(s, "turbine", "rated_flow")
    q_base = q_rated_m3s / (_value(s, "turbine", "rated_gate") * math.sqrt(h_rated))
    q_nl = _value(s, "turbine", "no_load_flow") / q_base
    power = _value(s, "turbine", "rated_power") / _value(s, "generator", "rated_mva")
    return TurbineSettings(
        Tw=_value(s, "penstock", "length") * q_base
        / (GRAVITY * _value(s, "penstock", "area") * h_base),
        f_p=_value(s, "penstock", "loss_coefficient") * q_base ** 2 / h_base,
        At=power / (h_rated * (q_rated_m3s / q_base - q_nl)),
        q_nl=q_nl, D=_value(s, "turbine", "damping"))


def appendix_inertia() -> float:
    return _value(_sheet(), "generator", "inertia_constant")


# ------------------------------------------------------------------ blocks
# Every block has ``start(inputs)`` (its steady state for these inputs), ``outputs(inputs)``
# (its outputs from the current state and the inputs held over the last step) and
# ``advance(inputs, h)`` (moves on by h with the inputs held, as over a communication step);
# inputs and outputs are dicts by port name (the FMUs' port names).
class ProportionalGovernor:
    """Fig. 10: the gate is the set point plus K times the speed error, limited."""

    def __init__(self, K: float, GMAX: float = 1.0, GMIN: float = 0.0, gate_0: float = 0.9):
        self.K, self.GMAX, self.GMIN, self.gate_0 = K, GMAX, GMIN, gate_0

    def start(self, inputs):
        self.gate_set = self.gate_0 - self.K * (inputs["speed_ref"] - inputs["speed"]) \
            - inputs["load_ref_change"]

    def outputs(self, inputs):
        demand = self.gate_set + self.K * (inputs["speed_ref"] - inputs["speed"]) \
            + inputs["load_ref_change"]
        return {"gate": clip(demand, self.GMIN, self.GMAX)}

    def advance(self, inputs, h):
        """No state: the gate follows the held speed at once (see :meth:`outputs`)."""


class TransientDroopGovernor:
    """Fig. 13, and Fig. 18 when ``s`` switches on buffering, relief valve or deflector.

    State: servo velocity ``v``, gate ``G``, transient droop feedback ``y``, relief valve
    ``rv``, deflector ``jd``."""

    def __init__(self, settings: GovernorSettings, dt: float = SUB_STEP):
        self.s, self.dt = settings, dt

    def start(self, inputs):
        s = self.s
        # steady state: zero velocity, zero transient feedback, zero error
        offset = (inputs["speed_ref"] - inputs["speed"]) / s.Rp if s.Rp > 0 else 0.0
        self.gate_set = s.gate_0 - offset - inputs["load_ref_change"]
        self.x = [0.0, s.gate_0, 0.0, 0.0, s.gate_0 if s.JDEF else s.GMAX]

    def _opening(self, gate, deflector):
        return min(gate, deflector) if self.s.JDEF else gate

    def _gate_rate(self, v, gate):
        s = self.s
        if gate < s.GBUF:
            rate = clip(v, s.MXBGCR, s.MXBGOR)
        else:
            rate = clip(v, s.MXGTCR, s.MXGTOR)
        return held_rate(rate, gate, s.GMIN, s.GMAX)

    def _derivatives(self, x, inputs):
        s = self.s
        v, gate, y, rv, jd = x
        opening = self._opening(gate, jd)
        error = (inputs["speed_ref"] - inputs["speed"]) \
            - s.Rp * (opening - self.gate_set - inputs["load_ref_change"]) - y
        gate_rate = self._gate_rate(v, gate)
        jd_rate = held_rate(clip(v, s.MXJDCR, s.MXJDOR), jd, s.GMIN, s.GMAX) if s.JDEF else 0.0
        opening_rate = jd_rate if s.JDEF and jd < gate else gate_rate
        rv_rate = 0.0
        if s.RVLMAX > 0.0:
            rv_rate = held_rate(-gate_rate if gate_rate < 0.0 else s.RVLVCR, rv, 0.0, s.RVLMAX)
        return [(error / s.Tg - v) / s.Tp, gate_rate, s.Rt * opening_rate - y / s.TR,
                rv_rate, jd_rate]

    def advance(self, inputs, h):
        s = self.s
        n, dt = sub_steps(h, self.dt)
        for _ in range(n):
            x = rk4(lambda state: self._derivatives(state, inputs), self.x, dt)
            x[1] = clip(x[1], s.GMIN, s.GMAX)
            x[3] = clip(x[3], 0.0, s.RVLMAX)
            x[4] = clip(x[4], s.GMIN, s.GMAX)
            self.x = x

    def outputs(self, inputs):
        return {"gate": self.x[1], "relief_valve": self.x[3], "deflector": self.x[4]}


class PIDGovernor:
    """Fig. 15. State: integral ``I`` (already times KI), derivative filter ``d``, pilot
    ``p``, additional servo ``a``, gate ``G``."""

    def __init__(self, settings: PIDSettings, dt: float = SUB_STEP):
        self.s, self.dt = settings, dt

    def _droop_signal(self, gate, inputs):
        return inputs["elec_power"] if self.s.droop_on_power else gate

    def start(self, inputs):
        s = self.s
        offset = (inputs["speed_ref"] - inputs["speed"]) / s.Rp if s.Rp > 0 else 0.0
        self.droop_set = self._droop_signal(s.gate_0, inputs) - offset - inputs["load_ref_change"]
        g = s.gate_0
        self.x = [g, 0.0, g, g, g]  # the integral carries the whole gate demand at rest

    def _derivatives(self, x, inputs):
        s = self.s
        integral, filtered, pilot, servo, gate = x
        error = (inputs["speed_ref"] - inputs["speed"]) \
            - s.Rp * (self._droop_signal(gate, inputs) - self.droop_set - inputs["load_ref_change"])
        command = s.KP * error + integral + s.KD * (error - filtered) / s.Td
        gate_rate = held_rate(clip((servo - gate) / s.Tg, s.MXGTCR, s.MXGTOR), gate,
                              s.GMIN, s.GMAX)
        pushing_out = (gate >= s.GMAX and error > 0.0) or (gate <= s.GMIN and error < 0.0)
        return [0.0 if pushing_out else s.KI * error, (error - filtered) / s.Td,
                (command - pilot) / s.Tp, (pilot - servo) / s.Ta, gate_rate]

    def advance(self, inputs, h):
        n, dt = sub_steps(h, self.dt)
        for _ in range(n):
            x = rk4(lambda state: self._derivatives(state, inputs), self.x, dt)
            x[4] = clip(x[4], self.s.GMIN, self.s.GMAX)
            self.x = x

    def outputs(self, inputs):
        return {"gate": self.x[4]}


class Rotor:
    """Swing equation in torque form with an isolated, frequency-sensitive load."""

    def __init__(self, H: float, D_load: float = 0.0, dt: float = 0.01):
        self.H, self.D_load, self.dt = H, D_load, dt

    def start(self, inputs):
        self.load_0 = inputs["mech_power"] / inputs["breaker"] - inputs["load_change"] \
            if inputs["breaker"] > 0 else -inputs["load_change"]
        self.speed = 1.0

    def _elec_power(self, speed, inputs):
        return inputs["breaker"] * (self.load_0 + inputs["load_change"]) \
            * (1.0 + self.D_load * (speed - 1.0))

    def advance(self, inputs, h):
        n, dt = sub_steps(h, self.dt)

        def rate(x):
            return [(inputs["mech_power"] - self._elec_power(x[0], inputs)) / (2.0 * self.H * x[0])]

        x = [self.speed]
        for _ in range(n):
            x = rk4(rate, x, dt)
        self.speed = x[0]

    def outputs(self, inputs):
        return {"speed": self.speed, "elec_power": self._elec_power(self.speed, inputs)}


CLOSED = 1e-3
"""pu: below this opening the reference turbine's flow is the quasi-steady one (the column's
own mode, 2 q / (G^2 Tw), is then faster than 1 / ms and has settled within a sub-step)."""


class Turbine:
    """Fig. 2 with eqs. 22-23. State: penstock flow ``q``. RK4 sub-steps shortened where the
    closing gate makes the water column stiff."""

    def __init__(self, settings: TurbineSettings, dt: float = SUB_STEP):
        self.s, self.dt = settings, dt

    @staticmethod
    def _openings(inputs):
        gate = max(inputs["gate"], 0.0)
        return gate, gate + inputs.get("relief_valve", 0.0), inputs.get("deflector", 1.0)

    def _steady_flow(self, opening):
        return opening / math.sqrt(1.0 + self.s.f_p * opening ** 2)

    def start(self, inputs):
        self.q = self._steady_flow(self._openings(inputs)[1])

    def advance(self, inputs, h):
        s = self.s
        _, opening, _ = self._openings(inputs)
        if opening < CLOSED:
            self.q = self._steady_flow(opening)
            return

        def rate(x):
            return [(1.0 - (x[0] / opening) ** 2 - s.f_p * x[0] ** 2) / s.Tw]

        done, x = 0.0, [self.q]
        while done < h - 1e-12:
            stiffness = 2.0 * abs(x[0]) * (1.0 / opening ** 2 + s.f_p) / s.Tw
            dt = min(self.dt, 0.2 / stiffness, h - done)
            x = rk4(rate, x, dt)
            done += dt
        self.q = x[0]

    def outputs(self, inputs):
        s = self.s
        gate, opening, deflector = self._openings(inputs)
        if opening < CLOSED:
            head = 1.0 / (1.0 + s.f_p * opening ** 2)
        else:
            head = (self.q / opening) ** 2
        runner = self.q * min(gate, deflector) / opening if opening > 0.0 else 0.0
        power = s.At * head * (runner - s.q_nl) - s.D * gate * (inputs["speed"] - 1.0)
        return {"mech_power": power, "flow": runner, "head": head, "penstock_flow": self.q}


# ------------------------------------------------------------------ a co-simulation master
WIRING = {"governor": {"speed": ("rotor", "speed"), "elec_power": ("rotor", "elec_power")},
          "turbine": {"gate": ("governor", "gate"), "speed": ("rotor", "speed"),
                      "relief_valve": ("governor", "relief_valve"),
                      "deflector": ("governor", "deflector")},
          "rotor": {"mech_power": ("turbine", "mech_power")}}
FREE_INPUTS = {"governor": {"speed_ref": 1.0, "load_ref_change": 0.0},
               "turbine": {}, "rotor": {"load_change": 0.0, "breaker": 1.0}}


def run_loop(blocks: dict, stop: float, step: float,
             events: list[tuple[float, str, str, float]] = ()) -> dict[str, np.ndarray]:
    """Governor, turbine and rotor in a loop, exchanged once per communication ``step``
    (Jacobi: every block's inputs over ``[t_n, t_n + step)`` are the others' outputs at
    ``t_n``); an event ``(time, block, input, value)`` changes a free input at the first
    communication point at or after its time. Returns ``{"time": ..., "block.output": ...}``.
    """
    free = {name: dict(FREE_INPUTS[name]) for name in blocks}
    outputs = {name: {} for name in blocks}

    def inputs_of(name):
        values = dict(free[name])
        for port, (source, output) in WIRING[name].items():
            if source in blocks and output in outputs[source]:
                values[port] = outputs[source][output]
        return values

    # Steady start: governor (its gate), turbine (its power), rotor (its load), then the
    # governor again with that power (a droop on the electrical power needs it).
    gov, tur, rot = blocks["governor"], blocks["turbine"], blocks["rotor"]
    gov_inputs = {**free["governor"], "speed": 1.0, "elec_power": 0.0}
    gov.start(gov_inputs)
    tur_inputs = {"speed": 1.0, **gov.outputs(gov_inputs)}
    tur.start(tur_inputs)
    outputs["turbine"] = tur.outputs(tur_inputs)
    rot_inputs = {**free["rotor"], "mech_power": outputs["turbine"]["mech_power"]}
    rot.start(rot_inputs)
    outputs["rotor"] = rot.outputs(rot_inputs)
    gov_inputs["elec_power"] = outputs["rotor"]["elec_power"]
    gov.start(gov_inputs)
    outputs["governor"] = gov.outputs(gov_inputs)

    n_steps = int(round(stop / step))
    names = [f"{b}.{o}" for b in blocks for o in outputs[b]]
    table = np.empty((n_steps + 1, 1 + len(names)))

    def record(row, t):
        table[row] = [t] + [outputs[b][o] for b in blocks for o in outputs[b]]

    record(0, 0.0)
    pending = sorted(events)
    for n in range(n_steps):
        t = n * step
        while pending and pending[0][0] <= t + 1e-9:
            _, name, port, value = pending.pop(0)
            free[name][port] = value
        held = {name: inputs_of(name) for name in blocks}
        for name, block in blocks.items():
            block.advance(held[name], step)
        outputs = {name: block.outputs(held[name]) for name, block in blocks.items()}
        record(n + 1, (n + 1) * step)
    return {"time": table[:, 0], **{name: table[:, i + 1] for i, name in enumerate(names)}}


def run_governor(governor, speeds: np.ndarray, step: float) -> np.ndarray:
    """A governor alone, its speed input set to ``speeds[n]`` at each communication point
    ``n step`` and held over the step; the gate at every point (``len(speeds) + 1`` values),
    with the other outputs as further columns."""
    inputs = {"speed": 1.0, "speed_ref": 1.0, "load_ref_change": 0.0, "elec_power": 0.0}
    governor.start(inputs)
    rows = [list(governor.outputs(inputs).values())]
    for speed in speeds:
        inputs = {**inputs, "speed": float(speed)}
        governor.advance(inputs, step)
        rows.append(list(governor.outputs(inputs).values()))
    return np.array(rows)


# ------------------------------------------------------------------ closed forms
def fig13_gate_per_speed(s: GovernorSettings) -> signal.TransferFunction:
    """Fig. 13 without limits: dG/dw = -(1 + TR s) / ((Tg s (1 + Tp s) + Rp)(1 + TR s) + Rt TR s).

    From ``s G = (e / Tg) / (1 + Tp s)`` and ``e = -dw - Rp G - Rt TR s / (1 + TR s) G``."""
    servo = np.polyadd(np.polymul([s.Tg, 0.0], [s.Tp, 1.0]), [s.Rp])
    denominator = np.polyadd(np.polymul(servo, [s.TR, 1.0]), [s.Rt * s.TR, 0.0])
    return signal.TransferFunction([-s.TR, -1.0], denominator)


def fig15_gate_per_speed(s: PIDSettings) -> signal.TransferFunction:
    """Fig. 15 without limits, droop from the gate: dG/dw = -L / (1 + Rp L), with
    ``L = (KP + KI/s + KD s/(1 + Td s)) / ((1 + Tp s)(1 + Ta s)(1 + Tg s))``."""
    # controller over the common denominator s (1 + Td s)
    controller = np.polyadd(np.polyadd(np.polymul([s.KP], [s.Td, 1.0, 0.0]),
                                       np.polymul([s.KI], [s.Td, 1.0])), [s.KD, 0.0, 0.0])
    lags = np.polymul(np.polymul([s.Tp, 1.0], [s.Ta, 1.0]), [s.Tg, 1.0])
    plant = np.polymul(lags, [s.Td, 1.0, 0.0])
    return signal.TransferFunction(-controller, np.polyadd(plant, s.Rp * controller))


def held_response(system: signal.TransferFunction, times: np.ndarray,
                  held_input: np.ndarray) -> np.ndarray:
    """The exact response at ``times`` to an input held constant between them (zero-order
    hold, as a co-simulation master sets it): ``held_input[n]`` over ``[t_n, t_n+1)``."""
    _, y, _ = signal.lsim(system, held_input, times, interp=False)
    return y


def rotor_speed_after_load_step(t: np.ndarray, H: float, mech_power: float, load: float,
                                D_load: float) -> np.ndarray:
    """Exact speed after a step of the load to ``load`` [pu at rated speed] from rated speed,
    the mechanical power held: ``2 H w dw/dt = a - b w`` with ``a = Pm - load (1 - D_load)``,
    ``b = load D_load``.

    ``b = 0``: ``w^2 = 1 + a t / H``. ``b > 0``: separating the variables,
    ``t = 2 H [(1 - w) / b - (a / b^2) ln((a - b w) / (a - b))]``, solved for w.
    """
    a, b = mech_power - load * (1.0 - D_load), load * D_load
    if b == 0.0:
        return np.sqrt(1.0 + a * t / H)
    final = a / b

    def time_of(w):
        return 2.0 * H * ((1.0 - w) / b - a / b ** 2 * math.log((a - b * w) / (a - b)))

    speeds = []
    for ti in t:
        if ti == 0.0:
            speeds.append(1.0)
            continue
        # the speed moves monotonically from 1 towards a / b
        low, high = sorted((1.0, final - (final - 1.0) * 1e-12))
        speeds.append(optimize.brentq(lambda w: time_of(w) - ti, low, high, xtol=1e-15))
    return np.array(speeds)
