"""Simulation of the floating-base walker on the compliant ground (fixed-step RK4, compiled)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bipedlab._errors import StateError
from bipedlab._params import check_int, check_range
from bipedlab.passive._model import PassiveModel
from bipedlab.passive._status import Status
from bipedlab.passive.compliant import _core as core
from bipedlab.passive.compliant._chain import _prm, floating_base, lift_state
from bipedlab.passive.compliant._contact import (
    FrictionParams,
    ImpactParams,
    KneeStopParams,
    SimSettings,
)


@dataclass(frozen=True)
class CompliantRun:
    """A compliant simulation.

    Attributes:
        model: Model name.
        status: ``WALKING`` if all strides completed, else how it stopped.
        touchdowns: Heel strikes, rows ``(t [s], foot, s [m], E [J], W [J])`` (row 0: the start):
            time, foot index, along-slope contact position, total energy ``T + V + U`` and the
            work done by contact and knee forces up to then.
        periods, step_lengths: Per completed stride [s], [m].
        energy_lost: Per stride, drop of ``T + V + U`` between heel strikes [J].
        stats: Per stride (rows; columns named by :attr:`stat_names`).
        t, y, forces: Recorded time [s], states ``(q, qd, z0, z1, W)`` and
            ``(F_n0, F_t0, F_n1, F_t1, tau_knee0, tau_knee1, T, V, U)`` [N, N m, J].
        end_time: Simulated time [s].
        peak_normal_force: Largest normal force of either foot over the run [N].
    """

    model: str
    status: Status
    touchdowns: np.ndarray
    periods: np.ndarray
    step_lengths: np.ndarray
    energy_lost: np.ndarray
    stats: np.ndarray
    t: np.ndarray
    y: np.ndarray
    forces: np.ndarray
    end_time: float
    peak_normal_force: float
    stat_names: tuple[str, ...] = (
        "peak_normal_force",
        "peak_friction_ratio",
        "slip",
        "peak_knee_torque",
        "bounces",
        "scuffs",
        "double_support",
        "liftoff_time",
    )


def simulate_compliant(
    model: PassiveModel,
    state: Any,
    *,
    strides: int = 10,
    impact: ImpactParams | None = None,
    friction: FrictionParams | None = None,
    knee: KneeStopParams | None = None,
    settings: SimSettings | None = None,
    t_end: float | None = None,
) -> CompliantRun:
    """Simulate the floating-base walker on the compliant ground from a rigid post-heel-strike
    state (leg 0 = its stance leg, whose knee starts latched; leg 1 = its swing leg).

    Args:
        model: A compass-gait or kneed walker (gives masses, lengths, slope).
        state: Rigid state just after heel strike (see ``model.state_names``).
        strides: Heel strikes to simulate, >= 1.
        impact, friction, knee, settings: Contact, friction, knee-stop and integration parameters
            (defaults: ``ImpactParams.adams_seed002()``, ``FrictionParams.default()``,
            ``KneeStopParams.default()``, ``SimSettings()``).
        t_end: Stop after this time [s] (default: ``strides`` times the stride time limit).
    """
    impact = impact or ImpactParams.adams_seed002()
    settings = settings or SimSettings()
    fb = floating_base(model)
    q, qd = lift_state(model, state)
    if settings.precompress:
        # static penetration of one foot carrying the whole weight's normal component
        gam = model.slope
        d0 = (fb.total_mass * model.params.g * math.cos(gam) / impact.k) ** (1.0 / impact.e)
        q = q.copy()
        q[:2] -= d0 * np.array([math.sin(gam), math.cos(gam)])
    return simulate_floating(
        model,
        q,
        qd,
        strides=strides,
        impact=impact,
        friction=friction,
        knee=knee,
        settings=settings,
        t_end=t_end,
    )


def simulate_floating(
    model: PassiveModel,
    q: Any,
    qd: Any,
    *,
    strides: int = 10,
    impact: ImpactParams | None = None,
    friction: FrictionParams | None = None,
    knee: KneeStopParams | None = None,
    settings: SimSettings | None = None,
    ground_on: bool = True,
    knee_on: bool = True,
    t_end: float | None = None,
) -> CompliantRun:
    """Simulate the floating-base walker from coordinates ``q`` and rates ``qd`` (hip x, y [m],
    link angles [rad]; see :func:`floating_base`). Foot 0 starts in contact (armed), foot 1
    swinging; knee 0 starts latched (if latches are used).

    Args:
        ground_on, knee_on: Switch the ground contact / the knee stops off (free flight).
        Others: see :func:`simulate_compliant`.
    """
    impact = impact or ImpactParams.adams_seed002()
    friction = friction or FrictionParams.default()
    knee = knee or KneeStopParams.default()
    settings = settings or SimSettings()
    n = check_int("strides", strides, 1, 100_000)
    fb = floating_base(model)
    nq = fb.nq
    q = np.asarray(q, dtype=float).reshape(-1)
    qd = np.asarray(qd, dtype=float).reshape(-1)
    if q.shape != (nq,) or not np.all(np.isfinite(q)):
        raise StateError("q", f"{nq} finite coordinates (x_h, y_h, {', '.join(fb.angle_names)})", q)
    if qd.shape != (nq,) or not np.all(np.isfinite(qd)):
        raise StateError("qd", f"{nq} finite rates", qd)
    y0 = np.concatenate([q, qd, [0.0, 0.0, 0.0]])
    prm = _prm(model, fb, impact, friction, knee, ground_on=ground_on, knee_on=knee_on)
    t_end = float(t_end) if t_end is not None else n * settings.stride_time_limit
    check_range("t_end", t_end, 0.0, lo_open=True, unit="s")
    n_rec = int(t_end / settings.dt / settings.record_every) + 2
    n_rec = min(n_rec, 2_000_000)
    rec_t = np.empty(n_rec)
    rec_y = np.empty((n_rec, y0.size))
    rec_f = np.zeros((n_rec, 9))
    td = np.zeros((n + 1, 5))
    stats = np.zeros((n + 1, core.N_STATS))
    armed = np.array([True, False])
    # the rigid model's stance knee is locked: latched from the start (when latches are used)
    latched = np.array([knee.latch, False]) if len(fb.knees) else np.zeros(1, dtype=np.bool_)
    run_settings = core.RunSettings(
        settings.dt, t_end, n, settings.stride_time_limit, settings.record_every
    )
    buffers = core.Buffers(rec_t, rec_y, rec_f, td, stats)
    code, t, nr, ntd, _ = core.run(y0, fb.chain(), prm, armed, latched, run_settings, buffers)
    status = {
        core.RUN_DONE: Status.WALKING,
        core.RUN_FELL_FORWARD: Status.FELL_FORWARD,
        core.RUN_FELL_BACKWARD: Status.FELL_BACKWARD,
        core.RUN_TIMEOUT: Status.TIMEOUT,
        core.RUN_FAILED: Status.INTEGRATION_FAILED,
    }[int(code)]
    tds = td[:ntd].copy()
    return CompliantRun(
        model=model.name,
        status=status,
        touchdowns=tds,
        periods=np.diff(tds[:, 0]),
        step_lengths=np.diff(tds[:, 2]),
        energy_lost=-np.diff(tds[:, 3]),
        stats=stats[: max(ntd - 1, 1)].copy(),
        t=rec_t[:nr].copy(),
        y=rec_y[:nr].copy(),
        forces=rec_f[:nr].copy(),
        end_time=float(t),
        peak_normal_force=float(max(np.max(stats[:, core.ST_PEAK_FN]), 0.0)),
    )
