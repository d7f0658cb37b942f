"""Closed-loop walking of the test robot tests/robots/byo through its robot file."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

BYO = Path(__file__).parents[1] / "robots" / "byo" / "robot.toml"


def test_byo_walks_twenty_steps_from_the_cli() -> None:
    """``bipedlab walk --robot ROBOT.toml --steps 20 --json`` (issue 13's "Done when")."""
    out = subprocess.run(
        [sys.executable, "-m", "bipedlab.cli", "walk", "--robot", str(BYO), "--steps", "20"]
        + ["--json"],
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
    )
    s = json.loads(out.stdout.strip().splitlines()[-1])
    for key in ("fell", "steps_done", "zmp_inside_ratio", "realtime_factor"):
        assert key in s
    assert s["robot"] == "byo"
    assert not s["fell"]
    assert s["steps_done"] == 20
    # the measured ZMP stays in the support polygon (1.0 measured; the bound leaves 5 % of the
    # loaded samples for touchdown transients, where the CoP jumps between soles)
    assert s["zmp_inside_ratio"] > 0.95
    # it goes forward: 20 steps of 10 % of the 0.645 m leg = 1.29 m planned (1.50 m measured:
    # the footholds drift ahead of the plan; at least half the plan is required)
    assert s["distance_m"] > 0.5 * 20 * 0.1 * 0.645


def test_hansaram7_exported_walks_like_the_built_in(tmp_path: Path) -> None:
    """The built-in hansaram7 written out as MJCF + robot file and walked through the user-robot
    path gives the built-in path's walk metrics, within the differences of the two paths.

    The paths are not the same code: the user path reads F/T sensors at the sole points (the
    built-in one ideal FSRs at the sole corners, low-passed 10 ms), solves the legs with the
    numerical IK, and adds the load feed-forward and the attitude hold of user robots. Measured
    (noise off, 20 steps): distance 0.771 vs 0.764 m, ZMP inside 1.0 vs 0.9991, tracking RMS
    16.1 vs 18.6 mm.
    """
    from bipedlab.robots import get_robot
    from bipedlab.robots._export import export_robot_file
    from bipedlab.sim import SimOptions, walk

    path = export_robot_file(get_robot("hansaram7"), tmp_path)
    opts = SimOptions(noise=False)
    a = walk("hansaram7", steps=20, options=opts).summary()
    b = walk(path, steps=20, options=opts).summary()
    assert a["fell"] is b["fell"] is False
    assert a["steps_done"] == b["steps_done"] == 20
    # the same gait (seed 000's, chosen by the name in the robot file): distance within 2 cm
    # of the 0.77 m (the sensor models and feed-forwards differ; measured 7 mm)
    assert abs(a["distance_m"] - b["distance_m"]) < 0.02
    # ZMP inside the support polygon at >= 99 % of the loaded samples on both paths
    assert a["zmp_inside_ratio"] >= 0.99 and b["zmp_inside_ratio"] >= 0.99
    # ZMP tracking within 5 mm of each other (16.1 vs 18.6 mm measured)
    assert abs(a["zmp_tracking_rms_m"] - b["zmp_tracking_rms_m"]) < 0.005
