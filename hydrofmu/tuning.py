"""Governor tuning rules of the report (secs. 3.1-3.2), from the water starting time Tw and the
inertia constant H.

* ``transient_droop_ref7``: eqs. 19-20 (ref. 7, Dandeno, Kundur and Bayne):
  ``Rt = (Tw/H) [1.15 - (Tw - 1) 0.075]``, ``TR = Tw [5 - (Tw - 1) 0.5]``;
* ``transient_droop_hovey``: ref. 11, ``Rt = Tw/H``, ``TR = 4 Tw``;
* ``transient_droop_schleif_wilbor``: ref. 12, ``Rt = Tw/H``, ``TR = 5 Tw``;
* ``pi_gains``: the PI equivalent of a transient droop (sec. 3.2.1): ``KP = 1/Rt``,
  ``KI = KP/TR``;
* ``pid_hagihara``: eq. 21 (ref. 10): ``Rt = 1/KP = 0.625 Tw/H``, ``TR = KP/KI = 3.33 Tw``, and
  ``KD = KP Tw / 3`` (the scan of the KP/KD limit is unreadable; this reading gives the paper's
  KD = 2.13 for Tw = 2 s, H = 4 s). ``3.33`` is taken as 10/3, which gives the paper's KI.

Also the stability guides of sec. 3.1: the transient gain ``1/Rt`` should not exceed
``1.5 H / Tw``, and the crossover frequency is about ``1 / (2 H Rt)``.
"""
from __future__ import annotations

from dataclasses import dataclass

from .params import ParameterError


@dataclass(frozen=True)
class TransientDroop:
    Rt: float
    """transient droop [pu]"""
    TR: float
    """dashpot (reset) time constant [s]"""


@dataclass(frozen=True)
class PIDGains:
    KP: float
    """proportional gain [pu/pu]"""
    KI: float
    """integral gain [1/s]"""
    KD: float = 0.0
    """derivative gain [s]"""


def _check(Tw: float, H: float) -> None:
    for name, value in (("Tw", Tw), ("H", H)):
        if not (isinstance(value, (int, float)) and value > 0):
            raise ParameterError(f"tuning rule: {name} = {value!r} s: expected a number > 0")


def transient_droop_ref7(Tw: float, H: float) -> TransientDroop:
    """Eqs. 19-20 (ref. 7)."""
    _check(Tw, H)
    return TransientDroop(Rt=(Tw / H) * (1.15 - (Tw - 1.0) * 0.075),
                          TR=Tw * (5.0 - (Tw - 1.0) * 0.5))


def transient_droop_hovey(Tw: float, H: float) -> TransientDroop:
    """Ref. 11: Rt = Tw/H, TR = 4 Tw."""
    _check(Tw, H)
    return TransientDroop(Rt=Tw / H, TR=4.0 * Tw)


def transient_droop_schleif_wilbor(Tw: float, H: float) -> TransientDroop:
    """Ref. 12: Rt = Tw/H, TR = 5 Tw."""
    _check(Tw, H)
    return TransientDroop(Rt=Tw / H, TR=5.0 * Tw)


def pi_gains(droop: TransientDroop) -> PIDGains:
    """The PI governor equivalent to a transient droop governor (sec. 3.2.1)."""
    return PIDGains(KP=1.0 / droop.Rt, KI=1.0 / (droop.Rt * droop.TR))


def pid_hagihara(Tw: float, H: float) -> PIDGains:
    """Eq. 21 (ref. 10): the PID tuning with 60 % more transient gain than the PI rules."""
    _check(Tw, H)
    kp = H / (0.625 * Tw)
    return PIDGains(KP=kp, KI=kp / (10.0 / 3.0 * Tw), KD=kp * Tw / 3.0)


def max_transient_gain(Tw: float, H: float) -> float:
    """Stability guide of sec. 3.1: 1/Rt should not exceed 1.5 H / Tw."""
    _check(Tw, H)
    return 1.5 * H / Tw


def crossover_estimate(H: float, Rt: float) -> float:
    """Approximate crossover frequency of the speed loop, 1 / (2 H Rt) [rad/s] (sec. 3.1)."""
    if not (H > 0 and Rt > 0):
        raise ParameterError(f"crossover estimate: H = {H!r}, Rt = {Rt!r}: expected > 0")
    return 1.0 / (2.0 * H * Rt)
