"""From a sweep's design to its list of tasks, each with a stable id and its own seed.

* The task id is the first 16 hex digits of the SHA-256 of a canonical JSON text of the task name,
  every parameter (fixed and swept), the replicate index and the sweep seed. It depends on nothing
  else (not on the order of the design, the executor or the machine), so a rerun of the same sweep
  file finds the same ids and can skip the finished ones.
* The task seed is drawn from ``numpy.random.SeedSequence(sweep_seed, spawn_key=<id words>)``: the
  same for a task wherever and whenever it runs, and independent between tasks.
* Random designs draw their points from ``SeedSequence(sweep_seed, spawn_key=(0x5EED,))``, so
  their points (and hence the task ids) are the same on every run with the same seed.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bipedlab._errors import ConfigError, ParameterError
from bipedlab.sweep._config import (
    MAX_TASKS,
    GridAxis,
    GridDesign,
    ListDesign,
    RandomAxis,
    RandomDesign,
    SweepConfig,
)

_RANDOM_DESIGN_KEY = 0x5EED


@dataclass(frozen=True)
class Task:
    """One unit of work of a sweep.

    Attributes:
        task_id: Stable 16-hex-digit id (see module docstring).
        params: All parameters passed to the task function (fixed merged with the point).
        seed: The task's own seed, in ``[0, 2**63)``.
        replicate: Replicate index in ``[0, repeats)``.
    """

    task_id: str
    params: dict[str, Any] = field(hash=False)
    seed: int
    replicate: int = 0


def _canonical(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    return value


def task_id(task: str, params: dict[str, Any], sweep_seed: int, replicate: int = 0) -> str:
    """The stable id of a task: hash of the task name, its parameters, replicate and sweep seed.

    Args:
        task: Registered task name.
        params: Every parameter passed to the task.
        sweep_seed: The sweep seed.
        replicate: Replicate index.

    Returns:
        16 lowercase hex digits.
    """
    body = {
        "task": task,
        # type names keep 1 and 1.0 and True apart
        "params": sorted(
            (k, type(_canonical(v)).__name__, _canonical(v)) for k, v in params.items()
        ),
        "replicate": int(replicate),
        "seed": int(sweep_seed),
    }
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def task_seed(sweep_seed: int, tid: str) -> int:
    """The seed of task ``tid`` in a sweep seeded with ``sweep_seed``: an int in ``[0, 2**63)``.

    Derived with ``numpy.random.SeedSequence(sweep_seed, spawn_key=(w0, w1))`` where ``w0, w1`` are
    the two 32-bit words of the task id, so it is the same on every machine and executor.
    """
    words = (int(tid[0:8], 16), int(tid[8:16], 16))
    state = np.random.SeedSequence(int(sweep_seed), spawn_key=words).generate_state(2, np.uint32)
    return ((int(state[0]) << 32) | int(state[1])) >> 1


def _grid_values(axis: GridAxis) -> list[Any]:
    if axis.values is not None:
        return list(axis.values)
    if axis.num == 1:
        return [float(axis.start)]
    fn = np.geomspace if axis.log else np.linspace
    return [float(v) for v in fn(float(axis.start), float(axis.stop), axis.num)]


def _random_values(axis: RandomAxis, rng: np.random.Generator, n: int) -> list[Any]:
    if axis.choices is not None:
        idx = rng.integers(0, len(axis.choices), size=n)
        return [axis.choices[i] for i in idx]
    if axis.integer:
        return [int(v) for v in rng.integers(int(axis.low), int(axis.high), size=n, endpoint=True)]
    if axis.log:
        lo, hi = math.log(axis.low), math.log(axis.high)
        return [float(math.exp(v)) for v in rng.uniform(lo, hi, size=n)]
    return [float(v) for v in rng.uniform(float(axis.low), float(axis.high), size=n)]


def design_points(cfg: SweepConfig) -> list[dict[str, Any]]:
    """The design's points (swept parameters only), in design order.

    Raises:
        ConfigError: If the design expands to more than :data:`MAX_TASKS` tasks.
    """
    d = cfg.design
    if isinstance(d, GridDesign):
        n = math.prod(len(a.values) if a.values is not None else a.num for a in d.params.values())
        _check_size(cfg, n)
        names = list(d.params)
        axes = [_grid_values(d.params[k]) for k in names]
        return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*axes)]
    if isinstance(d, RandomDesign):
        _check_size(cfg, d.samples)
        rng = np.random.default_rng(
            np.random.SeedSequence(cfg.seed, spawn_key=(_RANDOM_DESIGN_KEY,))
        )
        cols = {k: _random_values(a, rng, d.samples) for k, a in d.params.items()}
        return [{k: cols[k][i] for k in cols} for i in range(d.samples)]
    assert isinstance(d, ListDesign)
    _check_size(cfg, len(d.points))
    return [dict(p) for p in d.points]


def _check_size(cfg: SweepConfig, n_points: int) -> None:
    if n_points * cfg.repeats > MAX_TASKS:
        raise ConfigError(
            cfg.source,
            "design",
            f"expands to {n_points * cfg.repeats} tasks, more than the limit of {MAX_TASKS}",
        )


def expand(cfg: SweepConfig) -> list[Task]:
    """All tasks of a sweep, in design order (replicates of a point next to each other).

    Raises:
        ConfigError: If two points of the design give the same task (duplicate points), or the
            design is too large.
    """
    tasks: list[Task] = []
    seen: set[str] = set()
    # A random design may draw the same point twice (choices, integers): each later draw becomes
    # the next replicate, so it is a distinct task with its own seed.
    draws: dict[str, int] = {}
    is_random = isinstance(cfg.design, RandomDesign)
    for point in design_points(cfg):
        params = {**cfg.fixed, **point}
        first = 0
        if is_random:
            key = task_id(cfg.task, params, cfg.seed, 0)
            first = draws.get(key, 0)
            draws[key] = first + cfg.repeats
        for r in range(first, first + cfg.repeats):
            tid = task_id(cfg.task, params, cfg.seed, r)
            if tid in seen:
                raise ConfigError(
                    cfg.source, "design", f"point {point!r} occurs twice; use repeats = N instead"
                )
            seen.add(tid)
            tasks.append(Task(tid, params, task_seed(cfg.seed, tid), r))
    return tasks


def _point_field(cfg: SweepConfig, name: str, index: int) -> str:
    if name in cfg.fixed:
        return f"fixed.{name}"
    if name in cfg.swept:
        if isinstance(cfg.design, ListDesign):
            return f"design.points[{index}].{name}"
        return f"design.params.{name}"
    return "design" if cfg.swept else "fixed"


def check_task_params(cfg: SweepConfig) -> None:
    """Check every point of the design (fixed values merged) against the task's declaration.

    Runs before any task: a value of the wrong type or out of its range, in ``[fixed]`` or at any
    design point, is a :class:`~bipedlab.ConfigError` naming the field.

    Raises:
        ConfigError: For the first offending value (naming ``fixed.<name>``,
            ``design.params.<name>`` or ``design.points[i].<name>``).
    """
    from bipedlab.sweep._tasks import task_entry

    decl = task_entry(cfg.task).declaration
    if decl.names is None and decl.cls is None:
        return  # a task that accepts anything (registered without a declaration)
    seen: set[tuple[Any, ...]] = set()
    for i, point in enumerate(design_points(cfg)):
        params = {**cfg.fixed, **point}
        key = tuple(sorted((k, type(v).__name__, v) for k, v in point.items()))
        if key in seen:
            continue
        seen.add(key)
        try:
            decl.validate(params)
        except ParameterError as exc:
            field = _point_field(cfg, exc.name, i)
            at = ""
            if field.startswith("design") and len(point) > 1:
                at = " (at design point " + ", ".join(f"{k} = {v!r}" for k, v in point.items())
                at += ")"
            msg = f"expected {exc.expected}, got {exc.got!r}"
            if exc.hint:
                msg += f" ({exc.hint})"
            raise ConfigError(cfg.source, field, msg + at) from None
