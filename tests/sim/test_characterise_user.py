"""``bipedlab robots characterise ROBOT.toml`` on the byo test robot (tests/robots/byo)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from bipedlab.cli import main
from bipedlab.sim.characterise import JOINT_TYPES, characterise

BYO = Path(__file__).resolve().parents[1] / "robots" / "byo" / "robot.toml"


@pytest.fixture(scope="module")
def result() -> dict:
    return characterise(str(BYO))


def test_keys_and_finite(result: dict) -> None:
    assert result["robot"] == "byo"
    assert result["drive"] == "ideal"
    assert result["contact"] == "mjcf"
    for k in ("joint_bandwidth_hz", "joint_rise_time_s", "joint_overshoot"):
        assert set(result[k]) == set(JOINT_TYPES)
        assert all(math.isfinite(v) for v in result[k].values()), (k, result[k])
    for k in (
        "body_vertical_freq_hz",
        "body_vertical_damping_ratio",
        "leg_stiffness_N_per_m",
        "friction_slip_ratio",
        "torsional_limit_Nm",
    ):
        assert math.isfinite(result[k]) and result[k] > 0, (k, result[k])
    for k in ("drop_restitution", "drop_peak_force_N", "drop_peak_force_per_weight"):
        assert set(result[k]) == {"5mm", "10mm", "20mm"}
        assert all(math.isfinite(v) for v in result[k].values()), (k, result[k])
    # a harder landing pushes harder: the peak force rises with the drop height
    f = result["drop_peak_force_N"]
    assert f["5mm"] < f["10mm"] < f["20mm"]
    # and exceeds the robot's weight (23 kg)
    assert result["drop_peak_force_per_weight"]["5mm"] > 1.0


def test_friction_matches_mjcf(result: dict) -> None:
    # robot.xml: sole and floor friction 1. MuJoCo's soft friction lets the loaded sole creep
    # faster than SLIP_SPEED somewhat below mu (measured 0.892 here; the built-in hansaram7
    # with rigid contact slips at 0.850 of its mu 1.0), so the slip ratio lies within 15 %
    # below mu and never above it by more than the 1 % step of the force ramp.
    mu = result["friction_mu"]
    assert mu == pytest.approx(1.0)
    assert 0.85 * mu <= result["friction_slip_ratio"] <= 1.01 * mu


def test_joint_steps_settle(result: dict) -> None:
    # kp 300 N m/rad on every leg joint: a hip carrying the hanging leg is a lightly damped
    # ~3-5 Hz loop, the ankle (light foot) a faster one; each step ends at the reference
    # (the final value is normalised), so the bandwidth lies between 1 and 100 Hz
    for j, bw in result["joint_bandwidth_hz"].items():
        assert 1.0 < bw < 100.0, (j, bw)


def test_cli_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["robots", "characterise", str(BYO), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["robot"] == "byo" and "friction_slip_ratio" in out


def test_cli_geared_refused(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["robots", "characterise", str(BYO), "--drive", "geared"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--drive" in err and "robot file" in err and "\n" not in err
