"""Helpers shared by the sub-commands: argument pre-processing, value checks, progress display."""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import tempfile
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from bipedlab._errors import ParameterError, StateError

#: A token that is a (list of) number(s) with a leading minus, never an option: ``-0.2,0.3``,
#: ``-1e-3``, ``-inf``, ``-.5``.
_NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)

#: Seconds a loop runs before any progress is shown (short runs stay silent).
PROGRESS_DELAY_S = 2.0
#: Seconds between two plain progress lines when stderr is not a terminal.
PROGRESS_EVERY_S = 15.0


# --- argv ---------------------------------------------------------------------------------------


def value_options(parser: argparse.ArgumentParser) -> set[str]:
    """Option strings (``--state``) that take exactly one value, in ``parser`` and every
    sub-parser below it; options that are flags anywhere are left out."""
    takes_value: set[str] = set()
    flags: set[str] = set()

    def visit(p: argparse.ArgumentParser) -> None:
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                for sp in a.choices.values():
                    visit(sp)
            elif a.option_strings:
                one = a.nargs is None and isinstance(
                    a, argparse._StoreAction | argparse._AppendAction
                )
                (takes_value if one else flags).update(a.option_strings)

    visit(parser)
    return takes_value - flags


def join_negative_values(argv: Iterable[str], options: set[str]) -> list[str]:
    """``["--state", "-0.2,0.3"]`` -> ``["--state=-0.2,0.3"]`` for the options in ``options``.

    argparse reads a token that starts with ``-`` as an option unless it is one plain negative
    number, so ``--state -0.2,0.3,-1.1,-0.4`` would fail with "expected one argument". A value
    that starts with a minus followed by a digit, ``.``, ``inf`` or ``nan`` is never an option of
    bipedlab, so it is attached to the option before it. Tokens after ``--`` are left alone.
    """
    out: list[str] = []
    it = iter(argv)
    for tok in it:
        if tok == "--":
            out.append(tok)
            out.extend(it)
            break
        if tok in options:
            nxt = next(it, None)
            if nxt is not None and _NEGATIVE_VALUE.match(nxt):
                out.append(f"{tok}={nxt}")
                continue
            out.append(tok)
            if nxt is not None:
                if nxt == "--":
                    out.append(nxt)
                    out.extend(it)
                    break
                out.append(nxt)
            continue
        out.append(tok)
    return out


def nonempty_path(text: str) -> Path:
    """argparse ``type`` for a path: an empty string is an error, not the current folder."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a path, got an empty string")
    return Path(text)


def nonempty_path_str(text: str) -> str:
    """:func:`nonempty_path` for commands that take the path as a string."""
    return str(nonempty_path(text))


# --- values -------------------------------------------------------------------------------------


def floats(text: str | None, name: str, *, count: int | tuple[int, ...] | None = None) -> Any:
    """Comma-separated finite numbers given as option ``name``; ``None`` stays ``None``.

    Args:
        text: The option's value (``None`` when the option was not given).
        name: The option, for the error message (``"--state"``).
        count: Accepted numbers of values, if restricted.

    Raises:
        StateError: For an empty string, a non-number, a non-finite value or a wrong count.
    """
    if text is None:
        return None
    parts = text.replace(" ", "").split(",")
    try:
        vals = [float(v) for v in parts]
    except ValueError:
        raise StateError(name, "comma-separated numbers", text) from None
    if not vals or not all(math.isfinite(v) for v in vals):
        raise StateError(name, "comma-separated finite numbers", text)
    counts = (count,) if isinstance(count, int) else count
    if counts is not None and len(vals) not in counts:
        what = " or ".join(str(c) for c in counts)
        raise StateError(name, f"{what} comma-separated numbers", text)
    return vals


def int_in(value: int, name: str, lo: int, hi: int | None = None) -> int:
    """``value`` if ``lo <= value <= hi``, else a :class:`ParameterError` naming ``name``."""
    if value < lo or (hi is not None and value > hi):
        expected = f"an integer in [{lo}, {hi}]" if hi is not None else f"an integer >= {lo}"
        raise ParameterError(name, expected, value)
    return value


def finite(value: float, name: str) -> float:
    """``value`` if it is finite, else a :class:`ParameterError` naming option ``name``."""
    if not math.isfinite(value):
        raise ParameterError(name, "a finite number", value)
    return value


def nonempty(text: str | None, name: str, expected: str) -> str | None:
    """``text`` unless it is an empty (or blank) string, which is an error naming ``name``."""
    if text is not None and not text.strip():
        raise ParameterError(name, expected, text)
    return text


def check_out_dir(path: Path, name: str = "--out") -> Path:
    """Make sure ``path`` is (or can be made) a writable folder, before any work starts.

    The folder is created if missing (the command would create it anyway). Writability is probed
    with a temporary file, since ``os.access`` says yes to root on a read-only file system.

    Raises:
        ParameterError: Naming ``name``, if ``path`` is a file, cannot be created or written.
    """
    if path.exists() and not path.is_dir():
        raise ParameterError(name, "a folder", str(path), hint="it names an existing file")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise ParameterError(
            name, "a folder that can be created and written", str(path), hint=exc.strerror
        ) from None
    return path


# --- progress -----------------------------------------------------------------------------------


class Progress:
    """Progress of a long loop on stderr, as a callback ``(done, total)``.

    Nothing is shown for the first :data:`PROGRESS_DELAY_S` seconds, so short runs (and errors
    raised before the loop) print nothing. On a terminal it is a tqdm bar; otherwise (a log file,
    a pipe) a plain line ``desc: done/total (pct %), elapsed`` every :data:`PROGRESS_EVERY_S`
    seconds and one at the end, so a log stays readable. Use it as a context manager: the bar is
    cleared when the block ends, also by an exception.

    Args:
        desc: What is counted (``"strides"``).
        stream: Where to write (default: ``sys.stderr`` at call time).
        clock: Seconds (for tests; default ``time.monotonic``).
    """

    def __init__(
        self,
        desc: str,
        *,
        stream: IO[str] | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.desc = desc
        self.stream = stream if stream is not None else sys.stderr
        self.clock = clock
        self.t0 = clock()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._bar: Any = None
        self._last_line: float | None = None
        self._shown = False

    def __call__(self, done: int, total: int) -> None:
        now = self.clock()
        if self.tty:
            if self._bar is None:
                from tqdm import tqdm

                self._bar = tqdm(
                    total=total,
                    desc=self.desc,
                    file=self.stream,
                    leave=False,
                    delay=max(0.0, PROGRESS_DELAY_S - (now - self.t0)),
                )
            self._bar.update(done - self._bar.n)
            return
        elapsed = now - self.t0
        if elapsed < PROGRESS_DELAY_S and not self._shown:
            return
        due = self._last_line is None or now - self._last_line >= PROGRESS_EVERY_S
        if due or (done >= total and self._last_line != now):
            pct = 100.0 * done / total if total else 100.0
            print(
                f"{self.desc}: {done}/{total} ({pct:.0f} %), {elapsed:.0f} s",
                file=self.stream,
                flush=True,
            )
            self._last_line = now
            self._shown = True

    def close(self) -> None:
        """Clear the bar (terminal) - nothing to do for plain lines."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def debug_tracebacks() -> bool:
    """Whether ``BIPEDLAB_TRACEBACK=1`` asks the CLI to show tracebacks instead of one line."""
    return os.environ.get("BIPEDLAB_TRACEBACK", "") not in ("", "0")
