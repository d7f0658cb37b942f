"""The floating-base planar chain of a rigid passive walker: bodies, lifted states, mass matrix
and energies."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bipedlab._errors import ParameterError, StateError
from bipedlab.passive._model import PassiveModel
from bipedlab.passive.compliant import _core as core
from bipedlab.passive.compliant._contact import FrictionParams, ImpactParams, KneeStopParams


@dataclass(frozen=True)
class FloatingBase:
    """Planar floating-base chain: bodies' CoM = ``H + sum_k C[b, k] u(th_k)``.

    Attributes:
        angle_names: Names of the link angles (coordinates 2...).
        body_names: Names of the bodies.
        mass: Body masses [kg].
        inertia: Centroidal inertias [kg m^2].
        angle_of: Index of each body's angle (-1: a point mass without orientation).
        C: CoM coefficients [m], shape (bodies, angles).
        FC: Foot arc-centre coefficients [m], shape (2, angles).
        foot_angle: Index of each foot's shank angle.
        knees: (thigh angle, shank angle) index pairs, shape (0 or 2, 2).
        R: Foot arc radius [m].
        L: Leg length [m].
    """

    angle_names: tuple[str, ...]
    body_names: tuple[str, ...]
    mass: np.ndarray
    inertia: np.ndarray
    angle_of: np.ndarray
    C: np.ndarray
    FC: np.ndarray
    foot_angle: np.ndarray
    knees: np.ndarray
    R: float
    L: float

    @property
    def nq(self) -> int:
        return 2 + len(self.angle_names)

    @property
    def total_mass(self) -> float:
        return float(np.sum(self.mass))

    def chain(self) -> core.Chain:
        """The record the compiled code takes."""
        return core.Chain(
            self.nq,
            self.mass,
            self.inertia,
            self.angle_of,
            self.C,
            self.FC,
            self.foot_angle,
            self.knees,
        )


def floating_base(model: PassiveModel) -> FloatingBase:
    """The floating-base chain of a compass-gait or kneed walker (leg 0 = rigid model's stance
    leg, leg 1 = swing leg).

    Raises:
        ParameterError: For another model kind, or a link with neither mass nor inertia (its
            angle would have no inertia).
    """
    P = model.params
    if model.kind == "compass":
        if P.m * P.b**2 + P.I <= 0.0:
            raise ParameterError(
                "b, I", "a leg with inertia about the hip (m b^2 + I > 0)", (P.b, P.I)
            )
        L = P.a + P.b
        C = np.array([[0.0, 0.0], [-P.b, 0.0], [0.0, -P.b]])
        FC = np.array([[-L, 0.0], [0.0, -L]])
        return FloatingBase(
            ("th_leg0", "th_leg1"),
            ("hip", "leg0", "leg1"),
            np.array([P.m_h, P.m, P.m]),
            np.array([0.0, P.I, P.I]),
            np.array([-1, 0, 1]),
            C,
            FC,
            np.array([0, 1]),
            np.zeros((0, 2), dtype=np.int64),
            0.0,
            L,
        )
    if model.kind == "kneed":
        lt, ls = P.thigh, P.shank
        if P.m_s * P.b1**2 + P.I_s <= 0.0 or P.m_t * P.b2**2 + P.I_t + P.m_s * lt**2 <= 0.0:
            raise ParameterError(
                "m_s, b1, I_s",
                "shank and thigh with inertia about their joints",
                (P.m_s, P.b1, P.I_s),
            )
        C = np.zeros((5, 4))
        C[1, 0] = -P.b2
        C[2, 0], C[2, 1] = -lt, -P.b1
        C[3, 2] = -P.b2
        C[4, 2], C[4, 3] = -lt, -P.b1
        FC = np.zeros((2, 4))
        FC[0, 0], FC[0, 1] = -lt, -(ls - P.R)
        FC[1, 2], FC[1, 3] = -lt, -(ls - P.R)
        return FloatingBase(
            ("th_thigh0", "th_shank0", "th_thigh1", "th_shank1"),
            ("hip", "thigh0", "shank0", "thigh1", "shank1"),
            np.array([P.m_h, P.m_t, P.m_s, P.m_t, P.m_s]),
            np.array([0.0, P.I_t, P.I_s, P.I_t, P.I_s]),
            np.array([-1, 0, 1, 2, 3]),
            C,
            FC,
            np.array([1, 3]),
            np.array([[0, 1], [2, 3]], dtype=np.int64),
            float(P.R),
            P.leg_length,
        )
    raise ParameterError(
        "model", "a compass-gait or kneed walker (kind 'compass' or 'kneed')", model.kind
    )


def lift_state(model: PassiveModel, state: Any) -> tuple[np.ndarray, np.ndarray]:
    """Floating-base ``(q, qd)`` of a rigid post-heel-strike state (stance contact at the
    along-slope position ``-R th1``, i.e. at the origin for point feet).

    The hip position and velocity follow from the stance leg (rolling arc for ``R > 0``); the
    stance knee is straight; the swing angles and rates are copied.
    """
    x = model.check_state(state)
    gam = model.slope
    if model.kind == "compass":
        th1, th2, w1, w2 = x
        L = model.params.leg_length
        H = L * np.array([-math.sin(th1), math.cos(th1)])
        vH = L * np.array([-math.cos(th1), -math.sin(th1)]) * w1
        return np.array([H[0], H[1], th1, th2]), np.array([vH[0], vH[1], w1, w2])
    if model.kind == "kneed":
        th1, th2, th3, w1, w2, w3 = x
        P = model.params
        R, L = P.R, P.leg_length
        cx = -R * th1 * math.cos(gam) + R * math.sin(gam)
        cy = R * th1 * math.sin(gam) + R * math.cos(gam)
        H = np.array([cx - (L - R) * math.sin(th1), cy + (L - R) * math.cos(th1)])
        vH = (
            np.array(
                [
                    -R * math.cos(gam) - (L - R) * math.cos(th1),
                    R * math.sin(gam) - (L - R) * math.sin(th1),
                ]
            )
            * w1
        )
        return (
            np.array([H[0], H[1], th1, th1, th2, th3]),
            np.array([vH[0], vH[1], w1, w1, w2, w3]),
        )
    raise ParameterError("model", "a compass-gait or kneed walker", model.kind)


def _prm(
    model: PassiveModel,
    fb: FloatingBase,
    impact: ImpactParams,
    friction: FrictionParams,
    knee: KneeStopParams,
    *,
    ground_on: bool = True,
    knee_on: bool = True,
) -> np.ndarray:
    v = np.zeros(len(core.PRM_NAMES))
    v[core.P_G] = model.params.g
    v[core.P_GAMMA] = model.slope
    v[core.P_K], v[core.P_E], v[core.P_CMAX], v[core.P_DMAX] = (
        impact.k,
        impact.e,
        impact.c_max,
        impact.d_max,
    )
    v[core.P_MU], v[core.P_KT], v[core.P_CT] = friction.mu, friction.k_t, friction.c_t
    v[core.P_KK], v[core.P_EK], v[core.P_CK], v[core.P_DK] = knee.k, knee.e, knee.c_max, knee.d_max
    v[core.P_PHIARM] = knee.phi_arm if knee.latch else 1e300  # never arms: one-sided stop only
    v[core.P_R] = fb.R
    v[core.P_L] = fb.L
    v[core.P_GROUND] = 1.0 if ground_on else 0.0
    v[core.P_KNEE] = 1.0 if knee_on else 0.0
    return v


def energy_of(
    model: PassiveModel,
    y: np.ndarray,
    *,
    impact: ImpactParams | None = None,
    friction: FrictionParams | None = None,
    knee: KneeStopParams | None = None,
    armed: tuple[bool, bool] = (True, True),
    latched: tuple[bool, bool] = (True, True),
    ground_on: bool = True,
    knee_on: bool = True,
) -> tuple[float, float, float]:
    """(kinetic, gravitational potential, elastic) energy [J] of a floating-base state ``y``."""
    fb = floating_base(model)
    y = np.asarray(y, dtype=float)
    if y.shape != (2 * fb.nq + 3,):
        raise StateError("y", f"{2 * fb.nq + 3} numbers (q, qd, z0, z1, W)", y.shape)
    prm = _prm(
        model,
        fb,
        impact or ImpactParams.adams_seed002(),
        friction or FrictionParams(),
        knee or KneeStopParams(),
        ground_on=ground_on,
        knee_on=knee_on,
    )
    lat = np.array(latched) if len(fb.knees) else np.zeros(1, dtype=np.bool_)
    return core.energies(y, fb.chain(), prm, np.array(armed), lat)


def numeric_mass_matrix(model: PassiveModel, q: np.ndarray) -> np.ndarray:
    """Floating-base mass matrix at coordinates ``q`` (hip x, y, link angles)."""
    fb = floating_base(model)
    q = np.asarray(q, dtype=float)
    if q.shape != (fb.nq,):
        raise StateError("q", f"{fb.nq} coordinates", q.shape)
    M = np.empty((fb.nq, fb.nq))
    core.mass_matrix(q, fb.mass, fb.inertia, fb.angle_of, fb.C, M)
    return M
