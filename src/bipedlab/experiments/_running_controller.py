"""The running experiment's glue: realism options, the pattern's (perturbed) model, and the
per-tick controller that plays a :class:`~bipedlab.patterns.running.RunningPattern` open loop or
through :class:`bipedlab.control.running.RunningStabilizer` (seed 001 Fig. 4).

Pure numpy (no MuJoCo import): the controller sees only an :class:`~bipedlab.sim.Observation`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bipedlab._errors import StateError
from bipedlab._params import check_int, check_range
from bipedlab.control.distribution import RunPhase
from bipedlab.control.impact import ImpactAbsorber, ImpactAbsorberParams
from bipedlab.control.limits import SoleGeometry as LimitSole
from bipedlab.control.lip import LIPParams
from bipedlab.control.posture import BodyPostureParams
from bipedlab.control.running import (
    FootLandingController,
    RunningInputs,
    RunningStabilizer,
    RunningStabilizerParams,
)
from bipedlab.control.twodof import TwoDofParams
from bipedlab.estimation import AttitudeKalman, AttitudeKalmanParams
from bipedlab.kinematics import LEG_ORDER, feet_fk, leg_ik, rpy_to_matrix
from bipedlab.patterns.running import (
    FEET,
    PHASE_CODES,
    MassModel,
    RunningPattern,
    RunningPatternParams,
    regenerate_com,
    running_pattern,
)
from bipedlab.robots import Link, RobotDescription, get_robot
from bipedlab.sim import JointCommand, Observation, com_in_body

__all__ = [
    "DesignRelativeAbsorber",
    "RunningController",
    "RunningRealism",
    "build_pattern",
    "mass_model",
    "pattern_model",
    "leg_stiffness",
    "sim_robot",
    "stabilizer_params",
]

G = 9.81
#: Attitude filter of the running controller. The robot starts at rest and the simulated gyros
#: have no bias (``SensorNoise``: white noise only), so the priors are tight: with the
#: estimator's defaults (0.1 rad, 0.02 rad/s) the first second's estimate of a standing robot
#: wandered by up to 1.5 deg from the truth in the ideal simulation, and the posture loop
#: (2 Hz) followed it (docs/running.md). The bias stays a state (real gyros have one).
#: Third follow-up (docs/running.md): during running the accelerometer's tilt is wrong by up to
#: ~17 deg in support (horizontal accelerations ~3 m/s^2 at ~1 g) and meaningless in flight
#: (free fall, |a| ~ 0); with the default accelerometer noise (0.05 rad per tick, a ~3.5 s
#: correction) and the gyro-bias states these errors drove the estimate 5-10 deg (old pattern)
#: and up to 84 deg (momentum-compensated pattern, its body pitches +-5 deg at the step rate)
#: away from the truth in 10 s of open-loop running, and the posture loop followed it. The
#: accelerometer is now trusted 10x less (0.5 rad per tick, a ~35 s correction) and the bias is
#: not estimated (the simulated gyros have none; a real robot would calibrate it standing):
#: errors 0.6/0.4 deg (old pattern) and 0.9/2.3 deg (new), roll/pitch, over 9.5 s open loop.
KALMAN = AttitudeKalmanParams(
    initial_angle_std=0.01, initial_bias_std=0.002, accel_angle_noise=0.5, estimate_bias=False
)
#: contact threshold of the open-loop touchdown event, fraction of the weight (as the stabiliser's)
CONTACT_FRACTION = 0.06
_FLIGHT_CODE = PHASE_CODES.index(RunPhase.FLIGHT)
#: index of FEET (right, left) in LEG_ORDER (left, right)
_LO = [LEG_ORDER.index(s) for s in FEET]


@dataclass(frozen=True)
class RunningRealism:
    """The differences between the simulated robot and the pattern's world (``docs/running.md``).

    Attributes:
        servo_delay_s: delay between a reference and the servo acting on it [s], in [0, 0.1].
            Default 0.01: the PD servos (kp 8000 N m/rad against a leg's inertia) add their own
            ~10-20 ms tracking lag, so the total lag is in seed 001's measured 20-30 ms.
        bushing_scale: multiplier of the rubber bushing's stiffness (sole compliance) [-], in
            [0.05, 20]; 1 = the robot's 2e5 N/m, 2e4 N m/rad.
        mass_error: relative error of the total mass in the pattern's model [-], in [-0.5, 0.5]
            (+0.05: the pattern believes the robot 5 % heavier).
        com_error_m: forward error of the body's CoM in the pattern's model [m], in
            [-0.1, 0.1] (the pattern believes the torso CoM this far ahead of the truth).
        noise: sensor noise of the robot's documented levels (seeded).
        friction: sole-floor Coulomb friction coefficient [-], in (0, 5].
        seed: seed of the sensor noise [-], >= 0.
    """

    servo_delay_s: float = 0.01
    bushing_scale: float = 1.0
    mass_error: float = 0.05
    com_error_m: float = 0.01
    noise: bool = True
    friction: float = 0.8
    seed: int = 0

    def __post_init__(self) -> None:
        check_range("servo_delay_s", self.servo_delay_s, 0.0, 0.1, unit="s")
        check_range("bushing_scale", self.bushing_scale, 0.05, 20.0)
        check_range("mass_error", self.mass_error, -0.5, 0.5)
        check_range("com_error_m", self.com_error_m, -0.1, 0.1, unit="m")
        check_range("friction", self.friction, 0.0, 5.0, lo_open=True)
        check_int("seed", self.seed, 0)

    @classmethod
    def ideal(cls) -> RunningRealism:
        """No lag, no noise, exact model, the robot's bushing, friction 1.0."""
        return cls(servo_delay_s=0.0, mass_error=0.0, com_error_m=0.0, noise=False, friction=1.0)


def sim_robot(realism: RunningRealism, base: str | RobotDescription = "hrp2lr") -> RobotDescription:
    """The simulated robot: ``base`` with the realism's friction and bushing stiffness."""
    d = get_robot(base)
    b = d.bushing
    if b is not None and realism.bushing_scale != 1.0:
        s = realism.bushing_scale
        b = dataclasses.replace(b, k_z=b.k_z * s, k_rot=b.k_rot * s)
    return dataclasses.replace(d, friction=realism.friction, bushing=b)


def pattern_model(robot: RobotDescription, realism: RunningRealism) -> RobotDescription:
    """The robot as the pattern believes it: body-link masses scaled so that the total mass is
    off by ``mass_error``, and the body links' CoM shifted forward by ``com_error_m``."""
    m_true = robot.mass
    extra = realism.mass_error * m_true
    m_body = sum(lk.mass for lk in robot.body_links)
    scale = (m_body + extra) / m_body
    links = tuple(
        Link(
            lk.name,
            lk.mass * scale,
            lk.size,
            (lk.pos[0] + realism.com_error_m, lk.pos[1], lk.pos[2]),
            lk.rgba,
        )
        for lk in robot.body_links
    )
    return dataclasses.replace(robot, body_links=links)


def mass_model(robot: RobotDescription) -> MassModel:
    """The :class:`~bipedlab.patterns.running.MassModel` of ``robot``: its uniform boxes (as
    the MJCF builder writes them; the sole plate below the bushing rides with the ankle-roll
    frame, the bushing's deflection is neglected)."""
    body = tuple(
        (lk.mass, tuple(map(float, lk.pos)), tuple(map(float, lk.inertia)))
        for lk in robot.body_links
    )
    leg = [
        (f, lk.mass, tuple(map(float, lk.pos)), tuple(map(float, lk.inertia)))
        for f, lk in enumerate(robot.leg_links)
    ]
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
                tuple(map(float, plate.inertia)),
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
        sole=LimitSole.rectangle(robot.sole.length, robot.sole.width, mu=robot.friction),
        body_com=tuple(float(x) for x in c0),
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
    i, k = np.unravel_index(int(np.argmax(f)), f.shape)
    j = LEG_ORDER.index(FEET[int(k)])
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

    def step_feet(self, f_z: np.ndarray, z_plan_next: np.ndarray) -> np.ndarray:
        """Same offset for both feet from the excess force [m]."""
        x = max(float(np.sum(f_z)) - self.f_z_d + self.weight, 0.0)
        dz = self.absorber.step(x)
        return np.array([dz, dz])


class RunningController:
    """Pattern playback (open loop) or pattern + seed 001 stabiliser (closed loop), per tick.

    Args:
        robot: the real robot's description (leg geometry for FK/IK, control period).
        pattern: the pattern with joint angles (:meth:`RunningPattern.solve_ik` called).
        stabilizer: a :class:`RunningStabilizer`, or ``None`` for open loop.
        hold_in_flight: while both measured vertical forces are below the stabiliser's contact
            threshold, hold the posture and LIP loops (see :meth:`step`; not in seed 001).
        regenerate: closed loop only (not in seed 001, docs/running.md "beyond the paper"): at
            each touchdown after a flight, ``regen_window_s`` later, the CoM relative to the
            support foot is estimated from FK of the measured joint angles and the estimated
            body attitude (seed 001 eq. (2)), its offset from the design is fitted over the
            window (position and rate), and the rest of the support is re-planned by
            :func:`~bipedlab.patterns.running.regenerate_com` (starts at the measured state,
            nominal again at lift-off, ballistic flight). The design fed to the stabiliser
            (feet relative to the body) is shifted by minus the re-planned offset.
        regen_window_s: estimation window after the touchdown [s], in [0.01, 0.1].
        regen_max_offset_m: the measured offset is clipped to this per axis [m], in (0, 0.2];
            its rate to this over 0.1 s.
        regen_vertical: re-plan the vertical CoM too (else horizontal only).
    """

    def __init__(
        self,
        robot: RobotDescription,
        pattern: RunningPattern,
        stabilizer: RunningStabilizer | None = None,
        *,
        hold_in_flight: bool = True,
        touchdown_event: bool = False,
        max_hold_s: float = 0.15,
        leg_stiffness: float | None = None,
        lead_s: float = 0.0,
        regenerate: bool = False,
        regen_window_s: float = 0.02,
        regen_max_offset_m: float = 0.05,
        regen_vertical: bool = False,
    ) -> None:
        self.hold_in_flight = hold_in_flight
        self.regenerate = regenerate
        self.regen_window = int(
            round(
                check_range("regen_window_s", regen_window_s, 0.01, 0.1, unit="s")
                / robot.control_period
            )
        )
        self.regen_max = check_range(
            "regen_max_offset_m", regen_max_offset_m, 0.0, 0.2, lo_open=True, unit="m"
        )
        self.regen_vertical = regen_vertical
        if pattern.q is None:
            raise StateError("pattern.q", "joint angles solved by solve_ik()", None)
        self.robot = robot
        self.pattern = pattern
        self.stab = stabilizer
        self.dt = robot.control_period
        self.touchdown_event = touchdown_event
        self.max_hold = int(
            round(check_range("max_hold_s", max_hold_s, 0.0, 1.0, unit="s") / self.dt)
        )
        if leg_stiffness is not None:
            check_range("leg_stiffness", leg_stiffness, 0.0, lo_open=True, unit="N/m")
        self.leg_stiffness = leg_stiffness
        self.lead = int(round(check_range("lead_s", lead_s, 0.0, 0.1, unit="s") / self.dt))
        # per flight sample: index of the touchdown sample that ends the flight and the foot
        # that lands there (-1 where not in flight)
        n = len(pattern)
        fl = pattern.phase == PHASE_CODES.index(RunPhase.FLIGHT)
        self._td = np.full(n, -1)
        self._land = np.full(n, -1)
        nxt = -1
        for j in range(n - 1, -1, -1):
            if not fl[j]:
                nxt = j
            elif nxt >= 0:
                self._td[j] = nxt
                c = pattern.contact[nxt]
                self._land[j] = int(np.flatnonzero(c)[0]) if c.any() else -1
        self.kalman = AttitudeKalman(KALMAN)
        self.reset()

    def reset(self) -> None:
        """Back to the pattern's start."""
        self.k = 0
        self._held = 0
        self._foot_offset = np.zeros((2, 3))
        self._prev_phase = -1
        self._win: list[np.ndarray] = []
        self._win_foot = -1
        self._plan = None
        self.replans: list[tuple[int, np.ndarray, np.ndarray]] = []
        self.kalman.reset()  # angles from the first accelerometer reading
        if self.stab is not None:
            self.stab.reset()
        self.log: dict[str, list] = {
            k: []
            for k in (
                "t",
                "i",
                "phase",
                "fz",
                "fz_d",
                "tau",
                "rp",
                "lip",
                "dz_a",
                "dz_b",
                "angles",
                "sat",
                "regen_offset",
            )
        }

    def _clock(self, f_z: np.ndarray) -> int:
        """The pattern sample of this tick; advances the pattern clock.

        With ``touchdown_event`` (not in seed 001, docs/running.md) a flight ends when the
        landing foot's sensor measures contact: early contact jumps to the touchdown sample, and
        the flight's last sample is held (at most ``max_hold_s``) until contact is measured.
        """
        pat = self.pattern
        i = min(self.k, len(pat) - 1)
        if self.touchdown_event and self._td[i] >= 0 and self._land[i] >= 0:
            thr = (
                self.stab.params.contact_force_N
                if self.stab is not None
                else CONTACT_FRACTION * pat.params.mass * G
            )
            if f_z[self._land[i]] >= thr:
                i = int(self._td[i])
            elif i == self._td[i] - 1 and self._held < self.max_hold:
                self._held += 1
                return i  # hold: the clock does not advance
        self._held = 0
        self.k = i + 1
        return i

    def step(self, obs: Observation) -> JointCommand:
        """One servo tick: sensors in, joint references out."""
        pat = self.pattern
        geom = self.robot.leg
        roll, pitch = self.kalman.step(obs.gyro, obs.accel, self.dt)
        rp = np.array([roll, pitch])
        r_b = rpy_to_matrix(roll, pitch, 0.0)
        pl, rl, pr, rr = feet_fk(geom, np.zeros(3), r_b, obs.q)
        p_feet, r_feet = np.stack([pr, pl]), np.stack([rr, rl])
        f = np.stack([r_feet[k] @ obs.foot_force[_LO[k]] for k in range(2)])
        tau = np.stack([r_feet[k] @ obs.foot_torque[_LO[k]] for k in range(2)])
        i = self._clock(f[:, 2])
        # servo-lag lead (not in seed 001, docs/running.md): the joint references are read
        # ``lead_s`` ahead of the pattern clock; phase and designed forces are not. While a
        # flight waits for its touchdown event the lead stops at the flight's last sample.
        j = min(i + self.lead, len(pat) - 1)
        if self.touchdown_event and self._td[i] >= 0:
            j = min(j, int(self._td[i]) - 1)
        q_d = pat.q[j]
        # R_B^d: the pattern's body attitude (roll/pitch that keep the centroidal angular
        # momentum near zero, docs/running.md; upright without the momentum correction)
        r_bd = rpy_to_matrix(*pat.body_rpy[j])
        # eqs. (1)-(2): feet relative to p_B^in = origin (right, left order)
        pl_d, rl_d, pr_d, rr_d = feet_fk(geom, np.zeros(3), r_bd, q_d)
        p_feet_d, r_feet_d = np.stack([pr_d, pl_d]), np.stack([rr_d, rl_d])
        # leg-compliance feed-forward (not in seed 001, docs/running.md): lower each sole by
        # its designed vertical force over the leg's stiffness (lengthen the leg)
        dz_ff = (
            np.zeros(2) if self.leg_stiffness is None else -pat.f_d[j, :, 2] / self.leg_stiffness
        )
        lip = (-(p_feet[0] + p_feet[1]) / 2) - (-(p_feet_d[0] + p_feet_d[1]) / 2)
        dz_a, dz_b, ang = np.zeros(2), 0.0, np.zeros(2)
        sat = False
        lg_dc = np.zeros(3)
        if self.stab is None:
            if self.leg_stiffness is None:
                q = q_d.copy()
            else:
                pf = p_feet_d.copy()
                pf[:, 2] += dz_ff
                q, sat = self._ik(np.zeros(3), r_bd, pf, r_feet_d, q_d)
        else:
            dc = np.zeros(3)
            if self.regenerate:
                dc = self._regen(i, obs.q, r_b, p_feet, q_d, r_bd, p_feet_d)
                p_feet_d = p_feet_d - dc
            lg_dc = dc
            rp_in, gyro_in, p_feet_in = rp, obs.gyro[:2], p_feet
            airborne = bool((f[:, 2] < self.stab.params.contact_force_N).all())
            if self.hold_in_flight and airborne:
                # Measured flight (not in seed 001, docs/running.md): the feet cannot turn the
                # body (angular momentum is conserved) and the LIP model does not hold, so the
                # posture loop sees no error (its rates are zeroed: no wind-up) and the LIP loop
                # keeps the feet offsets of the last contact.
                rp_in, gyro_in = pat.body_rpy[i, :2], pat.body_omega[i, :2]
                self.stab.posture.rates[:] = 0.0
                p_feet_in = p_feet_d + self._foot_offset
            else:
                self._foot_offset = p_feet - p_feet_d
            if isinstance(self.stab.landing, DesignRelativeAbsorber):
                self.stab.landing.set_design(float(pat.f_d[i, :, 2].sum()))
            out = self.stab.step(
                RunningInputs(
                    phase=pat.run_phase(i),
                    f_d=pat.f_d[i],
                    tau_d=pat.tau_d[i],
                    f=f,
                    tau=tau,
                    rp=rp_in,
                    rp_d=pat.body_rpy[i, :2],
                    gyro=gyro_in,
                    gyro_d=pat.body_omega[i, :2],
                    r_body_d=r_bd,
                    p_feet=p_feet_in,
                    r_feet=r_feet,
                    p_feet_d=p_feet_d,
                    r_feet_d=r_feet_d,
                )
            )
            dz_a, dz_b, ang = out.dz_a, out.dz_b, out.posture_angles
            pf = out.p_feet.copy()
            pf[:, 2] += dz_ff
            q, sat = self._ik(out.p_body, out.r_body, pf, out.r_feet, q_d)
        lg = self.log
        lg["t"].append(obs.t)
        lg["i"].append(i)
        lg["phase"].append(int(pat.phase[i]))
        lg["fz"].append(f[:, 2].copy())
        lg["fz_d"].append(pat.f_d[i, :, 2].copy())
        lg["tau"].append(tau[:, :2].copy())
        lg["rp"].append(rp.copy())
        lg["lip"].append(lip.copy())
        lg["dz_a"].append(np.asarray(dz_a, float).copy())
        lg["dz_b"].append(float(dz_b))
        lg["angles"].append(np.asarray(ang, float).copy())
        lg["sat"].append(sat)
        lg["regen_offset"].append(lg_dc.copy())
        return JointCommand(q=q)

    def _regen(
        self,
        i: int,
        q: np.ndarray,
        r_b: np.ndarray,
        p_feet: np.ndarray,
        q_d: np.ndarray,
        r_bd: np.ndarray,
        p_feet_d: np.ndarray,
    ) -> np.ndarray:
        """Online re-planning (``regenerate``): the CoM offset of this tick [m] (3,)."""
        pat = self.pattern
        ph = int(pat.phase[i])
        single = ph in (PHASE_CODES.index(RunPhase.RIGHT), PHASE_CODES.index(RunPhase.LEFT))
        if single and self._prev_phase == _FLIGHT_CODE:
            # touchdown after a flight: start the estimation window on the landing foot
            self._win = []
            self._win_foot = int(np.flatnonzero(pat.contact[i])[0])
            self._plan = None
        self._prev_phase = ph
        if self._win_foot >= 0:
            if not single:
                self._win_foot = -1  # left the support before the window was full
            else:
                k = self._win_foot
                # eq. (2): CoM relative to the support sole, measured (FK of the measured
                # joints, estimated attitude) minus designed (same FK on the design): the
                # model's own CoM error cancels to first order
                f_m = r_b @ com_in_body(self.robot, q) - p_feet[k]
                f_d = r_bd @ com_in_body(self.robot, q_d) - p_feet_d[k]
                self._win.append(f_m - f_d)
                if len(self._win) > self.regen_window:
                    w = np.asarray(self._win)
                    tt = np.arange(len(w)) * self.dt
                    slope, icpt = np.polyfit(tt, w, 1)
                    d0 = np.clip(icpt + slope * tt[-1], -self.regen_max, self.regen_max)
                    dv = np.clip(slope, -self.regen_max / 0.1, self.regen_max / 0.1)
                    if not self.regen_vertical:
                        d0[2] = dv[2] = 0.0
                    self._plan = regenerate_com(pat, i, pat.com[i] + d0, pat.com_vel[i] + dv)
                    self.replans.append((i, d0, dv))
                    self._win_foot = -1
        p = self._plan
        if p is not None and p.start <= i <= p.end:
            return p.offset[i - p.start]
        return np.zeros(3)

    def _ik(
        self,
        p_body: np.ndarray,
        r_body: np.ndarray,
        p_feet: np.ndarray,
        r_feet: np.ndarray,
        q_d: np.ndarray,
    ) -> tuple[np.ndarray, bool]:
        """Joint angles for body and feet poses (feet order :data:`FEET`); a leg out of reach
        keeps the pattern's angles (second return value True)."""
        q = np.empty(12)
        sat = False
        for j, side in enumerate(LEG_ORDER):
            k = FEET.index(side)
            try:
                q[6 * j : 6 * j + 6] = leg_ik(
                    self.robot.leg,
                    r_body.T @ (p_feet[k] - p_body),
                    r_body.T @ r_feet[k],
                    side,
                    clamp=True,
                )
            except ValueError:  # hip below ankle etc.: keep the pattern's angles
                q[6 * j : 6 * j + 6] = q_d[6 * j : 6 * j + 6]
                sat = True
        return q, sat


def make_stabilizer(
    robot: RobotDescription,
    pattern: RunningPattern,
    *,
    landing: FootLandingController | None = None,
    design_relative_impact: bool = False,
    **kw: Any,
) -> RunningStabilizer:
    """A :class:`RunningStabilizer` with :func:`stabilizer_params` (gains and flags in kw);
    ``design_relative_impact`` puts a :class:`DesignRelativeAbsorber` in the landing slot."""
    prm = stabilizer_params(robot, pattern, **kw)
    if landing is None and design_relative_impact:
        landing = DesignRelativeAbsorber(ImpactAbsorber(prm.impact), pattern.params.mass * G)
    return RunningStabilizer(prm, landing=landing)
