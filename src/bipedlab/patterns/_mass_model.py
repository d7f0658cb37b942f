"""The rigid-body mass model of a 12-DOF biped that the running pattern believes in, and its
whole-body CoM, linear and centroidal angular momentum (pure numpy, no simulator)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedlab._params import check_int, check_range
from bipedlab.kinematics import LEG_ORDER, LegGeometry, rpy_to_matrix, side_sign

__all__ = ["MassModel", "whole_body_momentum"]


@dataclass(frozen=True)
class MassModel:
    """Rigid-body mass model of a 12-DOF biped for the pattern (pure numpy, no simulator).

    Every part is a rigid body with a diagonal inertia about its own centre in its frame.
    Body parts are fixed in the body frame; leg parts are fixed in one of the leg's six joint
    frames (0 hip yaw ... 5 ankle roll, the chain of :mod:`bipedlab.kinematics`: frames 0-2 at
    the hip, 3 at the knee, 4-5 at the ankle), given for the **left** leg (the right leg's are
    mirrored in y).

    Attributes:
        body: tuples ``(mass [kg], centre (3,) [m] in the body frame, inertia diag (3,)
            [kg m^2])``.
        leg: tuples ``(frame index in [0, 5], mass [kg], centre (3,) [m] in that frame,
            inertia diag (3,) [kg m^2])``.
    """

    body: tuple[tuple[float, tuple[float, float, float], tuple[float, float, float]], ...]
    leg: tuple[tuple[int, float, tuple[float, float, float], tuple[float, float, float]], ...]

    def __post_init__(self) -> None:
        for m, _, inertia in self.body:
            check_range("body mass", m, 0.0, lo_open=True, unit="kg")
            for v in inertia:
                check_range("body inertia", v, 0.0, unit="kg m^2")
        for f, m, _, inertia in self.leg:
            check_int("leg frame", f, 0, 5)
            check_range("leg mass", m, 0.0, lo_open=True, unit="kg")
            for v in inertia:
                check_range("leg inertia", v, 0.0, unit="kg m^2")

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return sum(b[0] for b in self.body) + 2 * sum(lk[1] for lk in self.leg)


def vee(w_hat: np.ndarray) -> np.ndarray:
    """Angular velocities (N, 3) from (N, 3, 3) near-skew matrices ``dR/dt R^T`` (or
    ``R^T dR/dt``): the axial vector of their skew part, ``(W - W^T)^vee / 2``."""
    return (
        np.stack(
            [
                w_hat[:, 2, 1] - w_hat[:, 1, 2],
                w_hat[:, 0, 2] - w_hat[:, 2, 0],
                w_hat[:, 1, 0] - w_hat[:, 0, 1],
            ],
            -1,
        )
        / 2
    )


def _rot(axis: int, a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    r = np.zeros(a.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r[..., axis, axis] = 1.0
    r[..., i, i], r[..., i, j], r[..., j, i], r[..., j, j] = c, -s, s, c
    return r


def _parts(
    model: MassModel, geom: LegGeometry, body_pos: np.ndarray, body_rot: np.ndarray, q: np.ndarray
) -> list[tuple[float, np.ndarray, np.ndarray, np.ndarray]]:
    """(mass, world centre (N,3), world rotation (N,3,3), inertia diag) of every part."""
    n = len(q)
    out = []
    for m, c, inertia in model.body:
        out.append(
            (m, body_pos + body_rot @ np.asarray(c, float), body_rot, np.asarray(inertia, float))
        )
    for j, side in enumerate(LEG_ORDER):
        sg = side_sign(side)
        qq = q[:, 6 * j : 6 * j + 6]
        r = [_rot(2, qq[:, 0])]
        r.append(r[0] @ _rot(0, qq[:, 1]))
        r.append(r[1] @ _rot(1, qq[:, 2]))
        r.append(r[2] @ _rot(1, qq[:, 3]))
        r.append(r[3] @ _rot(1, qq[:, 4]))
        r.append(r[4] @ _rot(0, qq[:, 5]))
        hip = np.broadcast_to(np.array([0.0, sg * geom.hip_offset_y, geom.hip_offset_z]), (n, 3))
        knee = hip + r[2] @ np.array([0.0, 0.0, -geom.thigh])
        ankle = knee + r[3] @ np.array([0.0, 0.0, -geom.shank])
        origin = (hip, hip, hip, knee, ankle, ankle)
        for f, m, c, inertia in model.leg:
            cc = np.array([c[0], sg * c[1], c[2]], float)
            rw = body_rot @ r[f]
            x = body_pos + np.einsum("nij,nj->ni", body_rot, origin[f] + r[f] @ cc)
            out.append((m, x, rw, np.asarray(inertia, float)))
    return out


def whole_body_momentum(
    model: MassModel,
    geom: LegGeometry,
    body_pos: np.ndarray,
    body_rpy: np.ndarray,
    q: np.ndarray,
    dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Whole-body CoM, linear momentum, centroidal angular momentum and locked inertia.

    Velocities by central differences of the sampled motion (second order in ``dt``).

    Args:
        model: the :class:`MassModel`.
        geom: leg dimensions.
        body_pos: body-origin positions (N, 3) [m].
        body_rpy: body roll, pitch, yaw (N, 3) [rad].
        q: joint angles (N, 12) [rad], left leg then right.
        dt: sampling period [s], > 0.

    Returns:
        ``com`` (N, 3) [m], ``P`` (N, 3) [kg m/s], ``L`` about the CoM (N, 3) [kg m^2/s] and
        the composite (locked) inertia about the CoM ``I_c`` (N, 3, 3) [kg m^2], world axes.
    """
    check_range("dt", dt, 0.0, lo_open=True, unit="s")
    q = np.asarray(q, float)
    rb = np.array([rpy_to_matrix(*r) for r in np.asarray(body_rpy, float)])
    parts = _parts(model, geom, np.asarray(body_pos, float), rb, q)
    m_tot = sum(p[0] for p in parts)
    com = sum(m * x for m, x, _, _ in parts) / m_tot
    vcom = np.gradient(com, dt, axis=0)
    ang = np.zeros_like(com)
    i_c = np.zeros((len(q), 3, 3))
    eye = np.eye(3)
    for m, x, r, inertia in parts:
        v = np.gradient(x, dt, axis=0)
        w_hat = np.gradient(r, dt, axis=0) @ np.transpose(r, (0, 2, 1))
        w = vee(w_hat)
        i_w = np.einsum("nij,j,nkj->nik", r, inertia, r)
        d = x - com
        ang += m * np.cross(d, v - vcom) + np.einsum("nij,nj->ni", i_w, w)
        i_c += i_w + m * (
            np.einsum("ni,ni->n", d, d)[:, None, None] * eye - np.einsum("ni,nj->nij", d, d)
        )
    return com, m_tot * vcom, ang, i_c
