"""Sweep children die with their driver: ``kill -9`` of ``bipedlab sweep`` leaves no process.

A real driver (``python -m bipedlab.cli sweep``) runs a slow toy sweep; it is killed with SIGKILL
at a moment of its start-up (0.2 - 1.6 s after its start: importing, starting the resource
tracker and the fork server, forking the workers, running the first tasks). Every process of the
run carries a marker in its environment (children inherit it), so the test finds them all, also
those started just before the kill and orphaned by it; none may be alive 5 s after the kill.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

psutil = pytest.importorskip("psutil")

SRC = Path(__file__).resolve().parents[2] / "src"
#: How long the run's processes may take to go after the driver's death [s] (issue 14).
GRACE_S = 5.0

SLOW_SWEEP = """
task = "toy"
[fixed]
sleep = 0.3
[design]
kind = "grid"
[design.params]
x = { start = 0.0, stop = 1.0, num = 40 }
"""


def _processes(marker: str) -> list:
    found = []
    for p in psutil.process_iter():
        try:
            if p.environ().get("BIPEDLAB_LIFELINE_TEST") == marker and p.status() not in (
                psutil.STATUS_ZOMBIE,
                psutil.STATUS_DEAD,
            ):
                found.append(p)
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            pass
    return found


def _kill_driver_at(
    delay_s: float, tmp_path: Path, *extra: str, cmd: list[str] | None = None
) -> tuple[int, list[str]]:
    """Start a sweep, SIGKILL its driver after ``delay_s``; (processes seen, survivors)."""
    marker = uuid.uuid4().hex
    sweep = tmp_path / "slow.toml"
    sweep.write_text(SLOW_SWEEP)
    env = dict(os.environ, PYTHONPATH=str(SRC), BIPEDLAB_LIFELINE_TEST=marker)
    if cmd is None:
        cmd = [sys.executable, "-m", "bipedlab.cli", "sweep", str(sweep), "--no-progress"]
        cmd += ["--out", str(tmp_path / f"out-{marker}"), "--workers", "2", *extra]
    driver = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(delay_s)
        seen = len(_processes(marker))
    finally:
        os.kill(driver.pid, signal.SIGKILL)
        driver.wait()
    deadline = time.monotonic() + GRACE_S
    left = _processes(marker)
    while left and time.monotonic() < deadline:
        time.sleep(0.1)
        left = _processes(marker)
    survivors = []
    for p in left:
        try:
            survivors.append(f"{p.pid}: {' '.join(p.cmdline())[:120]}")
            p.kill()  # do not leave them running
        except psutil.NoSuchProcess:
            pass
    return seen, survivors


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="kill -9 test needs Linux /proc")
@pytest.mark.parametrize("delay_s", [0.5, 1.0, 1.5])
def test_no_orphan_after_kill9_of_a_local_sweep(delay_s, tmp_path):
    seen, survivors = _kill_driver_at(delay_s, tmp_path)
    assert seen >= 1
    assert not survivors, survivors


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="kill -9 test needs Linux /proc")
def test_no_orphan_after_kill9_of_a_dask_sweep(tmp_path):
    seen, survivors = _kill_driver_at(2.0, tmp_path, "--executor", "dask")
    assert seen >= 1
    assert not survivors, survivors


STUCK_DRIVER = """
import sys
sys.path.insert(0, {tmp!r})
from bipedlab.sweep import register_task, run_sweep
from stuck_task import stuck
register_task("stuck", stuck)
run_sweep({{"task": "stuck", "design": {{"kind": "list", "points": [{{"i": 0}}, {{"i": 1}}]}}}},
          out={out!r}, workers=2, progress=False)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="kill -9 test needs Linux /proc")
def test_no_orphan_when_the_workers_are_stuck_in_compiled_code(tmp_path):
    """A worker inside one long C call holds the GIL: no Python thread of it can run, so only the
    kernel's parent-death signals (driver -> fork server -> worker) can end it."""
    (tmp_path / "stuck_task.py").write_text(
        "def stuck(params, seed):\n    sum(range(10**14))\n    return {'status': 'ok'}\n"
    )
    code = STUCK_DRIVER.format(tmp=str(tmp_path), out=str(tmp_path / "out"))
    seen, survivors = _kill_driver_at(4.0, tmp_path, cmd=[sys.executable, "-c", code])
    assert seen >= 4  # driver, resource tracker, fork server, workers
    assert not survivors, survivors


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="kill -9 test needs Linux /proc")
@pytest.mark.parametrize("executor", ["local", "dask"])
def test_no_orphan_after_kill9_ten_moments_of_start_up(executor, tmp_path):
    """Issue 14's check: 10 of 10 kills between 0.2 and 1.6 s after the start leave nothing."""
    bad = {}
    for i in range(10):
        delay = 0.2 + 1.4 * i / 9
        _, survivors = _kill_driver_at(delay, tmp_path, "--executor", executor)
        if survivors:
            bad[delay] = survivors
    assert not bad, bad
