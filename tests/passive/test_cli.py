"""The `bipedlab passive` command line contract (JSON fields, errors, exit statuses)."""

from __future__ import annotations

import json

import pytest

from bipedlab.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_gait_json_contract(capsys):
    code, out, _ = run(capsys, "passive", "gait", "simplest", "--json")
    assert code == 0
    d = json.loads(out)
    for key in (
        "model",
        "params",
        "slope_rad",
        "state",
        "period_s",
        "step_length_m",
        "multipliers",
        "stable",
    ):
        assert key in d
    assert d["time_unit"] == "sqrt(l/g)"
    assert d["state"]["names"] == ["th", "phi", "thd", "phid"]
    assert len(d["multipliers"]) == 4 and all(len(m) == 2 for m in d["multipliers"])
    assert d["stable"] is True
    assert d["state"]["values"][0] == pytest.approx(0.2003109, abs=1e-6)


def test_gait_of_named_parameter_set_with_overrides(capsys):
    code, out, _ = run(
        capsys, "passive", "gait", "kneed:seed002", "--slope", "0.04", "--set", "m_h=4.0", "--json"
    )
    assert code == 0
    d = json.loads(out)
    assert d["slope_rad"] == 0.04 and d["params"]["m_h"] == 4.0


def test_simulate_json(capsys):
    code, out, _ = run(capsys, "passive", "simulate", "compass", "--strides", "3", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["status"] == "walking" and d["strides_completed"] == 3


def test_simulate_reports_a_fall_as_a_status(capsys):
    code, out, _ = run(
        capsys,
        "passive",
        "simulate",
        "compass",
        "--state",
        "0.2,-0.3048,0.5,0.0",
        "--strides",
        "5",
        "--json",
    )
    assert code == 0
    d = json.loads(out)
    assert d["status"] in ("fell_backward", "fell_forward") and d["strides_completed"] < 5


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["passive", "gait", "nosuch"], "unknown model 'nosuch'"),
        (["passive", "gait", "compass", "--set", "m=-1"], "m: expected in (0, 1e+06] kg"),
        # issue 14: huge masses were a ZeroDivisionError traceback; now a parameter range
        (["passive", "gait", "compass", "--set", "m_h=1e18"], "m_h: expected in (0, 1e+06] kg"),
        (["passive", "gait", "compass", "--set", "m_h=1e300"], "m_h"),
        (["passive", "gait", "compass", "--set", "m_h=1e5", "--set", "m=1e-3"], "mass ratio"),
        # issue 14: a state far outside the physical range is rejected before integrating
        (
            ["passive", "simulate", "simplest", "--state=-1e15,1e15,1e6,-1e3", "--strides", "5"],
            "state",
        ),
        (["passive", "gait", "compass", "--set", "bogus=1"], "bogus"),
        (["passive", "gait", "compass", "--slope", "1.6"], "slope: expected in [0, 1.5708)"),
        (["passive", "gait", "compass", "--slope", "-0.1"], "slope"),
        (["passive", "simulate", "compass", "--state", "1,2", "--strides", "2"], "--state"),
        (["passive", "simulate", "compass", "--state", "a,b,c,d", "--strides", "2"], "--state"),
        (["passive", "simulate", "compass", "--strides", "0"], "strides"),
        (
            ["passive", "continue", "simplest", "--param", "nope", "--from", "0", "--to", "1"],
            "param",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0]
    assert "Traceback" not in err


def test_models_list(capsys):
    code, out, _ = run(capsys, "passive", "models", "--json")
    names = [m["name"] for m in json.loads(out)]
    assert {"rimless", "simplest", "compass", "kneed", "kneed:seed002"} <= set(names)


def test_gait_out_writes_figures(tmp_path, capsys):
    code, _, _ = run(capsys, "passive", "gait", "compass", "--out", str(tmp_path))
    assert code == 0
    for f in (
        "angles.png",
        "rates.png",
        "limit_cycle.png",
        "energy.png",
        "trajectory.csv",
        "gait.json",
    ):
        assert (tmp_path / f).stat().st_size > 0


def test_continue_and_basin_and_animate(tmp_path, capsys):
    code, out, _ = run(
        capsys,
        "passive",
        "continue",
        "simplest",
        "--param",
        "slope",
        "--from",
        "0.012",
        "--to",
        "0.016",
        "--steps",
        "8",
        "--json",
        "--out",
        str(tmp_path / "c"),
    )
    assert code == 0
    assert json.loads(out)["bifurcations"][0]["kind"] == "period_doubling"
    code, out, _ = run(
        capsys,
        "passive",
        "basin",
        "compass",
        "--n",
        "12",
        "--workers",
        "1",
        "--json",
        "--out",
        str(tmp_path / "b"),
    )
    assert code == 0
    d = json.loads(out)
    assert 0.0 < d["fraction_converged"] < 1.0
    assert (tmp_path / "b" / "basin.png").exists()
    import pandas as pd

    cells = pd.read_csv(tmp_path / "b" / "basin.csv")
    assert len(cells) == 144 and set(cells["outcome"]) >= {"converged"}
    code, out, _ = run(
        capsys, "passive", "animate", "compass", "--strides", "1", "--out", str(tmp_path), "--json"
    )
    assert code == 0 and (tmp_path / "compass.gif").stat().st_size > 1000
