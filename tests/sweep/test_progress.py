"""Sweep progress stays readable in a log: plain lines at most every PLAIN_EVERY_S seconds when
the stream is not a terminal (a tqdm bar there would be one line of carriage returns)."""

from __future__ import annotations

import io

from bipedlab.sweep._progress import PLAIN_EVERY_S, Progress


class _Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_plain_lines_when_not_a_terminal() -> None:
    out = io.StringIO()  # isatty() is False
    clock = _Clock()
    bar = Progress(10, 2, desc="demo", stream=out, clock=clock)
    for k in range(8):
        clock.t = (k + 1) * PLAIN_EVERY_S / 2  # a task every half period
        bar.update([{"status": "fell" if k == 0 else ("error" if k == 1 else "ok")}])
    bar.close()
    text = out.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    # finished tasks at the half-period ticks 2, 4, 6, 8 -> one line per full period
    assert len(lines) == 4, lines
    assert lines[0] == f"demo: 4/10 tasks (40 %), fell 1, failed 1, {PLAIN_EVERY_S:.0f} s"
    assert lines[-1].startswith("demo: 10/10 tasks (100 %), fell 1, failed 1")


def test_disabled_writes_nothing() -> None:
    out = io.StringIO()
    clock = _Clock()
    bar = Progress(3, stream=out, enabled=False, clock=clock)
    clock.t = 10 * PLAIN_EVERY_S
    bar.update([{"status": "ok"}] * 3)
    bar.close()
    assert out.getvalue() == ""
