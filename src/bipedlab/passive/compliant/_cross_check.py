"""Rigid gait vs compliant-contact simulation of the same walker, and its figure."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_range
from bipedlab.passive._model import Gait, PassiveModel
from bipedlab.passive._status import Status
from bipedlab.passive.compliant import _core as core
from bipedlab.passive.compliant._chain import floating_base
from bipedlab.passive.compliant._contact import (
    FrictionParams,
    ImpactParams,
    KneeStopParams,
    SimSettings,
)
from bipedlab.passive.compliant._simulate import CompliantRun, simulate_compliant


@dataclass(frozen=True)
class CrossCheckResult:
    """Rigid gait vs compliant-contact simulation of the same walker.

    Attributes:
        model: Model name.
        status: Status of the compliant run.
        rigid_period, rigid_step_length: Of the rigid gait [s], [m].
        rigid_energy_lost: Per stride on the rigid gait, ``m g step sin(slope)`` [J].
        periods, step_lengths, energy_lost: Per compliant stride [s], [m], [J].
        period_rel_diff, step_rel_diff: Relative difference of the last stride from the rigid
            value, ``(compliant - rigid) / rigid`` [-].
        settled: Whether the last three strides agree to ``settle_tol`` (relative) in period and
            step length.
        settle_tol: The tolerance used [-].
        peak_normal_force: Largest normal force over the run [N] and per stride.
        stride_stats: Per stride: peak friction ratio, slip [m], peak knee torque [N m], double
            support [s], bounces, scuffs.
        weight: Total weight ``m g`` [N] (scale for the forces).
        run: The full simulation.
    """

    model: str
    status: Status
    rigid_period: float
    rigid_step_length: float
    rigid_energy_lost: float
    periods: np.ndarray
    step_lengths: np.ndarray
    energy_lost: np.ndarray
    period_rel_diff: float
    step_rel_diff: float
    settled: bool
    settle_tol: float
    peak_normal_force: float
    peak_normal_force_per_stride: np.ndarray
    stride_stats: dict[str, np.ndarray]
    weight: float
    wall_time: float
    params: dict[str, Any] = field(default_factory=dict)
    run: CompliantRun | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly summary (no trajectory)."""
        return {
            "model": self.model,
            "status": self.status.value,
            "rigid": {
                "period_s": self.rigid_period,
                "step_length_m": self.rigid_step_length,
                "energy_lost_per_stride_J": self.rigid_energy_lost,
            },
            "compliant": {
                "periods_s": self.periods.tolist(),
                "step_lengths_m": self.step_lengths.tolist(),
                "energy_lost_per_stride_J": self.energy_lost.tolist(),
                "peak_normal_force_N": self.peak_normal_force,
                "peak_normal_force_per_stride_N": self.peak_normal_force_per_stride.tolist(),
                **{k: v.tolist() for k, v in self.stride_stats.items()},
            },
            "period_rel_diff": self.period_rel_diff,
            "step_rel_diff": self.step_rel_diff,
            "settled": self.settled,
            "settle_tol": self.settle_tol,
            "weight_N": self.weight,
            "wall_time_s": self.wall_time,
            "params": self.params,
        }


def compliant_cross_check(
    model: PassiveModel,
    *,
    strides: int = 10,
    params: ImpactParams | None = None,
    friction: FrictionParams | None = None,
    knee: KneeStopParams | None = None,
    settings: SimSettings | None = None,
    gait: Gait | None = None,
    settle_tol: float = 1e-3,
) -> CrossCheckResult:
    """Run the compliant-contact simulation from the rigid gait and compare.

    Args:
        model: A compass-gait or kneed walker.
        strides: Strides to simulate, >= 1 (>= 3 to judge settling).
        params: Ground contact law (default ``ImpactParams.adams_seed002()``).
        friction, knee, settings: See :func:`simulate_compliant`.
        gait: The rigid gait (default: ``model.find_gait()``).
        settle_tol: Relative change of period and step length over the last three strides below
            which the run counts as settled on a gait [-].

    Raises:
        ParameterError: If no rigid gait is found or the model kind is not supported.
    """

    params = params or ImpactParams.adams_seed002()
    friction = friction or FrictionParams.default()
    knee = knee or KneeStopParams.default()
    settings = settings or SimSettings()
    check_range("settle_tol", settle_tol, 0.0, 1.0, lo_open=True)
    floating_base(model)  # kind check before the gait search
    if gait is None:
        g = model.find_gait()
        if not isinstance(g, Gait):
            raise ParameterError("model", "a model with a rigid gait", model.name, hint=g.reason)
        gait = g
    t0 = time.perf_counter()
    run = simulate_compliant(
        model,
        gait.state,
        strides=strides,
        impact=params,
        friction=friction,
        knee=knee,
        settings=settings,
    )
    wall = time.perf_counter() - t0
    fb = floating_base(model)
    weight = fb.total_mass * model.params.g
    rigid_lost = weight * gait.step_length * math.sin(model.slope)
    P, S = run.periods, run.step_lengths
    if len(P):
        dP = float((P[-1] - gait.period) / gait.period)
        dS = float((S[-1] - gait.step_length) / gait.step_length)
    else:
        dP = dS = float("nan")
    settled = bool(
        run.status.ok
        and len(P) >= 3
        and np.ptp(P[-3:]) < settle_tol * gait.period
        and np.ptp(S[-3:]) < settle_tol * gait.step_length
    )
    k = len(P)
    st = run.stats[:k]
    stride_stats = {
        "peak_friction_ratio": st[:, core.ST_PEAK_FT_RATIO],
        "slip_m": st[:, core.ST_SLIP],
        "peak_knee_torque_Nm": st[:, core.ST_PEAK_KNEE],
        "double_support_s": st[:, core.ST_DOUBLE],
        "bounces": st[:, core.ST_BOUNCES],
        "scuffs": st[:, core.ST_SCUFFS],
    }
    from bipedlab._params import as_dict

    return CrossCheckResult(
        model=model.name,
        status=run.status,
        rigid_period=float(gait.period),
        rigid_step_length=float(gait.step_length),
        rigid_energy_lost=float(rigid_lost),
        periods=P,
        step_lengths=S,
        energy_lost=run.energy_lost,
        period_rel_diff=dP,
        step_rel_diff=dS,
        settled=settled,
        settle_tol=settle_tol,
        peak_normal_force=run.peak_normal_force,
        peak_normal_force_per_stride=st[:, core.ST_PEAK_FN],
        stride_stats=stride_stats,
        weight=float(weight),
        wall_time=float(wall),
        params={
            "impact": as_dict(params),
            "friction": as_dict(friction),
            "knee": as_dict(knee),
            "settings": as_dict(settings),
            "slope": model.slope,
        },
        run=run,
    )


def fig_cross_check(result: CrossCheckResult, path: Path | str) -> Path:
    """Period and step length per stride vs the rigid values, and normal forces over time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, axs = plt.subplots(4, 1, figsize=(8, 10.5))
    k = np.arange(1, len(result.periods) + 1)
    ax = axs[0]
    ax.plot(k, result.periods, "o-", label="compliant (IMPACT contact)")
    ax.axhline(result.rigid_period, color="k", ls="--", label="rigid impacts")
    ax.set_ylabel("stride period [s]")
    ax.set_title(
        f"{result.model}: rigid vs compliant contact "
        f"(last stride: period {100 * result.period_rel_diff:+.3f} %, "
        f"step {100 * result.step_rel_diff:+.3f} %)",
        fontsize=9,
    )
    ax.legend(fontsize=8)
    ax = axs[1]
    ax.plot(k, result.step_lengths, "o-")
    ax.axhline(result.rigid_step_length, color="k", ls="--")
    ax.set_ylabel("step length [m]")
    ax.set_xlabel("stride")
    if result.run is not None and len(result.run.t):
        r = result.run
        ax = axs[2]
        for col, lab in ((0, "foot 0"), (2, "foot 1")):
            f = np.where(r.forces[:, col] > 0, r.forces[:, col], np.nan)
            ax.plot(r.t, f, lw=0.8, label=f"{lab} normal")
        ax.axhline(result.weight, color="0.6", lw=0.6, ls="--", label="weight m g")
        ax.set_yscale("log")
        ax.set_ylim(1.0, 2 * max(result.peak_normal_force, result.weight))
        ax.set_ylabel("normal force [N]")
        dt_rec = r.t[1] - r.t[0] if len(r.t) > 1 else 0.0
        ax.set_title(
            f"peak normal force {result.peak_normal_force:.0f} N "
            f"({result.peak_normal_force / result.weight:.1f} m g; samples every "
            f"{dt_rec:.0e} s may miss the peak, which is taken at every step)",
            fontsize=9,
        )
        ax.legend(fontsize=7, ncol=3)
        ax = axs[3]
        ax.plot(r.t, r.forces[:, 1], lw=0.7, label="foot 0 tangential")
        ax.plot(r.t, r.forces[:, 3], lw=0.7, label="foot 1 tangential")
        ax.set_ylim(-1.5 * result.weight, 1.5 * result.weight)
        ax.set_ylabel("tangential force [N]\n(impact spikes clipped)")
        ax.set_xlabel("time [s]")
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
