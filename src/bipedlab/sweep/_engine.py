"""The sweep driver: design → tasks → executor → results store, with progress and resume."""

from __future__ import annotations

import collections
import json
import time
from pathlib import Path
from typing import Any

from bipedlab._errors import ParameterError
from bipedlab.parallel import (
    WireTask,
    auto_chunk,
    hard_limit_s,
    make_backend,
    validate_backend_args,
)
from bipedlab.sweep._config import SweepConfig, load_sweep_config, parse_sweep_config
from bipedlab.sweep._design import Task, expand
from bipedlab.sweep._progress import Progress, SweepSummary
from bipedlab.sweep._store import FORMAT, ResultStore, fingerprint, part_files, utc_now, versions
from bipedlab.sweep._tasks import get_task, task_entry

_WAIT_S = 0.2


def _as_config(config_or_path: SweepConfig | str | Path | dict[str, Any]) -> SweepConfig:
    if isinstance(config_or_path, SweepConfig):
        return config_or_path
    if isinstance(config_or_path, dict):
        return parse_sweep_config(config_or_path)
    if isinstance(config_or_path, str | Path):
        return load_sweep_config(config_or_path)
    raise ParameterError(
        "config_or_path", "a SweepConfig, a dict or a path to a TOML file", config_or_path
    )


def _load_task(name: str) -> Any:
    """The task's ``(params dict, seed)`` callable (raises BackendUnavailableError if missing)."""
    return get_task(name)


def _error_row(task: Task, message: str, status: str = "error") -> dict[str, Any]:
    import bipedlab

    return {
        "task_id": task.task_id,
        "status": status,
        "message": message,
        "params": task.params,
        "metrics": {},
        "seed": task.seed,
        "replicate": task.replicate,
        "bipedlab_version": bipedlab.__version__,
        "wall_time_s": None,
        "worker": None,
        "finished_at": utc_now(),
    }


class _Idle:
    """Stands in for a backend when nothing is left to run (no pool or cluster is started)."""

    def __init__(self, workers: int | None) -> None:
        self.workers = int(workers or 0)

    def close(self, *, cancel: bool = False) -> None:
        pass


def _wire(t: Task) -> WireTask:
    return (t.task_id, t.params, t.seed, t.replicate)


def _recorded_statuses(out_dir: Path) -> dict[str, int]:
    import pyarrow.parquet as pq

    counts: collections.Counter[str] = collections.Counter()
    for p in part_files(out_dir):
        counts.update(pq.read_table(p, columns=["status"]).column("status").to_pylist())
    return dict(counts)


def run_sweep(
    config_or_path: SweepConfig | str | Path | dict[str, Any],
    *,
    executor: str = "local",
    scheduler: str | None = None,
    workers: int | None = None,
    out: str | Path | None = None,
    progress: bool = True,
    flush_seconds: float = 1.0,
) -> SweepSummary:
    """Run a sweep (or resume it): every task not yet recorded in ``out`` is run and recorded.

    Args:
        config_or_path: A :class:`SweepConfig`, a mapping as a TOML sweep file would parse, or the
            path of a TOML sweep file.
        executor: ``"local"`` (process pool, default) or ``"dask"`` (distributed).
        scheduler: Address of an existing Dask scheduler (``tcp://host:8786``); without it the
            dask executor starts a ``LocalCluster`` on 127.0.0.1.
        workers: Worker processes (default: every core; with a scheduler, at most this many
            chunks in flight per worker thread available).
        out: Results directory (default ``results/<name>`` in the current directory).
        progress: Show the progress bar and the closing summary on stderr.
        flush_seconds: Longest time a finished row waits in memory before it is written; bounds
            what a ``kill -9`` of the driver makes the next run redo.

    Returns:
        The :class:`SweepSummary` of this run.

    Raises:
        ConfigError: For a malformed sweep, or an ``out`` that holds a different sweep or is in
            use by another running sweep.
        ParameterError: For a bad executor or worker count.
        BackendUnavailableError: If the task's code or the Dask scheduler cannot be reached.
        KeyboardInterrupt: On Ctrl-C, after recording every finished row (rerun to resume).
    """
    cfg = _as_config(config_or_path)
    tasks = expand(cfg)
    func = _load_task(cfg.task)
    out_dir = Path(out) if out is not None else Path("results") / cfg.name
    t_start = time.perf_counter()
    ids = [t.task_id for t in tasks]
    manifest = {
        "format": FORMAT,
        "name": cfg.name,
        "task": cfg.task,
        "seed": cfg.seed,
        "repeats": cfg.repeats,
        "description": cfg.description,
        "design": cfg.design.kind,
        "swept": list(cfg.swept),
        "fixed": dict(cfg.fixed),
        "n_tasks": len(tasks),
        "fingerprint": fingerprint(ids),
        "source": cfg.source,
        "created": utc_now(),
        "versions": versions(),
    }
    if cfg.text:
        config_text, config_name = cfg.text, "sweep.toml"
    else:
        dumped = cfg.model_dump(exclude={"source", "text"})
        config_text, config_name = json.dumps(dumped, indent=2) + "\n", "sweep.json"

    validate_backend_args(executor, workers=workers, scheduler=scheduler)  # before writing
    with ResultStore(out_dir, flush_seconds=flush_seconds) as store:
        store.check_manifest(manifest, config_text=config_text, config_name=config_name)
        finished = store.finished_ids()
        todo = collections.deque(t for t in tasks if t.task_id not in finished)
        skipped = len(tasks) - len(todo)
        backend = (
            make_backend(
                executor,
                workers=workers,
                scheduler=scheduler,
                preload=(task_entry(cfg.task).module,),
            )
            if todo
            else _Idle(workers)
        )
        bar = Progress(len(tasks), skipped, desc=cfg.name, enabled=progress)
        interrupted = False
        summary: SweepSummary | None = None
        try:
            _drive(backend, func, todo, store, bar, float(cfg.timeout_s))
        except KeyboardInterrupt:
            interrupted = True
            raise
        finally:
            store.flush()
            try:
                backend.close(cancel=interrupted or bool(todo))
            finally:
                if not interrupted:
                    store.compact()
                by_status = _recorded_statuses(out_dir)
                recorded = sum(by_status.values())
                summary = SweepSummary(
                    name=cfg.name,
                    task=cfg.task,
                    out_dir=out_dir,
                    executor=executor,
                    workers=backend.workers,
                    total=len(tasks),
                    skipped=skipped,
                    done=sum(bar.counts.values()),
                    failed=bar.counts["error"] + bar.counts["timeout"],
                    timed_out=bar.counts["timeout"],
                    by_status=by_status,
                    remaining=len(tasks) - recorded,
                    wall_time_s=time.perf_counter() - t_start,
                    interrupted=interrupted,
                )
                store.write_summary(
                    {**summary.as_dict(), "finished": utc_now(), "versions": versions()}
                )
                bar.close(summary)
    assert summary is not None
    return summary


def _drive(
    backend: Any,
    func: Any,
    todo: collections.deque[Task],
    store: ResultStore,
    bar: Progress,
    timeout_s: float,
) -> None:
    """Keep the workers busy until every task is recorded (each stopped after ``timeout_s``)."""
    # handle -> (tasks, isolated run, submitted at [monotonic s])
    inflight: dict[Any, tuple[list[Task], bool, float]] = {}
    suspects: collections.deque[Task] = collections.deque()
    max_inflight = 2 * backend.workers
    wall_sum, wall_n = 0.0, 0

    def record(rows: list[dict[str, Any]]) -> None:
        nonlocal wall_sum, wall_n
        store.add(rows)
        bar.update(rows)
        for r in rows:
            if r.get("wall_time_s") is not None:
                wall_sum += r["wall_time_s"]
                wall_n += 1

    while todo or suspects or inflight:
        # submit: suspects of a lost worker first (alone, where the backend needs it), then work
        while len(inflight) < max_inflight and (todo or suspects):
            if suspects:
                if backend.isolate_suspects and inflight:
                    break
                chunk = [suspects.popleft()]
                inflight[backend.submit(func, [_wire(chunk[0])], timeout_s=timeout_s)] = (
                    chunk,
                    backend.isolate_suspects,
                    time.monotonic(),
                )
                if backend.isolate_suspects:
                    break
                continue
            n = auto_chunk(wall_sum / wall_n if wall_n else None, len(todo), backend.workers)
            chunk = [todo.popleft() for _ in range(min(n, len(todo)))]
            handle = backend.submit(func, [_wire(t) for t in chunk], timeout_s=timeout_s)
            inflight[handle] = (chunk, False, time.monotonic())
        for handle in backend.wait_any(list(inflight), _WAIT_S):
            if handle not in inflight:
                continue
            chunk, isolated, submitted = inflight.pop(handle)
            try:
                rows = backend.result(handle)
            except Exception as exc:
                if not backend.is_worker_lost(exc):
                    raise
                lost = [(chunk, isolated)]
                # ended at its hard time limit (not crashed): alone, and running at least that long
                timed_out = (
                    len(chunk) == 1
                    and time.monotonic() - submitted >= hard_limit_s(timeout_s)
                    and backend.lost_by_timeout()
                )
                if backend.all_lost_together:  # the pool is broken: everything in flight is lost
                    lost += [(c, iso) for c, iso, _ in inflight.values()]
                    inflight.clear()
                    backend.restart()
                for k, (tasks_lost, iso) in enumerate(lost):
                    if iso or (not backend.isolate_suspects and len(tasks_lost) == 1):
                        if timed_out and k == 0:
                            msg = (
                                f"timed out after {timeout_s:g} s (its worker was ended at "
                                f"{hard_limit_s(timeout_s):g} s: the task did not return to "
                                "Python)"
                            )
                            record([_error_row(t, msg, "timeout") for t in tasks_lost])
                            continue
                        msg = f"worker process died running this task ({type(exc).__name__})"
                        record([_error_row(t, msg) for t in tasks_lost])
                    else:
                        suspects.extend(tasks_lost)
                break  # the in-flight set changed: wait again
            record(rows)
        store.maybe_flush()
