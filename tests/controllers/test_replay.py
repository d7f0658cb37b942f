"""The same controller object runs in the simulator and in a plain loop fed with recorded sensor
data (issue 9), for the walking controller, the seed 000 landing loop with PO/PC and the seed 001
running stabiliser: a closed loop in MuJoCo is logged (every tick's Observation and JointCommand),
then a fresh controller, built in a separate Python process that never imports MuJoCo or
bipedlab.sim, replays the logged observations and must reproduce the logged commands.

Tolerance: none - the commands must be bit-identical (``np.array_equal``). The controller is
deterministic (no clock, no randomness) and the replay performs the same floating-point
operations on the same inputs in the same order, so any difference is a real dependence on
something other than the observations (hidden simulator state, global state, ordering).
"""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import _replay_setup as rs
import numpy as np
import pytest

from bipedlab.controllers import Controller, WalkingController

HERE = Path(__file__).resolve().parent


def test_controllers_package_does_not_import_mujoco_or_sim() -> None:
    code = (
        "import sys, bipedlab.controllers; "
        "print('mujoco' in sys.modules, 'bipedlab.sim' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def _record(kind: str, tmp_path: Path) -> tuple[Path, np.ndarray, dict[str, np.ndarray]]:
    """Run the closed loop in MuJoCo (sensor noise on, seeded) and save what the controller
    saw; return the saved file and the commands it gave."""
    from bipedlab.experiments._landing_scenario import ground_error_offsets
    from bipedlab.sim import SimOptions, Simulator

    if kind == "running":
        return _record_running(tmp_path)
    sim = Simulator(rs.ROBOT, SimOptions(noise=True, seed=11))
    offsets = None
    walker = rs.build("walking")
    assert isinstance(walker, WalkingController)
    if kind == "popc":
        # a 4 mm early landing (ground higher than planned) on every step: the PO/PC acts
        offsets = ground_error_offsets(walker.pattern.plan, walker.pattern.t, 0.004)
    ctl = rs.build(kind, mass_kg=sim.mass, offsets=offsets)
    obs = sim.reset(ctl.initial_q(), settle_s=0.5, base_xy=walker.initial_base_xy)
    ctl.reset()
    seen, qs, refs = [], [], []
    for _ in range(rs.pattern_length(ctl)):
        seen.append(copy.deepcopy(obs))
        cmd = ctl.step(obs)
        qs.append(np.array(cmd.q, dtype=float))
        refs.append(copy.deepcopy(cmd.ref))
        obs = sim.step(cmd.q)
    assert not sim.fell()
    path = tmp_path / f"{kind}_log.npz"
    extra = {} if offsets is None else {"offsets": offsets}
    np.savez(path, kind=kind, mass_kg=sim.mass, **rs.pack_observations(seen), **extra)
    return path, np.stack(qs), rs.stack_refs(refs)


def _record_running(tmp_path: Path) -> tuple[Path, np.ndarray, dict[str, np.ndarray]]:
    """The running closed loop (sensor noise and servo lag on, as the experiment) in MuJoCo."""
    from bipedlab.experiments._running_trial import SETTLE_S
    from bipedlab.sim import SimOptions, Simulator

    ctl = rs.running_controller()
    real = rs.RunningRealism()
    sim = Simulator(ctl.robot, SimOptions(noise=True, seed=5, servo_delay_s=real.servo_delay_s))
    pat = ctl.pattern
    obs = sim.reset(ctl.initial_q(), settle_s=SETTLE_S, base_xy=tuple(pat.body_pos[0, :2]))
    ctl.reset()
    seen, qs = [], []
    while ctl.k < len(pat):
        seen.append(copy.deepcopy(obs))
        cmd = ctl.step(obs)
        qs.append(np.array(cmd.q, dtype=float))
        obs = sim.step(cmd.q)
        assert not sim.fell()
    path = tmp_path / "running_log.npz"
    np.savez(path, kind="running", mass_kg=sim.mass, **rs.pack_observations(seen))
    return path, np.stack(qs), {}


@pytest.mark.parametrize("kind", ["walking", "popc", "running"])
def test_replay_without_mujoco_reproduces_the_logged_commands(kind: str, tmp_path: Path) -> None:
    # the controllers fulfil the Controller protocol (reset, initial_q, step)
    assert isinstance(rs.build(kind, mass_kg=5.3, offsets=None), Controller)
    log, q_logged, refs_logged = _record(kind, tmp_path)
    out = tmp_path / f"{kind}_replay.npz"
    res = subprocess.run(
        [sys.executable, str(HERE / "_replay_setup.py"), str(log), str(out)],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    with np.load(out) as z:
        q_replay = z["q"]
        refs_replay = {k[4:]: z[k] for k in z.files if k.startswith("ref_")}
    assert q_replay.shape == q_logged.shape
    assert np.array_equal(q_replay, q_logged)
    assert set(refs_replay) == set(refs_logged)
    for k, v in refs_logged.items():
        assert np.array_equal(refs_replay[k], v, equal_nan=True), k
    if kind == "popc":
        # the landing controller really acted in the logged run (else the test shows little)
        assert np.nanmax(refs_logged["lc_dz_pc"]) > 0.0
