"""bipedlab.parallel: where tasks run, for every package that fans work out to processes.

The low-level executor layer below :mod:`bipedlab.sweep` and :mod:`bipedlab.passive` (both use it;
it imports neither): a local process pool (``forkserver``, every core by default) or Dask
distributed (a loopback-only, TLS-secured ``LocalCluster``, or an existing scheduler), both running
the same worker function :func:`run_chunk` on chunks of tasks, so a result row does not depend on
where it ran. Worker processes exit when the driver process dies, even by ``kill -9``.
"""

from bipedlab.parallel._backends import (
    DaskBackend,
    LocalBackend,
    auto_chunk,
    make_backend,
    validate_backend_args,
    validate_scheduler_address,
)
from bipedlab.parallel._rows import (
    STATUSES,
    TASK_STATUSES,
    TIMEOUT_EXIT,
    TaskFunction,
    TaskTimeout,
    WireTask,
    hard_limit_s,
    run_chunk,
    run_task,
    utc_now,
)

__all__ = [
    "STATUSES",
    "TASK_STATUSES",
    "TIMEOUT_EXIT",
    "DaskBackend",
    "LocalBackend",
    "TaskFunction",
    "TaskTimeout",
    "WireTask",
    "auto_chunk",
    "hard_limit_s",
    "make_backend",
    "run_chunk",
    "run_task",
    "utc_now",
    "validate_backend_args",
    "validate_scheduler_address",
]
