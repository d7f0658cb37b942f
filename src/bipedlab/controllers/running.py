"""The running controller: a :class:`~bipedlab.patterns.running.RunningPattern` played open loop
or through :class:`bipedlab.control.running.RunningStabilizer` (seed 001 Fig. 4), per tick.

Pure numpy (no MuJoCo import): the controller sees only an
:class:`~bipedlab.controllers.Observation`. Its design (pattern, gains, landing slot) is in
:mod:`bipedlab.controllers._running_design`.
"""

from __future__ import annotations

import math

import numpy as np

from bipedlab._constants import GRAVITY as G
from bipedlab._errors import ParameterError, StateError
from bipedlab._params import check_range
from bipedlab._typing import FloatArray
from bipedlab.control.distribution import RunPhase
from bipedlab.control.heading import HeadingController, HeadingParams
from bipedlab.control.running import RunningInputs, RunningStabilizer
from bipedlab.control.support_force import SupportForceController, SupportForceParams
from bipedlab.controllers._running_design import (
    CONTACT_FRACTION,
    DesignRelativeAbsorber,
)
from bipedlab.controllers._running_design import leg_stiffness as _leg_stiffness
from bipedlab.controllers._types import JointCommand, Observation
from bipedlab.estimation import AttitudeKalman, AttitudeKalmanParams
from bipedlab.kinematics import LEG_ORDER, feet_fk, leg_ik, rpy_to_matrix
from bipedlab.patterns.running import (
    PHASE_CODES,
    RegeneratedCom,
    RunningPattern,
    regenerate_com,
)
from bipedlab.robots import RobotDescription, com_in_body

__all__ = ["KALMAN", "RunningController"]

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
_FLIGHT_CODE = PHASE_CODES.index(RunPhase.FLIGHT)
_ZERO3 = np.zeros(3)  # body origin of the FK (read-only)
_ZERO3.flags.writeable = False


def _turn_feet(
    p_feet: FloatArray, r_feet: FloatArray, yaw: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Each foot's pose relative to the body (positions (2, 3), orientations (2, 3, 3)) turned
    about the body's vertical axis by its ``yaw`` (2,) [rad]: with the foot planted, the body
    turns on the spot (its position in the foot's frame is unchanged)."""
    p, r = p_feet.copy(), r_feet.copy()
    for k in range(2):
        c, s = math.cos(float(yaw[k])), math.sin(float(yaw[k]))
        rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        p[k] = rz @ p_feet[k]
        r[k] = rz @ r_feet[k]
    return p, r


class RunningController:
    """Pattern playback (open loop) or pattern + seed 001 stabiliser (closed loop), per tick.

    Args:
        robot: the real robot's description (leg geometry for FK/IK, control period).
        pattern: the pattern with joint angles (:meth:`RunningPattern.solve_ik` called).
        stabilizer: a :class:`RunningStabilizer`, or ``None`` for open loop.
        hold_in_flight: while both measured vertical forces are below the stabiliser's contact
            threshold, hold the posture and LIP loops (see :meth:`step`; not in seed 001).
        flight_hold_posture, flight_hold_lip: which loops ``hold_in_flight`` holds (third
            round, docs/running.md: both by default).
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
        hold_extend: with ``touchdown_event`` (not in seed 001, docs/running.md): while the
            clock holds a flight's last sample waiting for the touchdown, the references keep
            advancing instead of freezing: the landing foot keeps descending relative to the
            body at the designed touchdown speed of the CoM (at most ``max_extend_m``) and the
            other foot follows its swing as the pattern goes on (it keeps rising).
        max_extend_m: largest extension of the landing leg during a hold [m], in [0, 0.1].
        heading: closed loop only (not in seed 001, docs/running.md "Third round"): hold the
            heading with :class:`~bipedlab.control.heading.HeadingController` (yaw integrated
            from the gyro; each foot's designed pose turned about the body's vertical axis by
            its yaw relative to the body; support = measured vertical force above the
            stabiliser's contact threshold).
        heading_hz: the heading loop's bandwidth [Hz] at one correction per designed step
            (support + flight), > 0 (:meth:`HeadingParams.designed`).
        heading_max_turn_deg: largest yaw of a foot relative to the body [deg], in (0, 20].
        posture_integral_hz: closed loop only (not in seed 001, docs/running.md "Fourth
            round"): slow integral action of the posture loop on the (roll, pitch) error [Hz],
            in [0, 1] (0 = off; :attr:`~bipedlab.control.posture.BodyPostureParams.integral_hz`);
            frozen in measured flights by the flight hold (the loop sees no error there).
        posture_integral_max_deg: its anti-windup bound [deg], in (0, the loop's max angle].
        lip_integral_hz: closed loop only (not in seed 001): slow integral action of the LIP
            loop on the (x, y) error [Hz], in [0, 1] (0 = off;
            :attr:`~bipedlab.control.lip.LIPParams.integral_hz`); held in measured flights.
        lip_integral_max_m: its anti-windup bound per axis [m], in (0, 0.2].
        lead_posture: closed loop only (not in seed 001): the posture loop's references (the
            pattern's body roll/pitch and their rates) are read ``lead_s`` ahead too, as the
            joint references (else at the pattern clock).
        touchdown_event: a flight ends when the landing foot's sensor measures contact (not in
            seed 001, docs/running.md; see :meth:`_clock`).
        max_hold_s: longest a hold of the pattern clock lasts [s], in [0, 1] (the touchdown
            event's and the support wait's).
        leg_stiffness: leg-compliance feed-forward [N/m], > 0, or ``None`` (off): each sole is
            lowered by its designed vertical force over this stiffness (not in seed 001).
        lead_s: the joint references are read this far ahead of the pattern clock [s], in
            [0, 0.1] (servo-lag lead; not in seed 001).
        support_wait_s: sixth round (not in seed 001, docs/running.md "Sixth round"): in the
            first ``support_wait_s`` of a support that follows a flight the pattern clock holds
            while the landing foot's measured vertical force is below the contact threshold
            (the references stop shortening the leg until the body has come down onto it), at
            most ``max_hold_s`` per hold [s], in [0, 0.2] (0 = off).
        support_wait_after_contact: seventh round (not in seed 001): the support wait holds
            only once the landing foot has measured contact in that support (it then waits
            while the foot is unloaded again; a landing foot that stays loaded is not waited
            for).
        support_force_hz: closed loop only, eighth round (not in seed 001, docs/running.md):
            support-force tracking (:class:`~bipedlab.control.support_force.
            SupportForceController`) at this bandwidth [Hz], in [0, 50] (0 = off), on the leg
            stiffness :func:`~bipedlab.controllers.leg_stiffness` of ``robot`` and ``pattern``:
            each support sole's height reference is lowered while its measured force is below
            the designed one and raised while above.
        landing_clearance_m: eleventh round (not in seed 001, docs/running.md "Eleventh
            round"): the landing foot's sole is raised by up to this much [m], in [0, 0.02]
            (0 = off), over each flight that ends in its landing: ``c (1 - cos(pi s)) / 2``
            with ``s`` the fraction of the flight done (``c`` at the designed touchdown, zero
            rate at both ends), then lowered back to the design as ``c (1 + cos(pi s)) / 2``
            over the first ``landing_clearance_release_s`` of the support (``s`` the fraction
            of that time done). Aimed at the early touch of a late, low flight: the designed
            foot reaches the floor at the designed touchdown while the real body, launched
            ~30 ms late, is at its apex there.
        landing_clearance_release_s: how long into the support the clearance is given back
            [s], in (0, 0.2].
    """

    def __init__(
        self,
        robot: RobotDescription,
        pattern: RunningPattern,
        stabilizer: RunningStabilizer | None = None,
        *,
        hold_in_flight: bool = True,
        flight_hold_posture: bool = True,
        flight_hold_lip: bool = True,
        touchdown_event: bool = False,
        max_hold_s: float = 0.15,
        leg_stiffness: float | None = None,
        lead_s: float = 0.0,
        regenerate: bool = False,
        regen_window_s: float = 0.02,
        regen_max_offset_m: float = 0.05,
        regen_vertical: bool = False,
        hold_extend: bool = False,
        max_extend_m: float = 0.03,
        heading: bool = False,
        heading_hz: float = 0.3,
        heading_max_turn_deg: float = 4.0,
        posture_integral_hz: float = 0.0,
        posture_integral_max_deg: float = 3.0,
        lip_integral_hz: float = 0.0,
        lip_integral_max_m: float = 0.03,
        lead_posture: bool = False,
        support_wait_s: float = 0.0,
        support_wait_after_contact: bool = False,
        support_force_hz: float = 0.0,
        landing_clearance_m: float = 0.0,
        landing_clearance_release_s: float = 0.06,
    ) -> None:
        for name, flag in (
            ("hold_in_flight", hold_in_flight),
            ("flight_hold_posture", flight_hold_posture),
            ("flight_hold_lip", flight_hold_lip),
            ("touchdown_event", touchdown_event),
            ("regenerate", regenerate),
            ("regen_vertical", regen_vertical),
            ("hold_extend", hold_extend),
            ("heading", heading),
            ("lead_posture", lead_posture),
            ("support_wait_after_contact", support_wait_after_contact),
        ):
            if not isinstance(flag, bool):
                raise ParameterError(name, "True or False", flag)
        self.hold_in_flight = hold_in_flight
        self.flight_hold_posture = flight_hold_posture
        self.flight_hold_lip = flight_hold_lip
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
        self.hold_extend = hold_extend
        self.max_extend = check_range("max_extend_m", max_extend_m, 0.0, 0.1, unit="m")
        if pattern.q is None:
            raise StateError("pattern.q", "joint angles solved by solve_ik()", None)
        self._q: FloatArray = pattern.q
        self.robot = robot
        self.pattern = pattern
        self.stab = stabilizer
        self.lead_posture = lead_posture
        if stabilizer is not None and (posture_integral_hz != 0.0 or lip_integral_hz != 0.0):
            stabilizer.set_integral_action(
                posture_hz=posture_integral_hz,
                max_posture_rad=math.radians(posture_integral_max_deg),
                lip_hz=lip_integral_hz,
                max_lip_m=lip_integral_max_m,
            )
        self.dt = robot.control_period
        self.touchdown_event = touchdown_event
        self.max_hold = int(
            round(check_range("max_hold_s", max_hold_s, 0.0, 1.0, unit="s") / self.dt)
        )
        if leg_stiffness is not None:
            check_range("leg_stiffness", leg_stiffness, 0.0, lo_open=True, unit="N/m")
        self.leg_stiffness = leg_stiffness
        self.lead = int(round(check_range("lead_s", lead_s, 0.0, 0.1, unit="s") / self.dt))
        self.wait_after_contact = support_wait_after_contact
        f_b = check_range("support_force_hz", support_force_hz, 0.0, 50.0, unit="Hz")
        self.support_force: SupportForceController | None = None
        if stabilizer is not None and f_b > 0.0:
            self.support_force = SupportForceController(
                SupportForceParams.designed(
                    robot.control_period,
                    bandwidth_hz=f_b,
                    leg_stiffness_N_per_m=_leg_stiffness(robot, pattern),
                    contact_force_N=stabilizer.params.contact_force_N,
                )
            )
        wait = int(
            round(check_range("support_wait_s", support_wait_s, 0.0, 0.2, unit="s") / self.dt)
        )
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
        # support wait: per sample of the first ``wait`` samples of a support after a flight,
        # the foot that landed (-1 elsewhere) and the support's first sample
        self._wait_foot = np.full(n, -1)
        self._wait_start = np.full(n, -1)
        for j in range(1, n):
            if fl[j - 1] and not fl[j]:
                c = pattern.contact[j]
                if c.any():
                    stop = min(n, j + wait)
                    run = np.flatnonzero(fl[j:stop])
                    stop = j + int(run[0]) if run.size else stop
                    self._wait_foot[j:stop] = int(np.flatnonzero(c)[0])
                    self._wait_start[j:stop] = j
        self._clearance = self._landing_clearance(
            check_range("landing_clearance_m", landing_clearance_m, 0.0, 0.02, unit="m"),
            check_range(
                "landing_clearance_release_s",
                landing_clearance_release_s,
                0.0,
                0.2,
                lo_open=True,
                unit="s",
            ),
        )
        self.kalman = AttitudeKalman(KALMAN)
        self.heading: HeadingController | None = None
        hp = HeadingParams.designed(
            robot.control_period,
            step_period_s=pattern.params.t_support + pattern.params.t_flight,
            bandwidth_hz=heading_hz,
            max_turn_deg=heading_max_turn_deg,
        )
        if heading:
            self.heading = HeadingController(hp)
        self.reset()

    def _landing_clearance(self, c: float, release_s: float) -> FloatArray | None:
        """Per pattern sample and foot, the ``landing_clearance_m`` raise of the sole (N, 2)
        [m] (see the class), or ``None`` when it is off."""
        if c == 0.0:
            return None
        pat = self.pattern
        n = len(pat)
        out = np.zeros((n, 2))
        fl = (pat.phase == PHASE_CODES.index(RunPhase.FLIGHT)).astype(np.int8)
        edges = np.flatnonzero(np.diff(np.r_[0, fl, 0]))
        rel = max(1, int(round(release_s / self.dt)))
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            foot = int(self._land[a])
            if foot < 0 or b >= n:
                continue
            s = (np.arange(a, b) - a + 1) / (b - a)  # 1 at the flight's last sample
            out[a:b, foot] = c * (1.0 - np.cos(np.pi * s)) / 2.0
            stop = min(n, b + rel)
            s = (np.arange(b, stop) - b) / rel  # 0 at the touchdown sample
            out[b:stop, foot] = np.maximum(out[b:stop, foot], c * (1.0 + np.cos(np.pi * s)) / 2.0)
        return out

    def reset(self) -> None:
        """Back to the pattern's start."""
        self.k = 0
        self._held = 0
        self._wait_support, self._wait_touched = -1, False
        self._foot_offset = np.zeros((2, 3))
        self._prev_phase = -1
        self._win: list[FloatArray] = []
        self._win_foot = -1
        self._plan: RegeneratedCom | None = None
        self.replans: list[tuple[int, FloatArray, FloatArray]] = []
        self.kalman.reset()  # angles from the first accelerometer reading
        if self.heading is not None:
            self.heading.reset()
        if self.support_force is not None:
            self.support_force.reset()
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
                "yaw_est",
                "foot_yaw",
            )
        }

    def initial_q(self) -> FloatArray:
        """The pattern's first joint angles (12,) [rad] (stand the robot there first)."""
        q: FloatArray = self._q[0].copy()
        return q

    def _clock(self, f_z: FloatArray) -> int:
        """The pattern sample of this tick; advances the pattern clock.

        With ``touchdown_event`` (not in seed 001, docs/running.md) a flight ends when the
        landing foot's sensor measures contact: early contact jumps to the touchdown sample, and
        the flight's last sample is held (at most ``max_hold_s``) until contact is measured.
        With ``support_wait_s`` a sample in the first part of a support after a flight is
        held (at most ``max_hold_s``) while the landing foot measures no contact.
        """
        pat = self.pattern
        i = min(self.k, len(pat) - 1)
        thr = (
            self.stab.params.contact_force_N
            if self.stab is not None
            else CONTACT_FRACTION * pat.params.mass * G
        )
        w = int(self._wait_foot[i])
        if w >= 0:
            if self._wait_support != self._wait_start[i]:  # a new support: nothing measured yet
                self._wait_support, self._wait_touched = int(self._wait_start[i]), False
            if f_z[w] >= thr:
                self._wait_touched = True
            elif (self._wait_touched or not self.wait_after_contact) and self._held < self.max_hold:
                self._held += 1
                return i  # support wait: the clock does not advance
        if self.touchdown_event and self._td[i] >= 0 and self._land[i] >= 0:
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
        roll, pitch = self.kalman.step(obs.gyro, obs.accel, self.dt)
        rp = np.array([roll, pitch])
        r_b = rpy_to_matrix(roll, pitch, 0.0)
        qm = obs.q
        if qm.shape != (12,) or not math.isfinite(float(qm.sum())):
            raise ParameterError("obs.q", "12 finite joint angles [rad]", qm)
        # feet in LEG_ORDER (left, right), as the pattern's arrays and the observation's
        p_feet, r_feet = self._feet(r_b, qm)
        ff, ft = obs.foot_force, obs.foot_torque
        f, tau = np.empty((2, 3)), np.empty((2, 3))
        f[0], f[1] = r_feet[0] @ ff[0], r_feet[1] @ ff[1]
        tau[0], tau[1] = r_feet[0] @ ft[0], r_feet[1] @ ft[1]
        i = self._clock(f[:, 2])
        # servo-lag lead (not in seed 001, docs/running.md): the joint references are read
        # ``lead_s`` ahead of the pattern clock; phase and designed forces are not. While a
        # flight waits for its touchdown event the lead stops at the flight's last sample.
        j = min(i + self.lead, len(pat) - 1)
        if self.touchdown_event and self._td[i] >= 0:
            j = min(j, int(self._td[i]) - 1)
        q_d = self._q[j]
        # R_B^d: the pattern's body attitude (roll/pitch that keep the centroidal angular
        # momentum near zero, docs/running.md; upright without the momentum correction)
        r_bd = rpy_to_matrix(*pat.body_rpy[j].tolist())
        # eqs. (1)-(2): feet relative to p_B^in = origin
        p_feet_d, r_feet_d = self._feet(r_bd, q_d)
        extended = self.hold_extend and self.touchdown_event and self._held > 0 and self._td[i] >= 0
        if extended:
            p_feet_d = self._extend(i, p_feet_d)
        # leg-compliance feed-forward (not in seed 001, docs/running.md): lower each sole by
        # its designed vertical force over the leg's stiffness (lengthen the leg)
        dz_ff = (
            np.zeros(2) if self.leg_stiffness is None else -pat.f_d[j, :, 2] / self.leg_stiffness
        )
        if self._clearance is not None:
            dz_ff = dz_ff + self._clearance[j]
        foot_yaw = np.zeros(2)
        if self.heading is not None and self.stab is not None:
            sup = f[:, 2] >= self.stab.params.contact_force_N
            foot_yaw = self.heading.step(obs.gyro, roll, pitch, sup)
            p_feet_d, r_feet_d = _turn_feet(p_feet_d, r_feet_d, foot_yaw)
        lip = (-(p_feet[0] + p_feet[1]) / 2) - (-(p_feet_d[0] + p_feet_d[1]) / 2)
        dz_a, dz_b, ang = np.zeros(2), 0.0, np.zeros(2)
        sat = False
        lg_dc = np.zeros(3)
        if self.stab is None:
            if self.leg_stiffness is None and self._clearance is None and not extended:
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
            ip = j if self.lead_posture else i  # index of the posture loop's references
            airborne = bool((f[:, 2] < self.stab.params.contact_force_N).all())
            if self.hold_in_flight and airborne:
                # Measured flight (not in seed 001, docs/running.md): the feet cannot turn the
                # body (angular momentum is conserved) and the LIP model does not hold, so the
                # posture loop sees no error (its rates are zeroed: no wind-up) and the LIP loop
                # keeps the feet offsets of the last contact (each part can be switched off).
                if self.flight_hold_posture:
                    rp_in, gyro_in = pat.body_rpy[ip, :2], pat.body_omega[ip, :2]
                    self.stab.posture.rates[:] = 0.0
                if self.flight_hold_lip:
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
                    rp_d=pat.body_rpy[ip, :2],
                    gyro=gyro_in,
                    gyro_d=pat.body_omega[ip, :2],
                    r_body_d=r_bd,
                    p_feet=p_feet_in,
                    r_feet=r_feet,
                    p_feet_d=p_feet_d,
                    r_feet_d=r_feet_d,
                    integrate=not airborne,
                )
            )
            dz_a, dz_b, ang = out.dz_a, out.dz_b, out.posture_angles
            pf = out.p_feet.copy()
            pf[:, 2] += dz_ff
            if self.support_force is not None:
                pf[:, 2] -= self.support_force.step(f[:, 2], pat.f_d[i, :, 2])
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
        lg["yaw_est"].append(0.0 if self.heading is None else self.heading.yaw)
        lg["foot_yaw"].append(foot_yaw)
        return JointCommand(q=q)

    def _extend(self, i: int, p_feet_d: FloatArray) -> FloatArray:
        """``hold_extend``: the designed feet of a held flight sample ``i``, advanced by the time
        held (see the class)."""
        pat = self.pattern
        td, land = int(self._td[i]), int(self._land[i])
        held_s = self._held * self.dt
        p = p_feet_d.copy()
        p[land, 2] -= min(self.max_extend, max(0.0, -float(pat.com_vel[td, 2])) * held_s)
        k = min(td + self._held, len(pat) - 1)
        p_adv, _ = self._feet(rpy_to_matrix(*pat.body_rpy[k].tolist()), self._q[k])
        p[1 - land] = p_adv[1 - land]
        return p

    def _feet(self, r_b: FloatArray, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Sole positions (2, 3) [m] and orientations (2, 3, 3) relative to the body origin for
        body attitude ``r_b`` and joint angles ``q``, feet in LEG_ORDER (left, right)."""
        pl, rl, pr, rr = feet_fk(self.robot.leg, _ZERO3, r_b, q, check=False)
        p, r = np.empty((2, 3)), np.empty((2, 3, 3))  # feet_fk returns LEG_ORDER's order
        p[0], p[1], r[0], r[1] = pl, pr, rl, rr
        return p, r

    def _regen(
        self,
        i: int,
        q: FloatArray,
        r_b: FloatArray,
        p_feet: FloatArray,
        q_d: FloatArray,
        r_bd: FloatArray,
        p_feet_d: FloatArray,
    ) -> FloatArray:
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
            off: FloatArray = p.offset[i - p.start]
            return off
        return np.zeros(3)

    def _ik(
        self,
        p_body: FloatArray,
        r_body: FloatArray,
        p_feet: FloatArray,
        r_feet: FloatArray,
        q_d: FloatArray,
    ) -> tuple[FloatArray, bool]:
        """Joint angles for body and feet poses (feet in LEG_ORDER); a leg out of reach keeps
        the pattern's angles (second return value True)."""
        q = np.empty(12)
        sat = False
        for j, side in enumerate(LEG_ORDER):
            pf = r_body.T @ (p_feet[j] - p_body)
            rf = r_body.T @ r_feet[j]
            try:
                if not math.isfinite(float(pf.sum()) + float(rf.sum())):
                    raise ParameterError("foot pose", "finite", (pf, rf))
                q[6 * j : 6 * j + 6] = leg_ik(self.robot.leg, pf, rf, side, clamp=True, check=False)
            except ValueError:  # non-finite, hip below ankle etc.: keep the pattern's angles
                q[6 * j : 6 * j + 6] = q_d[6 * j : 6 * j + 6]
                sat = True
        return q, sat
