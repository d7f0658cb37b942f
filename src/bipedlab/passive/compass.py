"""The compass-gait walker (Goswami, Thuilot & Espiau 1998): two rigid legs with point feet.

Parameters: hip mass ``m_h``, leg mass ``m`` at distance ``a`` from the foot and ``b`` from the
hip (leg length ``l = a + b``), optional leg inertia ``I`` about its CoM. State just after heel
strike: ``(th1, th2, w1, w2)`` — stance and swing leg angles from the upward vertical
(counter-clockwise positive, the walker walks in +x down the slope) and their rates.
Equations of motion are generated from the Lagrangian (``_derive.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np

from bipedlab._params import check_range
from bipedlab.passive import _status as S
from bipedlab.passive._events import (
    CROSS_FELL_BACKWARD,
    CROSS_HEEL_STRIKE,
    CROSS_SCUFF,
    classify_foot_crossing,
)
from bipedlab.passive._generated import compass as gen
from bipedlab.passive._generated.compass import P_A, P_B, P_GAMMA
from bipedlab.passive._integrate import (
    EVENT,
    end_status,
    impact_kkt,
    integrate,
    register_system,
    solve2,
    system_function,
)
from bipedlab.passive._model import (
    MAX_GRAVITY,
    MAX_LENGTH,
    MAX_MASS,
    STANDARD_GRAVITY,
    PassiveModel,
    mass_ratio_field,
    slope_field,
)

_jit = nb.njit(cache=True)


@dataclass(frozen=True)
class CompassParams:
    """Compass-gait parameters.

    Attributes:
        m_h: Hip mass [kg], in (0, 1e6].
        m: Mass of each leg [kg], in (0, 1e6]; ``m_h`` and ``m`` within a factor 1e6 of each
            other (beyond ~1e16 the mass matrix is singular in double precision).
        a: Distance from foot to leg CoM [m], in (0, 1e3].
        b: Distance from leg CoM to hip [m], in [0, 1e3].
        slope: Slope angle [rad], in [0, pi/2).
        g: Gravity [m/s^2], in (0, 1e3].
        I: Leg moment of inertia about its CoM [kg m^2], >= 0 (0: point mass legs); the swing
            leg's inertia about the hip ``m b^2 + I`` must be > 0.
    """

    m_h: float = 10.0
    m: float = 5.0
    a: float = 0.5
    b: float = 0.5
    slope: float = 0.0524
    g: float = STANDARD_GRAVITY
    I: float = 0.0

    def __post_init__(self) -> None:
        check_range("m_h", self.m_h, 0.0, MAX_MASS, lo_open=True, unit="kg")
        check_range("m", self.m, 0.0, MAX_MASS, lo_open=True, unit="kg")
        mass_ratio_field("m_h / m (mass ratio)", self.m_h, self.m)
        check_range("a", self.a, 0.0, MAX_LENGTH, lo_open=True, unit="m")
        check_range("b", self.b, 0.0, MAX_LENGTH, unit="m")
        slope_field(self.slope)
        check_range("g", self.g, 0.0, MAX_GRAVITY, lo_open=True, unit="m/s^2")
        check_range("I", self.I, 0.0, unit="kg m^2")
        check_range(
            "m b^2 + I (swing leg inertia about the hip)",
            self.m * self.b**2 + self.I,
            0.0,
            lo_open=True,
            unit="kg m^2",
        )

    @property
    def leg_length(self) -> float:
        return self.a + self.b

    @classmethod
    def goswami1998(cls) -> CompassParams:
        """Goswami, Thuilot & Espiau, "A study of the passive gait of a compass-like biped robot:
        symmetry and chaos", IJRR 17(12), 1998: m = 5 kg, m_h = 10 kg, a = b = 0.5 m, on a 3 deg
        slope (0.0524 rad), point-mass legs."""
        return cls(
            m_h=10.0, m=5.0, a=0.5, b=0.5, slope=math.radians(3.0), g=STANDARD_GRAVITY, I=0.0
        )

    def vector(self) -> np.ndarray:
        """The parameter vector ``p`` of the compiled code, in ``gen.PARAM_NAMES`` order."""
        v = {"gamma": self.slope, **{n: getattr(self, n) for n in ("g", "m_h", "m", "a", "b", "I")}}
        return np.array([v[n] for n in gen.PARAM_NAMES])


# --- the model's hybrid system: vector field, guards, reset -----------------------------------

#: guards: 0 swing-foot height (either direction), 1 hip above 0.2 leg lengths (downwards)
GUARD_FOOT, GUARD_HIP = 0, 1
N_GUARDS = 2


@system_function
def rhs(y, p, out):
    """Swing phase: ``M(q) qdd = -h(q, qd)`` (generated from the Lagrangian)."""
    M00, M01, M11, h0, h1 = gen.swing_mh(y[:2], y[2:], p)
    a0, a1 = solve2(M00, M01, M11, -h0, -h1)
    out[0] = y[2]
    out[1] = y[3]
    out[2] = a0
    out[3] = a1


@system_function
def guard(y, p, out):
    L = p[P_A] + p[P_B]
    gam = p[P_GAMMA]
    out[GUARD_FOOT] = L * (math.cos(y[0] + gam) - math.cos(y[1] + gam))  # swing foot height
    out[GUARD_HIP] = L * math.cos(y[0] + gam) - 0.2 * L


class CompassSwing(NamedTuple):
    """The compass gait's swing phase (a type key, see ``register_system``)."""

    phase: int = 0


register_system(CompassSwing, rhs, guard)
SWING = CompassSwing()


@_jit
def heel_strike(y, p):
    """Impact + relabelling; returns (new state, trailing-foot normal velocity after impact)."""
    q = y[:2]
    De = np.empty((4, 4))
    E = np.empty((2, 4))
    Jh = np.empty((2, 2))
    gen.heel_matrices(q, p, De, E, Jh)
    qdm = np.empty(4)
    qdm[0] = Jh[0, 0] * y[2] + Jh[0, 1] * y[3]
    qdm[1] = Jh[1, 0] * y[2] + Jh[1, 1] * y[3]
    qdm[2] = y[2]
    qdm[3] = y[3]
    qdp, _ = impact_kkt(De, E, qdm)
    L = p[P_A] + p[P_B]
    gam = p[P_GAMMA]
    # old stance foot: hip - L u(th1); its velocity v_h + L w1 (cos th1, sin th1)
    vx = qdp[0] + L * qdp[2] * math.cos(y[0])
    vy = qdp[1] + L * qdp[2] * math.sin(y[0])
    vn = vx * math.sin(gam) + vy * math.cos(gam)
    out = np.empty(4)
    out[0] = y[1]
    out[1] = y[0]
    out[2] = qdp[3]
    out[3] = qdp[2]
    return out, vn


@_jit
def stride(y0, p, rtol, atol, t_max, max_steps, deadline, rec_t, rec_y):
    L = p[P_A] + p[P_B]
    gam = p[P_GAMMA]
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
        if which == GUARD_HIP:
            code = S.FELL_FORWARD if y[0] + gam < 0.0 else S.FELL_BACKWARD
            return code, y, t, 0.0, scuffs, rec_n, -1.0, used, st
        s = L * (math.sin(y[1] + gam) - math.sin(y[0] + gam))
        hdot = L * (-math.sin(y[0] + gam) * y[2] + math.sin(y[1] + gam) * y[3])
        c = classify_foot_crossing(hdot, s, L, y[2])
        if c == CROSS_HEEL_STRIKE:
            break
        if c == CROSS_FELL_BACKWARD:
            return S.FELL_BACKWARD, y, t, 0.0, scuffs, rec_n, -1.0, used, st
        scuffs += c == CROSS_SCUFF
    ynew, vn = heel_strike(y, p)
    if vn < 0.0:
        return S.TRAILING_LEG_STUCK, y, t, s, scuffs, rec_n, -1.0, used, EVENT
    return S.WALKING, ynew, t, s, scuffs, rec_n, -1.0, used, EVENT


class CompassGait(PassiveModel):
    """The compass-gait walker. Time in s, lengths in m, energy in J."""

    kind = "compass"
    state_names = ("th1", "th2", "w1", "w2")
    section_names = ("th1", "w1", "w2")
    stride_time_limit = 10.0

    def __init__(self, params: CompassParams | None = None, *, name: str | None = None) -> None:
        super().__init__(params or CompassParams.goswami1998(), name=name)
        self._p = self.params.vector()

    _stride_fn = staticmethod(stride)

    def rate_scale(self) -> float:
        return math.sqrt(self.params.g / self.params.leg_length)

    def to_state(self, section):
        th1, w1, w2 = np.asarray(section, dtype=float)
        return np.array([th1, -2.0 * self.slope - th1, w1, w2])

    def to_section(self, state):
        x = np.asarray(state, dtype=float)
        return np.array([x[0], x[2], x[3]])

    def energy(self, states):
        X = np.atleast_2d(states)
        T = np.array([gen.swing_kinetic(x[:2].copy(), x[2:].copy(), self._p) for x in X])
        V = np.array([gen.swing_potential(x[:2].copy(), self._p) for x in X])
        return T, V

    def points(self, state):
        th1, th2 = float(state[0]), float(state[1])
        P = self.params
        L = P.leg_length
        u = lambda t: np.array([-math.sin(t), math.cos(t)])  # noqa: E731
        hip = L * u(th1)
        return {
            "stance_foot": np.zeros(2),
            "hip": hip,
            "swing_foot": hip - L * u(th2),
            "stance_com": hip - P.b * u(th1),
            "swing_com": hip - P.b * u(th2),
        }

    def default_guess(self):
        return np.array([0.22, -1.1, -0.4])

    def guess_candidates(self):
        import itertools

        return [
            np.array(c)
            for c in itertools.product((0.2, 0.12, 0.28), (-1.1, -0.7, -1.5), (-0.4, 0.0))
        ]
