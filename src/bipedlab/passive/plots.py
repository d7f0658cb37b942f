"""Figures of passive gaits (seed 002 Figs. 4-7 style), continuation, basins and bifurcations."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bipedlab.passive.trajectory import Trajectory  # noqa: E402


def _events(ax, traj: Trajectory) -> None:
    for t, kind, _, _ in traj.events:
        ax.axvline(
            t,
            color="0.8" if kind == "heel_strike" else "0.9",
            lw=0.6,
            ls="-" if kind == "heel_strike" else ":",
            zorder=0,
        )


def _fig_leg_series(
    traj: Trajectory, path: Path, offset: int, ylabel: str, title: str, sym: str, time_unit: str
) -> Path:
    """Support leg, swing thigh (and swing shank) columns ``offset + 0, 1, 2`` over time."""
    X = traj.states
    fig, ax = plt.subplots(figsize=(8, 3.5))
    _events(ax, traj)
    ax.plot(traj.t, X[:, offset], label=f"support leg ${sym}_1$")
    ax.plot(traj.t, X[:, offset + 1], label=f"swing leg (thigh) ${sym}_2$")
    if len(traj.state_names) == 6:
        ax.plot(traj.t, X[:, offset + 2], lw=0.8, label=f"swing shank ${sym}_3$")
    ax.set_xlabel(f"time [{time_unit}]")
    ax.set_ylabel(ylabel)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{traj.model}: {title}")
    return _save(fig, path)


def fig_angles(traj: Trajectory, path: Path, *, time_unit: str = "s") -> Path:
    """Support and swing leg angles over time (seed 002 Fig. 4)."""
    return _fig_leg_series(
        traj, path, 0, "angle from vertical [rad]", "leg angles", "\\theta", time_unit
    )


def fig_rates(traj: Trajectory, path: Path, *, time_unit: str = "s") -> Path:
    """Support and swing leg angular velocities (seed 002 Fig. 5)."""
    n = len(traj.state_names) // 2
    return _fig_leg_series(
        traj,
        path,
        n,
        f"angular velocity [rad/{time_unit}]",
        "angular velocities",
        "\\dot\\theta",
        time_unit,
    )


def fig_limit_cycle(traj: Trajectory, path: Path) -> Path:
    """Phase portrait of one physical leg (support in even strides, swing in odd ones), seed 002
    Fig. 6: jumps in velocity at knee strike and heel strike at constant angle."""
    n = len(traj.state_names) // 2
    X = traj.states
    even = traj.stride % 2 == 0
    th = np.where(even, X[:, 0], X[:, 1])
    w = np.where(even, X[:, n], X[:, n + 1])
    fig, ax = plt.subplots(figsize=(5, 4.5))
    # draw each stride separately so that impacts appear as jumps
    for k in np.unique(traj.stride):
        m = traj.stride == k
        ax.plot(th[m], w[m], color="C0" if k % 2 == 0 else "C1", lw=1)
    ax.set_xlabel("leg angle [rad]")
    ax.set_ylabel("leg angular velocity [rad/time unit]")
    ax.set_title(f"{traj.model}: limit cycle of one leg\n(blue: support, orange: swing)")
    return _save(fig, path)


def fig_energy(
    traj: Trajectory, path: Path, *, time_unit: str = "s", energy_unit: str = "J"
) -> Path:
    """Kinetic, potential and total energy in the world frame (seed 002 Fig. 7)."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    ax = axes[0]
    _events(ax, traj)
    ax.plot(traj.t, traj.kinetic, label="kinetic")
    ax.plot(
        traj.t, traj.potential - traj.potential[0] + traj.kinetic[0], label="potential (shifted)"
    )
    ax.set_ylabel(f"energy [{energy_unit}]")
    ax.legend(fontsize=8)
    ax = axes[1]
    _events(ax, traj)
    ax.plot(traj.t, traj.total, color="k", label="total mechanical")
    ax.set_ylabel(f"total [{energy_unit}]")
    ax.set_xlabel(f"time [{time_unit}]")
    ax.legend(fontsize=8)
    axes[0].set_title(f"{traj.model}: energy (constant in swing, drops at impacts)")
    return _save(fig, path)


def fig_continuation(result, path: Path) -> Path:
    """Gait state and largest multiplier modulus along a continuation."""
    pts = [p for p in result.points if p.gait is not None]
    v = np.array([p.value for p in pts])
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    if len(pts):
        st = np.array([p.gait.stable for p in pts])
        x0 = np.array([p.gait.state[0] for p in pts])
        mm = np.array([p.max_multiplier for p in pts])
        axes[0].plot(v[st], x0[st], "o", ms=3, label="stable")
        axes[0].plot(v[~st], x0[~st], "x", ms=3, label="unstable")
        axes[1].plot(v, mm, "-k")
    axes[1].axhline(1.0, color="r", lw=0.8)
    for b in result.bifurcations:
        for ax in axes:
            ax.axvline(b.value, color="r", ls=":", lw=0.8)
        axes[1].annotate(f"{b.kind}\n{result.param}={b.value:.5g}", (b.value, 1.0), fontsize=7)
    axes[0].set_ylabel("support angle after heel strike [rad]")
    axes[0].legend(fontsize=8)
    axes[1].set_ylabel("max |multiplier|")
    axes[1].set_xlabel(result.param)
    return _save(fig, path)


def fig_bifurcation(
    diagram, path: Path, *, param: str = "slope", label: str = "support angle [rad]"
) -> Path:
    fig, ax = plt.subplots(figsize=(7, 4))
    for v, vals in diagram:
        if len(vals):
            ax.plot(np.full(len(vals), v), vals, ".k", ms=1.5)
    ax.set_xlabel(param)
    ax.set_ylabel(label)
    ax.set_title("bifurcation diagram (after transients)")
    return _save(fig, path)


def fig_basin(basin, path: Path) -> Path:
    from matplotlib.colors import ListedColormap

    legend = basin.legend()
    keys = sorted(legend)
    index = {k: i for i, k in enumerate(keys)}
    img = np.vectorize(index.get)(basin.codes)
    colors = [
        "#2ca02c",
        "#98df8a",
        "#d62728",
        "#1f77b4",
        "#9467bd",
        "#ff7f0e",
        "#8c564b",
        "#7f7f7f",
        "#e377c2",
        "#17becf",
    ][: len(keys)]
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.imshow(
        img,
        origin="lower",
        aspect="auto",
        cmap=ListedColormap(colors),
        vmin=-0.5,
        vmax=len(keys) - 0.5,
        extent=[basin.x[0], basin.x[-1], basin.y[0], basin.y[-1]],
        interpolation="nearest",
    )
    ix = 0
    for k in keys:
        if np.any(basin.codes == k):
            ax.plot([], [], "s", color=colors[index[k]], label=legend[k])
            ix += 1
    ax.plot(basin.gait_section[0] if basin.axes[0] else 0, 0, alpha=0)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_xlabel(basin.axes[0])
    ax.set_ylabel(basin.axes[1])
    ax.set_title(
        f"basin slice: {100 * basin.fraction_converged:.1f}% converge in {basin.strides} strides"
    )
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
