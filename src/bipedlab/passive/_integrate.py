"""An adaptive Dormand–Prince 8(5,3) integrator with exact event location, compiled with numba.

This is the hot path of every passive-walker computation. It integrates ``y' = f(y)`` (the
passive models are autonomous) with error control ``|err_i| <= atol + rtol |y_i|`` and watches a
vector of guard functions ``g(y)``. A guard crossing inside an accepted step is located by
Illinois (regula falsi) root finding on the step's dense output (cubic Hermite from the states
and derivatives at both ends) to 1e-13 in time, then polished by secant iterations on true
8th-order Runge–Kutta steps from the start of the step, so that the returned state satisfies
``|g(y)| ~ 1e-15`` and is as accurate as any integrator step — never "the first step past the
guard". (The dense output only brackets and seeds the root; the event state itself comes from a
true step.)

A guard is *armed* only after it has been seen strictly on its pre-crossing side (by more than
``ARM_EPS``); this makes restarting exactly on a guard surface (after an impact, after a
scuff) safe. ``dirs[i]`` selects crossings: -1 from + to -, +1 from - to +, 0 both.

The integrator knows no model. A model declares each continuous phase as a *system*: a small
named-tuple type (its value carries nothing; its type is the key) registered with
:func:`register_system` together with the phase's vector field ``rhs(y, p, out)`` and guard
functions ``guard(y, p, out)``. ``integrate(system, ...)`` is compiled once per system type, with
the model's functions resolved at compile time (inlined like hand-written code) and cached on
disk like any other numba function. (Passing the functions themselves as first-class values
costs an indirect call per evaluation and, from Python, a lookup per call, and makes the caller
uncacheable; a type key has neither cost.)

Every call is bounded: by a time limit in the model's time, by a budget of integrator steps
(accepted or rejected) and by a wall-clock deadline (checked every :data:`WALL_CHECK_EVERY`
steps), so that no initial state can make a call run for ever.

Coefficients are scipy's ``DOP853`` tableau (Hairer, Norsett & Wanner, *Solving ODEs I*), with
its combined 5th/3rd-order error estimator. At the tolerances used here (1e-10 to 1e-12) the 8th
order takes about a quarter of the steps of a 5th-order method.
"""

from __future__ import annotations

import time

import numba as nb
import numpy as np
from numba.extending import overload
from scipy.integrate._ivp.rk import DOP853 as _DOP

from bipedlab.passive import _status as S

_NS = _DOP.n_stages  # 12
_A = np.ascontiguousarray(_DOP.A[:_NS, :_NS], dtype=np.float64)
_B = np.ascontiguousarray(_DOP.B, dtype=np.float64)
_E3 = np.ascontiguousarray(_DOP.E3, dtype=np.float64)
_E5 = np.ascontiguousarray(_DOP.E5, dtype=np.float64)
_EXP = -1.0 / (_DOP.error_estimator_order + 1.0)

ARM_EPS = 1e-10
MAX_GUARDS = 8
#: the wall-clock deadline is checked once per this many integrator steps
WALL_CHECK_EVERY = 256

#: integrate() status codes
EVENT = 0
T_MAX = 1
FAILED = 2  # step size underflow with finite derivatives
FAILED_NONFINITE = 3  # step size underflow because the step's error estimate was not finite
STEP_BUDGET = 4
WALL_BUDGET = 5

_jit = nb.njit(cache=True)

#: decorator of a model's vector field and guard functions: compiled, and inlined (at numba IR
#: level) into the integrator, so that a model's functions cost what hand-inlined code costs
system_function = nb.njit(cache=True, inline="always")

_RHS: dict[type, object] = {}
_GUARD: dict[type, object] = {}


def register_system(system_type: type, rhs, guard) -> None:
    """Declare a model phase: ``system_type`` (a ``NamedTuple`` class, the key) integrates the
    vector field ``rhs(y, p, out)`` (fills ``out = dy/dt``) with the guards ``guard(y, p, out)``
    (fills ``out[:n_guard]``), both decorated with :data:`system_function`."""
    _RHS[system_type] = rhs
    _GUARD[system_type] = guard


def system_rhs(system, y, p, out):
    """``rhs`` of the registered ``system`` (compiled code only)."""
    raise NotImplementedError("system_rhs is only callable from compiled code")


def system_guard(system, y, p, out):
    """``guard`` of the registered ``system`` (compiled code only)."""
    raise NotImplementedError("system_guard is only callable from compiled code")


def _registered(table: dict, system):
    cls = getattr(system, "instance_class", None)
    return table.get(cls) if cls is not None else None


@overload(system_rhs, jit_options={"cache": True}, inline="always")
def _system_rhs(system, y, p, out):
    fn = _registered(_RHS, system)
    if fn is None:
        return None

    def impl(system, y, p, out):
        fn(y, p, out)

    return impl


@overload(system_guard, jit_options={"cache": True}, inline="always")
def _system_guard(system, y, p, out):
    fn = _registered(_GUARD, system)
    if fn is None:
        return None

    def impl(system, y, p, out):
        fn(y, p, out)

    return impl


@_jit
def wall_clock():
    """``time.perf_counter()`` from compiled code (the clock of the wall-clock deadlines)."""
    with nb.objmode(t="f8"):
        t = time.perf_counter()
    return t


@_jit
def _rk_step(system, y, h, p, K, ynew):
    """One DOP853 step of size h from y (K[0] must hold f(y)); fills K[1:13] and ynew."""
    n = y.shape[0]
    tmp = K[_NS]  # scratch: K[12] is overwritten by f(ynew) below
    for s in range(1, _NS):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += _A[s, j] * K[j, i]
            tmp[i] = y[i] + h * acc
        system_rhs(system, tmp, p, K[s])
    for i in range(n):
        acc = 0.0
        for j in range(_NS):
            acc += _B[j] * K[j, i]
        ynew[i] = y[i] + h * acc
    system_rhs(system, ynew, p, K[_NS])


@_jit
def _dense(y, ynew, h, K, theta, out):
    """Cubic Hermite interpolant between (y, f(y)) and (ynew, f(ynew)) at fraction theta."""
    n = y.shape[0]
    t2 = theta * theta
    t3 = t2 * theta
    h00 = 2 * t3 - 3 * t2 + 1
    h10 = t3 - 2 * t2 + theta
    h01 = -2 * t3 + 3 * t2
    h11 = t3 - t2
    for i in range(n):
        out[i] = h00 * y[i] + h10 * h * K[0, i] + h01 * ynew[i] + h11 * h * K[_NS, i]


@_jit
def end_status(st, on_t_max):
    """The stride status (``_status`` code) of an :func:`integrate` that ended without an event;
    ``on_t_max`` is the model's status for reaching the time limit."""
    if st == T_MAX:
        return on_t_max
    if st == STEP_BUDGET:
        return S.STEP_BUDGET_EXCEEDED
    if st == WALL_BUDGET:
        return S.WALL_BUDGET_EXCEEDED
    return S.INTEGRATION_FAILED


#: why an integration failed, by the integrator's last status (``StrideResult.reason``)
FAILURE_REASONS = {
    FAILED: "step size underflow (singular configuration?)",
    FAILED_NONFINITE: "non-finite derivatives or error estimate (the state left the model's "
    "domain)",
}


@_jit
def _arm(gval, d):
    if d < 0:
        return gval > ARM_EPS
    if d > 0:
        return gval < -ARM_EPS
    return abs(gval) > ARM_EPS


@_jit
def _crossed(g0, g1, d):
    if d < 0:
        return g0 > 0.0 and g1 <= 0.0
    if d > 0:
        return g0 < 0.0 and g1 >= 0.0
    return (g0 > 0.0 and g1 <= 0.0) or (g0 < 0.0 and g1 >= 0.0)


@_jit
def _gdense(system, i, y, ynew, h, K, p, theta, yint, gbuf):
    _dense(y, ynew, h, K, theta, yint)
    system_guard(system, yint, p, gbuf)
    return gbuf[i]


@_jit
def _locate(system, i, y, ynew, h, K, p, g0, g1, yint):
    """Root of guard i on the dense output in theta in (0, 1] (Illinois method)."""
    gbuf = np.empty(MAX_GUARDS)
    a, fa = 0.0, g0
    b, fb = 1.0, g1
    side = 0
    tol = 1e-13 / max(h, 1e-300)
    c = b
    for _ in range(200):
        c = (a * fb - b * fa) / (fb - fa)
        fc = _gdense(system, i, y, ynew, h, K, p, c, yint, gbuf)
        if fc == 0.0 or abs(b - a) < tol:
            break
        if (fc > 0.0) == (fb > 0.0):
            b, fb = c, fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb *= 0.5
            side = 1
        if abs(b - a) < tol:
            c = b if abs(fb) < abs(fa) else a
            break
    return c


@_jit
def _polish(system, i, y, h, theta, K0, p, g_start, g_end):
    """Secant iterations on true RK steps from y so that guard i vanishes at the event state.

    The iterates stay inside the bracket ``(0, h]`` of the accepted step, whose ends have the
    guard values ``g_start`` (pre-crossing side) and ``g_end``: an iterate the secant would put
    outside the current bracket is replaced by the bracket's midpoint (the secant alone can jump
    far outside the step on a nearly flat guard and return an event before the step's start).
    """
    n = y.shape[0]
    K = np.empty((_NS + 1, n))
    ye = np.empty(n)
    gbuf = np.empty(MAX_GUARDS)
    for i_ in range(n):
        K[0, i_] = K0[0, i_]
    pre_positive = g_start > 0.0
    lo, hi = 0.0, h
    s1 = theta * h
    _rk_step(system, y, s1, p, K, ye)
    system_guard(system, ye, p, gbuf)
    f1 = gbuf[i]
    if f1 == 0.0:
        return s1, ye
    if (f1 > 0.0) == pre_positive:
        lo = s1
    else:
        hi = s1
    s0 = s1 * (1.0 - 1e-7) if s1 > 0 else 1e-12
    _rk_step(system, y, s0, p, K, ye)
    system_guard(system, ye, p, gbuf)
    f0 = gbuf[i]
    if f0 != 0.0 and s0 > lo and s0 < hi:
        if (f0 > 0.0) == pre_positive:
            lo = s0
        else:
            hi = s0
    for _ in range(8):
        if f1 == f0:
            break
        s2 = s1 - f1 * (s1 - s0) / (f1 - f0)
        if not (s2 > lo and s2 <= hi):
            s2 = 0.5 * (lo + hi)
        s0, f0 = s1, f1
        s1 = s2
        _rk_step(system, y, s1, p, K, ye)
        system_guard(system, ye, p, gbuf)
        f1 = gbuf[i]
        if f1 != 0.0:
            if (f1 > 0.0) == pre_positive:
                lo = max(lo, s1)
            else:
                hi = min(hi, s1)
        if abs(f1) < 1e-15 or abs(s1 - s0) < 1e-15:
            break
    if not (s1 > 0.0 and s1 <= h):  # cannot happen with the bracket; kept as a guarantee
        s1 = hi
        _rk_step(system, y, s1, p, K, ye)
    return s1, ye


@_jit
def integrate(
    system,
    n_guard,
    dirs,
    y0,
    t0,
    t_max,
    p,
    rtol,
    atol,
    h0,
    rec_t,
    rec_y,
    rec_n0,
    max_steps,
    deadline,
):
    """Integrate from ``y0`` at time ``t0`` until a guard event, ``t_max`` or a budget.

    Args:
        system: A registered system (:func:`register_system`): its type selects the vector
            field and the guards.
        n_guard: Number of guards (<= ``MAX_GUARDS``).
        dirs: Crossing direction per guard (-1, 0, +1).
        y0: Initial state.
        t0: Initial time.
        t_max: Time limit (absolute).
        p: Parameter vector passed to ``rhs`` and ``guard``.
        rtol, atol: Error tolerances.
        h0: Initial step (<= 0: choose automatically).
        rec_t, rec_y: Buffers for accepted steps (times, states); length 0 to record nothing.
        rec_n0: Index of the first free row in the buffers.
        max_steps: Budget of integrator steps (accepted or rejected) for this call.
        deadline: Wall-clock deadline (:func:`wall_clock` time; ``inf``: none).

    Returns:
        (status, t, y, which, rec_n, n_steps): status EVENT / T_MAX / FAILED / FAILED_NONFINITE /
        STEP_BUDGET / WALL_BUDGET, final time and state, index of the guard that fired (-1 if
        none), rows used in the buffers, steps taken (accepted or rejected).
    """
    n = y0.shape[0]
    y = y0.copy()
    K = np.empty((_NS + 1, n))
    ynew = np.empty(n)
    yint = np.empty(n)
    gv = np.empty(MAX_GUARDS)
    gnew = np.empty(MAX_GUARDS)
    armed = np.zeros(MAX_GUARDS, dtype=np.bool_)
    system_rhs(system, y, p, K[0])
    system_guard(system, y, p, gv)
    for i in range(n_guard):
        armed[i] = _arm(gv[i], dirs[i])
    t = t0
    rec_n = rec_n0
    cap = rec_t.shape[0]
    if rec_n < cap:
        rec_t[rec_n] = t
        rec_y[rec_n, :] = y
        rec_n += 1
    if h0 <= 0.0:
        scale = 0.0
        for i in range(n):
            d = abs(K[0, i]) / (atol + rtol * abs(y[i]))
            scale = max(scale, d)
        h = 0.01 if scale == 0.0 else min(0.1, 0.01 * (1.0 / scale) ** 0.2)
    else:
        h = h0
    n_steps = 0
    finite = True
    while True:
        if t >= t_max:
            return T_MAX, t, y, -1, rec_n, n_steps
        if t + h > t_max:
            h = t_max - t
            if h < 1e-14:
                return T_MAX, t, y, -1, rec_n, n_steps
        if not h >= 1e-14 * max(1.0, abs(t)):  # also catches h = nan
            return (FAILED if finite else FAILED_NONFINITE), t, y, -1, rec_n, n_steps
        if n_steps >= max_steps:
            return STEP_BUDGET, t, y, -1, rec_n, n_steps
        if n_steps % WALL_CHECK_EVERY == WALL_CHECK_EVERY - 1 and wall_clock() > deadline:
            return WALL_BUDGET, t, y, -1, rec_n, n_steps
        n_steps += 1
        _rk_step(system, y, h, p, K, ynew)
        e5 = 0.0
        e3 = 0.0
        for i in range(n):
            a5 = 0.0
            a3 = 0.0
            for j in range(_NS + 1):
                a5 += _E5[j] * K[j, i]
                a3 += _E3[j] * K[j, i]
            sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
            e5 += (a5 / sc) ** 2
            e3 += (a3 / sc) ** 2
        if e5 == 0.0 and e3 == 0.0:
            err = 0.0
        else:
            err = abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * n)
        if not np.isfinite(err):
            finite = False
            h *= 0.2
            continue
        finite = True
        if err > 1.0:
            h *= max(0.2, 0.9 * err**_EXP)
            continue
        # accepted step: look for guard crossings
        system_guard(system, ynew, p, gnew)
        first = -1
        first_theta = 2.0
        for i in range(n_guard):
            if armed[i] and _crossed(gv[i], gnew[i], dirs[i]):
                th = _locate(system, i, y, ynew, h, K, p, gv[i], gnew[i], yint)
                if th < first_theta:
                    first_theta = th
                    first = i
        if first >= 0:
            te, ye = _polish(system, first, y, h, first_theta, K, p, gv[first], gnew[first])
            if rec_n < cap:
                rec_t[rec_n] = t + te
                rec_y[rec_n, :] = ye
                rec_n += 1
            return EVENT, t + te, ye, first, rec_n, n_steps
        t += h
        for i in range(n):
            y[i] = ynew[i]
            K[0, i] = K[_NS, i]
        for i in range(n_guard):
            gv[i] = gnew[i]
            if not armed[i]:
                armed[i] = _arm(gv[i], dirs[i])
        if rec_n < cap:
            rec_t[rec_n] = t
            rec_y[rec_n, :] = y
            rec_n += 1
        fac = 5.0 if err == 0.0 else min(5.0, 0.9 * err**_EXP)
        h *= fac


@_jit
def solve2(a00, a01, a11, b0, b1):
    """Solve the symmetric 2x2 system ``[[a00, a01], [a01, a11]] x = b`` (Cramer's rule)."""
    det = a00 * a11 - a01 * a01
    return (b0 * a11 - a01 * b1) / det, (a00 * b1 - a01 * b0) / det


@_jit
def solve3(a00, a01, a02, a11, a12, a22, b0, b1, b2):
    """Solve a symmetric 3x3 system by Cramer's rule."""
    c00 = a11 * a22 - a12 * a12
    c01 = a12 * a02 - a01 * a22
    c02 = a01 * a12 - a11 * a02
    det = a00 * c00 + a01 * c01 + a02 * c02
    x0 = (b0 * c00 + b1 * c01 + b2 * c02) / det
    x1 = (b0 * c01 + b1 * (a00 * a22 - a02 * a02) + b2 * (a01 * a02 - a00 * a12)) / det
    x2 = (b0 * c02 + b1 * (a02 * a01 - a00 * a12) + b2 * (a00 * a11 - a01 * a01)) / det
    return x0, x1, x2


@_jit
def solve_small(A, b, x):
    """Solve A x = b for small dense A by Gaussian elimination with partial pivoting (A, b copied)."""
    n = b.shape[0]
    M = A.copy()
    r = b.copy()
    for k in range(n):
        piv = k
        big = abs(M[k, k])
        for i in range(k + 1, n):
            if abs(M[i, k]) > big:
                big = abs(M[i, k])
                piv = i
        if piv != k:
            for j in range(n):
                tmp = M[k, j]
                M[k, j] = M[piv, j]
                M[piv, j] = tmp
            tmp = r[k]
            r[k] = r[piv]
            r[piv] = tmp
        for i in range(k + 1, n):
            f = M[i, k] / M[k, k]
            for j in range(k, n):
                M[i, j] -= f * M[k, j]
            r[i] -= f * r[k]
    for i in range(n - 1, -1, -1):
        acc = r[i]
        for j in range(i + 1, n):
            acc -= M[i, j] * x[j]
        x[i] = acc / M[i, i]


@_jit
def impact_kkt(De, E, qdm):
    """Post-impact velocities: solve [De -E^T; E 0][qd+; F] = [De qd-; 0]; returns (qd+, F)."""
    ne = De.shape[0]
    nc = E.shape[0]
    A = np.zeros((ne + nc, ne + nc))
    b = np.zeros(ne + nc)
    for i in range(ne):
        acc = 0.0
        for j in range(ne):
            A[i, j] = De[i, j]
            acc += De[i, j] * qdm[j]
        b[i] = acc
        for k in range(nc):
            A[i, ne + k] = -E[k, i]
            A[ne + k, i] = E[k, i]
    sol = np.empty(ne + nc)
    solve_small(A, b, sol)
    return sol[:ne].copy(), sol[ne:].copy()
