"""Foot trajectories, per-foot phases and the ZMP reference of a footstep plan."""

from __future__ import annotations

import math

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._math import smoothstep5
from bipedlab.patterns._plan import Foothold, FootPhase, FootstepPlan, SwingProfile

SIDES = ("left", "right")


def swing_height(
    s: np.ndarray, t_single: float, swing: SwingProfile
) -> tuple[np.ndarray, np.ndarray]:
    """Sole height [m] and vertical velocity [m/s] over a swing, ``s`` = phase in [0, 1].

    Args:
        s: Normalised swing time, (t - t_liftoff) / t_single.
        t_single: Swing duration [s].
        swing: The profile (lift height, touchdown speed).

    Returns:
        ``(z, zdot)`` arrays shaped like ``s``.
    """
    h, D = swing.lift_height, t_single / 2.0
    vmax = swing.max_touchdown_velocity(t_single)
    if swing.touchdown_velocity > vmax + 1e-12:
        raise ParameterError(
            "touchdown_velocity",
            f"<= {vmax:.4g} m/s for this lift height and swing time (monotone descent)",
            swing.touchdown_velocity,
        )
    w = swing.touchdown_velocity * D / h
    a, b, c = 10 - 4 * w, 7 * w - 15, 6 - 3 * w
    s = np.asarray(s, dtype=float)
    z = np.empty_like(s)
    zd = np.empty_like(s)
    up = s < 0.5
    u = 2 * s[up]
    zs, dzs, _ = smoothstep5(u)
    z[up], zd[up] = h * zs, h * dzs / D
    u = 2 * s[~up] - 1
    zeta = u**3 * (a + b * u + c * u * u)
    dzeta = u * u * (3 * a + 4 * b * u + 5 * c * u * u)
    z[~up], zd[~up] = h * (1 - zeta), -h * dzeta / D
    return z, zd


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def foot_trajectories(
    plan: FootstepPlan, swing: SwingProfile, t: np.ndarray
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Sole positions, velocities and roll-pitch-yaw of both feet at times ``t``.

    Returns:
        ``(pos, vel, rpy)``: dicts by side of (N, 3) arrays in the world frame (ground z = 0).
    """
    holds = plan.footholds()
    pos, vel, rpy = {}, {}, {}
    for side in SIDES:
        mine = [f for f in holds if f.side == side]
        p = np.zeros((len(t), 3))
        v = np.zeros((len(t), 3))
        r = np.zeros((len(t), 3))
        first = mine[0]
        p[:, 0], p[:, 1], r[:, 2] = first.x, first.y, first.yaw
        for prev, nxt in zip(mine[:-1], mine[1:], strict=False):
            m = t >= nxt.t_liftoff
            if not np.any(m):
                continue
            s = np.clip((t[m] - nxt.t_liftoff) / plan.t_single, 0.0, 1.0)
            sig, dsig, _ = smoothstep5(s)
            air = s < 1.0
            dyaw = _wrap(nxt.yaw - prev.yaw)
            p[m, 0] = prev.x + (nxt.x - prev.x) * sig
            p[m, 1] = prev.y + (nxt.y - prev.y) * sig
            r[m, 2] = prev.yaw + dyaw * sig
            z, zd = swing_height(s, plan.t_single, swing)
            p[m, 2] = np.where(air, z, 0.0)
            vv = np.zeros((int(m.sum()), 3))
            vv[:, 0] = (nxt.x - prev.x) * dsig / plan.t_single
            vv[:, 1] = (nxt.y - prev.y) * dsig / plan.t_single
            vv[:, 2] = zd
            vv[~air] = 0.0
            v[m] = vv
        pos[side], vel[side], rpy[side] = p, v, r
    return pos, vel, rpy


def foot_phases(plan: FootstepPlan, t: np.ndarray) -> dict[str, np.ndarray]:
    """Per-foot :class:`FootPhase` codes (int8 arrays) at times ``t``."""
    holds = [f for f in plan.footholds() if f.step > 0]
    swinging = {s: np.zeros(len(t), bool) for s in SIDES}
    contact = {s: np.zeros(len(t), bool) for s in SIDES}
    for f in holds:
        swinging[f.side] |= (t >= f.t_liftoff) & (t < f.t_touchdown)
        if plan.t_contact > 0:
            contact[f.side] |= (t >= f.t_touchdown) & (t < f.t_touchdown + plan.t_contact)
    out = {}
    for side, other in zip(SIDES, SIDES[::-1], strict=True):
        ph = np.full(len(t), int(FootPhase.DOUBLE_SUPPORT), np.int8)
        ph[swinging[other]] = FootPhase.SUPPORT
        ph[contact[side]] = FootPhase.CONTACT
        ph[swinging[side]] = FootPhase.SWING
        out[side] = ph
    return out


def zmp_knots(plan: FootstepPlan) -> tuple[np.ndarray, np.ndarray]:
    """Knots of the piecewise-linear ZMP reference.

    The ZMP stays at the midpoint of the feet, moves to the first support foot during the last
    ``t_double`` of ``t_start``, sits at the support sole centre during each single support,
    moves linearly to the new support foot during each double support, and after the last
    step moves to the midpoint of the final footholds. Equal consecutive times mark a jump
    (``t_double == 0``).

    Returns:
        ``(times (K,), points (K, 2))``.
    """
    holds = plan.footholds()
    cur: dict[str, Foothold] = {"left": holds[0], "right": holds[1]}
    mid = (holds[0].xy + holds[1].xy) / 2.0
    ts = [0.0, plan.t_start - plan.t_double]
    ps = [mid, mid]
    for f in holds[2:]:
        support = cur["left" if f.side == "right" else "right"]
        ts += [f.t_liftoff, f.t_touchdown]
        ps += [support.xy, support.xy]
        cur[f.side] = f
    end = plan.t_start + plan.n_steps * plan.step_period
    mid_end = (cur["left"].xy + cur["right"].xy) / 2.0
    ts += [end, plan.duration]
    ps += [mid_end, mid_end]
    return np.array(ts), np.array(ps)


def zmp_reference(plan: FootstepPlan, t: np.ndarray) -> np.ndarray:
    """The planned ZMP (N, 2) [m] at times ``t`` (right-continuous at jumps)."""
    kt, kp = zmp_knots(plan)
    out = np.empty((len(t), 2))
    # right-continuous piecewise-linear interpolation that tolerates repeated knot times
    idx = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, len(kt) - 2)
    t0, t1 = kt[idx], kt[idx + 1]
    span = t1 - t0
    lam = np.where(span > 0, (t - t0) / np.where(span > 0, span, 1.0), 1.0)
    lam = np.clip(lam, 0.0, 1.0)
    for a in range(2):
        out[:, a] = kp[idx, a] + lam * (kp[idx + 1, a] - kp[idx, a])
    return out


def force_share(
    zmp: np.ndarray, foot_pos: dict[str, np.ndarray], phase: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
    """Share of the total vertical force carried by each foot (sums to 1).

    Single support: 1 on the foot on the ground. Double support: the ZMP projected on the
    segment between the two sole centres splits the load like a lever (ZMP on the left sole ->
    all on the left).
    """
    on_l = phase["left"] != FootPhase.SWING
    on_r = phase["right"] != FootPhase.SWING
    pl, pr = foot_pos["left"][:, :2], foot_pos["right"][:, :2]
    d = pl - pr
    dd = np.maximum(np.sum(d * d, axis=1), 1e-12)
    alpha = np.clip(np.sum((zmp - pr) * d, axis=1) / dd, 0.0, 1.0)
    left = np.where(on_l & on_r, alpha, np.where(on_l, 1.0, 0.0))
    right = np.where(on_l & on_r, 1.0 - alpha, np.where(on_r, 1.0, 0.0))
    return {"left": left, "right": right}
