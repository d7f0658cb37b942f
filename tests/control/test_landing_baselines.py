"""Damping control of seed 000 eq. (12), its switching function, the no-control baseline and
the contact-phase detector (seed 000 Fig. 4 / Fig. 7)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bipedlab import ParameterError
from bipedlab.control import (
    ContactPhase,
    ContactPhaseDetector,
    ContactPhaseParams,
    DampingLandingController,
    DampingLandingParams,
    NoLandingControl,
    SmoothSwitch,
    damping_step,
)


def test_switch_limits_midpoint_monotone_and_smooth():
    s = SmoothSwitch(400.0, 410.0)
    assert s(399.0) == 0.0 and s(400.0) == 0.0 and s(410.0) == 1.0 and s(1000.0) == 1.0
    assert s(405.0) == pytest.approx(0.5, abs=1e-15)  # 3/4 - 2/8
    assert s(402.5) == pytest.approx(3 * 0.25**2 - 2 * 0.25**3, abs=1e-15)
    f = np.linspace(390.0, 420.0, 3001)
    y = s(f)
    assert np.all(np.diff(y) >= 0.0)
    # C1: the slope is continuous, 0 at both thresholds; the max slope is 1.5/(on-off) at the
    # middle. Central differences with h = 1e-4 N: at the kinks the error is 1.5 h / 10^2 =
    # 1.5e-6 (one side is flat), so 1e-5 is a safe bound; at the middle the error is O(h^2).
    h = 1e-4
    for f0, slope in [(400.0, 0.0), (410.0, 0.0), (405.0, 0.15)]:
        assert (s(f0 + h) - s(f0 - h)) / (2 * h) == pytest.approx(slope, abs=1e-5)
    with pytest.raises(ParameterError, match="on_N"):
        SmoothSwitch(10.0, 10.0)


def test_damping_step_limits_hand_computed():
    # sigma = 1: pure lift at v; sigma = 0: exponential return at omega.
    assert damping_step(0.001, 1.0, 0.15, 32.0, 0.005) == pytest.approx(
        0.001 + 0.15 * 0.005, abs=1e-15
    )
    assert damping_step(0.001, 0.0, 0.15, 32.0, 0.005) == pytest.approx(
        0.001 * math.exp(-0.16), abs=1e-15
    )
    # sigma = 0.5: c = 16/s, b = 0.075 m/s, x = 0.08:
    # dz = 1e-3 e^-0.08 + 0.075 (1 - e^-0.08)/16
    expected = 1e-3 * math.exp(-0.08) + 0.075 * (1 - math.exp(-0.08)) / 16.0
    assert damping_step(0.001, 0.5, 0.15, 32.0, 0.005) == pytest.approx(expected, abs=1e-15)


def test_damping_step_matches_ode_of_eq_12():
    # For sigma held over a sample, the step is the exact solution of eq. (12): compare with an
    # RK45 solution at rtol 1e-10 (agreement to 1e-12 m).
    for sigma in (0.0, 0.3, 0.9, 1.0):

        def rhs(t, y, sigma=sigma):
            return [sigma * 0.15 - (1 - sigma) * 32.0 * y[0]]

        sol = solve_ivp(rhs, (0, 0.005), [0.002], rtol=1e-10, atol=1e-14)
        assert damping_step(0.002, sigma, 0.15, 32.0, 0.005) == pytest.approx(
            sol.y[0, -1], abs=1e-12
        )


def test_damping_controller_lifts_under_large_force_and_returns():
    p = DampingLandingParams.from_paper()
    assert p.v_mps == 0.15 and p.omega_per_s == 32.0  # v = 15 cm/s, omega = 32 1/s
    c = DampingLandingController(p)
    c.reset()
    # force well above sigma_on for 4 samples: lifts at exactly v (sign: up, z up)
    for k in range(4):
        z = c.step(60.0, 0.01)
        assert z - 0.01 == pytest.approx(0.15 * 0.005 * (k + 1), abs=1e-15)
    # force gone: decays with exp(-omega t)
    dz0 = c.dz
    for _ in range(10):
        c.step(0.0, 0.0)
    assert c.dz == pytest.approx(dz0 * math.exp(-32.0 * 0.05), rel=1e-12)
    # outside the contact phase sigma is forced to 0
    c.reset()
    c.step(60.0, 0.0, in_contact=False)
    assert c.dz == 0.0 and c.sigma == 0.0


def test_damping_max_offset_and_no_control_baseline():
    p = DampingLandingParams(
        dt=0.005, v_mps=0.15, omega_per_s=32.0, sigma_off_N=1.0, sigma_on_N=2.0, max_offset_m=0.001
    )
    c = DampingLandingController(p)
    for _ in range(10):
        c.step(50.0, 0.0)
    assert c.dz == 0.001
    n = NoLandingControl()
    n.reset()
    assert n.step(123.0, -0.004) == -0.004


def test_contact_detector_phases_follow_filtered_force():
    p = ContactPhaseParams(
        dt=0.005,
        filter_time_constant_s=0.01,
        touchdown_N=2.0,
        liftoff_N=1.0,
        support_N=20.0,
        settle_rate_N_per_s=200.0,
    )
    d = ContactPhaseDetector(p)
    d.reset()
    a = math.exp(-0.5)
    phases, forces = [], []
    for _ in range(20):
        phases.append(d.step([7.5, 7.5, 7.5, 7.5]))  # 4 FSRs, 30 N in total
        forces.append(d.force)
    n = np.arange(1, 21)
    np.testing.assert_allclose(forces, 30.0 * (1 - a**n), atol=1e-12)  # exact ZOH low-pass
    assert phases[0] is ContactPhase.CONTACT  # 30 (1 - e^-0.5) = 11.8 N >= 2 N
    # support when f >= 20 N and |df/dt| = 30 a^(n-1) (1-a) / dt <= 200 N/s
    rate = 30.0 * a ** (n - 1) * (1 - a) / 0.005
    first = int(np.argmax((30.0 * (1 - a**n) >= 20.0) & (rate <= 200.0)))
    assert phases.index(ContactPhase.SUPPORT) == first
    # hysteresis: 1.5 N (between liftoff 1 N and touchdown 2 N) keeps contact, 0 N releases
    d.reset(1.5)
    assert d.phase is ContactPhase.SWING
    d.reset(25.0)
    assert d.phase is ContactPhase.SUPPORT
    d2 = ContactPhaseDetector(p)
    d2.reset(25.0)
    ph = [d2.step(1.5) for _ in range(40)]
    assert ContactPhase.SWING not in ph  # filtered force tends to 1.5 N > liftoff 1 N
    ph = [d2.step(0.0) for _ in range(40)]
    assert ph[-1] is ContactPhase.SWING


def test_contact_params_checks():
    with pytest.raises(ParameterError, match="touchdown_N"):
        ContactPhaseParams(
            dt=0.005,
            filter_time_constant_s=0.01,
            touchdown_N=1.0,
            liftoff_N=1.0,
            support_N=20.0,
            settle_rate_N_per_s=200.0,
        )
    p = ContactPhaseParams.for_weight(5.3, 0.005)
    assert p.touchdown_N == pytest.approx(0.05 * 5.3 * 9.81)
