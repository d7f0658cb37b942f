"""What a controller sees and returns each tick: sensor readings in, joint references out.

A controller only ever sees an :class:`Observation` (what a real robot's sensors give) and
returns a :class:`JointCommand`. Plain numpy data: a robot's driver fills an
:class:`Observation` from its sensors exactly as the simulator does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bipedlab._typing import BoolArray, FloatArray

__all__ = ["JointCommand", "Observation"]


@dataclass
class Observation:
    """Sensor readings of one control tick.

    Foot-sensor arrays have the left foot first. The foot wrench is the one the ground exerts on
    the robot, expressed in the foot frame at the sole point (on the sole plane under the ankle),
    whatever the sensor kind: FSRs give only a vertical force and the two tilting torques,
    ``foot_force = (0, 0, sum f_i)``, ``foot_torque = (sum f_i y_i, -sum f_i x_i, 0)``.

    Attributes:
        t: time [s].
        q: measured joint angles (12,) [rad], left leg then right.
        dq: measured joint velocities (12,) [rad/s].
        accel: accelerometer (3,) [m/s^2], body (IMU) frame, reads +g upward at rest.
        gyro: gyro (3,) [rad/s], body frame.
        foot_force: (2, 3) [N], see above (filtered like the raw readings).
        foot_torque: (2, 3) [N m], about the sole point, foot frame.
        fsr: (2, 4) vertical force per FSR [N] (noisy, low-pass filtered), or ``None`` for
            robots without FSRs. Order per foot: front-left, front-right, rear-right, rear-left.
        ft_force: (2, 3) F/T-sensor force [N] in the sensor (foot) frame, or ``None``.
        ft_torque: (2, 3) F/T-sensor torque about the sensor point [N m], or ``None``.
    """

    t: float
    q: FloatArray
    dq: FloatArray
    accel: FloatArray
    gyro: FloatArray
    foot_force: FloatArray
    foot_torque: FloatArray
    fsr: FloatArray | None = None
    ft_force: FloatArray | None = None
    ft_torque: FloatArray | None = None

    def foot_cop(self, min_force: float = 1.0) -> tuple[FloatArray, BoolArray]:
        """Centre of pressure of each foot in its sole frame, (2, 2) [m], and a (2,) mask of
        the feet carrying more than ``min_force`` [N] (the CoP of an unloaded foot is NaN)."""
        fz = self.foot_force[:, 2]
        loaded = fz > min_force
        cop = np.full((2, 2), np.nan)
        cop[loaded, 0] = -self.foot_torque[loaded, 1] / fz[loaded]
        cop[loaded, 1] = self.foot_torque[loaded, 0] / fz[loaded]
        return cop, loaded


@dataclass
class JointCommand:
    """What a controller returns each tick.

    Attributes:
        q: joint-angle references for the position servos (12,) [rad].
        ref: named reference values to log (e.g. ``{"zmp_ref": array([x, y])}``); any scalars or
            small arrays.
    """

    q: FloatArray
    ref: dict[str, FloatArray | float] = field(default_factory=dict)
