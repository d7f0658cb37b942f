"""Joint drives: ideal and geared step responses against their own analytic models, delay,
current and voltage limits, Coulomb dead band, gain design (issue 10)."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from bipedlab._errors import ParameterError
from bipedlab.robots import DriveParams, distal_inertia, get_robot
from bipedlab.sim import SimOptions, Simulator
from bipedlab.sim._drives import GearedServo
from bipedlab.sim.characterise import _fixed_base_model, joint_step

ROBOTS = ("hansaram7", "hrp2lr")


def _second_order_step(t, wn, zeta):
    """Unit step response of w^2 / (s^2 + 2 zeta w s + w^2), zeta != 1, from its poles."""
    root = np.sqrt(complex(zeta * zeta - 1))
    s1, s2 = -wn * (zeta - root), -wn * (zeta + root)
    return (1 + (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2)).real


@pytest.mark.parametrize("robot", ROBOTS)
def test_ideal_hip_yaw_step_is_the_pd_second_order_response(robot):
    # hip yaw turns about the vertical: no gravity torque; the leg below is held rigid by
    # its servos, so J = armature + leg inertia about the axis, J q'' = kp (r - q) - (kd + b) q'
    desc = get_robot(robot)
    sv = desc.servo
    j = sv.armature[0] + distal_inertia(desc)[0]
    wn = math.sqrt(sv.kp[0] / j)
    zeta = (sv.kd[0] + sv.damping[0]) / (2 * math.sqrt(sv.kp[0] * j))
    res = joint_step(robot, "hip_yaw", drive="ideal", amplitude=0.02, duration=0.3)
    y = res.q / res.amplitude
    # MuJoCo integrates the PD's spring explicitly at omega dt = 0.3 (hansaram7) / 0.26
    # (hrp2lr): a few per cent phase error over the transient
    assert np.abs(y - _second_order_step(res.t, wn, zeta)).max() < 0.05


def _gravity_stiffness(desc, joint: int) -> float:
    """d(gravity torque)/d(angle) of the straight hanging leg below a roll/pitch joint
    [N m/rad]: m g times the depth of the distal centre of mass (0 for hip yaw)."""
    if joint == 0:
        return 0.0
    leg = desc.leg
    origins = [0.0, 0.0, 0.0, -leg.thigh, -leg.thigh - leg.shank, -leg.thigh - leg.shank]
    return sum(
        lk.mass * 9.81 * -(origins[i] + lk.pos[2] - origins[joint])
        for i, lk in enumerate(desc.leg_links)
        if i >= joint
    )


def _rigid_discrete_model(desc, joint, amplitude, duration):
    """The geared joint as its own linear design model: a rigid inertia J (motor + output +
    leg below), viscous motor friction b, the hanging leg's gravity stiffness, and the
    discrete PD's torque held over each servo period after its delay (integrated with 200
    RK4 steps per period)."""
    dv = desc.drives
    i = joint
    kp, kd = (g[i] for g in dv.gains(distal_inertia(desc)))
    j = dv.design_inertia(distal_inertia(desc))[i]
    b = dv.viscous[i]
    kg = _gravity_stiffness(desc, i)
    T = dv.servo_period
    q, w, prev = 0.0, 0.0, 0.0
    line = [0.0] * dv.delay_periods
    ts, qs = [0.0], [0.0]
    n, h = 200, T / 200
    for k in range(int(round(duration / T))):
        u = kp * (amplitude - q) - kd * (q - prev) / T
        prev = q
        line.append(u)
        u = line.pop(0)

        def f(q_, w_, u=u):
            return w_, (u - b * w_ - kg * q_) / j

        for _ in range(n):
            k1 = f(q, w)
            k2 = f(q + h / 2 * k1[0], w + h / 2 * k1[1])
            k3 = f(q + h / 2 * k2[0], w + h / 2 * k2[1])
            k4 = f(q + h * k3[0], w + h * k3[1])
            q += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            w += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        ts.append((k + 1) * T)
        qs.append(q)
    return np.array(ts), np.array(qs)


@pytest.mark.parametrize(
    ("robot", "joint"),
    [("hrp2lr", "hip_yaw"), ("hrp2lr", "ankle_pitch")],
)
def test_geared_step_follows_its_discrete_design_model(robot, joint):
    from bipedlab.sim.characterise import JOINT_TYPES

    base = get_robot(robot)
    # without Coulomb friction (its dead band is tested below); everything else as is
    desc = dataclasses.replace(base, drives=dataclasses.replace(base.drives, coulomb=(0.0,) * 6))
    i = JOINT_TYPES.index(joint)
    res = joint_step(desc, joint, drive="geared", amplitude=0.02, duration=0.3)
    t_m, q_m = _rigid_discrete_model(desc, i, 0.02, 0.3)
    y = np.interp(t_m, res.t, res.q) / 0.02
    # The design model's gear is rigid. These joints' link-side gear modes,
    # sqrt(k_gear / J_link) dt = 0.16-0.33, are resolved by the physics step; the gear's
    # compliance and the joints held by their own (soft) servos move the response by ~2 %.
    # Not here: hansaram7's hip yaw and ankles (J_link < 1e-3 kg m^2: gear mode omega dt =
    # 1.7, not resolved, damped numerically: 6 % off at the hip yaw), hansaram7's hip roll
    # (9 %) and hrp2lr's knee (9 %: the 1 kg sole plate hangs on the bushing and joins the
    # knee's inertia only slowly); docs/robots.md.
    assert np.abs(y - q_m / 0.02).max() < 0.04
    assert abs(y[-1] - q_m[-1] / 0.02) < 0.01


def test_geared_torque_waits_one_servo_period_and_respects_limits():
    desc = get_robot("hansaram7")
    model, kinds = _fixed_base_model(desc, "geared")
    d = mujoco.MjData(model)
    g = GearedServo(model, desc, kinds)
    g.reset(d, np.zeros(12))
    ref = np.zeros(12)
    ref[0] = 1.0  # a large hip-yaw step: saturates current, then voltage
    taus, speeds = [], []
    for _ in range(300):
        w = d.qvel[g.vadr[0]]
        g.tick(d, ref)
        taus.append(d.ctrl[g.act[0]])
        speeds.append(w)
        mujoco.mj_step(model, d, g.steps_per_tick)
    taus, speeds = np.array(taus), np.array(speeds)
    assert taus[0] == 0.0 and taus[1] > 0  # one period of transport delay
    lim, stall, w0 = desc.servo.torque_limit[0], desc.drives.stall_torque[0], 21.0
    assert np.abs(taus).max() <= lim + 1e-12
    assert taus.max() == pytest.approx(lim)  # the current limit is reached
    # the voltage limit: torque at most stall (1 - w / w0) while motoring
    assert np.all(taus <= stall * (1 - speeds / w0) + 1e-9)
    assert speeds.max() < w0


def test_geared_coulomb_friction_leaves_a_dead_band_of_c_over_kp():
    desc = get_robot("hansaram7")
    res = joint_step(desc, "hip_yaw", drive="geared", amplitude=0.02, duration=1.0)
    kp = desc.drives.gains(distal_inertia(desc))[0][0]
    c = desc.drives.coulomb[0]
    err = abs(res.q[-1] - 0.02)
    # the motor stops where the PD torque no longer beats dry friction: |e| <= c / kp
    # (the regularised friction lets it creep closer, never farther)
    assert err <= c / kp + 1e-6


def test_gain_design_is_the_stated_bandwidth_capped_by_the_sampled_derivative():
    desc = get_robot("hansaram7")
    dv = desc.drives
    di = distal_inertia(desc)
    j = dv.design_inertia(di)
    f = dv.effective_bandwidth(di)
    kp, kd = dv.gains(di)
    np.testing.assert_allclose(kp, j * (2 * np.pi * f) ** 2)
    np.testing.assert_allclose(kd, 2 * dv.zeta * j * 2 * np.pi * f)
    assert np.all(f <= np.asarray(dv.bandwidth_hz))
    assert np.all(kd * dv.servo_period / np.asarray(dv.motor_inertia) <= 0.5 + 1e-12)


def test_drive_options_are_checked():
    with pytest.raises(ParameterError, match="drive"):
        SimOptions(drive="hydraulic")
    with pytest.raises(ParameterError, match="kind"):
        dataclasses.replace(get_robot("hansaram7").drives, kind=("ideal",) * 5)
    desc = dataclasses.replace(get_robot("hansaram7"), drives=None)
    with pytest.raises(ParameterError, match="drive"):
        Simulator(desc, SimOptions(drive="geared"))
    with pytest.raises(ParameterError, match="servo_period"):
        dataclasses.replace(
            get_robot("hrp2lr"),
            drives=dataclasses.replace(get_robot("hrp2lr").drives, servo_period=0.0015),
        )
    assert isinstance(get_robot("hrp2lr").drives, DriveParams)


@pytest.mark.parametrize("robot", ROBOTS)
def test_geared_robot_stands_still_and_encoders_read_the_motor(robot):
    sim = Simulator(robot, SimOptions(noise=False, drive="geared"))
    obs = sim.reset(settle_s=1.0)
    q = sim.robot.standing_joint_angles()
    fz = []
    for _ in range(100):
        obs = sim.step(q)
        fz.append(sim.contact_forces()[0].sum())
    # standing: weight on the feet, steady (no servo or sole oscillation: 0.1 % of m g)
    assert np.mean(fz) == pytest.approx(sim.mass * 9.81, rel=1e-3)
    assert np.std(fz) < 1e-3 * sim.mass * 9.81
    g = sim._geared
    np.testing.assert_allclose(obs.q, sim.data.qpos[sim._enc_qadr])
    np.testing.assert_array_equal(sim._enc_qadr[g.index], g.qadr)
    # the link lags the motor by the gear's twist under the gravity load: small, nonzero
    twist = sim.data.qpos[g.qadr] - sim.data.qpos[sim._qadr[g.index]]
    assert 0 < np.abs(twist).max() < 0.01


def test_ideal_default_is_unchanged_plant():
    sim = Simulator("hansaram7", SimOptions(noise=False))
    assert sim.drive_kinds == ("ideal",) * 6
    assert sim._geared is None and sim.model.nu == 12 and sim.model.ntendon == 0
    assert int(sim.model.opt.cone) == int(mujoco.mjtCone.mjCONE_PYRAMIDAL)


@pytest.mark.parametrize("delay_s", [0.0, 0.003])
def test_compiled_servo_loop_equals_the_python_loop_bit_for_bit(delay_s):
    """The servo periods run in one numba call with MuJoCo's C ``mj_step`` (speed only): the
    same operations in the same order as the Python loop (tick, then the period's
    ``mj_step``), so the state after a kicked, noisy run must be identical to the last bit,
    also with a reference delay that is not a multiple of the servo period (3 ms)."""
    from bipedlab.sim import _drives

    if not _drives.HAVE_C_STEP:
        pytest.skip("libmujoco not reachable from numba")
    out = []
    for compiled in (False, True):
        sim = Simulator(
            "hrp2lr", SimOptions(noise=True, seed=3, drive="geared", servo_delay_s=delay_s)
        )
        sim._geared.compiled = compiled
        sim.reset(settle_s=0.05)
        q = sim.robot.standing_joint_angles()
        rng = np.random.default_rng(0)
        sim.data.xfrc_applied[sim._base, 2] = -50.0
        for _ in range(40):
            sim.step(q + 0.02 * rng.standard_normal(12))
        out.append(np.concatenate([sim.data.qpos, sim.data.qvel, sim.data.ctrl]))
    assert np.array_equal(out[0], out[1])
