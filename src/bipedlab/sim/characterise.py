"""Measure the simulated plant the way one would measure the real robot.

``bipedlab robots characterise ROBOT`` runs these tests and writes a JSON and figures:

* :func:`sole_drop` - one sole, carrying the robot's mass as a rigid block, dropped flat from
  a height: peak force, coefficient of restitution (rebound / impact speed of the first
  bounce), number of bounces, and the energy balance (work of the contact forces against the
  change of kinetic energy);
* :func:`slip_onset` - the same sole loaded by its weight and pushed sideways by a slowly
  rising force: the force / normal force ratio at which it starts sliding;
* :func:`torsional_limit` - the same sole under a slowly rising yaw torque: the torque at
  which it starts turning;
* joint step responses, closed-loop bandwidth and the body's vertical mode (see the
  functions below).

It lives in :mod:`bipedlab.sim` because it drives MuJoCo models directly (a lone sole, a
fixed-base leg, the standing robot): it measures the adapter's plant, not a paper's result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bipedlab._constants import GRAVITY
from bipedlab._errors import ParameterError
from bipedlab._params import check_range
from bipedlab.robots import RobotDescription, build_sole_mjcf, get_robot
from bipedlab.sim._mj import mujoco

__all__ = ["DropResult", "slip_onset", "sole_drop", "torsional_limit"]

_G = GRAVITY

#: Sliding speed that counts as "the sole slips" [m/s]; MuJoCo's soft friction lets a loaded
#: sole creep at about 1 mm/s below the limit, so the threshold sits above that.
SLIP_SPEED = 5e-3

#: Yaw rate that counts as "the sole turns" [rad/s] (the same creep argument, over the sole's
#: corner radius of 2-10 cm).
TURN_RATE = 0.1

#: Height of the sole above the floor that counts as airborne when counting bounces [m].
BOUNCE_CLEARANCE = 1e-5


@dataclass(frozen=True)
class _Sole:
    """A lone sole model: ``z_off`` is its body origin's height above the sole plane [m],
    ``mu`` the sole/floor friction coefficient [-], ``r`` the sole's corner radius [m]."""

    m: mujoco.MjModel
    d: mujoco.MjData
    z_off: float
    mu: float
    r: float


def _is_user(robot: object) -> bool:
    from bipedlab.sim._user_sim import is_robot_file

    return is_robot_file(robot)


def _user(robot: object):  # noqa: ANN202
    from bipedlab.robots._user_robot import UserRobot, load_user_robot

    return robot if isinstance(robot, UserRobot) else load_user_robot(robot)


def _fmt(v: np.ndarray) -> str:
    return " ".join(repr(float(x)) for x in v)


def _user_sole_xml(user, mass: float | None, friction: float | None) -> tuple[str, float, float]:  # noqa: ANN001
    """MJCF of the left sole of a user robot: its box geoms (size, pose in the sole frame,
    friction, solref, solimp, condim as compiled from the user's MJCF) on one free body of the
    robot's mass, over the MJCF's floor plane, with the MJCF's step, integrator and friction
    cone. Returns the XML, the contact friction coefficient (MuJoCo's default: the larger of
    the sole's and the floor's sliding friction) and the sole's corner radius [m]."""
    um = mujoco.MjModel.from_xml_path(str(user.mjcf_path))
    lg = user.leg("left")
    G = mujoco.mjtObj.mjOBJ_GEOM
    floor = next(g for g in range(um.ngeom) if um.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE)
    Rs = np.zeros(9)
    mujoco.mju_quat2Mat(Rs, np.array(lg.sole_quat))
    Rs = Rs.reshape(3, 3)
    qinv = np.zeros(4)
    mujoco.mju_negQuat(qinv, np.array(lg.sole_quat))
    geoms = []
    mu = 0.0
    for name in lg.sole_geoms:
        g = mujoco.mj_name2id(um, G, name)
        pos = Rs.T @ (um.geom_pos[g] - np.array(lg.sole_pos))
        quat = np.zeros(4)
        mujoco.mju_mulQuat(quat, qinv, um.geom_quat[g])
        fr = um.geom_friction[g].copy()
        if friction is not None:
            fr[0] = float(friction)
        mu = max(mu, float(fr[0]), float(um.geom_friction[floor][0]) if friction is None else 0.0)
        geoms.append(
            f'<geom type="box" size="{_fmt(um.geom_size[g])}" pos="{_fmt(pos)}" '
            f'quat="{_fmt(quat)}" friction="{_fmt(fr)}" solref="{_fmt(um.geom_solref[g])}" '
            f'solimp="{_fmt(um.geom_solimp[g])}" condim="{int(um.geom_condim[g])}" '
            f'margin="{float(um.geom_margin[g])!r}" mass="0"/>'
        )
    ffr = um.geom_friction[floor].copy()
    if friction is not None:
        ffr[0] = float(friction)
    mass_ = user.mass if mass is None else float(mass)
    s = lg.sole
    ix = mass_ * (s.width**2 + s.thickness**2) / 12
    iy = mass_ * (s.length**2 + s.thickness**2) / 12
    iz = mass_ * (s.length**2 + s.width**2) / 12
    cone = "pyramidal" if int(um.opt.cone) == int(mujoco.mjtCone.mjCONE_PYRAMIDAL) else "elliptic"
    integ = {0: "Euler", 1: "RK4", 2: "implicit", 3: "implicitfast"}[int(um.opt.integrator)]
    xml = f"""<mujoco model="sole">
  <option timestep="{float(um.opt.timestep)!r}" integrator="{integ}" cone="{cone}"
          impratio="{float(um.opt.impratio)!r}"/>
  <worldbody>
    <geom name="floor" type="plane" size="10 10 0.05" friction="{_fmt(ffr)}"
          solref="{_fmt(um.geom_solref[floor])}" solimp="{_fmt(um.geom_solimp[floor])}"
          condim="{int(um.geom_condim[floor])}"/>
    <body name="sole" pos="0 0 0.1">
      <freejoint/>
      <inertial pos="{s.x_offset!r} {s.y_offset!r} {s.thickness / 2!r}" mass="{mass_!r}"
                diaginertia="{ix!r} {iy!r} {iz!r}"/>
      {"".join(geoms)}
    </body>
  </worldbody>
</mujoco>"""
    return xml, mu, float(np.hypot(s.length / 2, s.width / 2))


def _sole_model(
    robot: str | RobotDescription, contact: str, mass: float | None, friction: float | None
) -> tuple[RobotDescription, mujoco.MjModel, mujoco.MjData]:
    import dataclasses

    desc = get_robot(robot)
    if friction is not None:
        desc = dataclasses.replace(desc, friction=float(friction))
    m = mujoco.MjModel.from_xml_string(build_sole_mjcf(desc, mass=mass, contact=contact))
    return desc, m, mujoco.MjData(m)


def _sole(robot: object, contact: str, mass: float | None, friction: float | None) -> _Sole:
    """The lone sole of a built-in robot (:func:`_sole_model`) or of a robot file
    (:func:`_user_sole_xml`)."""
    if _is_user(robot):
        xml, mu, r = _user_sole_xml(_user(robot), mass, friction)
        m = mujoco.MjModel.from_xml_string(xml)
        return _Sole(m, mujoco.MjData(m), 0.0, mu, r)
    desc, m, d = _sole_model(robot, contact, mass, friction)
    r = float(np.hypot(desc.sole.length / 2, desc.sole.width / 2))
    return _Sole(m, d, desc.sole.thickness / 2, desc.friction, r)


def _normal_and_tangential(m: mujoco.MjModel, d: mujoco.MjData) -> tuple[float, np.ndarray]:
    """Total floor normal force [N] and tangential force (world x, y) [N] on the sole."""
    buf = np.zeros(6)
    fn, ft = 0.0, np.zeros(3)
    for i in range(d.ncon):
        mujoco.mj_contactForce(m, d, i, buf)
        fw = d.contact.frame[i].reshape(3, 3).T @ buf[:3]
        fn += fw[2]
        ft += fw
    return abs(fn), ft[:2]


@dataclass(frozen=True)
class DropResult:
    """Outcome of :func:`sole_drop`.

    Attributes:
        height_m: drop height (sole plane above the floor at release) [m].
        impact_speed: downward speed just before the first contact [m/s].
        rebound_speed: upward speed when the sole leaves the floor the first time [m/s]
            (0 if it does not leave it).
        restitution: ``rebound_speed / impact_speed`` [-].
        peak_force_N: largest total normal force [N].
        bounces: number of flights after the first touch-down that rise more than
            :data:`BOUNCE_CLEARANCE` above the floor [-].
        contact_work_J: work of the contact forces on the sole from just before the first
            touch-down to the first lift-off [J] (negative: the contact dissipates).
        gravity_work_J: work of gravity over the same interval [J].
        kinetic_change_J: change of kinetic energy over the same interval [J]; the energy
            balance is ``kinetic_change_J = contact_work_J + gravity_work_J``, each work
            summed per physics step as force x step x mean velocity of the step.
        t: time samples [s]; z: sole-plane height [m]; force: total normal force [N].
    """

    height_m: float
    impact_speed: float
    rebound_speed: float
    restitution: float
    peak_force_N: float
    bounces: int
    contact_work_J: float
    gravity_work_J: float
    kinetic_change_J: float
    t: np.ndarray
    z: np.ndarray
    force: np.ndarray


def sole_drop(
    robot: str | RobotDescription,
    height: float,
    *,
    contact: str = "compliant",
    mass: float | None = None,
    duration: float = 0.5,
) -> DropResult:
    """Drop one sole flat from ``height`` [m] and measure the impact.

    Args:
        robot: robot name or description.
        height: drop height of the sole plane [m], in (0, 0.5].
        contact: ``"rigid"`` or ``"compliant"``.
        mass: mass the sole carries [kg] (default the robot's mass).
        duration: simulated time [s].

    Returns:
        :class:`DropResult`.
    """
    check_range("height", height, 0.0, 0.5, lo_open=True, unit="m")
    sole = _sole(robot, contact, mass, None)
    m, d, half = sole.m, sole.d, sole.z_off
    d.qpos[2] = height + half
    mujoco.mj_forward(m, d)
    mass_ = float(m.body_mass[1])
    n = int(round(duration / m.opt.timestep))
    t, z, fz = np.zeros(n), np.zeros(n), np.zeros(n)
    vz = np.zeros(n)
    touched = lifted = False
    impact = rebound = 0.0
    work = 0.0
    gwork = 0.0
    e0 = None
    e1 = None
    bounces = 0
    airborne_high = False
    in_flight = False
    for k in range(n):
        v_before = d.qvel[2]
        ke_before = 0.5 * mass_ * float(d.qvel[:3] @ d.qvel[:3])
        mujoco.mj_step(m, d)
        fn, _ = _normal_and_tangential(m, d)
        t[k], z[k], fz[k], vz[k] = d.time, d.qpos[2] - half, fn, d.qvel[2]
        c = d.ncon > 0
        if c and not touched:
            touched, impact = True, -v_before
            e0 = ke_before
        if touched and not lifted:
            if c:
                # contact work over this step: the force MuJoCo applied during it times the
                # mean velocity of the step (so that a force that is the one acting balances
                # the change of kinetic energy with gravity's work exactly)
                step_dz = m.opt.timestep * 0.5 * (v_before + d.qvel[2])
                work += fn * step_dz
                gwork -= mass_ * _G * step_dz
            else:  # no contact force in this step: the sole left the floor at its start
                lifted, rebound = True, max(0.0, float(v_before))
                e1 = ke_before
        # bounce counting (after the first touch-down)
        if touched:
            if not c and not in_flight:
                in_flight, airborne_high = True, False
            if in_flight and z[k] > BOUNCE_CLEARANCE:
                airborne_high = True
            if c and in_flight:
                in_flight = False
                bounces += int(airborne_high)
    if in_flight and airborne_high:
        bounces += 1
    dE = (e1 - e0) if (e0 is not None and e1 is not None) else float("nan")
    return DropResult(
        height_m=float(height),
        impact_speed=float(impact),
        rebound_speed=float(rebound),
        restitution=float(rebound / impact) if impact > 0 else float("nan"),
        peak_force_N=float(fz.max()),
        bounces=bounces,
        contact_work_J=float(work) if lifted else float("nan"),
        gravity_work_J=float(gwork) if lifted else float("nan"),
        kinetic_change_J=float(dE),
        t=t,
        z=z,
        force=fz,
    )


def _settle(m: mujoco.MjModel, d: mujoco.MjData, half: float, settle_s: float) -> None:
    d.qpos[2] = half
    mujoco.mj_forward(m, d)
    mujoco.mj_step(m, d, int(round(settle_s / m.opt.timestep)))


def slip_onset(
    robot: str | RobotDescription,
    *,
    contact: str = "compliant",
    friction: float | None = None,
    rate: float = 0.2,
    mass: float | None = None,
) -> float:
    """Push the loaded sole sideways (+y) with a force rising at ``rate`` x its weight per
    second; return the applied force / normal force (the weight: the push is horizontal) at
    which it slides faster than :data:`SLIP_SPEED` [-].

    Args:
        robot: robot name or description.
        contact: ``"rigid"`` or ``"compliant"``.
        friction: friction coefficient (default the robot's).
        rate: rise rate of the force ratio [1/s], in (0, 10].
        mass: mass the sole carries [kg] (default the robot's mass).
    """
    check_range("rate", rate, 0.0, 10.0, lo_open=True, unit="1/s")
    sole = _sole(robot, contact, mass, friction)
    m, d = sole.m, sole.d
    _settle(m, d, sole.z_off, 0.2)
    w = float(m.body_mass[1]) * _G
    t0 = d.time
    limit = 3.0 * sole.mu / rate + 1.0
    while d.time - t0 < limit:
        d.xfrc_applied[1, 1] = rate * (d.time - t0) * w
        mujoco.mj_step(m, d)
        if abs(d.qvel[1]) > SLIP_SPEED:
            return float(d.xfrc_applied[1, 1] / w)
    raise ParameterError("friction", f"a sole that slips below {3 * sole.mu:g} x N", 0)


def torsional_limit(
    robot: str | RobotDescription,
    *,
    contact: str = "compliant",
    friction: float | None = None,
    rate: float | None = None,
    mass: float | None = None,
) -> float:
    """Turn the loaded sole about the vertical through its centre with a torque rising at
    ``rate`` [N m/s]; return the torque at which it turns faster than :data:`TURN_RATE`
    [N m].

    Args:
        robot: robot name or description.
        contact: ``"rigid"`` or ``"compliant"``.
        friction: friction coefficient (default the robot's).
        rate: torque rise rate [N m/s] (default: ``0.2 mu m g r`` per second, ``r`` the
            sole's corner radius).
        mass: mass the sole carries [kg] (default the robot's mass).
    """
    sole = _sole(robot, contact, mass, friction)
    m, d = sole.m, sole.d
    _settle(m, d, sole.z_off, 0.2)
    w = float(m.body_mass[1]) * _G
    scale = sole.mu * w * sole.r
    rate = 0.2 * scale if rate is None else float(rate)
    t0 = d.time
    while d.time - t0 < 3.0 * scale / rate + 1.0:
        d.xfrc_applied[1, 5] = rate * (d.time - t0)
        mujoco.mj_step(m, d)
        if abs(d.qvel[5]) > TURN_RATE:
            return float(d.xfrc_applied[1, 5])
    raise ParameterError("friction", "a sole that turns below 3 mu m g r", 0)


# ---------------------------------------------------------------------- joint step responses
#: Leg joint types, in :data:`bipedlab.kinematics.LEG_JOINTS` order.
JOINT_TYPES = ("hip_yaw", "hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch", "ankle_roll")


def _fixed_base_model(desc: RobotDescription, drive: str) -> tuple[mujoco.MjModel, tuple]:
    """The robot hung 1 m above the floor with its base welded to the world."""
    from bipedlab.robots import build_mjcf

    kinds = ("ideal",) * 6 if drive == "ideal" else ("geared",) * 6
    xml = build_mjcf(desc, contact="rigid", drives=kinds).replace('<freejoint name="root"/>', "")
    xml = xml.replace('<body name="base" pos="', '<body name="base" pos="0 0 1" oldpos="', 1)
    xml = xml.replace(' oldpos="' + xml.split(' oldpos="', 1)[1].split('"', 1)[0] + '"', "", 1)
    return mujoco.MjModel.from_xml_string(xml), kinds


@dataclass(frozen=True)
class StepResponse:
    """Position step response of one joint (the others held), fixed base, straight legs.

    Attributes:
        joint: joint type; drive: ``"ideal"`` or ``"geared"``.
        amplitude: step size [rad].
        t: time [s]; q: joint angle minus its start [rad] (the link side).
        rise_time_s: 10 % to 90 % of the final value [s] (NaN if not reached).
        overshoot: peak beyond the final value / step [-].
        bandwidth_hz: -3 dB frequency of the closed loop from the step response's
            transform [Hz] (NaN if the response does not drop below -3 dB within 200 Hz).
    """

    joint: str
    drive: str
    amplitude: float
    t: np.ndarray
    q: np.ndarray
    rise_time_s: float
    overshoot: float
    bandwidth_hz: float


def _bandwidth(t: np.ndarray, y: np.ndarray, fmax: float = 200.0) -> float:
    """-3 dB frequency of the system whose unit step response is ``y(t)`` (uniform ``t``,
    settled at the end): ``H(f) = sum(dy e^{-j 2 pi f t})``."""
    dy = np.diff(np.concatenate([[0.0], y]))
    tt = t - t[0]
    freqs = np.linspace(0.1, fmax, 4000)
    h = np.abs(np.exp(-2j * np.pi * np.outer(freqs, tt)) @ dy)
    below = np.nonzero(h < 1 / np.sqrt(2))[0]
    if below.size == 0:
        return float("nan")
    k = below[0]
    if k == 0:
        return float(freqs[0])
    f0, f1, h0, h1 = freqs[k - 1], freqs[k], h[k - 1], h[k]
    return float(f0 + (h0 - 1 / np.sqrt(2)) * (f1 - f0) / (h0 - h1))


def joint_step(
    robot: str | RobotDescription,
    joint: str,
    *,
    drive: str = "ideal",
    amplitude: float = 0.02,
    duration: float = 0.5,
) -> StepResponse:
    """Step the left leg's ``joint`` reference by ``amplitude`` [rad] with the robot hung in
    the air (base welded, straight legs, every other joint held by its servo).

    Args:
        robot: robot name or description.
        joint: one of :data:`JOINT_TYPES`.
        drive: ``"ideal"`` or ``"geared"``.
        amplitude: step [rad], small enough that no torque limit is reached.
        duration: simulated time [s].
    """
    from bipedlab.robots._drives import check_drive

    check_drive(drive)
    if joint not in JOINT_TYPES:
        raise ParameterError("joint", f"one of {list(JOINT_TYPES)}", joint)
    if _is_user(robot):
        _check_user_drive(drive)
        return _user_joint_step(_user(robot), joint, amplitude, duration)
    desc = get_robot(robot)
    model, kinds = _fixed_base_model(desc, drive)
    d = mujoco.MjData(model)
    names = desc.joint_names
    jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
    qadr = np.array([model.jnt_qposadr[j] for j in jid])
    idx = JOINT_TYPES.index(joint)
    q0 = np.zeros(12)
    d.qpos[qadr] = q0
    ref = q0.copy()
    ref[idx] += amplitude
    dt = model.opt.timestep
    n = int(round(duration / dt))
    t, q = np.zeros(n), np.zeros(n)
    if drive == "ideal":
        aid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, nm) for nm in names]
        d.ctrl[aid] = ref
        for k in range(n):
            mujoco.mj_step(model, d)
            t[k], q[k] = d.time, d.qpos[qadr[idx]]
    else:
        from bipedlab.sim._drives import GearedServo

        g = GearedServo(model, desc, kinds)
        g.reset(d, q0)
        k = 0
        while k < n:
            g.tick(d, ref)
            for _ in range(g.steps_per_tick):
                if k < n:
                    mujoco.mj_step(model, d)
                    t[k], q[k] = d.time, d.qpos[qadr[idx]]
                    k += 1
    return _step_result(joint, drive, amplitude, t, q, q0[idx], n)


def _check_user_drive(drive: str) -> None:
    if drive != "ideal":
        raise ParameterError("drive", "'ideal' for a robot file (its MJCF's actuators)", drive)


def _user_joint_step(user, joint: str, amplitude: float, duration: float) -> StepResponse:  # noqa: ANN001
    """:func:`joint_step` of a user robot: its MJCF with the base's joints deleted and the base
    put 1 m above the floor, upright; every leg joint at the model's zero (straight legs),
    references through the joint map (``ctrl = gear * sign * q``), held joints at their
    standing angle."""
    spec = mujoco.MjSpec.from_file(str(user.mjcf_path))
    b = spec.body(user.base)
    for j in list(b.joints):
        spec.delete(j)
    for k in list(spec.keys):
        spec.delete(k)
    b.pos = [0.0, 0.0, 1.0]
    b.quat = [1.0, 0.0, 0.0, 0.0]
    model = spec.compile()
    d = mujoco.MjData(model)
    J, A = mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_ACTUATOR
    jt = user.leg("left").joints[JOINT_TYPES.index(joint)]
    for name, act in user.held_joints:
        a = mujoco.mj_name2id(model, A, act)
        v = user.standing_qpos[name]
        d.qpos[model.jnt_qposadr[mujoco.mj_name2id(model, J, name)]] = v
        d.ctrl[a] = model.actuator_gear[a, 0] * v
    qadr = model.jnt_qposadr[mujoco.mj_name2id(model, J, jt.joint)]
    a = mujoco.mj_name2id(model, A, jt.actuator)
    d.ctrl[a] = model.actuator_gear[a, 0] * jt.sign * amplitude
    n = int(round(duration / model.opt.timestep))
    t, q = np.zeros(n), np.zeros(n)
    for k in range(n):
        mujoco.mj_step(model, d)
        t[k], q[k] = d.time, jt.sign * d.qpos[qadr]
    return _step_result(joint, "ideal", amplitude, t, q, 0.0, n)


def _step_result(
    joint: str, drive: str, amplitude: float, t: np.ndarray, q: np.ndarray, q0: float, n: int
) -> StepResponse:
    t = np.concatenate([[0.0], t])
    q = np.concatenate([[0.0], q]) - q0
    final = q[-max(1, n // 10) :].mean()
    y = q / final if abs(final) > 1e-12 else q * np.nan
    try:
        t10 = t[np.nonzero(y >= 0.1)[0][0]]
        t90 = t[np.nonzero(y >= 0.9)[0][0]]
        rise = float(t90 - t10)
    except IndexError:
        rise = float("nan")
    return StepResponse(
        joint=joint,
        drive=drive,
        amplitude=float(amplitude),
        t=t,
        q=q,
        rise_time_s=rise,
        overshoot=float(max(0.0, y.max() - 1.0)),
        bandwidth_hz=_bandwidth(t, y),
    )


# ---------------------------------------------------------------------- the body on its legs
@dataclass(frozen=True)
class BodyResponse:
    """Vertical response of the standing robot to a downward kick on its body.

    Attributes:
        impulse_Ns: the kick [N s] (applied over one control period).
        freq_hz: natural frequency of the vertical mode [Hz] (from a second-order fit).
        damping_ratio: its damping ratio [-] (> 1: overdamped).
        t: time after the kick [s]; z: body height minus its standing height [m].
        damping_ratio_halfcycle: damping ratio from the first half-cycle decrement
            (:func:`_halfcycle_damping_ratio`) [-], a cross-check of the fit from the first
            swing alone; NaN without overshoot. A slow component of the response (friction
            creep) biases both upwards (tests/sim/test_characterise.py).
    """

    impulse_Ns: float
    freq_hz: float
    damping_ratio: float
    t: np.ndarray
    z: np.ndarray
    damping_ratio_halfcycle: float = float("nan")


def _second_order_fit(z: np.ndarray, dt: float) -> tuple[float, float]:
    """Natural frequency [Hz] and damping ratio of ``z_k = a1 z_k-1 + a2 z_k-2 + c`` fitted
    by least squares to a free response sampled every ``dt``: the poles of
    ``p^2 - a1 p - a2`` mapped to ``s = ln(p) / dt``."""
    x = np.column_stack([z[1:-1], z[:-2], np.ones(len(z) - 2)])
    a1, a2, _ = np.linalg.lstsq(x, z[2:], rcond=None)[0]
    p = np.roots([1.0, -a1, -a2]).astype(complex)
    s = np.log(p) / dt
    if abs(s[0].imag) > 1e-9:
        wn = abs(s[0])
        zeta = -s[0].real / wn
    else:
        s1, s2 = s.real
        wn = np.sqrt(s1 * s2) if s1 * s2 > 0 else float("nan")
        zeta = -(s1 + s2) / (2 * wn)
    return float(wn / (2 * np.pi)), float(zeta)


def _halfcycle_damping_ratio(z: np.ndarray) -> float:
    """Damping ratio from the half-cycle decrement of a free response: the largest excursion
    ``a`` and the largest excursion of the opposite sign after it, ``b``; for a second-order
    mode ``|b/a| = exp(-pi zeta / sqrt(1 - zeta^2))``, so ``zeta = d / sqrt(pi^2 + d^2)``
    with ``d = ln|a/b|``. NaN when the response does not cross back (no overshoot)."""
    i = int(np.argmax(np.abs(z)))
    a = z[i]
    rest = -np.sign(a) * z[i:]
    b = float(rest.max())
    if not a or b <= 0:
        return float("nan")
    dec = math.log(abs(a) / b)
    return dec / math.sqrt(math.pi**2 + dec * dec)


def _standing_sim(robot: object, drive: str):  # noqa: ANN202
    """The noise-free simulator of ``robot`` (a :class:`UserSimulator` for a robot file)."""
    from bipedlab.sim._simulator import SimOptions, Simulator

    if _is_user(robot):
        from bipedlab.sim._user_sim import UserSimulator

        _check_user_drive(drive)
        return UserSimulator(robot, SimOptions(noise=False))
    return Simulator(robot, SimOptions(noise=False, drive=drive))


def body_vertical_response(
    robot: str | RobotDescription,
    *,
    drive: str = "ideal",
    delta_v: float = 0.05,
    duration: float = 1.0,
) -> BodyResponse:
    """Kick the standing robot's body downward (impulse ``delta_v`` x its mass, over one
    control period) with the servos holding the standing posture, and fit a second-order
    mode to the body's vertical motion.

    Args:
        robot: robot name or description.
        drive: ``"ideal"`` or ``"geared"`` (the contact follows it, as in
            :class:`~bipedlab.sim.SimOptions`).
        delta_v: speed the kick would give the whole robot [m/s], > 0.
        duration: recorded time after the kick [s].
    """
    check_range("delta_v", delta_v, 0.0, 1.0, lo_open=True, unit="m/s")
    sim = _standing_sim(robot, drive)
    sim.reset(settle_s=1.0)
    q = sim.robot.standing_joint_angles()
    z0 = sim.true_state().base_pos[2]
    impulse = delta_v * sim.mass
    b = sim._base
    sim.data.xfrc_applied[b, 2] = -impulse / sim.control_period
    sim.step(q)
    sim.data.xfrc_applied[b, 2] = 0.0
    n = int(round(duration / sim.control_period))
    z = np.zeros(n)
    for k in range(n):
        sim.step(q)
        z[k] = sim.true_state().base_pos[2] - z0
    t = (np.arange(n) + 1) * sim.control_period
    f, zeta = _second_order_fit(z, sim.control_period)
    return BodyResponse(float(impulse), f, zeta, t, z, _halfcycle_damping_ratio(z))


def leg_stiffness(
    robot: str | RobotDescription, *, drive: str = "ideal", load: float = 0.2
) -> float:
    """Static vertical stiffness of the standing robot [N/m]: an extra downward force of
    ``load`` x its weight on the body, settled for 1 s, over the body's sinking.

    Args:
        robot: robot name or description.
        drive: ``"ideal"`` or ``"geared"``.
        load: extra force / weight [-], in (0, 1].
    """
    check_range("load", load, 0.0, 1.0, lo_open=True)
    sim = _standing_sim(robot, drive)
    sim.reset(settle_s=1.0)
    q = sim.robot.standing_joint_angles()
    z0 = sim.true_state().base_pos[2]
    f = load * sim.mass * _G
    sim.data.xfrc_applied[sim._base, 2] = -f
    for _ in range(int(round(1.5 / sim.control_period))):
        sim.step(q)
    dz = z0 - sim.true_state().base_pos[2]
    return float(f / dz) if dz > 0 else float("inf")


# ---------------------------------------------------------------------- the report
#: Drop heights of the sole drop test [m].
DROP_HEIGHTS = (0.005, 0.01, 0.02)


def characterise(robot: str | RobotDescription, *, drive: str = "ideal") -> dict:
    """All measurements of ``bipedlab robots characterise`` as a JSON-ready dict (plus the
    raw curves under ``"_curves"``, for the figures).

    The contact model follows the drive (``rigid`` with ``ideal``, ``compliant`` with
    ``geared``), as in :class:`~bipedlab.sim.SimOptions`.

    ``robot`` may be a robot file (``ROBOT.toml`` path or a loaded
    :class:`~bipedlab.robots._user_robot.UserRobot`): ideal drive only (its MJCF's actuators),
    contact ``"mjcf"`` (the MJCF's own contact parameters). The joint steps run on its MJCF with
    the base's joints deleted (left leg, bipedlab's joint signs, 3 s each); the body mode and
    the leg stiffness on :class:`~bipedlab.sim.UserSimulator`; the drops, slip and torsion on
    the left sole's box geoms alone (:func:`_user_sole_xml`) over the MJCF's floor.
    ``friction_mu`` is then the MJCF's sole/floor coefficient (the larger of the two).
    """
    from bipedlab.robots._drives import check_drive

    check_drive(drive)
    if _is_user(robot):
        _check_user_drive(drive)
        desc = _user(robot)
        name, mu, mass = desc.name, _sole(desc, "rigid", None, None).mu, desc.mass
        contact = "mjcf"
    else:
        desc = get_robot(robot)
        name, mu, mass = desc.name, desc.friction, desc.mass
        contact = "rigid" if drive == "ideal" else "compliant"
    # a user MJCF's servos may be lightly damped (the test robot's hip swings at ~3 Hz with
    # kv 3 N m s/rad): 3 s lets the step settle, so that its final value and bandwidth mean
    # something (0.5 s left the byo robot's hip ringing and read 0.7 Hz instead of 4.8 Hz)
    dur = 3.0 if contact == "mjcf" else 0.5
    steps = {j: joint_step(desc, j, drive=drive, duration=dur) for j in JOINT_TYPES}
    body = body_vertical_response(desc, drive=drive)
    drops = {h: sole_drop(desc, h, contact=contact) for h in DROP_HEIGHTS}

    def key(h: float) -> str:
        return f"{1000 * h:g}mm"

    out = {
        "robot": name,
        "drive": drive,
        "contact": contact,
        "friction_mu": mu,
        "joint_bandwidth_hz": {j: round(s.bandwidth_hz, 3) for j, s in steps.items()},
        "joint_rise_time_s": {j: round(s.rise_time_s, 5) for j, s in steps.items()},
        "joint_overshoot": {j: round(s.overshoot, 4) for j, s in steps.items()},
        "body_vertical_freq_hz": round(body.freq_hz, 3),
        "body_vertical_damping_ratio": round(body.damping_ratio, 4),
        "body_vertical_damping_ratio_halfcycle": round(body.damping_ratio_halfcycle, 4),
        "body_kick_Ns": round(body.impulse_Ns, 4),
        "leg_stiffness_N_per_m": round(leg_stiffness(desc, drive=drive), 1),
        "drop_restitution": {key(h): round(r.restitution, 4) for h, r in drops.items()},
        "drop_peak_force_N": {key(h): round(r.peak_force_N, 2) for h, r in drops.items()},
        "drop_peak_force_per_weight": {
            key(h): round(r.peak_force_N / (mass * _G), 3) for h, r in drops.items()
        },
        "drop_bounces": {key(h): r.bounces for h, r in drops.items()},
        "friction_slip_ratio": round(slip_onset(desc, contact=contact), 4),
        "torsional_limit_Nm": round(torsional_limit(desc, contact=contact), 4),
        "_curves": {"steps": steps, "body": body, "drops": drops},
    }
    return out


def write_figures(result: dict, out_dir: str) -> list[str]:
    """Write ``steps.png``, ``body.png`` and ``drop.png`` for a :func:`characterise` result
    into ``out_dir``; returns the paths."""
    import os

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(out_dir, exist_ok=True)
    cur = result["_curves"]
    title = f"{result['robot']}, {result['drive']} drive"
    paths = []
    fig, axes = plt.subplots(2, 3, figsize=(10, 5.5), sharex=True)
    for ax, (j, s) in zip(axes.flat, cur["steps"].items(), strict=True):
        ax.plot(1000 * s.t, s.q / s.amplitude)
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_title(f"{j}: {s.bandwidth_hz:.1f} Hz, os {100 * s.overshoot:.0f} %", fontsize=9)
        ax.set_xlim(0, 200)
    for ax in axes[1]:
        ax.set_xlabel("t [ms]")
    for ax in axes[:, 0]:
        ax.set_ylabel("q / step [-]")
    fig.suptitle(f"{title}: joint position steps (base fixed, leg straight)")
    fig.tight_layout()
    paths.append(os.path.join(out_dir, "steps.png"))
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    b = cur["body"]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(b.t, 1000 * b.z)
    ax.set_xlabel("t after the kick [s]")
    ax.set_ylabel("body height change [mm]")
    ax.set_title(
        f"{title}: {b.impulse_Ns:.2f} N s kick, {b.freq_hz:.1f} Hz, zeta {b.damping_ratio:.2f}",
        fontsize=9,
    )
    fig.tight_layout()
    paths.append(os.path.join(out_dir, "body.png"))
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    for h, r in cur["drops"].items():
        a1.plot(r.t, 1000 * r.z, label=f"{1000 * h:g} mm: e = {r.restitution:.2f}")
        a2.plot(r.t, r.force)
    a1.set_ylabel("sole height [mm]")
    a1.legend(fontsize=8)
    a2.set_ylabel("normal force [N]")
    a2.set_xlabel("t [s]")
    a1.set_title(f"{title}: sole drop ({result['contact']} contact)", fontsize=9)
    fig.tight_layout()
    paths.append(os.path.join(out_dir, "drop.png"))
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    return paths
