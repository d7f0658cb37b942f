"""The single description of a robot that the MJCF builder, the simulator and controllers read.

A :class:`RobotDescription` holds everything about one biped: its leg kinematics (a
:class:`bipedlab.kinematics.LegGeometry`), the rigid links with their masses (each link modelled
as a uniform solid box, which fixes its inertia), the sole, the foot sensors, the body IMU, the
position servos and the control/physics periods. Nothing in here imports MuJoCo.

Frames: body (base) frame at the midpoint of the hip joints (as seeds 000 and 001 define it),
x forward, y left, z up. Joint order of 12-vectors follows :mod:`bipedlab.kinematics`: left leg
first, then right, each ``hip_yaw, hip_roll, hip_pitch, knee_pitch, ankle_pitch, ankle_roll``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_range
from bipedlab.kinematics import LEG_JOINTS, LEG_ORDER, LegGeometry, joint_names
from bipedlab.robots._contact import ContactParams
from bipedlab.robots._drives import DriveParams

__all__ = [
    "Bushing",
    "FootSensorKind",
    "FsrParams",
    "Link",
    "RobotDescription",
    "SensorNoise",
    "ServoParams",
    "SoleGeometry",
]


def _vec3(name: str, v: tuple[float, ...], *, positive: bool = False) -> tuple[float, float, float]:
    if len(v) != 3:
        raise ParameterError(name, "3 numbers", v)
    out = tuple(
        check_range(f"{name}[{i}]", x, 0.0 if positive else None, lo_open=positive, unit="m")
        for i, x in enumerate(v)
    )
    return out  # type: ignore[return-value]


@dataclass(frozen=True)
class Link:
    """A rigid link modelled as a uniform solid box (its inertia follows from mass and size).

    Attributes:
        name: link name (unique within the robot; leg links are prefixed ``left_``/``right_``
            by the MJCF builder).
        mass: mass [kg], > 0.
        size: full edge lengths of the box (x, y, z) [m], each > 0.
        pos: box centre in the frame of the joint (or body origin) the link hangs from [m]. For
            leg links this is given for the left leg; the right leg mirrors y.
        rgba: colour (r, g, b, a) in [0, 1], visual only.
    """

    name: str
    mass: float
    size: tuple[float, float, float]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.65, 1.0)

    def __post_init__(self) -> None:
        if not self.name or not self.name.replace("_", "").isalnum():
            raise ParameterError("name", "a non-empty identifier", self.name)
        check_range("mass", self.mass, 0.0, lo_open=True, unit="kg")
        _vec3("size", self.size, positive=True)
        _vec3("pos", self.pos)
        if len(self.rgba) != 4:
            raise ParameterError("rgba", "4 numbers in [0, 1]", self.rgba)
        for i, c in enumerate(self.rgba):
            check_range(f"rgba[{i}]", c, 0.0, 1.0)

    @property
    def inertia(self) -> tuple[float, float, float]:
        """Principal moments of inertia of the uniform box about its centre [kg m^2]."""
        a, b, c = self.size
        m = self.mass
        return (m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0)


@dataclass(frozen=True)
class SoleGeometry:
    """The rectangular sole of each foot (the contact surface).

    Attributes:
        length: toe to heel [m], > 0 (along the foot's x).
        width: side to side [m], > 0 (along the foot's y).
        thickness: sole plate thickness [m], > 0 (its bottom face is the sole plane).
        x_offset: x of the sole centre relative to the ankle axis [m] (> 0: more sole in front).
        y_offset: y of the sole centre relative to the ankle axis, for the left foot [m]
            (> 0: outwards; the right foot mirrors it).
    """

    length: float
    width: float
    thickness: float
    x_offset: float = 0.0
    y_offset: float = 0.0

    def __post_init__(self) -> None:
        check_range("length", self.length, 0.0, 1.0, lo_open=True, unit="m")
        check_range("width", self.width, 0.0, 1.0, lo_open=True, unit="m")
        check_range("thickness", self.thickness, 0.0, 0.2, lo_open=True, unit="m")
        check_range("x_offset", self.x_offset, -self.length / 2, self.length / 2, unit="m")
        check_range("y_offset", self.y_offset, -self.width / 2, self.width / 2, unit="m")

    def corners(self, side: str | int = "left") -> np.ndarray:
        """The four sole corners in the sole frame (origin under the ankle, on the sole plane)
        [m], shape (4, 2), in the order front-left, front-right, rear-right, rear-left
        (clockwise seen from above)."""
        from bipedlab.kinematics import side_sign

        s = side_sign(side)
        cx, cy = self.x_offset, s * self.y_offset
        hx, hy = self.length / 2, self.width / 2
        return np.array(
            [[cx + hx, cy + hy], [cx + hx, cy - hy], [cx - hx, cy - hy], [cx - hx, cy + hy]]
        )

    @property
    def x_toe(self) -> float:
        """Toe x relative to the ankle [m]."""
        return self.x_offset + self.length / 2

    @property
    def x_heel(self) -> float:
        """Heel x relative to the ankle [m] (negative)."""
        return self.x_offset - self.length / 2


class FootSensorKind(StrEnum):
    """What measures the ground reaction at each foot."""

    FSR4 = "fsr4"
    """Four force-sensing resistors per sole, one at each corner: vertical force each (seed 000)."""
    FT6 = "ft6"
    """A 6-axis force/torque sensor at the ankle, above a compliant bushing (seed 001)."""


@dataclass(frozen=True)
class Bushing:
    """Compliant rubber bushing between the ankle force sensor and the sole (seed 001, Sec. V-A):
    modelled as a vertical slide and two hinges (roll about x, pitch about y) with springs and
    dampers, all at ``z`` below the ankle axis.

    Attributes:
        z: height of the bushing joints relative to the ankle axis [m], < 0.
        k_z: vertical stiffness [N/m], > 0.
        d_z: vertical damping [N s/m], >= 0.
        k_rot: roll and pitch stiffness [N m/rad], > 0 (seed 001's ``k_e`` of Eq. 23).
        d_rot: roll and pitch damping [N m s/rad], >= 0.
        travel_z: vertical travel limit, each way [m], > 0.
        travel_rot: rotation travel limit, each way [rad], > 0.
    """

    z: float
    k_z: float
    d_z: float
    k_rot: float
    d_rot: float
    travel_z: float = 0.01
    travel_rot: float = 0.2

    def __post_init__(self) -> None:
        check_range("z", self.z, -1.0, 0.0, hi_open=True, unit="m")
        check_range("k_z", self.k_z, 0.0, lo_open=True, unit="N/m")
        check_range("d_z", self.d_z, 0.0, unit="N s/m")
        check_range("k_rot", self.k_rot, 0.0, lo_open=True, unit="N m/rad")
        check_range("d_rot", self.d_rot, 0.0, unit="N m s/rad")
        check_range("travel_z", self.travel_z, 0.0, 0.1, lo_open=True, unit="m")
        check_range("travel_rot", self.travel_rot, 0.0, 1.0, lo_open=True, unit="rad")


@dataclass(frozen=True)
class ServoParams:
    """Position servos of one leg's six joints (the other leg uses the same values).

    Each servo is a PD law ``tau = kp (q_ref - q) - kd dq``, clipped to ``+-torque_limit``
    (implemented as MuJoCo ``position`` actuators with ``kp``, ``kv`` and ``forcerange``, so the
    law runs at every physics step inside MuJoCo).

    Attributes:
        kp: proportional gains per joint (6) [N m/rad], > 0.
        kd: derivative gains per joint (6) [N m s/rad], >= 0.
        torque_limit: torque limit per joint (6) [N m], > 0.
        armature: reflected rotor inertia per joint (6) [kg m^2], >= 0 (gear ratio^2 x rotor).
        damping: passive joint viscous friction per joint (6) [N m s/rad], >= 0.
        q_min: lower joint limits (6) [rad].
        q_max: upper joint limits (6) [rad], > q_min.
    """

    kp: tuple[float, ...]
    kd: tuple[float, ...]
    torque_limit: tuple[float, ...]
    armature: tuple[float, ...]
    damping: tuple[float, ...]
    q_min: tuple[float, ...]
    q_max: tuple[float, ...]

    def __post_init__(self) -> None:
        specs = {
            "kp": (0.0, True, "N m/rad"),
            "kd": (0.0, False, "N m s/rad"),
            "torque_limit": (0.0, True, "N m"),
            "armature": (0.0, False, "kg m^2"),
            "damping": (0.0, False, "N m s/rad"),
            "q_min": (-math.pi, False, "rad"),
            "q_max": (-math.pi, False, "rad"),
        }
        for name, (lo, lo_open, unit) in specs.items():
            vals = getattr(self, name)
            if len(vals) != 6:
                raise ParameterError(name, "6 numbers (one per leg joint)", vals)
            for i, v in enumerate(vals):
                hi = math.pi if name.startswith("q_") else None
                check_range(f"{name}[{i}]", v, lo, hi, lo_open=lo_open, unit=unit)
        for i, (lo, hi) in enumerate(zip(self.q_min, self.q_max, strict=True)):
            if not hi > lo:
                raise ParameterError(f"q_max[{i}]", f"> q_min[{i}] = {lo:g} rad", hi)


@dataclass(frozen=True)
class FsrParams:
    """Force-sensing resistors as sensors rather than ideal load cells (FSR4 feet; optional:
    ``RobotDescription.fsr = None`` keeps ideal corner sensors).

    The sole is a rigid plate resting on four FSRs at the corners of a rectangle ``inset_m``
    inside the sole outline; MuJoCo's box contact puts the floor forces at the sole corners,
    and each corner force is shared by the FSRs as a rigid plate on four equal supports shares
    it (least-norm distribution: total force and moments kept, so the CoP from the FSRs is the
    true CoP while it lies inside their rectangle; an FSR cannot pull, so beyond it they
    clip). Each FSR then reads ``R (f / R)^exponent`` (non-linear), through a play
    (backlash) hysteresis of half-width ``hysteresis_N``, saturated at ``saturation_N``.

    Attributes:
        inset_m: distance of the FSRs inside the sole edges [m], >= 0 (0: at the corners).
        exponent: exponent of the force-reading law [-], in (0, 3] (1: linear).
        reference_N: force at which the reading equals the force [N], > 0.
        hysteresis_N: half-width of the play hysteresis [N], >= 0.
        saturation_N: largest reading [N], > 0, or ``None`` (no saturation).
    """

    inset_m: float = 0.0
    exponent: float = 1.0
    reference_N: float = 10.0
    hysteresis_N: float = 0.0
    saturation_N: float | None = None

    def __post_init__(self) -> None:
        check_range("inset_m", self.inset_m, 0.0, 0.1, unit="m")
        check_range("exponent", self.exponent, 0.0, 3.0, lo_open=True)
        check_range("reference_N", self.reference_N, 0.0, lo_open=True, unit="N")
        check_range("hysteresis_N", self.hysteresis_N, 0.0, unit="N")
        if self.saturation_N is not None:
            check_range("saturation_N", self.saturation_N, 0.0, lo_open=True, unit="N")


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of white Gaussian sensor noise (applied when the simulator's
    ``noise`` option is on), plus the low-pass time constant the foot sensors are read through.

    Attributes:
        fsr: per-FSR vertical force noise [N], >= 0.
        force: F/T sensor force noise per axis [N], >= 0.
        torque: F/T sensor torque noise per axis [N m], >= 0.
        gyro: gyro noise per axis [rad/s], >= 0.
        accel: accelerometer noise per axis [m/s^2], >= 0.
        encoder: joint angle noise [rad], >= 0.
        foot_lowpass_s: time constant of the first-order low-pass applied to the foot force
            sensors [s], >= 0 (0 = unfiltered). Seed 000 reads its FSRs through a low-pass
            filter; the value is not given.
    """

    fsr: float = 0.0
    force: float = 0.0
    torque: float = 0.0
    gyro: float = 0.0
    accel: float = 0.0
    encoder: float = 0.0
    foot_lowpass_s: float = 0.0

    def __post_init__(self) -> None:
        for name, unit in (
            ("fsr", "N"),
            ("force", "N"),
            ("torque", "N m"),
            ("gyro", "rad/s"),
            ("accel", "m/s^2"),
            ("encoder", "rad"),
            ("foot_lowpass_s", "s"),
        ):
            check_range(name, getattr(self, name), 0.0, unit=unit)


@dataclass(frozen=True)
class RobotDescription:
    """Everything about one biped robot, read by the MJCF builder, the simulator and controllers.

    Attributes:
        name: registry name (e.g. ``"hansaram7"``).
        title: human-readable name and source.
        leg: leg kinematics (:class:`bipedlab.kinematics.LegGeometry`).
        body_links: links rigidly attached to the body frame (pelvis first; torso, head, arms,
            controller box...), ``pos`` relative to the body origin [m].
        leg_links: the six links of the left leg, each after its joint in
            :data:`bipedlab.kinematics.LEG_JOINTS` order (hip-yaw link, hip-roll link, thigh,
            shank, ankle-pitch link, foot); ``pos`` relative to that joint [m]. The right leg
            mirrors them. With a bushing, the last link is the part above it (ankle and sensor).
        sole_link: mass of the sole plate below the bushing [kg] (> 0), used only when
            ``bushing`` is given; otherwise the sole plate is part of the foot link.
        sole: sole geometry.
        foot_sensor: :class:`FootSensorKind`.
        bushing: compliant bushing between the F/T sensor and the sole, or ``None``.
        ft_sensor_z: height of the F/T sensor's measuring point relative to the ankle axis [m]
            (FT6 only).
        imu_pos: IMU position in the body frame [m].
        servo: position-servo parameters.
        noise: sensor noise levels (used when the simulator's noise option is on).
        control_period: controller sampling period [s], > 0.
        physics_timestep: MuJoCo integration step [s], > 0 and dividing ``control_period``.
        friction: sole-floor Coulomb friction coefficient [-], > 0 (the one MuJoCo uses: the
            soles take priority over the floor).
        contact: the compliant sole contact (:class:`~bipedlab.robots.ContactParams`), used
            with the ``compliant`` contact model.
        drives: the joint drives (:class:`~bipedlab.robots.DriveParams`: per-joint kind and
            the geared drive's parameters), or ``None`` (ideal servos only).
        fsr: FSR positions and response (:class:`FsrParams`, FSR4 feet), or ``None``: ideal
            sensors at the sole corners.
        nominal_knee: knee angle of the standing posture [rad], >= 0.
        source: citation of the numbers used.
    """

    name: str
    title: str
    leg: LegGeometry
    body_links: tuple[Link, ...]
    leg_links: tuple[Link, ...]
    sole: SoleGeometry
    foot_sensor: FootSensorKind
    servo: ServoParams
    noise: SensorNoise = field(default_factory=SensorNoise)
    bushing: Bushing | None = None
    sole_link: float = 0.0
    ft_sensor_z: float = 0.0
    imu_pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    control_period: float = 0.005
    physics_timestep: float = 0.001
    friction: float = 1.0
    nominal_knee: float = 0.5
    source: str = ""
    contact: ContactParams = field(default_factory=ContactParams)
    drives: DriveParams | None = None
    fsr: FsrParams | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.name.replace("_", "").isalnum():
            raise ParameterError("name", "a non-empty identifier", self.name)
        if not isinstance(self.leg, LegGeometry):
            raise ParameterError("leg", "a bipedlab.kinematics.LegGeometry", self.leg)
        if len(self.body_links) < 1:
            raise ParameterError("body_links", "at least one link (the pelvis)", self.body_links)
        if len(self.leg_links) != 6:
            raise ParameterError("leg_links", "6 links (one per leg joint)", len(self.leg_links))
        names = [lk.name for lk in self.body_links + self.leg_links]
        if len(set(names)) != len(names):
            raise ParameterError("links", "unique link names", names)
        try:
            FootSensorKind(self.foot_sensor)
        except ValueError:
            raise ParameterError(
                "foot_sensor", f"one of {[k.value for k in FootSensorKind]}", self.foot_sensor
            ) from None
        if self.bushing is not None:
            check_range("sole_link", self.sole_link, 0.0, lo_open=True, unit="kg")
            if not (-self.leg.ankle_to_sole < self.bushing.z):
                raise ParameterError(
                    "bushing.z", f"> -ankle_to_sole = {-self.leg.ankle_to_sole:g} m", self.bushing.z
                )
        else:
            check_range("sole_link", self.sole_link, 0.0, 0.0, unit="kg")
        check_range("ft_sensor_z", self.ft_sensor_z, -self.leg.ankle_to_sole, 0.0, unit="m")
        _vec3("imu_pos", self.imu_pos)
        check_range("control_period", self.control_period, 0.0, 0.1, lo_open=True, unit="s")
        check_range(
            "physics_timestep",
            self.physics_timestep,
            0.0,
            self.control_period,
            lo_open=True,
            unit="s",
        )
        n = self.control_period / self.physics_timestep
        if abs(n - round(n)) > 1e-9:
            raise ParameterError(
                "physics_timestep",
                f"a divisor of control_period = {self.control_period:g} s",
                self.physics_timestep,
            )
        check_range("friction", self.friction, 0.0, 10.0, lo_open=True)
        if self.drives is not None:
            if not isinstance(self.drives, DriveParams):
                raise ParameterError("drives", "a bipedlab.robots.DriveParams or None", self.drives)
            n = self.control_period / self.drives.servo_period
            m = self.drives.servo_period / self.physics_timestep
            if abs(n - round(n)) > 1e-9 or abs(m - round(m)) > 1e-9:
                raise ParameterError(
                    "drives.servo_period",
                    "a multiple of physics_timestep dividing control_period",
                    self.drives.servo_period,
                )
        if self.fsr is not None:
            if not isinstance(self.fsr, FsrParams):
                raise ParameterError("fsr", "a bipedlab.robots.FsrParams or None", self.fsr)
            half = min(self.sole.length, self.sole.width) / 2
            if not self.fsr.inset_m < half:
                raise ParameterError(
                    "fsr.inset_m", f"< half the sole's width {half:g} m", self.fsr.inset_m
                )
        if not isinstance(self.contact, ContactParams):
            raise ParameterError("contact", "a bipedlab.robots.ContactParams", self.contact)
        if self.contact.sole_timeconst_s < 2 * self.physics_timestep:
            raise ParameterError(
                "contact.sole_timeconst_s",
                f">= 2 physics steps = {2 * self.physics_timestep:g} s",
                self.contact.sole_timeconst_s,
            )
        check_range("nominal_knee", self.nominal_knee, 0.0, 2.5, unit="rad")
        if self.sole.thickness > self.leg.ankle_to_sole and self.leg.ankle_to_sole > 0:
            raise ParameterError(
                "sole.thickness",
                f"<= ankle_to_sole = {self.leg.ankle_to_sole:g} m",
                self.sole.thickness,
            )

    # ----------------------------------------------------------------- derived quantities
    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return int(round(self.control_period / self.physics_timestep))

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        legs = 2 * (sum(lk.mass for lk in self.leg_links) + self.sole_link)
        return sum(lk.mass for lk in self.body_links) + legs

    @property
    def leg_mass(self) -> float:
        """Mass of one leg, hip-yaw link to sole [kg]."""
        return sum(lk.mass for lk in self.leg_links) + self.sole_link

    @property
    def height(self) -> float:
        """Height standing with straight legs: sole plane to the top of the highest body link
        [m]."""
        top = max(lk.pos[2] + lk.size[2] / 2 for lk in self.body_links)
        return self.leg.leg_length - self.leg.hip_offset_z + top

    @property
    def dof(self) -> int:
        """Actuated degrees of freedom (two 6-DOF legs)."""
        return 2 * len(LEG_JOINTS)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The 12 actuated joints, left leg then right (``left_hip_yaw``, ...)."""
        return tuple(n for side in LEG_ORDER for n in joint_names(side))

    @property
    def foot_sensor_names(self) -> tuple[str, ...]:
        """Names of the foot sensors (MJCF sensor names)."""
        kind = FootSensorKind(self.foot_sensor)
        if kind is FootSensorKind.FSR4:
            return tuple(f"{side}_fsr{i}" for side in LEG_ORDER for i in range(4))
        return tuple(f"{side}_ft_{q}" for side in LEG_ORDER for q in ("force", "torque"))

    @property
    def sensor_names(self) -> tuple[str, ...]:
        """All sensor names: foot sensors, then the IMU's accelerometer and gyro."""
        return self.foot_sensor_names + ("imu_accel", "imu_gyro")

    @property
    def fsr_positions(self) -> np.ndarray:
        """FSR positions in each sole frame (origin under the ankle on the sole plane) [m], shape
        (2, 4, 2), left foot first; the FSRs sit at the four sole corners, or ``fsr.inset_m``
        inside them (same order: front-left, front-right, rear-right, rear-left)."""
        c = np.stack([self.sole.corners(side) for side in LEG_ORDER])
        if self.fsr is None or self.fsr.inset_m == 0.0:
            return c
        centre = c.mean(axis=1, keepdims=True)
        return c - np.sign(c - centre) * self.fsr.inset_m

    def standing_joint_angles(self, knee: float | None = None) -> np.ndarray:
        """The 12 joint angles of the symmetric standing posture: feet flat under the hips, knee
        bent by ``knee`` [rad] (default :attr:`nominal_knee`), hip and ankle pitch compensating.
        """
        k = self.nominal_knee if knee is None else float(knee)
        a, b = self.leg.thigh, self.leg.shank
        # thigh-shank triangle, ankle straight below the hip: hip pitch -alpha, ankle -beta,
        # alpha + beta = knee, a sin(alpha) = b sin(beta) (ankle under the hip).
        d = math.sqrt(a * a + b * b + 2 * a * b * math.cos(k))
        alpha = math.asin(min(1.0, b * math.sin(k) / d))
        one = np.array([0.0, 0.0, -alpha, k, -(k - alpha), 0.0])
        return np.concatenate([one, one])

    def standing_height(self, knee: float | None = None) -> float:
        """Height of the body origin above the sole plane in :meth:`standing_joint_angles`
        [m]."""
        k = self.nominal_knee if knee is None else float(knee)
        return self.leg.hip_height(k) - self.leg.hip_offset_z

    def summary(self) -> dict[str, object]:
        """JSON-friendly summary (name, mass_kg, height_m, dof, sensors)."""
        return {
            "name": self.name,
            "title": self.title,
            "mass_kg": round(self.mass, 6),
            "height_m": round(self.height, 6),
            "dof": self.dof,
            "sensors": list(self.sensor_names),
            "foot_sensor": FootSensorKind(self.foot_sensor).value,
            "control_period_s": self.control_period,
            "physics_timestep_s": self.physics_timestep,
        }
