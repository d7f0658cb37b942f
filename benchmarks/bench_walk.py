"""Closed-loop walking (pattern, IK, controller, sensors, logging) vs bare MuJoCo stepping of the
same model, in one run.

Run: ``python benchmarks/bench_walk.py [--robot NAME] [--steps N]``. Prints, per robot, the
real-time factor of (a) bare ``mj_step`` of the compiled model for the same simulated time,
(b) the closed loop without logging, (c) the closed loop with logging and true state, (d) the
same as (c) with the walker's feedback off (open-loop pattern playback, precomputed IK: the cost
of the stabiliser and its per-tick IK), and the ratios. Target (issue 3): the closed loop
>= 10x real time. Timings on a shared machine are noisy; the best of ``--repeat`` runs is
reported.
"""

from __future__ import annotations

import argparse
import time

import mujoco

from bipedlab.controllers import WalkingController, WalkingControllerParams
from bipedlab.patterns import preview_pattern
from bipedlab.robots import pattern_com_height
from bipedlab.sim import SimOptions, Simulator, run_closed_loop
from bipedlab.sim._walk import gait_for


def bench(robot: str, steps: int, repeat: int) -> dict[str, float]:
    sim = Simulator(robot, SimOptions(noise=True))
    plan, swing = gait_for(sim.robot, steps)
    t0 = time.perf_counter()
    pat = preview_pattern(plan, pattern_com_height(sim.robot), sim.control_period, swing=swing)
    ctl = WalkingController(sim.robot, pat)
    prep = time.perf_counter() - t0
    ctl_open = WalkingController(sim.robot, pat, WalkingControllerParams.open_loop(sim.robot))
    n = len(pat.t)
    sim_time = n * sim.control_period
    best = {"bare": 0.0, "loop": 0.0, "loop_log": 0.0, "open_log": 0.0}
    for _ in range(repeat):
        # (a) bare MuJoCo: the same model, the same number of physics steps
        sim.reset(ctl.initial_q(), base_xy=ctl.initial_base_xy)
        sim.data.ctrl[:12] = ctl.initial_q()
        t = time.perf_counter()
        mujoco.mj_step(sim.model, sim.data, n * sim.substeps)
        best["bare"] = max(best["bare"], sim_time / (time.perf_counter() - t))
        for key, c, log in (
            ("loop", ctl, False),
            ("loop_log", ctl, True),
            ("open_log", ctl_open, True),
        ):
            obs = sim.reset(c.initial_q(), base_xy=c.initial_base_xy)
            c.reset()
            res = run_closed_loop(sim, c, n, log=log, observation=obs)
            assert res.status.value == "completed", res.message
            best[key] = max(best[key], res.realtime_factor)
    best["prep_s"] = prep
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", action="append", help="robot(s) (default: both)")
    ap.add_argument("--steps", type=int, default=6)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    for robot in a.robot or ["hansaram7", "hrp2lr"]:
        r = bench(robot, a.steps, a.repeat)
        print(
            f"{robot}: bare MuJoCo {r['bare']:.1f}x real time | closed loop {r['loop']:.1f}x "
            f"(cost {r['bare'] / r['loop']:.2f}x bare) | closed loop + log "
            f"{r['loop_log']:.1f}x (cost {r['bare'] / r['loop_log']:.2f}x bare) | "
            f"feedback off + log {r['open_log']:.1f}x | "
            f"pattern+IK preparation {r['prep_s']:.2f} s"
        )


if __name__ == "__main__":
    main()
