"""Closed-loop walking of a robot on flat ground: pattern -> WalkingController -> MuJoCo.

Used by ``bipedlab walk`` and the tests. Gaits:

* ``hansaram7``: seed 000's gait, :meth:`bipedlab.patterns.FootstepPlan.from_seed000` (4.0 cm
  steps, 0.60 s single and 0.15 s double support, 5.3 cm/s) with
  :meth:`~bipedlab.patterns.SwingProfile.from_seed000` (2 cm lift).
* ``hrp2lr``: seed 001 reports running only; bipedlab's walking gait for it is
  :func:`hrp2lr_gait` (10 cm steps, 0.8 s single and 0.2 s double support, 3 cm lift, 12 cm
  step width). :meth:`FootstepPlan.hrp2lr_walk`'s 15 cm / 0.7 s gait was tried: the 8.6 kg swing
  leg's inertial reaction moves the ZMP by several centimetres, more than this stabiliser
  corrects (see ``docs/robots.md``).
* any other robot (a user robot): a generic gait, 10 % of the leg length per step, 5 % lift,
  the hip spacing as step width, single support 2 T_c and double support 0.4 T_c with
  ``T_c = sqrt(z_c / g)`` (:func:`gait_for`; ``docs/robot_files.md``).

The CoM height of the pattern is that of the robot's standing posture (knee at
``nominal_knee``), computed from its mass model, so the pendulum the pattern assumes has the
robot's real CoM height.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab._constants import GRAVITY
from bipedlab._errors import ParameterError, UnknownNameError
from bipedlab._params import check_int
from bipedlab.controllers import WalkingController, WalkingControllerParams
from bipedlab.estimation import polygon_margin, support_polygon
from bipedlab.patterns import GENERATORS, FootstepPlan, SwingProfile
from bipedlab.robots import RobotDescription, get_robot, pattern_com_height
from bipedlab.sim._loop import RunResult, run_closed_loop
from bipedlab.sim._simulator import SimOptions, Simulator
from bipedlab.sim._types import RunStatus

__all__ = ["WalkResult", "gait_for", "hrp2lr_gait", "walk", "zmp_statistics"]

#: A ZMP this close outside the polygon edge counts as on it [m] (floating-point rounding).
_EDGE_TOL = 1e-6


def hrp2lr_gait(n_steps: int = 20) -> tuple[FootstepPlan, SwingProfile]:
    """bipedlab's HRP-2LR walking gait: 10 cm steps, 12 cm width (the hip spacing of Table I),
    0.8 s single and 0.2 s double support (10 cm/s), 25 ms contact window, 3 cm lift."""
    plan = FootstepPlan(
        step_length=0.10,
        step_width=0.12,
        t_single=0.80,
        t_double=0.20,
        n_steps=n_steps,
        t_contact=0.025,
    )
    return plan, SwingProfile(lift_height=0.03, touchdown_velocity=0.0)


def gait_for(robot: RobotDescription, n_steps: int) -> tuple[FootstepPlan, SwingProfile]:
    """The footstep plan and swing profile ``walk`` uses for ``robot``."""
    if robot.name == "hansaram7":
        return FootstepPlan.from_seed000(n_steps=n_steps), SwingProfile.from_seed000()
    if robot.name == "hrp2lr":
        return hrp2lr_gait(n_steps)
    # the generic gait (docs/robot_files.md): lengths scale with the leg, times with the
    # pendulum's time constant T_c = sqrt(z_c / g), rounded to control periods
    leg = robot.leg.leg_length
    t_c = (pattern_com_height(robot) / GRAVITY) ** 0.5
    dt = robot.control_period
    plan = FootstepPlan(
        step_length=0.10 * leg,
        step_width=2 * robot.leg.hip_offset_y,
        t_single=dt * round(2.0 * t_c / dt),
        t_double=dt * round(0.4 * t_c / dt),
        n_steps=n_steps,
        t_contact=0.025,
    )
    return plan, SwingProfile(lift_height=0.05 * leg)


@dataclass
class WalkResult:
    """Outcome of :func:`walk` (JSON-friendly through :meth:`summary`).

    Attributes:
        robot: robot name.
        pattern: ``"lipm"`` or ``"preview"``.
        steps_planned: steps in the plan.
        steps_done: steps whose touchdown time was reached before a fall (all if none).
        fell: whether the robot fell.
        distance_m: forward travel of the CoM [m] (true state, start to end).
        zmp_inside_ratio: share of loaded samples whose measured ZMP lies inside the support
            polygon (feet in true contact) [-].
        zmp_min_margin_m: smallest signed distance of the measured ZMP to the polygon edge
            [m] (negative: outside).
        zmp_tracking_rms_m: RMS of measured minus planned ZMP [m].
        realtime_factor: simulated / wall-clock time of the closed loop [-].
        run: the :class:`~bipedlab.sim.RunResult` (with the log).
        log_path: where the log was written, or ``None``.
    """

    robot: str
    pattern: str
    steps_planned: int
    steps_done: int
    fell: bool
    distance_m: float
    zmp_inside_ratio: float
    zmp_min_margin_m: float
    zmp_tracking_rms_m: float
    realtime_factor: float
    run: RunResult
    log_path: Path | None = None
    video_path: Path | None = None
    video_message: str | None = None

    def summary(self) -> dict[str, Any]:
        """The JSON object of ``bipedlab walk --json``."""
        return {
            "robot": self.robot,
            "pattern": self.pattern,
            "steps_planned": self.steps_planned,
            "steps_done": self.steps_done,
            "fell": self.fell,
            "status": self.run.status.value,
            "message": self.run.message,
            "distance_m": round(self.distance_m, 5),
            "zmp_inside_ratio": round(self.zmp_inside_ratio, 5),
            "zmp_min_margin_m": round(self.zmp_min_margin_m, 5),
            "zmp_tracking_rms_m": round(self.zmp_tracking_rms_m, 5),
            "realtime_factor": round(self.realtime_factor, 2),
            "sim_time_s": round(self.run.sim_time, 4),
            "log": str(self.log_path) if self.log_path else None,
            "video": str(self.video_path) if self.video_path else None,
        }


def zmp_statistics(
    df, robot: RobotDescription, *, contact_force: float | None = None
) -> dict[str, np.ndarray | float]:
    """Measured ZMP (world) from a run log and its position in the support polygon.

    The per-foot CoP comes from the logged foot wrenches; it is placed in the world with the
    true foot position and yaw. The support polygon is the hull of the soles whose true
    vertical contact force exceeds ``contact_force`` (default 2 % of the weight).

    Returns:
        dict with ``zmp`` (N, 2) (NaN where the feet carry < 2 % of the weight), ``margin``
        (N,) [m], ``inside_ratio``, ``min_margin``.
    """
    w = robot.mass * GRAVITY
    thr = 0.02 * w if contact_force is None else contact_force
    n = len(df)
    num = np.zeros((n, 2))
    den = np.zeros(n)
    for s in ("left", "right"):
        fz = df[f"foot_force_{s}_z"].to_numpy()
        tx = df[f"foot_torque_{s}_x"].to_numpy()
        ty = df[f"foot_torque_{s}_y"].to_numpy()
        yaw = df[f"true_foot_yaw_{s}"].to_numpy()
        px = df[f"true_foot_pos_{s}_x"].to_numpy()
        py = df[f"true_foot_pos_{s}_y"].to_numpy()
        ok = fz > thr / 2
        with np.errstate(invalid="ignore", divide="ignore"):
            cx = np.where(ok, -ty / fz, 0.0)
            cy = np.where(ok, tx / fz, 0.0)
        c, sn = np.cos(yaw), np.sin(yaw)
        f = np.where(ok, fz, 0.0)
        num[:, 0] += f * (px + c * cx - sn * cy)
        num[:, 1] += f * (py + sn * cx + c * cy)
        den += f
    with np.errstate(invalid="ignore", divide="ignore"):
        zmp = np.where(den[:, None] > thr, num / den[:, None], np.nan)
    margin = np.full(n, np.nan)
    size = (robot.sole.length, robot.sole.width)
    for i in range(n):
        if not np.all(np.isfinite(zmp[i])):
            continue
        feet = [
            (
                df[f"true_foot_pos_{s}_x"].iat[i],
                df[f"true_foot_pos_{s}_y"].iat[i],
                df[f"true_foot_yaw_{s}"].iat[i],
            )
            for s in ("left", "right")
            if df[f"true_foot_fz_{s}"].iat[i] > thr / 2
        ]
        if not feet:
            continue
        poly = support_polygon(feet, size, sole_offset=(robot.sole.x_offset, 0.0))
        margin[i] = polygon_margin(zmp[i], poly)
    valid = np.isfinite(margin)
    # a CoP from forces at the polygon's own corners lies on its edge up to rounding: 1 um
    ratio = float(np.mean(margin[valid] >= -_EDGE_TOL)) if valid.any() else 0.0
    return {
        "zmp": zmp,
        "margin": margin,
        "inside_ratio": ratio,
        "min_margin": float(np.min(margin[valid])) if valid.any() else float("nan"),
    }


def walk(
    robot: str | Path | RobotDescription,
    *,
    steps: int = 20,
    pattern: str = "preview",
    out_dir: str | Path | None = None,
    video: bool = False,
    options: SimOptions | None = None,
    params: WalkingControllerParams | None = None,
    plan: FootstepPlan | None = None,
    swing: SwingProfile | None = None,
    settle_s: float = 0.5,
    log_format: str = "parquet",
) -> WalkResult:
    """Walk ``steps`` steps on flat ground in closed loop.

    Args:
        robot: robot name or description, or a robot file (``.toml`` path, or a loaded
            :class:`~bipedlab.robots._user_robot.UserRobot`; docs/robot_files.md).
        steps: number of steps, >= 1.
        pattern: ``"lipm"`` (Kajita 2001) or ``"preview"`` (Kajita 2003).
        out_dir: where to write ``log.parquet``, plots and (with ``video``) ``walk.mp4``;
            ``None`` writes nothing.
        video: render an MP4 (needs an OpenGL backend; without one the run completes and
            ``video_message`` says why there is no video).
        options: simulator options (default: noise on, no servo delay).
        params: controller gains (default :meth:`WalkingControllerParams.for_robot`).
        plan: footstep plan override (default :func:`gait_for`).
        swing: swing profile override.
        settle_s: standing time before the pattern starts [s].
        log_format: ``"parquet"`` or ``"csv"``.

    Returns:
        :class:`WalkResult` (a fall is ``fell=True``, not an exception).
    """
    from bipedlab.sim._user_sim import UserSimulator, is_robot_file

    user = is_robot_file(robot)
    desc = None if user else get_robot(robot)  # type: ignore[arg-type]
    check_int("steps", steps, 1, 1000)
    if pattern not in GENERATORS:
        raise UnknownNameError("pattern", pattern, list(GENERATORS))
    if log_format not in ("parquet", "csv"):
        raise ParameterError("log_format", "'parquet' or 'csv'", log_format)
    # a robot file (.toml) or a loaded UserRobot: its MJCF through UserSimulator
    sim = UserSimulator(robot, options) if user else Simulator(desc, options)  # type: ignore[arg-type]
    desc = sim.robot
    dplan, dswing = gait_for(desc, steps)
    plan = plan or dplan
    swing = swing or dswing
    pat = GENERATORS[pattern](plan, pattern_com_height(desc), sim.control_period, swing=swing)
    ctl = WalkingController(desc, pat, params, control_period=sim.control_period)
    obs = sim.reset(ctl.initial_q(), settle_s=settle_s, base_xy=ctl.initial_base_xy)
    ctl.reset()
    recorder = None
    video_message = None
    out = Path(out_dir) if out_dir is not None else None
    if video:
        from bipedlab.sim._video import VideoRecorder, video_available

        ok, why = video_available()
        if ok and out is not None:
            out.mkdir(parents=True, exist_ok=True)
            recorder = VideoRecorder(sim, out / "walk.mp4")
        elif out is None:
            video_message = "no video: --video needs --out DIR to write walk.mp4 into"
        else:
            video_message = why
    com0 = sim.true_state().com.copy()
    try:
        run = run_closed_loop(sim, ctl, len(pat.t), video=recorder, observation=obs)
    finally:
        if recorder is not None:
            recorder.close()
    com1 = sim.true_state().com
    fell = run.status is RunStatus.FELL
    t_end = run.sim_time
    touchdowns = [fh.t_touchdown for fh in plan.footholds() if fh.step > 0]
    steps_done = sum(1 for td in touchdowns if td <= t_end + 1e-9) if fell else plan.n_steps
    df = run.log.to_frame() if run.log is not None else None
    stats = (
        zmp_statistics(df, desc)
        if df is not None and len(df)
        else {"inside_ratio": 0.0, "min_margin": float("nan"), "zmp": np.zeros((0, 2))}
    )
    if df is not None and len(df):
        e = stats["zmp"] - df[["zmp_ref_x", "zmp_ref_y"]].to_numpy()
        ok = np.all(np.isfinite(e), axis=1)
        rms = float(np.sqrt(np.mean(np.sum(e[ok] ** 2, axis=1)))) if ok.any() else float("nan")
    else:
        rms = float("nan")
    res = WalkResult(
        robot=desc.name,
        pattern=pattern,
        steps_planned=plan.n_steps,
        steps_done=steps_done,
        fell=fell,
        distance_m=float(com1[0] - com0[0]),
        zmp_inside_ratio=float(stats["inside_ratio"]),
        zmp_min_margin_m=float(stats["min_margin"]),
        zmp_tracking_rms_m=rms,
        realtime_factor=run.realtime_factor,
        run=run,
        video_message=video_message,
    )
    if recorder is not None:
        res.video_path = recorder.path
    if out is not None and run.log is not None:
        out.mkdir(parents=True, exist_ok=True)
        res.log_path = run.log.save(out / f"log.{log_format}")
        from bipedlab.sim._plots import plot_run

        plot_run(df, desc, out, zmp=stats["zmp"])
    return res
