"""Per-task time limits: a task past ``timeout_s`` is recorded as ``timeout``; nothing hangs."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from bipedlab import ConfigError
from bipedlab.parallel import hard_limit_s, run_task
from bipedlab.sweep import load_results, parse_sweep_config, register_task, run_sweep

SRC = Path(__file__).resolve().parents[2] / "src"


def _sweep(sleeps: list[float], timeout_s: float, task: str = "toy") -> dict:
    return {
        "task": task,
        "timeout_s": timeout_s,
        "design": {"kind": "list", "points": [{"sleep": s} for s in sleeps]},
    }


def stuck_in_c(params: dict, seed: int) -> dict:
    """For ``i == 1``: stays inside one C call (no Python instruction, so no signal handler and
    no other Python thread of the process runs) for hours; else returns at once."""
    if params.get("i") == 1:
        sum(range(10**14))
    return {"status": "ok"}


register_task("test_stuck_in_c", stuck_in_c, params=None, replace=True)


def test_timeout_setting_is_checked():
    for bad in (0, -1.0, True, "1 s", 1e9):
        with pytest.raises(ConfigError) as info:
            parse_sweep_config(_sweep([0.0], bad))
        assert info.value.field == "timeout_s"
    assert parse_sweep_config({**_sweep([0.0], 1), "timeout_s": 1}).timeout_s == 1
    cfg = parse_sweep_config({"task": "toy", "design": {"kind": "list", "points": [{"x": 1.0}]}})
    assert cfg.timeout_s == 3600.0  # the documented default


def test_run_task_in_process_stops_a_sleeping_task():
    t0 = time.perf_counter()
    from bipedlab.sweep import get_task

    row = run_task(get_task("toy"), ("t", {"sleep": 60.0}, 0, 0), timeout_s=0.3)
    assert row["status"] == "timeout" and row["message"] == "timed out after 0.3 s"
    assert time.perf_counter() - t0 < 5.0  # interrupted at 0.3 s, not after 60 s
    ok = run_task(get_task("toy"), ("t", {"sleep": 0.01}, 0, 0), timeout_s=5.0)
    assert ok["status"] == "ok"


@pytest.mark.parametrize("executor", ["local", "dask"])
def test_a_sleeping_task_times_out_and_the_others_finish(executor, tmp_path):
    t0 = time.perf_counter()
    s = run_sweep(
        _sweep([0.0, 8e4, 0.01], 1.0),
        out=tmp_path / executor,
        executor=executor,
        workers=2,
        progress=False,
    )
    assert time.perf_counter() - t0 < 60.0  # a day-long sleep did not hang the sweep
    df = load_results(tmp_path / executor).set_index("param.sleep")
    assert df.loc[8e4, "status"] == "timeout"
    assert df.loc[8e4, "message"] == "timed out after 1 s"
    assert (df.drop(index=8e4)["status"] == "ok").all()
    assert s.timed_out == 1 and s.failed == 1 and s.failed_recorded == 1


@pytest.mark.parametrize("executor", ["local", "dask"])
def test_a_task_stuck_in_compiled_code_is_ended_at_the_hard_limit(executor, tmp_path):
    t0 = time.perf_counter()
    run_sweep(
        {
            "task": "test_stuck_in_c",
            "timeout_s": 0.5,
            "design": {"kind": "list", "points": [{"i": 0}, {"i": 1}, {"i": 2}]},
        },
        out=tmp_path / "stuck",
        executor=executor,
        workers=2,
        progress=False,
    )
    wall = time.perf_counter() - t0
    df = load_results(tmp_path / "stuck").set_index("param.i")
    assert df.loc[1, "status"] == "timeout", df.loc[1, "message"]
    assert df.loc[1, "message"].startswith("timed out after 0.5 s")
    assert (df.loc[[0, 2], "status"] == "ok").all()  # the others are not blamed
    # ended at the hard limit (2.55 s), twice at most (once with others, once alone), plus the
    # start of the pool or cluster and its restart (generous: a shared 2-core machine)
    assert wall < 2 * hard_limit_s(0.5) + 30.0


def test_cli_sleep_1e9_with_a_limit_does_not_hang_and_exits_non_zero(tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text(
        'task = "toy"\ntimeout_s = 1\n[design]\nkind = "list"\n'
        "points = [{ sleep = 86400.0 }, { sleep = 0.0 }]\n"
    )
    r = subprocess.run(
        [sys.executable, "-m", "bipedlab.cli", "sweep", str(sweep), "--no-progress"]
        + ["--out", str(tmp_path / "out"), "--workers", "1"],
        capture_output=True,
        text=True,
        timeout=120,
        env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin"},
    )
    assert r.returncode == 1, r.stderr
    assert "1 of 2 tasks failed (0 error, 1 timeout)" in r.stderr
    # and sleep = 1e9 itself is out of the toy task's declared range: a config error, exit 2
    sweep.write_text(
        'task = "toy"\n[fixed]\nsleep = 1e9\n[design]\nkind = "list"\npoints = [{x = 0.0}]\n'
    )
    r = subprocess.run(
        [sys.executable, "-m", "bipedlab.cli", "sweep", str(sweep), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=120,
        env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin"},
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "fixed.sleep" in r.stderr, r.stderr
