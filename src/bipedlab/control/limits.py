"""Contact limits of seed 001 eqs. (6)-(7): ZMP inside the sole and no slip.

Foot wrench (f, tau) about the sole centre, world-aligned axes, f_z > 0 pushing the foot up::

    -x_toe f_z < tau_y < -x_heel f_z          (ZMP x in (x_heel, x_toe); x_heel < 0)      (6)
    y_e2 f_z  < tau_x <  y_e1 f_z             (ZMP y in (y_e2, y_e1); y_e2 < 0 < y_e1)
    |f_x|, |f_y| < mu f_z,   |tau_z| < mu_z f_z                                          (7)

The seed prints ``tau_z < mu_z f_z``; the yaw moment can slip either way, so we check |tau_z|.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_range
from bipedlab._typing import FloatArray

__all__ = ["ContactLimitReport", "SoleLimits", "check_contact_limits"]


@dataclass(frozen=True)
class SoleLimits:
    """Sole rectangle relative to the point the wrench is given about, and friction: the
    contact limits of eqs. (6)-(7) (the robot's physical sole is
    :class:`bipedlab.robots.SoleGeometry`; :meth:`rectangle` builds these limits from it).

    Fields:
        x_toe: toe edge [m], > 0.
        x_heel: heel edge [m], < 0.
        y_e1: left (+y) edge [m], > 0.
        y_e2: right (-y) edge [m], < 0.
        mu: translational friction coefficient [-], > 0.
        mu_z: yaw friction coefficient [m], > 0.
        min_force_N: below this f_z the foot counts as not in contact (no limits apply) [N].
    """

    x_toe: float
    x_heel: float
    y_e1: float
    y_e2: float
    mu: float = 0.8
    mu_z: float = 0.02
    min_force_N: float = 1.0

    def __post_init__(self) -> None:
        check_range("x_toe", self.x_toe, 0.0, lo_open=True, unit="m")
        check_range("x_heel", self.x_heel, hi=0.0, hi_open=True, unit="m")
        check_range("y_e1", self.y_e1, 0.0, lo_open=True, unit="m")
        check_range("y_e2", self.y_e2, hi=0.0, hi_open=True, unit="m")
        check_range("mu", self.mu, 0.0, lo_open=True)
        check_range("mu_z", self.mu_z, 0.0, lo_open=True, unit="m")
        check_range("min_force_N", self.min_force_N, 0.0, lo_open=True, unit="N")

    @classmethod
    def rectangle(cls, length_m: float, width_m: float, **kw: float) -> SoleLimits:
        """A sole centred on the wrench point (e.g. HRP-2LR toe-heel 0.17 m, seed 001 Table I)."""
        ln = check_range("length_m", length_m, 0.0, lo_open=True, unit="m")
        wd = check_range("width_m", width_m, 0.0, lo_open=True, unit="m")
        return cls(x_toe=ln / 2, x_heel=-ln / 2, y_e1=wd / 2, y_e2=-wd / 2, **kw)


@dataclass(frozen=True)
class ContactLimitReport:
    """Which limits of eqs. (6)-(7) a foot wrench violates.

    Fields:
        in_contact: f_z >= min_force_N.
        zmp: ZMP (x, y) = (-tau_y/f_z, tau_x/f_z) [m], NaN when not in contact.
        violated: names among ``zmp_toe, zmp_heel, zmp_left, zmp_right, slip_x, slip_y,
            slip_yaw`` (empty when not in contact).
    """

    in_contact: bool
    zmp: tuple[float, float]
    violated: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """No limit violated."""
        return not self.violated


def check_contact_limits(f: FloatArray, tau: FloatArray, sole: SoleLimits) -> ContactLimitReport:
    """Check eqs. (6)-(7) for one foot wrench (f [N], tau [N m], each length 3)."""
    ff = np.asarray(f, float).reshape(-1)
    tt = np.asarray(tau, float).reshape(-1)
    if ff.size != 3 or tt.size != 3 or not (np.isfinite(ff).all() and np.isfinite(tt).all()):
        raise ParameterError("f, tau", "two finite 3-vectors", (f, tau))
    fx, fy, fz = ff
    tx, ty, tz = tt
    if fz < sole.min_force_N:
        return ContactLimitReport(False, (float("nan"), float("nan")), ())
    bad = []
    if not -sole.x_toe * fz < ty:
        bad.append("zmp_toe")
    if not ty < -sole.x_heel * fz:
        bad.append("zmp_heel")
    if not tx < sole.y_e1 * fz:
        bad.append("zmp_left")
    if not sole.y_e2 * fz < tx:
        bad.append("zmp_right")
    if not abs(fx) < sole.mu * fz:
        bad.append("slip_x")
    if not abs(fy) < sole.mu * fz:
        bad.append("slip_y")
    if not abs(tz) < sole.mu_z * fz:
        bad.append("slip_yaw")
    return ContactLimitReport(True, (float(-ty / fz), float(tx / fz)), tuple(bad))
