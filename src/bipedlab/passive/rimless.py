"""The rimless wheel (McGeer 1990; Coleman, Chatterjee & Ruina 1997).

A point mass ``m`` at the hub of ``n`` massless spokes of length ``l`` (half inter-spoke angle
``alpha = pi / n``) rolling down a slope. State ``(th, w)``: stance-spoke angle from the upward
vertical (counter-clockwise positive, rolling in +x) and its rate. Between impacts the wheel is an
inverted pendulum, ``th'' = (g / l) sin th``; the next spoke lands at ``th = -gamma - alpha``, and
the plastic impact conserves angular momentum about the new contact: ``w+ = cos(2 alpha) w-``.

Steady rolling has the closed form ``w* = -cot(2 alpha) sqrt(4 (g/l) sin(alpha) sin(gamma))``
just after impact, with multiplier ``cos^2(2 alpha)`` — the tests check the numerics against it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np

from bipedlab._params import check_int, check_range
from bipedlab.passive import _status as S
from bipedlab.passive._integrate import (
    EVENT,
    end_status,
    integrate,
    register_system,
    system_function,
)
from bipedlab.passive._model import (
    MAX_GRAVITY,
    MAX_LENGTH,
    MAX_MASS,
    STANDARD_GRAVITY,
    PassiveModel,
    slope_field,
)

_jit = nb.njit(cache=True)

#: index of each parameter in the parameter vector ``p`` (:meth:`RimlessParams.vector`)
P_G, P_GAMMA, P_L, P_ALPHA, P_M = 0, 1, 2, 3, 4
PARAM_NAMES = ("g", "gamma", "l", "alpha", "m")


@dataclass(frozen=True)
class RimlessParams:
    """Rimless-wheel parameters.

    Attributes:
        l: Spoke length [m], in (0, 1e3].
        n_spokes: Number of spokes, in [3, 1000].
        slope: Slope angle [rad], in [0, pi/2).
        g: Gravity [m/s^2], in (0, 1e3].
        m: Hub mass [kg], in (0, 1e6] (scales the energy only).
    """

    l: float = 1.0
    n_spokes: int = 8
    slope: float = 0.1
    g: float = STANDARD_GRAVITY
    m: float = 1.0

    def __post_init__(self) -> None:
        check_range("l", self.l, 0.0, MAX_LENGTH, lo_open=True, unit="m")
        check_int("n_spokes", self.n_spokes, 3, 1000)
        slope_field(self.slope)
        check_range("g", self.g, 0.0, MAX_GRAVITY, lo_open=True, unit="m/s^2")
        check_range("m", self.m, 0.0, MAX_MASS, lo_open=True, unit="kg")

    @property
    def alpha(self) -> float:
        return math.pi / self.n_spokes

    @classmethod
    def mcgeer1990(cls) -> RimlessParams:
        """An eight-spoke wheel of unit spoke length on a 0.1 rad slope (McGeer, "Passive dynamic
        walking", IJRR 9(2), 1990, section 2, analyses this model; the numbers are ours)."""
        return cls(l=1.0, n_spokes=8, slope=0.1, g=STANDARD_GRAVITY, m=1.0)

    def vector(self) -> np.ndarray:
        """The parameter vector ``p`` of the compiled code, in :data:`PARAM_NAMES` order."""
        v = {"g": self.g, "gamma": self.slope, "l": self.l, "alpha": self.alpha, "m": self.m}
        return np.array([v[n] for n in PARAM_NAMES])


# --- the model's hybrid system: vector field, guards, reset -----------------------------------

#: guards: 0 the next spoke reaches the ground, 1 rolled back past the landing angle
GUARD_NEXT_SPOKE, GUARD_ROLLED_BACK = 0, 1
N_GUARDS = 2


@system_function
def rhs(y, p, out):
    """Inverted pendulum on the stance spoke."""
    out[0] = y[1]
    out[1] = p[P_G] / p[P_L] * math.sin(y[0])


@system_function
def guard(y, p, out):
    out[GUARD_NEXT_SPOKE] = y[0] + p[P_GAMMA] + p[P_ALPHA]  # next spoke lands at -gamma - alpha
    out[GUARD_ROLLED_BACK] = y[0] - (p[P_ALPHA] - p[P_GAMMA])


class RimlessRoll(NamedTuple):
    """The rimless wheel's rolling on one spoke (a type key, see ``register_system``)."""

    phase: int = 0


register_system(RimlessRoll, rhs, guard)
ROLL = RimlessRoll()


@_jit
def spoke_impact(y, p):
    """Plastic impact of the next spoke (angular momentum about it conserved), relabelled."""
    out = np.empty(2)
    out[0] = y[0] + 2.0 * p[P_ALPHA]
    out[1] = math.cos(2.0 * p[P_ALPHA]) * y[1]
    return out


@_jit
def stride(y0, p, rtol, atol, t_max, max_steps, deadline, rec_t, rec_y):
    dirs = np.array([-1, 1])
    st, t, y, which, rec_n, n = integrate(
        ROLL,
        N_GUARDS,
        dirs,
        y0.copy(),
        0.0,
        t_max,
        p,
        rtol,
        atol,
        -1.0,
        rec_t,
        rec_y,
        0,
        max_steps,
        deadline,
    )
    if st != EVENT:
        return end_status(st, S.TIMEOUT), y, t, 0.0, 0, rec_n, -1.0, n, st
    if which == GUARD_ROLLED_BACK:
        return S.FELL_BACKWARD, y, t, 0.0, 0, rec_n, -1.0, n, st
    step = 2.0 * p[P_L] * math.sin(p[P_ALPHA])
    return S.WALKING, spoke_impact(y, p), t, step, 0, rec_n, -1.0, n, st


class RimlessWheel(PassiveModel):
    """The rimless wheel. Time in s, lengths in m, energy in J."""

    kind = "rimless"
    state_names = ("th", "w")
    section_names = ("w",)

    def __init__(self, params: RimlessParams | None = None, *, name: str | None = None) -> None:
        super().__init__(params or RimlessParams.mcgeer1990(), name=name)
        self._p = self.params.vector()

    _stride_fn = staticmethod(stride)

    def rate_scale(self) -> float:
        return math.sqrt(self.params.g / self.params.l)

    def to_state(self, section):
        (w,) = np.asarray(section, dtype=float).reshape(1)
        return np.array([self.params.alpha - self.slope, w])

    def to_section(self, state):
        return np.array([float(np.asarray(state)[1])])

    def energy(self, states):
        X = np.atleast_2d(np.asarray(states, dtype=float))
        P = self.params
        return 0.5 * P.m * P.l**2 * X[:, 1] ** 2, P.m * P.g * P.l * np.cos(X[:, 0])

    def points(self, state):
        th = float(state[0])
        P = self.params
        hub = P.l * np.array([-math.sin(th), math.cos(th)])
        pts = {"stance_foot": np.zeros(2), "hip": hub}
        for k in range(1, P.n_spokes):
            a = th - 2 * k * P.alpha
            pts[f"spoke{k}"] = hub - P.l * np.array([-math.sin(a), math.cos(a)])
        return pts

    def default_guess(self):
        P = self.params
        a = P.alpha
        w = (
            -math.sqrt(4 * P.g / P.l * math.sin(a) * max(math.sin(P.slope), 1e-6)) / math.tan(2 * a)
            if abs(math.tan(2 * a)) > 1e-9
            else -1.0
        )
        return np.array([w])
