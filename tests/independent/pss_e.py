"""PSS/E's IEEEG3 governor, HYGOV and WPIDHY governor-turbines, transcribed from their block
diagrams.

IEEEG3 and HYGOV are plain fixed-step loops (forward Euler at a step the caller chooses),
WPIDHY a right-hand side for scipy's solve_ivp; each has its own limiter logic, sharing no
code with ``hydrofmu.models``: the tests drive the FMUs and these side by side. Speeds are
deviations ``dw = speed - 1`` in pu, as PSS/E's models take them.

IEEEG3 (PSS/E's block diagram, from the IEEE 1973 committee report)::

    Pref - dw - SIGMA g - DELTA TR s/(1 + TR s) g  ->  (1/TG)/(1 + TP s), held in [UC, UO]
        -> 1/s, held in [PMIN, PMAX]  ->  gate g

Both limits are non-windup: the lag's state and the integrator's stop at their limits and
leave them as soon as their input turns back. ``pilot_windup=True`` instead limits only the
lag's output (the lag's state runs on past UO and UC), the other reading of a rate limiter
drawn after the pilot lag, to show what of a difference is due to that alone.

HYGOV (PSS/E's block diagram)::

    e = Pref - dw - R c  ->  1/(1 + Tf s) -> x  ->  (1 + Tr s)/(r Tr) -> dc/dt, within +-VELM
        -> 1/s, held in [GMIN, GMAX] -> desired gate c  ->  1/(1 + Tg s) -> gate g
    TW dq/dt = 1 - h,  h = (q/g)^2,  Pm = At h (q - qNL) - Dturb g dw

At rest (dw = 0): c = g = q = Pm0/At + qNL, h = 1, Pref = R c.
"""
from __future__ import annotations


class Ieeeg3Governor:
    """IEEEG3's governor: the gate's response to the speed deviation."""

    def __init__(self, TG, TP, UO, UC, PMAX, PMIN, SIGMA, DELTA, TR, gate, pilot_windup=False):
        self.TG, self.TP, self.UO, self.UC = TG, TP, UO, UC
        self.PMAX, self.PMIN, self.SIGMA, self.DELTA, self.TR = PMAX, PMIN, SIGMA, DELTA, TR
        self.pilot_windup = pilot_windup
        self.pref = SIGMA * gate  # holds the initial gate at dw = 0
        self.pilot = 0.0          # the pilot lag's state
        self.gate = gate
        self.washout = gate       # TR s/(1 + TR s) g = g - washout

    def step(self, dt: float, dw: float) -> None:
        error = self.pref - dw - self.SIGMA * self.gate - self.DELTA * (self.gate - self.washout)
        pilot = self.pilot + dt * (error / self.TG - self.pilot) / self.TP
        if self.pilot_windup:
            rate = min(max(self.pilot, self.UC), self.UO)
        else:
            pilot = min(max(pilot, self.UC), self.UO)
            rate = self.pilot
        washout = self.washout + dt * (self.gate - self.washout) / self.TR
        self.gate = min(max(self.gate + dt * rate, self.PMIN), self.PMAX)
        self.pilot, self.washout = pilot, washout


class Hygov:
    """PSS/E's HYGOV: gate and mechanical power from the speed deviation."""

    def __init__(self, R, r, Tr, Tf, Tg, VELM, GMAX, GMIN, TW, At, Dturb, qNL, Pm0):
        self.R, self.r, self.Tr, self.Tf, self.Tg, self.VELM = R, r, Tr, Tf, Tg, VELM
        self.GMAX, self.GMIN, self.TW, self.At, self.Dturb, self.qNL = GMAX, GMIN, TW, At, \
            Dturb, qNL
        gate = Pm0 / At + qNL
        self.pref = R * gate
        self.filtered = 0.0
        self.desired = gate
        self.gate = gate
        self.flow = gate

    def mech_power(self, dw: float) -> float:
        head = (self.flow / self.gate) ** 2
        return self.At * head * (self.flow - self.qNL) - self.Dturb * self.gate * dw

    def step(self, dt: float, dw: float) -> None:
        error = self.pref - dw - self.R * self.desired
        d_filtered = (error - self.filtered) / self.Tf
        rate = (self.filtered + self.Tr * d_filtered) / (self.r * self.Tr)
        rate = min(max(rate, -self.VELM), self.VELM)
        desired = min(max(self.desired + dt * rate, self.GMIN), self.GMAX)
        head = (self.flow / self.gate) ** 2
        flow = self.flow + dt * (1.0 - head) / self.TW
        gate = self.gate + dt * (self.desired - self.gate) / self.Tg
        self.filtered += dt * d_filtered
        self.desired, self.gate, self.flow = desired, gate, flow


class Wpidhy:
    """PSS/E's WPIDHY, its right-hand side for scipy's ``solve_ivp``, in either public reading
    of its diagram::

        Pe - Pref - dL -> REG/(1 + TREG s) -> r;  e = r - dw
        e -> (KP + KI/s + KD s)/(1 + TA s)^2 -> a
        position (OpenIPSL):  dG/dt = (a - G)/TB within [VELMN, VELMX]
        velocity (PSID):      a -> 1/(1 + TB s) -> z;  dG/dt = z within [VELMN, VELMX]
        gate = G within [GATMN, GATMX] (clamped, G runs on) -> NGV -> Pg
        Pg -> (1 - TW s)/(1 + TW s/2) -> Pw;  Pm = Pw within [PMIN, PMAX] - D dw

    The PID is realised here in controllable canonical form (not as the model's partial
    fractions): ``I = integral of e``, ``(1 + TA s)^2 w = I``, ``a = KI w + KP w' + KD w''``;
    the water column as ``(TW/2) y' = Pg - y``, ``Pw = 3 y - 2 Pg``; NGV with numpy's interp
    inside [G0, 1] and the end segments' lines outside. State: r, I, w, w', z, G, y (z is
    PSID's TB lag, unused in the position reading). At rest e = 0: in the position reading the
    gate demand a = KI I holds the gate (KI > 0 here), in the velocity reading a = 0.
    """

    def __init__(self, cons: dict[str, float], velocity: bool = False):
        self.c = dict(cons)
        self.velocity = velocity
        c = self.c
        self.gates = [c["G0"], c["G1"], c["G2"], 1.0]
        self.powers = [0.0, c["P1"], c["P2"], c["P3"]]

    def ngv(self, gate: float) -> float:
        import numpy as np

        g, p = self.gates, self.powers
        if gate < g[0]:
            return p[0] + (p[1] - p[0]) / (g[1] - g[0]) * (gate - g[0])
        if gate > g[-1]:
            return p[-1] + (p[-1] - p[-2]) / (g[-1] - g[-2]) * (gate - g[-1])
        return float(np.interp(gate, g, p))

    def initial_state(self, pm0: float, speed: float, dl: float, pe: float) -> list[float]:
        """The steady state at these inputs (sets Pref), for the initial power pm0."""
        import numpy as np

        c = self.c
        dw = speed - 1.0
        self.pref = pe - dl - dw / c["REG"]
        pg = pm0 + c["D"] * dw
        gate = float(np.interp(pg, self.powers, self.gates))  # inside the curve here
        y = pg
        if self.velocity:
            return [dw, 0.0, 0.0, 0.0, 0.0, gate, y]
        return [dw, gate / c["KI"], gate / c["KI"], 0.0, 0.0, gate, y]

    def _signals(self, x, speed, dl, pe):
        c = self.c
        r, integral, w, w1, z, servo, y = x
        dw = speed - 1.0
        e = r - dw
        w2 = (integral - w - 2.0 * c["TA"] * w1) / c["TA"] ** 2
        a = c["KI"] * w + c["KP"] * w1 + c["KD"] * w2
        gate = min(max(servo, c["GATMN"]), c["GATMX"])
        pg = self.ngv(gate)
        return dw, e, w2, a, gate, pg

    def rhs(self, x, speed, dl, pe):
        c = self.c
        r, integral, w, w1, z, servo, y = x
        dw, e, w2, a, gate, pg = self._signals(x, speed, dl, pe)
        if self.velocity:
            dz, rate = (a - z) / c["TB"], z
        else:
            dz, rate = 0.0, (a - servo) / c["TB"]
        rate = min(max(rate, c["VELMN"]), c["VELMX"])
        return [(c["REG"] * (pe - self.pref - dl) - r) / c["TREG"], e, w1, w2, dz, rate,
                (pg - y) / (0.5 * c["TW"])]

    def outputs(self, x, speed, dl, pe) -> tuple[float, float]:
        """Mechanical power and gate."""
        c = self.c
        dw, _, _, _, gate, pg = self._signals(x, speed, dl, pe)
        pw = 3.0 * x[6] - 2.0 * pg
        return min(max(pw, c["PMIN"]), c["PMAX"]) - c["D"] * dw, gate
