"""Physics of the passive walkers: energy in swing, angular momentum across impacts, equations of
motion and Jacobians against an independent implementation and finite differences."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab.passive import get_model
from bipedlab.passive import kneed as kneed_mod
from bipedlab.passive._generated import compass as gc
from bipedlab.passive._generated import kneed as gk
from bipedlab.passive.compass import rhs as compass_rhs
from bipedlab.passive.kneed import kneed_hip
from bipedlab.passive.kneed import rhs_unlocked as kneed_rhs_unlocked

from . import _reference as ref

RNG = np.random.default_rng(20261214)

MODELS = [
    ("compass", {}),
    ("kneed", {}),
    ("kneed:seed002", {}),  # rigid links (inertia)
    ("kneed", {"R": 0.1, "slope": 0.05}),  # arc feet rolling
    ("simplest", {}),
    ("rimless", {}),
]


def _ref_kneed(P):
    return ref.Kneed(P.m_h, P.m_t, P.m_s, P.a1, P.b1, P.a2, P.b2, P.I_t, P.I_s, P.R, P.slope, P.g)


@pytest.mark.parametrize("name,over", MODELS)
def test_energy_is_conserved_in_every_continuous_phase(name, over):
    m = get_model(name, **over)
    g = m.find_gait()
    r = m.stride(g.state, record=True)
    assert r.status.ok
    T, V = m.energy(r.states)
    E = T + V
    # split at the knee strike (the recorded rows repeat its time: pre- and post-impact)
    cut = len(E)
    if r.t_knee is not None:
        cut = int(np.where(np.isclose(r.times, r.t_knee, rtol=0, atol=1e-14))[0][0]) + 1
    for seg in (E[:cut], E[cut:]):
        if len(seg) > 2:
            # rtol 1e-10 per step over ~100 steps: drift stays ~1e-11; the issue bounds it at 1e-9
            assert np.ptp(seg) / np.max(np.abs(E)) <= 1e-9


def test_kneed_energy_matches_independent_energy():
    for over in ({}, {"R": 0.1}):
        m = get_model("kneed:seed002", **over)
        P = m.params
        r = _ref_kneed(P)
        for _ in range(20):
            x = RNG.normal(size=6) * 0.3
            T, V = m.energy(x)
            Tr, Vr = ref.energy(r.bodies(False), x[:3], x[3:], P.g)
            assert T[0] == pytest.approx(Tr, rel=1e-12, abs=1e-12)
            assert V[0] == pytest.approx(Vr, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("over", [{}, {"R": 0.1}])
def test_kneed_accelerations_match_independent_equations(over):
    m = get_model("kneed:seed002", **over)
    P = m.params
    r = _ref_kneed(P)
    out = np.empty(6)
    for _ in range(20):
        x = RNG.normal(size=6) * 0.4
        kneed_rhs_unlocked(x, m._p, out)
        a = ref.accel(r.bodies(False), x[:3], x[3:], P.g)
        np.testing.assert_allclose(out[3:], a, rtol=1e-10, atol=1e-10)


def test_compass_accelerations_match_independent_equations():
    m = get_model("compass")
    P = m.params
    r = ref.Compass(P.m_h, P.m, P.a, P.b, P.slope, P.g)
    out = np.empty(4)
    for _ in range(20):
        x = RNG.normal(size=4) * 0.4
        compass_rhs(x, m._p, out)
        np.testing.assert_allclose(
            out[2:], ref.accel(r.bodies(), x[:2], x[2:], P.g), rtol=1e-10, atol=1e-10
        )


def _momentum_about(bodies, q, qd, point):
    return ref.angular_momentum(bodies, q, qd, point)


def test_compass_heel_strike_conserves_angular_momenta():
    m = get_model("compass")
    P = m.params
    r = ref.Compass(P.m_h, P.m, P.a, P.b, P.slope, P.g)
    L = P.a + P.b
    for _ in range(10):
        th1 = 0.2 + 0.1 * RNG.random()
        x = np.array(
            [-th1 - 2 * P.slope, th1, *(RNG.normal(size=2) - [1.0, 0.0])]
        )  # feet on the slope
        y, _vn = __import__("bipedlab.passive.compass", fromlist=["x"]).heel_strike(x, m._p)
        bodies = r.bodies()
        hip = L * ref.u(x[0])
        foot = hip - L * ref.u(x[1])
        # whole system about the impact point
        H0 = _momentum_about(bodies, x[:2], x[2:], foot)
        H1 = _momentum_about(bodies, y[:2], y[2:], np.zeros(2))
        # trailing (old stance) leg about the hip
        h0 = _momentum_about([bodies[1]], x[:2], x[2:], hip)
        h1 = _momentum_about([bodies[2]], y[:2], y[2:], L * ref.u(y[0]))
        # the impact solve is one 6x6 LU: round-off ~1e-14 times momenta of order 10
        assert abs(H1 - H0) <= 1e-10 * max(1.0, abs(H0))
        assert abs(h1 - h0) <= 1e-10 * max(1.0, abs(h0))


@pytest.mark.parametrize("over", [{}, {"R": 0.1}])
def test_kneed_impacts_conserve_angular_momenta(over):
    m = get_model("kneed:seed002", **over)
    P = m.params
    r = _ref_kneed(P)
    t, nrm = r.tn()
    for _ in range(10):
        th1 = 0.1 + 0.2 * RNG.random()
        # knee strike: configuration with the knee just straight
        q = np.array([th1, -0.3, -0.3])
        qd = RNG.normal(size=3) + np.array([-1.0, 0.0, 0.5])
        x = np.concatenate([q, qd])
        y = kneed_mod.knee_strike(x, m._p)
        bodies = r.bodies(False)
        contact = -P.R * th1 * t
        hip = r.hip(th1)
        H0 = _momentum_about(bodies, q, qd, contact)
        H1 = _momentum_about(bodies, y[:3], y[3:], contact)
        sw0 = _momentum_about(bodies[3:], q, qd, hip)
        sw1 = _momentum_about(bodies[3:], y[:3], y[3:], hip)
        assert abs(H1 - H0) <= 1e-10 * max(1.0, abs(H0))
        assert abs(sw1 - sw0) <= 1e-10 * max(1.0, abs(sw0))
        assert y[5] == pytest.approx(y[4], abs=1e-14)  # knee locked
        # heel strike: both feet on the ground (th2 = -2 gamma - th1), knee locked
        th2 = -2 * P.slope - th1
        q = np.array([-th2 - 2 * P.slope + 0.0, th2, th2])
        q = np.array([th1 - 0.3, -2 * P.slope - (th1 - 0.3), -2 * P.slope - (th1 - 0.3)])
        qd = np.array([-1.2, 0.3, 0.3]) + 0.2 * RNG.normal(size=3) * np.array([1, 1, 0])
        qd[2] = qd[1]
        x = np.concatenate([q, qd])
        y, vn = kneed_mod.heel_strike(x, m._p)
        s, h = r.swing_foot(q[0], q[1], q[1])
        assert abs(h) < 1e-12  # the configuration is an impact configuration
        new_contact = -P.R * q[0] * t + s * t
        hip = r.hip(q[0])
        H0 = _momentum_about(bodies, q, qd, new_contact)
        trail0 = _momentum_about(bodies[:3], q, qd, hip)
        # after: positions in the new stance frame; same physical points
        offset = new_contact - (-P.R * y[0] * t)
        H1 = _momentum_about(bodies, y[:3], y[3:], new_contact - offset)
        hip1 = r.hip(y[0])
        trail1 = _momentum_about(bodies[3:], y[:3], y[3:], hip1)
        np.testing.assert_allclose(hip1 + offset, hip, atol=1e-12)  # same hip
        assert abs(H1 - H0) <= 1e-10 * max(1.0, abs(H0))
        assert abs(trail1 - trail0) <= 1e-10 * max(1.0, abs(trail0))


def test_generated_jacobians_match_finite_differences():
    """The hip Jacobian and the contact Jacobian of the generated impact matrices against central
    differences of the positions (h = 1e-6: truncation ~1e-12, round-off ~1e-10)."""
    m = get_model("kneed:seed002", R=0.1)
    p = m._p
    h = 1e-6
    for _ in range(10):
        q = RNG.normal(size=2) * 0.4
        De, E, Jh = np.empty((4, 4)), np.empty((2, 4)), np.empty((2, 2))
        gk.heel_matrices(q, p, De, E, Jh)
        for j in range(2):
            e = np.zeros(2)
            e[j] = h
            fd = (np.array(kneed_hip((q + e)[0], p)) - np.array(kneed_hip((q - e)[0], p))) / (2 * h)
            np.testing.assert_allclose(Jh[:, j], fd, atol=1e-8)
        # E: velocity of the swing arc's contact material point for unit generalized velocities
        P = m.params
        r = _ref_kneed(P)
        t, nrm = r.tn()

        def contact_point_material(qe, qe0, P=P, nrm=nrm):
            # material point fixed to the swing leg that sits at the contact for qe0
            H = qe[:2]
            centre = H - (P.leg_length - P.R) * ref.u(qe[3])
            rel0 = -P.R * nrm
            ang = qe[3] - qe0[3]
            c, s = math.cos(ang), math.sin(ang)
            return centre + np.array([c * rel0[0] - s * rel0[1], s * rel0[0] + c * rel0[1]])

        qe0 = np.array([0.1, 0.9, q[0], q[1]])
        for j in range(4):
            e = np.zeros(4)
            e[j] = h
            fd = (contact_point_material(qe0 + e, qe0) - contact_point_material(qe0 - e, qe0)) / (
                2 * h
            )
            np.testing.assert_allclose(E[:, j], fd, atol=1e-8)
    # compass mass matrix against the reference
    mc = get_model("compass")
    M = np.empty((2, 2))
    P = mc.params
    rc = ref.Compass(P.m_h, P.m, P.a, P.b, P.slope, P.g)
    for _ in range(5):
        q = RNG.normal(size=2)
        gc.swing_mass(q, mc._p, M)
        np.testing.assert_allclose(M, ref.mass_matrix(rc.bodies(), q), rtol=1e-12)


def test_stride_jacobian_is_consistent_across_step_sizes():
    """The Poincare-map Jacobian (central differences) does not depend on the step: eps = 1e-5 and
    1e-6 agree to 1e-6 (truncation ~eps^2 x curvature, noise ~1e-12/eps)."""
    m = get_model("kneed")
    g = m.find_gait()
    J5 = m.stride_jacobian(g.section, eps=1e-5)
    J6 = m.stride_jacobian(g.section, eps=1e-6)
    np.testing.assert_allclose(J5, J6, atol=1e-6)


def test_event_state_lies_on_the_guard():
    """Heel strike is located to the guard surface, not the first step past it."""
    m = get_model("compass")
    g = m.find_gait()
    for rtol in (1e-6, 1e-10):
        y1 = m.stride(g.state, rtol=rtol, atol=1e-12).state
        # after relabelling, the new swing foot (old stance) is on the slope: th1 + th2 = -2 gamma
        assert abs(y1[0] + y1[1] + 2 * m.slope) < 1e-13


def test_rimless_event_time_matches_high_accuracy_reference():
    from scipy.integrate import solve_ivp

    m = get_model("rimless")
    P = m.params
    x0 = m.to_state(m.default_guess())
    r = m.stride(x0)

    def f(t, y):
        return [y[1], P.g / P.l * math.sin(y[0])]

    def ev(t, y):
        return y[0] + P.slope + P.alpha

    ev.terminal, ev.direction = True, -1
    sol = solve_ivp(f, (0, 10), x0, events=ev, rtol=1e-13, atol=1e-14, method="DOP853")
    # both integrators are accurate to ~1e-11 in time at these tolerances
    assert r.period == pytest.approx(sol.t_events[0][0], abs=1e-9)
