"""Progress of a running sweep: a tqdm bar on stderr (rate, ETA) and the closing summary."""

from __future__ import annotations

import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

#: The statuses that count as a failed task (an outcome like ``"fell"`` is not a failure).
FAILED_STATUSES: tuple[str, ...] = ("error", "timeout")


@dataclass(frozen=True)
class SweepSummary:
    """What a run of a sweep did.

    Attributes:
        name: Sweep name.
        task: Task name.
        out_dir: The results directory.
        executor: ``"local"`` or ``"dask"``.
        workers: Worker processes used.
        total: Tasks in the sweep.
        skipped: Tasks already recorded before this run (not rerun).
        done: Tasks finished in this run (any status).
        failed: Tasks of this run that failed: recorded with status ``"error"`` or
            ``"timeout"``.
        by_status: Recorded tasks per status over the whole directory (this and earlier runs).
        remaining: Tasks of the sweep not recorded yet (non-zero after an interruption).
        wall_time_s: Wall-clock time of this run [s].
        interrupted: Whether this run was stopped by Ctrl-C.
        timed_out: Tasks of this run recorded with status ``"timeout"`` (counted in ``failed``).
    """

    name: str
    task: str
    out_dir: Path
    executor: str
    workers: int
    total: int
    skipped: int
    done: int
    failed: int
    by_status: dict[str, int] = field(default_factory=dict)
    remaining: int = 0
    wall_time_s: float = 0.0
    interrupted: bool = False
    timed_out: int = 0

    @property
    def complete(self) -> bool:
        """Whether every task of the sweep is recorded."""
        return self.remaining == 0

    @property
    def failed_recorded(self) -> int:
        """Recorded tasks of the whole directory that failed (status error or timeout)."""
        return sum(self.by_status.get(s, 0) for s in FAILED_STATUSES)

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly form (written to ``summary.json``)."""
        return {
            "name": self.name,
            "task": self.task,
            "out_dir": str(self.out_dir),
            "executor": self.executor,
            "workers": self.workers,
            "total": self.total,
            "skipped": self.skipped,
            "done": self.done,
            "failed": self.failed,
            "by_status": dict(self.by_status),
            "remaining": self.remaining,
            "wall_time_s": round(self.wall_time_s, 3),
            "interrupted": self.interrupted,
            "timed_out": self.timed_out,
            "failed_recorded": self.failed_recorded,
            "complete": self.complete,
        }

    def __str__(self) -> str:
        statuses = ", ".join(f"{n} {s}" for s, n in sorted(self.by_status.items())) or "none"
        head = (
            "interrupted" if self.interrupted else ("complete" if self.complete else "incomplete")
        )
        return (
            f"sweep {self.name!r} {head}: {self.done} done, {self.failed} failed, "
            f"{self.skipped} skipped, {self.remaining} remaining of {self.total} "
            f"in {self.wall_time_s:.1f} s ({self.executor}, {self.workers} workers); "
            f"recorded: {statuses}"
        )


#: Seconds between two plain progress lines when stderr is not a terminal (a log file, a pipe).
PLAIN_EVERY_S = 15.0


class Progress:
    """Progress of a sweep on stderr, counting finished tasks with the failed/fell counts.

    On a terminal it is a tqdm bar (rate, ETA). Elsewhere (a log file, a pipe, CI) a bar would be
    one ever-growing line of carriage returns, so it writes a plain line
    ``name: done/total tasks (pct %), fell F, failed E, elapsed`` at most every
    :data:`PLAIN_EVERY_S` seconds and none at the end (the summary line follows).

    Args:
        total: Tasks in the sweep.
        initial: Tasks already finished (skipped); rate and ETA count only this run's tasks.
        desc: Label (the sweep name).
        enabled: Show progress at all.
        stream: Where to write (stderr).
        clock: Seconds (for tests; default ``time.monotonic``).
    """

    def __init__(
        self,
        total: int,
        initial: int = 0,
        *,
        desc: str = "sweep",
        enabled: bool = True,
        stream: TextIO | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.counts: Counter[str] = Counter()
        self.total = total
        self.finished = initial
        self.desc = desc
        self.clock = clock
        self.t0 = clock()
        self._last_line = self.t0
        self._bar = None
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        if enabled and self.tty:
            from tqdm import tqdm

            self._bar = tqdm(
                total=total,
                initial=initial,
                desc=desc,
                unit="task",
                file=self.stream,
                dynamic_ncols=True,
                smoothing=0.1,
                mininterval=0.2,
            )

    def update(self, rows: Iterable[dict[str, Any]]) -> None:
        """Count finished rows and advance the bar (or write a plain line when one is due)."""
        n = 0
        for r in rows:
            self.counts[r["status"]] += 1
            n += 1
        if not n:
            return
        self.finished += n
        fell = self.counts["fell"]
        failed = self.counts["error"] + self.counts["timeout"]
        if self._bar is not None:
            self._bar.set_postfix({"fell": fell, "failed": failed}, refresh=False)
            self._bar.update(n)
        elif self.enabled:
            now = self.clock()
            if now - self._last_line >= PLAIN_EVERY_S:
                self._last_line = now
                pct = 100.0 * self.finished / self.total if self.total else 100.0
                print(
                    f"{self.desc}: {self.finished}/{self.total} tasks ({pct:.0f} %), "
                    f"fell {fell}, failed {failed}, {now - self.t0:.0f} s",
                    file=self.stream,
                    flush=True,
                )

    def close(self, summary: SweepSummary | None = None) -> None:
        """Close the bar and print the summary line (when enabled)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        if self.enabled and summary is not None:
            print(str(summary), file=self.stream, flush=True)
