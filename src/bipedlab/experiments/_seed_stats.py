"""Statistics of run-level metrics over noise seeds (median, interquartile range, worst).

Pure numpy. Definitions (docs/landing_experiment.md and docs/running.md, "Second pass:
definitions"): per metric ``<key>_median``, ``<key>_iqr`` = ``[Q1, Q3]`` (25th and 75th
percentiles, numpy's default linear interpolation), ``<key>_worst`` where a direction is given
(``"max"`` or ``"min"``) and ``<key>_n`` (seeds with a finite value). A seed whose value is
undefined (``None`` or NaN) is left out of the quantiles and not counted in ``_n``. "Most"
seeds means more than half.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_int

__all__ = [
    "MIN_SEEDS",
    "SeedSummary",
    "count_true",
    "most",
    "pooled",
    "seed_summary",
    "summarize_runs",
    "summary_keys",
]

#: Noise seeds per controller and condition that the second-pass claims need.
MIN_SEEDS = 10

_WORST = (None, "max", "min")


@dataclass(frozen=True)
class SeedSummary:
    """A metric over seeds.

    Fields:
        median: median of the finite values (NaN if none).
        q1: 25th percentile (NaN if none).
        q3: 75th percentile (NaN if none).
        worst: the largest or smallest finite value as asked (NaN if none or not asked).
        n: seeds with a finite value.
        n_seeds: seeds given.
    """

    median: float
    q1: float
    q3: float
    worst: float
    n: int
    n_seeds: int

    @property
    def iqr(self) -> tuple[float, float]:
        """``(Q1, Q3)``."""
        return (self.q1, self.q3)


def _values(values: Sequence[Any]) -> np.ndarray:
    vals = list(values)
    for v in vals:
        if isinstance(v, bool | np.bool_):
            raise ParameterError(
                "values", "numbers or None (use most() / count_true() for flags)", v
            )
    try:
        return np.array([math.nan if v is None else v for v in vals], dtype=float)
    except (TypeError, ValueError):
        raise ParameterError("values", "numbers or None, one per seed", vals) from None


def seed_summary(
    values: Sequence[Any], *, worst: str | None = None, min_seeds: int = 1
) -> SeedSummary:
    """Median, quartiles and worst of one metric over seeds.

    Args:
        values: one value per seed; ``None`` or NaN for a seed where it is undefined.
        worst: ``"max"`` (errors, peaks), ``"min"`` (speed, fractions met) or ``None``.
        min_seeds: fewest seeds (values given, defined or not) accepted, >= 1
            (:data:`MIN_SEEDS` for the claims).

    Raises:
        ParameterError: non-numeric or boolean values, fewer than ``min_seeds`` values, an
            unknown ``worst``.
    """
    if worst not in _WORST:
        raise ParameterError("worst", "'max', 'min' or None", worst)
    m = check_int("min_seeds", min_seeds, 1)
    a = _values(values)
    if a.ndim != 1:
        raise ParameterError("values", "one number per seed", f"shape {a.shape}")
    if len(a) < m:
        raise ParameterError("values", f"at least {m} seeds", len(a))
    ok = a[np.isfinite(a)]
    if ok.size == 0:
        return SeedSummary(math.nan, math.nan, math.nan, math.nan, 0, len(a))
    q1, med, q3 = (float(x) for x in np.percentile(ok, [25.0, 50.0, 75.0]))
    w = math.nan if worst is None else float(ok.max() if worst == "max" else ok.min())
    return SeedSummary(med, q1, q3, w, int(ok.size), len(a))


def summary_keys(
    name: str, values: Sequence[Any], *, worst: str | None = None, min_seeds: int = 1
) -> dict[str, Any]:
    """``{name}_median``, ``{name}_iqr`` (``[Q1, Q3]``), ``{name}_worst`` (only when ``worst``
    is given) and ``{name}_n`` for a metric over seeds (see :func:`seed_summary`)."""
    if not isinstance(name, str) or not name:
        raise ParameterError("name", "a metric key", name)
    s = seed_summary(values, worst=worst, min_seeds=min_seeds)
    out: dict[str, Any] = {f"{name}_median": s.median, f"{name}_iqr": [s.q1, s.q3]}
    if worst is not None:
        out[f"{name}_worst"] = s.worst
    out[f"{name}_n"] = s.n
    return out


def summarize_runs(
    runs: Sequence[Mapping[str, Any]],
    keys: Mapping[str, str | None],
    *,
    min_seeds: int = 1,
) -> dict[str, Any]:
    """Seed statistics of several metrics from one metrics dict per seed.

    Args:
        runs: the run-level metrics of each seed.
        keys: metric key -> worst direction (``"max"``, ``"min"`` or ``None``); a key missing
            from a run counts as undefined for that seed.
        min_seeds: as :func:`seed_summary`.

    Returns:
        The :func:`summary_keys` entries of every key, merged.
    """
    out: dict[str, Any] = {}
    for k, w in keys.items():
        out.update(summary_keys(k, [r.get(k) for r in runs], worst=w, min_seeds=min_seeds))
    return out


def count_true(flags: Sequence[Any]) -> int:
    """How many seeds have the flag set (``None`` counts as not set)."""
    return int(sum(bool(f) for f in flags if f is not None))


def most(flags: Sequence[Any]) -> bool:
    """Whether more than half of the seeds have the flag set.

    Raises:
        ParameterError: no seeds.
    """
    f = list(flags)
    if not f:
        raise ParameterError("flags", "at least one seed", 0)
    return 2 * count_true(f) > len(f)


def pooled(per_seed: Sequence[Sequence[float]]) -> tuple[np.ndarray, np.ndarray]:
    """Per-landing (or per-step) values of all seeds in one array, for box or strip plots.

    Args:
        per_seed: for each seed, its per-landing values.

    Returns:
        ``(values, seed_index)``: the values in seed order and the index of each one's seed.
    """
    vals = [np.asarray(v, dtype=float).ravel() for v in per_seed]
    if not vals:
        return np.zeros(0), np.zeros(0, dtype=int)
    idx = np.concatenate([np.full(len(v), i, dtype=int) for i, v in enumerate(vals)])
    return np.concatenate(vals), idx
