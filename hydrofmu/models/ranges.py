"""The valid ranges the models' constants share, each with its reason.

Wide enough for any plant and governor in service (the paper's and the Appendix plant's values
lie well inside), narrow enough that every model stays solvable with the communication steps
a power-system study uses: a time constant of a nanosecond would need a billion RK4 sub-steps
per simulated second, a loss coefficient of a million overflows the head. A value outside is
refused with a message naming the parameter and its range (``parameter(..., **RANGE)``).
"""
from __future__ import annotations

WATER_STARTING_TIME = {"ge": 0.01, "le": 100.0}
"""s: Tw of a penstock or tunnel (0.5 to 4 s for penstocks, up to some 30 s for tunnels)."""
WAVE_TRAVEL_TIME = {"ge": 0.01, "le": 60.0}
"""s: Te = L / a of a conduit (0.1 to 1 s for penstocks, a few seconds for long tunnels)."""
LOSS_COEFFICIENT = {"ge": 0.0, "le": 10.0}
"""pu head at rated flow: a head loss coefficient (a few hundredths in practice)."""
STORAGE_CONSTANT = {"ge": 1.0, "le": 1e12}
"""s: the surge tank storage constant Cs = As h_base / q_base (the Appendix tank: 138 s); a
very large one is a reservoir, whose level does not move."""
TURBINE_GAIN = {"ge": 0.1, "le": 10.0}
"""pu: At, 1 / (gate at full load - gate at no load) (1 to 2 in practice)."""
DAMPING = {"ge": 0.0, "le": 10.0}
"""pu: a speed damping (turbine D, load sensitivity D_load; 0 to 2 in practice)."""
SERVO_TIME = {"ge": 0.001, "le": 100.0}
"""s: a pilot, servo, filter or derivative time constant (0.01 to 1 s in practice)."""
RESET_TIME = {"ge": 0.01, "le": 1000.0}
"""s: a dashpot (reset) time constant (2 to 20 s in practice)."""
PI_RESET_TIME = {"ge": 0.01, "le": 1e4}
"""s: HYGOV's Tr, its PI's integral gain 1 / (r Tr): up to 10,000 s a PI that barely integrates.
ANDES's HYGOV, which has no Tr, acts on a machine of k times the system base as Tr = k / r:
1,700 s for the largest hydro machine of the reduced WECC case (12.6 GVA on 100 MVA)."""
DROOP = {"ge": 0.0, "le": 10.0}
"""pu: a permanent or transient droop (0.02 to 1 in practice)."""
TEMPORARY_DROOP = {"ge": 0.001, "le": 10.0}
"""pu: HYGOV's temporary droop r, which divides (its PI's integral gain is 1 / (r Tr))."""
GAIN = {"ge": 0.0, "le": 1000.0}
"""a controller gain (KP pu, KI 1/s, KD s, the proportional governor's K)."""
OPENING_RATE = {"gt": 0.0, "le": 100.0}
"""pu/s: a maximum opening rate (0.05 to 0.5 pu/s in practice)."""
CLOSING_RATE = {"ge": -100.0, "lt": 0.0}
"""pu/s: a maximum closing rate, negative."""
GATE_LIMIT = {"ge": 0.0, "le": 2.0}
"""pu: a gate limit or opening (1 is fully open; some gates open beyond it)."""
GATE_MAXIMUM = {"gt": 0.0, "le": 2.0}
"""pu: the maximum gate limit, above the minimum one."""
INERTIA = {"ge": 0.1, "le": 100.0}
"""s: the inertia constant H of a unit (2 to 10 s in practice)."""
TURBINE_COEFFICIENT = {"ge": 0.0, "le": 10.0}
"""pu/pu: a partial derivative of a linearised turbine's flow or power, as PSS/E's IEEEG3 takes
them (A13 = dq/dG, A21 = dP/dh; 1 and 1.5 for the ideal turbine at full gate, 0 to 3 in
practice)."""
TURBINE_COEFFICIENT_POSITIVE = {"ge": 0.01, "le": 10.0}
"""pu/pu: IEEEG3's A11 = dq/dh, whose product with TW is the flow lag's time constant, and
A23 = dP/dG, the static gain from gate to power (the operating gate is Pm0 / A23): both must be
positive (0.5 and 1 for the ideal turbine at full gate)."""
COMPENSATOR_TIME = {"ge": 0.001, "le": 1000.0}
"""s: the lag of a governor's lead-lag compensator, IEEEG2's T1 (0.5 to 50 s in the public
implementations' defaults; it divides, so 0 is refused: set a small value for no lag)."""
LEAD_TIME = {"ge": 0.0, "le": 1000.0}
"""s: a lead time constant, IEEEG2's T2 (0 for none; multiplies only)."""
CURVE_POWER = {"ge": 0.0, "le": 10.0}
"""pu: a power of a gate-power curve on the machine base, PIDGOV's P1, P2, P3 (up to some 1.1
at full gate; a turbine rated above its generator has more)."""
WATER_FACTOR = {"ge": 0.1, "le": 10.0}
"""1: PIDGOV's ATW, the factor on TW (1 in the public records; ATW TW is the water column's
time constant, which divides)."""
REGULATION_GAIN = {"ge": -10.0, "le": 10.0}
"""pu: WPIDHY's REG, the gain on (Pe - Pref): its droop on electrical power, negative as PSS/E
records give it (-0.05 for a 5 % droop); 0 for none; positive (a rising power opening the gate)
is accepted as PSS/E accepts it."""
POWER_LIMIT = {"ge": -10.0, "le": 1e6}
"""pu: a power limit on the machine base, WPIDHY's PMAX and PMIN; PSS/E records write a huge
PMAX (52001 in a PSS/E benchmark case) for none."""
TRANSDUCER_TIME = {"ge": 0.0, "le": 100.0}
"""s: a measurement lag that may be 0 (bypassed), WPIDHY's TREG; between 0 and 0.001 s it is
refused by the model (RK4 sub-steps), as SERVO_TIME's lower end."""
GATE_POWER = {"ge": 0.0, "le": 10.0}
"""pu: the power at a point of a gate-power curve (WPIDHY's P1, P2, P3), on the machine base."""
