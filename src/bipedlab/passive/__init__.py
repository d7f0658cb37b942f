"""Passive dynamic walkers: exact hybrid dynamics, gaits, stability, basins, energy.

Models: the rimless wheel, Garcia's simplest walker, the compass gait and the kneed walker (point
or arc feet, point-mass or rigid links), with named parameter sets including seed 002's Table 1.

Example:
    >>> from bipedlab.passive import get_model
    >>> gait = get_model("simplest").find_gait()
    >>> round(gait.state[0], 7)
    0.2003109
"""

from bipedlab.passive._model import (
    Gait,
    GaitNotFound,
    GaitSearchFailure,
    PassiveModel,
    SimulationResult,
    StrideResult,
)
from bipedlab.passive._registry import get_model, list_models, model_names
from bipedlab.passive._status import Status
from bipedlab.passive.compass import CompassGait, CompassParams
from bipedlab.passive.kneed import KneedParams, KneedWalker
from bipedlab.passive.rimless import RimlessParams, RimlessWheel
from bipedlab.passive.simplest import SimplestParams, SimplestWalker

__all__ = [
    "CompassGait",
    "CompassParams",
    "Gait",
    "GaitNotFound",
    "GaitSearchFailure",
    "KneedParams",
    "KneedWalker",
    "PassiveModel",
    "RimlessParams",
    "RimlessWheel",
    "SimplestParams",
    "SimplestWalker",
    "SimulationResult",
    "Status",
    "StrideResult",
    "get_model",
    "list_models",
    "model_names",
]
