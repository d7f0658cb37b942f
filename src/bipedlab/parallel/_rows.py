"""The worker side of an executor: run a task function on a chunk of tasks, one row per task.

A task function has the signature ``task(params, seed) -> {"status", "metrics", "message"}``
(the contract is documented in :mod:`bipedlab.sweep`); a raising task gives a row with status
``"error"`` and the exception's one-line message.
"""

from __future__ import annotations

import datetime as _dt
import os
import socket
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

TaskFunction = Callable[[dict[str, Any], int], dict[str, Any]]

#: The statuses a result row can carry (``"timeout"``: the task passed its time limit).
STATUSES: tuple[str, ...] = ("ok", "fell", "error", "timeout")

#: The statuses a task function may return itself.
TASK_STATUSES: tuple[str, ...] = ("ok", "fell", "error")


def utc_now() -> str:
    """The current UTC time, ISO 8601, seconds."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


#: (task_id, params, seed, replicate) as sent to a worker.
WireTask = tuple[str, dict[str, Any], int, int]

_MAX_MESSAGE = 500


def _one_line(text: str) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= _MAX_MESSAGE else text[: _MAX_MESSAGE - 3] + "..."


def _scalar(name: str, value: Any) -> Any:
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, bool | int | float | str):
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 2**63:
            return float(value)
        return value
    raise TypeError(f"metric {name!r} is not a scalar (got {type(value).__name__})")


def _normalize(result: Any) -> tuple[str, dict[str, Any], str]:
    """(status, metrics, message) of a task's return value; raises TypeError if malformed."""
    if not isinstance(result, dict):
        raise TypeError(f"task returned {type(result).__name__}, expected a dict with 'status'")
    extra = set(result) - {"status", "metrics", "message"}
    if extra:
        raise TypeError(f"task returned unknown keys {sorted(extra)}")
    status = result.get("status")
    if status not in TASK_STATUSES:
        raise TypeError(
            f"task returned status {status!r}, expected one of {', '.join(TASK_STATUSES)}"
        )
    metrics = result.get("metrics", {}) or {}
    if not isinstance(metrics, dict):
        raise TypeError(f"task returned metrics of type {type(metrics).__name__}, expected a dict")
    clean = {str(k): _scalar(str(k), v) for k, v in metrics.items()}
    return status, clean, _one_line(result.get("message", "") or "")


def run_task(func: TaskFunction, task: WireTask) -> dict[str, Any]:
    """Run one task and build its result row; a raising task gives a row with status error."""
    import bipedlab

    tid, params, seed, replicate = task
    t0 = time.perf_counter()
    try:
        status, metrics, message = _normalize(func(dict(params), seed))
    except Exception as exc:  # noqa: BLE001 - every task failure is recorded, never raised
        status, metrics = "error", {}
        message = _one_line(f"{type(exc).__name__}: {exc}")
    wall = time.perf_counter() - t0
    return {
        "task_id": tid,
        "status": status,
        "message": message,
        "params": params,
        "metrics": metrics,
        "seed": seed,
        "replicate": replicate,
        "bipedlab_version": bipedlab.__version__,
        "wall_time_s": wall,
        "worker": f"{socket.gethostname()}:{os.getpid()}",
        "finished_at": utc_now(),
    }


def run_chunk(func: TaskFunction, tasks: Sequence[WireTask]) -> list[dict[str, Any]]:
    """Run tasks one after another in this process; one result row per task."""
    return [run_task(func, t) for t in tasks]
