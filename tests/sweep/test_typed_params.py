"""Issue 14's malformed sweep files: each is a ConfigError naming the field, before any task runs."""

from __future__ import annotations

import pytest

from bipedlab import ConfigError
from bipedlab.sweep import parse_sweep_config, run_sweep


def _grid(task: str, fixed: dict, **axes: list) -> dict:
    params = {k: {"values": v} for k, v in axes.items()}
    return {"task": task, "fixed": fixed, "design": {"kind": "grid", "params": params}}


BASIN = {"model": "compass", "delta_b": 0.0}

CASES = [
    # (sweep, field the error names) - the cases issue 14 found accepted
    (_grid("passive_stride", {"model": "compass", "slope": "steep"}, strides=[1]), "fixed.slope"),
    (_grid("passive_stride", {"model": "compass"}, slope=[0.05, 2.0]), "design.params.slope"),
    (_grid("passive_stride", {"model": 3}, strides=[1]), "fixed.model"),
    (
        _grid("landing_trial", {"controller": "popc", "ground_errr": 0.003}, n_steps=[4]),
        "fixed.ground_errr",
    ),
    (_grid("passive_stride", {"model": "compass", "strides": 2.5}, slope=[0.05]), "fixed.strides"),
    (_grid("passive_basin_point", {**BASIN, "strides": -5}, delta_a=[0.0]), "fixed.strides"),
    (_grid("passive_basin_point", {**BASIN, "tol": -1.0}, delta_a=[0.0]), "fixed.tol"),
    (_grid("passive_basin_point", BASIN, delta_a=[0.0, True]), "design.params.delta_a"),
    (
        _grid(
            "passive_basin_point",
            {**BASIN, "tol": 0.0},
            strides=[10, 1_000_000_000_000],
            delta_a=[0.0],
        ),
        "fixed.tol",
    ),
    (
        _grid("passive_basin_point", BASIN, strides=[10, 1_000_000_000_000], delta_a=[0.0]),
        "design.params.strides",
    ),
    (_grid("toy", {"sleep": 1e9}, x=[0.0]), "fixed.sleep"),
    # and a few more of the same kinds
    (_grid("passive_stride", {"model": "no_such_walker"}, strides=[1]), "fixed.model"),
    (_grid("landing_trial", {"controller": "popc", "n_steps": 2.5}, noise=[True]), "fixed.n_steps"),
    (_grid("landing_trial", {"controller": "popc"}, n_steps=[4, -1]), "design.params.n_steps"),
    (
        _grid("landing_trial", {"controller": "popc", "min_force_N": True}, n_steps=[4]),
        "fixed.min_force_N",
    ),
    (
        _grid(
            "landing_trial",
            {
                "controller": "damping_tuned",
                "tuned_v_mps": -1.0,
                "tuned_omega_per_s": 1.0,
                "tuned_sigma_on": 0.5,
            },
            n_steps=[4],
        ),
        "fixed.tuned_v_mps",
    ),
    (_grid("running_trial", {"speed": 0.25, "posture_on": 1}, n_steps=[4]), "fixed.posture_on"),
    (_grid("landing_trial", {"controller": "pd"}, noise=[True]), "fixed.controller"),
    (_grid("landing_trial", {"controller": "popc", "noise": 1}, n_steps=[4]), "fixed.noise"),
    (_grid("running_trial", {"speed": 0.25, "t_flight": -1.0}, noise=[True]), "fixed.t_flight"),
    (_grid("running_trial", {"speed": 5.0}, noise=[True]), "fixed.speed"),
    (
        {
            "task": "passive_basin_point",
            "fixed": {"model": "compass"},
            "design": {
                "kind": "list",
                "points": [{"delta_a": 0.0, "delta_b": 0.1}, {"delta_a": 50.0, "delta_b": 0.1}],
            },
        },
        "design.points[1].delta_a",
    ),
]


@pytest.mark.parametrize(("sweep", "field"), CASES, ids=[c[1] for c in CASES])
def test_malformed_sweep_is_a_config_error_naming_the_field(sweep, field, tmp_path):
    with pytest.raises(ConfigError) as info:
        parse_sweep_config(sweep)
    assert info.value.field == field, str(info.value)
    # the same through run_sweep: nothing runs, nothing is written
    out = tmp_path / "out"
    with pytest.raises(ConfigError):
        run_sweep(sweep, out=out, workers=1, progress=False)
    assert not out.exists()


def test_valid_typed_sweeps_are_accepted():
    for sweep in (
        _grid("passive_stride", {"model": "compass", "slope": 0}, strides=[1, 5]),  # int slope ok
        _grid("passive_basin_point", BASIN, delta_a=[-0.1, 0, 0.1], tol=[1e-4]),
        _grid("landing_trial", {"controller": "popc", "noise": False}, ground_error_m=[0, 0.003]),
        _grid("landing_trial", {"controller": "popc", "dz_pc_max_m": 0.01}, n_steps=[2, 4]),
        _grid("running_trial", {"speed": 0.25}, n_steps=[3, 4], friction=[1.0]),
    ):
        parse_sweep_config(sweep)
