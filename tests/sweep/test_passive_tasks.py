"""The passive-walker tasks agree with bipedlab.passive's own basin and gait computations."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab import passive
from bipedlab.sweep import get_task, load_results, parse_sweep_config, run_sweep

# the tasks as the engine calls them: a parameter dict in, checked by the task's declaration
passive_basin_point = get_task("passive_basin_point")
passive_stride = get_task("passive_stride")


def test_basin_sweep_matches_basin_slice(tmp_path):
    """Same cells, same integrator tolerances, same test: the same converged/fell map."""
    from bipedlab.passive.basin import CONVERGED, basin_slice

    model = passive.get_model("compass")
    gait = model.find_gait()
    n, da, db = 5, 0.05, 0.3
    cfg = parse_sweep_config(
        {
            "name": "basin",
            "task": "passive_basin_point",
            "fixed": {"model": "compass", "strides": 20, "index_a": "th1", "index_b": "w1"},
            "design": {
                "kind": "grid",
                "params": {
                    "delta_b": {"start": -db, "stop": db, "num": n},  # rows (y)
                    "delta_a": {"start": -da, "stop": da, "num": n},  # columns (x)
                },
            },
        }
    )
    run_sweep(cfg, out=tmp_path / "b", workers=2, progress=False)
    df = load_results(tmp_path / "b").sort_values(["param.delta_b", "param.delta_a"])
    z = gait.section
    ref = basin_slice(
        model,
        gait,
        axes=("th1", "w1"),
        x_range=(z[0] - da, z[0] + da),
        y_range=(z[1] - db, z[1] + db),
        n=n,
        strides=20,
        tol=1e-4,
        workers=1,
    )
    mine = df["metric.converged"].to_numpy(dtype=bool).reshape(n, n)
    # cells are offsets added to the gait value vs. absolute linspace values: they differ by
    # ~1e-16, far inside any cell's distance to the basin boundary on a 5 x 5 grid
    assert np.array_equal(mine, ref.codes == CONVERGED)
    assert mine.any() and not mine.all()  # the slice crosses the basin boundary
    fell = df["status"].to_numpy().reshape(n, n) == "fell"
    assert np.array_equal(fell, ref.codes >= 0)


def test_gait_itself_converges_at_once():
    out = passive_basin_point({"model": "compass", "delta_a": 0.0, "delta_b": 0.0}, 0)
    assert out["status"] == "ok" and out["metrics"]["strides_to_converge"] == 1
    assert out["metrics"]["distance"] < 1e-4


def test_passive_stride_reports_the_gait():
    gait = passive.get_model("compass").find_gait()
    out = passive_stride({"model": "compass", "strides": 5}, 0)
    m = out["metrics"]
    assert out["status"] == "ok" and m["strides_completed"] == 5 and m["outcome"] == "walking"
    assert m["period"] == pytest.approx(gait.period, rel=1e-12)  # same computation
    assert m["stable"] is bool(gait.stable)
    big = passive_stride(
        {"model": "compass", "strides": 5, "perturb_index": "w1", "perturb": 2.0}, 0
    )
    assert big["status"] == "fell" and big["metrics"]["outcome"].startswith("fell")
