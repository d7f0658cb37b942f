"""Multi-stride trajectories in the world frame, energies and impact losses."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bipedlab._params import check_int
from bipedlab.passive._model import RTOL, PassiveModel
from bipedlab.passive._status import Status


def total_mass(model: PassiveModel) -> float:
    """Total mass in the model's mass unit (the simplest walker: its hip mass, 1)."""
    P = model.params
    kind = model.kind
    if kind == "compass":
        return P.m_h + 2 * P.m
    if kind == "kneed":
        return P.m_h + 2 * (P.m_t + P.m_s)
    if kind == "rimless":
        return P.m
    return 1.0


def gravity(model: PassiveModel) -> float:
    return getattr(model.params, "g", 1.0)


def foot_radius(model: PassiveModel) -> float:
    return getattr(model.params, "R", 0.0)


@dataclass(frozen=True)
class Trajectory:
    """Strides stitched together.

    Attributes:
        model: Model name.
        t: Times (model time unit), shape (N,).
        states: States in each stride's own leg numbering (stance = leg 1), shape (N, n).
        stride: Stride index of each sample.
        origin_along: Along-slope position of each stride's reference point (stance contact for
            point feet), shape (N,).
        kinetic, potential: Energies in the world frame, shape (N,).
        events: ``(time, kind, energy_before, energy_after)`` for every impact, kind
            ``"knee_strike"`` or ``"heel_strike"``.
        status: Status of the last stride.
        periods, step_lengths: Per completed stride.
    """

    model: str
    state_names: tuple[str, ...]
    t: np.ndarray
    states: np.ndarray
    stride: np.ndarray
    origin_along: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    events: list[tuple[float, str, float, float]]
    status: Status
    periods: np.ndarray
    step_lengths: np.ndarray

    @property
    def total(self) -> np.ndarray:
        return self.kinetic + self.potential


def _resample(
    times: np.ndarray, states: np.ndarray, per_segment: int
) -> tuple[np.ndarray, np.ndarray]:
    """Cubic-spline resampling of each smooth piece (pieces end at impacts, whose rows repeat a
    time) — the 8th-order integrator takes few, long steps; plots want dense curves."""
    from scipy.interpolate import CubicSpline

    cuts = np.where(np.diff(times) <= 0.0)[0] + 1
    ts, xs = [], []
    for a, b in zip(np.concatenate([[0], cuts]), np.concatenate([cuts, [len(times)]]), strict=True):
        t, x = times[a:b], states[a:b]
        if len(t) < 4:
            ts.append(t)
            xs.append(x)
            continue
        tt = np.linspace(t[0], t[-1], per_segment)
        ts.append(tt)
        xs.append(CubicSpline(t, x, axis=0)(tt))
    return np.concatenate(ts), np.vstack(xs)


def walk(
    model: PassiveModel,
    state=None,
    *,
    strides: int = 10,
    rtol: float = RTOL,
    atol: float = 1e-12,
    dense: int = 80,
) -> Trajectory:
    """Simulate ``strides`` strides from ``state`` (default: the gait), recording everything.

    Args:
        dense: Samples per smooth piece of each stride (cubic-spline resampling of the
            integrator's steps, for plots and animations); 0 keeps the raw steps. Impact
            energies (``events``) always come from the exact states.
    """
    strides = check_int("strides", strides, 1, 10_000)
    if state is None:
        g = model.find_gait()
        state = g.state if hasattr(g, "state") else model.to_state(model.default_guess())
    x = model.check_state(state)
    gam = model.slope
    Mg = total_mass(model) * gravity(model)
    R = foot_radius(model)
    ts, xs, ks, org = [], [], [], []
    events = []
    periods, steps = [], []
    t0 = 0.0
    along = 0.0
    status = Status.WALKING
    for k in range(strides):
        r = model.stride(x, rtol=rtol, atol=atol, record=True)
        rt, rx = (r.times, r.states) if not dense else _resample(r.times, r.states, dense)
        n = len(rt)
        ts.append(t0 + rt)
        xs.append(rx)
        ks.append(np.full(n, k))
        org.append(np.full(n, along))
        if r.t_knee is not None:
            # the recorded rows hold the pre-impact and post-impact states at the knee time
            idx = np.where(np.isclose(r.times, r.t_knee, rtol=0, atol=1e-14))[0]
            if len(idx) >= 2:
                e = _energy_world(model, r.states[idx[[0, -1]]], along, gam, Mg)
                events.append((t0 + r.t_knee, "knee_strike", float(e[0]), float(e[1])))
        status = r.status
        if not r.status.ok:
            break
        e_before = _energy_world(model, r.states[-1:], along, gam, Mg)[0]
        new_along = along + r.step_length - R * float(x[0]) + R * float(r.state[0])
        e_after = _energy_world(model, r.state[None, :], new_along, gam, Mg)[0]
        events.append((t0 + r.period, "heel_strike", float(e_before), float(e_after)))
        periods.append(r.period)
        steps.append(r.step_length)
        t0 += r.period
        along = new_along
        x = r.state
    t = np.concatenate(ts)
    X = np.vstack(xs)
    O = np.concatenate(org)
    T, V = model.energy(X)
    V = V - Mg * O * math.sin(gam)
    return Trajectory(
        model.name,
        model.state_names,
        t,
        X,
        np.concatenate(ks),
        O,
        T,
        V,
        events,
        status,
        np.array(periods),
        np.array(steps),
    )


def _energy_world(model, X, along, gam, Mg):
    T, V = model.energy(X)
    return T + V - Mg * along * math.sin(gam)


def stride_energy_balance(model: PassiveModel, traj: Trajectory) -> list[dict]:
    """Per completed stride: energy lost in impacts vs work done by gravity (M g L sin gamma)."""
    Mg = total_mass(model) * gravity(model)
    out = []
    bounds = np.concatenate([[0.0], np.cumsum(traj.periods)])
    for k in range(len(traj.periods)):
        lo, hi = bounds[k] + 1e-12, bounds[k + 1] + 1e-12
        loss = sum(eb - ea for t, _, eb, ea in traj.events if lo < t <= hi)
        work = Mg * traj.step_lengths[k] * math.sin(model.slope)
        out.append({"stride": k, "impact_loss": loss, "gravity_work": work})
    return out
