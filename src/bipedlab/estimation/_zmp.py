"""ZMP from foot sensors, support polygons and point-in-polygon tests.

Sign convention: forces and torques are those the **ground exerts on the robot** (through the
sole), in world-aligned axes (rotate sensor-frame readings by the sensor's orientation first);
``f_z > 0`` while standing. The ground is the plane ``z = ground_z``.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_range


def _arr(v: Any, shape_tail: tuple[int, ...], name: str, what: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.ndim == len(shape_tail):
        a = a[None]
    if a.ndim != len(shape_tail) + 1 or a.shape[1:] != shape_tail or not np.all(np.isfinite(a)):
        raise ParameterError(name, what, v)
    return a


class ZmpEstimate(NamedTuple):
    """ZMP from several force/torque sensors.

    Attributes:
        per_foot: (k, 2) ZMP of each foot [m] (NaN where ``f_z < min_fz``).
        fz: (k,) vertical force of each foot [N].
        combined: (2,) ZMP of all feet together [m] (NaN where the total ``f_z < min_fz``).
    """

    per_foot: np.ndarray
    fz: np.ndarray
    combined: np.ndarray


def zmp_from_wrenches(
    forces: Any,
    torques: Any,
    sensor_positions: Any,
    *,
    ground_z: float = 0.0,
    min_fz: float = 1.0,
) -> ZmpEstimate:
    """ZMP per foot and combined from 6-axis force/torque sensors (Kajita et al., *Introduction
    to Humanoid Robotics*, eqs. 3.26-3.30).

    For a sensor at ``s`` with height ``d = s_z - ground_z`` above the ground::

        p_x = s_x - (tau_y + d f_x) / f_z,      p_y = s_y + (tau_x - d f_y) / f_z

    and the combined ZMP is the ``f_z``-weighted mean, computed from the summed moments.

    Args:
        forces: (k, 3) or (3,) ground reaction forces [N].
        torques: (k, 3) or (3,) ground reaction torques about the sensor points [N m].
        sensor_positions: (k, 3) or (3,) sensor points in the world [m].
        ground_z: Ground height [m].
        min_fz: Vertical force below which a ZMP is undefined (NaN) [N], > 0.

    Returns:
        :class:`ZmpEstimate`.
    """
    f = _arr(forces, (3,), "forces", "(k, 3) finite forces [N]")
    tau = _arr(torques, (3,), "torques", "(k, 3) finite torques [N m]")
    s = _arr(sensor_positions, (3,), "sensor_positions", "(k, 3) finite positions [m]")
    if not (len(f) == len(tau) == len(s)):
        raise ParameterError("torques", f"as many rows as forces ({len(f)})", tau.shape)
    check_range("min_fz", min_fz, 0.0, None, lo_open=True, unit="N")
    d = s[:, 2] - float(ground_z)
    fz = f[:, 2]
    mx = s[:, 0] * fz - (tau[:, 1] + d * f[:, 0])  # = p_x * f_z
    my = s[:, 1] * fz + (tau[:, 0] - d * f[:, 1])  # = p_y * f_z
    ok = fz >= min_fz
    safe = np.where(ok, fz, 1.0)
    per = np.where(ok[:, None], np.column_stack([mx / safe, my / safe]), np.nan)
    total = float(fz.sum())
    comb = np.array([mx.sum() / total, my.sum() / total]) if total >= min_fz else np.full(2, np.nan)
    return ZmpEstimate(per_foot=per, fz=fz, combined=comb)


def zmp_from_point_forces(
    positions: Any, forces: Any, *, min_force: float = 1.0, clip_negative: bool = True
) -> np.ndarray:
    """Centre of pressure of vertical point forces (e.g. four FSRs per sole, seed 000).

    Args:
        positions: (n, 2) or (n, 3) sensor points in the world [m] (z ignored).
        forces: (n,) vertical forces [N], or (n, 3) forces of which the z component is used.
        min_force: Total force below which the CoP is undefined (NaN) [N], > 0.
        clip_negative: Treat negative readings (noise; an FSR cannot pull) as 0.

    Returns:
        (2,) CoP [m], or NaNs when the total force is below ``min_force``.
    """
    p = np.asarray(positions, dtype=float)
    fz = np.asarray(forces, dtype=float)
    if fz.ndim == 2 and fz.shape[1] == 3:
        fz = fz[:, 2]
    if p.ndim != 2 or p.shape[1] not in (2, 3) or not np.all(np.isfinite(p)):
        raise ParameterError("positions", "(n, 2) or (n, 3) finite positions [m]", positions)
    if fz.shape != (len(p),) or not np.all(np.isfinite(fz)):
        raise ParameterError("forces", f"{len(p)} finite forces [N]", forces)
    check_range("min_force", min_force, 0.0, None, lo_open=True, unit="N")
    if clip_negative:
        fz = np.maximum(fz, 0.0)
    total = float(fz.sum())
    if total < min_force:
        return np.full(2, np.nan)
    return (p[:, :2] * fz[:, None]).sum(axis=0) / total


def _foot_xy_yaw(pose: Any) -> tuple[np.ndarray, np.ndarray]:
    """(origin xy, 2x2 in-plane rotation) of a foot pose given as (x, y, yaw) or (p, R)."""
    if isinstance(pose, tuple | list) and len(pose) == 2:
        p = np.asarray(pose[0], dtype=float)
        R = np.asarray(pose[1], dtype=float)
        if p.shape != (3,) or R.shape != (3, 3):
            raise ParameterError("foot_poses", "items (x, y, yaw) or (p (3,), R (3, 3))", pose)
        return p[:2], R[:2, :2]
    a = np.asarray(pose, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ParameterError("foot_poses", "items (x, y, yaw) or (p (3,), R (3, 3))", pose)
    c, s = math.cos(a[2]), math.sin(a[2])
    return a[:2], np.array([[c, -s], [s, c]])


def convex_hull(points: Any) -> np.ndarray:
    """Convex hull (M, 2), counter-clockwise, of 2-D points (Andrew's monotone chain)."""
    pts = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)
    if len(pts) <= 2:
        return pts

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[np.ndarray] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-15:
            lower.pop()
        lower.append(p)
    upper: list[np.ndarray] = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-15:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def support_polygon(
    foot_poses: Any, sole_size: Any, *, sole_offset: Any = (0.0, 0.0)
) -> np.ndarray:
    """Support polygon: convex hull of the rectangular soles of the feet on the ground.

    Args:
        foot_poses: Sequence of the poses of the feet in contact, each ``(x, y, yaw)`` or
            ``(p (3,), R (3, 3))`` (sole frame; a tilted foot is projected on the ground).
        sole_size: ``(length, width)`` of a sole [m] (along the foot's x and y).
        sole_offset: Sole-rectangle centre relative to the sole-frame origin, in the foot's
            x-y [m] (e.g. the ankle is not centred on the sole).

    Returns:
        (M, 2) polygon vertices, counter-clockwise (empty (0, 2) without feet).
    """
    size = np.asarray(sole_size, dtype=float)
    if size.shape != (2,) or np.any(size <= 0) or not np.all(np.isfinite(size)):
        raise ParameterError("sole_size", "(length, width) > 0 [m]", sole_size)
    off = np.asarray(sole_offset, dtype=float)
    if off.shape != (2,) or not np.all(np.isfinite(off)):
        raise ParameterError("sole_offset", "a finite (x, y) [m]", sole_offset)
    hx, hy = size / 2
    corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]) + off
    pts = []
    for pose in foot_poses:
        o, R2 = _foot_xy_yaw(pose)
        pts.append(corners @ R2.T + o)
    if not pts:
        return np.zeros((0, 2))
    return convex_hull(np.vstack(pts))


def polygon_margin(point: Any, polygon: Any) -> float:
    """Signed distance from a point to the boundary of a convex polygon [m]: positive inside,
    negative outside (``-inf`` for an empty polygon).

    Args:
        point: (2,) point (extra coordinates are ignored).
        polygon: (M, 2) convex polygon, counter-clockwise (as :func:`support_polygon` returns).
    """
    q = np.asarray(point, dtype=float).ravel()[:2]
    P = np.asarray(polygon, dtype=float).reshape(-1, 2)
    if len(P) == 0 or not np.all(np.isfinite(q)):
        return -math.inf
    if len(P) == 1:
        return -float(np.linalg.norm(q - P[0]))
    A = P
    B = np.roll(P, -1, axis=0)
    e = B - A
    ee = np.maximum(np.sum(e * e, axis=1), 1e-300)
    lam = np.clip(np.sum((q - A) * e, axis=1) / ee, 0.0, 1.0)
    dist = float(np.min(np.linalg.norm(A + lam[:, None] * e - q, axis=1)))
    if len(P) == 2:
        return -dist
    cross = e[:, 0] * (q[1] - A[:, 1]) - e[:, 1] * (q[0] - A[:, 0])
    return dist if np.all(cross >= 0.0) else -dist


def point_in_polygon(point: Any, polygon: Any, *, margin: float = 0.0) -> bool:
    """Whether ``point`` lies inside a convex CCW polygon by at least ``margin`` [m]
    (boundary counts as inside for ``margin == 0``; NaN points are outside)."""
    return polygon_margin(point, polygon) >= margin
