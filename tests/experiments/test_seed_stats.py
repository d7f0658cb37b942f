"""Seed statistics (second-pass definitions): median, [Q1, Q3], worst, undefined seeds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab._errors import ParameterError
from bipedlab.experiments._seed_stats import (
    MIN_SEEDS,
    count_true,
    most,
    pooled,
    seed_summary,
    summarize_runs,
    summary_keys,
)


def test_median_quartiles_and_worst_of_ten_seeds():
    # 1..10: numpy's linear percentiles are Q1 = 3.25, median 5.5, Q3 = 7.75 (exact in floats)
    s = seed_summary(list(range(1, 11)), worst="max", min_seeds=MIN_SEEDS)
    assert (s.median, s.iqr, s.worst, s.n, s.n_seeds) == (5.5, (3.25, 7.75), 10.0, 10, 10)
    assert seed_summary(list(range(1, 11)), worst="min").worst == 1.0


def test_undefined_seeds_are_left_out_and_not_counted():
    s = seed_summary([1.0, None, 3.0, math.nan, 5.0], worst="max")
    assert (s.median, s.iqr, s.worst, s.n, s.n_seeds) == (3.0, (2.0, 4.0), 5.0, 3, 5)
    e = seed_summary([None, math.nan])
    assert e.n == 0 and all(math.isnan(x) for x in (e.median, e.q1, e.q3, e.worst))


def test_summary_keys_use_the_median_iqr_worst_n_names():
    k = summary_keys("impact_peak_N", [50.0, 60.0, 70.0], worst="max")
    assert k == {
        "impact_peak_N_median": 60.0,
        "impact_peak_N_iqr": [55.0, 65.0],
        "impact_peak_N_worst": 70.0,
        "impact_peak_N_n": 3,
    }
    assert set(summary_keys("bounces", [0, 1])) == {"bounces_median", "bounces_iqr", "bounces_n"}


def test_summarize_runs_treats_a_missing_key_as_undefined():
    runs = [{"a": 1.0, "b": 4.0}, {"a": 3.0}, {"a": 2.0, "b": None}]
    out = summarize_runs(runs, {"a": "max", "b": None})
    assert (out["a_median"], out["a_worst"], out["a_n"]) == (2.0, 3.0, 3)
    assert (out["b_median"], out["b_n"]) == (4.0, 1)


def test_most_means_more_than_half():
    assert most([True] * 5 + [False] * 5) is False
    assert most([True] * 6 + [False] * 4) is True
    assert most([True, None, False]) is False  # None is not set: 1 of 3
    assert count_true([True, None, 1, 0]) == 2


def test_pooled_keeps_each_value_with_its_seed():
    v, i = pooled([[1.0, 2.0], [], [3.0]])
    np.testing.assert_array_equal(v, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(i, [0, 0, 2])
    assert pooled([])[0].size == 0


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: seed_summary([1.0] * 9, min_seeds=MIN_SEEDS), "values"),
        (lambda: seed_summary([True, False]), "values"),
        (lambda: seed_summary(["a"]), "values"),
        (lambda: seed_summary([[1.0, 2.0]]), "values"),
        (lambda: seed_summary([1.0], worst="mean"), "worst"),
        (lambda: seed_summary([1.0], min_seeds=0), "min_seeds"),
        (lambda: summary_keys("", [1.0]), "name"),
        (lambda: most([]), "flags"),
    ],
)
def test_bad_input_raises_a_parameter_error_naming_the_argument(call, name):
    with pytest.raises(ParameterError) as e:
        call()
    assert e.value.name == name
