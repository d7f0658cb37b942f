"""The ``bipedlab`` command line: a thin layer over the library.

Each sub-command lives in its own module of this package and exposes ``register(subparsers)``,
which adds its parser and sets ``func`` (a callable taking the parsed namespace and returning an
exit status). Errors derived from :class:`bipedlab.BipedlabError` become one line on stderr and
exit status 2; argument errors too, and numerical failures (an ``ArithmeticError`` or a singular
matrix met with extreme inputs). Other exceptions are bugs and keep their traceback; with
``BIPEDLAB_TRACEBACK=1`` in the environment every error shows its traceback.

A value that starts with a minus (``--state -0.2,0.3,-1.1,-0.4``) is taken as the value of the
option before it, not as an option.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from bipedlab import __version__
from bipedlab._errors import BipedlabError
from bipedlab.cli._args import debug_tracebacks, join_negative_values, value_options

#: Sub-command modules, in the order ``bipedlab --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = (
    "reproduce",
    "passive",
    "walk",
    "robots",
    "sweep",
    "report",
)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The full ``bipedlab`` parser with every sub-command registered."""
    parser = _Parser(prog="bipedlab", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"bipedlab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"bipedlab.cli.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    import numpy as np

    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(join_negative_values(argv, value_options(parser)))
    if debug_tracebacks():
        return int(args.func(args) or 0)
    try:
        return int(args.func(args) or 0)
    except BipedlabError as exc:
        print(f"bipedlab: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # e.g. --out names an existing file, a read-only folder, a full disk
        print(
            f"bipedlab: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "),
            file=sys.stderr,
        )
        return 2
    except (ArithmeticError, np.linalg.LinAlgError) as exc:
        # extreme inputs (a mass of 1e300) that the parameter checks let through
        print(
            f"bipedlab: error: numerical failure ({type(exc).__name__}: {exc}); the inputs are "
            "probably out of a sensible range (BIPEDLAB_TRACEBACK=1 shows where)",
            file=sys.stderr,
        )
        return 2
    except KeyboardInterrupt:
        print("bipedlab: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
