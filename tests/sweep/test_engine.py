"""The engine: failing tasks recorded, same results on the local pool and on Dask, safe defaults."""

from __future__ import annotations

import json

import pyarrow.parquet as pq
import pytest

from bipedlab import ConfigError, ParameterError
from bipedlab.sweep import expand, load_results, parse_sweep_config, part_files, run_sweep

# Columns that legitimately differ between runs: timing and which process ran the task.
RUN_COLUMNS = ["wall_time_s", "worker", "finished_at"]


def _cfg(seed: int = 11, fail_above: float | None = None, num: int = 7):
    fixed = {"noise": 0.2}
    if fail_above is not None:
        fixed["fail_above"] = fail_above
    return parse_sweep_config(
        {
            "name": "t",
            "task": "toy",
            "seed": seed,
            "repeats": 2,
            "fixed": fixed,
            "design": {
                "kind": "grid",
                "params": {
                    "x": {"start": -1.0, "stop": 1.0, "num": num},
                    "y": {"values": [0.0, 0.5]},
                },
            },
        }
    )


def test_failing_task_is_recorded_and_the_rest_finish(tmp_path):
    cfg = _cfg(fail_above=0.5)
    summary = run_sweep(cfg, out=tmp_path / "o", workers=2, progress=False)
    df = load_results(tmp_path / "o")
    tasks = expand(cfg)
    assert len(df) == len(tasks) == summary.total and summary.complete
    bad = df[df["param.x"] > 0.5]
    good = df[df["param.x"] <= 0.5]
    # x in linspace(-1, 1, 7): 0.667 and 1.0 exceed 0.5 -> 2 x-values * 2 y * 2 repeats = 8
    assert len(bad) == 8 and (bad["status"] == "error").all()
    assert bad["message"].str.startswith("ValueError: toy task fails for x=").all()
    assert bad["metric.value"].isna().all()
    assert good["status"].isin(["ok", "fell"]).all() and good["metric.value"].notna().all()
    assert summary.failed == 8 and summary.by_status.get("error") == 8
    # the toy's value is the bowl plus noise: check the physics of the toy, not just presence
    resid = good["metric.value"] - ((good["param.x"] - 0.3) ** 2 + (good["param.y"] + 0.1) ** 2)
    assert resid.abs().max() < 0.2 * 6  # noise sd 0.2: 6 sigma never reached in 20 draws


def test_local_pool_and_dask_local_cluster_give_identical_results(tmp_path):
    cfg = _cfg(fail_above=0.8, num=9)
    run_sweep(cfg, out=tmp_path / "local", executor="local", workers=2, progress=False)
    run_sweep(cfg, out=tmp_path / "dask", executor="dask", workers=2, progress=False)
    a = load_results(tmp_path / "local").drop(columns=RUN_COLUMNS)
    b = load_results(tmp_path / "dask").drop(columns=RUN_COLUMNS)
    assert len(a) == len(expand(cfg))
    # bit-identical: same seeds, same parameters, same code -> same floats
    assert a.equals(b)
    # and a different sweep seed really changes the seeded metric (the comparison can fail)
    run_sweep(
        _cfg(seed=12, fail_above=0.8, num=9), out=tmp_path / "other", workers=2, progress=False
    )
    c = load_results(tmp_path / "other")
    assert not set(c["metric.draw"].dropna()) & set(a["metric.draw"].dropna())


def test_dask_local_cluster_listens_on_loopback_only():
    psutil = pytest.importorskip("psutil")
    from bipedlab.parallel import DaskBackend

    backend = DaskBackend(workers=1)
    try:
        addrs = [backend.client.scheduler.address, *backend.client.nthreads()]
        assert all(a.startswith("tls://127.0.0.1:") for a in addrs), addrs
        me = psutil.Process()
        listening = []
        for proc in [me, *me.children(recursive=True)]:
            for conn in proc.net_connections(kind="inet"):
                if conn.status == psutil.CONN_LISTEN:
                    listening.append((conn.laddr.ip, conn.laddr.port))
        assert listening and all(ip == "127.0.0.1" for ip, _ in listening), listening
        assert all(port not in (8786, 8787) for _, port in listening), listening  # ephemeral
    finally:
        backend.close()


def test_rows_have_the_documented_columns(tmp_path):
    cfg = _cfg(num=2)
    run_sweep(cfg, out=tmp_path / "o", workers=1, progress=False)
    df = load_results(tmp_path / "o")
    import bipedlab

    for col in [
        "task_id",
        "status",
        "message",
        "param.x",
        "param.y",
        "param.noise",
        "metric.value",
        "metric.draw",
        "seed",
        "replicate",
        "bipedlab_version",
        "wall_time_s",
    ]:
        assert col in df.columns, col
    assert (df["bipedlab_version"] == bipedlab.__version__).all()
    assert (df["wall_time_s"] >= 0).all()
    by_id = {t.task_id: t for t in expand(cfg)}
    assert all(by_id[r.task_id].seed == r.seed for r in df.itertuples())
    m = json.loads((tmp_path / "o" / "manifest.json").read_text())
    assert m["n_tasks"] == len(by_id) and m["swept"] == ["x", "y"] and m["versions"]["numpy"]


def test_rerun_skips_everything(tmp_path):
    cfg = _cfg(num=3)
    run_sweep(cfg, out=tmp_path / "o", workers=2, progress=False)
    s = run_sweep(cfg, out=tmp_path / "o", workers=2, progress=False)
    assert s.done == 0 and s.skipped == s.total and s.complete
    assert len(load_results(tmp_path / "o")) == s.total


def test_other_sweep_in_same_directory_is_refused(tmp_path):
    run_sweep(_cfg(num=3), out=tmp_path / "o", workers=1, progress=False)
    with pytest.raises(ConfigError) as info:
        run_sweep(_cfg(num=4), out=tmp_path / "o", workers=1, progress=False)
    assert info.value.field == "out" and "different sweep" in str(info.value)


def test_second_driver_on_same_directory_is_refused(tmp_path):
    from bipedlab.sweep._store import ResultStore

    with ResultStore(tmp_path / "o"):
        with pytest.raises(ConfigError) as info:
            run_sweep(_cfg(num=2), out=tmp_path / "o", workers=1, progress=False)
    assert "another sweep is writing" in str(info.value)


def test_bad_executor_arguments(tmp_path):
    out = tmp_path / "o"
    with pytest.raises(ParameterError):
        run_sweep(_cfg(num=2), executor="spark", progress=False, out=out)
    with pytest.raises(ParameterError):
        run_sweep(_cfg(num=2), workers=0, progress=False, out=out)
    with pytest.raises(ParameterError):
        run_sweep(_cfg(num=2), scheduler="tcp://127.0.0.1:1", progress=False, out=out)
    assert not out.exists()  # rejected before anything was written


def test_compaction_journal_recovery_neither_loses_nor_doubles(tmp_path):
    """Simulate a crash after the merged file landed but before its sources were deleted."""
    import shutil

    from bipedlab.parallel import run_task
    from bipedlab.sweep import get_task
    from bipedlab.sweep._store import ResultStore

    out = tmp_path / "o"
    tasks = expand(_cfg(num=5))
    with ResultStore(out, flush_seconds=0.0) as store:  # every add() writes its own part file
        for t in tasks:
            store.add([run_task(get_task("toy"), (t.task_id, t.params, t.seed, t.replicate))])
    parts = part_files(out)
    n = len(load_results(out))
    assert len(parts) == len(tasks) == n
    backup = tmp_path / "backup"
    backup.mkdir()
    for p in parts:
        shutil.copy(p, backup / p.name)
    with ResultStore(out) as store:
        assert store.compact(min_parts=2) == len(parts)
    merged = part_files(out)
    assert len(merged) == 1
    # put the sources back and write the journal as it stood before the sources were deleted
    for p in parts:
        shutil.copy(backup / p.name, p)
    (out / "results" / "compact.json").write_text(
        json.dumps({"merged": merged[0].name, "sources": [p.name for p in parts]})
    )
    df = load_results(out)  # a reader honours the journal
    assert len(df) == n and df["task_id"].is_unique
    with ResultStore(out):  # a writer finishes the compaction
        pass
    assert part_files(out) == merged and not (out / "results" / "compact.json").exists()
    total = sum(pq.read_metadata(p).num_rows for p in part_files(out))
    assert total == n
