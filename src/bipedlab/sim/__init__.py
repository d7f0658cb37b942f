"""bipedlab.sim: the MuJoCo adapter, the closed-loop runner, logs, plots and video.

The names that need MuJoCo (``Simulator``, ``run_closed_loop``, ...) load it on first use. The
controllers and their data types live in :mod:`bipedlab.controllers` (pure numpy); the names
``Observation``, ``JointCommand``, ``WalkingController``, ``WalkingControllerParams``,
``com_in_body`` and ``pattern_com_height`` are re-exported here for compatibility.
"""

from __future__ import annotations

import importlib
from typing import Any

from bipedlab.sim._types import JointCommand, Observation, RunStatus, TrueState

_LAZY = {
    "SimOptions": "bipedlab.sim._simulator",
    "Simulator": "bipedlab.sim._simulator",
    "UserSimulator": "bipedlab.sim._user_sim",
    "RunResult": "bipedlab.sim._loop",
    "run_closed_loop": "bipedlab.sim._loop",
    "RunLog": "bipedlab.sim._log",
    "VideoRecorder": "bipedlab.sim._video",
    "video_available": "bipedlab.sim._video",
    "plot_run": "bipedlab.sim._plots",
    "WalkResult": "bipedlab.sim._walk",
    "walk": "bipedlab.sim._walk",
    "zmp_statistics": "bipedlab.sim._walk",
    "pattern_com_height": "bipedlab.robots",
    "com_in_body": "bipedlab.robots",
    "WalkingController": "bipedlab.controllers.walking",
    "WalkingControllerParams": "bipedlab.controllers.walking",
}

__all__ = ["JointCommand", "Observation", "RunStatus", "TrueState", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'bipedlab.sim' has no attribute {name!r}")
