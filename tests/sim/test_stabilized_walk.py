"""The simulator's fast paths against their references, the run log's layout, and the walking
stabiliser in closed loop (bipedlab.control.walking through bipedlab.sim.WalkingController)."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab.controllers import WalkingControllerParams, robot_stiffness
from bipedlab.robots import get_robot
from bipedlab.sim import SimOptions, Simulator, walk


@pytest.mark.parametrize("name", ["hansaram7", "hrp2lr"])
def test_vectorised_contact_forces_equal_mj_contact_force(name):
    """Pyramid-edge decoding of efc_force equals mj_contactForce contact by contact, standing
    and while the feet rock (roll commands) so that contacts come and go."""
    sim = Simulator(name, SimOptions(noise=False))
    sim.reset(settle_s=0.1)
    q0 = sim.robot.standing_joint_angles()
    roll = np.zeros(12)
    roll[[1, 5, 7, 11]] = 1.0
    worst = 0.0
    seen = set()
    for k in range(200):
        sim.step(q0 + 0.04 * np.sin(0.08 * k) * roll)
        fz, cop = sim.contact_forces()
        fz_ref, cop_ref = sim._contact_forces_reference()
        seen.add(sim.data.ncon)
        worst = max(worst, float(np.abs(fz - fz_ref).max()))
        if np.all(np.isfinite(cop_ref)):
            worst = max(worst, float(np.abs(cop - cop_ref).max()))
    # same sums of the same products in another order: rounding only (1e-9 N / m)
    assert worst < 1e-9
    assert len(seen) > 1  # the contact set changed during the test


def test_log_layout_is_fixed_by_the_first_row():
    from bipedlab._errors import ParameterError
    from bipedlab.sim import RunLog

    sim = Simulator("hansaram7", SimOptions(noise=False))
    obs = sim.reset()
    log = RunLog(sim.robot.joint_names, capacity=1)
    q = sim.robot.standing_joint_angles()
    log.append(obs, q, {"zmp_des": np.array([0.1, 0.2]), "x": 3.0}, sim.true_state())
    obs = sim.step(q)
    log.append(obs, q + 0.1, {"zmp_des": np.array([0.3, 0.4]), "x": 4.0}, sim.true_state())
    df = log.to_frame()
    assert len(df) == 2  # grew past the capacity
    assert df["zmp_des_y"].tolist() == [0.2, 0.4] and df["x"].tolist() == [3.0, 4.0]
    assert df["q_cmd_left_knee_pitch"].iat[1] == pytest.approx(q[3] + 0.1, abs=0.0)
    assert df["t"].iat[1] == pytest.approx(sim.control_period, rel=1e-12)
    with pytest.raises(ParameterError, match="row"):
        log.append(obs, q, {"zmp_des": np.zeros(3), "x": 0.0}, sim.true_state())


def test_gain_design_reads_the_description():
    """Stiffness numbers of the design from the robots' servos and bushing (docs/robots.md)."""
    k_ankle, k_rock = robot_stiffness(get_robot("hrp2lr"))
    # ankle servo 8000 in series with the 2e4 N m/rad bushing; hip roll, ankle roll, bushing
    assert k_ankle == pytest.approx(1 / (1 / 8000 + 1 / 2e4), rel=1e-12)
    assert k_rock == pytest.approx(1 / (2 / 8000 + 1 / 2e4), rel=1e-12)
    p = WalkingControllerParams.for_robot(get_robot("hansaram7")).stabilizer
    assert p.foot_damping == pytest.approx(600.0 * 0.05, rel=1e-12)  # K_c T_tau
    assert p.k_zmp > 0 and p.k_dcm == pytest.approx(p.omega, rel=1e-12)


def test_hrp2lr_short_walk_zmp_inside_with_feedback_not_without():
    """hrp2lr, 3 steps: with the stabiliser the measured ZMP stays inside the support polygon
    with a margin; open-loop playback lets it reach the sole edges (docs/robots.md: 88-90 %
    inside). Margin 5 mm: the 6-step run kept 15 mm, the open loop went 4.7 mm outside."""
    robot = get_robot("hrp2lr")
    fb = walk(robot, steps=3)
    assert not fb.fell and fb.zmp_inside_ratio == 1.0 and fb.zmp_min_margin_m > 0.005
    ol = walk(robot, steps=3, params=WalkingControllerParams.open_loop(robot))
    assert ol.zmp_inside_ratio < 0.99


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hansaram7", "hrp2lr"])
def test_twenty_steps_zmp_inside(name):
    res = walk(name, steps=20)
    assert not res.fell and res.steps_done == 20
    # issue 3 / this task: hrp2lr >= 99 %, hansaram7 >= 99.5 % of the samples inside
    assert res.zmp_inside_ratio >= (0.995 if name == "hansaram7" else 0.99)
