"""PSS/E's IEEEG3 governor and HYGOV governor-turbine, transcribed from their block diagrams.

Each is a plain fixed-step loop (forward Euler at a step the caller chooses) with its own
limiter logic, sharing no code with ``hydrofmu.models``: the tests drive the FMUs and these
side by side. Speeds are deviations ``dw = speed - 1`` in pu, as PSS/E's models take them.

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
