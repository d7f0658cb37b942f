"""Closed-loop walking, attitude estimation during walking, the CLI commands."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from bipedlab.cli import main
from bipedlab.controllers import JointCommand, WalkingController
from bipedlab.estimation import AttitudeKalman, AttitudeKalmanParams
from bipedlab.robots import get_robot
from bipedlab.sim import SimOptions, Simulator, run_closed_loop, walk
from bipedlab.sim._walk import gait_for, pattern_com_height


@pytest.mark.parametrize("name", ["hansaram7", "hrp2lr"])
def test_short_walk_does_not_fall(name, tmp_path):
    res = walk(name, steps=3, out_dir=tmp_path)
    s = res.summary()
    assert not res.fell and s["steps_done"] == 3
    plan, _ = gait_for(get_robot(name), 3)
    # the CoM goes from the midpoint of the first footholds to that of the last two:
    # (3 - 0.5) step lengths; 5 mm covers the CoM's residual motion after the 1 s end phase
    assert s["distance_m"] == pytest.approx(2.5 * plan.step_length, abs=0.005)
    import pandas as pd

    df = pd.read_parquet(tmp_path / "log.parquet")
    assert {"t", "q_cmd_left_knee_pitch", "zmp_ref_x", "true_com_x", "zmp_model_y"} <= set(df)
    for f in ("zmp.png", "foot_forces.png", "com.png", "foot_height.png"):
        assert (tmp_path / f).stat().st_size > 1000


def test_hansaram7_short_walk_zmp_inside_support_polygon():
    # seed 000 gait, 3 steps: measured ZMP inside the support polygon at every loaded sample
    res = walk("hansaram7", steps=3)
    assert res.zmp_inside_ratio == 1.0


def test_kalman_attitude_tracks_truth_while_walking():
    """AttitudeKalman (seed 001) on the simulated IMU of HRP-2LR, with sensor noise, during
    three walking steps: roll and pitch within 1 degree of the true body attitude (issue 3)."""
    sim = Simulator("hrp2lr", SimOptions(noise=True, seed=7))
    plan, swing = gait_for(sim.robot, 3)
    from bipedlab.patterns import preview_pattern

    pat = preview_pattern(plan, pattern_com_height(sim.robot), sim.control_period, swing=swing)
    ctl = WalkingController(sim.robot, pat)
    obs = sim.reset(ctl.initial_q(), settle_s=0.3, base_xy=ctl.initial_base_xy)
    ctl.reset()
    # The gyros (0.005 rad/s noise, no bias in the simulator) are trusted over the
    # accelerometer, whose gravity reading the walking sway tilts by ~1 degree: the tilt
    # read from the accelerometer gets a 1 rad per-tick standard deviation, the bias prior
    # 0.005 rad/s (the gyro noise level).
    kf = AttitudeKalman(AttitudeKalmanParams(accel_angle_noise=1.0, initial_bias_std=0.005))
    kf.reset()
    errs = []
    for _ in range(len(pat.t)):
        obs = sim.step(ctl.step(obs).q)
        roll, pitch = kf.step(obs.gyro, obs.accel, sim.control_period)
        true = sim.true_state().base_rpy
        errs.append([roll - true[0], pitch - true[1]])
    errs = np.abs(np.array(errs))
    assert not sim.fell()
    assert errs.max() < np.deg2rad(1.0)


def test_run_closed_loop_reports_a_fall_as_status():
    sim = Simulator("hansaram7", SimOptions(noise=False))
    sim.reset()
    q = sim.robot.standing_joint_angles()
    q[2] = q[8] = -1.5  # fold both hips: the robot topples
    res = run_closed_loop(sim, lambda_controller(q), 600)
    assert res.status.value == "fell"


class lambda_controller:  # noqa: N801 - tiny test helper
    def __init__(self, q):
        self.q = q

    def reset(self):
        pass

    def initial_q(self):
        return self.q.copy()

    def step(self, obs):
        return JointCommand(q=self.q)


def test_cli_robots_json(capsys):
    assert main(["robots", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    by = {r["name"]: r for r in rows}
    assert by["hansaram7"]["mass_kg"] == pytest.approx(5.3)
    assert by["hrp2lr"]["height_m"] == pytest.approx(1.27)
    assert all({"name", "mass_kg", "height_m", "dof", "sensors"} <= set(r) for r in rows)


def test_cli_walk_json(capsys):
    assert main(["walk", "--robot", "hansaram7", "--steps", "1", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert {
        "robot",
        "steps_planned",
        "steps_done",
        "fell",
        "distance_m",
        "zmp_inside_ratio",
        "realtime_factor",
    } <= set(s)
    assert s["steps_planned"] == 1 and s["fell"] is False


def test_cli_unknown_robot_is_one_line_exit_2(capsys):
    assert main(["walk", "--robot", "asimo"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "hansaram7" in err


def test_video_without_gl_backend_says_why(tmp_path):
    # an invalid backend name makes every renderer fail: the run must complete anyway
    code = (
        "import os; os.environ['MUJOCO_GL']='osmesa';"
        "from bipedlab.cli import main;"
        f"raise SystemExit(main(['walk','--robot','hansaram7','--steps','1','--video',"
        f"'--out',{str(tmp_path)!r}]))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0
    if (tmp_path / "walk.mp4").exists():
        pytest.skip("OSMesa is installed here, so video works")
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("no video")]
    assert len(lines) == 1 and "MUJOCO_GL" in lines[0]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hansaram7", "hrp2lr"])
def test_twenty_steps(name):
    res = walk(name, steps=20)
    assert not res.fell and res.steps_done == 20
    if name == "hansaram7":
        assert res.zmp_inside_ratio == 1.0
