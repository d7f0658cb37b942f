"""HanSaRam-VII, the small humanoid of seed 000 (Kim, Lee, Ryu, Kim, "Landing force control for
humanoid robot by time-domain passivity approach").

From the seed: 50 cm tall, 5.3 kg, 6-DOF legs (Sec. V-A, Fig. 6), four force-sensing resistors on
each sole read through a low-pass filter (Fig. 7), a 4 cm x 6 cm foot rectangle in the ZMP plot
(Fig. 20), PD position servos, a 5 ms control period (Sec. IV-B: "five steps (25 ms)").

Everything else is assumed (see ``docs/robots.md``): the leg dimensions come from
:meth:`bipedlab.kinematics.LegGeometry.hansaram7`; the 27-DOF upper body is modelled as rigid
torso, head and arm boxes so that 3.1 kg of the 5.3 kg sit above the hips; the sole is 6 cm long
(x) and 4 cm wide (y); servo gains, torque limits and sensor noise are plausible values for
small DC motors with harmonic drives.
"""

from __future__ import annotations

from bipedlab.kinematics import LegGeometry
from bipedlab.robots._contact import ContactParams
from bipedlab.robots._description import (
    FootSensorKind,
    Link,
    RobotDescription,
    SensorNoise,
    ServoParams,
    SoleGeometry,
)
from bipedlab.robots._drives import DriveParams

_BODY = (
    Link("pelvis", 0.60, (0.07, 0.11, 0.05), (0.0, 0.0, 0.015), (0.3, 0.3, 0.35, 1)),
    Link("torso", 1.30, (0.08, 0.13, 0.15), (0.0, 0.0, 0.115), (0.2, 0.4, 0.8, 1)),
    Link("head", 0.30, (0.06, 0.06, 0.075), (0.0, 0.0, 0.2275), (0.85, 0.85, 0.85, 1)),
    Link("left_arm", 0.45, (0.035, 0.035, 0.16), (0.0, 0.0825, 0.11), (0.85, 0.85, 0.85, 1)),
    Link("right_arm", 0.45, (0.035, 0.035, 0.16), (0.0, -0.0825, 0.11), (0.85, 0.85, 0.85, 1)),
)

_LEG = (
    Link("hip_yaw_link", 0.10, (0.03, 0.03, 0.02), (0.0, 0.0, 0.012)),
    Link("hip_roll_link", 0.15, (0.04, 0.035, 0.03), (0.0, 0.0, 0.0)),
    Link("thigh", 0.30, (0.035, 0.035, 0.08), (0.0, 0.0, -0.05), (0.85, 0.85, 0.85, 1)),
    Link("shank", 0.25, (0.03, 0.03, 0.08), (0.0, 0.0, -0.05), (0.85, 0.85, 0.85, 1)),
    Link("ankle_link", 0.10, (0.03, 0.03, 0.02), (0.0, 0.0, 0.0)),
    Link("foot", 0.20, (0.06, 0.04, 0.02), (0.0, 0.0, -0.025), (0.3, 0.3, 0.35, 1)),
)

#: joint order per leg: hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll
_SERVO = ServoParams(
    kp=(400.0, 600.0, 600.0, 600.0, 600.0, 600.0),
    kd=(3.0, 4.0, 4.0, 4.0, 4.0, 4.0),
    torque_limit=(4.0, 6.0, 6.0, 8.0, 6.0, 6.0),
    armature=(0.004, 0.004, 0.004, 0.004, 0.004, 0.004),
    damping=(0.05,) * 6,
    q_min=(-0.8, -0.6, -1.8, -0.05, -1.2, -0.6),
    q_max=(0.8, 0.6, 1.0, 2.4, 1.0, 0.6),
)

#: Geared drives (seed 000: "dc motors with harmonic drives for reduction gears", PD "in low
#: level"); the sources of each number are in docs/robots.md. Gear: Harmonic Drive CSF size 11,
#: ratio 1/50, low-torque stiffness K1 = 0.22e4 N m/rad (Harmonic Drive LLC CSF/CSG catalogue,
#: table 42; the size is assumed from the 4-8 N m torque limits). Rotor inertia: the ideal
#: servo's armature. Gear damping: 10 % of critical for the rotor on the locked gear (assumed).
#: Output inertia 5e-4 kg m^2 (flexspline, bearing and flange; assumed, and it keeps the gear
#: spring's mode against the 1.6e-4 kg m^2 foot within the 1 ms explicit step).
_K_GEAR = 2200.0
_DRIVES = DriveParams(
    kind=("geared",) * 6,
    gear_stiffness=(_K_GEAR,) * 6,
    gear_damping=(round(2 * 0.1 * (_K_GEAR * 0.004) ** 0.5, 4),) * 6,
    motor_inertia=(0.004,) * 6,
    output_inertia=(0.0005,) * 6,
    coulomb=(0.1,) * 6,
    viscous=(0.05,) * 6,
    stall_torque=(8.0, 12.0, 12.0, 16.0, 12.0, 12.0),
    no_load_speed=(21.0,) * 6,
    bandwidth_hz=(20.0,) * 6,
    zeta=0.7,
    servo_period=0.001,
    delay_periods=1,
)


def description() -> RobotDescription:
    """The HanSaRam-VII description (seed 000; assumptions in ``docs/robots.md``)."""
    return RobotDescription(
        name="hansaram7",
        title="HanSaRam-VII small humanoid (seed 000, Kim et al.)",
        leg=LegGeometry.hansaram7(),
        body_links=_BODY,
        leg_links=_LEG,
        sole=SoleGeometry(length=0.06, width=0.04, thickness=0.01),
        foot_sensor=FootSensorKind.FSR4,
        servo=_SERVO,
        noise=SensorNoise(fsr=0.3, gyro=0.005, accel=0.05, foot_lowpass_s=0.01),
        imu_pos=(0.0, 0.0, 0.02),
        control_period=0.005,
        physics_timestep=0.001,
        friction=1.0,
        nominal_knee=1.0,
        drives=_DRIVES,
        # sole contact: omega dt = 0.2 with the physics step, dampratio 0.5 (ContactParams)
        contact=ContactParams(sole_timeconst_s=0.01, sole_dampratio=0.5),
        source="seed 000: 50 cm, 5.3 kg, 6-DOF legs, 4 FSRs per sole, 4 cm x 6 cm foot, 5 ms",
    )
