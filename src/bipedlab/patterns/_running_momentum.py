"""The momentum-consistent running pattern: body motion and joint angles that make the
multibody robot's linear momentum follow the pattern's CoM and keep its centroidal angular
momentum near zero (a resolved-momentum-like step, ``docs/running.md``).

(1) The body origin is moved by fixed-point iteration so that the :class:`MassModel`'s
whole-body CoM follows the pattern's CoM (linear momentum P = m c'); (2) ``momentum_iterations``
times, the body roll and pitch are given the angular velocity that cancels the centroidal
angular momentum of the legs, ``I_c dw = -L`` (roll/pitch rows of the locked inertia),
integrated and stripped of its moving average over one gait cycle (so the body does not drift:
what remains of L is its cycle mean, nearly constant), then (1) again.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from bipedlab.kinematics import LegGeometry, rpy_to_matrix
from bipedlab.patterns._mass_model import MassModel, vee, whole_body_momentum

__all__ = ["MomentumMotion", "body_rates", "momentum_consistent", "share_moment"]


class MomentumMotion(NamedTuple):
    """Result of :func:`momentum_consistent`.

    Attributes:
        body_pos: body-origin positions (N, 3) [m].
        body_rpy: body roll, pitch, yaw (N, 3) [rad].
        q: joint angles (N, 12) [rad], left leg then right.
        angular_momentum: the model's centroidal angular momentum L (N, 3) [kg m^2/s].
    """

    body_pos: np.ndarray
    body_rpy: np.ndarray
    q: np.ndarray
    angular_momentum: np.ndarray


def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average over n samples along axis 0, ends padded with the end values."""
    lo, hi = n // 2, n - 1 - n // 2
    xp = np.concatenate([np.repeat(x[:1], lo, 0), x, np.repeat(x[-1:], hi, 0)])
    cs = np.cumsum(np.concatenate([np.zeros((1,) + x.shape[1:]), xp]), axis=0)
    return (cs[n:] - cs[:-n]) / n


def body_rates(rpy: np.ndarray, dt: float) -> np.ndarray:
    """Body-frame angular velocity (N, 3) [rad/s] of R = Rz Ry Rx(rpy) by central differences."""
    r = np.array([rpy_to_matrix(*a) for a in rpy])
    return vee(np.transpose(r, (0, 2, 1)) @ np.gradient(r, dt, axis=0))


def momentum_consistent(
    com: np.ndarray,
    body: np.ndarray,
    q: np.ndarray,
    ik: Callable[[np.ndarray, np.ndarray], np.ndarray],
    *,
    model: MassModel,
    geom: LegGeometry,
    dt: float,
    cycle: float,
    iterations: int,
    momentum_iterations: int,
) -> MomentumMotion:
    """Body motion and joint angles consistent with the pattern's CoM and zero angular momentum.

    Args:
        com: the pattern's CoM (N, 3) [m].
        body: first guess of the body origin (N, 3) [m] (the body upright).
        q: joint angles of that first guess (N, 12) [rad].
        ik: joint angles (N, 12) of body positions (N, 3) and body roll-pitch-yaw (N, 3)
            for the pattern's feet.
        model: the robot's mass model (as the pattern believes it).
        geom: leg dimensions.
        dt: sampling period [s].
        cycle: one gait cycle [s] (the moving-average window of the body's attitude).
        iterations: fixed-point iterations of the CoM per pass, >= 1.
        momentum_iterations: angular-momentum corrections, >= 0.

    Returns:
        The :class:`MomentumMotion`.
    """
    rpy = np.zeros((len(com), 3))
    n_avg = max(int(round(cycle / dt)), 1)
    gain = np.ones(2)
    pred = ang_prev = np.zeros((len(com), 2))  # set by the previous iteration
    for it in range(momentum_iterations + 1):
        for _ in range(iterations):
            c, _, _, _ = whole_body_momentum(model, geom, body, rpy, q, dt)
            body = body + (com - c)
            q = ik(body, rpy)
        if it == momentum_iterations:
            break
        _, _, ang, i_c = whole_body_momentum(model, geom, body, rpy, q, dt)
        if it > 0:  # secant: L changed by gain x the locked-inertia prediction
            num = np.einsum("ni,ni->i", ang[:, :2] - ang_prev, pred)
            gain = np.clip(num / np.maximum(np.einsum("ni,ni->i", pred, pred), 1e-12), 0.1, 1.0)
        dw = -np.linalg.solve(i_c[:, :2, :2], ang[:, :2, None])[..., 0] / gain
        d_ang = np.cumsum(dw, axis=0) * dt
        d_ang -= _moving_average(d_ang, n_avg)
        rate = np.gradient(d_ang, dt, axis=0)
        pred = np.einsum("nij,nj->ni", i_c[:, :2, :2], rate)
        ang_prev = ang[:, :2].copy()
        rpy[:, :2] += d_ang
        q = ik(body, rpy)
    _, _, ang, _ = whole_body_momentum(model, geom, body, rpy, q, dt)
    return MomentumMotion(body, rpy, q, ang)


def share_moment(
    tau_d: np.ndarray, f_d: np.ndarray, angular_momentum: np.ndarray, dt: float
) -> np.ndarray:
    """``tau_d`` plus the residual moment about the CoM, ``dL/dt``, shared over the feet like
    the vertical force (roll and pitch components).

    Args:
        tau_d: designed foot moments (N, 2, 3) [N m] (not modified).
        f_d: designed foot forces (N, 2, 3) [N].
        angular_momentum: centroidal angular momentum L (N, 3) [kg m^2/s].
        dt: sampling period [s].

    Returns:
        The new designed moments (N, 2, 3) [N m].
    """
    moment = np.gradient(angular_momentum, dt, axis=0)
    fz = f_d[:, :, 2]
    tot = fz.sum(axis=1)
    share = np.where(tot[:, None] > 0, fz / np.where(tot > 0, tot, 1.0)[:, None], 0.0)
    out = tau_d.copy()
    out[:, :, :2] += share[:, :, None] * moment[:, None, :2]
    return out
