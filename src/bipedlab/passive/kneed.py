"""The kneed passive walker (McGeer 1990; Hsu Chen 2007; seed 002).

Two legs of a thigh and a shank each, a hip mass, point or arc (round) feet. During a stride the
stance leg is straight (knee locked); the swing knee is free (*unlocked phase*) until the shank
swings into line with the thigh (*knee strike*, a plastic impact that locks the knee), then the
straight swing leg swings on (*locked phase*) until its foot strikes the ground (*heel strike*:
plastic, no slip; legs swap).

State (6): ``(th1, th2, th3, w1, w2, w3)`` — stance leg, swing thigh and swing shank angles from
the upward vertical (counter-clockwise positive; the walker walks in +x down the slope) and their
rates. In the locked phase ``th3 = th2``. Equations of motion and impacts are generated from the
Lagrangian (``_derive.py``) and checked against energy and angular momentum in the tests.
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
from bipedlab.passive._generated import kneed as gen
from bipedlab.passive._generated.kneed import (
    P_A1,
    P_A2,
    P_B1,
    P_B2,
    P_COS_GAMMA,
    P_GAMMA,
    P_R,
    P_SIN_GAMMA,
)
from bipedlab.passive._integrate import (
    EVENT,
    end_status,
    impact_kkt,
    integrate,
    register_system,
    solve2,
    solve3,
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
class KneedParams:
    """Kneed-walker parameters (notation of Hsu Chen 2007 and seed 002).

    Attributes:
        m_h: Hip mass [kg], in (0, 1e6].
        m_t: Thigh mass [kg], in (0, 1e6].
        m_s: Shank mass [kg], in (0, 1e6]; the three masses within a factor 1e6 of each other
            (a larger spread makes the mass matrix singular in double precision).
        a1: Foot (leg end) to shank CoM [m], in [0, 1e3].
        b1: Shank CoM to knee [m], in [0, 1e3]; shank length ``a1 + b1`` > 0.
        a2: Knee to thigh CoM [m], in [0, 1e3].
        b2: Thigh CoM to hip [m], in [0, 1e3]; thigh length ``a2 + b2`` > 0.
        I_t: Thigh inertia about its CoM [kg m^2], >= 0 (0: point mass).
        I_s: Shank inertia about its CoM [kg m^2], >= 0 (0: point mass); the shank's inertia
            about the knee ``m_s b1^2 + I_s`` must be > 0 (a free knee with a massless shank has
            no dynamics).
        R: Foot arc radius [m], in [0, 1e3] (0: point feet); the arc's centre lies on the leg
            axis at distance ``R`` above the leg's end.
        slope: Slope angle [rad], in [0, pi/2).
        g: Gravity [m/s^2], in (0, 1e3].
    """

    m_h: float = 0.5
    m_t: float = 0.5
    m_s: float = 0.05
    a1: float = 0.375
    b1: float = 0.125
    a2: float = 0.175
    b2: float = 0.325
    I_t: float = 0.0
    I_s: float = 0.0
    R: float = 0.0
    slope: float = 0.0504
    g: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        for name in ("m_h", "m_t", "m_s"):
            check_range(name, getattr(self, name), 0.0, MAX_MASS, lo_open=True, unit="kg")
        mass_ratio_field("m_h / m_t (mass ratio)", self.m_h, self.m_t)
        mass_ratio_field("m_h / m_s (mass ratio)", self.m_h, self.m_s)
        mass_ratio_field("m_t / m_s (mass ratio)", self.m_t, self.m_s)
        for name in ("a1", "b1", "a2", "b2", "R"):
            check_range(name, getattr(self, name), 0.0, MAX_LENGTH, unit="m")
        check_range("a1 + b1 (shank length)", self.a1 + self.b1, 0.0, lo_open=True, unit="m")
        check_range("a2 + b2 (thigh length)", self.a2 + self.b2, 0.0, lo_open=True, unit="m")
        check_range("I_t", self.I_t, 0.0, unit="kg m^2")
        check_range("I_s", self.I_s, 0.0, unit="kg m^2")
        check_range(
            "m_s b1^2 + I_s (shank inertia about the knee)",
            self.m_s * self.b1**2 + self.I_s,
            0.0,
            lo_open=True,
            unit="kg m^2",
        )
        slope_field(self.slope)
        check_range("g", self.g, 0.0, MAX_GRAVITY, lo_open=True, unit="m/s^2")

    @property
    def shank(self) -> float:
        return self.a1 + self.b1

    @property
    def thigh(self) -> float:
        return self.a2 + self.b2

    @property
    def leg_length(self) -> float:
        return self.shank + self.thigh

    def vector(self) -> np.ndarray:
        """The parameter vector ``p`` of the compiled code, in ``gen.PARAM_NAMES`` order."""
        v = {n: getattr(self, n) for n in gen.PARAM_NAMES[2:12]}
        v.update(
            g=self.g,
            gamma=self.slope,
            cos_gamma=math.cos(self.slope),
            sin_gamma=math.sin(self.slope),
        )
        return np.array([v[n] for n in gen.PARAM_NAMES])

    @classmethod
    def chen2007(cls) -> KneedParams:
        """The point-foot kneed walker of Hsu Chen, "Passive dynamic walking with knees: a point
        foot model", MIT M.Eng. thesis, 2007 (the parameter set later reused by many kneed-walker
        studies): m_h = 0.5, m_t = 0.5, m_s = 0.05 kg; a1 = 0.375, b1 = 0.125, a2 = 0.175,
        b2 = 0.325 m (shank = thigh = 0.5 m); point masses; slope 0.0504 rad."""
        return cls(
            m_h=0.5,
            m_t=0.5,
            m_s=0.05,
            a1=0.375,
            b1=0.125,
            a2=0.175,
            b2=0.325,
            I_t=0.0,
            I_s=0.0,
            R=0.0,
            slope=0.0504,
            g=STANDARD_GRAVITY,
        )

    @classmethod
    def seed002(
        cls, *, foot_radius: float = 0.0, rigid_links: bool = True, slope: float = 0.03
    ) -> KneedParams:
        """Seed 002, Table 1: leg mass 2.23 kg, thigh 0.22 m, shank 0.25 m, hip mass 4.2 kg.

        The table leaves open (our assumptions, see ``docs/passive_seed002.md``):
        * the split of the leg mass: the seed says links are uniformly distributed, so with one
          density the thigh gets 2.23 * 0.22 / 0.47 = 1.0438 kg and the shank 1.1862 kg;
        * centres of mass at mid-link (uniform links): a1 = b1 = 0.125 m, a2 = b2 = 0.11 m;
        * inertias of uniform rods, m l^2 / 12 (``rigid_links=False``: point masses);
        * "foot radius 0.5 m" is longer than the leg (0.47 m); the default here is the point-foot
          model that the seed's equations (2)-(3) describe, ``foot_radius`` selects an arc foot;
        * the "hip joint linkage length 0.2 m" is the hip axle width of the 3-D model and does
          not enter the planar dynamics;
        * the slope is not given: the default 0.03 rad lies inside the range where this walker
          walks (``bipedlab reproduce passive`` maps that range).
        """
        m_leg, l_t, l_s = 2.23, 0.22, 0.25
        m_t = m_leg * l_t / (l_t + l_s)
        m_s = m_leg * l_s / (l_t + l_s)
        return cls(
            m_h=4.2,
            m_t=m_t,
            m_s=m_s,
            a1=l_s / 2,
            b1=l_s / 2,
            a2=l_t / 2,
            b2=l_t / 2,
            I_t=m_t * l_t**2 / 12 if rigid_links else 0.0,
            I_s=m_s * l_s**2 / 12 if rigid_links else 0.0,
            R=foot_radius,
            slope=slope,
            g=STANDARD_GRAVITY,
        )


# --- geometry -------------------------------------------------------------------------------


@_jit
def kneed_leg(p):
    """(shank, thigh, leg) lengths."""
    ls = p[P_A1] + p[P_B1]
    lt = p[P_A2] + p[P_B2]
    return ls, lt, ls + lt


@_jit
def kneed_hip(th1, p):
    """Hip position (x, y) with the stance arc rolling; contact point at -R th1 along the slope."""
    R, cg, sg = p[P_R], p[P_COS_GAMMA], p[P_SIN_GAMMA]
    ls, lt, L = kneed_leg(p)
    cx = -R * th1 * cg + R * sg
    cy = R * th1 * sg + R * cg
    return cx - (L - R) * math.sin(th1), cy + (L - R) * math.cos(th1)


@_jit
def kneed_swing_foot(th1, th2, th3, p):
    """(along-slope distance from the stance contact, height above the slope) of the lowest point
    of the swing foot's arc."""
    R, cg, sg = p[P_R], p[P_COS_GAMMA], p[P_SIN_GAMMA]
    ls, lt, L = kneed_leg(p)
    hx, hy = kneed_hip(th1, p)
    kx = hx + lt * math.sin(th2)
    ky = hy - lt * math.cos(th2)
    cx = kx + (ls - R) * math.sin(th3)
    cy = ky - (ls - R) * math.cos(th3)
    s = cx * cg - cy * sg + R * th1  # stance contact is at s = -R th1
    h = cx * sg + cy * cg - R
    return s, h


@_jit
def kneed_hip_height(th1, p):
    hx, hy = kneed_hip(th1, p)
    return hx * p[P_SIN_GAMMA] + hy * p[P_COS_GAMMA]


# --- the model's hybrid system: two phases, their guards, two resets ---------------------------

#: unlocked-phase guards: 0 knee angle (upwards: knee strike), 1 swing-foot height, 2 hip height
U_KNEE, U_FOOT, U_HIP = 0, 1, 2
N_GUARDS_UNLOCKED = 3
#: locked-phase guards: 0 swing-foot height, 1 hip height above 0.2 leg lengths
L_FOOT, L_HIP = 0, 1
N_GUARDS_LOCKED = 2


@_jit
def _unlocked_mh(y, p):
    """Mass matrix and bias of the unlocked phase (point-foot variant when R = 0)."""
    if p[P_R] == 0.0:
        return gen.unlocked_mh_point(y[:3], y[3:], p)
    return gen.unlocked_mh(y[:3], y[3:], p)


@_jit
def _locked_mh(y, p):
    """Mass matrix and bias of the locked phase (point-foot variant when R = 0)."""
    if p[P_R] == 0.0:
        return gen.locked_mh_point(y[:2], y[3:5], p)
    return gen.locked_mh(y[:2], y[3:5], p)


@system_function
def rhs_unlocked(y, p, out):
    """Swing knee free: ``M(q) qdd = -h`` in (th1, th2, th3)."""
    M00, M01, M02, M11, M12, M22, h0, h1, h2 = _unlocked_mh(y, p)
    a0, a1, a2 = solve3(M00, M01, M02, M11, M12, M22, -h0, -h1, -h2)
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = a0
    out[4] = a1
    out[5] = a2


@system_function
def rhs_locked(y, p, out):
    """Swing knee locked: ``M(q) qdd = -h`` in (th1, th2); th3 follows th2."""
    M00, M01, M11, h0, h1 = _locked_mh(y, p)
    a0, a1 = solve2(M00, M01, M11, -h0, -h1)
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[4]
    out[3] = a0
    out[4] = a1
    out[5] = a1


@system_function
def guard_unlocked(y, p, out):
    out[U_KNEE] = y[2] - y[1]  # knee angle: < 0 flexed, crossing 0 upwards = knee strike
    s, h = kneed_swing_foot(y[0], y[1], y[2], p)
    out[U_FOOT] = h
    out[U_HIP] = kneed_hip_height(y[0], p) - 0.2 * kneed_leg(p)[2]


@system_function
def guard_locked(y, p, out):
    s, h = kneed_swing_foot(y[0], y[1], y[1], p)
    out[L_FOOT] = h
    out[L_HIP] = kneed_hip_height(y[0], p) - 0.2 * kneed_leg(p)[2]


class KneedUnlocked(NamedTuple):
    """The kneed walker's phase with the swing knee free (a type key, see ``register_system``)."""

    phase: int = 0


class KneedLocked(NamedTuple):
    """The kneed walker's phase with the swing knee locked (a type key)."""

    phase: int = 1


register_system(KneedUnlocked, rhs_unlocked, guard_unlocked)
register_system(KneedLocked, rhs_locked, guard_locked)
UNLOCKED = KneedUnlocked()
LOCKED = KneedLocked()


@_jit
def _hdot(unlocked, y, p):
    """Rate of the swing foot height along the flow (central difference, step 1e-7 s)."""
    n = y.shape[0]
    f = np.empty(n)
    if unlocked:
        rhs_unlocked(y, p, f)
    else:
        rhs_locked(y, p, f)
    e = 1e-7
    yp = y + e * f
    ym = y - e * f
    th3p = yp[2] if unlocked else yp[1]
    th3m = ym[2] if unlocked else ym[1]
    _, hp = kneed_swing_foot(yp[0], yp[1], th3p, p)
    _, hm = kneed_swing_foot(ym[0], ym[1], th3m, p)
    return (hp - hm) / (2 * e)


@_jit
def knee_strike(y, p):
    """Plastic knee impact: returns the locked state (6-vector with th3 = th2, w3 = w2)."""
    M = np.empty((3, 3))
    gen.unlocked_mass(y[:3], p, M)
    E = np.zeros((1, 3))
    E[0, 1] = -1.0
    E[0, 2] = 1.0
    qdp, _ = impact_kkt(M, E, y[3:].copy())
    out = y.copy()
    out[2] = y[1]
    out[3] = qdp[0]
    out[4] = qdp[1]
    out[5] = qdp[1]
    return out


@_jit
def heel_strike(y, p):
    """Heel strike (swing knee locked) + relabelling; returns (new state, trailing contact normal
    velocity after impact)."""
    q = y[:2].copy()
    De = np.empty((4, 4))
    E = np.empty((2, 4))
    Jh = np.empty((2, 2))
    gen.heel_matrices(q, p, De, E, Jh)
    qdm = np.empty(4)
    qdm[0] = Jh[0, 0] * y[3] + Jh[0, 1] * y[4]
    qdm[1] = Jh[1, 0] * y[3] + Jh[1, 1] * y[4]
    qdm[2] = y[3]
    qdm[3] = y[4]
    qdp, _ = impact_kkt(De, E, qdm)
    R, cg, sg = p[P_R], p[P_COS_GAMMA], p[P_SIN_GAMMA]
    ls, lt, L = kneed_leg(p)
    th1, w1 = y[0], qdp[2]
    vx = qdp[0] + (L - R) * w1 * math.cos(th1) + w1 * R * cg
    vy = qdp[1] + (L - R) * w1 * math.sin(th1) - w1 * R * sg
    vn = vx * sg + vy * cg
    out = np.empty(6)
    out[0] = y[1]
    out[1] = y[0]
    out[2] = y[0]
    out[3] = qdp[3]
    out[4] = qdp[2]
    out[5] = qdp[2]
    return out, vn


@_jit
def _fell(y, p):
    return S.FELL_FORWARD if y[0] + p[P_GAMMA] < 0.0 else S.FELL_BACKWARD


@_jit
def stride(y0, p, rtol, atol, t_max, max_steps, deadline, rec_t, rec_y):
    y = y0.copy()
    t = 0.0
    rec_n = 0
    scuffs = 0
    used = 0
    R = p[P_R]
    L = kneed_leg(p)[2]
    th1_start = y0[0]
    dirs_u = np.array([1, 0, -1])
    dirs_l = np.array([0, -1])
    # unlocked knee
    while True:
        st, t, y, which, rec_n, n = integrate(
            UNLOCKED,
            N_GUARDS_UNLOCKED,
            dirs_u,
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
            return end_status(st, S.KNEE_NEVER_LOCKED), y, t, 0.0, scuffs, rec_n, -1.0, used, st
        if which == U_HIP:
            return _fell(y, p), y, t, 0.0, scuffs, rec_n, -1.0, used, st
        if which == U_KNEE:
            break
        s, _ = kneed_swing_foot(y[0], y[1], y[2], p)
        hd = _hdot(True, y, p)
        c = classify_foot_crossing(hd, s, L, y[3])
        if c == CROSS_HEEL_STRIKE:
            return S.SWING_FOOT_HIT_EARLY, y, t, 0.0, scuffs, rec_n, -1.0, used, st
        if c == CROSS_FELL_BACKWARD:
            return S.FELL_BACKWARD, y, t, 0.0, scuffs, rec_n, -1.0, used, st
        scuffs += c == CROSS_SCUFF
    t_knee = t
    y = knee_strike(y, p)
    if rec_n < rec_t.shape[0]:
        rec_t[rec_n] = t
        rec_y[rec_n, :] = y
        rec_n += 1
    # locked knee
    while True:
        st, t, y, which, rec_n, n = integrate(
            LOCKED,
            N_GUARDS_LOCKED,
            dirs_l,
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
            return end_status(st, S.TIMEOUT), y, t, 0.0, scuffs, rec_n, t_knee, used, st
        if which == L_HIP:
            return _fell(y, p), y, t, 0.0, scuffs, rec_n, t_knee, used, st
        s, _ = kneed_swing_foot(y[0], y[1], y[1], p)
        hd = _hdot(False, y, p)
        c = classify_foot_crossing(hd, s, L, y[3])
        if c == CROSS_HEEL_STRIKE:
            break
        if c == CROSS_FELL_BACKWARD:
            return S.FELL_BACKWARD, y, t, 0.0, scuffs, rec_n, t_knee, used, st
        scuffs += c == CROSS_SCUFF
    step = s - R * (y[0] - th1_start)
    ynew, vn = heel_strike(y, p)
    if vn < -1e-9:
        return S.TRAILING_LEG_STUCK, y, t, step, scuffs, rec_n, t_knee, used, EVENT
    return S.WALKING, ynew, t, step, scuffs, rec_n, t_knee, used, EVENT


class KneedWalker(PassiveModel):
    """The kneed passive walker. Time in s, lengths in m, energy in J."""

    kind = "kneed"
    state_names = ("th1", "th2", "th3", "w1", "w2", "w3")
    section_names = ("th1", "w1", "w2")
    stride_time_limit = 10.0

    def __init__(self, params: KneedParams | None = None, *, name: str | None = None) -> None:
        super().__init__(params or KneedParams.chen2007(), name=name)
        self._p = self.params.vector()

    _stride_fn = staticmethod(stride)

    def rate_scale(self) -> float:
        return math.sqrt(self.params.g / self.params.leg_length)

    def to_state(self, section):
        th1, w1, w2 = np.asarray(section, dtype=float)
        th2 = -2.0 * self.slope - th1
        return np.array([th1, th2, th2, w1, w2, w2])

    def to_section(self, state):
        x = np.asarray(state, dtype=float)
        return np.array([x[0], x[3], x[4]])

    def energy(self, states):
        X = np.atleast_2d(np.asarray(states, dtype=float))
        T = np.array([gen.unlocked_kinetic(x[:3].copy(), x[3:].copy(), self._p) for x in X])
        V = np.array([gen.unlocked_potential(x[:3].copy(), self._p) for x in X])
        return T, V

    def points(self, state):
        th1, th2, th3 = (float(v) for v in state[:3])
        P = self.params
        u = lambda t: np.array([-math.sin(t), math.cos(t)])  # noqa: E731
        hip = np.array(kneed_hip(th1, self._p))
        knee_st = hip - P.thigh * u(th1)
        foot_st = hip - P.leg_length * u(th1)
        knee_sw = hip - P.thigh * u(th2)
        foot_sw = knee_sw - P.shank * u(th3)
        return {
            "stance_foot": foot_st,
            "stance_knee": knee_st,
            "hip": hip,
            "swing_knee": knee_sw,
            "swing_foot": foot_sw,
        }

    def default_guess(self):
        return np.array([0.19, -1.1, -0.1])

    def guess_candidates(self):
        import itertools

        return [
            np.array(c)
            for c in itertools.product(
                (0.2, 0.15, 0.25, 0.3), (-1.1, -1.4, -0.8), (-0.1, -1.0, 0.3)
            )
        ]
