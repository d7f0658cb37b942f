"""``bipedlab reproduce running``: seed 001 (Kajita et al., running controller of HRP-2LR).

Runs, on the simulated HRP-2LR with the realism options of
:class:`~bipedlab.experiments._running_realism.RunningRealism`:

* open loop: the running pattern alone;
* closed loop: the pattern through the full seed 001 stabiliser, with the third round's
  settings beyond the paper (issue 12: heading control, references 5 ms ahead, the flight
  hold on the posture loop only; ``THIRD_ROUND``), the fourth round's LIP-loop integral
  (``FOURTH_ROUND``) and the eleventh round's 3 mm landing-foot clearance
  (``ELEVENTH_ROUND``); the full run has the fourth round's loop beside it;
* stepping in place (seed 001 Fig. 13) in closed loop;
* an ablation: the closed loop with each component switched off in turn;
* the PO/PC landing controller of seed 000 in the impact absorber's slot.

Every variant runs over 10 noise seeds (second pass, issue 12: medians with [Q1, Q3] and the
worst seed, metrics over the running window, the fall criterion of docs/running.md); the full
run adds the open-vs-closed-loop disturbance search and the ablation under its result. Writes
figures like seed 001 Figs. 11-13 (noise seed 0), a video where offscreen rendering works, and
``metrics.json``. Results (including falls) are reported as they come out; see
``docs/running.md``.

Beyond the paper (seed 001's future work, issue 5): :func:`speed_curve` runs the closed loop
over designed speeds and noise seeds on the sweep engine (task ``running_trial``) and reports
the highest designed speed at which every seed runs without falling.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab.control.distribution import SEED001_FOOT_NUMBER
from bipedlab.experiments._running_realism import RunningRealism, sim_robot
from bipedlab.experiments._running_seeds import SEEDS, seed_runs, seed_statistics
from bipedlab.experiments._running_trial import (
    ELEVENTH_ROUND,
    FOURTH_ROUND,
    GAINS,
    IMPACT,
    MOMENTUM,
    SECOND_PASS_METRICS,
    THIRD_ROUND,
    TIMING,
    TrialResult,
    closed_loop_settings,
    experiment_pattern,
    run_trial,
    trial_from_params,
)
from bipedlab.kinematics import LEG_ORDER

__all__ = [
    "ABLATION",
    "DISTURBANCES",
    "FIRST_PASS",
    "IDEAL_SIM",
    "WITH_ADDITIONS",
    "SECOND_PASS",
    "SEED001",
    "STEPPING",
    "open_vs_closed",
    "SPEED_GRID",
    "SPEED_SEEDS",
    "SPEED_STEPS",
    "run",
    "speed_config",
    "speed_curve",
    "speed_table",
]

#: seed 001's reported numbers (Sec. VI, Figs. 11-12).
SEED001: dict[str, Any] = {
    "max_pitch_error_deg": 5.0,
    "max_roll_error_deg": 3.0,
    "max_lip_error_m": 0.03,
    "impact_peak_N": 1000.0,
    "impact_peak_over_weight": "> 3",
    "speed_mps": 0.16,
    "designed_speed_mps": 0.25,
    "flight_time_s": 0.06,
    "support_time_s": 0.3,
    "open_loop": "lost balance and turned over",
}

_KEYS = (
    "fell",
    "time_to_fall_s",
    "steps",
    "speed_mps",
    "flight_time_s_mean",
    "max_pitch_error_deg",
    "max_roll_error_deg",
    "max_lip_error_m",
    "impact_peak_N",
    "impact_peak_over_weight",
)
_ABLATE = ("posture_on", "lip_on", "foot_torque_on", "impact_on", "force_difference_on")


def _save_fig(fig, out: Path, name: str) -> str:
    """Save ``fig`` as ``out/name`` (110 dpi), close it, return the file name."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(out / name, dpi=110)
    plt.close(fig)
    return name


def _figures(out: Path, name: str, res: TrialResult, title: str) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s, pat = res.series, res.pattern
    t = s["t"]
    if len(t) == 0 or pat is None:
        return []
    # the pattern's phase lines, in real time (the touchdown event can hold the pattern clock)
    ph = s["phase"]
    lines = t[np.flatnonzero(np.diff(ph) != 0) + 1]
    files = []
    # Fig. 11: posture errors, LIP errors, foot torques
    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax[0].plot(t, np.degrees(-s["rp"][:, 1]), lw=0.8, label="pitch error")
    ax[0].plot(t, np.degrees(-s["rp"][:, 0]), lw=1.6, label="roll error")
    ax[0].set_ylabel("posture error [deg]")
    ax[1].plot(t, s["lip"][:, 0], label="dx")
    ax[1].plot(t, s["lip"][:, 1], lw=1.6, label="dy")
    ax[1].set_ylabel("LIP error [m]")
    for k, side in enumerate(LEG_ORDER):
        ax[2].plot(t, s["tau"][:, k, 0], label=f"tau_x {side}")
        ax[2].plot(t, s["tau"][:, k, 1], "--", label=f"tau_y {side}")
    ax[2].set_ylabel("foot torque [N m]")
    ax[2].set_xlabel("t [s]")
    for a in ax:
        a.legend(fontsize=7, loc="upper left")
        a.grid(alpha=0.3)
    ax[0].set_title(f"{title}: posture, LIP error, foot torques (cf. seed 001 Fig. 11)")
    files.append(_save_fig(fig, out, f"{name}_fig11.png"))
    # Fig. 12/13: vertical forces with the pattern's phase lines, dz_a and dz_b
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for k, side in enumerate(LEG_ORDER):  # labelled with seed 001's names f_1z, f_2z
        ax[0].plot(t, s["fz"][:, k], label=f"f_{SEED001_FOOT_NUMBER[side]}z ({side})")
    ax[0].plot(t, s["fz_d"].sum(axis=1), "k:", lw=0.8, label="designed f_z")
    for x in lines:
        ax[0].axvline(x, color="0.6", ls=":", lw=0.6)
        ax[1].axvline(x, color="0.6", ls=":", lw=0.6)
    ax[0].set_ylabel("vertical force [N]")
    ax[1].plot(t, 1000 * s["dz_a"][:, 0], lw=0.8, label="dz_a")
    ax[1].plot(t, 1000 * s["dz_b"], lw=1.6, label="dz_b")
    ax[1].set_ylabel("foot elevation [mm]")
    ax[1].set_xlabel("t [s]")
    for a in ax:
        a.legend(fontsize=7, loc="upper left")
        a.grid(alpha=0.3)
    ax[0].set_title(f"{title}: vertical forces, impact absorber, force difference")
    files.append(_save_fig(fig, out, f"{name}_fig12.png"))
    return files


#: designed speeds of the speed sweep [m/s] (seed 001: 0.25)
SPEED_GRID: tuple[float, ...] = (0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6)
#: noise seeds of the speed sweep (seed 0 is the experiment's closed loop)
SPEED_SEEDS: tuple[int, ...] = SEEDS
#: supports per trial of the speed sweep: the experiment's full run (a trial takes ~2-4 s on one
#: core of the development machine, so the 110 trials take a few minutes on 2 cores)
SPEED_STEPS = 24


def speed_config(*, quick: bool = False) -> dict[str, Any]:
    """The speed sweep as a sweep mapping (``examples/running_speed.toml`` holds the full one,
    tested equal): :data:`SPEED_GRID` x :data:`SPEED_SEEDS`, :data:`SPEED_STEPS` supports.

    Args:
        quick: a smoke test instead: designed 0.15 and 0.25 m/s, noise seed 0, 3 supports.
    """
    speeds, seeds, steps = (
        ((0.15, 0.25), (0,), 3) if quick else (SPEED_GRID, SPEED_SEEDS, SPEED_STEPS)
    )
    return {
        "name": "running_speed_quick" if quick else "running_speed",
        "task": "running_trial",
        "seed": 0,
        "repeats": 1,
        "description": "HRP-2LR closed loop (bipedlab reproduce running): highest stable "
        "designed running speed (seed 001 future work)",
        "fixed": {"n_steps": steps},
        "design": {
            "kind": "grid",
            "params": {"speed": {"values": list(speeds)}, "noise_seed": {"values": list(seeds)}},
        },
    }


def _fin(x: Any) -> float | None:
    x = float(x)
    return None if not math.isfinite(x) else round(x, 4)


def speed_table(df: Any) -> list[dict[str, Any]]:
    """Per designed speed of a ``running_trial`` sweep's results (:func:`load_results`):
    trials; how many ran without falling (``ran``), fell, fell while stopping (after every
    running step), errored; ``success_rate`` (no fall / trials) and
    ``all_steps_rate`` (every running step made / trials, falls while stopping included); the
    achieved speed (measured over the running part: mean, min, max over the trials that made
    every running step; mean over all that did not error); impact peak (mean and max over the
    trials without a fall, so a fall's forces do not count); flight time and steps (means over
    those without a fall); the earliest fall [s]."""
    rows = []
    for v in sorted(df["param.speed"].unique()):
        d = df[df["param.speed"] == v]
        ok, fell = d["status"] == "ok", d["status"] == "fell"
        done = ok | fell
        all_steps = done & d["metric.ran_all_steps"].fillna(False).astype(bool)

        def stat(col: str, sel: Any, fn: str, d: Any = d) -> float | None:
            x = d.loc[sel, f"metric.{col}"].astype(float)
            return _fin(getattr(x, fn)()) if len(x) else None

        rows.append(
            {
                "designed_speed_mps": float(v),
                "trials": len(d),
                "ran": int(ok.sum()),
                "fell": int(fell.sum()),
                "fell_stopping": int((fell & all_steps).sum()),
                "errors": int((~done).sum()),
                "success_rate": round(float(ok.sum()) / len(d), 4),
                "all_steps_rate": round(float(all_steps.sum()) / len(d), 4),
                "achieved_speed_mps_mean": stat("speed_mps", all_steps, "mean"),
                "achieved_speed_mps_min": stat("speed_mps", all_steps, "min"),
                "achieved_speed_mps_max": stat("speed_mps", all_steps, "max"),
                "achieved_speed_mps_mean_all": stat("speed_mps", done, "mean"),
                "impact_peak_N_mean": stat("impact_peak_N", ok, "mean"),
                "impact_peak_N_max": stat("impact_peak_N", ok, "max"),
                "flight_time_s_mean": stat("flight_time_s_mean", ok, "mean"),
                "steps_mean": stat("steps", ok, "mean"),
                "time_to_fall_s_min": stat("time_to_fall_s", fell, "min"),
            }
        )
    return rows


def _draw_speed(
    df: Any, table: list[dict[str, Any]], highest: float | None, path: Path, title: str
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    v = np.array([r["designed_speed_mps"] for r in table])
    fig, ax = plt.subplots(3, 1, figsize=(7, 8.5), sharex=True)
    ax[0].plot(v, [r["success_rate"] for r in table], "o-", label="no fall")
    ax[0].plot(
        v,
        [r["all_steps_rate"] for r in table],
        "s--",
        ms=4,
        label="every running step (falls while stopping included)",
    )
    ax[0].set_ylabel("fraction of seeds")
    ax[0].set_ylim(-0.05, 1.05)
    ax[0].legend(fontsize=7, loc="lower left")
    ok, fell = df["status"] == "ok", df["status"] == "fell"
    stop = fell & df["metric.ran_all_steps"].fillna(False).astype(bool)
    for a, col, mean, lab in (
        (ax[1], "speed_mps", "achieved_speed_mps_mean", "mean over trials with every running step"),
        (ax[2], "impact_peak_N", "impact_peak_N_mean", "mean over trials without a fall"),
    ):
        a.plot(
            df.loc[ok, "param.speed"],
            df.loc[ok, f"metric.{col}"],
            "o",
            ms=4,
            alpha=0.5,
            label="trial, no fall",
        )
        a.plot(
            df.loc[stop, "param.speed"],
            df.loc[stop, f"metric.{col}"],
            "^",
            ms=5,
            color="C1",
            label="trial, fell while stopping",
        )
        a.plot(
            df.loc[fell & ~stop, "param.speed"],
            df.loc[fell & ~stop, f"metric.{col}"],
            "x",
            ms=5,
            color="C3",
            label="trial, fell while running (up to the fall)",
        )
        a.plot(v, [np.nan if r[mean] is None else r[mean] for r in table], "k-", label=lab)
    ax[1].plot(v, v, ":", color="0.5", label="achieved = designed")
    ax[1].plot(
        [SEED001["designed_speed_mps"]],
        [SEED001["speed_mps"]],
        "*",
        ms=12,
        color="C2",
        label="seed 001 (HRP-2LR)",
    )
    ax[1].set_ylabel("achieved speed [m/s]")
    ax[2].axhline(SEED001["impact_peak_N"], ls=":", color="C2", label="seed 001 (~1000 N)")
    ax[2].set_ylabel("impact peak [N]")
    ax[2].set_xlabel("designed speed [m/s]")
    for a in ax:
        if highest is not None:
            a.axvline(highest, ls="--", color="0.3", lw=0.8)
        a.grid(alpha=0.3)
    for a in ax[1:]:
        a.legend(fontsize=7, loc="upper left")
    hs = "none" if highest is None else f"{highest:g} m/s"
    ax[0].set_title(
        f"{title}\nhighest designed speed at which every seed makes every running "
        f"step: {hs} (dashed)",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def speed_curve(
    out_dir: str | Path, *, quick: bool = False, workers: int | None = None, progress: bool = False
) -> dict[str, Any]:
    """The highest stable speed of the stabilised robot (seed 001's future work), as a curve
    over the designed speed.

    Runs :func:`speed_config` (task ``running_trial``: the closed loop of :func:`run`) through
    :func:`bipedlab.sweep.run_sweep` into ``out_dir/sweeps/speed`` (``speed_quick`` when
    ``quick``), resumable: a second call runs only the trials not yet recorded. Draws success
    rate, achieved speed and impact peak over the designed speed into
    ``out_dir/speed_curve.png`` (``speed_curve_quick.png``) and writes the table to
    ``speed_curve.json``.

    Args:
        out_dir: output folder (created).
        quick: the smoke-test sweep (2 speeds x 1 seed, 3 supports).
        workers: sweep worker processes (default every core).
        progress: show the sweep's progress bar on stderr.

    Returns:
        ``table`` (:func:`speed_table`), ``highest_stable_designed_mps`` (the highest designed
        speed at which every seed ran without falling, ``None`` if none),
        ``stable_up_to_mps`` (the highest speed below which every grid speed is stable too),
        ``fastest_achieved_mps`` (the highest mean achieved speed of an all-stable speed),
        ``highest_all_steps_designed_mps`` and ``fastest_achieved_all_steps_mps`` (the same
        with "every seed makes every running step", a fall while stopping allowed: the
        dashed line of the figure),
        ``sweep`` (counts, wall time), ``figure``, ``json``.
    """
    from bipedlab.experiments._sweep_run import run_recorded_sweep

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = speed_config(quick=quick)
    sweep_dir = out / "sweeps" / ("speed_quick" if quick else "speed")
    df, info = run_recorded_sweep(cfg, sweep_dir, workers=workers, progress=progress)
    table = speed_table(df)
    stable = [r for r in table if r["success_rate"] == 1.0]
    highest = max((r["designed_speed_mps"] for r in stable), default=None)
    up_to = None
    for r in table:
        if r["success_rate"] < 1.0:
            break
        up_to = r["designed_speed_mps"]
    fastest = max(
        (r["achieved_speed_mps_mean"] for r in stable if r["achieved_speed_mps_mean"] is not None),
        default=None,
    )
    running = [r for r in table if r["all_steps_rate"] == 1.0]
    highest_run = max((r["designed_speed_mps"] for r in running), default=None)
    fastest_run = max(
        (r["achieved_speed_mps_mean"] for r in running if r["achieved_speed_mps_mean"] is not None),
        default=None,
    )
    tag = "_quick" if quick else ""
    fig = f"speed_curve{tag}.png"
    _draw_speed(
        df,
        table,
        highest_run,
        out / fig,
        f"HRP-2LR closed loop, {cfg['fixed']['n_steps']} supports, "
        f"{len(cfg['design']['params']['noise_seed']['values'])} noise seeds per speed",
    )
    res = {
        "table": table,
        "highest_stable_designed_mps": highest,
        "stable_up_to_mps": up_to,
        "fastest_achieved_mps": fastest,
        "highest_all_steps_designed_mps": highest_run,
        "fastest_achieved_all_steps_mps": fastest_run,
        "n_steps": cfg["fixed"]["n_steps"],
        "noise_seeds": cfg["design"]["params"]["noise_seed"]["values"],
        "sweep": info,
        "figure": fig,
        "json": f"speed_curve{tag}.json",
    }
    (out / res["json"]).write_text(json.dumps(res, indent=2, default=float))
    return res


#: the stepping-in-place pattern (seed 001 Fig. 13) as running_trial parameters
#: (:meth:`RunningPatternParams.stepping_seed001`'s fields), with the first pass's sine force,
#: swing bump and static pattern: the second-pass running changes are for the flights (with
#: them stepping's median roll error over 10 seeds is 3.5 deg, without 1.6 deg; docs/running.md)
STEPPING: dict[str, Any] = {
    "speed": 0.0,
    "t_flight": 0.0,
    "t_double": 0.06,
    "double_force_ratio": 0.4,
    "start_stagger": 0.0,
    "t_start_double": 0.8,
    "support_profile": "sine",
    "swing_rise_s": 0.0,
    "momentum_iterations": 0,
}
#: RunningRealism.ideal() as running_trial parameters
IDEAL_SIM: dict[str, Any] = {
    "servo_delay_s": 0.0,
    "mass_error": 0.0,
    "com_error_m": 0.0,
    "model_error_spread": 0.0,
    "noise": False,
    "friction": 1.0,
}
#: the closed loop with the first pass's three additions (the touchdown event, here with the
#: references advancing through its hold, the leg-compliance feed-forward and the
#: design-relative absorber, docs/running.md)
WITH_ADDITIONS: dict[str, Any] = {"additions": True}
#: the first pass's design (sine support force, swing bump, static pattern, the additions
#: with the frozen hold)
FIRST_PASS: dict[str, Any] = {
    "support_profile": "sine",
    "swing_rise_s": 0.0,
    "momentum_iterations": 0,
    "additions": True,
    "hold_extend": False,
    "heading": False,
    "lead_s": 0.0,
    "flight_hold_lip": True,
    "lip_integral_hz": 0.0,
    "landing_clearance_m": 0.0,
}
#: the second pass's closed loop (no third- or fourth-round setting: no heading control, no
#: lead, the flight hold on both loops, no LIP integral)
SECOND_PASS: dict[str, Any] = {
    "heading": False,
    "lead_s": 0.0,
    "flight_hold_lip": True,
    "lip_integral_hz": 0.0,
    "landing_clearance_m": 0.0,
}
#: the ablation: each component removed in turn (running_trial parameters)
ABLATION: dict[str, dict[str, Any]] = {
    **{f.replace("_on", "") + "_off": {f: False} for f in _ABLATE},
    "static_pattern": {"momentum_iterations": 0},
    "sine_support_force": {"support_profile": "sine"},
    "swing_bump": {"swing_rise_s": 0.0},
    "with_first_pass_additions": {"additions": True},
    "heading_control_off": {"heading": False},
    "servo_lead_off": {"lead_s": 0.0},
    "lip_flight_hold": {"flight_hold_lip": True},
    "lip_integral_off": {"lip_integral_hz": 0.0},
    "landing_clearance_off": {"landing_clearance_m": 0.0},
}
#: the open-vs-closed-loop disturbance search (docs/running.md, second pass, committed before
#: the reruns): variable, grid (searched upward, the first point the default), realistic
#: maximum. Ground unevenness (the third variable, third round): per-footstep ground heights
#: ~ U[-a, a] (``RunningRealism.ground_unevenness_m``).
DISTURBANCES: tuple[tuple[str, tuple[float, ...], float], ...] = (
    ("servo_delay_s", (0.010, 0.015, 0.020, 0.025, 0.030), 0.030),
    ("com_error_m", (0.010, 0.015, 0.020, 0.025, 0.030), 0.030),
    ("ground_unevenness_m", (0.002, 0.004, 0.006, 0.008, 0.010), 0.010),
)
#: metrics of a variant in metrics.json: the seed-0 run's values of these keys beside the
#: seed statistics
_PICK = (
    *_KEYS,
    "flights_measured",
    "designed_speed_mps",
    "max_pitch_error_true_deg",
    *SECOND_PASS_METRICS,
    "running_window_s",
    "start",
    "stop",
    "sim_time_s",
    "pattern_time_s",
    "ik_fallbacks",
)


def _contrast(open_runs: list[dict], closed_runs: list[dict]) -> int:
    """Seeds on which the open loop falls while running and the closed loop does not."""
    return sum(
        bool(o["falls_while_running"]) and not c["falls_while_running"]
        for o, c in zip(open_runs, closed_runs, strict=True)
    )


def open_vs_closed(
    base: dict[str, Any],
    seeds: tuple[int, ...],
    *,
    workers: int | None = None,
    variables: tuple[str, ...] | None = None,
) -> dict[str, Any]:
    """The open-vs-closed-loop contrast while running (docs/running.md, second pass): at the
    default realism, else the smallest disturbance of :data:`DISTURBANCES` at which, on most
    seeds, the open loop falls while running and the closed loop does not.

    Args:
        base: the closed loop's ``running_trial`` parameters (speed, supports).
        seeds: noise seeds.
        workers: worker processes.
        variables: search only these variables of :data:`DISTURBANCES` (default all).

    Returns:
        ``points`` (per variable, per grid value: falls while running of both loops, contrast
        seeds), ``headline`` (``{"variable", "value", "relative"}`` or ``None`` if no point gives
        the contrast on most seeds; then ``best`` per variable) and ``wall_time_s``.
    """
    t0 = time.perf_counter()
    n = len(seeds)
    points: dict[str, list[dict[str, Any]]] = {}
    firsts = []
    for var, grid, vmax in DISTURBANCES:
        if variables is not None and var not in variables:
            continue
        points[var] = []
        for v in grid:
            runs = seed_runs(
                {
                    "open": dict(base, closed_loop=False, **{var: v}),
                    "closed": dict(base, **{var: v}),
                },
                seeds,
                workers=workers,
                label=f"disturbance search, {var} = {v:g}",
            )
            k = _contrast(runs["open"], runs["closed"])
            cl_fall = sum(bool(r["falls_while_running"]) for r in runs["closed"])
            points[var].append(
                {
                    "value": v,
                    "open_falls_while_running": sum(
                        bool(r["falls_while_running"]) for r in runs["open"]
                    ),
                    "closed_falls_while_running": cl_fall,
                    "contrast_seeds": k,
                    "n_seeds": n,
                    "open": seed_statistics(runs["open"]),
                    "closed": seed_statistics(runs["closed"]),
                }
            )
            if 2 * k > n:
                firsts.append((v / vmax, var, v))
                break
            if 2 * cl_fall > n:
                break
    headline = None
    if firsts:
        order = [d[0] for d in DISTURBANCES]
        rel, var, v = min(firsts, key=lambda f: (f[0], order.index(f[1])))
        headline = {"variable": var, "value": v, "relative": round(rel, 4)}
    best = {
        var: max(pts, key=lambda p: p["contrast_seeds"])["value"] for var, pts in points.items()
    }
    return {
        "points": {
            var: [{k: p[k] for k in p if k not in ("open", "closed")} for p in pts]
            for var, pts in points.items()
        },
        "stats": points,
        "headline": headline,
        "best": best,
        "wall_time_s": round(time.perf_counter() - t0, 1),
    }


def _load() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover - not on every platform
        return []


def run(out_dir: Path, *, quick: bool = False, workers: int | None = None) -> dict[str, Any]:
    """Regenerate the running experiment into ``out_dir``.

    Every variant runs over noise seeds (second pass, docs/running.md: :data:`SEEDS`, 10;
    quick: 2) and is reported as the seed-0 run's metrics beside ``<key>_median``,
    ``<key>_iqr`` ([Q1, Q3]), ``<key>_worst`` and ``<key>_n`` over the seeds, and fall counts.
    Figures and the video are of noise seed 0.

    Args:
        out_dir: output folder (created).
        quick: short runs for CI (8 supports, 2 seeds, the main variants only: no ablation,
            no disturbance search, no PO/PC, no video, no speed sweep).
        workers: worker processes for the seeds (default 2 or the core count if fewer).

    Returns:
        The summary written to ``metrics.json``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_all = time.perf_counter()
    load0 = _load()
    n_steps = 8 if quick else 24
    seeds = (0, 1) if quick else SEEDS
    real = RunningRealism()
    base: dict[str, Any] = {"speed": 0.25, "n_steps": n_steps}
    variants: dict[str, dict[str, Any]] = {
        "open_loop": dict(base, closed_loop=False),
        "closed_loop": dict(base),
        "closed_loop_with_additions": dict(base, **WITH_ADDITIONS),
        "stepping_in_place": dict(base, **STEPPING),
    }
    if not quick:
        other = "ideal" if real.drive == "geared" else "geared"
        variants.update(
            {
                "closed_loop_second_pass": dict(base, **SECOND_PASS),
                # the fourth round's loop (the eleventh round's without the landing clearance)
                "closed_loop_without_clearance": dict(base, landing_clearance_m=0.0),
                "closed_loop_static_pattern": dict(base, momentum_iterations=0),
                "open_loop_static_pattern": dict(base, closed_loop=False, momentum_iterations=0),
                "closed_loop_first_pass_design": dict(base, **FIRST_PASS),
                "closed_loop_ideal_sim": dict(base, **IDEAL_SIM),
                f"open_loop_{other}_drive": dict(base, closed_loop=False, drive=other),
                f"closed_loop_{other}_drive": dict(base, drive=other),
            }
        )
    t0 = time.perf_counter()
    runs = seed_runs(variants, seeds, workers=workers, label="variants")
    wall_variants = time.perf_counter() - t0
    # seed 0 again in this process for the figures and the video (deterministic: the same run)
    figures: list[str] = []
    shown = {}
    for name, title in (
        ("open_loop", "open loop"),
        ("closed_loop", "closed loop"),
        ("stepping_in_place", "stepping in place"),
    ):
        video = None if quick or name != "closed_loop" else out / "closed_loop.mp4"
        shown[name], _ = trial_from_params(dict(variants[name], noise_seed=0), 0, video_path=video)
        figures += _figures(out, name, shown[name], title)
    cl = shown["closed_loop"]

    def report(rs: list[dict[str, Any]]) -> dict[str, Any]:
        # the seed statistics, the seed-0 run's values over them (one name is both: the run's
        # per-step median impact ``impact_peak_N_median`` and the seeds' median of the run's
        # ``impact_peak_N``; the latter stays in ``over_seeds``, with every statistic)
        st = seed_statistics(rs)
        d = dict(st)
        d.update({k: rs[0][k] for k in _PICK if k in rs[0]})
        d["over_seeds"] = st
        return d

    summary: dict[str, Any] = {
        "paper": "seed 001: Kajita et al., A running controller of humanoid biped HRP-2LR",
        "quick": quick,
        "seeds": list(seeds),
    }
    for name, rs in runs.items():
        summary[name] = report(rs)
    if not quick:
        search = open_vs_closed(base, seeds, workers=workers)
        summary["open_vs_closed"] = {k: v for k, v in search.items() if k != "stats"}
        head = search["headline"]
        dist = {} if head is None else {head["variable"]: head["value"]}
        summary["ablation_disturbance"] = dist or "default realism (no contrast point found)"
        t0 = time.perf_counter()
        abl = seed_runs(
            {
                "closed_loop": dict(base, **dist),
                "open_loop": dict(base, closed_loop=False, **dist),
                **{k: dict(base, **dist, **v) for k, v in ABLATION.items()},
            },
            seeds,
            workers=workers,
            label="ablation",
        )
        summary["ablation"] = {k: report(v) for k, v in abl.items()}
        summary["ablation_wall_time_s"] = round(time.perf_counter() - t0, 1)
        from bipedlab.control.passivity import PoPcParams
        from bipedlab.control.running import PoPcFeet

        robot = sim_robot(real)
        pat = cl.pattern
        assert pat is not None
        flags, ctrl = closed_loop_settings(robot, pat)
        popc = PoPcFeet(PoPcParams.from_paper(dt=robot.control_period))
        r = run_trial(
            experiment_pattern(n_steps=n_steps),
            real,
            flags=dict(GAINS),
            landing=popc,
            pattern=pat,
            controller=ctrl,
        )
        summary["popc_instead_of_impact_absorber"] = {
            "metrics": {k: r.metrics[k] for k in _PICK if k in r.metrics},
            "note": "noise seed 0 only; PoPcParams.from_paper() is HanSaRam-VII's (seed 000), "
            "not rescaled to HRP-2LR",
        }
    speed = None if quick else speed_curve(out, workers=workers)
    if speed is not None:
        figures.append(speed["figure"])
    pat = cl.pattern
    summary.update(
        {
            "momentum_pattern_L_max": [
                round(float(x), 3)
                for x in np.abs(pat.extras.get("L", np.zeros((1, 3)))).max(axis=0)
            ]
            if pat is not None and "L" in pat.extras
            else None,
            "seed001": SEED001,
            "realism": cl.metrics["realism"],
            "pattern_params": {
                k: v
                for k, v in dataclasses.asdict(experiment_pattern(n_steps=n_steps)).items()
                if k != "mass"
            },
            "momentum_iterations": MOMENTUM,
            "gains": GAINS,
            "closed_loop_third_round": THIRD_ROUND,
            "closed_loop_fourth_round": FOURTH_ROUND,
            "closed_loop_eleventh_round": ELEVENTH_ROUND,
            "closed_loop_additions": "none (second pass); closed_loop_with_additions: "
            + json.dumps({**TIMING, **IMPACT, "leg_stiffness": "leg_stiffness(robot, pattern)"}),
            "speed_curve": None
            if speed is None
            else {
                k: speed[k]
                for k in (
                    "highest_stable_designed_mps",
                    "stable_up_to_mps",
                    "fastest_achieved_mps",
                    "highest_all_steps_designed_mps",
                    "fastest_achieved_all_steps_mps",
                    "n_steps",
                    "noise_seeds",
                    "table",
                    "json",
                )
            },
            "figures": figures,
            "video": cl.metrics.get("video"),
            "video_skipped": cl.metrics.get("video_skipped", "quick run" if quick else None),
            "runtime": {
                "variants_wall_time_s": round(wall_variants, 1),
                "total_wall_time_s": round(time.perf_counter() - t_all, 1),
                "load_average_start": load0,
                "load_average_end": _load(),
                "cpu_count": os.cpu_count(),
            },
        }
    )
    (out / "metrics.json").write_text(json.dumps(summary, indent=2, default=float))
    return summary
