"""HRP-2LR, the 12-DOF running biped of seed 001 (Kajita, Nagasaki, Kaneko, Yokoi, Tanie, "A
running controller of humanoid biped HRP-2LR").

From the seed (Sec. II, Table I): 31.0 kg, 1.27 m tall; 6 DOF per leg (hip 3, knee 1, ankle 2);
300 mm upper leg, 300 mm lower leg, 93 mm ankle to sole, 120 mm between the hip joints, 170 mm
toe to heel; 8.6 kg per leg, 7.0 kg controller, 6.8 kg body structure; a 3-axis accelerometer and
three gyros in the body; a 6-axis force sensor and a rubber bushing at each foot.

Assumed (see ``docs/robots.md``): the body above the hips is three boxes (pelvis structure,
controller, upper structure) reaching 1.27 m; the leg mass split over the links; a 110 mm wide
sole centred under the ankle; the F/T sensor 50 mm below the ankle axis, the bushing 70 mm below
it; bushing stiffness and damping; servo gains and torque limits; 5 ms control period.
"""

from __future__ import annotations

from bipedlab.kinematics import LegGeometry
from bipedlab.robots._contact import ContactParams
from bipedlab.robots._description import (
    Bushing,
    FootSensorKind,
    Link,
    RobotDescription,
    SensorNoise,
    ServoParams,
    SoleGeometry,
)
from bipedlab.robots._drives import DriveParams

# body structure 6.8 kg = pelvis 3.3 + upper structure 3.5; controller 7.0 kg (Table I)
_BODY = (
    Link("pelvis", 3.3, (0.20, 0.26, 0.12), (0.0, 0.0, 0.03), (0.3, 0.3, 0.35, 1)),
    Link("controller", 7.0, (0.20, 0.24, 0.25), (0.0, 0.0, 0.215), (0.2, 0.4, 0.8, 1)),
    Link("upper_structure", 3.5, (0.20, 0.26, 0.237), (0.0, 0.0, 0.4585), (0.85, 0.85, 0.85, 1)),
)

# one leg, 8.6 kg (Table I) = 7.6 kg of links + 1.0 kg sole plate (with the sensor's lower
# half) below the bushing
_LEG = (
    Link("hip_yaw_link", 1.2, (0.10, 0.08, 0.06), (0.0, 0.0, 0.04)),
    Link("hip_roll_link", 1.5, (0.10, 0.10, 0.08), (0.0, 0.0, 0.0)),
    Link("thigh", 2.6, (0.10, 0.10, 0.22), (0.0, 0.0, -0.15), (0.85, 0.85, 0.85, 1)),
    Link("shank", 1.9, (0.09, 0.09, 0.22), (0.0, 0.0, -0.15), (0.85, 0.85, 0.85, 1)),
    Link("ankle_link", 0.2, (0.07, 0.07, 0.05), (0.0, 0.0, 0.0)),
    Link("foot", 0.2, (0.08, 0.08, 0.03), (0.0, 0.0, -0.045), (0.3, 0.3, 0.35, 1)),
)

_SERVO = ServoParams(
    kp=(6000.0, 8000.0, 8000.0, 8000.0, 8000.0, 8000.0),
    kd=(80.0, 100.0, 100.0, 100.0, 100.0, 100.0),
    torque_limit=(100.0, 200.0, 200.0, 300.0, 200.0, 150.0),
    armature=(0.3, 0.3, 0.3, 0.3, 0.3, 0.3),
    damping=(1.0,) * 6,
    q_min=(-0.8, -0.6, -1.8, -0.05, -1.2, -0.6),
    q_max=(0.8, 0.6, 1.0, 2.4, 1.0, 0.6),
)

#: Geared drives (seed 001: "twelve servo drivers", a "local PD servo controller"; HRP-2's
#: legs use harmonic drives). Gear: Harmonic Drive CSF ratio 1/50 low-torque stiffness K1,
#: size 32 (5.4e4 N m/rad) for hip roll/pitch, knee and ankle pitch, size 25 (2.5e4 N m/rad)
#: for hip yaw and ankle roll (Harmonic Drive LLC CSF/CSG catalogue, table 42; sizes assumed
#: from the 100-300 N m torque limits). Rotor inertia: the ideal servo's armature. Gear
#: damping: 10 % of critical for the rotor on the locked gear (assumed).
_K_GEAR = (2.5e4, 5.4e4, 5.4e4, 5.4e4, 5.4e4, 2.5e4)
_DRIVES = DriveParams(
    kind=("geared",) * 6,
    gear_stiffness=_K_GEAR,
    gear_damping=tuple(round(2 * 0.1 * (k * 0.3) ** 0.5, 3) for k in _K_GEAR),
    motor_inertia=(0.3,) * 6,
    output_inertia=(0.0,) * 6,
    coulomb=(2.0,) * 6,
    viscous=(1.0,) * 6,
    stall_torque=(200.0, 400.0, 400.0, 600.0, 400.0, 300.0),
    no_load_speed=(8.0,) * 6,
    bandwidth_hz=(20.0,) * 6,
    zeta=0.7,
    servo_period=0.001,
    delay_periods=1,
)


def description() -> RobotDescription:
    """The HRP-2LR description (seed 001 Table I; assumptions in ``docs/robots.md``)."""
    return RobotDescription(
        name="hrp2lr",
        title="HRP-2LR running biped (seed 001, Kajita et al.)",
        leg=LegGeometry.hrp2lr(),
        body_links=_BODY,
        leg_links=_LEG,
        sole=SoleGeometry(length=0.170, width=0.110, thickness=0.02),
        foot_sensor=FootSensorKind.FT6,
        bushing=Bushing(z=-0.070, k_z=2.0e5, d_z=1.0e3, k_rot=2.0e4, d_rot=100.0),
        sole_link=1.0,
        ft_sensor_z=-0.050,
        servo=_SERVO,
        noise=SensorNoise(force=2.0, torque=0.2, gyro=0.005, accel=0.05),
        imu_pos=(0.0, 0.0, 0.10),
        control_period=0.005,
        physics_timestep=0.0005,
        friction=1.0,
        nominal_knee=1.0,
        drives=_DRIVES,
        # sole contact: dampratio 0.5; time constant 20 ms (omega dt = 0.05): the floor acts
        # on the 1 kg sole plate under the 2e5 N/m bushing, which kept oscillating (+-70 N
        # standing) at 5 ms and +-1 N at 10 ms (see ContactParams)
        contact=ContactParams(sole_timeconst_s=0.02, sole_dampratio=0.5),
        source="seed 001 Table I: 31.0 kg, 1.27 m, 300/300/93/120/170 mm, 8.6+7.0+6.8 kg",
    )
