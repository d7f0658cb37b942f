"""A dynamically consistent running (and stepping-in-place) pattern for a biped (seed 001).

Seed 001 generated HRP-2LR's running pattern by resolved momentum control (RMC). bipedlab uses a
**CoM-based point-foot model** instead (a spring-mass-like vertical profile with a variable-height
linear inverted pendulum horizontally); ``docs/running.md`` says why. The model:

* **Vertical**: during a support phase of length ``T_s`` the designed vertical force is
  ``f_z = m g (b + A sin(pi tau / T_s))``; during the phase between supports (flight of length
  ``T_f``, ``b = 0``; or, for stepping in place, double support of length ``T_d`` with
  ``f_z = m g b``) it is ``m g b``. ``A = (1 - b)(T_s + T_n) pi / (2 T_s)`` balances gravity's
  impulse over the cycle, so the vertical motion is periodic; in flight the CoM is ballistic
  (``z'' = -g`` exactly, closed form).
* **Horizontal**: the ground force points from the ZMP ``p`` (the sole centre in single support)
  to the CoM, ``f_xy = f_z (c_xy - p) / c_z``: the moment about the CoM is zero, so the designed
  angular momentum about the CoM is identically zero (seed 001: "angular momentum kept near
  zero"). ``c_xy'' = (f_z / (m c_z)) (c_xy - p)`` is linear in ``c_xy`` for the prescribed
  ``f_z, c_z``, so the periodic gait, the start from standing and the stop are found by linear
  algebra (superposition of a few RK4 integrations), not by iterative shooting.
* **Start and stop**: stand -> double support (ZMP moves toward the first support foot, CoM
  height constant) -> a first single support whose force goes from ``m g`` to the periodic
  lift-off value (the double support's ZMP: the least-squares-closest to the feet's midpoint
  that meets the end state, six bases) -> the periodic gait -> a last single support that is
  the first one mirrored
  and time-reversed -> double support to rest (the start's mirror image) -> stand. Time reversal
  with ``x -> -x`` maps solutions of the model onto solutions, so the stop is exact.
* **Feet**: the support foot stays on its foothold (flat); a swing foot moves from lift-off to
  touchdown with a quintic horizontally and a ``64 h s^3 (1-s)^3`` bump vertically (zero
  velocity and acceleration at both ends).
* **Outputs** for the stabiliser: phase (``RunPhase``: RIGHT, LEFT, DOUBLE, FLIGHT), designed
  forces ``f_d`` and moments ``tau_d`` per foot (about the sole centre), body posture (upright)
  and angular velocity (zero), joint angles by IK.

Feet arrays are ordered **right, left** (seed 001's i = 1, 2, as in :mod:`bipedlab.control`);
joint angles ``q`` are ordered left leg then right leg (as in :mod:`bipedlab.kinematics`).
Never imports MuJoCo.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bipedlab._errors import ParameterError, StateError
from bipedlab._params import check_int, check_range
from bipedlab.control.distribution import RunPhase
from bipedlab.kinematics import LEG_ORDER, LegGeometry, leg_ik, rpy_to_matrix, side_sign

__all__ = [
    "FEET",
    "PHASE_CODES",
    "MassModel",
    "RunningPattern",
    "RunningPatternParams",
    "RegeneratedCom",
    "regenerate_com",
    "running_pattern",
    "whole_body_momentum",
]

#: Order of the feet in the (N, 2, ...) arrays of :class:`RunningPattern` (seed 001 i = 1, 2).
FEET: tuple[str, str] = ("right", "left")
#: Integer code of each phase in :attr:`RunningPattern.phase`.
PHASE_CODES: tuple[RunPhase, ...] = (
    RunPhase.RIGHT,
    RunPhase.LEFT,
    RunPhase.DOUBLE,
    RunPhase.FLIGHT,
)
_R, _L, _D, _F = 0, 1, 2, 3

#: RK4 sub-steps per output sample for the horizontal dynamics.
_SUB = 8
#: Fraction of the first single support during which it carries the weight before pushing off.
_PUSH = 0.5
#: Basis functions of the start double support's ZMP correction (min-norm solution).
_START_BASES = 6


@dataclass(frozen=True)
class RunningPatternParams:
    """Parameters of :func:`running_pattern`.

    Attributes:
        t_support: single-support duration T_s [s], in (0, 2].
        t_flight: flight duration T_f [s], in [0, 1]; exactly one of ``t_flight``,
            ``t_double`` is > 0.
        t_double: double-support duration between single supports (stepping) T_d [s], [0, 1].
        speed: designed average speed over the periodic gait [m/s], in [0, 2].
        n_steps: number of single-support phases, >= 3 (the first and last are the start and
            stop supports; the ``n_steps - 1`` phases between are flights or double supports).
        step_width: lateral distance between the footholds [m], in (0, 1).
        com_height: CoM height at touchdown and lift-off of the periodic gait [m], > 0.
        mass: total mass of the pattern's model [kg], > 0.
        lift_height: swing-foot apex above the ground [m], in (0, 0.3].
        double_force_ratio: b = f_z / (m g) during the double supports of stepping [-], in
            (0, 1); ignored when running.
        t_start_double: double support from standing to the first single support [s], > 0.
        start_stagger: the first support foot (left) stands this far ahead of the right foot
            at the start; the last support foot is as far behind the other foot at the end
            [m], in [0, 0.5]. With the feet side by side the CoM would have to move back
            first to enter the first support behind its foot with the running speed.
        t_stand: standing still before and after the motion [s], >= 0.
        dt: sampling period [s], > 0; every duration must be a multiple of it.
        g: gravitational acceleration [m/s^2], > 0.
    """

    t_support: float = 0.3
    t_flight: float = 0.06
    t_double: float = 0.0
    speed: float = 0.25
    n_steps: int = 24
    step_width: float = 0.12
    com_height: float = 0.60
    mass: float = 31.0
    lift_height: float = 0.03
    double_force_ratio: float = 0.4
    t_start_double: float = 0.6
    start_stagger: float = 0.20
    t_stand: float = 0.5
    dt: float = 0.005
    g: float = 9.81

    def __post_init__(self) -> None:
        check_range("t_support", self.t_support, 0.0, 2.0, lo_open=True, unit="s")
        check_range("t_flight", self.t_flight, 0.0, 1.0, unit="s")
        check_range("t_double", self.t_double, 0.0, 1.0, unit="s")
        if (self.t_flight > 0) == (self.t_double > 0):
            raise ParameterError(
                "t_flight, t_double", "exactly one of them > 0", (self.t_flight, self.t_double)
            )
        check_range("speed", self.speed, 0.0, 2.0, unit="m/s")
        check_int("n_steps", self.n_steps, 3, 10000)
        check_range("step_width", self.step_width, 0.0, 1.0, lo_open=True, hi_open=True, unit="m")
        check_range("com_height", self.com_height, 0.0, 5.0, lo_open=True, unit="m")
        check_range("mass", self.mass, 0.0, lo_open=True, unit="kg")
        check_range("lift_height", self.lift_height, 0.0, 0.3, lo_open=True, unit="m")
        check_range(
            "double_force_ratio", self.double_force_ratio, 0.0, 1.0, lo_open=True, hi_open=True
        )
        check_range("t_start_double", self.t_start_double, 0.0, 5.0, lo_open=True, unit="s")
        check_range("t_stand", self.t_stand, 0.0, 10.0, unit="s")
        check_range("start_stagger", self.start_stagger, 0.0, 0.5, unit="m")
        dt = check_range("dt", self.dt, 0.0, 0.1, lo_open=True, unit="s")
        check_range("g", self.g, 0.0, lo_open=True, unit="m/s^2")
        for name in ("t_support", "t_flight", "t_double", "t_start_double", "t_stand"):
            v = getattr(self, name)
            if abs(v / dt - round(v / dt)) > 1e-6:
                raise ParameterError(name, f"a multiple of dt = {dt:g} s", v)

    @classmethod
    def from_seed001(cls, **kw: Any) -> RunningPatternParams:
        """Seed 001 Sec. VI: 0.3 s support, 0.06 s flight, 0.25 m/s; HRP-2LR 31.0 kg (Table I).

        Not in the seed (bipedlab's choices, ``docs/running.md``): 24 supports (23 flights),
        0.12 m step width (the hip spacing of Table I), 3 cm swing lift, 0.6 s start double
        support with the first support foot 0.2 m ahead (the designed ZMP then stays inside
        the support polygon), 5 ms sampling.
        """
        return cls(**kw)

    @classmethod
    def stepping_seed001(cls, **kw: Any) -> RunningPatternParams:
        """Stepping in place with the same machinery (seed 001 Fig. 13): speed 0, the 0.06 s
        flight replaced by a 0.06 s double support carrying b = 0.4 of the weight, which puts
        the peak vertical force at 1.53 m g (465 N for 31 kg; the seed reports "about 500 N")."""
        base = dict(
            t_flight=0.0,
            t_double=0.06,
            speed=0.0,
            double_force_ratio=0.4,
            start_stagger=0.0,
            t_start_double=0.8,
        )
        base.update(kw)
        return cls(**base)

    @property
    def running(self) -> bool:
        """Whether the phases between supports are flights."""
        return self.t_flight > 0

    @property
    def t_between(self) -> float:
        """Duration of the phase between two single supports [s]."""
        return self.t_flight if self.running else self.t_double

    @property
    def base_ratio(self) -> float:
        """b: vertical force between supports over the weight [-] (0 when running)."""
        return 0.0 if self.running else self.double_force_ratio

    @property
    def bump_ratio(self) -> float:
        """A: amplitude of the sine force of the support phase over the weight [-]."""
        ts, tn, b = self.t_support, self.t_between, self.base_ratio
        return (1.0 - b) * (ts + tn) * math.pi / (2.0 * ts)

    @property
    def cycle(self) -> float:
        """One step: support + the phase after it [s]."""
        return self.t_support + self.t_between


@dataclass
class RunningPattern:
    """A sampled running pattern (see the module docstring for the model).

    Attributes:
        params: the :class:`RunningPatternParams`.
        t: sample times (N,) [s].
        com, com_vel, com_acc: CoM position, velocity, acceleration (N, 3) [m, m/s, m/s^2].
        zmp: designed ZMP (N, 2) [m] (NaN in flight).
        phase: phase codes (N,) int8 indexing :data:`PHASE_CODES`.
        contact: designed contact of each foot (N, 2), order :data:`FEET`.
        foot_pos, foot_vel: sole positions and velocities (N, 2, 3) [m, m/s], order
            :data:`FEET`; feet stay flat and face forward.
        f_d: designed ground force on each foot (N, 2, 3) [N], world axes.
        tau_d: designed ground moment on each foot about its sole centre (N, 2, 3) [N m].
        body_rpy: designed body roll, pitch, yaw (N, 3) [rad] (upright: zeros).
        body_omega: designed body angular velocity (N, 3) [rad/s] (zeros).
        body_pos: body-origin position (N, 3) [m] (set by :meth:`solve_ik`; until then CoM minus
            ``body_offset``).
        q: joint angles (N, 12) [rad], left leg then right (set by :meth:`solve_ik`), or None.
        touchdowns: list of (time [s], foot index in :data:`FEET`, after_flight) of the planned
            touchdowns.
        extras: periodic-gait numbers (step length, mid-support speed, ...).
    """

    params: RunningPatternParams
    t: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    com_acc: np.ndarray
    zmp: np.ndarray
    phase: np.ndarray
    contact: np.ndarray
    foot_pos: np.ndarray
    foot_vel: np.ndarray
    f_d: np.ndarray
    tau_d: np.ndarray
    body_rpy: np.ndarray
    body_omega: np.ndarray
    body_pos: np.ndarray
    q: np.ndarray | None = None
    touchdowns: list[tuple[float, int, bool]] = field(default_factory=list)
    extras: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t)

    @property
    def dt(self) -> float:
        """Sampling period [s]."""
        return self.params.dt

    def run_phase(self, i: int) -> RunPhase:
        """The :class:`~bipedlab.control.distribution.RunPhase` of sample ``i``."""
        return PHASE_CODES[int(self.phase[i])]

    def phase_changes(self) -> np.ndarray:
        """Times [s] at which the phase changes (the pattern's phase lines of seed 001 Fig. 12)."""
        k = np.flatnonzero(np.diff(self.phase.astype(int)) != 0) + 1
        return self.t[k]

    def total_force(self) -> np.ndarray:
        """Designed total ground force (N, 3) [N]."""
        return self.f_d.sum(axis=1)

    def solve_ik(
        self,
        geom: LegGeometry,
        *,
        com_in_body: Callable[[np.ndarray], np.ndarray] | None = None,
        body_offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
        iterations: int = 3,
        mass_model: MassModel | None = None,
        momentum_iterations: int = 0,
    ) -> np.ndarray:
        """Body positions and joint angles by inverse kinematics; sets :attr:`body_pos`, :attr:`q`.

        With ``mass_model`` the pattern is made consistent with the multibody robot (a
        resolved-momentum-like step, ``docs/running.md``): (1) the body origin is moved by
        fixed-point iteration so that the model's whole-body CoM follows :attr:`com` (linear
        momentum P = m c'); (2) ``momentum_iterations`` times, the body roll and pitch are
        given the angular velocity that cancels the centroidal angular momentum of the legs,
        ``I_c dw = -L`` (roll/pitch rows of the locked inertia), integrated and stripped of its
        moving average over one gait cycle (so the body does not drift: what remains of L is
        its cycle mean, nearly constant), then (1) again. :attr:`body_rpy` and
        :attr:`body_omega` (body frame) are set, and the residual moment about the CoM,
        ``dL/dt``, is added to :attr:`tau_d` (shared like the force), so that the designed
        moments are those the multibody motion needs. :attr:`extras` gets ``L`` (N, 3).

        Args:
            geom: leg dimensions.
            com_in_body: whole-body CoM in the body frame from joint angles, (N, 12) -> (N, 3)
                [m] (the mass model the pattern believes in); with it, the body origin is moved
                by fixed-point iteration so that this model's CoM follows :attr:`com`. Ignored
                when ``mass_model`` is given (the CoM then comes from it).
            body_offset: CoM in the body frame [m] used without ``com_in_body`` (and as the
                first guess with it).
            iterations: fixed-point iterations of the CoM, in [1, 20].
            mass_model: the robot's :class:`MassModel` (as the pattern believes it).
            momentum_iterations: angular-momentum corrections with ``mass_model``, in [0, 20].

        Returns:
            The joint angles (N, 12) [rad].

        Raises:
            ReachabilityError: If a pose is out of reach of the legs.
        """
        check_int("iterations", iterations, 1, 20)
        check_int("momentum_iterations", momentum_iterations, 0, 20)
        off = np.asarray(body_offset, float)
        body = self.com - off
        rpy = np.zeros((len(self.t), 3))
        q = self._ik(geom, body, rpy)
        if mass_model is not None:
            dt = self.dt
            n_avg = max(int(round(self.params.cycle / dt)), 1)
            gain = np.ones(2)
            pred = ang_prev = np.zeros((len(self.t), 2))  # set by the previous iteration
            for it in range(momentum_iterations + 1):
                for _ in range(iterations):
                    c, _, _, _ = whole_body_momentum(mass_model, geom, body, rpy, q, dt)
                    body = body + (self.com - c)
                    q = self._ik(geom, body, rpy)
                if it == momentum_iterations:
                    break
                _, _, ang, i_c = whole_body_momentum(mass_model, geom, body, rpy, q, dt)
                if it > 0:  # secant: L changed by gain x the locked-inertia prediction
                    num = np.einsum("ni,ni->i", ang[:, :2] - ang_prev, pred)
                    gain = np.clip(
                        num / np.maximum(np.einsum("ni,ni->i", pred, pred), 1e-12), 0.1, 1.0
                    )
                dw = -np.linalg.solve(i_c[:, :2, :2], ang[:, :2, None])[..., 0] / gain
                d_ang = np.cumsum(dw, axis=0) * dt
                d_ang -= _moving_average(d_ang, n_avg)
                rate = np.gradient(d_ang, dt, axis=0)
                pred = np.einsum("nij,nj->ni", i_c[:, :2, :2], rate)
                ang_prev = ang[:, :2].copy()
                rpy[:, :2] += d_ang
                q = self._ik(geom, body, rpy)
            _, _, ang, _ = whole_body_momentum(mass_model, geom, body, rpy, q, dt)
            self.extras["L"] = ang
            self.body_rpy = rpy
            self.body_omega = _body_rates(rpy, dt)
            moment = np.gradient(ang, dt, axis=0)
            fz = self.f_d[:, :, 2]
            tot = fz.sum(axis=1)
            share = np.where(tot[:, None] > 0, fz / np.where(tot > 0, tot, 1.0)[:, None], 0.0)
            self.tau_d = self.tau_d.copy()
            self.tau_d[:, :, :2] += share[:, :, None] * moment[:, None, :2]
        elif com_in_body is not None:
            for _ in range(iterations):
                c = np.asarray(com_in_body(q), float)
                body = body + (self.com - (body + c))
                q = self._ik(geom, body, rpy)
        self.body_pos, self.q = body, q
        return q

    def _ik(self, geom: LegGeometry, body: np.ndarray, rpy: np.ndarray) -> np.ndarray:
        q = np.empty((len(self.t), 12))
        eye = np.eye(3)
        for i in range(len(self.t)):
            rb = eye if not rpy[i].any() else rpy_to_matrix(*rpy[i])
            for j, side in enumerate(LEG_ORDER):
                k = FEET.index(side)
                q[i, 6 * j : 6 * j + 6] = leg_ik(
                    geom, rb.T @ (self.foot_pos[i, k] - body[i]), rb.T, side
                )
        return q


def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average over n samples along axis 0, ends padded with the end values."""
    lo, hi = n // 2, n - 1 - n // 2
    xp = np.concatenate([np.repeat(x[:1], lo, 0), x, np.repeat(x[-1:], hi, 0)])
    cs = np.cumsum(np.concatenate([np.zeros((1,) + x.shape[1:]), xp]), axis=0)
    return (cs[n:] - cs[:-n]) / n


def _body_rates(rpy: np.ndarray, dt: float) -> np.ndarray:
    """Body-frame angular velocity (N, 3) [rad/s] of R = Rz Ry Rx(rpy) by central differences."""
    r = np.array([rpy_to_matrix(*a) for a in rpy])
    w_hat = np.transpose(r, (0, 2, 1)) @ np.gradient(r, dt, axis=0)
    return (
        np.stack(
            [
                w_hat[:, 2, 1] - w_hat[:, 1, 2],
                w_hat[:, 0, 2] - w_hat[:, 2, 0],
                w_hat[:, 1, 0] - w_hat[:, 0, 1],
            ],
            -1,
        )
        / 2
    )


# ---------------------------------------------------------------------------- whole-body model
@dataclass(frozen=True)
class MassModel:
    """Rigid-body mass model of a 12-DOF biped for the pattern (pure numpy, no simulator).

    Every part is a rigid body with a diagonal inertia about its own centre in its frame.
    Body parts are fixed in the body frame; leg parts are fixed in one of the leg's six joint
    frames (0 hip yaw ... 5 ankle roll, the chain of :mod:`bipedlab.kinematics`: frames 0-2 at
    the hip, 3 at the knee, 4-5 at the ankle), given for the **left** leg (the right leg's are
    mirrored in y).

    Attributes:
        body: tuples ``(mass [kg], centre (3,) [m] in the body frame, inertia diag (3,)
            [kg m^2])``.
        leg: tuples ``(frame index in [0, 5], mass [kg], centre (3,) [m] in that frame,
            inertia diag (3,) [kg m^2])``.
    """

    body: tuple[tuple[float, tuple[float, float, float], tuple[float, float, float]], ...]
    leg: tuple[tuple[int, float, tuple[float, float, float], tuple[float, float, float]], ...]

    def __post_init__(self) -> None:
        for m, _, inertia in self.body:
            check_range("body mass", m, 0.0, lo_open=True, unit="kg")
            for v in inertia:
                check_range("body inertia", v, 0.0, unit="kg m^2")
        for f, m, _, inertia in self.leg:
            check_int("leg frame", f, 0, 5)
            check_range("leg mass", m, 0.0, lo_open=True, unit="kg")
            for v in inertia:
                check_range("leg inertia", v, 0.0, unit="kg m^2")

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return sum(b[0] for b in self.body) + 2 * sum(lk[1] for lk in self.leg)


def _rot(axis: int, a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    r = np.zeros(a.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r[..., axis, axis] = 1.0
    r[..., i, i], r[..., i, j], r[..., j, i], r[..., j, j] = c, -s, s, c
    return r


def _parts(
    model: MassModel, geom: LegGeometry, body_pos: np.ndarray, body_rot: np.ndarray, q: np.ndarray
) -> list[tuple[float, np.ndarray, np.ndarray, np.ndarray]]:
    """(mass, world centre (N,3), world rotation (N,3,3), inertia diag) of every part."""
    n = len(q)
    out = []
    for m, c, inertia in model.body:
        out.append(
            (m, body_pos + body_rot @ np.asarray(c, float), body_rot, np.asarray(inertia, float))
        )
    for j, side in enumerate(LEG_ORDER):
        sg = side_sign(side)
        qq = q[:, 6 * j : 6 * j + 6]
        r = [_rot(2, qq[:, 0])]
        r.append(r[0] @ _rot(0, qq[:, 1]))
        r.append(r[1] @ _rot(1, qq[:, 2]))
        r.append(r[2] @ _rot(1, qq[:, 3]))
        r.append(r[3] @ _rot(1, qq[:, 4]))
        r.append(r[4] @ _rot(0, qq[:, 5]))
        hip = np.broadcast_to(np.array([0.0, sg * geom.hip_offset_y, geom.hip_offset_z]), (n, 3))
        knee = hip + r[2] @ np.array([0.0, 0.0, -geom.thigh])
        ankle = knee + r[3] @ np.array([0.0, 0.0, -geom.shank])
        origin = (hip, hip, hip, knee, ankle, ankle)
        for f, m, c, inertia in model.leg:
            cc = np.array([c[0], sg * c[1], c[2]], float)
            rw = body_rot @ r[f]
            x = body_pos + np.einsum("nij,nj->ni", body_rot, origin[f] + r[f] @ cc)
            out.append((m, x, rw, np.asarray(inertia, float)))
    return out


def whole_body_momentum(
    model: MassModel,
    geom: LegGeometry,
    body_pos: np.ndarray,
    body_rpy: np.ndarray,
    q: np.ndarray,
    dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Whole-body CoM, linear momentum, centroidal angular momentum and locked inertia.

    Velocities by central differences of the sampled motion (second order in ``dt``).

    Args:
        model: the :class:`MassModel`.
        geom: leg dimensions.
        body_pos: body-origin positions (N, 3) [m].
        body_rpy: body roll, pitch, yaw (N, 3) [rad].
        q: joint angles (N, 12) [rad], left leg then right.
        dt: sampling period [s], > 0.

    Returns:
        ``com`` (N, 3) [m], ``P`` (N, 3) [kg m/s], ``L`` about the CoM (N, 3) [kg m^2/s] and
        the composite (locked) inertia about the CoM ``I_c`` (N, 3, 3) [kg m^2], world axes.
    """
    check_range("dt", dt, 0.0, lo_open=True, unit="s")
    q = np.asarray(q, float)
    rb = np.array([rpy_to_matrix(*r) for r in np.asarray(body_rpy, float)])
    parts = _parts(model, geom, np.asarray(body_pos, float), rb, q)
    m_tot = sum(p[0] for p in parts)
    com = sum(m * x for m, x, _, _ in parts) / m_tot
    vcom = np.gradient(com, dt, axis=0)
    ang = np.zeros_like(com)
    i_c = np.zeros((len(q), 3, 3))
    eye = np.eye(3)
    for m, x, r, inertia in parts:
        v = np.gradient(x, dt, axis=0)
        w_hat = np.gradient(r, dt, axis=0) @ np.transpose(r, (0, 2, 1))
        w = (
            np.stack(
                [
                    w_hat[:, 2, 1] - w_hat[:, 1, 2],
                    w_hat[:, 0, 2] - w_hat[:, 2, 0],
                    w_hat[:, 1, 0] - w_hat[:, 0, 1],
                ],
                -1,
            )
            / 2
        )
        i_w = np.einsum("nij,j,nkj->nik", r, inertia, r)
        d = x - com
        ang += m * np.cross(d, v - vcom) + np.einsum("nij,nj->ni", i_w, w)
        i_c += i_w + m * (
            np.einsum("ni,ni->n", d, d)[:, None, None] * eye - np.einsum("ni,nj->nij", d, d)
        )
    return com, m_tot * vcom, ang, i_c


# ---------------------------------------------------------------------------- model pieces
def _smooth(u: np.ndarray | float) -> tuple[Any, Any, Any]:
    """Quintic 0 -> 1 on [0, 1] with zero end velocity/acceleration: value, d/du, d2/du2."""
    u = np.asarray(u, float)
    return (
        u**3 * (10 - 15 * u + 6 * u * u),
        30 * u * u * (1 - u) ** 2,
        60 * u * (1 - u) * (1 - 2 * u),
    )


def _bump(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """64 u^3 (1-u)^3 (peak 1 at u = 1/2) and d/du."""
    return 64 * u**3 * (1 - u) ** 3, 192 * u * u * (1 - u) ** 2 * (1 - 2 * u)


def _rk4(
    w2: Callable[[float], float],
    p: Callable[[float], np.ndarray],
    t0: float,
    n: int,
    h: float,
    x0: np.ndarray,
    v0: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate x'' = w2(t) (x - p(t)) for a batch of 2-D states; returns x, v, a at the
    n + 1 grid points t0 + k h, shape (n + 1, ..., 2)."""
    x, v = np.array(x0, float), np.array(v0, float)
    xs, vs, acs = [x.copy()], [v.copy()], [w2(t0) * (x - p(t0))]
    for k in range(n):
        t = t0 + k * h
        a1 = w2(t) * (x - p(t))
        x2, v2 = x + 0.5 * h * v, v + 0.5 * h * a1
        a2 = w2(t + 0.5 * h) * (x2 - p(t + 0.5 * h))
        x3, v3 = x + 0.5 * h * v2, v + 0.5 * h * a2
        a3 = w2(t + 0.5 * h) * (x3 - p(t + 0.5 * h))
        x4, v4 = x + h * v3, v + h * a3
        a4 = w2(t + h) * (x4 - p(t + h))
        x = x + h / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        xs.append(x.copy())
        vs.append(v.copy())
        acs.append(w2(t + h) * (x - p(t + h)))
    return np.array(xs), np.array(vs), np.array(acs)


@dataclass
class _Segment:
    """A piece of the CoM trajectory: samples of duration ``n`` dt in a frame attached to a foot.

    z, zd, zdd, fz: vertical motion and total vertical force; xy, v, a: horizontal, relative
    to ``origin``; p: ZMP relative to origin (NaN in flight).
    """

    z: np.ndarray
    zd: np.ndarray
    zdd: np.ndarray
    xy: np.ndarray
    v: np.ndarray
    a: np.ndarray
    p: np.ndarray


class _Builder:
    """Solves the model pieces for a :class:`RunningPatternParams`."""

    def __init__(self, prm: RunningPatternParams) -> None:
        self.p = prm
        self.g = prm.g
        self.m = prm.mass
        self.h = prm.dt / _SUB
        self.ns = int(round(prm.t_support / prm.dt))
        self.nn = int(round(prm.t_between / prm.dt))
        self.nd0 = int(round(prm.t_start_double / prm.dt))
        self.b = prm.base_ratio
        self.A = prm.bump_ratio
        self.vz_lo = self.g * (1.0 - self.b) * prm.t_between / 2.0
        self.z0 = prm.com_height

    # ---- vertical profiles (closed form)
    def support_vertical(self, tau: np.ndarray) -> tuple[np.ndarray, ...]:
        """Periodic support: f = m g (b + A sin(pi tau/T_s)), starting at the touchdown state."""
        g, A, b, ts = self.g, self.A, self.b, self.p.t_support
        w = math.pi / ts
        zdd = g * (b + A * np.sin(w * tau)) - g
        zd = -self.vz_lo + g * (b - 1) * tau + g * A * (1 - np.cos(w * tau)) / w
        z = (
            self.z0
            - self.vz_lo * tau
            + 0.5 * g * (b - 1) * tau**2
            + g * A * (tau / w - np.sin(w * tau) / w**2)
        )
        return z, zd, zdd, self.m * (zdd + g)

    def between_vertical(self, tau: np.ndarray) -> tuple[np.ndarray, ...]:
        """Flight (ballistic) or double support (f = m g b) after lift-off."""
        g, b = self.g, self.b
        zdd = np.full_like(tau, g * (b - 1))
        zd = self.vz_lo + zdd * tau
        z = self.z0 + self.vz_lo * tau + 0.5 * zdd * tau**2
        return z, zd, zdd, self.m * (zdd + g)

    def first_support_force_ratio(self, tau: np.ndarray) -> np.ndarray:
        """First support: the weight is carried until ``_PUSH T_s``, then
        f/(m g) = (1 - s) + b s + A0 sin(pi v) with v the normalised push time, s = smooth(v)."""
        ts = self.p.t_support
        v = np.clip((np.asarray(tau, float) / ts - _PUSH) / (1 - _PUSH), 0, 1)
        s = _smooth(v)[0]
        return (1 - s) + self.b * s + self.A0 * np.sin(math.pi * v)

    @property
    def A0(self) -> float:
        """A0 so that the first support ends with the lift-off vertical speed from rest:
        g (2 A0 T_p / pi - (1 - b) T_p / 2) = vz_lo with the push time T_p = (1 - _PUSH) T_s."""
        tp = self.p.t_support * (1 - _PUSH)
        return (self.vz_lo / self.g + tp * (1 - self.b) / 2) * math.pi / (2 * tp)

    def first_support_vertical(self) -> tuple[np.ndarray, ...]:
        """Vertical motion of the first support on the output grid, ending at (z0, vz_lo),
        by Simpson-exact double integration on the fine grid."""
        n = self.ns * _SUB
        tau = np.arange(n + 1) * self.h
        zdd = self.g * (self.first_support_force_ratio(tau) - 1.0)
        # cumulative trapezoid on a fine grid (O(h^2), h = dt/8): adequate, the ends are exact
        zd = np.concatenate([[0.0], np.cumsum(0.5 * (zdd[1:] + zdd[:-1]) * self.h)])
        z = np.concatenate([[0.0], np.cumsum(0.5 * (zd[1:] + zd[:-1]) * self.h)])
        z = z - z[-1] + self.z0  # ends at the lift-off height
        sl = slice(0, n + 1, _SUB)
        return z[sl], zd[sl], zdd[sl], self.m * (zdd[sl] + self.g), z[0]

    # ---- horizontal pieces
    def _w2_support(self, t: float) -> float:
        z, _, zdd, _ = self.support_vertical(np.array(t))
        return float((zdd + self.g) / z)

    def _w2_between(self, t: float) -> float:
        z, _, zdd, _ = self.between_vertical(np.array(t))
        return float((zdd + self.g) / z)

    def periodic(self) -> dict[str, Any]:
        """Periodic gait in the frame of the right support foot: touchdown state (x, y, vx, vy)
        and step length L, lateral mirror symmetry for y."""
        prm, h = self.p, self.h
        ts, tn = prm.t_support, prm.t_between
        ns, nn = self.ns * _SUB, self.nn * _SUB
        w = prm.step_width
        running = prm.running

        def cycle(x0: np.ndarray, v0: np.ndarray, jump: np.ndarray) -> tuple[np.ndarray, ...]:
            zero = np.zeros(2)
            xs, vs, a_s = _rk4(self._w2_support, lambda t: zero, 0.0, ns, h, x0, v0)
            if running:
                tb = np.arange(nn + 1) * h
                xb = xs[-1] + np.outer(tb, vs[-1])
                vb = np.tile(vs[-1], (nn + 1, 1))
                ab = np.zeros_like(xb)
            else:

                def pz(t: float) -> np.ndarray:
                    return jump * _smooth(min(max(t / tn, 0.0), 1.0))[0]

                xb, vb, ab = _rk4(self._w2_between, pz, 0.0, nn, h, xs[-1], vs[-1])
            return xs, vs, a_s, xb, vb, ab

        # affine map (state at touchdown) -> (state at the next touchdown, before re-framing)
        base = cycle(np.zeros(2), np.zeros(2), np.zeros(2))
        e = np.eye(2)
        cols = []
        for k in range(2):  # position, velocity unit states (x and y share the map)
            r = (
                cycle(e[k] * 1.0, np.zeros(2), np.zeros(2))
                if k == 0
                else cycle(np.zeros(2), np.ones(2), np.zeros(2))
            )
            cols.append(r)
        rj = cycle(np.zeros(2), np.zeros(2), np.ones(2))
        # x: per axis scalars (both axes integrate the same scalar ODE)
        phi = np.array(
            [[cols[0][3][-1, 0], cols[1][3][-1, 0]], [cols[0][4][-1, 0], cols[1][4][-1, 0]]]
        )
        gj = np.array([rj[3][-1, 0], rj[4][-1, 0]])  # response to a unit ZMP jump
        del base
        L = prm.speed * (ts + tn)
        # x periodic: phi s + gj L - (L, 0) = s
        sx = np.linalg.solve(phi - np.eye(2), np.array([L, 0.0]) - gj * L)
        # y (right foot at y = 0, next foot at +w): phi s + gj w - (w, 0) = -s
        sy = np.linalg.solve(phi + np.eye(2), np.array([w, 0.0]) - gj * w)
        jump = np.array([L, w])
        xs, vs, a_s, xb, vb, ab = cycle(np.array([sx[0], sy[0]]), np.array([sx[1], sy[1]]), jump)
        return dict(
            L=L,
            x0=np.array([sx[0], sy[0]]),
            v0=np.array([sx[1], sy[1]]),
            support=(xs[::_SUB], vs[::_SUB], a_s[::_SUB]),
            between=(xb[::_SUB], vb[::_SUB], ab[::_SUB]),
            jump=jump,
            end=(xb[-1], vb[-1]),
        )

    def start(self, per: dict[str, Any]) -> dict[str, Any]:
        """Start double support + first support (left foot at the origin of this frame; the
        right foot at (0, -w)); ends at the periodic lift-off state mirrored for a left foot."""
        prm, h = self.p, self.h
        w = prm.step_width
        z1, zd1, zdd1, fz1, z_stand = self.first_support_vertical()
        self.z_stand = z_stand
        tau_f = np.arange(self.ns * _SUB + 1) * h
        ratio_f = self.first_support_force_ratio(tau_f)
        zz = np.interp(tau_f, np.arange(self.ns + 1) * prm.dt, z1)

        def w2_first(t: float) -> float:
            k = min(int(round(t / h)), len(tau_f) - 1)
            if abs(t - k * h) < 1e-12:
                return float(self.g * ratio_f[k] / zz[k])
            r = float(self.first_support_force_ratio(np.array(t)))
            return self.g * r / float(np.interp(t, tau_f, zz))

        # lift-off state of the periodic right support, mirrored to a left foot (y -> -y)
        xs, vs, _ = per["support"]
        mir = np.array([1.0, -1.0])
        x_end, v_end = xs[-1] * mir, vs[-1] * mir
        ns = self.ns * _SUB
        zero = np.zeros(2)
        # state transition of the first support (homogeneous, ZMP at the foot)
        r1 = _rk4(w2_first, lambda t: zero, 0.0, ns, h, np.ones(2), zero)
        r2 = _rk4(w2_first, lambda t: zero, 0.0, ns, h, zero, np.ones(2))
        phi = np.array([[r1[0][-1, 0], r2[0][-1, 0]], [r1[1][-1, 0], r2[1][-1, 0]]])
        st = np.linalg.solve(phi, np.vstack([x_end, v_end]))  # rows: x, v; columns: axes
        x_s, v_s = st[0], st[1]
        # start double support: ZMP p(u) = p_s (1 - smooth(u)) + c1 b1 + c2 b2 (left-foot
        # frame), CoM from rest at p_s = (0, -w/2), constant height z_stand
        nd = self.nd0 * _SUB
        td = prm.t_start_double
        p_s = np.array([-prm.start_stagger / 2, -w / 2])
        w2d = self.g / z_stand

        def basis(k: int) -> Callable[[float], np.ndarray]:
            def f(t: float) -> np.ndarray:
                u = min(max(t / td, 0.0), 1.0)
                if k == 0:
                    return p_s * (1 - _smooth(u)[0])
                return np.full(2, u * u * (1 - u) ** 2 * u ** (k - 1))

            return f

        # The ZMP correction c . b(u) that launches the CoM into (x_s, v_s) is chosen to keep the
        # designed ZMP closest (least integral square) to the midpoint p_s between the feet,
        # subject to the two end conditions per axis (a KKT solve). With only two bases the
        # unique solution swings the designed ZMP out to the sole's edge (seen: 2 mm from the
        # outer edge of the right sole when stepping in place, docs/running.md).
        nb = _START_BASES
        r0 = _rk4(lambda t: w2d, basis(0), 0.0, nd, h, p_s, zero)
        rb = [_rk4(lambda t: w2d, basis(k), 0.0, nd, h, zero, zero) for k in range(1, nb + 1)]
        ug = np.linspace(0.0, 1.0, 401)
        bg = np.array([[basis(k)(u * td)[0] for u in ug] for k in range(1, nb + 1)])
        nom = np.array([basis(0)(u * td) for u in ug]) - p_s  # (401, 2)
        gram = (bg[:, None, :] * bg[None, :, :]).mean(axis=2)
        c = np.empty((2, nb))
        for ax in range(2):
            M = np.array([[r[0][-1, ax] for r in rb], [r[1][-1, ax] for r in rb]])
            rhs = np.array([x_s[ax] - r0[0][-1, ax], v_s[ax] - r0[1][-1, ax]])
            kkt = np.block([[gram, M.T], [M, np.zeros((2, 2))]])
            g = (bg * nom[:, ax]).mean(axis=1)
            c[ax] = np.linalg.solve(kkt, np.r_[-g, rhs])[:nb]

        def p_ds(t: float) -> np.ndarray:
            return basis(0)(t) + sum(c[:, k - 1] * basis(k)(t)[0] for k in range(1, nb + 1))

        xd, vd, ad = _rk4(lambda t: w2d, p_ds, 0.0, nd, h, p_s, zero)
        xf, vf, af = _rk4(w2_first, lambda t: zero, 0.0, ns, h, x_s, v_s)
        td_grid = np.arange(self.nd0 + 1) * prm.dt
        pd = np.array([p_ds(t) for t in td_grid])
        return dict(
            ds=_Segment(
                np.full(self.nd0 + 1, z_stand),
                np.zeros(self.nd0 + 1),
                np.zeros(self.nd0 + 1),
                xd[::_SUB],
                vd[::_SUB],
                ad[::_SUB],
                pd,
            ),
            ss=_Segment(
                z1, zd1, zdd1, xf[::_SUB], vf[::_SUB], af[::_SUB], np.zeros((self.ns + 1, 2))
            ),
            fz_ss=fz1,
            p_s=p_s,
            z_stand=z_stand,
        )


# ---------------------------------------------------------------------------- assembly
def running_pattern(params: RunningPatternParams | None = None) -> RunningPattern:
    """Generate a running (or stepping-in-place) pattern; see the module docstring.

    Args:
        params: :class:`RunningPatternParams` (default :meth:`RunningPatternParams.from_seed001`).

    Returns:
        The :class:`RunningPattern` (call :meth:`RunningPattern.solve_ik` for joint angles).
    """
    prm = params or RunningPatternParams.from_seed001()
    bld = _Builder(prm)
    per = bld.periodic()
    st = bld.start(per)
    dt, m, g = prm.dt, prm.mass, prm.g
    ns, nn, nd0 = bld.ns, bld.nn, bld.nd0
    nst = int(round(prm.t_stand / dt))
    w, L = prm.step_width, per["L"]
    n_sup = prm.n_steps
    # ---- timeline of segments (each a list of samples, last sample excluded except at the end)
    com, vel, acc, zmp, phase, fz_tot = [], [], [], [], [], []
    contact: list = []  # per sample: designed contact (2,)
    touchdowns: list[tuple[float, int, bool]] = []

    # footholds: support k (0..n_sup-1) on foot side(k): first support on the LEFT foot
    def side(k: int) -> int:
        return 1 if k % 2 == 0 else 0  # index in FEET (0 right, 1 left)

    foot_x = [0.0] + [k * L for k in range(1, n_sup)]
    foot_y = [(w / 2 if side(k) == 1 else -w / 2) for k in range(n_sup)]
    ds, ss = st["ds"], st["ss"]

    def add(seg_xy, seg_v, seg_a, z, zd, zdd, p, origin, ph, cont, n, sign_y=1.0, sign_x=1.0):
        s = np.array([sign_x, sign_y])
        for i in range(n):
            com.append(np.r_[origin + s * seg_xy[i], z[i]])
            vel.append(np.r_[s * seg_v[i], zd[i]])
            acc.append(np.r_[s * seg_a[i], zdd[i]])
            zmp.append(origin + s * p[i] if np.all(np.isfinite(p[i])) else np.full(2, np.nan))
            phase.append(ph)
            fz_tot.append(m * (zdd[i] + g))
            contact.append(cont)

    # stand + start double support (frame of the left foot at (0, +w/2))
    o_left = np.array([0.0, w / 2])
    p_s = st["p_s"]
    for _ in range(nst):
        com.append(np.r_[o_left + p_s, st["z_stand"]])
        vel.append(np.zeros(3))
        acc.append(np.zeros(3))
        zmp.append(o_left + p_s)
        phase.append(_D)
        fz_tot.append(m * g)
        contact.append((True, True))
    add(ds.xy, ds.v, ds.a, ds.z, ds.zd, ds.zdd, ds.p, o_left, _D, (True, True), nd0)
    add(ss.xy, ss.v, ss.a, ss.z, ss.zd, ss.zdd, ss.p, o_left, _L, (False, True), ns)
    # periodic supports 1 .. n_sup-2, each followed by a flight / double support
    xs, vs, a_s = per["support"]
    xb, vb, ab = per["between"]
    tau_s = np.arange(ns + 1) * dt
    tau_b = np.arange(nn + 1) * dt
    zs, zds, zdds, _ = bld.support_vertical(tau_s)
    zb, zdb, zddb, _ = bld.between_vertical(tau_b)
    nanp = np.full((nn + 1, 2), np.nan)

    def add_between(k: int) -> None:
        """Phase after support k (frame of foot k)."""
        o = np.array([foot_x[k], foot_y[k]])
        sy = -1.0 if side(k) == 1 else 1.0
        if prm.running:
            add(xb, vb, ab, zb, zdb, zddb, nanp, o, _F, (False, False), nn, sign_y=sy)
        else:
            jump = per["jump"]
            pp = np.array([jump * _smooth(u)[0] for u in tau_b / prm.t_between])
            add(xb, vb, ab, zb, zdb, zddb, pp, o, _D, (True, True), nn, sign_y=sy)

    def t_now() -> float:
        return len(com) * dt

    add_between(0)
    for k in range(1, n_sup - 1):
        touchdowns.append((t_now(), side(k), prm.running))
        o = np.array([foot_x[k], foot_y[k]])
        sy = -1.0 if side(k) == 1 else 1.0
        ph = _L if side(k) == 1 else _R
        cont = (side(k) == 0, side(k) == 1)
        add(xs, vs, a_s, zs, zds, zdds, np.zeros((ns + 1, 2)), o, ph, cont, ns, sign_y=sy)
        add_between(k)
    # last support: the first support mirrored in x (and in y when on the right foot) and
    # time-reversed
    k = n_sup - 1
    touchdowns.append((t_now(), side(k), prm.running))
    o = np.array([foot_x[k], foot_y[k]])
    sy = 1.0 if side(k) == 1 else -1.0
    ph = _L if side(k) == 1 else _R
    cont = (side(k) == 0, side(k) == 1)
    rev = slice(None, None, -1)
    add(
        ss.xy[rev],
        -ss.v[rev],
        ss.a[rev],
        ss.z[rev],
        -ss.zd[rev],
        ss.zdd[rev],
        ss.p[rev],
        o,
        ph,
        cont,
        ns,
        sign_y=sy,
        sign_x=-1.0,
    )
    # the other foot lands beside the last support foot; stop double support = start mirrored
    touchdowns.append((t_now(), 1 - side(k), False))
    add(
        ds.xy[rev],
        -ds.v[rev],
        ds.a[rev],
        ds.z[rev],
        -ds.zd[rev],
        ds.zdd[rev],
        ds.p[rev],
        o,
        _D,
        (True, True),
        nd0 + 1,
        sign_y=sy,
        sign_x=-1.0,
    )
    o_end = com[-1][:2]
    for _ in range(nst):
        com.append(np.r_[o_end, st["z_stand"]])
        vel.append(np.zeros(3))
        acc.append(np.zeros(3))
        zmp.append(o_end.copy())
        phase.append(_D)
        fz_tot.append(m * g)
        contact.append((True, True))
    com_a, vel_a, acc_a = np.array(com), np.array(vel), np.array(acc)
    zmp_a = np.array(zmp)
    ph_a = np.array(phase, dtype=np.int8)
    cont_a = np.array(contact, dtype=bool)
    n = len(com_a)
    t = np.arange(n) * dt
    # ---- feet: one foothold per contact run of each foot, a swing between consecutive runs
    stg = prm.start_stagger
    holds: list[list[np.ndarray]] = [[np.array([-stg, -w / 2])], [np.array([0.0, w / 2])]]
    for k in range(1, n_sup):
        holds[side(k)].append(np.array([foot_x[k], foot_y[k]]))
    holds[1 - side(n_sup - 1)].append(np.array([foot_x[n_sup - 1] + stg, -foot_y[n_sup - 1]]))
    foot_pos = np.zeros((n, 2, 3))
    foot_vel = np.zeros((n, 2, 3))
    for f in range(2):
        c = cont_a[:, f].astype(int)
        starts = np.flatnonzero(np.diff(np.r_[0, c]) == 1)
        ends = np.flatnonzero(np.diff(np.r_[c, 0]) == -1)
        if len(starts) != len(holds[f]):  # pragma: no cover - construction invariant
            raise StateError(
                f"pattern contact runs of foot {f}",
                f"{len(holds[f])} (one per foothold)",
                len(starts),
            )
        for j, (i0, i1) in enumerate(zip(starts, ends, strict=True)):
            foot_pos[i0 : i1 + 1, f, :2] = holds[f][j]
            if j + 1 < len(starts):
                i_next = starts[j + 1]
                t_lift, t_land = t[i1] + dt, t[i_next]
                T = t_land - t_lift
                sw = np.arange(i1 + 1, i_next)
                u = np.clip((t[sw] - t_lift) / T, 0.0, 1.0)
                s, ds_, _ = _smooth(u)
                bz, dbz = _bump(u)
                d = holds[f][j + 1] - holds[f][j]
                foot_pos[sw, f, :2] = holds[f][j] + np.outer(s, d)
                foot_vel[sw, f, :2] = np.outer(ds_ / T, d)
                foot_pos[sw, f, 2] = prm.lift_height * bz
                foot_vel[sw, f, 2] = prm.lift_height * dbz / T
            else:
                foot_pos[i1 + 1 :, f, :2] = holds[f][j]
    # ---- designed forces: total m (c'' + g) split over the contact feet
    f_tot = m * (acc_a + np.array([0.0, 0.0, g]))
    f_d = np.zeros((n, 2, 3))
    tau_d = np.zeros((n, 2, 3))
    for i in range(n):
        c = cont_a[i]
        if c.all():
            a, b = foot_pos[i, 0, :2], foot_pos[i, 1, :2]
            d = b - a
            lam = float(np.clip(np.dot(zmp_a[i] - a, d) / max(np.dot(d, d), 1e-12), 0, 1))
            share = np.array([1 - lam, lam])
            for k in range(2):
                f_d[i, k] = share[k] * f_tot[i]
            # residual moment about the ZMP, shared like the force
            pz = np.r_[zmp_a[i], 0.0]
            res = -sum(np.cross(np.r_[foot_pos[i, k, :2], 0.0] - pz, f_d[i, k]) for k in range(2))
            for k in range(2):
                tau_d[i, k] = share[k] * res
        elif c.any():
            k = int(np.flatnonzero(c)[0])
            f_d[i, k] = f_tot[i]
            pz = np.r_[zmp_a[i], 0.0]
            tau_d[i, k] = -np.cross(np.r_[foot_pos[i, k, :2], 0.0] - pz, f_tot[i])
    pat = RunningPattern(
        params=prm,
        t=t,
        com=com_a,
        com_vel=vel_a,
        com_acc=acc_a,
        zmp=zmp_a,
        phase=ph_a,
        contact=cont_a,
        foot_pos=foot_pos,
        foot_vel=foot_vel,
        f_d=f_d,
        tau_d=tau_d,
        body_rpy=np.zeros((n, 3)),
        body_omega=np.zeros((n, 3)),
        body_pos=com_a.copy(),
        touchdowns=touchdowns,
        extras=dict(
            step_length_m=L,
            z_stand_m=st["z_stand"],
            touchdown_state=per["x0"],
            touchdown_velocity=per["v0"],
            vz_liftoff_mps=bld.vz_lo,
            bump_ratio=bld.A,
            base_ratio=bld.b,
            first_bump_ratio=bld.A0,
            peak_force_N=float(f_tot[:, 2].max()),
        ),
    )
    return pat


@dataclass(frozen=True)
class RegeneratedCom:
    """A CoM trajectory re-planned from a measured state (:func:`regenerate_com`).

    Attributes:
        start: pattern sample of the measured state.
        lift_off: first flight (or between-supports) sample after ``start``; the correction is
            zero from there on.
        end: last sample covered (the sample before the next support), ``end >= lift_off``.
        com, com_vel, com_acc: re-planned CoM (end - start + 1, 3) [m, m/s, m/s^2].
        offset: ``com`` minus the pattern's CoM over the same samples (n, 3) [m].
        force: total ground force that the re-planned CoM needs, ``m (c'' + g e_z)`` (n, 3) [N].
    """

    start: int
    lift_off: int
    end: int
    com: np.ndarray
    com_vel: np.ndarray
    com_acc: np.ndarray
    offset: np.ndarray
    force: np.ndarray


def regenerate_com(pattern: RunningPattern, start: int, com0: Any, vel0: Any) -> RegeneratedCom:
    """Re-plan the rest of a support phase from a measured CoM state (not in seed 001).

    Seed 001 names "a pattern regenerated online from the measured state" as future work. Here
    the CoM of sample ``start`` (in a support phase) is set to the measured ``com0``, ``vel0``
    and blended to the pattern's periodic trajectory by the end of that support: the offset
    ``c - c^pattern`` is the quintic with the measured offset and offset rate and zero offset
    acceleration at ``start``, and zero offset, rate and acceleration at lift-off. From lift-off
    the CoM is the pattern's again, i.e. ballistic (``z'' = -g``, constant horizontal velocity)
    up to the next touchdown, and the next cycle is nominal. The offset's acceleration changes
    the required ground force (:attr:`RegeneratedCom.force`) and, horizontally, the ZMP.

    Args:
        pattern: the nominal pattern.
        start: sample index in a support phase (not FLIGHT / DOUBLE), ``0 <= start < len``.
        com0: measured CoM at ``start`` (3,) [m], the pattern's world frame.
        vel0: measured CoM velocity at ``start`` (3,) [m/s].

    Returns:
        :class:`RegeneratedCom` over samples ``start .. end``.

    Raises:
        ParameterError: ``start`` out of range or not in a single support followed by a phase
            between supports; ``com0``/``vel0`` not finite 3-vectors.
    """
    n = len(pattern)
    if not (isinstance(start, (int, np.integer)) and 0 <= start < n):
        raise ParameterError("start", f"a sample index in [0, {n - 1}]", start)
    i0 = int(start)
    between = (PHASE_CODES.index(RunPhase.FLIGHT), PHASE_CODES.index(RunPhase.DOUBLE))
    if int(pattern.phase[i0]) in between:
        raise ParameterError(
            "start",
            "a sample in a single support phase",
            f"{i0} ({PHASE_CODES[int(pattern.phase[i0])].name})",
        )
    after = np.flatnonzero(np.isin(pattern.phase[i0:], between))
    if len(after) == 0:
        raise ParameterError("start", "a support followed by a flight or double support", i0)
    i_lo = i0 + int(after[0])
    rest = np.flatnonzero(~np.isin(pattern.phase[i_lo:], between))
    i_end = i_lo + int(rest[0]) - 1 if len(rest) else n - 1
    c0 = np.asarray(com0, float).reshape(-1)
    v0 = np.asarray(vel0, float).reshape(-1)
    for name, v in (("com0", c0), ("vel0", v0)):
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ParameterError(name, "a finite 3-vector", v.tolist())
    dt = pattern.dt
    big_t = (i_lo - i0) * dt
    d0 = c0 - pattern.com[i0]
    dv0 = v0 - pattern.com_vel[i0]
    # quintic offset d(s), s = t/T: d(0) = d0, d'(0) = dv0, d''(0) = 0, d = d' = d'' = 0 at s = 1
    # (a = d0, b = dv0 T on the bases below; solved once in closed form)
    s = np.clip((np.arange(i_end - i0 + 1) * dt) / big_t, 0.0, 1.0)[:, None]
    # h0: h(0)=1, rest 0; h1: h'(0)=1 (per unit s), rest 0; both with h''(0) = 0
    h0 = 1 - 10 * s**3 + 15 * s**4 - 6 * s**5
    h0d = (-30 * s**2 + 60 * s**3 - 30 * s**4) / big_t
    h0dd = (-60 * s + 180 * s**2 - 120 * s**3) / big_t**2
    h1 = s - 6 * s**3 + 8 * s**4 - 3 * s**5
    h1d = (1 - 18 * s**2 + 32 * s**3 - 15 * s**4) / big_t
    h1dd = (-36 * s + 96 * s**2 - 60 * s**3) / big_t**2
    b = dv0 * big_t
    off = d0 * h0 + b * h1
    off_v = d0 * h0d + b * h1d
    off_a = d0 * h0dd + b * h1dd
    sl = slice(i0, i_end + 1)
    com = pattern.com[sl] + off
    vel = pattern.com_vel[sl] + off_v
    acc = pattern.com_acc[sl] + off_a
    force = pattern.params.mass * (acc + np.array([0.0, 0.0, pattern.params.g]))
    return RegeneratedCom(i0, i_lo, i_end, com, vel, acc, off, force)
