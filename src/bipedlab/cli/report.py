"""``bipedlab report DIR``: a static HTML page for an experiment or sweep directory."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bipedlab._errors import ParameterError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``report`` sub-command."""
    p = sub.add_parser(
        "report",
        help="write a static HTML report (figures, metrics, video, heat maps) for a directory",
        description=(
            "Write DIR/report.html: the figures, metrics tables, video, sweep heat maps, the "
            "configuration and the versions used, found in an experiment or sweep directory. "
            "Files that cannot be used (a corrupt metrics.json) are listed on stderr, one line "
            "each; exit status 2 if nothing usable is left."
        ),
    )
    p.add_argument("directory", metavar="DIR", help="experiment or sweep output directory")
    p.add_argument("--title", default=None, help="page title (default: the directory name)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from bipedlab.report import build_report

    def skipped(rel: Path, why: str) -> None:
        print(f"bipedlab report: skipped {rel.as_posix()}: {why}", file=sys.stderr)

    if not args.directory.strip():
        raise ParameterError("DIR", "a directory", args.directory)
    print(build_report(args.directory, title=args.title, on_skip=skipped))
    return 0
