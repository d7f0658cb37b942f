"""Where tasks run: a local process pool (default, all cores) or Dask distributed.

Both executors run the same worker function, :func:`run_chunk`, on chunks of tasks, so a task's
result row does not depend on where it ran (only ``wall_time_s``, ``worker`` and ``finished_at``
differ).

* ``local``: a :class:`concurrent.futures.ProcessPoolExecutor` on the ``forkserver`` start method
  (no fork of a driver that has threads). Workers ignore SIGINT (the driver handles Ctrl-C) and
  exit when the driver dies, even by ``kill -9`` (:mod:`bipedlab.parallel._lifeline`).
* ``dask``: a ``distributed.LocalCluster`` the tool starts, bound to 127.0.0.1 only with no
  dashboard, or an existing scheduler given by address (``tcp://host:8786``).
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import math
import multiprocessing as mp
import os
import re
from collections.abc import Sequence
from typing import Any

from bipedlab._errors import BackendUnavailableError, ParameterError
from bipedlab.parallel._lifeline import (
    DRIVER_ENV,
    driver_environment,
    init_worker,
    process_token,
)
from bipedlab.parallel._rows import TIMEOUT_EXIT, TaskFunction, WireTask, run_chunk


class LocalBackend:
    """A process pool of ``workers`` processes (default: every core)."""

    name = "local"
    #: After a worker dies, rerun the suspect tasks one at a time to find the culprit.
    isolate_suspects = True

    def __init__(self, workers: int | None = None, *, preload: Sequence[str] = ()) -> None:
        self.workers = int(workers or os.cpu_count() or 1)
        ctx = mp.get_context("forkserver")
        # the fork server, started on the pool's first submit, reads this and dies with us
        os.environ[DRIVER_ENV] = driver_environment()
        # modules imported once in the fork server, so each forked worker starts with them
        ctx.set_forkserver_preload(
            ["bipedlab.parallel._forkserver_preload", "bipedlab.parallel", "numpy", *preload]
        )
        self._ctx = ctx
        self._procs: dict[int, Any] = {}  # every worker process of the current pool
        self._pool = self._new_pool()

    def _new_pool(self) -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=self._ctx,
            initializer=init_worker,
            initargs=(os.getpid(), process_token(os.getpid())),
        )

    def submit(
        self, func: TaskFunction, chunk: Sequence[WireTask], *, timeout_s: float | None = None
    ) -> cf.Future:
        """Run ``chunk`` on a worker; each task stopped after ``timeout_s`` (None: no limit)."""
        fut = self._pool.submit(run_chunk, func, list(chunk), timeout_s=timeout_s, hard=True)
        self._procs.update(getattr(self._pool, "_processes", None) or {})
        return fut

    def wait_any(self, handles: Sequence[cf.Future], timeout: float) -> list[cf.Future]:
        done, _ = cf.wait(handles, timeout=timeout, return_when=cf.FIRST_COMPLETED)
        self._procs.update(getattr(self._pool, "_processes", None) or {})
        return list(done)

    def lost_by_timeout(self) -> bool:
        """Whether a worker of the broken pool ended itself at a task's hard time limit."""
        return any(p.exitcode == TIMEOUT_EXIT for p in self._procs.values())

    @staticmethod
    def result(handle: cf.Future) -> list[dict[str, Any]]:
        return handle.result()

    @staticmethod
    def is_worker_lost(exc: BaseException) -> bool:
        return isinstance(exc, cf.process.BrokenProcessPool)

    @property
    def all_lost_together(self) -> bool:
        """A dead worker breaks the whole pool: every task in flight is lost with it."""
        return True

    def restart(self) -> None:
        self._terminate()
        self._procs = {}
        self._pool = self._new_pool()

    def _terminate(self) -> None:
        procs = list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(timeout=5)

    def close(self, *, cancel: bool = False) -> None:
        if cancel:
            self._terminate()
        else:
            self._pool.shutdown(wait=True)


#: How long connecting to an existing Dask scheduler may take [s].
CONNECT_TIMEOUT_S = 5.0

#: ``[protocol://]host:port`` of a Dask scheduler.
_ADDRESS = re.compile(
    r"^(?:(?:tcp|tls|ws|wss|ucx)://)?"
    r"(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]*[A-Za-z0-9])?):([0-9]{1,5})$"
)


def validate_scheduler_address(address: Any) -> str:
    """Check the form of a scheduler address (``tcp://host:8786``) without connecting.

    Raises:
        ParameterError: Naming ``scheduler`` and the address, if it is not of that form.
    """
    m = _ADDRESS.match(address) if isinstance(address, str) else None
    if m is None or not 0 < int(m.group(1)) < 65536:
        raise ParameterError(
            "scheduler", "an address like tcp://host:8786 (or tls://host:port)", address
        )
    return address


class DaskBackend:
    """Dask distributed: a loopback-only, TLS-secured ``LocalCluster`` or an existing scheduler.

    The local cluster listens on 127.0.0.1 only, on ephemeral ports, over TLS with temporary
    certificates made for this run (``distributed.Security.temporary()``: a fresh self-signed CA
    and key, mutual TLS, kept in memory): a client without them, e.g. another local user's, is
    refused. Its scheduler and workers serve no HTTP routes (no dashboard, no ``/health``,
    ``/metrics`` or ``/info``; their HTTP servers listen on ephemeral loopback ports and answer
    404). An existing scheduler is reached with the security of the Dask configuration
    (``distributed.comm.tls.*``).
    """

    name = "dask"
    #: Tasks of a lost worker are resubmitted one per chunk (concurrently: a Dask worker's death
    #: does not break the others).
    isolate_suspects = False

    def __init__(self, workers: int | None = None, scheduler: str | None = None) -> None:
        try:
            import distributed
        except ImportError as exc:  # pragma: no cover - a dependency of bipedlab
            raise BackendUnavailableError(
                "dask", str(exc), "install dask[distributed] or use --executor local"
            ) from None
        self._distributed = distributed
        self.cluster = None
        if scheduler:
            validate_scheduler_address(scheduler)
            try:
                self.client = distributed.Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S:g}s")
            except (OSError, TimeoutError, ValueError) as exc:
                reason = " ".join(str(exc).split()) or type(exc).__name__
                raise BackendUnavailableError(
                    f"dask scheduler {scheduler}",
                    f"cannot connect within {CONNECT_TIMEOUT_S:g} s ({reason})",
                    "check the address (tcp://host:8786) or leave --scheduler out to start a "
                    "local cluster",
                ) from None
        else:
            import dask

            n = int(workers or os.cpu_count() or 1)
            security = distributed.Security.temporary()
            settings = {
                "distributed.scheduler.http.routes": [],  # no HTTP routes at all
                "distributed.worker.http.routes": [],
                # a dead worker fails its tasks at once; the engine reruns them one at a time
                # (as with the local pool), so a task stuck at its hard limit costs 2 limits, not 8
                "distributed.scheduler.allowed-failures": 0,
            }
            with dask.config.set(settings):
                self.cluster = distributed.LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",  # loopback only: nothing off this machine can connect
                    protocol="tls://",
                    security=security,
                    scheduler_port=0,
                    dashboard_address="127.0.0.1:0",
                    scheduler_kwargs={"dashboard": False},
                    worker_dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
                self.client = distributed.Client(self.cluster, security=security)
        self.workers = max(1, sum(self.client.nthreads().values()))
        if scheduler and workers:
            self.workers = min(self.workers, int(workers))

    @property
    def all_lost_together(self) -> bool:
        return False

    def submit(
        self, func: TaskFunction, chunk: Sequence[WireTask], *, timeout_s: float | None = None
    ) -> Any:
        """Run ``chunk`` on a worker; each task stopped after ``timeout_s`` (None: no limit)."""
        # the hard limit ends the worker process: only on our own one-thread-per-worker cluster
        hard = self.cluster is not None
        return self.client.submit(
            run_chunk, func, list(chunk), timeout_s=timeout_s, hard=hard, pure=False
        )

    def lost_by_timeout(self) -> bool:
        """Whether a lost worker may have been ended at a hard time limit (own cluster only)."""
        return self.cluster is not None

    def wait_any(self, handles: Sequence[Any], timeout: float) -> list[Any]:
        try:
            done, _ = self._distributed.wait(
                list(handles), timeout=timeout, return_when="FIRST_COMPLETED"
            )
        except TimeoutError:
            return []
        return list(done)

    @staticmethod
    def result(handle: Any) -> list[dict[str, Any]]:
        return handle.result()

    def is_worker_lost(self, exc: BaseException) -> bool:
        return isinstance(exc, self._distributed.KilledWorker)

    def restart(self) -> None:  # pragma: no cover - nothing to restart: the scheduler recovers
        pass

    def close(self, *, cancel: bool = False) -> None:
        try:
            self.client.close(timeout=10)
        finally:
            if self.cluster is not None:
                self.cluster.close(timeout=10)


#: The most worker processes one run starts (a local pool, or a local Dask cluster): far above
#: any one machine's cores, low enough that a typo (``--workers 100000``) is an error, not a fork
#: storm.
MAX_WORKERS = 512


def validate_backend_args(executor: str, *, workers: int | None, scheduler: str | None) -> None:
    """Check the executor arguments without starting anything (raises ParameterError)."""
    if workers is not None and (
        isinstance(workers, bool) or int(workers) != workers or not 1 <= workers <= MAX_WORKERS
    ):
        raise ParameterError("workers", f"an integer in [1, {MAX_WORKERS}]", workers)
    if executor not in ("local", "dask"):
        raise ParameterError("executor", "'local' or 'dask'", executor)
    if executor == "local" and scheduler:
        raise ParameterError(
            "scheduler",
            "no scheduler address with --executor local",
            scheduler,
            hint="use --executor dask",
        )
    if scheduler is not None:
        validate_scheduler_address(scheduler)


def make_backend(
    executor: str, *, workers: int | None, scheduler: str | None, preload: Sequence[str] = ()
) -> Any:
    """The backend for ``executor`` (``"local"`` or ``"dask"``).

    ``preload``: modules the local pool's fork server imports once (the task's module), so its
    workers start with them imported.

    Raises:
        ParameterError: For an unknown executor, a bad worker count, or a scheduler address given
            with the local executor.
    """
    validate_backend_args(executor, workers=workers, scheduler=scheduler)
    if executor == "local":
        return LocalBackend(workers, preload=preload)
    return DaskBackend(workers, scheduler)


def auto_chunk(mean_task_s: float | None, remaining: int, workers: int) -> int:
    """Tasks per chunk: about 50 ms of work, yet at least 4 chunks per worker left to balance."""
    if mean_task_s is None or remaining <= 0:
        return 1
    by_time = 0.05 / max(mean_task_s, 1e-6)
    by_balance = remaining / (4 * workers)
    return int(max(1, min(256, math.floor(by_time), math.ceil(by_balance))))
