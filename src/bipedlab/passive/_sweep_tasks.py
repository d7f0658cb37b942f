"""Sweep tasks for the passive walkers of :mod:`bipedlab.passive`.

* ``passive_stride``: find the period-1 gait of a model on a slope (Newton on the stride map),
  then walk ``strides`` strides from it (optionally with one section coordinate perturbed). One
  task per slope gives a continuation-style sweep (where does the gait exist, where is it
  stable).
* ``passive_basin_point``: one cell of a basin of attraction: the gait's section state with two
  section coordinates offset by ``delta_a``, ``delta_b``; does the walker come within ``tol`` of
  the gait within ``strides`` strides? The same classification as
  :func:`bipedlab.passive.basin.basin_slice` (same integrator tolerances and test), one task per
  cell, so the sweep engine parallelises, records and resumes it.

Both are deterministic (the seed is unused: nothing is random). A fall is status ``"fell"`` with
the walker's status (``fell_forward``, ...) as metric ``outcome`` and its explanation as message.

The tasks reach the sweep engine through the ``bipedlab.sweep_tasks`` entry points of
``pyproject.toml``; each declares its parameters by the frozen dataclass its first argument is
annotated with (:class:`PassiveStrideParams`, :class:`PassiveBasinPointParams`), which checks
them when built, so a sweep file with a bad value is rejected before any task runs. This module
does not import the sweep engine.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from bipedlab._errors import ParameterError, UnknownNameError
from bipedlab._params import check_int, check_range

#: Most strides one task may walk (as :func:`bipedlab.passive.basin.basin_slice` allows).
MAX_STRIDES = 10_000
#: Largest offset of a section coordinate from the gait [rad or rad/s].
MAX_OFFSET = 10.0

#: Integrator tolerances of basin cells: those of ``bipedlab.passive.basin.basin_slice``.
BASIN_RTOL, BASIN_ATOL = 1e-8, 1e-10


@functools.lru_cache(maxsize=64)
def _model_and_gait(model: str, slope: float | None) -> tuple[Any, Any]:
    """The model (on ``slope`` if given) and its gait; cached per worker process."""
    from bipedlab.passive import get_model

    m = get_model(model)
    if slope is not None:
        m = m.with_slope(float(slope))
    return m, m.find_gait()


def _checked_model(model: str, slope: float | None) -> Any:
    """The model (on ``slope``), its own checks naming ``model`` or ``slope`` if they fail."""
    from bipedlab.passive import get_model, model_names

    try:
        m = get_model(model)
    except UnknownNameError:
        raise ParameterError("model", f"one of {', '.join(model_names())}", model) from None
    return m if slope is None else m.with_slope(slope)


def _check_name(field: str, name: str | None, names: tuple[str, ...]) -> None:
    if name is not None and name not in names:
        raise ParameterError(field, f"a section coordinate of the model ({', '.join(names)})", name)


@dataclass(frozen=True, kw_only=True)
class PassiveStrideParams:
    """Parameters of the ``passive_stride`` task.

    Attributes:
        model: A passive model name (:func:`bipedlab.passive.model_names`).
        slope: Slope [rad], as the model accepts it (``None``: the model's own).
        strides: Strides to walk from the gait [-], integer in [1, 10000].
        perturb_index: A section coordinate of the model to perturb (e.g. ``"w1"``), or ``None``.
        perturb: Offset added to it [rad or rad/s], in [-10, 10].
    """

    model: str
    slope: float | None = None
    strides: int = 10
    perturb_index: str | None = None
    perturb: float = 0.0

    def __post_init__(self) -> None:
        m = _checked_model(self.model, self.slope)
        check_int("strides", self.strides, 1, MAX_STRIDES)
        _check_name("perturb_index", self.perturb_index, tuple(m.section_names))
        check_range("perturb", self.perturb, -MAX_OFFSET, MAX_OFFSET)


@dataclass(frozen=True, kw_only=True)
class PassiveBasinPointParams:
    """Parameters of the ``passive_basin_point`` task.

    Attributes:
        model: A passive model name with at least two section coordinates.
        slope: Slope [rad], as the model accepts it (``None``: the model's own).
        strides: Most strides to walk [-], integer in [1, 10000].
        index_a: First section coordinate to offset (``None``: the model's first).
        delta_a: Its offset from the gait [rad or rad/s], in [-10, 10].
        index_b: Second section coordinate (``None``: the model's second).
        delta_b: Its offset [rad or rad/s], in [-10, 10].
        tol: Max-norm distance to the gait's section state that counts as converged [-], in
            (0, 1].
    """

    model: str
    slope: float | None = None
    strides: int = 20
    index_a: str | None = None
    delta_a: float
    index_b: str | None = None
    delta_b: float
    tol: float = 1e-4

    def __post_init__(self) -> None:
        m = _checked_model(self.model, self.slope)
        names = tuple(m.section_names)
        if len(names) < 2:
            raise ParameterError(
                "model", "a model with two or more section coordinates", self.model
            )
        check_int("strides", self.strides, 1, MAX_STRIDES)
        _check_name("index_a", self.index_a, names)
        _check_name("index_b", self.index_b, names)
        check_range("delta_a", self.delta_a, -MAX_OFFSET, MAX_OFFSET)
        check_range("delta_b", self.delta_b, -MAX_OFFSET, MAX_OFFSET)
        check_range("tol", self.tol, 0.0, 1.0, lo_open=True)


def _gait_metrics(gait: Any) -> dict[str, Any]:
    mods = np.sort(np.abs(np.asarray(gait.multipliers)))[::-1]
    return {
        "gait_found": True,
        "period": float(gait.period),
        "step_length": float(gait.step_length),
        "speed": float(gait.speed),
        "stable": bool(gait.stable),
        "max_multiplier": float(mods[0]) if mods.size else float("nan"),
    }


def passive_stride(p: PassiveStrideParams, seed: int) -> dict[str, Any]:
    """Passive walker: find the gait on a slope, then walk N strides from it.

    Parameters: :class:`PassiveStrideParams`.

    Metrics: ``gait_found``, ``period``, ``step_length``, ``speed``, ``stable``,
    ``max_multiplier`` (largest Floquet multiplier modulus), ``strides_completed``, ``outcome``.
    Status ``"ok"`` when the gait exists and all strides complete, else ``"fell"``.
    """
    from bipedlab.passive import GaitNotFound

    model, gait = _model_and_gait(p.model, p.slope)
    strides = p.strides
    if isinstance(gait, GaitNotFound):
        return {
            "status": "fell",
            "metrics": {"gait_found": False, "strides_completed": 0, "outcome": "no_gait"},
            "message": f"no gait found: {gait.reason}",
        }
    section = np.array(gait.section, dtype=float)
    if p.perturb_index is not None:
        section[model.section_names.index(p.perturb_index)] += p.perturb
    res = model.simulate(model.to_state(section), strides=strides)
    metrics = {
        **_gait_metrics(gait),
        "strides_completed": int(res.strides_completed),
        "outcome": res.status.value,
    }
    ok = res.status.ok and res.strides_completed == strides
    return {
        "status": "ok" if ok else "fell",
        "metrics": metrics,
        "message": "" if ok else f"{res.status.value}: {res.message}",
    }


def passive_basin_point(p: PassiveBasinPointParams, seed: int) -> dict[str, Any]:
    """Passive walker: does a perturbed gait state converge to the gait within N strides?

    One basin cell. Parameters: :class:`PassiveBasinPointParams`.

    Metrics: ``converged`` (bool), ``outcome`` (``"converged"``, ``"walking"`` for still walking
    but not within ``tol``, or the failing stride's status), ``strides_completed``,
    ``strides_to_converge`` (``None`` if it did not), ``distance`` (final max-norm distance).
    Status ``"fell"`` if a stride failed, else ``"ok"``.
    """
    from bipedlab.passive import GaitNotFound

    model, gait = _model_and_gait(p.model, p.slope)
    if isinstance(gait, GaitNotFound):
        return {
            "status": "fell",
            "metrics": {"converged": False, "outcome": "no_gait", "strides_completed": 0},
            "message": f"no gait found: {gait.reason}",
        }
    names = model.section_names
    a = p.index_a if p.index_a is not None else names[0]
    b = p.index_b if p.index_b is not None else names[1]
    strides, tol = p.strides, p.tol
    z_star = np.array(gait.section, dtype=float)
    z = z_star.copy()
    z[names.index(a)] += p.delta_a
    z[names.index(b)] += p.delta_b
    done = 0
    for _ in range(strides):
        r = model.stride(model.to_state(z), rtol=BASIN_RTOL, atol=BASIN_ATOL)
        if not r.status.ok:
            return {
                "status": "fell",
                "metrics": {
                    "converged": False,
                    "outcome": r.status.value,
                    "strides_completed": done,
                    "strides_to_converge": None,
                    "distance": None,
                },
                "message": f"{r.status.value} in stride {done + 1}: {r.status.message}",
            }
        done += 1
        z = model.to_section(r.state)
        dist = float(np.max(np.abs(z - z_star)))
        if dist < tol:
            return {
                "status": "ok",
                "metrics": {
                    "converged": True,
                    "outcome": "converged",
                    "strides_completed": done,
                    "strides_to_converge": done,
                    "distance": dist,
                },
            }
    return {
        "status": "ok",
        "metrics": {
            "converged": False,
            "outcome": "walking",
            "strides_completed": done,
            "strides_to_converge": None,
            "distance": float(np.max(np.abs(z - z_star))),
        },
    }
