"""One simulated run of the running experiment and its metrics (seed 001 Sec. VI).

Needs MuJoCo (through :mod:`bipedlab.sim`).
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab._constants import GRAVITY as G
from bipedlab._errors import ParameterError
from bipedlab.control.distribution import RunPhase
from bipedlab.control.running import FootLandingController, RunningStabilizerParams
from bipedlab.controllers import (
    RunningController,
    build_pattern,
    leg_stiffness,
    make_stabilizer,
)
from bipedlab.experiments._body_motion import FallCriterion
from bipedlab.experiments._running_metrics import trial_metrics
from bipedlab.experiments._running_realism import (
    RunningRealism,
    fixed_model,
    foot_ground_heights,
    ground_terrain,
    pattern_model,
    sim_robot,
)
from bipedlab.patterns.running import PHASE_CODES, RunningPattern, RunningPatternParams
from bipedlab.robots import RobotDescription, pattern_com_height

__all__ = [
    "GAINS",
    "ADDITIONS",
    "IMPACT",
    "MOMENTUM",
    "PATTERN",
    "TASK_METRICS",
    "TASK_PARAMS",
    "THIRD_ROUND",
    "FOURTH_ROUND",
    "ELEVENTH_ROUND",
    "TIMING",
    "TrialResult",
    "closed_loop_settings",
    "experiment_pattern",
    "run_trial",
    "running_trial",
]

_FLIGHT = PHASE_CODES.index(RunPhase.FLIGHT)
#: settling stand before t = 0 [s]: after 0.3 s the robot still rocks on its bushings (the IMU
#: reads a 0.1 m/s^2 horizontal acceleration, a 0.6 deg tilt error for the attitude filter's
#: first reading); after 1 s it is at rest (< 0.03 m/s^2).
SETTLE_S = 1.0


@dataclass
class TrialResult:
    """A run: metrics (JSON-friendly) and the time series for the figures."""

    metrics: dict[str, Any]
    series: dict[str, np.ndarray] = field(default_factory=dict)
    pattern: RunningPattern | None = None


def run_trial(
    pattern_params: RunningPatternParams,
    realism: RunningRealism,
    *,
    closed_loop: bool = True,
    flags: dict[str, bool] | None = None,
    landing: FootLandingController | None = None,
    video_path: Path | None = None,
    max_time_s: float | None = None,
    pattern: RunningPattern | None = None,
    controller: dict[str, Any] | None = None,
) -> TrialResult:
    """Simulate one run.

    Args:
        pattern_params: the pattern (its ``mass`` is replaced by the model's).
        realism: :class:`RunningRealism`.
        closed_loop: with the stabiliser (else the pattern alone).
        flags: ablation flags of :class:`~bipedlab.control.running.RunningStabilizerParams`.
        landing: replacement of the impact absorber (e.g. ``PoPcFeet``).
        video_path: write an MP4 there if offscreen rendering works.
        max_time_s: stop after this simulated time [s] (default: the whole pattern).
        pattern: a prebuilt pattern for the same ``realism`` (saves the IK).
        controller: keyword arguments of :class:`RunningController` (touchdown event, leg
            stiffness feed-forward, ...).

    Returns:
        :class:`TrialResult`.
    """
    from bipedlab.sim import SimOptions, Simulator, VideoRecorder, video_available

    robot = sim_robot(realism)
    model = pattern_model(robot, realism)
    pat = pattern if pattern is not None else build_pattern(pattern_params, model)
    stab = make_stabilizer(robot, pat, landing=landing, **(flags or {})) if closed_loop else None
    ctrl = RunningController(robot, pat, stab, **(controller or {}))
    a, planes = realism.ground_unevenness_m, GROUND == "foot_planes"
    z_ground = foot_ground_heights(pat, a, realism.seed) if planes else None
    sim = Simulator(
        robot,
        SimOptions(
            noise=realism.noise,
            seed=realism.seed,
            servo_delay_s=realism.servo_delay_s,
            drive=realism.drive,
            terrain=None if planes else ground_terrain(pat, a, realism.seed),
            foot_grounds=z_ground is not None,
        ),
    )
    obs = sim.reset(pat.q[0], settle_s=SETTLE_S, base_xy=tuple(pat.body_pos[0, :2]))
    # the pattern clock may be held (touchdown event): run until the pattern has been played
    n_max = int(round((max_time_s if max_time_s is not None else 1e9) / pat.dt))
    video_msg = ""
    rec = None
    if video_path is not None:
        ok, video_msg = video_available()
        if ok:
            rec = VideoRecorder(sim, video_path)
    com, fz_true, rpy_true = [], [], []
    # the second-pass fall criterion (docs/running.md): h0 = the CoM height of the simulated
    # robot's standing posture (knee 1.0 rad; 0.602 m for hrp2lr)
    fall = FallCriterion(standing_com_height_m=pattern_com_height(robot))
    cos_tilt = math.cos(math.radians(fall.tilt_limit_deg))
    z_fall = fall.com_height_ratio * fall.standing_com_height_m
    late, prev_fz = 0, [1e9, 1e9]  # touchdowns on a ground not yet at its foothold's height
    wall = time.perf_counter()
    for _ in range(n_max):
        if ctrl.k >= len(pat):
            break
        cmd = ctrl.step(obs)
        ts = sim.true_state()
        com.append(ts.com)
        fz_true.append(np.array(ts.foot_fz))  # LEG_ORDER (left, right), as the controller's
        rpy_true.append(ts.base_rpy)
        # the second-pass fall criterion (docs/running.md): tilt > 20 deg, CoM < 0.75 h0, or a
        # non-finite state; the run ends at the first such sample (it is logged)
        c = float(ts.base_rot[2, 2])
        if not (c >= cos_tilt and float(ts.com[2]) >= z_fall):
            break
        if z_ground is not None:
            late += _move_grounds(sim, ts, z_ground[min(ctrl.k, len(pat) - 1)], prev_fz)
        obs = sim.step(cmd.q)
        if rec is not None:
            rec.capture(sim)
    wall = time.perf_counter() - wall
    if rec is not None:
        rec.close()
    lg = {k: np.asarray(v) for k, v in ctrl.log.items()}
    series = dict(lg)
    series["fz_true"] = np.asarray(fz_true).reshape(-1, 2)
    series["com"] = np.asarray(com).reshape(-1, 3)
    series["rpy_true"] = np.asarray(rpy_true).reshape(-1, 3)
    series["rp_true"] = series["rpy_true"][:, :2]
    m = trial_metrics(series, pat, robot.mass * G, fall)
    m.update(
        designed_speed_mps=pattern_params.speed,
        wall_time_s=round(wall, 2),
        realism=dataclasses.asdict(realism),
    )
    if z_ground is not None:
        m["ground_late_touchdowns"] = late
    if video_path is not None:
        m["video"] = str(video_path.name) if rec is not None else None
        if rec is None:
            m["video_skipped"] = video_msg
    return TrialResult(m, series, pat)


#: how the uneven ground (``RunningRealism.ground_unevenness_m``) is realised (docs/running.md,
#: third round): ``"foot_planes"`` (default), a ground plane per foot moved to the height of
#: the foot's next foothold while it is in the air (the flat floor's box-plane contact, no
#: edges), or ``"boxes"``, the footsteps as regions of a ``robots.Terrain`` fixed in the world
GROUND = "foot_planes"
#: clearance of a sole above a raised ground before that ground moves up under it [m]
GROUND_CLEARANCE_M = 0.002


def _move_grounds(sim: Any, ts: Any, z: np.ndarray, prev_fz: list[float]) -> int:
    """Move each foot's ground plane to ``z[f]`` once the foot carries nothing (true force
    below 1 N) and, if the ground rises, its sole is :data:`GROUND_CLEARANCE_M` above it;
    returns how many feet touched down (true force up through 1 N) on a ground not yet moved
    (``prev_fz``: the feet's forces at the previous sample, updated)."""
    late = 0
    for f in range(2):
        cur, fz = sim.foot_ground(f), float(ts.foot_fz[f])
        if z[f] != cur:
            if fz >= 1.0:
                late += prev_fz[f] < 1.0
            elif z[f] < cur or ts.foot_pos[f, 2] > z[f] + GROUND_CLEARANCE_M:
                sim.set_foot_ground(f, float(z[f]))
        prev_fz[f] = fz
    return late


#: stabiliser gains of the closed loop (docs/running.md: of 0.3, 0.7, 1.0, 1.2, 1.5 Hz for the
#: LIP loop, 0.7 Hz ran the most steps in the ideal simulation)
GAINS: dict[str, float] = {"lip_hz": 0.7, "posture_hz": 2.0}
#: the closed loop's additions to seed 001 (docs/running.md): touchdown-triggered flight end
#: with references that keep advancing through the hold (second pass), leg-compliance
#: feed-forward (:func:`closed_loop_settings`), impact absorber on the force in excess of the
#: design
TIMING: dict[str, bool] = {"touchdown_event": True, "hold_extend": True}
#: the experiment's pattern beyond :meth:`RunningPatternParams.from_seed001` (second pass,
#: docs/running.md): the near-flat support force (mean 1.2 m g, plateau 1.286 m g) and the
#: swing foot that rises to its apex within 80 ms of lift-off
PATTERN: dict[str, Any] = {"support_profile": "flat", "swing_rise_s": 0.08}
#: angular-momentum corrections of the experiment's pattern (second pass: the momentum-
#: compensated pattern is the default, docs/running.md)
MOMENTUM = 4


def experiment_pattern(**changes: Any) -> RunningPatternParams:
    """The experiment's running pattern parameters: seed 001's (``from_seed001``) with
    :data:`PATTERN`; ``changes`` override any field."""
    return RunningPatternParams.from_seed001(**dict(PATTERN, **changes))


IMPACT: dict[str, bool] = {"design_relative_impact": True}
#: the third round's closed-loop settings (issue 12, docs/running.md "Third round", chosen on
#: noise seeds 10-19), :class:`RunningController` keywords, none in seed 001: heading control
#: (``control.heading``, yaw from the gyro), the joint references read 5 ms ahead of the
#: pattern clock (one tick: half the simulated 10 ms servo delay) and the flight hold on the
#: posture loop only (the LIP loop runs through measured flights)
THIRD_ROUND: dict[str, Any] = {"heading": True, "lead_s": 0.005, "flight_hold_lip": False}
#: the fourth round's closed-loop settings (issue 12, docs/running.md "Fourth round", chosen on
#: noise seeds 10-19 and confirmed on seeds 20-29): :data:`THIRD_ROUND` plus slow integral
#: action of the LIP loop on its (x, y) error at 0.2 Hz (a PI zero well below the loop's
#: 0.7 Hz; bounded at +-3 cm, held in measured flights; not in seed 001), aimed at the steady
#: LIP offset the servo lag leaves
FOURTH_ROUND: dict[str, Any] = dict(THIRD_ROUND, lip_integral_hz=0.2)
#: the eleventh round's closed-loop settings (issue 12, docs/running.md "Eleventh round",
#: chosen on noise seeds 10-29, confirmed on 30-49): :data:`FOURTH_ROUND` plus a 3 mm
#: landing-foot clearance (raised smoothly over each flight, given back over the support's
#: first 60 ms; not in seed 001), aimed at the early touch of a late, low flight
ELEVENTH_ROUND: dict[str, Any] = dict(FOURTH_ROUND, landing_clearance_m=0.003)
#: whether the experiment's closed loop has the first pass's additions (second pass: no, the
#: seed's stabiliser alone runs the second-pass pattern with one flight per step in 98 % of
#: the steps on 10 seeds, the additions in 75 %; docs/running.md)
ADDITIONS = False


def closed_loop_settings(
    robot: RobotDescription, pattern: RunningPattern, *, additions: bool = ADDITIONS
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The stabiliser flags and :class:`RunningController` keywords of ``bipedlab reproduce
    running``'s closed loop for ``robot`` (the simulated one) and ``pattern``.

    Second pass (docs/running.md): seed 001's full stabiliser with :data:`GAINS` and the seed's
    absolute impact-absorber thresholds (410 / 400 N), nothing of the first pass added (the
    near-flat support force of :data:`PATTERN` keeps the designed force below them); third
    round: :data:`THIRD_ROUND` (heading control, 5 ms lead, posture-only flight hold); fourth
    round: :data:`FOURTH_ROUND` (and the LIP loop's slow integral action); eleventh round:
    :data:`ELEVENTH_ROUND` (and the 3 mm landing-foot clearance). With
    ``additions`` the first pass's three additions as well: the design-relative impact absorber, the touchdown event
    (:data:`TIMING`, with the references advancing through its hold) and the leg-compliance
    feed-forward at :func:`leg_stiffness`.

    Returns:
        ``(flags, controller)`` for :func:`run_trial`.
    """
    if not isinstance(additions, bool):
        raise ParameterError("additions", "true or false", additions)
    if not additions:
        return dict(GAINS), dict(ELEVENTH_ROUND)
    return dict(GAINS, **IMPACT), dict(
        ELEVENTH_ROUND, **TIMING, leg_stiffness=leg_stiffness(robot, pattern)
    )


#: parameters of :func:`running_trial` that are not fields of RunningPatternParams or
#: RunningRealism
_TASK_ONLY = ("speed", "noise_seed", "closed_loop", "momentum_iterations", "additions")
#: RunningPatternParams fields a trial may not set (``mass`` is the pattern model's)
_PATTERN_SKIP = ("mass",)
_PATTERN_FIELDS = tuple(
    f.name
    for f in dataclasses.fields(RunningPatternParams)
    if f.name not in _PATTERN_SKIP and f.name != "speed"
)
_REALISM_FIELDS = tuple(f.name for f in dataclasses.fields(RunningRealism) if f.name != "seed")
#: stabiliser design keywords of :func:`~bipedlab.controllers.make_stabilizer` (gains, the
#: design-relative absorber) and the ablation flags of ``RunningStabilizerParams``, under their
#: own names (closed loop only; defaults :func:`closed_loop_settings`)
_STABILIZER_FIELDS: tuple[str, ...] = (
    "lip_hz",
    "posture_hz",
    "lip_rate_filter_s",
    "design_relative_impact",
    *(
        f.name
        for f in dataclasses.fields(RunningStabilizerParams)
        if f.name.endswith("_on") or f.name == "use_pattern_torque"
    ),
)
#: keywords of :class:`~bipedlab.controllers.RunningController`, under their own names
#: (defaults :func:`closed_loop_settings` closed loop, the controller's own open loop)
_CONTROLLER_FIELDS: tuple[str, ...] = tuple(
    n
    for n, p in inspect.signature(RunningController).parameters.items()
    if p.kind is inspect.Parameter.KEYWORD_ONLY
)
#: every parameter name :func:`running_trial` accepts
TASK_PARAMS: tuple[str, ...] = (
    *_TASK_ONLY,
    *_PATTERN_FIELDS,
    *_REALISM_FIELDS,
    *_STABILIZER_FIELDS,
    *_CONTROLLER_FIELDS,
)
#: the second pass's scalar metrics (docs/running.md): all over the running window
SECOND_PASS_METRICS: tuple[str, ...] = (
    "fall_part",
    "fall_reason",
    "falls_while_running",
    "one_flight_fraction",
    "airborne_phases_per_step",
    "flight_time_s_median",
    "impact_peak_N_median",
    "extra_airborne_max_s",
    "yaw_drift_deg",
    "yaw_max_abs_deg",
    "lateral_drift_m",
    "lateral_max_abs_m",
)
#: metrics a sweep row carries (all of :func:`run_trial`'s scalars)
TASK_METRICS: tuple[str, ...] = (
    "fell",
    "time_to_fall_s",
    "steps",
    "flights_measured",
    "speed_mps",
    "designed_speed_mps",
    "flight_time_s_mean",
    "pattern_time_s",
    "max_pitch_error_deg",
    "max_roll_error_deg",
    "max_pitch_error_true_deg",
    "max_lip_error_m",
    "impact_peak_N",
    "impact_peak_over_weight",
    "sim_time_s",
    "wall_time_s",
    "ik_fallbacks",
    *SECOND_PASS_METRICS,
)


@functools.lru_cache(maxsize=48)
def _pattern(pp: RunningPatternParams, real: RunningRealism, momentum: int) -> RunningPattern:
    """The trial's pattern (cached per process: building it, 1.7 s with the compiled IK, costs
    about as much as the run; the pattern depends on the realism only through the model
    errors, which since the third round are drawn per seed: the key is the seed's drawn model,
    :func:`fixed_model`; not on the noise, the lag, the drive or the ground)."""
    key = dataclasses.replace(
        fixed_model(real),
        seed=0,
        noise=True,
        servo_delay_s=0.0,
        drive="ideal",
        ground_unevenness_m=0.0,
    )
    if key != real:
        return _pattern(pp, key, momentum)
    robot = sim_robot(real)
    return build_pattern(pp, pattern_model(robot, real), momentum_iterations=momentum)


def trial_from_params(
    params: dict[str, Any], seed: int, *, video_path: Path | None = None
) -> tuple[TrialResult, int]:
    """The run of :func:`running_trial` with its full metrics (per-step lists, start and stop
    included) and series; returns ``(result, noise_seed)``. Arguments and errors as
    :func:`running_trial`; ``video_path`` as :func:`run_trial`."""
    unknown = sorted(set(params) - set(TASK_PARAMS))
    if unknown:
        raise ParameterError("params", f"names among {', '.join(TASK_PARAMS)}", unknown[0])
    if "speed" not in params:
        raise ParameterError("speed", "a designed speed in [0, 2] m/s", None)
    noise_seed = params.get("noise_seed", int(seed) % (2**31))
    if isinstance(noise_seed, bool) or not isinstance(noise_seed, int | np.integer):
        raise ParameterError("noise_seed", "an integer >= 0", noise_seed)
    momentum = params.get("momentum_iterations", MOMENTUM)
    if isinstance(momentum, bool) or not isinstance(momentum, int | np.integer) or momentum < 0:
        raise ParameterError("momentum_iterations", "an integer >= 0", momentum)
    closed = params.get("closed_loop", True)
    if not isinstance(closed, bool):
        raise ParameterError("closed_loop", "true or false", closed)
    pp = experiment_pattern(
        speed=float(params["speed"]), **{k: params[k] for k in _PATTERN_FIELDS if k in params}
    )
    real = RunningRealism(
        seed=int(noise_seed), **{k: params[k] for k in _REALISM_FIELDS if k in params}
    )
    robot = sim_robot(real)
    pat = _pattern(pp, real, int(momentum))
    stab_kw = {k: params[k] for k in _STABILIZER_FIELDS if k in params}
    ctrl_kw = {k: params[k] for k in _CONTROLLER_FIELDS if k in params}
    if closed:
        flags, ctrl = closed_loop_settings(robot, pat, additions=params.get("additions", ADDITIONS))
        flags.update(stab_kw)
        ctrl.update(ctrl_kw)
        r = run_trial(pp, real, flags=flags, pattern=pat, controller=ctrl, video_path=video_path)
    else:
        if stab_kw:
            raise ParameterError(
                next(iter(stab_kw)), "only with closed_loop (a stabiliser setting)", True
            )
        r = run_trial(
            pp,
            real,
            closed_loop=False,
            pattern=pat,
            controller=ctrl_kw or None,
            video_path=video_path,
        )
    return r, int(noise_seed)


def running_trial(params: dict[str, Any], seed: int) -> dict[str, Any]:
    """Sweep task (``bipedlab.sweep`` contract): one run of ``bipedlab reproduce running``'s
    closed loop (:func:`closed_loop_settings`) at the given parameters.

    With only ``speed = 0.25``, ``n_steps`` and ``noise_seed`` given it is exactly the
    experiment's ``closed_loop`` run with that many supports and that noise seed (tested).

    Params:
        speed: designed speed of the running pattern [m/s], in [0, 2] (required).
        noise_seed: seed of the sensor noise [-], integer >= 0. Default: the task's seed mod
            2**31 (so ``repeats`` give independent noise). Give it to compare with the
            experiment (noise seed 0) or across speeds with the same noise.
        closed_loop: ``False`` plays the pattern alone (the experiment's open loop); default
            ``True``.
        additions: the first pass's closed-loop additions on (:func:`closed_loop_settings`);
            default :data:`ADDITIONS` (false).
        momentum_iterations: angular-momentum corrections of the pattern [-], integer >= 0;
            default :data:`MOMENTUM` (4, the momentum-compensated pattern; 0 = the static
            whole-body CoM match of the first pass).
        any field of :class:`~bipedlab.patterns.running.RunningPatternParams` but ``mass``
            (the pattern model's), e.g. ``n_steps`` (supports, default 24), ``t_support``,
            ``t_flight`` [s], ``support_profile``, ``swing_rise_s``; defaults
            :func:`experiment_pattern` (seed 001's with :data:`PATTERN`).
        any field of :class:`~bipedlab.experiments._running_realism.RunningRealism` but
            ``seed`` (``noise_seed`` above), e.g. ``friction``, ``servo_delay_s``; defaults as
            the experiment's.
        the stabiliser's design (closed loop): ``lip_hz``, ``posture_hz`` [Hz],
            ``lip_rate_filter_s`` [s], ``design_relative_impact`` and the ablation flags
            ``posture_on``, ``lip_on``, ``foot_torque_on``, ``impact_on``,
            ``force_difference_on``, ``use_pattern_torque`` (defaults
            :func:`closed_loop_settings`);
        any keyword of :class:`~bipedlab.controllers.RunningController`, e.g.
            ``touchdown_event``, ``max_hold_s`` [s], ``leg_stiffness`` [N/m], ``lead_s`` [s],
            ``regenerate`` (defaults :func:`closed_loop_settings` in closed loop, the
            controller's own in open loop). Each is checked by its owner.

    Returns:
        ``{"status": "ok" | "fell", "metrics": {...}, "message": ...}``; metrics are
        :data:`TASK_METRICS` of :func:`run_trial` and ``noise_seed``, ``steps_designed`` (the
        pattern's landings after a flight) and ``ran_all_steps`` (all of them made; a fall
        after them is a fall while stopping).

    Raises:
        ParameterError: for an unknown parameter name or a value out of range.
    """
    r, noise_seed = trial_from_params(params, seed)
    pat = r.pattern
    assert pat is not None
    m = {k: r.metrics[k] for k in TASK_METRICS}
    m["noise_seed"] = int(noise_seed)
    # the pattern's landings after a flight; a run that made them all and fell afterwards fell
    # while stopping (the last support and the double support to rest)
    m["steps_designed"] = sum(1 for td in pat.touchdowns if td[2])
    m["ran_all_steps"] = m["steps"] == m["steps_designed"]
    if m["fell"]:
        when = {"start": "while starting", "running": "while running"}.get(
            m["fall_part"], "while stopping"
        )
        return {
            "status": "fell",
            "metrics": m,
            "message": f"fell {when} at {m['time_to_fall_s']} s after {m['steps']} steps",
        }
    return {"status": "ok", "metrics": m, "message": f"{m['steps']} steps, {m['speed_mps']} m/s"}
