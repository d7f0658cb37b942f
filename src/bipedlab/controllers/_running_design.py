"""Design of the running controller for a robot: the pattern from the robot's (believed) model,
the stabiliser's gains and its landing slot (seed 001; the rest ``docs/running.md``).

Pure numpy (no MuJoCo import).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from bipedlab._constants import GRAVITY as G
from bipedlab._errors import ParameterError
from bipedlab._params import check_range
from bipedlab._typing import FloatArray
from bipedlab.control.impact import ImpactAbsorber, ImpactAbsorberParams
from bipedlab.control.limits import SoleLimits
from bipedlab.control.lip import LIPParams
from bipedlab.control.posture import BodyPostureParams
from bipedlab.control.running import (
    FootLandingController,
    RunningStabilizer,
    RunningStabilizerParams,
)
from bipedlab.control.twodof import TwoDofParams
from bipedlab.patterns.running import (
    MassModel,
    RunningPattern,
    RunningPatternParams,
    running_pattern,
)
from bipedlab.robots import Link, RobotDescription, com_in_body

__all__ = [
    "CONTACT_FRACTION",
    "MOMENTUM_ITERATIONS",
    "DesignRelativeAbsorber",
    "build_pattern",
    "leg_stiffness",
    "make_stabilizer",
    "mass_model",
    "stabilizer_params",
]

#: contact threshold of the open-loop touchdown event, fraction of the weight (as the stabiliser's)
CONTACT_FRACTION = 0.06


def _vec3(v: Sequence[float] | FloatArray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def mass_model(robot: RobotDescription) -> MassModel:
    """The :class:`~bipedlab.patterns.running.MassModel` of ``robot``: its uniform boxes (as
    the MJCF builder writes them; the sole plate below the bushing rides with the ankle-roll
    frame, the bushing's deflection is neglected)."""
    body = tuple((lk.mass, _vec3(lk.pos), _vec3(lk.inertia)) for lk in robot.body_links)
    leg = [(f, lk.mass, _vec3(lk.pos), _vec3(lk.inertia)) for f, lk in enumerate(robot.leg_links)]
    if robot.bushing is not None:
        s = robot.sole
        plate = Link(
            "sole_plate", robot.sole_link, (s.length, s.width, s.thickness), (0.0, 0.0, 0.0)
        )
        leg.append(
            (
                5,
                robot.sole_link,
                (s.x_offset, s.y_offset, -robot.leg.ankle_to_sole + s.thickness / 2),
                _vec3(plate.inertia),
            )
        )
    return MassModel(body=body, leg=tuple(leg))


#: angular-momentum corrections of the pattern (``RunningPattern.solve_ik``) by default; 0 = the
#: static whole-body CoM match only. docs/running.md: with the attitude-filter fix both run, the
#: static pattern fell in 0 of 10 noise seeds (closed loop, 24 supports), the momentum-
#: compensated one (4 iterations) in 2 of 10, so the default stays 0 and ``reproduce running``
#: reports the compensated pattern as a variant.
MOMENTUM_ITERATIONS = 0


def build_pattern(
    params: RunningPatternParams,
    model: RobotDescription,
    *,
    momentum_iterations: int = MOMENTUM_ITERATIONS,
) -> RunningPattern:
    """Pattern + IK with the (perturbed) model's mass, whole-body CoM and (with
    ``momentum_iterations`` > 0) centroidal angular momentum kept near zero by body roll and
    pitch (docs/running.md)."""
    prm = dataclasses.replace(params, mass=model.mass)
    pat = running_pattern(prm)
    c0 = com_in_body(model, model.standing_joint_angles())
    if momentum_iterations > 0:
        pat.solve_ik(
            model.leg,
            body_offset=tuple(c0),
            iterations=5,
            mass_model=mass_model(model),
            momentum_iterations=momentum_iterations,
        )
    else:
        pat.solve_ik(
            model.leg,
            com_in_body=lambda q: com_in_body(model, q),
            body_offset=tuple(c0),
            iterations=5,
        )
    return pat


def stabilizer_params(
    robot: RobotDescription,
    pattern: RunningPattern,
    *,
    lip_hz: float = 1.5,
    posture_hz: float = 2.0,
    lip_rate_filter_s: float = 0.01,
    **flags: bool,
) -> RunningStabilizerParams:
    """Stabiliser gains for ``robot`` (seed 001 gives only the filter time constants and the
    impact thresholds; the rest is ``docs/running.md``)."""
    dt = robot.control_period
    b = robot.bushing
    kp_ankle = robot.servo.kp[4]
    k_rot = b.k_rot if b is not None else 1e5
    k_e = 1.0 / (1.0 / k_rot + 1.0 / kp_ankle)  # bushing in series with the ankle servo
    k_z = b.k_z / 2 if b is not None else 1e5  # bushing in series with leg/contact (estimate)
    mass = pattern.params.mass
    z_c = float(np.mean(pattern.com[:, 2]))
    c0 = com_in_body(robot, robot.standing_joint_angles())
    return RunningStabilizerParams(
        posture=BodyPostureParams.designed(dt, natural_frequency_hz=posture_hz),
        lip=dataclasses.replace(
            LIPParams.designed(dt, mass_kg=mass, com_height_m=z_c, natural_frequency_hz=lip_hz),
            rate_filter_s=lip_rate_filter_s,
        ),
        foot_torque=TwoDofParams.foot_torque(k_e, dt, output_limit=0.2),
        force_difference=TwoDofParams.force_distribution(k_z, dt, output_limit=0.03),
        impact=dataclasses.replace(
            ImpactAbsorberParams.scaled_to_weight(mass, dt=dt), max_offset_m=0.04
        ),
        sole=SoleLimits.rectangle(robot.sole.length, robot.sole.width, mu=robot.friction),
        body_com=_vec3(c0),
        contact_force_N=CONTACT_FRACTION * mass * G,
        **flags,
    )


def leg_stiffness(robot: RobotDescription, pattern: RunningPattern) -> float:
    """Vertical stiffness of the loaded leg at the pattern's designed force peak [N/m].

    The knee servo (kp) seen at the sole: a vertical force F through hip and ankle loads the
    knee with F l sin(q_k/2) for thigh = shank = l, so k_knee = kp / (l sin(q_k/2))^2; the hip
    and ankle pitch servos carry no static torque for such a force. In series with the
    bushing's k_z. For hrp2lr at the peak (knee 1.62 rad): 1.7e5 and 2e5 N/m -> 9.2e4 N/m
    (docs/running.md; measured while standing in the ideal simulation: 1.4 mm at 152 N per leg,
    1.1e5 N/m at knee 1.0 rad, where the formula gives 1.3e5 N/m).
    """
    f = pattern.f_d[:, :, 2]
    i, j = np.unravel_index(int(np.argmax(f)), f.shape)  # sample, foot (LEG_ORDER, as q)
    q_k = float(pattern.q[i, 6 * j + 3]) if pattern.q is not None else robot.nominal_knee
    geom = robot.leg
    lever = 0.5 * (geom.thigh + geom.shank) * math.sin(q_k / 2)
    k_knee = robot.servo.kp[3] / lever**2
    b = robot.bushing
    return k_knee if b is None else 1.0 / (1.0 / k_knee + 1.0 / b.k_z)


class DesignRelativeAbsorber:
    """Seed 001's impact absorber (eq. (32)) fed the force in excess of the design.

    Not in seed 001 (docs/running.md): the absorber's input is ``f_z - f_z^d + m g`` instead of
    ``f_z``, so its thresholds (410/400 N at 31 kg, 1.35/1.32 m g) lie the same 106/96 N
    (0.035/0.032 m g) above the designed total force as the seed's lie above the weight of a
    standing robot. With the seed's absolute thresholds the absorber fires in the middle of
    every support of this pattern (designed peak 1.885 m g = 573 N > 410 N) and shortens the
    legs by up to its 4 cm limit. Identical to the seed where ``f_z^d = m g``.

    Args:
        absorber: the :class:`~bipedlab.control.impact.ImpactAbsorber` (seed's thresholds).
        weight_N: m g of the robot [N], > 0.
    """

    def __init__(self, absorber: ImpactAbsorber, weight_N: float) -> None:
        self.absorber = absorber
        self.weight = check_range("weight_N", weight_N, 0.0, lo_open=True, unit="N")
        self.f_z_d = weight_N

    def reset(self) -> None:
        """Reset the absorber; designed force back to the weight."""
        self.absorber.reset()
        self.f_z_d = self.weight

    def set_design(self, f_z_d: float) -> None:
        """The designed total vertical force of this tick [N]."""
        self.f_z_d = float(f_z_d)

    def step_feet(self, f_z: FloatArray, z_plan_next: FloatArray) -> FloatArray:
        """Same offset for both feet from the excess force [m]."""
        x = max(float(np.sum(f_z)) - self.f_z_d + self.weight, 0.0)
        dz = self.absorber.step(x)
        return np.array([dz, dz])


def make_stabilizer(
    robot: RobotDescription,
    pattern: RunningPattern,
    *,
    landing: FootLandingController | None = None,
    design_relative_impact: bool = False,
    lip_hz: float = 1.5,
    posture_hz: float = 2.0,
    lip_rate_filter_s: float = 0.01,
    **flags: bool,
) -> RunningStabilizer:
    """A :class:`RunningStabilizer` with :func:`stabilizer_params` (gains and ablation flags
    passed on); ``design_relative_impact`` puts a :class:`DesignRelativeAbsorber` in the
    landing slot."""
    if not isinstance(design_relative_impact, bool):
        raise ParameterError("design_relative_impact", "True or False", design_relative_impact)
    prm = stabilizer_params(
        robot,
        pattern,
        lip_hz=lip_hz,
        posture_hz=posture_hz,
        lip_rate_filter_s=lip_rate_filter_s,
        **flags,
    )
    if landing is None and design_relative_impact:
        landing = DesignRelativeAbsorber(ImpactAbsorber(prm.impact), pattern.params.mass * G)
    return RunningStabilizer(prm, landing=landing)
