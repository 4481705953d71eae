"""The paper's example systems of secs. 3.0 and 4.1 and the numbers it prints for them."""
from __future__ import annotations

from ..models.governors.mechanical import MechanicalHydraulicGovernorParameters

TW, H, TE = 2.0, 4.0, 1.0
"""The paper's example system (sec. 3.0, sec. 4.1)."""

PAPER_FIG11 = {2: (0.28, 45.8), 3: (0.47, 22.2), 4: (0.71, 0.0)}
"""Fig. 11: gain K -> the printed crossover [rad/s] and phase margin [deg]"""
PAPER_TABLE1 = {("PI", "lumped"): (None, 19.5), ("PI", "travelling wave"): (None, 18.1),
                ("PID", "lumped"): (None, 20.0), ("PID", "travelling wave"): (0.54, 13.8)}
"""Table 1: the printed crossover [rad/s] (None: unreadable in the scan) and phase margin
[deg]"""
CONTROLLERS = {"PI": (2.0, 0.25, 0.0), "PID": (3.2, 0.48, 2.13)}
"""KP, KI, KD of Table 1 (no permanent droop in the loop, as in Fig. 10)"""
FIG16_RP = MechanicalHydraulicGovernorParameters().Rp
"""the permanent droop of Fig. 16: the Appendix plant's (the figure shows only 1/Rp)"""
