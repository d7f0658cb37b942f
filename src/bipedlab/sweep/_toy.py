"""Built-in cheap tasks: ``toy`` (tests and examples) and ``empty`` (overhead benchmarks)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from bipedlab._params import check_int, check_range
from bipedlab.sweep._tasks import register_task

#: The longest ``sleep`` of the toy task [s] (one day): a longer one is a typo.
MAX_SLEEP_S = 86_400.0


@dataclass(frozen=True)
class ToyParams:
    """Parameters of the ``toy`` task (all optional).

    Attributes:
        x: First coordinate [-], finite.
        y: Second coordinate [-], finite.
        noise: Standard deviation of the Gaussian noise added to the value [-], >= 0.
        fail_above: Raise ``ValueError`` when ``x > fail_above`` (``None``: never) [-].
        sleep: Seconds to sleep first [s], in [0, 86400].
        burn: Iterations of a CPU-bound loop (benchmarks) [-], integer in [0, 10**9].
    """

    x: float = 0.0
    y: float = 0.0
    noise: float = 0.0
    fail_above: float | None = None
    sleep: float = 0.0
    burn: int = 0

    def __post_init__(self) -> None:
        check_range("x", self.x)
        check_range("y", self.y)
        check_range("noise", self.noise, 0.0)
        if self.fail_above is not None:
            check_range("fail_above", self.fail_above)
        check_range("sleep", self.sleep, 0.0, MAX_SLEEP_S, unit="s")
        check_int("burn", self.burn, 0, 10**9)


@register_task(
    "toy", description="cheap deterministic test task: a quadratic bowl plus seeded noise"
)
def toy(p: ToyParams, seed: int) -> dict[str, Any]:
    """A cheap deterministic task: a quadratic bowl with seeded noise.

    Metrics: ``value = (x - 0.3)**2 + (y + 0.1)**2 + noise * N(0, 1)``, ``draw`` (a uniform draw
    from the task's seed, so tests can see which seed a task got) and ``burned`` (the loop result).
    Status ``"ok"`` when ``value < 1``, else ``"fell"``. Parameters: :class:`ToyParams`.
    """
    x, y = p.x, p.y
    if p.sleep > 0:
        _sleep(p.sleep)
    if p.fail_above is not None and x > p.fail_above:
        raise ValueError(f"toy task fails for x={x:g} > fail_above={p.fail_above:g}")
    burned = _burn(p.burn)
    rng = np.random.default_rng(seed)
    draw = float(rng.random())
    value = (x - 0.3) ** 2 + (y + 0.1) ** 2 + p.noise * float(rng.normal())
    return {
        "status": "ok" if value < 1.0 else "fell",
        "metrics": {"value": value, "draw": draw, "burned": burned},
    }


def _burn(n: int) -> float:
    """A CPU-bound pure-Python loop: ``n`` explicit Euler steps of a pendulum."""
    th, om, dt = 0.1, 0.0, 1e-4
    for _ in range(n):
        om -= 9.81 * _sin(th) * dt
        th += om * dt
    return th


def _sin(x: float) -> float:
    # Taylor series to 7th order: keeps the loop in pure Python (no numpy call per step).
    x2 = x * x
    return x * (1 - x2 / 6 * (1 - x2 / 20 * (1 - x2 / 42)))


def _sleep(seconds: float) -> None:
    # in slices, so a time limit can interrupt it in any thread (a Dask worker's too)
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        time.sleep(min(left, 0.05))


@dataclass(frozen=True)
class EmptyParams:
    """Parameters of the ``empty`` task.

    Attributes:
        i: A label that makes design points distinct [-], integer >= 0.
    """

    i: int = 0

    def __post_init__(self) -> None:
        check_int("i", self.i, 0)


@register_task("empty", description="does nothing; measures the engine's overhead per task")
def empty(p: EmptyParams, seed: int) -> dict[str, Any]:
    """A task that does nothing (status ``"ok"``, no metrics): the engine's overhead per task."""
    return {"status": "ok", "metrics": {}}
