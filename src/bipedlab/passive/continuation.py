"""Continuation of a gait in a parameter, period-n gaits and bifurcation diagrams."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_int
from bipedlab.passive._model import JAC_ATOL, JAC_RTOL, Gait, GaitSearchFailure, PassiveModel


@dataclass(frozen=True)
class ContinuationPoint:
    """One point of a continuation: the parameter value and the gait there (or why none)."""

    value: float
    gait: Gait | None
    reason: str = ""

    @property
    def max_multiplier(self) -> float:
        return float(np.max(np.abs(self.gait.multipliers))) if self.gait else math.nan


@dataclass(frozen=True)
class Bifurcation:
    """A detected loss of stability between two continuation points.

    Attributes:
        kind: ``"period_doubling"`` (a real multiplier through -1), ``"fold"`` (through +1) or
            ``"neimark_sacker"`` (a complex pair through the unit circle).
        value: Parameter value, by linear interpolation of the multiplier's modulus to 1.
    """

    kind: str
    value: float


@dataclass(frozen=True)
class ContinuationResult:
    param: str
    points: list[ContinuationPoint]
    bifurcations: list[Bifurcation] = field(default_factory=list)

    def rows(self) -> list[dict]:
        """Table rows (one per point) for CSV/JSON output."""
        out = []
        for p in self.points:
            row = {self.param: p.value, "found": p.gait is not None, "reason": p.reason}
            if p.gait is not None:
                g = p.gait
                row.update({f"x_{i}": float(v) for i, v in enumerate(g.state)})
                row.update(
                    period=g.period,
                    step_length=g.step_length,
                    speed=g.speed,
                    max_abs_multiplier=p.max_multiplier,
                    stable=g.stable,
                )
                for i, mu in enumerate(g.multipliers):
                    row[f"mult_{i}_re"] = float(mu.real)
                    row[f"mult_{i}_im"] = float(mu.imag)
            out.append(row)
        return out


def _with(model: PassiveModel, param: str, value: float) -> PassiveModel:
    return model.with_params(**{param: value})


def continue_gait(
    model: PassiveModel,
    param: str,
    start: float,
    stop: float,
    *,
    steps: int = 50,
    guess: np.ndarray | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> ContinuationResult:
    """Follow a period-1 gait as ``param`` goes from ``start`` to ``stop``.

    Natural-parameter continuation with a secant predictor: each gait is found by Newton from the
    extrapolation of the two previous ones. Stability changes between consecutive points are
    classified by which multiplier left the unit circle.

    Args:
        model: The walker (its other parameters stay fixed).
        param: Name of a parameter of ``model.params`` (``"slope"``, ``"m_h"``, ...).
        start, stop: Range of the parameter.
        steps: Number of intervals (``steps + 1`` points), >= 1.
        guess: Section coordinates near the gait at ``start`` (default: the model's guess).
        progress: Called with ``(done, total)`` after each point.
    """
    n = check_int("steps", steps, 1, 100_000)
    if not hasattr(model.params, param):
        raise ParameterError(
            "param", f"a parameter of {model.kind}: {', '.join(model.param_dict())}", param
        )
    values = np.linspace(float(start), float(stop), n + 1)
    _with(model, param, values[0])  # validates the range early
    _with(model, param, values[-1])
    pts: list[ContinuationPoint] = []
    history: list[tuple[float, np.ndarray]] = []
    z = None if guess is None else np.asarray(guess, dtype=float)
    for k, v in enumerate(values):
        m = _with(model, param, v)
        if len(history) >= 2:
            (v0, z0), (v1, z1) = history[-2], history[-1]
            pred = z1 + (z1 - z0) * (v - v1) / (v1 - v0)
        elif history:
            pred = history[-1][1]
        else:
            pred = z
        g = m.find_gait(pred)
        if isinstance(g, GaitSearchFailure) and history:
            g = m.find_gait(history[-1][1])
        if isinstance(g, GaitSearchFailure):
            pts.append(ContinuationPoint(float(v), None, g.reason))
        else:
            pts.append(ContinuationPoint(float(v), g))
            history.append((float(v), g.section))
        if progress:
            progress(k + 1, n + 1)
    return ContinuationResult(param, pts, detect_bifurcations(pts))


def detect_bifurcations(points: list[ContinuationPoint]) -> list[Bifurcation]:
    """Stability changes between consecutive found gaits."""
    out = []
    found = [p for p in points if p.gait is not None]
    for a, b in zip(found, found[1:], strict=False):
        ma, mb = a.max_multiplier, b.max_multiplier
        if (ma < 1.0) == (mb < 1.0):
            continue
        lead = b.gait.multipliers[0] if mb >= 1.0 else a.gait.multipliers[0]
        if abs(lead.imag) > 1e-9:
            kind = "neimark_sacker"
        elif lead.real < 0:
            kind = "period_doubling"
        else:
            kind = "fold"
        value = a.value + (1.0 - ma) * (b.value - a.value) / (mb - ma)
        out.append(Bifurcation(kind, float(value)))
    return out


def period_n_map(model: PassiveModel, z: np.ndarray, n: int):
    """``P^n`` in section coordinates; returns (ok, z_n, total period, total step length)."""
    T = 0.0
    L = 0.0
    for _ in range(n):
        st, z, r = model.stride_map(z, rtol=JAC_RTOL, atol=JAC_ATOL)
        if not st.ok:
            return False, z, T, L
        T += r.period
        L += r.step_length
    return True, z, T, L


def find_periodic(
    model: PassiveModel, n: int, guess: np.ndarray, *, tol: float = 1e-10, max_iter: int = 30
):
    """A period-``n`` gait (fixed point of ``P^n``) by Newton; returns ``(section, multipliers)``
    or ``None``."""
    n = check_int("n", n, 1, 64)
    z = np.asarray(guess, dtype=float)
    for _ in range(max_iter):
        ok, fz, _, _ = period_n_map(model, z, n)
        if not ok:
            return None
        J = _jac_n(model, z, n)
        if J is None:
            return None
        dz = np.linalg.solve(J - np.eye(z.size), -(fz - z))
        z = z + dz
        if np.max(np.abs(dz)) < tol:
            J = _jac_n(model, z, n)
            if J is None:
                return None
            return z, model.multipliers_from_jacobian(J)
    return None


def _jac_n(model, z, n, eps=1e-6):
    J = np.empty((z.size, z.size))
    for j in range(z.size):
        h = eps * max(1.0, abs(z[j]))
        zp, zm = z.copy(), z.copy()
        zp[j] += h
        zm[j] -= h
        okp, fp, _, _ = period_n_map(model, zp, n)
        okm, fm, _, _ = period_n_map(model, zm, n)
        if not (okp and okm):
            return None
        J[:, j] = (fp - fm) / (2 * h)
    return J


def bifurcation_diagram(
    model: PassiveModel,
    param: str,
    values: np.ndarray,
    *,
    guess: np.ndarray | None = None,
    transient: int = 150,
    keep: int = 32,
    coordinate: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> list[tuple[float, np.ndarray]]:
    """Brute-force bifurcation diagram: for each value, iterate the stride map ``transient``
    strides from the previous attractor, then record ``keep`` values of one section coordinate
    (Garcia 1998 Fig. 5 style). A walker that falls contributes an empty array."""
    out = []
    z = np.asarray(model.default_guess() if guess is None else guess, dtype=float)
    for k, v in enumerate(values):
        m = _with(model, param, float(v))
        zk = z.copy()
        vals = []
        ok = True
        for i in range(transient + keep):
            st, zk, _ = m.stride_map(zk)
            if not st.ok:
                ok = False
                break
            if i >= transient:
                vals.append(zk[coordinate])
        out.append((float(v), np.array(vals if ok else [])))
        if ok:
            z = zk
        if progress:
            progress(k + 1, len(values))
    return out
