"""Registry of the paper reproductions run by ``bipedlab reproduce``.

Each entry maps a short paper key (``passive``, ``landing``, ``running``) to a function
``run(out_dir: pathlib.Path, *, quick: bool = False) -> dict`` that writes figures, data and a
``metrics.json`` under ``out_dir`` and returns a JSON-friendly summary. Imports are lazy so that
``bipedlab reproduce passive`` does not import MuJoCo.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bipedlab._errors import UnknownNameError

#: paper key -> (module, function, one-line description)
PAPERS: dict[str, tuple[str, str, str]] = {
    "passive": (
        "bipedlab.experiments.passive_seed002",
        "run",
        "seed 002: passive biped with knees — gait, stability, energy, compliant cross-check",
    ),
    "running": (
        "bipedlab.experiments.running",
        "run",
        "seed 001: HRP-2LR running controller — pattern, open/closed loop, stepping, ablation",
    ),
    "landing": (
        "bipedlab.experiments.landing",
        "run",
        "seed 000: landing-force control of HanSaRam-VII — PO/PC vs damping vs none",
    ),
}


def get(paper: str) -> Callable[..., dict[str, Any]]:
    """The ``run`` function of a paper key."""
    if paper not in PAPERS:
        raise UnknownNameError("paper", paper, list(PAPERS))
    module, func, _ = PAPERS[paper]
    return getattr(importlib.import_module(module), func)


def run(
    paper: str, out_dir: Path, *, quick: bool = False, robot: str | None = None
) -> dict[str, Any]:
    """Run one paper's reproduction into ``out_dir / paper`` (``robot``: a robot file, for the
    papers that take one: ``landing``)."""
    target = Path(out_dir) / paper
    target.mkdir(parents=True, exist_ok=True)
    if robot is None:
        return get(paper)(target, quick=quick)
    return get(paper)(target, quick=quick, robot=robot)
