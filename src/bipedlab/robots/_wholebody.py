"""Whole-body centre of mass of a :class:`~bipedlab.robots.RobotDescription` from joint angles
(pure numpy, vectorised over samples; never imports MuJoCo).

Uses the chain of :mod:`bipedlab.kinematics` (``R_hip = Rz(q1) Rx(q2) Ry(q3)``, ...) and the
link boxes of the description, so it is the same mass model the MJCF builder writes.
"""

from __future__ import annotations

import numpy as np

from bipedlab.kinematics import LEG_ORDER, side_sign
from bipedlab.robots._description import RobotDescription

__all__ = ["com_in_body", "pattern_com_height"]


def _rx(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2
    )


def _ry(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2
    )


def _rz(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2
    )


def com_in_body(robot: RobotDescription, q: np.ndarray) -> np.ndarray:
    """Whole-body CoM in the body frame [m].

    Args:
        robot: The robot.
        q: Joint angles (12,) or (N, 12) [rad], left leg then right.

    Returns:
        (3,) or (N, 3) CoM positions in the body frame.
    """
    chain_com = getattr(robot, "chain_com", None)
    if chain_com is not None:  # a user robot (UserRobotDescription): its chain mass model
        return chain_com(q)  # type: ignore[no-any-return]
    q = np.asarray(q, dtype=float)
    single = q.ndim == 1
    q2 = q[None, :] if single else q
    n = q2.shape[0]
    leg = robot.leg
    acc = np.tile(sum(lk.mass * np.asarray(lk.pos) for lk in robot.body_links), (n, 1))
    plate_c = None
    if robot.bushing is not None:
        s = robot.sole
        plate_c = np.array([s.x_offset, s.y_offset, -leg.ankle_to_sole + s.thickness / 2])
    for j, side in enumerate(LEG_ORDER):
        sg = side_sign(side)
        qq = q2[:, 6 * j : 6 * j + 6]
        R1 = _rz(qq[:, 0])
        R2 = R1 @ _rx(qq[:, 1])
        R3 = R2 @ _ry(qq[:, 2])
        R4 = R3 @ _ry(qq[:, 3])
        R5 = R4 @ _ry(qq[:, 4])
        R6 = R5 @ _rx(qq[:, 5])
        hip = np.array([0.0, sg * leg.hip_offset_y, leg.hip_offset_z])
        knee = hip + R3 @ np.array([0.0, 0.0, -leg.thigh])
        ankle = knee + R4 @ np.array([0.0, 0.0, -leg.shank])
        origins = (hip, hip, hip, knee, ankle, ankle)
        rots = (R1, R2, R3, R4, R5, R6)
        for lk, o, R in zip(robot.leg_links, origins, rots, strict=True):
            c = np.array([lk.pos[0], sg * lk.pos[1], lk.pos[2]])
            acc += lk.mass * (np.broadcast_to(o, (n, 3)) + R @ c)
        if plate_c is not None:
            c = np.array([plate_c[0], sg * plate_c[1], plate_c[2]])
            acc += robot.sole_link * (ankle + R6 @ c)
    com = acc / robot.mass
    return com[0] if single else com


def pattern_com_height(robot: RobotDescription) -> float:
    """CoM height of the robot's standing posture [m] (the walking pattern's ``z_c``)."""
    q = robot.standing_joint_angles()
    return float(robot.standing_height() + com_in_body(robot, q)[2])
