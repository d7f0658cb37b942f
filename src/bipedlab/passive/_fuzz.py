"""Seeded random initial states and a robustness check of ``simulate`` over many of them.

Used by the fuzz tests (``tests/passive/test_fuzz.py``) and ``benchmarks/bench_passive.py
--only fuzz`` (issue 14: no state may hang a simulation or give an inconsistent result).
"""

from __future__ import annotations

import time

import numpy as np

from bipedlab.passive._model import MAX_ANGLE
from bipedlab.passive._registry import get_model
from bipedlab.passive._status import Status

STRIDES = 5


def random_states(model, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` states: half near the gait, 3/8 anywhere in range, 1/8 on the range's edge."""
    dim = len(model.state_names)
    h = dim // 2
    gait = model.find_gait()
    base = gait.state if hasattr(gait, "state") else model.to_state(model.default_guess())
    bounds = model.state_bounds()
    rate_max = bounds[-1]
    scale = np.r_[np.ones(h), np.full(dim - h, model.rate_scale())]
    out = np.empty((n, dim))
    k1, k2 = n // 2, n // 2 + (3 * n) // 8
    out[:k1] = base + rng.normal(0.0, 0.3, (k1, dim)) * scale
    m = k2 - k1
    out[k1:k2, :h] = rng.uniform(-MAX_ANGLE, MAX_ANGLE, (m, h))
    mag = rate_max * 10.0 ** rng.uniform(-4.0, 0.0, (m, dim - h))
    out[k1:k2, h:] = mag * rng.choice([-1.0, 1.0], (m, dim - h))
    m = n - k2
    out[k2:] = rng.uniform(-1.0, 1.0, (m, dim)) * bounds
    edge = rng.integers(0, dim, m)
    out[k2 + np.arange(m), edge] = np.sign(out[k2 + np.arange(m), edge] + 1e-300) * bounds[edge]
    return np.clip(out, -bounds, bounds)


def check_many(name: str, n: int, seed: int, *, strides: int = STRIDES) -> dict:
    """Simulate ``n`` random states; return counts, the slowest call and the inconsistencies."""
    model = get_model(name)
    X = random_states(model, n, np.random.default_rng(seed))
    slowest, slow_state = 0.0, None
    bad = []
    counts: dict[str, int] = {}
    for x in X:
        t0 = time.perf_counter()
        r = model.simulate(x, strides=strides)
        dt = time.perf_counter() - t0
        if dt > slowest:
            slowest, slow_state = dt, x
        counts[r.status.value] = counts.get(r.status.value, 0) + 1
        walking = r.status is Status.WALKING
        consistent = (
            walking == (r.strides_completed == strides)
            and 0 <= r.strides_completed <= strides
            and len(r.periods) == r.strides_completed == len(r.states) - 1
            and np.all(r.periods > 0.0)
            and np.all(np.isfinite(r.final_state))
            and np.all(np.isfinite(r.states))
            and (r.time_of_failure is None) == walking
            and (r.status is not Status.INTEGRATION_FAILED or ":" in r.message)
        )
        if not consistent:
            bad.append((x.tolist(), r.status.value, r.strides_completed, r.periods.tolist()))
    return {"counts": counts, "slowest": slowest, "slowest_state": slow_state, "bad": bad}
