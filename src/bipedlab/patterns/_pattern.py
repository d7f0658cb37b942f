"""The walking pattern: everything a stabiliser needs, sampled at the control period."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bipedlab._constants import GRAVITY
from bipedlab._params import check_range
from bipedlab.kinematics import LegGeometry, ReachabilityError, leg_ik, rpy_to_matrix
from bipedlab.patterns._com import lipm_com, preview_com, preview_gains
from bipedlab.patterns._feet import (
    SIDES,
    foot_phases,
    foot_trajectories,
    force_share,
    zmp_knots,
    zmp_reference,
)
from bipedlab.patterns._plan import FootPhase, FootstepPlan, SwingProfile


@dataclass
class WalkingPattern:
    """A walking pattern sampled every ``dt`` (world frame: x forward at start, z up, flat
    ground at z = 0).

    Attributes:
        generator: ``"lipm"`` or ``"preview"``.
        plan: The footstep plan.
        swing: The swing-foot profile.
        dt: Sample time [s].
        z_c: CoM height above the ground [m].
        g: Gravity [m/s^2].
        t: (N,) sample times [s].
        com: (N, 3) CoM position [m] (z = z_c).
        com_vel: (N, 3) CoM velocity [m/s].
        com_acc: (N, 3) CoM acceleration [m/s^2].
        zmp_ref: (N, 2) planned ZMP [m].
        body_pos: (N, 3) body-origin position [m] = CoM + Rz(yaw) @ body_offset.
        body_rpy: (N, 3) body roll, pitch, yaw [rad] (roll = pitch = 0, yaw = mean foot yaw).
        body_offset: (3,) constant offset body origin - CoM in the body's heading frame [m].
        foot_pos: side -> (N, 3) sole position [m].
        foot_vel: side -> (N, 3) sole velocity [m/s].
        foot_rpy: side -> (N, 3) foot roll, pitch, yaw [rad].
        phase: side -> (N,) int8 :class:`FootPhase` codes.
        support: side -> (N,) bool, the foot is planned on the ground.
        force_share: side -> (N,) share of the total vertical force on that foot (sum 1).
    """

    generator: str
    plan: FootstepPlan
    swing: SwingProfile
    dt: float
    z_c: float
    g: float
    t: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    com_acc: np.ndarray
    zmp_ref: np.ndarray
    body_pos: np.ndarray
    body_rpy: np.ndarray
    body_offset: np.ndarray
    foot_pos: dict[str, np.ndarray]
    foot_vel: dict[str, np.ndarray]
    foot_rpy: dict[str, np.ndarray]
    phase: dict[str, np.ndarray]
    support: dict[str, np.ndarray]
    force_share: dict[str, np.ndarray]
    extras: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t)

    def cart_table_zmp(self) -> np.ndarray:
        """ZMP of the cart-table / LIPM model for the generated CoM, ``x - (z_c/g) x''``,
        (N, 2) [m]."""
        return self.com[:, :2] - (self.z_c / self.g) * self.com_acc[:, :2]

    def foot_forces(self, mass: float) -> dict[str, np.ndarray]:
        """Planned vertical ground-reaction force on each foot [N]: the share of
        ``mass * (g + z'')`` given by the ZMP position (see :attr:`force_share`).

        Args:
            mass: Total robot mass [kg], > 0.
        """
        check_range("mass", mass, 0.0, None, lo_open=True, unit="kg")
        total = mass * (self.g + self.com_acc[:, 2])
        return {s: self.force_share[s] * total for s in SIDES}

    def body_rotation(self, i: int) -> np.ndarray:
        """Body orientation (3, 3) at sample ``i``."""
        return rpy_to_matrix(*self.body_rpy[i])

    def foot_rotation(self, i: int, side: str) -> np.ndarray:
        """Foot orientation (3, 3) at sample ``i``."""
        return rpy_to_matrix(*self.foot_rpy[side][i])

    def index_at(self, time: float) -> int:
        """Index of the sample at or just before ``time`` [s] (clipped to the pattern)."""
        return int(np.clip(math.floor(time / self.dt + 1e-9), 0, len(self.t) - 1))

    def joint_angles(
        self,
        geom: LegGeometry,
        *,
        body_offset: Any = None,
        clamp: bool = False,
    ) -> np.ndarray:
        """Joint angles (N, 12) from inverse kinematics, left leg then right leg.

        Args:
            geom: Leg dimensions.
            body_offset: Override of :attr:`body_offset` (3,) [m], the constant offset from
                the CoM to the body origin in the heading frame.
            clamp: Passed to :func:`bipedlab.kinematics.leg_ik`.

        Raises:
            ReachabilityError: With ``sample`` set, if a pose is out of reach.
        """
        off = self.body_offset if body_offset is None else np.asarray(body_offset, float)
        q = np.empty((len(self.t), 12))
        for i in range(len(self.t)):
            Rb = rpy_to_matrix(*self.body_rpy[i])
            pb = self.com[i] + Rb @ off
            for j, side in enumerate(SIDES):
                Rf = rpy_to_matrix(*self.foot_rpy[side][i])
                try:
                    q[i, 6 * j : 6 * j + 6] = leg_ik(
                        geom, Rb.T @ (self.foot_pos[side][i] - pb), Rb.T @ Rf, side, clamp=clamp
                    )
                except ReachabilityError as e:
                    raise ReachabilityError(
                        e.side, e.p_foot, e.distance, e.lo, e.hi, e.reason, e.excess, sample=i
                    ) from None
        return q

    def sample(self, i: int) -> dict[str, Any]:
        """Everything at sample ``i`` as plain values (for a controller tick)."""
        return {
            "t": float(self.t[i]),
            "com": self.com[i].copy(),
            "com_vel": self.com_vel[i].copy(),
            "zmp_ref": self.zmp_ref[i].copy(),
            "body_pos": self.body_pos[i].copy(),
            "body_rpy": self.body_rpy[i].copy(),
            **{f"foot_pos_{s}": self.foot_pos[s][i].copy() for s in SIDES},
            **{f"foot_rpy_{s}": self.foot_rpy[s][i].copy() for s in SIDES},
            **{f"phase_{s}": FootPhase(int(self.phase[s][i])) for s in SIDES},
            **{f"force_share_{s}": float(self.force_share[s][i]) for s in SIDES},
        }


def _check_common(z_c: float, dt: float, plan: FootstepPlan, g: float) -> int:
    check_range("z_c", z_c, 0.0, 10.0, lo_open=True, unit="m")
    check_range("dt", dt, 0.0, 0.1, lo_open=True, unit="s")
    check_range("g", g, 0.0, 100.0, lo_open=True, unit="m/s^2")
    return int(round(plan.duration / dt)) + 1


def _assemble(
    generator: str,
    plan: FootstepPlan,
    swing: SwingProfile,
    dt: float,
    z_c: float,
    g: float,
    t: np.ndarray,
    xy: np.ndarray,
    vxy: np.ndarray,
    axy: np.ndarray,
    zmp: np.ndarray,
    body_offset: Any,
    extras: dict[str, Any],
) -> WalkingPattern:
    n = len(t)
    com = np.column_stack([xy, np.full(n, z_c)])
    com_vel = np.column_stack([vxy, np.zeros(n)])
    com_acc = np.column_stack([axy, np.zeros(n)])
    pos, vel, rpy = foot_trajectories(plan, swing, t)
    phase = foot_phases(plan, t)
    support = {s: phase[s] != FootPhase.SWING for s in SIDES}
    yl, yr = rpy["left"][:, 2], rpy["right"][:, 2]
    yaw = yr + 0.5 * ((yl - yr + np.pi) % (2 * np.pi) - np.pi)
    body_rpy = np.column_stack([np.zeros(n), np.zeros(n), yaw])
    off = np.zeros(3) if body_offset is None else np.asarray(body_offset, dtype=float)
    if off.shape != (3,) or not np.all(np.isfinite(off)):
        from bipedlab._errors import ParameterError

        raise ParameterError("body_offset", "a finite 3-vector [m]", body_offset)
    cy, sy = np.cos(yaw), np.sin(yaw)
    body_pos = com + np.column_stack(
        [cy * off[0] - sy * off[1], sy * off[0] + cy * off[1], np.full(n, off[2])]
    )
    return WalkingPattern(
        generator=generator,
        plan=plan,
        swing=swing,
        dt=dt,
        z_c=z_c,
        g=g,
        t=t,
        com=com,
        com_vel=com_vel,
        com_acc=com_acc,
        zmp_ref=zmp,
        body_pos=body_pos,
        body_rpy=body_rpy,
        body_offset=off,
        foot_pos=pos,
        foot_vel=vel,
        foot_rpy=rpy,
        phase=phase,
        support=support,
        force_share=force_share(zmp, pos, phase),
        extras=extras,
    )


def lipm_pattern(
    plan: FootstepPlan,
    z_c: float,
    dt: float,
    *,
    swing: SwingProfile | None = None,
    body_offset: Any = None,
    g: float = GRAVITY,
) -> WalkingPattern:
    """Walking pattern from the 3-D linear inverted pendulum mode (Kajita et al. 2001).

    The CoM moves on the horizontal plane ``z = z_c`` as a linear inverted pendulum about the
    planned ZMP: at the support sole centre during single support (Kajita 2001's point-foot
    3D-LIPM) and, when ``plan.t_double > 0``, moving linearly from one foot to the next during
    double support. The bounded (non-diverging) solution is computed in closed form
    (:func:`lipm_com`); the CoM starts at rest over the feet's midpoint and ends at rest over
    the final midpoint, to within ``exp(-sqrt(g/z_c) * t)`` of the standing times.

    Args:
        plan: Footstep plan.
        z_c: CoM height above the ground [m].
        dt: Sample time [s] (the control period).
        swing: Swing profile (default :class:`SwingProfile`).
        body_offset: Constant body-origin offset from the CoM in the heading frame [m].
        g: Gravity [m/s^2].

    Returns:
        The pattern.
    """
    n = _check_common(z_c, dt, plan, g)
    swing = swing or SwingProfile()
    t = np.arange(n) * dt
    kt, kp = zmp_knots(plan)
    x, xd, xdd = lipm_com(kt, kp, t, z_c, g)
    return _assemble(
        "lipm", plan, swing, dt, z_c, g, t, x, xd, xdd, zmp_reference(plan, t), body_offset, {}
    )


def preview_pattern(
    plan: FootstepPlan,
    z_c: float,
    dt: float,
    *,
    swing: SwingProfile | None = None,
    body_offset: Any = None,
    preview_time: float = 1.6,
    q_e: float = 1.0,
    r: float = 1e-6,
    g: float = GRAVITY,
) -> WalkingPattern:
    """Walking pattern from ZMP preview control of the cart-table model (Kajita et al. 2003).

    Args:
        plan: Footstep plan.
        z_c: CoM height above the ground [m].
        dt: Sample time [s] (also the preview controller's period).
        swing: Swing profile (default :class:`SwingProfile`).
        body_offset: Constant body-origin offset from the CoM in the heading frame [m].
        preview_time: Preview horizon [s] (Kajita 2003: 1.6 s).
        q_e: Weight on the ZMP error (Kajita 2003: 1).
        r: Weight on the jerk increment (Kajita 2003: 1e-6).
        g: Gravity [m/s^2].

    Returns:
        The pattern; ``extras["zmp_model"]`` holds the cart-table ZMP of the servo's state.
    """
    n = _check_common(z_c, dt, plan, g)
    swing = swing or SwingProfile()
    t = np.arange(n) * dt
    zmp = zmp_reference(plan, t)
    gains = preview_gains(z_c, dt, preview_time=preview_time, q_e=q_e, r=r, g=g)
    x, xd, xdd, p = preview_com(zmp, gains)
    return _assemble(
        "preview",
        plan,
        swing,
        dt,
        z_c,
        g,
        t,
        x,
        xd,
        xdd,
        zmp,
        body_offset,
        {"zmp_model": p, "gains": gains},
    )


#: Pattern generators by name (for the ``walk --pattern`` option).
GENERATORS = {"lipm": lipm_pattern, "preview": preview_pattern}
