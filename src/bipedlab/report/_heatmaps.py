"""Heat maps of sweep metrics over two swept parameters (matplotlib, PNG)."""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab.sweep import METRIC_PREFIX, PARAM_PREFIX

#: Above this many distinct values an axis is binned instead of used as is.
_MAX_LEVELS = 40
_BINS = 20
_MAX_PAIRS = 3
_MAX_METRICS = 8


@dataclass(frozen=True)
class HeatMap:
    """One written heat map: ``path`` relative to the report directory, and what it shows."""

    path: Path
    metric: str
    x: str
    y: str
    caption: str


def _numeric(series: Any) -> bool:
    import pandas as pd

    return pd.api.types.is_numeric_dtype(series) or pd.api.types.is_bool_dtype(series)


def _axis(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """(index of each value, axis centres, binned?) for one parameter."""
    levels = np.unique(values)
    if len(levels) <= _MAX_LEVELS:
        return np.searchsorted(levels, values), levels, False
    edges = np.linspace(levels[0], levels[-1], _BINS + 1)
    idx = np.clip(np.digitize(values, edges) - 1, 0, _BINS - 1)
    return idx, 0.5 * (edges[:-1] + edges[1:]), True


def _grid(df: Any, x: str, y: str, col: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    xv = df[x].to_numpy(dtype=float)
    yv = df[y].to_numpy(dtype=float)
    zv = df[col].to_numpy(dtype=float)
    ix, xc, bx = _axis(xv)
    iy, yc, by = _axis(yv)
    total = np.zeros((len(yc), len(xc)))
    count = np.zeros_like(total)
    ok = np.isfinite(zv)
    np.add.at(total, (iy[ok], ix[ok]), zv[ok])
    np.add.at(count, (iy[ok], ix[ok]), 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    return xc, yc, z, bx or by


def _edges(c: np.ndarray) -> np.ndarray:
    if len(c) == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = 0.5 * (c[:-1] + c[1:])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_")[:60]


def _plot(xc, yc, z, *, xlabel: str, ylabel: str, title: str, cbar: str, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.2, 4.0), dpi=100, layout="constrained")
    ax = fig.add_subplot()
    cmap = "viridis"
    mesh = ax.pcolormesh(_edges(xc), _edges(yc), np.ma.masked_invalid(z), cmap=cmap, shading="flat")
    ax.set_facecolor("#d0d0d0")  # cells without data
    fig.colorbar(mesh, ax=ax, label=cbar)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    fig.savefig(path, format="png")


def sweep_heatmaps(
    df: Any, swept: list[str], out_dir: Path, *, prefix: str = "report_heatmap"
) -> list[HeatMap]:
    """Write heat maps of every numeric metric (and the fraction of tasks with status ok).

    For each pair of numeric swept parameters (at most three pairs) the metric's mean over the
    other parameters and replicates is shown per cell; axes with more than 40 distinct values
    (random designs) are binned into 20 bins. Cells with no finite value are grey.

    Args:
        df: Results as from :func:`bipedlab.sweep.load_results`.
        swept: Names of the swept parameters (without the ``param.`` prefix).
        out_dir: Where the PNG files go (the report's directory).
        prefix: File name prefix.

    Returns:
        The heat maps written.
    """
    if df is None or len(df) == 0:
        return []
    params = [p for p in swept if PARAM_PREFIX + p in df and _numeric(df[PARAM_PREFIX + p])]
    metrics = [
        c
        for c in df.columns
        if c.startswith(METRIC_PREFIX) and _numeric(df[c]) and df[c].notna().any()
    ][:_MAX_METRICS]
    work = df.copy()
    work["__ok"] = (work["status"] == "ok").astype(float)
    columns = [("__ok", "fraction of tasks with status ok")] + [
        (m, f"mean {m.removeprefix(METRIC_PREFIX)}") for m in metrics
    ]
    out: list[HeatMap] = []
    for x, y in list(itertools.combinations(params, 2))[:_MAX_PAIRS]:
        for col, label in columns:
            xc, yc, z, binned = _grid(work, PARAM_PREFIX + x, PARAM_PREFIX + y, col)
            stem = "fraction_ok" if col == "__ok" else _slug(col.removeprefix(METRIC_PREFIX))
            name = f"{prefix}_{stem}_{_slug(x)}_{_slug(y)}.png"
            path = out_dir / name
            title = f"{label} over {x} and {y}" + (" (binned)" if binned else "")
            _plot(xc, yc, z, xlabel=x, ylabel=y, title=title, cbar=label, path=path)
            caption = f"{title}; each cell: mean over its tasks (other parameters, replicates)"
            out.append(HeatMap(Path(name), col, x, y, caption))
    return out


def sweep_curves(
    df: Any, swept: list[str], out_dir: Path, *, prefix: str = "report_curve"
) -> list[HeatMap]:
    """For a sweep over one numeric parameter: each metric's mean (and range) against it.

    Returns:
        The plots written (as :class:`HeatMap` records with ``y`` empty).
    """
    from matplotlib.figure import Figure

    if df is None or len(df) == 0:
        return []
    params = [p for p in swept if PARAM_PREFIX + p in df and _numeric(df[PARAM_PREFIX + p])]
    if len(params) != 1:
        return []
    x = params[0]
    work = df.copy()
    work["__ok"] = (work["status"] == "ok").astype(float)
    metrics = [
        c
        for c in work.columns
        if c.startswith(METRIC_PREFIX) and _numeric(work[c]) and work[c].notna().any()
    ][:_MAX_METRICS]
    out: list[HeatMap] = []
    for col, label in [("__ok", "fraction ok")] + [
        (m, m.removeprefix(METRIC_PREFIX)) for m in metrics
    ]:
        g = work.groupby(PARAM_PREFIX + x)[col].agg(["mean", "min", "max"]).sort_index()
        fig = Figure(figsize=(5.2, 3.6), dpi=100, layout="constrained")
        ax = fig.add_subplot()
        xs = g.index.to_numpy(dtype=float)
        ax.fill_between(xs, g["min"].to_numpy(float), g["max"].to_numpy(float), alpha=0.25, lw=0)
        ax.plot(xs, g["mean"].to_numpy(float), "o-", ms=3)
        ax.set_xlabel(x)
        ax.set_ylabel(label)
        ax.set_title(f"{label} against {x} (mean; band: min to max)", fontsize=10)
        stem = "fraction_ok" if col == "__ok" else _slug(col.removeprefix(METRIC_PREFIX))
        name = f"{prefix}_{stem}_{_slug(x)}.png"
        fig.savefig(out_dir / name, format="png")
        out.append(
            HeatMap(
                Path(name),
                col,
                x,
                "",
                f"{label} against {x}: mean over replicates, band min to max",
            )
        )
    return out
