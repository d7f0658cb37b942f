"""Joint drives: the ideal PD position servo and the geared (two-mass) drive.

A robot description selects a drive per leg joint (:attr:`DriveParams.kind`); the simulator's
``drive`` option can override the selection for all joints. Nothing here imports MuJoCo; the
MuJoCo realisation is in :mod:`bipedlab.sim._drives`.

``ideal``
    Today's servo (:class:`~bipedlab.robots.ServoParams`): ``tau = clip(kp (q_ref - q) - kd dq)``
    evaluated continuously (at every physics step, inside MuJoCo), on the joint itself.

``geared``
    A DC motor behind a harmonic drive, as seed 000 describes HanSaRam-VII's legs ("dc motors
    with harmonic drives for reduction gears ... PD control ... in low level"):

    * two masses: the motor rotor (inertia reflected to the output, ``motor_inertia``) and the
      link, coupled by the gear's torsional spring ``gear_stiffness`` with damping
      ``gear_damping``; the output side has its own inertia ``output_inertia`` (flexspline,
      bearing, housing parts turning with the link);
    * motor-side friction: Coulomb ``coulomb`` and viscous ``viscous`` (output units);
    * a discrete PD on the motor angle (the encoder sits on the motor) at the servo's own rate
      ``servo_period``: ``tau_k = kp (q_ref - q_m,k) - kd (q_m,k - q_m,k-1) / T`` (seed 000's
      PD with "a difference operation between two consecutive sampled data"), applied
      ``delay_periods`` servo periods later (computation and amplifier);
    * current limit ``+-torque_limit`` (the servo's) and the voltage limit: the torque-speed
      line from ``stall_torque`` at rest to 0 at ``no_load_speed`` (back-EMF).

    Gains: for a stated closed-loop bandwidth ``bandwidth_hz`` and damping ratio ``zeta`` of
    the rigid joint, ``kp = J w^2``, ``kd = 2 zeta J w``, ``w = 2 pi f``, with ``J`` the motor
    + output inertia plus the inertia of the leg below the joint (straight swing leg,
    :func:`distal_inertia`), and ``f`` the stated bandwidth capped by the sampled-data limit
    of the derivative term (:meth:`DriveParams.effective_bandwidth`). They are not tuned to
    any result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_int, check_range

__all__ = ["DRIVE_KINDS", "DriveParams", "check_drive", "distal_inertia"]

#: Largest ``kd T / J_motor`` the gain design allows (see
#: :meth:`DriveParams.effective_bandwidth`) [-]. With one servo period of delay a rotor behind
#: a stiff gear oscillated at kd T / J_motor = 1.1 (hansaram7's hips at 20 Hz) and was still
#: quiet at 0.8 (hrp2lr's hips at 20 Hz); 0.5 keeps a margin below both.
DERIVATIVE_MARGIN = 0.5

#: The drive models a joint can have.
DRIVE_KINDS = ("ideal", "geared")


def check_drive(name: str, *, allow_robot: bool = False) -> str:
    """``name`` if it is a drive kind (or ``"robot"`` when ``allow_robot``).

    Raises:
        ParameterError: otherwise.
    """
    ok = DRIVE_KINDS + (("robot",) if allow_robot else ())
    if name not in ok:
        raise ParameterError("drive", f"one of {list(ok)}", name)
    return name


_SPECS = {
    "gear_stiffness": (0.0, True, "N m/rad"),
    "gear_damping": (0.0, False, "N m s/rad"),
    "motor_inertia": (0.0, True, "kg m^2"),
    "output_inertia": (0.0, False, "kg m^2"),
    "coulomb": (0.0, False, "N m"),
    "viscous": (0.0, False, "N m s/rad"),
    "stall_torque": (0.0, True, "N m"),
    "no_load_speed": (0.0, True, "rad/s"),
    "bandwidth_hz": (0.0, True, "Hz"),
}


@dataclass(frozen=True)
class DriveParams:
    """Drives of one leg's six joints (the other leg uses the same values); every quantity at
    the joint output (reflected through the gear ratio).

    Attributes:
        kind: drive per joint (6), each ``"ideal"`` or ``"geared"``.
        gear_stiffness: torsional stiffness of the gear (6) [N m/rad], > 0.
        gear_damping: damping across the gear spring (6) [N m s/rad], >= 0.
        motor_inertia: rotor inertia reflected to the output (6) [kg m^2], > 0.
        output_inertia: inertia turning with the output, beyond the link (6) [kg m^2], >= 0.
        coulomb: motor-side Coulomb friction torque (6) [N m], >= 0.
        viscous: motor-side viscous friction (6) [N m s/rad], >= 0.
        stall_torque: voltage-limited torque at zero speed (6) [N m], > 0.
        no_load_speed: output speed at which the voltage-limited torque is 0 (6) [rad/s], > 0.
        bandwidth_hz: closed-loop position bandwidth the PD is designed for (6) [Hz], > 0.
        zeta: damping ratio the PD is designed for [-], in (0, 2].
        servo_period: period of the discrete PD [s], in (0, 0.01].
        delay_periods: transport delay of the computed torque, in servo periods [-], >= 0.
    """

    kind: tuple[str, ...]
    gear_stiffness: tuple[float, ...]
    gear_damping: tuple[float, ...]
    motor_inertia: tuple[float, ...]
    output_inertia: tuple[float, ...]
    coulomb: tuple[float, ...]
    viscous: tuple[float, ...]
    stall_torque: tuple[float, ...]
    no_load_speed: tuple[float, ...]
    bandwidth_hz: tuple[float, ...]
    zeta: float = 0.7
    servo_period: float = 0.001
    delay_periods: int = 1

    def __post_init__(self) -> None:
        if len(self.kind) != 6:
            raise ParameterError("kind", "6 drive kinds (one per leg joint)", self.kind)
        for k in self.kind:
            check_drive(k)
        for name, (lo, lo_open, unit) in _SPECS.items():
            vals = getattr(self, name)
            if len(vals) != 6:
                raise ParameterError(name, "6 numbers (one per leg joint)", vals)
            for i, v in enumerate(vals):
                check_range(f"{name}[{i}]", v, lo, None, lo_open=lo_open, unit=unit)
        check_range("zeta", self.zeta, 0.0, 2.0, lo_open=True)
        check_range("servo_period", self.servo_period, 0.0, 0.01, lo_open=True, unit="s")
        check_int("delay_periods", self.delay_periods, 0)

    def design_inertia(self, distal: np.ndarray) -> np.ndarray:
        """Inertia the PD is designed for, per joint (6) [kg m^2]: motor + output + the leg
        below the joint (``distal``, :func:`distal_inertia`)."""
        return np.asarray(self.motor_inertia) + np.asarray(self.output_inertia) + distal

    def effective_bandwidth(self, distal: np.ndarray) -> np.ndarray:
        """The bandwidth the gains are designed for, per joint (6) [Hz]: ``bandwidth_hz``,
        capped where the sampled derivative would destabilise the rotor: the derivative term
        acts on the rotor alone at high frequency (above the gear's resonance), and with one
        period of delay the discrete loop needs ``kd T / J_motor`` well below 1;
        :data:`DERIVATIVE_MARGIN` = 0.5 gives ``f <= 0.5 J_motor / (T 2 zeta J 2 pi)``."""
        j = self.design_inertia(distal)
        f_max = (
            DERIVATIVE_MARGIN
            * np.asarray(self.motor_inertia)
            / (self.servo_period * 2 * self.zeta * j * 2 * math.pi)
        )
        return np.minimum(np.asarray(self.bandwidth_hz, float), f_max)

    def gains(self, distal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Motor-side PD gains ``(kp [N m/rad], kd [N m s/rad])`` per joint (6) for the
        :meth:`effective_bandwidth` and damping ratio (see the module docstring)."""
        j = self.design_inertia(distal)
        w = 2 * math.pi * self.effective_bandwidth(distal)
        return j * w * w, 2 * self.zeta * j * w


def distal_inertia(desc: object) -> np.ndarray:
    """Moment of inertia of the leg below each joint about that joint's axis, straight leg
    (the swing leg's zero posture), per joint (6) [kg m^2]. Links are uniform boxes
    (:attr:`~bipedlab.robots.Link.inertia`); with a bushing the sole plate counts too.

    Args:
        desc: a :class:`~bipedlab.robots.RobotDescription`.
    """
    leg = desc.leg  # type: ignore[attr-defined]
    z_hip = 0.0
    origins = [z_hip, z_hip, z_hip, -leg.thigh, -leg.thigh - leg.shank, -leg.thigh - leg.shank]
    axes = [2, 0, 1, 1, 1, 0]  # z, x, y, y, y, x
    bodies: list[tuple[float, np.ndarray, np.ndarray]] = []  # mass, centre, principal inertia
    for i, lk in enumerate(desc.leg_links):  # type: ignore[attr-defined]
        c = np.array([lk.pos[0], lk.pos[1], origins[i] + lk.pos[2]])
        bodies.append((lk.mass, c, np.asarray(lk.inertia)))
    if getattr(desc, "bushing", None) is not None:
        sole = desc.sole  # type: ignore[attr-defined]
        from bipedlab.robots._description import Link

        plate = Link("sole_plate", desc.sole_link, (sole.length, sole.width, sole.thickness))  # type: ignore[attr-defined]
        zc = origins[5] - leg.ankle_to_sole + sole.thickness / 2
        bodies.append((plate.mass, np.array([sole.x_offset, 0.0, zc]), np.asarray(plate.inertia)))
    out = np.zeros(6)
    for i in range(6):
        a = axes[i]
        o = np.array([0.0, 0.0, origins[i]])
        first = i
        for k, (m, c, inertia) in enumerate(bodies):
            if k < first:
                continue
            r = c - o
            r[a] = 0.0
            out[i] += inertia[a] + m * float(r @ r)
    return out
