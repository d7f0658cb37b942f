"""``bipedlab sweep SWEEP.toml``: run or resume a sweep (see ``docs/sweeps.md``)."""

from __future__ import annotations

import argparse
import sys

from bipedlab.cli._args import nonempty_path_str


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` sub-command."""
    p = sub.add_parser(
        "sweep",
        help="run or resume a parameter sweep from a TOML sweep file",
        description=(
            "Run every task of a sweep file not yet recorded in the results directory; rerun the "
            "same command after an interruption to resume."
        ),
    )
    p.add_argument("sweep_file", metavar="SWEEP.toml", nargs="?", help="the sweep file")
    p.add_argument(
        "--executor",
        choices=("local", "dask"),
        default="local",
        help="local process pool (default) or Dask distributed",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="existing Dask scheduler (tcp://host:8786); default: a LocalCluster on 127.0.0.1",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="worker processes (default: all cores)",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        type=nonempty_path_str,
        default=None,
        help="results directory (default: results/<name>)",
    )
    p.add_argument(
        "--no-progress", action="store_true", help="no progress bar or summary on stderr"
    )
    p.add_argument("--list-tasks", action="store_true", help="list the registered tasks and exit")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from bipedlab._errors import ParameterError
    from bipedlab.sweep import run_sweep, task_entry, task_names

    if args.list_tasks:
        for name in task_names():
            print(f"{name:22s} {task_entry(name).description}")
        return 0
    if args.sweep_file is None:
        raise ParameterError("SWEEP.toml", "a sweep file (or --list-tasks)", None)
    executor = "dask" if args.scheduler and args.executor == "local" else args.executor
    summary = run_sweep(
        args.sweep_file,
        executor=executor,
        scheduler=args.scheduler,
        workers=args.workers,
        out=args.out,
        progress=not args.no_progress,
    )
    print(summary.out_dir)
    if not summary.complete:
        print(f"bipedlab: {summary.remaining} tasks not recorded; rerun to resume", file=sys.stderr)
        return 1
    failed = summary.failed_recorded
    if failed:
        by = summary.by_status
        print(
            f"bipedlab: {failed} of {summary.total} tasks failed ({by.get('error', 0)} error, "
            f"{by.get('timeout', 0)} timeout); their messages are in the results' message column",
            file=sys.stderr,
        )
        return 1
    return 0
