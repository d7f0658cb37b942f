"""Sole-floor contact: the friction coefficient that acts, slip onset, torsional limit, and a
sole drop that bounces with the restitution of its damping ratio (issue 10)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from bipedlab._errors import ParameterError
from bipedlab.robots import ContactParams, build_mjcf, get_robot, restitution_of_damping_ratio
from bipedlab.sim import SimOptions, Simulator
from bipedlab.sim.characterise import (
    _settle,
    _sole_model,
    slip_onset,
    sole_drop,
    torsional_limit,
)

ROBOTS = ("hansaram7", "hrp2lr")


@pytest.mark.parametrize("contact", ["rigid", "compliant"])
def test_the_sole_friction_is_the_one_mujoco_uses(contact):
    # before issue 10 MuJoCo took max(floor 1.0, sole mu): every mu < 1 acted as 1.0
    import dataclasses

    desc = dataclasses.replace(get_robot("hansaram7"), friction=0.3)
    m = mujoco.MjModel.from_xml_string(build_mjcf(desc, contact=contact))
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, 200)  # falls onto the floor
    assert d.ncon > 0
    np.testing.assert_allclose(d.contact.friction[:, 0], 0.3, rtol=0, atol=1e-12)
    assert (d.contact.dim == (3 if contact == "rigid" else 4)).all()


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("mu", [0.3, 0.6, 1.0])
def test_slip_onset_ratio_follows_mu(robot, mu):
    r = slip_onset(robot, contact="compliant", friction=mu)
    # The force ratio rises at 0.2/s and "slipping" is 5 mm/s: after crossing mu the sole
    # needs sqrt(2 * 5e-3 / (0.2 g)) = 0.071 s to reach it, i.e. the ratio overshoots by
    # 0.014; MuJoCo's soft friction creeps below the limit, which can only lower it.
    assert mu - 0.01 < r < mu + 0.02


def test_sideways_push_slides_far_at_low_mu_and_not_at_high_mu():
    slid = {}
    for mu in (0.3, 1.0):
        desc, m, d = _sole_model("hansaram7", "compliant", None, mu)
        _settle(m, d, desc.sole.thickness / 2, 0.2)
        y0 = d.qpos[1]
        d.xfrc_applied[1, 1] = 0.5 * m.body_mass[1] * 9.81  # half the weight, sideways
        mujoco.mj_step(m, d, int(0.3 / m.opt.timestep))
        slid[mu] = d.qpos[1] - y0
    # mu = 0.3: it slides with (0.5 - 0.3) g = 1.96 m/s^2 for 0.3 s, 8.8 cm (half a bit less
    # while the push ramps through the creep regime); mu = 1.0: it holds (creep < 1 mm)
    assert slid[0.3] > 0.07
    assert abs(slid[1.0]) < 1e-3


def _analytic_torsional_limit(robot: str, mu: float) -> float:
    """Elliptic condim-4 cone per corner contact: (f_t/mu)^2 + (tau/mu_s)^2 <= N_i^2, four
    equally loaded corners at radius r: T = mu N sqrt(r^2 + (2 a / 3)^2)."""
    desc = get_robot(robot)
    r = math.hypot(desc.sole.length / 2, desc.sole.width / 2)
    a = desc.contact.torsional_patch_m
    return mu * desc.mass * 9.81 * math.hypot(r, 2 * a / 3)


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("mu", [0.3, 1.0])
def test_torsional_limit_matches_the_corner_contact_model(robot, mu):
    measured = torsional_limit(robot, contact="compliant", friction=mu)
    # the torque ramps at 0.2 T/s and "turning" is 0.1 rad/s: overshoot of a few per cent;
    # the soft contact's creep can only lower it (2 %)
    assert 0.98 < measured / _analytic_torsional_limit(robot, mu) < 1.04


@pytest.mark.parametrize("robot", ROBOTS)
def test_yaw_torque_above_the_torsional_limit_turns_the_foot_below_it_does_not(robot):
    mu = 0.6
    lim = _analytic_torsional_limit(robot, mu)
    turned = {}
    for factor in (0.8, 1.2):
        desc, m, d = _sole_model(robot, "compliant", None, mu)
        _settle(m, d, desc.sole.thickness / 2, 0.2)
        d.xfrc_applied[1, 5] = factor * lim
        mujoco.mj_step(m, d, int(0.3 / m.opt.timestep))
        w, x, y, z = d.qpos[3:7]
        turned[factor] = abs(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    assert turned[0.8] < 2e-3  # creep only (rad): 1 mrad measured with impratio 10
    assert turned[1.2] > 0.1


def test_a_run_at_mu_03_differs_from_one_at_mu_1():
    final = {}
    for mu in (0.3, 1.0):
        sim = Simulator("hansaram7", SimOptions(noise=False, friction=mu))
        sim.reset()
        q = sim.robot.standing_joint_angles()
        q[2] += 0.3  # swing the left hip forward: the reaction pushes the stance sole
        for _ in range(40):
            sim.step(q)
        final[mu] = sim.data.qpos.copy()
        assert sim.robot.friction == mu
    assert np.abs(final[0.3] - final[1.0]).max() > 1e-6


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("height", [0.005, 0.01, 0.02])
def test_sole_drop_bounces_with_the_restitution_of_its_damping_ratio(robot, height):
    res = sole_drop(robot, height)
    # free fall: impact speed sqrt(2 g h); the last step before touch-down can be up to
    # v dt (0.3-0.6 mm) above the floor, so up to 3 % slow at 5 mm
    assert res.impact_speed == pytest.approx(math.sqrt(2 * 9.81 * height), rel=0.03)
    assert res.restitution > 0 and res.bounces >= 1
    # the range docs/robots.md states for the soles (0.1-0.3); the linear spring-damper
    # value exp(-pi zeta / sqrt(1 - zeta^2)) = 0.16 at zeta = 0.5 is only a guide: the contact
    # force vanishes before the penetration does and gravity loads the spring, so the
    # measured value grows with the impact speed (0.14 at 5 mm to 0.26 at 20 mm)
    assert 0.1 < res.restitution < 0.3
    assert res.restitution == pytest.approx(
        restitution_of_damping_ratio(get_robot(robot).contact.sole_dampratio), abs=0.1
    )
    # energy balance: kinetic energy change = work of contact + gravity (per-step sums)
    assert res.kinetic_change_J == pytest.approx(res.contact_work_J + res.gravity_work_J, rel=1e-9)
    # and the kinetic energy lost is (1 - e^2) of the impact energy
    mass = get_robot(robot).mass
    lost = 0.5 * mass * (res.impact_speed**2 - res.rebound_speed**2)
    assert -res.kinetic_change_J == pytest.approx(lost, rel=1e-9)
    assert res.peak_force_N > mass * 9.81


def test_rigid_contact_does_not_bounce():
    res = sole_drop("hansaram7", 0.01, contact="rigid")
    assert res.restitution == 0.0 and res.bounces == 0


def test_contact_params_are_checked():
    with pytest.raises(ParameterError, match="sole_dampratio"):
        ContactParams(sole_dampratio=1.5)
    with pytest.raises(ParameterError, match="contact"):
        SimOptions(contact="soft")
    import dataclasses

    with pytest.raises(ParameterError, match="sole_timeconst_s"):
        dataclasses.replace(get_robot("hansaram7"), contact=ContactParams(sole_timeconst_s=0.001))


@pytest.mark.parametrize("robot", ROBOTS)
def test_vectorised_contact_forces_with_the_compliant_contact(robot):
    sim = Simulator(robot, SimOptions(noise=False, contact="compliant"))
    sim.reset(settle_s=0.5)
    # standing still: the feet carry the weight (1 %: what is left of the settling sway)
    assert sim.contact_forces()[0].sum() == pytest.approx(sim.mass * 9.81, rel=0.01)
    q = sim.robot.standing_joint_angles()
    q[8] += 0.2  # lean the right hip: uneven loads
    for _ in range(10):
        sim.step(q)
    fz, cop = sim.contact_forces()
    fz_ref, cop_ref = sim._contact_forces_reference()
    assert sim.data.ncon > 0 and (sim.data.contact.dim == 4).all()
    np.testing.assert_allclose(fz, fz_ref, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(cop, cop_ref, rtol=1e-9, atol=1e-12)
