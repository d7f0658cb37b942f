"""CoM generators: analytic 3-D LIPM (Kajita 2001) and ZMP preview control (Kajita 2003)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from bipedlab._constants import GRAVITY
from bipedlab._params import check_range


def lipm_com(
    knot_t: np.ndarray, knot_p: np.ndarray, t: np.ndarray, z_c: float, g: float = GRAVITY
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bounded solution of the linear inverted pendulum ``x'' = (g/z_c)(x - p)`` for a
    piecewise-linear ZMP ``p`` (per horizontal axis), evaluated exactly at times ``t``.

    With ``w = sqrt(g/z_c)``, the divergent component ``xi = x + x'/w`` obeys
    ``xi' = w (xi - p)``; its only bounded solution is integrated backward from the end
    (where the ZMP stays put, ``xi = p``), segment by segment in closed form; the CoM then
    follows ``x' = w (xi - x)`` forward from ``x(0) = xi(0)`` (starts at rest). Per linear
    segment of slope ``m`` on ``[ta, tb]``::

        xi(t) = p(t) + m/w + c e^{w (t - tb)},    c = xi(tb) - p(tb-) - m/w
        x(t)  = p(t) + (c/2) e^{w (t - tb)} + d e^{-w (t - ta)}

    Args:
        knot_t: Knot times (K,) [s], non-decreasing; equal times mark ZMP jumps.
        knot_p: Knot ZMP positions (K, 2) [m].
        t: Sample times (N,) [s], within ``[knot_t[0], knot_t[-1]]``.
        z_c: CoM height above the ZMP plane [m].
        g: Gravity [m/s^2].

    Returns:
        ``(x, xd, xdd)`` each (N, 2): CoM position, velocity, acceleration.
    """
    w = math.sqrt(g / z_c)
    segs = [i for i in range(len(knot_t) - 1) if knot_t[i + 1] - knot_t[i] > 1e-12]
    ns = len(segs)
    ta = np.array([knot_t[i] for i in segs])
    tb = np.array([knot_t[i + 1] for i in segs])
    pa = np.array([knot_p[i] for i in segs])
    pb = np.array([knot_p[i + 1] for i in segs])
    m = (pb - pa) / (tb - ta)[:, None]
    c = np.zeros((ns, 2))
    xi_end = knot_p[-1].astype(float)
    for j in range(ns - 1, -1, -1):  # backward: xi at the right end of segment j is xi_end
        c[j] = xi_end - pb[j] - m[j] / w
        xi_end = pa[j] + m[j] / w + c[j] * math.exp(-w * (tb[j] - ta[j]))
    d = np.zeros((ns, 2))
    x_start = xi_end.copy()  # xi(0): start at rest
    for j in range(ns):
        d[j] = x_start - pa[j] - 0.5 * c[j] * math.exp(-w * (tb[j] - ta[j]))
        dt = tb[j] - ta[j]
        x_start = pb[j] + 0.5 * c[j] + d[j] * math.exp(-w * dt)
    k = np.clip(np.searchsorted(tb, t, side="left"), 0, ns - 1)
    tau_a = (t - ta[k])[:, None]
    tau_b = (t - tb[k])[:, None]
    p = pa[k] + m[k] * tau_a
    eb = np.exp(w * tau_b)
    ea = np.exp(-w * tau_a)
    x = p + 0.5 * c[k] * eb + d[k] * ea
    xd = m[k] + 0.5 * w * c[k] * eb - w * d[k] * ea
    xdd = w * w * (x - p)
    return x, xd, xdd


@dataclass(frozen=True)
class PreviewGains:
    """Gains of the ZMP preview servo of Kajita et al. 2003 (integral action, Katayama 1985).

    Attributes:
        A: (3, 3) cart-table state matrix for state ``[x, x', x'']``.
        B: (3,) input vector (input = CoM jerk).
        C: (3,) output row, ZMP ``p = x - (z_c/g) x''``.
        G_i: integral gain on the summed ZMP error.
        G_x: (3,) state feedback gain.
        G_d: (N_L,) preview gains on ``p_ref(k+1) .. p_ref(k+N_L)``.
        dt: sample time [s]; z_c: CoM height [m].
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    G_i: float
    G_x: np.ndarray
    G_d: np.ndarray
    dt: float
    z_c: float


def preview_gains(
    z_c: float,
    dt: float,
    *,
    preview_time: float = 1.6,
    q_e: float = 1.0,
    r: float = 1e-6,
    g: float = GRAVITY,
) -> PreviewGains:
    """Riccati gains of the ZMP preview servo (Kajita 2003 eqs. 12-17).

    Augmented system: ``X = [e_sum; dx]`` with the ZMP error integrated; cost
    ``sum q_e e^2 + r du^2`` in incremental form; the discrete algebraic Riccati equation is
    solved by ``scipy.linalg.solve_discrete_are``. Kajita 2003 used ``q_e = 1``,
    ``r = 1e-6``, ``dt = 5 ms`` and a 1.6 s preview.

    Args:
        z_c: CoM height [m], > 0.
        dt: Sample time [s], > 0.
        preview_time: Preview horizon [s], > 0.
        q_e: Weight on the ZMP error, > 0.
        r: Weight on the jerk increment, > 0.
        g: Gravity [m/s^2].

    Returns:
        The gains.
    """
    check_range("z_c", z_c, 0.0, 10.0, lo_open=True, unit="m")
    check_range("dt", dt, 0.0, 0.1, lo_open=True, unit="s")
    check_range("preview_time", preview_time, 0.0, 10.0, lo_open=True, unit="s")
    check_range("q_e", q_e, 0.0, None, lo_open=True)
    check_range("r", r, 0.0, None, lo_open=True)
    A = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    B = np.array([dt**3 / 6, dt * dt / 2, dt])
    C = np.array([1.0, 0.0, -z_c / g])
    At = np.zeros((4, 4))
    At[0, 0] = 1.0
    At[0, 1:] = C @ A
    At[1:, 1:] = A
    Bt = np.concatenate([[C @ B], B])[:, None]
    Q = np.zeros((4, 4))
    Q[0, 0] = q_e
    P = scipy.linalg.solve_discrete_are(At, Bt, Q, np.array([[r]]))
    S = float(r + (Bt.T @ P @ Bt)[0, 0])
    K = (Bt.T @ P @ At) / S
    G_i = float(K[0, 0])
    G_x = K[0, 1:].copy()
    Ac = At - Bt @ K
    n_l = max(1, int(round(preview_time / dt)))
    I_t = np.array([1.0, 0.0, 0.0, 0.0])
    X = -Ac.T @ P @ I_t
    G_d = np.empty(n_l)
    G_d[0] = -G_i
    for j in range(1, n_l):
        G_d[j] = float(Bt[:, 0] @ X) / S
        X = Ac.T @ X
    return PreviewGains(A=A, B=B, C=C, G_i=G_i, G_x=G_x, G_d=G_d, dt=dt, z_c=z_c)


def preview_com(
    p_ref: np.ndarray, gains: PreviewGains
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Run the preview servo over a sampled ZMP reference (both axes at once).

    The cart starts at rest above ``p_ref[0]``; the reference beyond the end is held at its
    last value.

    Args:
        p_ref: (N, 2) reference ZMP [m], sampled at ``gains.dt``.
        gains: From :func:`preview_gains`.

    Returns:
        ``(x, xd, xdd, p)`` each (N, 2): CoM position, velocity, acceleration and the
        cart-table ZMP ``x - (z_c/g) x''`` of the generated motion.
    """
    n = len(p_ref)
    n_l = len(gains.G_d)
    pad = np.concatenate([p_ref, np.repeat(p_ref[-1:], n_l, axis=0)])
    # preview term f(k) = sum_j G_d(j) p_ref(k + j), j = 1..N_L
    win = np.lib.stride_tricks.sliding_window_view(pad[1:], n_l, axis=0)[:n]  # (n, 2, n_l)
    f = win @ gains.G_d
    A, B, C = gains.A, gains.B, gains.C
    state = np.zeros((3, 2))
    state[0] = p_ref[0]
    out = np.empty((n, 3, 2))
    p_out = np.empty((n, 2))
    e_sum = np.zeros(2)
    for k in range(n):
        out[k] = state
        p = C @ state
        p_out[k] = p
        e_sum += p - p_ref[k]
        u = -gains.G_i * e_sum - gains.G_x @ state - f[k]
        state = A @ state + np.outer(B, u)
    return out[:, 0], out[:, 1], out[:, 2], p_out
