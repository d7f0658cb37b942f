"""Contact events (second-pass definitions) on synthetic force traces with known answers.

Every trace is built sample by sample so that touchdowns, peaks, breaks and airborne phases sit
at known samples; the expected values are exact (the traces are piecewise constant or linear in
numbers that floats represent exactly), so the comparisons are exact unless stated.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab._errors import ParameterError
from bipedlab.experiments._contact_events import (
    ContactOptions,
    airborne_phases,
    bounces,
    contact_runs,
    impact_peak,
    landing,
    landing_summary,
    landing_touchdown,
    running_steps,
    step_summary,
    step_windows,
    weight_acceptance_peak,
)

DT = 0.005
WEIGHT = 52.0  # N (hansaram7: 51.99 N); threshold and prominence 1.56 N
OPTS = ContactOptions.from_weight(WEIGHT, DT)


def test_options_from_weight_are_three_percent_and_the_stated_windows():
    assert OPTS.threshold_N == pytest.approx(1.56, abs=1e-12)
    assert OPTS.prominence_N == pytest.approx(1.56, abs=1e-12)
    assert OPTS.samples(OPTS.min_break_s) == 2  # 10 ms
    assert OPTS.samples(OPTS.impact_window_s) == 10  # 50 ms
    assert OPTS.samples(OPTS.weight_acceptance_window_s) == 30  # 0.15 s
    assert OPTS.samples(OPTS.support_airborne_limit_s) == 6  # 30 ms


# ----------------------------------------------------------------------------- peaks


def _spike_then_acceptance(k0: int = 20, n: int = 80) -> np.ndarray:
    """Zero before k0; a spike to 70 N at k0 + 3 (15 ms), down to 40 N at k0 + 6, then weight
    acceptance rising past the spike inside the 50 ms (85 N at k0 + 10) and on to 100 N at
    k0 + 25, staying there."""
    f = np.zeros(n)
    f[k0 : k0 + 4] = [10.0, 30.0, 50.0, 70.0]
    f[k0 + 4 : k0 + 7] = [60.0, 50.0, 40.0]
    f[k0 + 7 : k0 + 11] = [55.0, 65.0, 75.0, 85.0]
    f[k0 + 11 : k0 + 26] = np.linspace(85.0, 100.0, 15)
    f[k0 + 26 :] = 100.0
    return f


def test_impact_peak_is_the_first_maximum_not_the_largest_force():
    f = _spike_then_acceptance()
    p = impact_peak(f, 20, OPTS)
    # the first maximum (70 N), not the 50 ms window's largest force (85 N)
    assert (p.value_N, p.k, p.spike) == (70.0, 23, True)
    assert p.delay_s == pytest.approx(0.015, abs=1e-12)
    # the weight-acceptance window (0.15 s) sees the later, larger force
    assert weight_acceptance_peak(f, 20, OPTS) == 100.0


def test_impact_peak_without_a_spike_is_the_50ms_maximum():
    f = np.r_[np.zeros(5), np.arange(1.0, 41.0)]  # +1 N per sample from k0 = 5
    p = impact_peak(f, 5, OPTS)
    # samples k0 .. k0 + 10 inclusive: the maximum is at k0 + 10 = 11 N
    assert (p.value_N, p.k, p.spike) == (11.0, 15, False)
    assert p.delay_s == pytest.approx(0.05, abs=1e-12)


def test_impact_peak_prominence_decides_what_a_maximum_is():
    base = np.r_[0.0, 10.0, 20.0, 30.0, 0.0, 34.0, 38.0, 42.0, 46.0, 50.0, 54.0, 58.0]
    small = base.copy()
    small[4] = 30.0 - 1.5  # a 1.5 N dip: below the 1.56 N prominence, not a maximum
    big = base.copy()
    big[4] = 30.0 - 1.6  # a 1.6 N dip: the 30 N sample is the first maximum
    assert impact_peak(small, 0, OPTS).value_N == 54.0  # window k0 .. k0 + 10
    assert impact_peak(small, 0, OPTS).spike is False
    assert (impact_peak(big, 0, OPTS).value_N, impact_peak(big, 0, OPTS).k) == (30.0, 3)


def test_impact_peak_ignores_filtered_fsr_noise_on_a_rise():
    """A 50 N rise over 25 ms into a plateau, with the filtered FSR sum's noise (std 0.30 N,
    seed 0) is no spike: the prominence (1.56 N) is 5.2 std of that noise, so the plateau's
    wiggles inside the 50 ms window do not end the search."""
    rng = np.random.default_rng(0)
    f = np.r_[np.zeros(3), np.linspace(5.0, 55.0, 6), np.full(25, 55.0)]
    f = f + rng.normal(0.0, 0.30, f.size)
    p = impact_peak(f, 3, OPTS)
    assert p.spike is False
    assert p.value_N == pytest.approx(float(f[3:14].max()), abs=0.0)


def test_impact_and_weight_acceptance_windows_are_cut_at_the_end_of_the_record():
    f = np.r_[np.zeros(4), 5.0, 9.0, 12.0]
    assert impact_peak(f, 4, OPTS).value_N == 12.0
    assert weight_acceptance_peak(f, 4, OPTS) == 12.0


# ----------------------------------------------------------------------------- landing


def _stance_with_breaks() -> tuple[np.ndarray, int, int]:
    """40 N of contact from touchdown k0 = 10 to the planned lift-off k_end = 190 with
    - a 1-sample break (5 ms, shorter than 10 ms) at 30: not a bounce;
    - a 2-sample break (10 ms) at 60: a bounce;
    - 5 samples at 2.0 N (above the 1.56 N threshold) at 90: not a break;
    - an 8-sample break at 1.5 N (below the threshold) at 120: a bounce;
    - the lift-off break from 186, open at k_end: not a bounce."""
    f = np.zeros(220)
    k0, k_end = 10, 190
    f[k0:186] = 40.0
    f[30] = 0.0
    f[60:62] = 0.0
    f[90:95] = 2.0
    f[120:128] = 1.5
    return f, k0, k_end


def test_bounces_count_breaks_of_at_least_10ms_below_three_percent_of_the_weight():
    f, k0, k_end = _stance_with_breaks()
    n, breaks, complete = bounces(f, k0, k_end, OPTS)
    assert (n, breaks, complete) == (2, [(60, 62), (120, 128)], True)


def test_a_break_reaching_the_planned_liftoff_is_liftoff_not_a_bounce():
    f, k0, _ = _stance_with_breaks()
    f[186:200] = 0.0
    f[200:] = 40.0  # contact made again after the planned lift-off (190)
    assert bounces(f, k0, 190, OPTS)[0] == 2


def test_a_trace_that_ends_mid_contact_or_mid_break_is_incomplete():
    f, k0, _ = _stance_with_breaks()
    # the record ends at sample 125, inside the second bounce's break: censored, not counted
    n, breaks, complete = bounces(f[:125], k0, 190, OPTS)
    assert (n, breaks, complete) == (1, [(60, 62)], False)
    # ends at 100, in contact: the first bounce is counted, the landing is incomplete
    assert bounces(f[:100], k0, 190, OPTS) == (1, [(60, 62)], False)


def _one_step() -> np.ndarray:
    """Stance at 40 N until 12 (planned lift-off 10: the foot leaves 10 ms late), swing,
    touchdown at 60, stance after."""
    f = np.zeros(200)
    f[:12] = 40.0
    f[60:] = 40.0
    return f


def test_touchdown_is_the_first_contact_after_the_actual_liftoff():
    f = _one_step()
    assert landing_touchdown(f, 10, 190, OPTS) == (12, 60)
    # lifted early (at 8, before the planned 10): the break it is in counts
    g = f.copy()
    g[8:12] = 0.0
    assert landing_touchdown(g, 10, 190, OPTS) == (8, 60)
    # a 1-sample dip after the planned lift-off is not the lift-off
    h = f.copy()
    h[:16] = 40.0
    h[11] = 0.0
    assert landing_touchdown(h, 10, 190, OPTS) == (16, 60)


def test_missed_landings_are_none():
    f = _one_step()
    assert landing_touchdown(np.full(200, 40.0), 10, 190, OPTS) is None  # never lifts
    assert landing_touchdown(f, 10, 50, OPTS) is None  # touches down after the next lift-off
    assert landing_touchdown(f[:40], 10, 190, OPTS) is None  # still in the air at the end


def test_landing_and_its_run_summary():
    ft = _one_step()
    ft[100:103] = 0.0  # one 15 ms bounce
    fm = ft.copy()
    fm[60:64] = [20.0, 65.0, 50.0, 45.0]  # measured spike of 65 N at 61
    made = landing(ft, fm, 10, 190, OPTS)
    assert made is not None
    assert (made.k_liftoff, made.k0, made.bounces, made.complete) == (12, 60, 1, True)
    assert (made.impact.value_N, made.impact.k, made.impact.spike) == (65.0, 61, True)
    assert (made.impact_true.value_N, made.impact_true.spike) == (40.0, False)
    assert made.weight_acceptance_peak_N == 65.0
    quiet = landing(_one_step(), _one_step(), 10, 190, OPTS)
    s = landing_summary([made, quiet, None], WEIGHT)
    assert s["impact_peak_N"] == 65.0
    assert s["impact_peak_over_weight"] == pytest.approx(65.0 / 52.0, rel=1e-15)
    assert (s["bounces"], s["landings"], s["missed_landings"]) == (1.0, 2.0, 1.0)
    assert (s["bounce_fraction"], s["spike_fraction"]) == (0.5, 0.5)
    assert math.isnan(landing_summary([None], WEIGHT)["impact_peak_N"])


# ----------------------------------------------------------------------------- running


def test_airborne_phases_need_both_feet_off_for_10ms():
    n = 100
    f = np.full((n, 2), 100.0)
    f[10:22, :] = 0.0  # 60 ms: a phase
    f[30, :] = 0.0  # 5 ms: shorter than the minimum, dropped
    f[40:42, :] = 0.0  # 10 ms: kept
    f[50:60, 0] = 0.0  # one foot only: not airborne
    f[70:80, 0] = 0.0
    f[70:80, 1] = 9.0  # 9 N < 9.1 N threshold (3 % of a 304 N weight): airborne
    f[95:, :] = 0.0  # open at the end: censored
    opts = ContactOptions.from_weight(304.0, DT)
    got = [(p.k0, p.k1, p.censored) for p in airborne_phases(f, opts)]
    assert got == [(10, 22, False), (40, 42, False), (70, 80, False), (95, 100, True)]
    assert airborne_phases(f, opts)[0].duration_s == pytest.approx(0.06, abs=1e-12)


def _running_trace() -> tuple[np.ndarray, np.ndarray, np.ndarray, ContactOptions]:
    """Three designed flights of 12 samples (60 ms) after supports of 60 samples (0.3 s).
    The robot's flights lag the design by 4 samples (20 ms) and last 12 samples; step 2 has
    an extra 8-sample (40 ms) airborne phase in the support after its flight, step 3 an extra
    4-sample (20 ms) one. The landing foot alternates (right, left, right) and its measured
    force spikes to 900 N two samples after touchdown."""
    opts = ContactOptions.from_weight(304.0, DT)
    n = 300
    flight_start = [60, 132, 204]
    designed = np.zeros(n, dtype=bool)
    ft = np.zeros((n, 2))
    ft[:64, :] = 150.0  # double / first support until the first real lift-off
    for i, s in enumerate(flight_start):
        designed[s : s + 12] = True
        td = s + 4 + 12
        foot = i % 2 == 0  # True: column 1 lands, else column 0
        col = 1 if foot else 0
        nxt = flight_start[i + 1] + 4 if i + 1 < len(flight_start) else n
        ft[td:nxt, col] = 300.0
    ft[160:168, :] = 0.0  # step 2's extra phase (its flight lands at 148)
    ft[236:240, :] = 0.0  # step 3's extra phase (its flight lands at 220)
    fm = ft.copy()
    for i, s in enumerate(flight_start):
        td = s + 16
        col = 1 if i % 2 == 0 else 0
        fm[td : td + 5, col] = [300.0, 600.0, 900.0, 500.0, 300.0]
    return ft, fm, designed, opts


def test_step_windows_tile_the_running_window_from_half_a_support_before_to_after():
    _, _, designed, opts = _running_trace()
    w = step_windows(designed, opts)
    assert [(x.k_begin, x.k_end) for x in w] == [(30, 102), (102, 174), (174, 246)]
    assert [(x.flight_k0, x.flight_k1) for x in w] == [(60, 72), (132, 144), (204, 216)]
    assert step_windows(np.zeros(10, dtype=bool), opts) == []


def test_running_steps_flight_extra_phases_and_impact():
    ft, fm, designed, opts = _running_trace()
    steps = running_steps(ft, fm, designed, opts)
    assert [len(s.phases) for s in steps] == [1, 2, 2]
    assert [s.one_flight for s in steps] == [True, False, True]  # 40 ms fails, 20 ms does not
    assert [(s.flight.k0, s.flight.k1) for s in steps] == [(64, 76), (136, 148), (208, 220)]
    assert [s.flight_time_s for s in steps] == pytest.approx([0.06] * 3, abs=1e-12)
    assert [s.touchdown for s in steps] == [76, 148, 220]
    assert [s.landing_foot for s in steps] == [1, 0, 1]
    assert [s.impact.value_N for s in steps] == [900.0] * 3
    assert [s.impact.k - s.touchdown for s in steps] == [2, 2, 2]
    summary = step_summary(steps, n_designed=4)  # the fourth designed flight not reached
    assert summary["one_flight_fraction"] == 0.5
    assert summary["airborne_phases_per_step"] == 2.0
    assert summary["flight_time_s_median"] == pytest.approx(0.06, abs=1e-12)
    assert summary["impact_peak_N_median"] == 900.0
    assert summary["extra_airborne_max_s"] == pytest.approx(0.04, abs=1e-12)


def test_a_step_without_flight_has_no_flight_time_or_impact():
    ft, fm, designed, opts = _running_trace()
    ft[64:76, 0] = 150.0  # the first flight never happens: one foot stays on the ground
    fm[64:76, 0] = 150.0
    s = running_steps(ft, fm, designed, opts)[0]
    assert (s.flight, s.one_flight, s.touchdown, s.impact) == (None, False, None, None)
    assert math.isnan(s.flight_time_s)


# ----------------------------------------------------------------------------- bad input


def test_contact_runs_are_half_open():
    assert contact_runs(np.array([0, 1, 1, 0, 1], dtype=bool)) == [(1, 3), (4, 5)]


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: impact_peak(np.array([1.0, np.nan, 3.0]), 0, OPTS), "force"),
        (lambda: impact_peak(np.ones((3, 2)), 0, OPTS), "force"),
        (lambda: impact_peak(np.ones(0), 0, OPTS), "force"),
        (lambda: impact_peak(np.ones(5), 5, OPTS), "k0"),
        (lambda: weight_acceptance_peak(np.ones(5), -1, OPTS), "k0"),
        (lambda: bounces(np.zeros(20), 0, 10, OPTS), "k0"),
        (lambda: bounces(np.full(20, 9.0), 5, 5, OPTS), "k_end"),
        (lambda: landing_touchdown(np.ones(20), 10, 10, OPTS), "k_next_liftoff"),
        (lambda: landing(np.ones(20), np.ones(19), 0, 10, OPTS), "force_measured"),
        (lambda: airborne_phases(np.ones(5), OPTS), "force"),
        (
            lambda: running_steps(np.ones((5, 2)), np.ones((5, 2)), np.zeros(4), OPTS),
            "designed_flight",
        ),
        (
            lambda: running_steps(np.ones((5, 2)), np.ones((5, 1)), np.zeros(5), OPTS),
            "force_measured",
        ),
        (lambda: step_windows(np.zeros((3, 2)), OPTS), "designed_flight"),
        (lambda: step_windows(np.zeros(3), OPTS, half_support_s=0.0), "half_support_s"),
        (lambda: step_summary([], n_designed=-1), "n_designed"),
        (lambda: ContactOptions(dt=0.0, threshold_N=1.0, prominence_N=1.0), "dt"),
        (lambda: ContactOptions(dt=DT, threshold_N=1.0, prominence_N=-1.0), "prominence_N"),
        (lambda: ContactOptions.from_weight(0.0, DT), "weight_N"),
        (lambda: landing_summary([], 0.0), "weight_N"),
    ],
)
def test_bad_input_raises_a_parameter_error_naming_the_argument(call, name):
    with pytest.raises(ParameterError) as e:
        call()
    assert e.value.name == name
