"""Designs → tasks: stable ids, deterministic independent seeds, reproducible random designs."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import ConfigError
from bipedlab.sweep import expand, parse_sweep_config, task_id, task_seed


def _grid(seed: int = 1, **extra):
    return parse_sweep_config(
        {
            "task": "toy",
            "seed": seed,
            "fixed": {"noise": 0.1},
            "design": {
                "kind": "grid",
                "params": {
                    "x": {"start": -1.0, "stop": 1.0, "num": 5},
                    "y": {"values": [0.0, 2.0]},
                },
            },
            **extra,
        }
    )


def test_grid_is_the_full_product_in_order():
    tasks = expand(_grid())
    assert len(tasks) == 5 * 2
    xs = [t.params["x"] for t in tasks]
    ys = [t.params["y"] for t in tasks]
    # last axis fastest; linspace endpoints exact
    assert xs[:4] == [-1.0, -1.0, -0.5, -0.5] and xs[-1] == 1.0
    assert ys[:4] == [0.0, 2.0, 0.0, 2.0]
    assert all(t.params["noise"] == 0.1 for t in tasks)  # fixed merged into every task


def test_ids_and_seeds_are_stable_and_distinct():
    a, b = expand(_grid()), expand(_grid())
    assert [t.task_id for t in a] == [t.task_id for t in b]
    assert [t.seed for t in a] == [t.seed for t in b]
    assert len({t.task_id for t in a}) == len(a)
    assert len({t.seed for t in a}) == len(a)
    assert all(0 <= t.seed < 2**63 for t in a)


def test_id_depends_on_params_seed_and_replicate_not_order():
    p = {"x": 0.5, "y": 1.0}
    assert task_id("toy", p, 1) == task_id("toy", dict(reversed(p.items())), 1)
    assert task_id("toy", p, 1) != task_id("toy", p, 2)
    assert task_id("toy", p, 1, 0) != task_id("toy", p, 1, 1)
    assert task_id("toy", p, 1) != task_id("empty", p, 1)
    # 1 and 1.0 and True are different parameter values (the task may treat them differently)
    assert len({task_id("toy", {"x": v}, 0) for v in (1, 1.0, True)}) == 3


def test_task_seed_is_seedsequence_of_sweep_seed_and_id():
    tid = "0123456789abcdef"
    expected = np.random.SeedSequence(5, spawn_key=(0x01234567, 0x89ABCDEF)).generate_state(
        2, np.uint32
    )
    assert task_seed(5, tid) == ((int(expected[0]) << 32) | int(expected[1])) >> 1
    assert task_seed(5, tid) != task_seed(6, tid)


def test_sweep_seed_changes_every_task_seed():
    s1 = {t.seed for t in expand(_grid(seed=1))}
    s2 = {t.seed for t in expand(_grid(seed=2))}
    assert not s1 & s2


def test_repeats_give_distinct_tasks_with_own_seeds():
    tasks = expand(_grid(repeats=3))
    assert len(tasks) == 30
    assert [t.replicate for t in tasks[:3]] == [0, 1, 2]
    assert tasks[0].params == tasks[1].params and tasks[0].seed != tasks[1].seed


def _random(seed: int, samples: int = 50):
    return parse_sweep_config(
        {
            "task": "toy",
            "seed": seed,
            "design": {
                "kind": "random",
                "samples": samples,
                "params": {
                    "x": {"low": -2.0, "high": 2.0},
                    "y": {"low": 1e-3, "high": 10.0, "log": True},
                    "sleep": {"choices": [0.0]},
                },
            },
        }
    )


def test_random_design_reproducible_and_in_range():
    a, b = expand(_random(3)), expand(_random(3))
    assert [t.params for t in a] == [t.params for t in b]
    xs = np.array([t.params["x"] for t in a])
    ys = np.array([t.params["y"] for t in a])
    assert np.all((-2 <= xs) & (xs < 2)) and np.all((1e-3 <= ys) & (ys < 10))
    assert [t.params for t in expand(_random(4))] != [t.params for t in a]


def test_random_duplicate_draws_become_replicates():
    cfg = parse_sweep_config(
        {
            "task": "toy",
            "design": {"kind": "random", "samples": 20, "params": {"x": {"choices": [1.0, 2.0]}}},
        }
    )
    tasks = expand(cfg)
    assert len(tasks) == 20 and len({t.task_id for t in tasks}) == 20
    ones = [t.replicate for t in tasks if t.params["x"] == 1.0]
    assert sorted(ones) == list(range(len(ones)))


def test_list_design_and_duplicates():
    cfg = parse_sweep_config(
        {"task": "toy", "design": {"kind": "list", "points": [{"x": 1.0}, {"x": 2.0}]}}
    )
    assert [t.params for t in expand(cfg)] == [{"x": 1.0}, {"x": 2.0}]
    with pytest.raises(ConfigError) as info:
        parse_sweep_config(
            {"task": "toy", "design": {"kind": "list", "points": [{"x": 1.0}, {"x": 1.0}]}}
        )
    assert info.value.field == "design.points[1]"


def test_too_large_design_is_a_config_error():
    # checked when the file is read (its points are checked against the task's declaration)
    with pytest.raises(ConfigError) as info:
        parse_sweep_config(
            {
                "task": "toy",
                "design": {
                    "kind": "grid",
                    "params": {
                        "x": {"start": 0.0, "stop": 1.0, "num": 2000},
                        "y": {"start": 0.0, "stop": 1.0, "num": 2000},
                    },
                },
            }
        )
    assert info.value.field == "design"
