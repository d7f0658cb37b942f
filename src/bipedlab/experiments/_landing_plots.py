"""Figures of the landing experiment, analogous to seed 000 Figs. 8-10 and 12-20 (matplotlib,
Agg backend)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from bipedlab._constants import GRAVITY
from bipedlab.experiments._landing_metrics import landing_energy

__all__ = ["energy_series", "write_figures"]

_SIDES = ("left", "right")
_COLORS = ("tab:blue", "tab:red")
_TITLES = {
    "none": "without landing force control",
    "damping": "damping control (eq. 12)",
    "popc": "PO/PC",
}


def energy_series(df: Any, events: list) -> np.ndarray:
    """Per-sample landing energy W (N, 2) [J]: the observer of each landing over its contact
    phase, 0 elsewhere (the same observer the metrics use)."""
    n = len(df)
    out = np.zeros((n, 2))
    force = df[["lc_force_0", "lc_force_1"]].to_numpy()
    cmd = df[["lc_z1_0", "lc_z1_1"]].to_numpy()
    z_eff = np.vstack([cmd[:1], cmd[:-1]])
    for e in events:
        out[e.k0 : e.k1 + 1, e.foot] = landing_energy(
            force[:, e.foot], z_eff[:, e.foot], e.k0, e.k1
        )
    return out


def _window(df: Any, t0: float, t1: float) -> np.ndarray:
    t = df["t"].to_numpy()
    return (t >= t0) & (t <= t1)


def write_figures(
    results: dict[str, Any], out_dir: Path, *, robot: Any, t0: float = 2.0, t1: float = 7.0
) -> list[Path]:
    """Write the figures for the trials in ``results`` (controller -> TrialResult).

    Files: ``fig_foot_height_<c>.png`` (Figs. 8, 12, 16), ``fig_force_<c>.png`` (Figs. 9, 14,
    18), ``fig_energy_<c>.png`` (Figs. 10, 15, 19), ``fig_dz_d_damping.png`` (Fig. 13),
    ``fig_dz_pc_popc.png`` (Fig. 17), ``fig_zmp.png`` (Fig. 20), ``fig_force_compare.png``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from bipedlab.sim import zmp_statistics

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []

    def save(fig: Any, name: str) -> None:
        p = out / name
        fig.tight_layout()
        fig.savefig(p, dpi=90)
        plt.close(fig)
        files.append(p)

    for c, res in results.items():
        df = res.df
        sel = _window(df, t0, t1)
        t = df["t"].to_numpy()[sel]
        title = _TITLES.get(c, c)
        # foot height (Figs. 8, 12, 16)
        fig, ax = plt.subplots(figsize=(8, 3.2))
        for j, s in enumerate(_SIDES):
            ax.plot(
                t,
                1e3 * df[f"lc_z1_{j}"].to_numpy()[sel],
                color=_COLORS[j],
                lw=1,
                label=f"{s}: commanded z1",
            )
            ax.plot(
                t,
                1e3 * df[f"true_foot_pos_{s}_z"].to_numpy()[sel],
                color=_COLORS[j],
                lw=0.8,
                ls="--",
                label=f"{s}: true sole height",
            )
        ax.set_xlabel("time [s]")
        ax.set_ylabel("foot height [mm]")
        ax.set_title(f"Foot height, {title}")
        ax.legend(fontsize=7, ncol=2)
        ax.grid(alpha=0.3)
        save(fig, f"fig_foot_height_{c}.png")
        # landing force (Figs. 9, 14, 18)
        fig, ax = plt.subplots(figsize=(8, 3.2))
        for j, s in enumerate(_SIDES):
            ax.plot(
                t,
                df[f"lc_force_{j}"].to_numpy()[sel],
                color=_COLORS[j],
                lw=1,
                label=f"{s} (FSR sum, filtered)",
            )
        ax.axhline(res.mass_kg * GRAVITY, color="k", lw=0.8, ls=":", label="weight m g")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("force f [N]")
        ax.set_title(f"Landing force, {title}")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        save(fig, f"fig_force_{c}.png")
        # energy (Figs. 10, 15, 19)
        w = energy_series(df, res.events)[sel]
        fig, ax = plt.subplots(figsize=(8, 3.2))
        for j, s in enumerate(_SIDES):
            ax.plot(t, 1e3 * w[:, j], color=_COLORS[j], lw=1, label=f"{s}: landing observer")
            if c == "popc":
                ax.plot(
                    t,
                    1e3 * df[f"lc_energy_{j}"].to_numpy()[sel],
                    color=_COLORS[j],
                    lw=0.8,
                    ls="--",
                    label=f"{s}: PO's own W",
                )
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("energy W [mJ]")
        ax.set_title(f"Energy W, {title}")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        save(fig, f"fig_energy_{c}.png")
        if c in ("damping", "popc"):
            fig, ax = plt.subplots(figsize=(8, 3.2))
            key = "lc_dz" if c == "damping" else "lc_dz_pc"
            for j, s in enumerate(_SIDES):
                ax.plot(t, 1e3 * df[f"{key}_{j}"].to_numpy()[sel], color=_COLORS[j], lw=1, label=s)
            ax.set_xlabel("time [s]")
            sym = "Δz_d" if c == "damping" else "Δz_pc"
            ax.set_ylabel(f"{sym} [mm]")
            ax.set_title(f"Modification of the foot height {sym}, {title}")
            ax.legend(fontsize=7)
            ax.grid(alpha=0.3)
            save(fig, "fig_dz_d_damping.png" if c == "damping" else "fig_dz_pc_popc.png")
    # ZMP (Fig. 20)
    fig, axes = plt.subplots(
        len(results), 1, figsize=(9, 2.6 * len(results)), sharex=True, squeeze=False
    )
    L, W = robot.sole.length, robot.sole.width
    for ax, (c, res) in zip(axes[:, 0], results.items(), strict=True):
        df = res.df
        sel = _window(df, t0, t1)
        zmp = zmp_statistics(df, robot)["zmp"][sel]
        for j, s in enumerate(_SIDES):
            px = df[f"true_foot_pos_{s}_x"].to_numpy()[sel]
            py = df[f"true_foot_pos_{s}_y"].to_numpy()[sel]
            loaded = df[f"true_foot_fz_{s}"].to_numpy()[sel] > 0.02 * res.mass_kg * GRAVITY
            edges = np.flatnonzero(np.diff(np.r_[0, loaded.astype(int), 0]))
            for a, b in zip(edges[::2], edges[1::2], strict=True):
                i = (a + b - 1) // 2
                cx, cy = px[i] + robot.sole.x_offset, py[i]
                ax.add_patch(
                    Rectangle((cx - L / 2, cy - W / 2), L, W, fill=False, ec=_COLORS[j], lw=0.8)
                )
        ax.plot(zmp[:, 0], zmp[:, 1], "k-", lw=0.7, label="measured ZMP")
        zr = df[["zmp_ref_x", "zmp_ref_y"]].to_numpy()[sel]
        ax.plot(zr[:, 0], zr[:, 1], color="tab:green", lw=0.7, ls="--", label="planned ZMP")
        ax.set_aspect("equal")
        ax.set_ylabel("y [m]")
        ax.set_title(f"ZMP, {_TITLES.get(c, c)} (soles 6 cm x 4 cm)", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
    axes[-1, 0].set_xlabel("x [m]")
    save(fig, "fig_zmp.png")
    # the three forces together
    fig, axes = plt.subplots(
        len(results), 1, figsize=(8, 2.2 * len(results)), sharex=True, squeeze=False
    )
    for ax, (c, res) in zip(axes[:, 0], results.items(), strict=True):
        df = res.df
        sel = _window(df, t0, t1)
        t = df["t"].to_numpy()[sel]
        for j, s in enumerate(_SIDES):
            ax.plot(t, df[f"lc_force_{j}"].to_numpy()[sel], color=_COLORS[j], lw=0.9, label=s)
        ax.axhline(res.mass_kg * GRAVITY, color="k", lw=0.8, ls=":")
        ax.set_ylabel("f [N]")
        ax.set_title(_TITLES.get(c, c), fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    save(fig, "fig_force_compare.png")
    return files
