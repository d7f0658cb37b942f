"""The worker side of an executor: run a task function on a chunk of tasks, one row per task.

A task function has the signature ``task(params, seed) -> {"status", "metrics", "message"}``
(the contract is documented in :mod:`bipedlab.sweep`); a raising task gives a row with status
``"error"`` and the exception's one-line message.
"""

from __future__ import annotations

import ctypes
import datetime as _dt
import faulthandler
import functools
import os
import signal
import socket
import threading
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


class TaskTimeout(BaseException):  # noqa: N818 - not an error of the caller: a signal to stop
    """Raised inside a task that passed its time limit (a ``BaseException``, so a task's own
    ``except Exception`` does not swallow it)."""


#: Exit status of a worker process ended at a task's hard limit (:mod:`faulthandler`'s).
TIMEOUT_EXIT = 1


def hard_limit_s(timeout_s: float) -> float:
    """When a worker whose task ignores its time limit kills itself [s after the task's start].

    The limit plus a grace of 2 s + 10 % of the limit (at most 60 s) for the task to return to
    Python, where the soft limit interrupts it.
    """
    return timeout_s + min(60.0, 2.0 + 0.1 * timeout_s)


#: (time armed [monotonic s], hard limit [s]) of this process's faulthandler watchdog, or None.
_ARMED: list[tuple[float, float]] = []


def _arm_hard_limit(timeout_s: float) -> None:
    """Make sure the process ends if the task starting now is still running at its hard limit.

    Re-arming costs a thread start and join (up to ~1 ms), so the watchdog armed for an earlier
    task of the chunk is kept while its deadline is at least ``timeout_s`` plus half the grace
    after now: the task is then ended between that and its own hard limit, never before.
    """
    hard = hard_limit_s(timeout_s)
    now = time.monotonic()
    if _ARMED:
        at, limit = _ARMED[0]
        if limit == hard and now - at <= 0.5 * (hard - timeout_s):
            return
    faulthandler.dump_traceback_later(hard, repeat=False, file=_devnull(), exit=True)
    _ARMED[:] = [(now, hard)]


def _disarm_hard_limit() -> None:
    if _ARMED:
        faulthandler.cancel_dump_traceback_later()
        _ARMED.clear()


@functools.cache
def _devnull() -> Any:
    return open(os.devnull, "w")  # noqa: SIM115 - kept open for faulthandler's C thread


class _Deadline:
    """Interrupts the running task at its time limit; kills the process at the hard limit.

    In the main thread (a pool worker) a ``SIGALRM`` timer raises :class:`TaskTimeout` (it also
    interrupts ``time.sleep``); in another thread (a Dask worker's) a timer thread raises it
    asynchronously in the task's thread, at its next Python instruction. A task stuck in
    compiled code (numba, C) that holds the GIL sees neither, and no Python thread can run: at
    :func:`hard_limit_s` :func:`faulthandler.dump_traceback_later`'s C watchdog thread (which
    needs no GIL) ends the process with :data:`TIMEOUT_EXIT` (only where ``hard``: a worker
    process that runs one task at a time, never the caller's own).
    """

    def __init__(self, timeout_s: float | None, *, hard: bool, label: str) -> None:
        self.timeout_s = timeout_s
        self.hard = hard
        self.label = label
        self._lock = threading.Lock()
        self._active = False
        self._timers: list[threading.Timer] = []
        self._old_handler: Any = None
        self._use_alarm = False
        self._thread = threading.get_ident()

    def __enter__(self) -> _Deadline:
        if self.timeout_s is None:
            return self
        self._active = True
        self._use_alarm = threading.current_thread() is threading.main_thread() and hasattr(
            signal, "setitimer"
        )
        if self._use_alarm:
            self._old_handler = signal.signal(signal.SIGALRM, self._on_alarm)
            signal.setitimer(signal.ITIMER_REAL, self.timeout_s)
        else:
            self._start_timer(self.timeout_s, self._raise_in_thread)
        if self.hard:
            _arm_hard_limit(self.timeout_s)
        return self

    def _start_timer(self, after: float, fn: Any) -> None:
        t = threading.Timer(after, fn)
        t.daemon = True
        t.start()
        self._timers.append(t)

    def _on_alarm(self, signum: int, frame: Any) -> None:
        if self._active:
            raise TaskTimeout

    def _raise_in_thread(self) -> None:
        with self._lock:
            if self._active:
                ctypes.pythonapi.PyThreadState_SetAsyncExc(
                    ctypes.c_ulong(self._thread), ctypes.py_object(TaskTimeout)
                )

    def __exit__(self, *exc: Any) -> None:
        if self.timeout_s is None:
            return
        with self._lock:
            self._active = False
            if not self._use_alarm:  # clear a TaskTimeout set but not raised yet
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(self._thread), None)
        for t in self._timers:
            t.cancel()
        if self._use_alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, self._old_handler)


def run_task(
    func: TaskFunction, task: WireTask, *, timeout_s: float | None = None, hard: bool = False
) -> dict[str, Any]:
    """Run one task and build its result row.

    A raising task gives a row with status ``"error"``; one that passes ``timeout_s`` is
    interrupted and gives status ``"timeout"`` (message ``"timed out after X s"``).

    Args:
        func: The task function ``(params, seed) -> dict``.
        task: ``(task_id, params, seed, replicate)``.
        timeout_s: Time limit of the task [s], or ``None`` for none.
        hard: Whether this process may end itself when the task ignores the limit (worker
            processes only; see :func:`hard_limit_s`).
    """
    import bipedlab

    tid, params, seed, replicate = task
    t0 = time.perf_counter()
    try:
        with _Deadline(timeout_s, hard=hard, label=tid):
            result = func(dict(params), seed)
        status, metrics, message = _normalize(result)
    except TaskTimeout:
        status, metrics, message = "timeout", {}, f"timed out after {timeout_s:g} s"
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


def run_chunk(
    func: TaskFunction,
    tasks: Sequence[WireTask],
    *,
    timeout_s: float | None = None,
    hard: bool = False,
) -> list[dict[str, Any]]:
    """Run tasks one after another in this process; one result row per task (see run_task)."""
    try:
        return [run_task(func, t, timeout_s=timeout_s, hard=hard) for t in tasks]
    finally:
        if hard:
            _disarm_hard_limit()  # an idle worker must not be ended
