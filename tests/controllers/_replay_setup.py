"""Shared by test_replay.py and its MuJoCo-free subprocess: build a controller from the pure
packages only, and replay recorded observations through it.

Run as a script (``python _replay_setup.py LOG.npz OUT.npz``) it loads the recorded
observations, builds a fresh controller, feeds them in a plain loop and writes the commands;
it exits with status 3 if MuJoCo or bipedlab.sim got imported on the way.
"""

from __future__ import annotations

import sys

import numpy as np

from bipedlab.controllers import (
    Controller,
    LandingWalker,
    Observation,
    RunningController,
    WalkingController,
    build_pattern,
    make_stabilizer,
)
from bipedlab.experiments._running_realism import RunningRealism, pattern_model, sim_robot
from bipedlab.experiments._running_trial import closed_loop_settings
from bipedlab.patterns import FootstepPlan, SwingProfile, preview_pattern
from bipedlab.patterns.running import RunningPatternParams
from bipedlab.robots import get_robot, pattern_com_height

ROBOT = "hansaram7"
N_STEPS = 2
#: running: supports of seed 001's pattern on the experiment's simulated HRP-2LR
N_SUPPORTS = 3
OBS_FIELDS = ("q", "dq", "accel", "gyro", "foot_force", "foot_torque", "fsr", "ft_force")
OBS_FIELDS += ("ft_torque",)


def build(kind: str, *, mass_kg: float = 0.0, offsets: np.ndarray | None = None) -> Controller:
    """``kind`` ``"walking"``: the walking controller on seed 000's gait (N_STEPS steps);
    ``"popc"``: the landing loop with PO/PC on the same walker, hidden offsets ``offsets``;
    ``"running"``: ``bipedlab reproduce running``'s closed loop (seed 001's stabiliser with
    the experiment's additions) on N_SUPPORTS supports."""
    if kind == "running":
        return running_controller()
    robot = get_robot(ROBOT)
    plan = FootstepPlan.from_seed000(n_steps=N_STEPS)
    pat = preview_pattern(
        plan, pattern_com_height(robot), robot.control_period, swing=SwingProfile.from_seed000()
    )
    walker = WalkingController(robot, pat)
    if kind == "walking":
        return walker
    return LandingWalker(walker, kind, offsets=offsets, mass_kg=mass_kg)


def running_controller() -> RunningController:
    real = RunningRealism()
    robot = sim_robot(real)
    pp = RunningPatternParams.from_seed001(n_steps=N_SUPPORTS)
    pat = build_pattern(pp, pattern_model(robot, real))
    flags, kw = closed_loop_settings(robot, pat)
    return RunningController(robot, pat, make_stabilizer(robot, pat, **flags), **kw)


def pattern_length(ctl: Controller) -> int:
    w = ctl.walker if isinstance(ctl, LandingWalker) else ctl
    assert isinstance(w, WalkingController)
    return w.n


def pack_observations(obs: list[Observation]) -> dict[str, np.ndarray]:
    """Stack recorded observations into arrays (absent optional fields are left out)."""
    out = {"t": np.array([o.t for o in obs])}
    for f in OBS_FIELDS:
        vals = [getattr(o, f) for o in obs]
        if vals[0] is not None:
            out[f"obs_{f}"] = np.stack([np.array(v, dtype=float) for v in vals])
    return out


def unpack_observations(data: dict[str, np.ndarray]) -> list[Observation]:
    n = len(data["t"])
    cols = {f: data.get(f"obs_{f}") for f in OBS_FIELDS}
    return [
        Observation(
            t=float(data["t"][k]),
            **{f: (None if c is None else c[k].copy()) for f, c in cols.items()},
        )
        for k in range(n)
    ]


def replay(ctl: Controller, obs: list[Observation]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """A plain loop: reset, then one ``step`` per recorded observation."""
    ctl.reset()
    qs, refs = [], []
    for o in obs:
        cmd = ctl.step(o)
        qs.append(np.array(cmd.q, dtype=float))
        refs.append(cmd.ref)
    return np.stack(qs), stack_refs(refs)


def stack_refs(refs: list[dict[str, np.ndarray | float]]) -> dict[str, np.ndarray]:
    return {
        k: np.stack([np.atleast_1d(np.asarray(r[k], dtype=float)) for r in refs]) for k in refs[0]
    }


def main(log_path: str, out_path: str) -> int:
    with np.load(log_path) as z:
        data = {k: z[k] for k in z.files}
    kind = str(data["kind"])
    offsets = data["offsets"] if kind == "popc" else None
    ctl = build(kind, mass_kg=float(data["mass_kg"]), offsets=offsets)
    q, refs = replay(ctl, unpack_observations(data))
    np.savez(out_path, q=q, **{f"ref_{k}": v for k, v in refs.items()})
    if "mujoco" in sys.modules or "bipedlab.sim" in sys.modules:
        print("mujoco or bipedlab.sim imported during the replay", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1], sys.argv[2]))
