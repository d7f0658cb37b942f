"""Torque distribution of seed 001 eqs. (36)-(45), the force-difference reference (40)-(41)
and the foot elevation of eqs. (34)-(35).

Feet: every per-foot array of bipedlab's running stabiliser (these functions, and
:class:`bipedlab.control.running.RunningInputs` / ``RunningOutputs``) is ordered as
``kinematics.LEG_ORDER``: index 0 = left, 1 = right. Seed 001 numbers the feet differently:
**i = 1 is the right foot, i = 2 the left foot**; its ``f_1z``, ``p_1z``, ``tau_1`` are the
right foot's (index 1 here), ``f_2z``, ``p_2z``, ``tau_2`` the left foot's (index 0), and
``gamma`` is the share of foot i = 1 (right). This is the one place of that mapping
(:data:`SEED001_FOOT_NUMBER`). Signs:
tau_x about the midpoint of the feet is ``(w/2)(f_2z - f_1z)`` (left foot at +w/2), so a force
difference ``2 tau_x / w`` realises ``tau_x`` (eq. (41)).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from bipedlab._params import check_range
from bipedlab._typing import FloatArray
from bipedlab.kinematics import LEG_ORDER

__all__ = [
    "SEED001_FOOT_NUMBER",
    "Distribution",
    "RunPhase",
    "distribute_torque",
    "foot_elevation",
    "trim",
]

#: seed 001's number i of each foot (its ``f_iz``, ``p_iz``, ``tau_i``); not an array order
SEED001_FOOT_NUMBER: dict[str, int] = {"right": 1, "left": 2}
#: indices of the feet in the per-foot arrays (LEG_ORDER)
_LEFT, _RIGHT = LEG_ORDER.index("left"), LEG_ORDER.index("right")


class RunPhase(enum.Enum):
    """Running phase specified by the pattern (seed 001 section III-A)."""

    RIGHT = "right"
    LEFT = "left"
    DOUBLE = "double"
    FLIGHT = "flight"


def trim(x: float, lo: float, hi: float) -> float:
    """``trim(x, lo, hi)`` of eq. (41): x clipped into [lo, hi] (lo <= hi)."""
    return min(max(x, lo), hi)


@dataclass(frozen=True)
class Distribution:
    """Result of :func:`distribute_torque`.

    Fields:
        tau_s: foot torque references, shape (2, 2): rows (left, right), columns (x, y) [N m].
        df_z_s: force-difference reference Delta f_z^s = f_2z - f_1z (left minus right) [N].
        gamma: share of the right foot (seed's i = 1), in [0, 1] (1 at right support).
    """

    tau_s: FloatArray
    df_z_s: float
    gamma: float


def distribute_torque(
    phase: RunPhase,
    tau_bar: FloatArray,
    f_d: FloatArray,
    w: float,
    *,
    min_total_force_N: float = 1.0,
) -> Distribution:
    """Eqs. (36)-(45).

    Args:
        phase: pattern phase.
        tau_bar: LIP stabilising torque (tau_x_bar, tau_y_bar) [N m].
        f_d: designed foot forces, shape (2, 3), rows (left, right) [N] (only the z
            components are used).
        w: distance between the right and left feet [m], > 0.
        min_total_force_N: in double support, below this designed total force f_z^d the
            distribution is undefined (division by f_z^d in gamma); then gamma = 1/2 and
            Delta f_z^s = 0 [N], > 0.

    Returns:
        The :class:`Distribution`. In FLIGHT (not in the seed) all torque references are 0.
    """
    tx, ty = (float(v) for v in np.asarray(tau_bar, float)[:2])
    fd = np.asarray(f_d, float)
    f1d, f2d = float(fd[_RIGHT, 2]), float(fd[_LEFT, 2])
    ww = check_range("w", w, 0.0, lo_open=True, unit="m")
    dfd = f2d - f1d
    tau = np.zeros((2, 2))
    if phase is RunPhase.RIGHT:
        tau[_RIGHT] = (tx, ty)  # (36), (37)
        return Distribution(tau, dfd, 1.0)  # (40)
    if phase is RunPhase.LEFT:
        tau[_LEFT] = (tx, ty)  # (38), (39)
        return Distribution(tau, dfd, 0.0)  # (40)
    if phase is RunPhase.FLIGHT:
        return Distribution(tau, dfd, 0.5)
    fzd = f1d + f2d
    if fzd < min_total_force_N:
        dfs, gamma = 0.0, 0.5
    else:
        dfs = trim(2.0 * tx / ww + dfd, -fzd, fzd)  # (41)
        gamma = min(max((fzd - dfs) / (2.0 * fzd), 0.0), 1.0)
    rest = tx - ww * (dfs - dfd) / 2.0
    tau[_RIGHT] = (gamma * rest, gamma * ty)  # (42), (43)
    tau[_LEFT] = ((1.0 - gamma) * rest, (1.0 - gamma) * ty)  # (44), (45)
    return Distribution(tau, dfs, gamma)


def foot_elevation(p_z_d: FloatArray, dz_a: float | FloatArray, dz_b: float) -> FloatArray:
    """Eqs. (34)-(35): p_1z^s = p_1z^d + dz_a + dz_b/2, p_2z^s = p_2z^d + dz_a - dz_b/2 [m].

    ``p_z_d`` and the result are (left, right), so the right foot (i = 1) rises by dz_b/2 and
    the left (i = 2) sinks by it. ``dz_a`` may be one value (the impact absorber) or one per
    foot (a PO/PC per foot, (left, right)).
    """
    pz = np.asarray(p_z_d, float)
    half = np.empty(2)
    half[_RIGHT], half[_LEFT] = 0.5, -0.5
    out: FloatArray = pz + np.broadcast_to(np.asarray(dz_a, float), (2,)) + half * dz_b
    return out
