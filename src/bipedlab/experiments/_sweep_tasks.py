"""The experiments' sweep tasks and their typed parameters, registered with the sweep engine.

``pyproject.toml`` names this module in the ``bipedlab.sweep_tasks`` entry points; the engine
imports it only when a sweep names ``landing_trial`` or ``running_trial`` (importing it does not
import MuJoCo: the trials import the simulator when they run).

* ``landing_trial`` (:func:`bipedlab.experiments.landing.landing_trial`): the parameter names and
  types it reads, checked before any task runs; the ranges are checked by the landing scenario
  when the trial builds it.
* ``running_trial`` (:func:`bipedlab.experiments._running_trial.running_trial`): the names and
  types it reads, and the pattern and realism values checked up front by the parameter objects
  that own them (:class:`~bipedlab.patterns.running.RunningPatternParams`,
  :class:`~bipedlab.experiments._running_controller.RunningRealism`).
"""

from __future__ import annotations

import typing
from typing import Any

from bipedlab.experiments._running_controller import RunningRealism
from bipedlab.experiments._running_trial import (
    _PATTERN_FIELDS,
    _REALISM_FIELDS,
    running_trial,
)
from bipedlab.experiments.landing import TASK_CONTROLLERS, landing_trial
from bipedlab.patterns.running import RunningPatternParams
from bipedlab.sweep import Param, register_task

__all__ = ["LANDING_PARAMS", "RUNNING_PARAMS", "landing_trial", "running_trial"]

#: The parameters ``landing_trial`` reads (docs/landing_experiment.md), with their types.
LANDING_PARAMS: tuple[Param, ...] = (
    Param("controller", str, choices=TASK_CONTROLLERS, required=True),
    Param("ground_error_m", float, unit="m"),
    Param("ground_height_error", float, unit="m", doc="alias of ground_error_m"),
    Param("leg_length_diff_m", float, unit="m"),
    Param("speed_factor", float),
    Param("speed", float, unit="m/s"),
    Param("fsr_noise_N", float, unit="N"),
    Param("control_period_s", float, unit="s"),
    Param("steps", int),
    Param("noise", bool),
    Param("damping_v_mps", float, unit="m/s"),
    Param("damping_omega_per_s", float, unit="1/s"),
    Param("damping_sigma_on", float),
    Param("servo_delay_s", float, unit="s"),
    Param("robot", str, choices=("hansaram7",)),
    Param("walker_feedback", bool),
    Param("tuned_v_mps", float, unit="m/s"),
    Param("tuned_omega_per_s", float, unit="1/s"),
    Param("tuned_sigma_on", float),
)


def _typed(cls: type, names: tuple[str, ...]) -> tuple[Param, ...]:
    hints = typing.get_type_hints(cls)
    return tuple(Param(n, hints[n]) for n in names)


#: The parameters ``running_trial`` reads, with their types.
RUNNING_PARAMS: tuple[Param, ...] = (
    Param("speed", float, lo=0.0, hi=2.0, unit="m/s", required=True),
    Param("noise_seed", int, lo=0),
    Param("closed_loop", bool),
    Param("momentum_iterations", int, lo=0),
    *_typed(RunningPatternParams, _PATTERN_FIELDS),
    *_typed(RunningRealism, _REALISM_FIELDS),
)


def _check_running(params: dict[str, Any]) -> None:
    """Build the pattern and realism parameter objects: their own range checks judge."""
    RunningPatternParams.from_seed001(
        speed=params["speed"], **{k: params[k] for k in _PATTERN_FIELDS if k in params}
    )
    RunningRealism(seed=0, **{k: params[k] for k in _REALISM_FIELDS if k in params})


register_task(
    "landing_trial",
    landing_trial,
    description="seed 000 landing trial: hansaram7 walks with a landing controller under a "
    "disturbance",
    params=LANDING_PARAMS,
)
register_task(
    "running_trial",
    running_trial,
    description="seed 001 running trial: reproduce running's closed loop at a designed speed "
    "and noise seed",
    params=RUNNING_PARAMS,
    check=_check_running,
)
