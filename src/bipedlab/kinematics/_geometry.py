"""Leg geometry of a 6-DOF HRP-style leg and the side convention."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from bipedlab._errors import ParameterError
from bipedlab._params import check_range

#: Joint order within one leg.
LEG_JOINTS: tuple[str, ...] = (
    "hip_yaw",
    "hip_roll",
    "hip_pitch",
    "knee_pitch",
    "ankle_pitch",
    "ankle_roll",
)

#: Leg order in 12-vectors of joint angles (``q12``): left leg first, then right.
LEG_ORDER: tuple[str, ...] = ("left", "right")


def side_sign(side: Any) -> int:
    """+1 for the left leg, -1 for the right leg.

    Args:
        side: ``"left"``/``"l"``/``+1`` or ``"right"``/``"r"``/``-1``.

    Raises:
        ParameterError: If ``side`` is none of these.
    """
    if isinstance(side, str):
        s = side.lower()
        if s in ("left", "l"):
            return 1
        if s in ("right", "r"):
            return -1
    elif not isinstance(side, bool) and side in (1, -1):
        return int(side)
    raise ParameterError("side", "'left', 'right', +1 or -1", side)


def side_name(side: Any) -> str:
    """``"left"`` or ``"right"`` for any accepted ``side`` value."""
    return "left" if side_sign(side) > 0 else "right"


def joint_names(side: Any) -> tuple[str, ...]:
    """The six joint names of one leg, e.g. ``("left_hip_yaw", ..., "left_ankle_roll")``."""
    name = side_name(side)
    return tuple(f"{name}_{j}" for j in LEG_JOINTS)


@dataclass(frozen=True)
class LegGeometry:
    """Kinematic dimensions of a biped with two 6-DOF legs (hip yaw-roll-pitch, knee, ankle
    pitch-roll; the three hip axes intersect, the two ankle axes intersect).

    The body frame has its origin at the midpoint of the two hip joints when
    ``hip_offset_z == 0`` (in general the hip joints are at ``(0, ±hip_offset_y, hip_offset_z)``),
    x forward, y left, z up.

    Attributes:
        hip_offset_y: lateral distance from the body origin to each hip joint [m], > 0
            (half the distance between the hip joints); +y for the left leg, -y for the right.
        hip_offset_z: vertical offset from the body origin to the hip joints [m], in [-1, 1]
            (usually 0 or negative).
        thigh: hip joint to knee joint [m], > 0.
        shank: knee joint to ankle joint [m], > 0.
        ankle_to_sole: ankle joint to sole plane, along the foot's -z axis [m], >= 0.
    """

    hip_offset_y: float
    hip_offset_z: float
    thigh: float
    shank: float
    ankle_to_sole: float

    def __post_init__(self) -> None:
        check_range("hip_offset_y", self.hip_offset_y, 0.0, 1.0, lo_open=True, unit="m")
        check_range("hip_offset_z", self.hip_offset_z, -1.0, 1.0, unit="m")
        check_range("thigh", self.thigh, 0.0, 2.0, lo_open=True, unit="m")
        check_range("shank", self.shank, 0.0, 2.0, lo_open=True, unit="m")
        check_range("ankle_to_sole", self.ankle_to_sole, 0.0, 1.0, unit="m")

    @classmethod
    def hrp2lr(cls) -> LegGeometry:
        """HRP-2LR, seed 001 (Kajita et al., running controller) Table I: 120 mm between the hip
        joints, 300 mm upper leg, 300 mm lower leg, 93 mm ankle to sole. The vertical hip offset
        is not given; 0 is assumed (body origin = midpoint of the hip joints, as the paper's
        ``p_B`` is defined)."""
        return cls(
            hip_offset_y=0.060, hip_offset_z=0.0, thigh=0.300, shank=0.300, ankle_to_sole=0.093
        )

    @classmethod
    def hansaram7(cls) -> LegGeometry:
        """HanSaRam-VII, seed 000 (Kim et al., landing-force control): the paper gives only the
        height (50 cm) and mass (5.3 kg). Assumed here (see ``docs/kinematics_patterns.md``):
        70 mm between the hip joints, 100 mm thigh, 100 mm shank, 35 mm ankle to sole, body
        origin at the midpoint of the hip joints (seed 000 Fig. 2 puts the body frame there)."""
        return cls(
            hip_offset_y=0.035, hip_offset_z=0.0, thigh=0.100, shank=0.100, ankle_to_sole=0.035
        )

    @property
    def leg_length(self) -> float:
        """Hip joint to sole with the leg straight [m]."""
        return self.thigh + self.shank + self.ankle_to_sole

    def hip_height(self, knee_pitch: float = 0.0) -> float:
        """Height of the hip joints above a flat sole for a symmetric knee bend [m].

        Args:
            knee_pitch: knee angle [rad]; hip and ankle pitch compensate so the foot stays flat
                and the thigh/shank triangle is the one of this knee angle.
        """
        a, b = self.thigh, self.shank
        return math.sqrt(a * a + b * b + 2 * a * b * math.cos(knee_pitch)) + self.ankle_to_sole
