"""Random initial states never hang a passive simulation and never give an inconsistent result
(issue 14).

Each model is simulated from seeded random states of three kinds: near its gait (where walking
and the subtle failures are), anywhere in the accepted physical range (angles within pi, rates
log-uniformly up to the bound), and on the edge of that range. Every call must return within its
budget with a finite state and a status that agrees with the stride count. The large version
(24 000 states, as in the issue) is the ``slow`` test below and ``benchmarks/bench_passive.py
--fuzz``.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from bipedlab import StateError
from bipedlab.passive import Status, get_model
from bipedlab.passive._fuzz import STRIDES, check_many
from bipedlab.passive._model import WALL_BUDGET_PER_STRIDE

# Budget of one call: STRIDES strides of at most WALL_BUDGET_PER_STRIDE each (the step budget
# ends a stride far sooner; the wall budget is the backstop), plus 1 s for the Python around it.
CALL_LIMIT_S = STRIDES * WALL_BUDGET_PER_STRIDE + 1.0


@pytest.mark.parametrize("name", ["rimless", "simplest", "compass", "kneed"])
def test_random_states_return_bounded_and_consistent(name):
    res = check_many(name, 3000, seed=14)
    assert not res["bad"], f"{len(res['bad'])} inconsistent results, e.g. {res['bad'][:3]}"
    assert res["slowest"] < CALL_LIMIT_S, (res["slowest"], res["slowest_state"])


@pytest.mark.slow
def test_random_states_large():
    """The issue's 24 000 states: compass 10 000, kneed 10 000, simplest 2 000, rimless 2 000."""
    for name, n in (("compass", 10_000), ("kneed", 10_000), ("simplest", 2000), ("rimless", 2000)):
        res = check_many(name, n, seed=2026)
        assert not res["bad"], (name, res["bad"][:3])
        assert res["slowest"] < CALL_LIMIT_S, (name, res["slowest"], res["slowest_state"])


@pytest.mark.parametrize(
    "state",
    [
        [-1e15, 1e15, 1e6, -1e3],  # the example: one stride never ended
        [0.2, 0.4, 101.0, 0.0],  # a rate beyond 100 sqrt(g/l)
        [3.2, 0.0, 0.0, 0.0],  # an angle beyond pi
        [0.2, 0.4, float("nan"), 0.0],
    ],
)
def test_nonsense_states_are_rejected_before_integrating(state):
    with pytest.raises(StateError) as exc:
        get_model("simplest").simulate(state, strides=5)
    assert exc.value.name == "state"


def test_step_budget_ends_the_run_consistently():
    m = get_model("compass")
    r = m.simulate(m.find_gait().state, strides=3, max_steps=10)
    assert r.status is Status.STEP_BUDGET_EXCEEDED
    assert r.strides_completed == 0 and len(r.periods) == 0 and r.time_of_failure is not None
    assert np.all(np.isfinite(r.final_state))


def test_wall_budget_ends_a_long_stride():
    """A stride from rates ~1e6 (far beyond the accepted range, so through the unchecked
    internal stride) needs ~1e5 steps; with an unbounded step budget the wall budget ends it."""
    m = get_model("simplest")
    t0 = time.perf_counter()
    r = m._stride(np.array([-1e15, 1e15, 1e6, -1e3]), 1e-10, 1e-12, False, 10**9, 0.2)
    dt = time.perf_counter() - t0
    assert r.status is Status.WALL_BUDGET_EXCEEDED
    # the deadline is checked every 256 steps (~1 ms here): 0.2 s + 0.3 s for a loaded machine
    assert dt < 0.5
    r = m._stride(np.array([-1e15, 1e15, 1e6, -1e3]), 1e-10, 1e-12, False, 20_000, 60.0)
    assert r.status is Status.STEP_BUDGET_EXCEEDED and r.n_steps == 20_000


def test_completed_strides_have_positive_periods_along_many_strides():
    """The event time comes from a bracketed secant (it used to extrapolate outside the step and
    give heel strikes with negative periods); checked over 200 strides of every model."""
    for name in ("rimless", "simplest", "compass", "kneed"):
        m = get_model(name)
        r = m.simulate(m.find_gait().state, strides=200)
        assert r.status is Status.WALKING and np.all(r.periods > 0.0)


def test_record_false_keeps_no_per_stride_arrays_and_progress_reports():
    m = get_model("simplest")
    seen: list[int] = []
    r = m.simulate(m.find_gait().state, strides=50, record=False, progress=seen.append)
    full = m.simulate(m.find_gait().state, strides=50)
    assert r.states.shape == (0, 4) and r.periods.size == 0
    assert r.strides_completed == 50 and seen[-1] == 50
    np.testing.assert_array_equal(r.final_state, full.final_state)
    # the totals are sums of the same periods in the same order
    assert r.total_time == pytest.approx(full.periods.sum(), rel=1e-15)
    assert r.mean_period == pytest.approx(full.periods.mean(), rel=1e-14)
