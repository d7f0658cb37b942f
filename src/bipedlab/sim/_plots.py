"""Plots of a walking run (matplotlib, Agg): ZMP with support polygons, foot forces, CoM, foot
height."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bipedlab._constants import GRAVITY
from bipedlab.robots import RobotDescription

__all__ = ["plot_run"]


def plot_run(
    df, robot: RobotDescription, out_dir: str | Path, *, zmp: np.ndarray | None = None
) -> list[Path]:
    """Write ``zmp.png``, ``foot_forces.png``, ``com.png`` and ``foot_height.png``.

    Args:
        df: The run log (:meth:`~bipedlab.sim.RunLog.to_frame`).
        robot: The robot (sole size).
        out_dir: Output folder.
        zmp: Measured ZMP in the world (N, 2) (default: the controller's ``zmp_meas``).

    Returns:
        The files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = df["t"].to_numpy()
    files = []
    if zmp is None:
        zmp = df[["zmp_meas_x", "zmp_meas_y"]].to_numpy()
    # ZMP with footprints (one rectangle per stance, at the foot's pose at mid-stance)
    fig, ax = plt.subplots(figsize=(9, 4))
    L, W = robot.sole.length, robot.sole.width
    thr = 0.02 * robot.mass * GRAVITY
    for s, col in (("left", "tab:blue"), ("right", "tab:red")):
        loaded = df[f"true_foot_fz_{s}"].to_numpy() > thr
        edges = np.flatnonzero(np.diff(np.r_[0, loaded.astype(int), 0]))
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            i = (a + b - 1) // 2
            x, y = df[f"true_foot_pos_{s}_x"].iat[i], df[f"true_foot_pos_{s}_y"].iat[i]
            yaw = df[f"true_foot_yaw_{s}"].iat[i]
            c, sn = np.cos(yaw), np.sin(yaw)
            pts = np.array([[L / 2, W / 2], [-L / 2, W / 2], [-L / 2, -W / 2], [L / 2, -W / 2]])
            pts[:, 0] += robot.sole.x_offset
            R = np.array([[c, -sn], [sn, c]])
            ax.add_patch(Polygon(pts @ R.T + [x, y], closed=True, fill=False, ec=col, lw=0.8))
    ax.plot(df["zmp_ref_x"], df["zmp_ref_y"], "k--", lw=1, label="planned ZMP")
    ax.plot(zmp[:, 0], zmp[:, 1], "g-", lw=0.8, label="measured ZMP (foot sensors)")
    ax.plot(df["true_com_x"], df["true_com_y"], color="tab:orange", lw=1, label="CoM (true)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{robot.name}: ZMP and support polygons")
    ax.legend(fontsize=7, loc="upper left")
    ax.autoscale_view()
    files.append(out / "zmp.png")
    fig.tight_layout()
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    # foot forces
    fig, ax = plt.subplots(figsize=(9, 3.5))
    for s, col in (("left", "tab:blue"), ("right", "tab:red")):
        ax.plot(t, df[f"foot_force_{s}_z"], color=col, lw=0.8, label=f"{s} measured")
        ax.plot(t, df[f"true_foot_fz_{s}"], color=col, lw=0.6, ls=":", label=f"{s} true")
    ax.axhline(robot.mass * GRAVITY, color="k", lw=0.5, ls="--", label="m g")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("vertical force [N]")
    ax.legend(fontsize=7, ncol=5)
    files.append(out / "foot_forces.png")
    fig.tight_layout()
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    # CoM
    fig, axs = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
    for k, a in enumerate("xyz"):
        axs[k].plot(t, df[f"true_com_{a}"], lw=1, label="true")
        if f"com_ref_{k}" in df:
            axs[k].plot(t, df[f"com_ref_{k}"], "k--", lw=0.8, label="planned")
        axs[k].set_ylabel(f"CoM {a} [m]")
    axs[0].legend(fontsize=7)
    axs[-1].set_xlabel("t [s]")
    files.append(out / "com.png")
    fig.tight_layout()
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    # foot height
    fig, ax = plt.subplots(figsize=(9, 3))
    for j, (s, col) in enumerate((("left", "tab:blue"), ("right", "tab:red"))):
        ax.plot(t, df[f"true_foot_pos_{s}_z"], color=col, lw=1, label=f"{s} true")
        if f"foot_z_ref_{j}" in df:
            ax.plot(t, df[f"foot_z_ref_{j}"], color=col, lw=0.7, ls="--", label=f"{s} planned")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("sole height [m]")
    ax.legend(fontsize=7, ncol=4)
    files.append(out / "foot_height.png")
    fig.tight_layout()
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    return files
