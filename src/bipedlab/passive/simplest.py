"""The simplest walking model (Garcia, Chatterjee, Ruina & Coleman 1998).

A point hip mass ``M`` on massless legs with point-mass feet ``m``, in the limit ``m/M -> 0``.
Dimensionless: lengths in leg lengths ``l``, time in ``sqrt(l/g)``, energy in ``M g l``.
State ``(th, phi, thd, phid)``: stance-leg angle from the slope normal and the angle between the
legs (Garcia's variables and sign conventions), and their rates. Equations (Garcia 1998 eqs.
(3)-(4)):

    th'' = sin(th - gamma)
    phi'' = sin(th - gamma) + th'^2 sin(phi) - cos(th - gamma) sin(phi)

Heel strike at ``phi = 2 th`` with the swing foot in front; the scuff at ``phi ~ 0`` (mid-swing)
is recorded and ignored, as in the paper. Heel-strike map (Garcia eq. (5)):
``th+ = -th-, phi+ = -2 th-, thd+ = cos(2 th-) thd-, phid+ = cos(2 th-)(1 - cos(2 th-)) thd-``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np

from bipedlab.passive import _status as S
from bipedlab.passive._events import (
    CROSS_FELL_BACKWARD,
    CROSS_HEEL_STRIKE,
    CROSS_SCUFF,
    classify_foot_crossing,
)
from bipedlab.passive._integrate import (
    EVENT,
    end_status,
    integrate,
    register_system,
    system_function,
)
from bipedlab.passive._model import PassiveModel, slope_field

_jit = nb.njit(cache=True)

#: index of each parameter in the parameter vector ``p`` (:meth:`SimplestParams.vector`)
P_GAMMA = 0
PARAM_NAMES = ("gamma",)


@dataclass(frozen=True)
class SimplestParams:
    """Simplest-walker parameters (dimensionless).

    Attributes:
        slope: Slope angle [rad], in [0, pi/2).
    """

    slope: float = 0.009

    def __post_init__(self) -> None:
        slope_field(self.slope)

    @classmethod
    def garcia1998(cls) -> SimplestParams:
        """Garcia et al., "The simplest walking model: stability, complexity, and scaling",
        J. Biomech. Eng. 120:281-288, 1998: the slope 0.009 rad at which the paper reports the
        stable (long-period) gait th* = 0.2003109, thd* = -0.1998325."""
        return cls(slope=0.009)

    def vector(self) -> np.ndarray:
        return np.array([self.slope])


# --- the model's hybrid system: vector field, guards, reset -----------------------------------

#: guards: 0 swing-foot height (either direction), 1 hip height above 0.2 l (downwards)
GUARD_FOOT, GUARD_HIP = 0, 1
N_GUARDS = 2


@system_function
def rhs(y, p, out):
    """Garcia et al. 1998, eqs. (3)-(4); time unit sqrt(l/g)."""
    th, ph, thd = y[0], y[1], y[2]
    gam = p[P_GAMMA]
    thdd = math.sin(th - gam)
    out[0] = y[2]
    out[1] = y[3]
    out[2] = thdd
    out[3] = thdd + thd * thd * math.sin(ph) - math.cos(th - gam) * math.sin(ph)


@system_function
def guard(y, p, out):
    out[GUARD_FOOT] = math.cos(y[0]) - math.cos(y[0] - y[1])  # swing foot height (units of l)
    out[GUARD_HIP] = math.cos(y[0]) - 0.2


class SimplestSwing(NamedTuple):
    """The simplest walker's single continuous phase (a type key, see ``register_system``)."""

    phase: int = 0


register_system(SimplestSwing, rhs, guard)
SWING = SimplestSwing()


@_jit
def heel_strike(y):
    """Garcia's heel-strike map (eq. (5)) with the legs relabelled."""
    th, thd = y[0], y[2]
    c = math.cos(2.0 * th)
    out = np.empty(4)
    out[0] = -th
    out[1] = -2.0 * th
    out[2] = c * thd
    out[3] = c * (1.0 - c) * thd
    return out


@_jit
def stride(y0, p, rtol, atol, t_max, max_steps, deadline, rec_t, rec_y):
    y = y0.copy()
    t = 0.0
    rec_n = 0
    scuffs = 0
    used = 0
    dirs = np.array([0, -1])
    while True:
        st, t, y, which, rec_n, n = integrate(
            SWING,
            N_GUARDS,
            dirs,
            y,
            t,
            t_max,
            p,
            rtol,
            atol,
            -1.0,
            rec_t,
            rec_y,
            rec_n,
            max_steps - used,
            deadline,
        )
        used += n
        if st != EVENT:
            return end_status(st, S.TIMEOUT), y, t, 0.0, scuffs, rec_n, -1.0, used, st
        th, ph, thd, phd = y[0], y[1], y[2], y[3]
        if which == GUARD_HIP:
            code = S.FELL_FORWARD if th < 0.0 else S.FELL_BACKWARD
            return code, y, t, 0.0, scuffs, rec_n, -1.0, used, st
        s = -math.sin(th) + math.sin(th - ph)
        hd = -math.sin(th) * thd + math.sin(th - ph) * (thd - phd)
        c = classify_foot_crossing(hd, s, 1.0, thd)
        if c == CROSS_HEEL_STRIKE:
            break
        if c == CROSS_FELL_BACKWARD:
            return S.FELL_BACKWARD, y, t, 0.0, scuffs, rec_n, -1.0, used, st
        scuffs += c == CROSS_SCUFF
    return S.WALKING, heel_strike(y), t, s, scuffs, rec_n, -1.0, used, EVENT


class SimplestWalker(PassiveModel):
    """Garcia's simplest walker. Time in sqrt(l/g), lengths in l, energy in M g l."""

    kind = "simplest"
    state_names = ("th", "phi", "thd", "phid")
    section_names = ("th", "thd")
    time_unit = "sqrt(l/g)"
    length_unit = "l"
    stride_time_limit = 20.0

    def __init__(self, params: SimplestParams | None = None, *, name: str | None = None) -> None:
        super().__init__(params or SimplestParams.garcia1998(), name=name)
        self._p = self.params.vector()

    _stride_fn = staticmethod(stride)

    def rate_scale(self) -> float:
        return 1.0  # rates in units of sqrt(g/l)

    def to_state(self, section):
        th, thd = np.asarray(section, dtype=float)
        return np.array([th, 2.0 * th, thd, (1.0 - math.cos(2.0 * th)) * thd])

    def to_section(self, state):
        x = np.asarray(state, dtype=float)
        return np.array([x[0], x[2]])

    def energy(self, states):
        """Energy of the hip mass in units of M g l (the feet's mass is infinitesimal)."""
        X = np.atleast_2d(np.asarray(states, dtype=float))
        return 0.5 * X[:, 2] ** 2, np.cos(X[:, 0] - self.slope)

    def points(self, state):
        th, ph = float(state[0]), float(state[1])
        g = self.slope

        # slope frame (along, normal) -> world: rotate by -gamma
        def w(s, n):
            return np.array([s * math.cos(g) + n * math.sin(g), -s * math.sin(g) + n * math.cos(g)])

        hip_s, hip_n = -math.sin(th), math.cos(th)
        sw_s, sw_n = hip_s + math.sin(th - ph), hip_n - math.cos(th - ph)
        return {"stance_foot": w(0.0, 0.0), "hip": w(hip_s, hip_n), "swing_foot": w(sw_s, sw_n)}

    def default_guess(self):
        return np.array([0.2, -0.2])
