"""bipedlab.sweep: the one sweep engine of bipedlab.

A sweep file (TOML, never code) names a registered task and a design (grid, random with a seed, or
a list of points). The task's typed parameters are checked for every point before anything runs.
Each design point becomes a task with a stable id and its own seed, run under the sweep's time
limit on the executors of :mod:`bipedlab.parallel` (a local process pool, default, every core; or
Dask distributed: a loopback-only TLS ``LocalCluster`` or an existing scheduler); each finished
task becomes one row of a Parquet results store that survives Ctrl-C, killed workers and
``kill -9`` of the driver: rerunning the same command skips the finished tasks.

Tasks come from the packages that own them (the ``bipedlab.sweep_tasks`` entry points, or
:func:`register_task`); the engine imports none of them by name.

Example::

    from bipedlab.sweep import run_sweep, load_results

    summary = run_sweep("examples/toy_grid.toml", out="results/toy")
    df = load_results("results/toy")   # one row per task: param.*, metric.*, status, seed, ...

See ``docs/sweeps.md`` for the sweep file format and the task contract.
"""

from bipedlab.sweep._config import (
    GridAxis,
    GridDesign,
    ListDesign,
    RandomAxis,
    RandomDesign,
    SweepConfig,
    load_sweep_config,
    parse_sweep_config,
)
from bipedlab.sweep._design import Task, design_points, expand, task_id, task_seed
from bipedlab.sweep._engine import run_sweep
from bipedlab.sweep._params import Param
from bipedlab.sweep._progress import SweepSummary
from bipedlab.sweep._store import (
    METRIC_PREFIX,
    PARAM_PREFIX,
    load_results,
    part_files,
    write_atomic,
)
from bipedlab.sweep._tasks import (
    ENTRY_POINT_GROUP,
    STATUSES,
    TaskEntry,
    TaskFunction,
    get_task,
    register_task,
    task_entry,
    task_names,
)
from bipedlab.sweep._toy import EmptyParams, ToyParams  # registers the engine's own tasks

__all__ = [
    "ENTRY_POINT_GROUP",
    "METRIC_PREFIX",
    "PARAM_PREFIX",
    "STATUSES",
    "GridAxis",
    "GridDesign",
    "EmptyParams",
    "ListDesign",
    "Param",
    "RandomAxis",
    "RandomDesign",
    "SweepConfig",
    "SweepSummary",
    "Task",
    "TaskEntry",
    "TaskFunction",
    "ToyParams",
    "design_points",
    "expand",
    "get_task",
    "load_results",
    "load_sweep_config",
    "parse_sweep_config",
    "part_files",
    "register_task",
    "run_sweep",
    "task_entry",
    "task_id",
    "task_names",
    "task_seed",
    "write_atomic",
]
