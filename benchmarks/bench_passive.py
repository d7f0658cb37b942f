"""Passive-walker hot paths, each timed beside a baseline in the same run.

1. One stride of the compass gait and of the kneed walker at rtol 1e-10 (atol 1e-12):
   bipedlab's compiled stride vs a straightforward ``scipy.integrate.solve_ivp`` (RK45, the same
   Dormand-Prince method and tolerances) + events implementation of the same generated equations.
2. The kneed-walker fixed point from a nearby guess (target < 0.2 s).
3. A 200 x 200 basin slice of the compass gait, up to 20 strides per cell, on all cores
   (target < 60 s on 2 cores).
4. ``--only fuzz``: the issue-14 robustness run, ``simulate(state, strides=5)`` from 24 000 seeded
   random states (compass 10 000, kneed 10 000, simplest 2 000, rimless 2 000) with the default
   budgets: hangs (calls over the budget), inconsistent results and the slowest call.

Stride times (1.) are the minimum over repeats of the mean of 200 calls of ``model.stride`` (the
Python entry point, with its state check); on a shared machine compare only numbers from the
same run.

Run: ``python benchmarks/bench_passive.py [--quick] [--only stride|gait|basin|fuzz]``.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np
from scipy.integrate import solve_ivp

from bipedlab.passive import get_model
from bipedlab.passive._generated import compass as gc
from bipedlab.passive._generated import kneed as gk
from bipedlab.passive.basin import basin_slice
from bipedlab.passive.compass import heel_strike as compass_heel
from bipedlab.passive.kneed import heel_strike as kneed_heel
from bipedlab.passive.kneed import knee_strike, kneed_swing_foot

RTOL, ATOL = 1e-10, 1e-12


def scipy_compass_stride(x0, p):
    L = p[4] + p[5]
    gam = p[1]

    def f(t, y):
        M00, M01, M11, h0, h1 = gc.swing_mh(y[:2], y[2:], p)
        a = np.linalg.solve(np.array([[M00, M01], [M01, M11]]), -np.array([h0, h1]))
        return np.array([y[2], y[3], a[0], a[1]])

    def heel(t, y):
        s = L * (math.sin(y[1] + gam) - math.sin(y[0] + gam))
        h = L * (math.cos(y[0] + gam) - math.cos(y[1] + gam))
        return h if s > 1e-6 * L else abs(h) + 1e-3

    heel.terminal, heel.direction = True, -1
    r = solve_ivp(f, (0, 10), x0, events=heel, rtol=RTOL, atol=ATOL, method="RK45")
    y = r.y_events[0][0]
    return compass_heel(y, p)[0], r.t_events[0][0]


def scipy_kneed_stride(x0, p):
    def fu(t, y):
        M00, M01, M02, M11, M12, M22, h0, h1, h2 = gk.unlocked_mh_point(y[:3], y[3:], p)
        M = np.array([[M00, M01, M02], [M01, M11, M12], [M02, M12, M22]])
        return np.concatenate([y[3:], np.linalg.solve(M, -np.array([h0, h1, h2]))])

    def fl(t, y):
        M00, M01, M11, h0, h1 = gk.locked_mh_point(y[:2], y[2:], p)
        a = np.linalg.solve(np.array([[M00, M01], [M01, M11]]), -np.array([h0, h1]))
        return np.array([y[2], y[3], a[0], a[1]])

    def knee(t, y):
        return y[2] - y[1]

    knee.terminal, knee.direction = True, 1

    def heel(t, y):
        s, h = kneed_swing_foot(y[0], y[1], y[1], p)
        return h if s > 1e-6 else abs(h) + 1e-3

    heel.terminal, heel.direction = True, -1
    r1 = solve_ivp(fu, (0, 10), x0, events=knee, rtol=RTOL, atol=ATOL, method="RK45")
    y1 = knee_strike(r1.y_events[0][0], p)
    r2 = solve_ivp(
        fl, (0, 10), np.array([y1[0], y1[1], y1[3], y1[4]]), events=heel, rtol=RTOL, atol=ATOL
    )
    y2 = r2.y_events[0][0]
    x = np.array([y2[0], y2[1], y2[1], y2[2], y2[3], y2[3]])
    return kneed_heel(x, p)[0], r1.t_events[0][0] + r2.t_events[0][0]


def timeit(fn, n, repeat=1):
    fn()  # warm-up (compilation)
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            out = fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best, out


def fuzz() -> None:
    from bipedlab.passive._fuzz import STRIDES, check_many
    from bipedlab.passive._model import WALL_BUDGET_PER_STRIDE

    limit = STRIDES * WALL_BUDGET_PER_STRIDE + 1.0
    total_bad = total_hang = 0
    t_all = time.perf_counter()
    for name, n in (("compass", 10_000), ("kneed", 10_000), ("simplest", 2000), ("rimless", 2000)):
        t0 = time.perf_counter()
        res = check_many(name, n, seed=2026)
        hangs = 0 if res["slowest"] < limit else 1
        total_bad += len(res["bad"])
        total_hang += hangs
        print(
            f"fuzz {name:8s} {n:6d} states in {time.perf_counter() - t0:5.1f} s: "
            f"{len(res['bad'])} inconsistent, slowest call {res['slowest'] * 1e3:.1f} ms "
            f"(limit {limit:.0f} s); outcomes {res['counts']}"
        )
    print(
        f"fuzz total: 24000 states in {time.perf_counter() - t_all:.1f} s, "
        f"{total_hang} model(s) with a call over the limit, {total_bad} inconsistent results"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller basin (60 x 60)")
    ap.add_argument("--only", choices=("stride", "gait", "basin", "fuzz"), help="one part only")
    args = ap.parse_args()
    print(f"cores: {os.cpu_count()}")
    if args.only == "fuzz":
        fuzz()
        return
    if args.only in (None, "stride"):
        strides()
    if args.only in (None, "gait"):
        gait()
    if args.only in (None, "basin"):
        basin(args.quick)


def strides() -> None:
    for name in ("rimless", "simplest"):
        m = get_model(name)
        x = m.find_gait().state
        t_ours, _ = timeit(lambda m=m, x=x: m.stride(x, rtol=RTOL, atol=ATOL), 200, repeat=5)
        print(f"{name:8s} stride: bipedlab {t_ours * 1e6:8.1f} us")
    for name, base in (("compass", scipy_compass_stride), ("kneed", scipy_kneed_stride)):
        m = get_model(name)
        g = m.find_gait()
        x = g.state
        t_ours, r = timeit(lambda m=m, x=x: m.stride(x, rtol=RTOL, atol=ATOL), 200, repeat=5)
        t_base, (y_base, T_base) = timeit(lambda base=base, x=x, m=m: base(x.copy(), m._p), 5)
        agree = np.max(np.abs(r.state - y_base))
        print(
            f"{name:8s} stride: bipedlab {t_ours * 1e6:8.1f} us | solve_ivp {t_base * 1e3:7.2f} ms | "
            f"ratio {t_base / t_ours:6.0f}x | states agree to {agree:.1e}, periods {abs(r.period - T_base):.1e}"
        )


def gait() -> None:
    m = get_model("kneed")
    g = m.find_gait()
    guess = g.section + np.array([5e-3, -5e-3, 5e-3])
    m.find_gait(guess)  # warm
    t0 = time.perf_counter()
    g2 = m.find_gait(guess)
    dt = time.perf_counter() - t0
    print(
        f"kneed fixed point from a guess 5e-3 away: {dt * 1e3:.1f} ms ({g2.newton_iterations} Newton "
        f"iterations, residual {g2.residual:.1e}); target < 200 ms"
    )


def basin(quick: bool) -> None:
    c = get_model("compass")
    gc_ = c.find_gait()
    n = 60 if quick else 200
    for workers in (1, os.cpu_count() or 1):
        if workers == 1 and not quick:
            continue
        t0 = time.perf_counter()
        b = basin_slice(c, gc_, n=n, strides=20, workers=workers)
        dt = time.perf_counter() - t0
        print(
            f"compass basin {n}x{n}, <= 20 strides, {workers} worker(s): {dt:.1f} s "
            f"({100 * b.fraction_converged:.1f}% converge); target < 60 s for 200x200 on 2 cores"
        )


if __name__ == "__main__":
    main()
