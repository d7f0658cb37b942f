"""PO/PC of seed 000 (Kim et al.): steps 1-8, eqs. (6), (7), (11), guards and energy."""

import math

import numpy as np
import pytest

from bipedlab import ParameterError
from bipedlab.control import (
    LandingMode,
    PassivityObserverController,
    PoPcParams,
    recovery_gains,
    stable_boundary,
)


def _params(**kw):
    base = dict(dt=0.005, dz_pc_max_m=0.01, min_force_N=1.0)
    base.update(kw)
    return PoPcParams(**base)


def test_steps_1_to_8_on_hand_computed_numbers():
    pc = PassivityObserverController(_params())
    pc.reset(z0=0.002)  # z1(-1) = z1(0) = 2 mm
    # k=0: no force -> swing, follows the plan.
    assert pc.step(0.0, 0.001) == pytest.approx(0.001, abs=1e-15)
    assert pc.last.mode is LandingMode.SWING
    # k=1: f=10 N, z2(2)=0.  dz1 = 0.001-0.002 = -1e-3; W = 10*(-1e-3) = -0.01 J (eq. 6);
    # dz2 = 0 - 0.001 = -1e-3; Wo = -0.01 + 10*(-1e-3) = -0.02 J (eq. 7); dz_pc = 0.02/10 = 2 mm;
    # z1(2) = z2(2) + dz_pc = 2 mm (step 8).
    z = pc.step(10.0, 0.0)
    assert pc.last.energy == pytest.approx(-0.01, abs=1e-15)
    assert pc.last.energy_predicted == pytest.approx(-0.02, abs=1e-15)
    assert pc.last.dz_pc == pytest.approx(0.002, abs=1e-15)
    assert z == pytest.approx(0.002, abs=1e-15)
    assert pc.last.mode is LandingMode.CONTACT
    # k=2: f=30 N, z2=-1 mm. dz1 = +1e-3; W = -0.01 + 0.03 = 0.02 J; dz2 = -0.003;
    # Wo = 0.02 - 0.09 = -0.07 J; dz_pc = 0.07/30; z1 = -0.001 + 0.07/30.
    z = pc.step(30.0, -0.001)
    assert pc.last.energy == pytest.approx(0.02, abs=1e-15)
    assert pc.last.energy_predicted == pytest.approx(-0.07, abs=1e-15)
    assert z == pytest.approx(-0.001 + 0.07 / 30.0, abs=1e-15)


def test_pc_makes_predicted_energy_exactly_zero():
    # Step 6 chooses dz_pc so that W(k) + f(k) (z1(k+1) - z1(k)) = 0: with the force unchanged the
    # next observed energy is exactly 0.
    pc = PassivityObserverController(_params())
    pc.reset(z0=0.0)
    pc.step(0.0, 0.0)
    pc.step(20.0, -0.0005)
    pc.step(20.0, -0.0010)
    assert pc.last.energy == pytest.approx(0.0, abs=1e-15)


def test_step7_saturates_at_the_stable_boundary():
    pc = PassivityObserverController(_params(dz_pc_max_m=0.0015))
    pc.reset(z0=0.002)
    pc.step(0.0, 0.001)
    z = pc.step(10.0, 0.0)  # raw 2 mm > 1.5 mm
    assert pc.last.dz_pc_raw == pytest.approx(0.002, abs=1e-15)
    assert pc.last.dz_pc == pytest.approx(0.0015, abs=1e-15)
    assert z == pytest.approx(0.0015, abs=1e-15)


def test_rate_limit_bounds_change_of_pc_output_per_sample():
    pc = PassivityObserverController(_params(dz_pc_rate_max_m=0.0005))
    pc.reset(z0=0.002)
    pc.step(0.0, 0.001)
    pc.step(10.0, 0.0)  # raw 2 mm, previous offset 0 -> limited to 0.5 mm
    assert pc.last.dz_pc == pytest.approx(0.0005, abs=1e-15)


def test_guard_force_below_minimum_gives_no_division_and_no_correction():
    pc = PassivityObserverController(_params(min_force_N=1.0))
    pc.reset(z0=0.002)
    pc.step(0.0, 0.001)
    # Forced contact with a force 1e-9 N below the minimum: W < 0 but the PC must not divide.
    z = pc.step(1e-9, 0.0, in_contact=True)
    assert pc.last.energy_predicted < 0.0
    assert pc.last.dz_pc_raw == 0.0 and math.isfinite(z)
    assert z == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ParameterError, match="force_N"):
        pc.step(float("nan"), 0.0)


def _po_energy(force, z):
    """Seed 000 eq. (6) on a force and position sequence (W starts at 0)."""
    return np.cumsum(np.asarray(force) * np.diff(np.asarray(z), prepend=z[0]))


def test_energy_on_prescribed_kick_negative_without_pc_and_restored_with_pc():
    # Force/position sequences of a foot that kicks the ground: the plan keeps descending 0.5 mm
    # per sample for 20 samples while the landing force rises from 5 N to 60 N.
    n = 40
    z_plan = np.concatenate([[0.0], -0.0005 * np.arange(1, n + 1)])
    z_plan[21:] = z_plan[20]
    force = np.concatenate([[0.0], np.minimum(5.0 + 5.0 * np.arange(n), 60.0)])
    w_none = _po_energy(force[:-1], z_plan[:-1])
    assert w_none.min() < -0.3  # sum of f * (-0.5 mm) over the kick: about -0.4 J
    pc = PassivityObserverController(_params(dz_pc_max_m=0.02))
    pc.reset(z0=0.0)
    energies, modes = [], []
    for k in range(n):
        pc.step(force[k], z_plan[k + 1])
        energies.append(pc.last.energy)
        modes.append(pc.last.mode)
    # With the PC active every sample, eq. (6) and step 6 give W(k+1) = -W(k) (f(k+1) - f(k)) /
    # f(k): for f(k) = 5 k N, W(k) = W(1) (-1)^(k-1) / (k-1)!, with W(1) = 5 N * (-0.5 mm).
    w1 = -0.0025
    for k in range(1, 13):
        assert energies[k] == pytest.approx(w1 * (-1) ** (k - 1) / math.factorial(k - 1), abs=1e-15)
    # From 5 samples after touchdown on, |W| <= |W(1)| / 5! < 1 % of the kick (the seed's
    # "passive by five steps"), and exactly 0 (rounding 1e-12 J) once the force stops changing.
    assert all(abs(energies[k]) <= abs(w1) / 120.0 + 1e-15 for k in range(6, 13))
    assert all(abs(energies[k]) <= 1e-12 for k in range(13, n) if modes[k] is LandingMode.CONTACT)
    assert min(energies) * 10.0 > w_none.min()  # most negative W >= 10x smaller in magnitude


def _servo_landing(controller, *, n=60, dt=0.005, k_ground=2.0e4, c_ground=50.0, t_servo=0.01):
    """Closed loop: plan descends at 5 cm/s to 5 mm below a spring-damper ground (z = 0) and
    holds; the foot follows its command through the PD servo's lag (first order, t_servo)."""
    from bipedlab.control import FirstOrderLowPass

    z_plan = np.maximum(0.004 - 0.05 * dt * np.arange(n + 1), -0.005)
    servo = FirstOrderLowPass(t_servo, dt)
    servo.reset(z_plan[0])
    z, z_prev = z_plan[0], z_plan[0]
    forces, cmds = [], []
    for k in range(n):
        f = max(0.0, -k_ground * z - c_ground * (z - z_prev) / dt) if z < 0.0 else 0.0
        cmd = controller(f, z_plan[k + 1])
        forces.append(f)
        cmds.append(cmd)
        z_prev, z = z, servo.step(cmd)
    return np.array(forces), np.array(cmds)


def test_energy_on_closed_loop_landing_with_servo_lag():
    f0, c0 = _servo_landing(lambda f, z2: z2)
    w0 = _po_energy(f0[1:], c0[:-1])  # what the PO would see without PC (commanded positions)
    pc = PassivityObserverController(_params(dz_pc_max_m=0.02, max_contact_s=1.0))
    pc.reset()
    energies = []

    def ctrl(f, z2):
        z1 = pc.step(f, z2)
        energies.append((pc.energy, pc.mode))
        return z1

    f1, _ = _servo_landing(ctrl)
    td = int(np.argmax(f1 > 0.0))
    assert w0.min() < -0.1  # the uncontrolled foot pushes 5 mm into a 2e4 N/m ground
    w_min = min(w for w, _ in energies)
    assert w_min < 0.0  # the touchdown kick itself is seen (seed 000: "could not be passive")
    after = [w for k, (w, m) in enumerate(energies) if k >= td + 5 and m is LandingMode.CONTACT]
    assert after, "the contact phase must last beyond 5 samples"
    # passive within 5 samples (25 ms): W >= 0 up to rounding (1e-12 J; seen: -2e-14 J).
    assert min(after) >= -1e-12
    assert abs(w_min) * 10.0 < abs(w0.min())
    # landing impact window (10 samples = 50 ms after touchdown; later the return of eq. (11)
    # brings the foot back to the plan, i.e. into this too-high ground, by design):
    assert f1[td : td + 10].max() < 0.2 * f0[td : td + 10].max()


def test_stable_landing_resets_po_and_offset_returns_by_eq_11():
    k_gain, d_gain = recovery_gains(0.05, 0.005)
    p = _params(dz_pc_max_m=0.02, recovery_K=k_gain, recovery_D=d_gain, settle_force_step_N=0.5)
    pc = PassivityObserverController(p)
    pc.reset(z0=0.0)
    pc.step(0.0, 0.0)
    # Ground 2 mm above the plan's end: a constant force while the plan keeps descending.
    plan = [-0.001, -0.002, -0.002, -0.002]
    modes, offsets = [], []
    for k in range(60):
        pc.step(50.0, plan[min(k, 3)])
        modes.append(pc.last.mode)
        offsets.append(pc.last.dz_pc)
    first_support = modes.index(LandingMode.SUPPORT)
    # force constant and W >= 0 from the second contact sample: stable after 5 settled samples.
    assert first_support <= 6
    assert pc.energy == 0.0  # PO reset (seed 000 IV-C) and held at 0 in support
    # eq. (11) on the offset e from the plan, starting at rest at e0 = 2 mm (double pole rho):
    # e(n) = e0 (1 + n (1 - rho)) rho^n  -- the closed-form solution of the recursion
    # e(k+1) = e(k) + (1-D)(e(k)-e(k-1)) - K e(k) with e(-1) = e(0) = e0.
    rho = math.exp(-0.005 / 0.05)
    e0 = offsets[first_support]
    assert e0 == pytest.approx(0.002, abs=1e-15)
    nn = np.arange(len(offsets) - first_support)
    expected = e0 * (1.0 + nn * (1.0 - rho)) * rho**nn
    np.testing.assert_allclose(offsets[first_support:], expected, atol=1e-15)


def test_recovery_gains_give_double_discrete_pole_and_stability_region_checked():
    k, d = recovery_gains(0.05, 0.005)
    roots = np.roots([1.0, k + d - 2.0, 1.0 - d])
    # a double root splits by ~sqrt(eps) numerically: 1e-7 tolerance.
    np.testing.assert_allclose(roots, [math.exp(-0.1)] * 2, atol=1e-7)
    with pytest.raises(ParameterError, match="recovery_K"):
        _params(recovery_K=4.0, recovery_D=0.5)  # K must be < 4 - 2D = 3
    with pytest.raises(ParameterError, match="recovery_D"):
        _params(recovery_D=2.0)


#: seed 000's robot as the boundary sees it (hand-computed expectations below use these numbers)
_HANSARAM7 = dict(
    mass_kg=5.3,
    leg_mass_kg=1.0,
    sole_half_width_m=0.02,
    foot_separation_m=0.07,
    com_height_m=0.25,
    hip_to_support_m=0.05,
)


def test_stable_boundary_hand_computed_and_keeps_zmp_at_margin():
    dz_max, dz_rate = stable_boundary(**_HANSARAM7, dt=0.005, zmp_margin=0.5)
    assert dz_max == pytest.approx(0.5 * 0.02 * 0.07 / 0.25, rel=1e-12)
    assert dz_rate == pytest.approx(0.5 * 0.02 * 5.3 * 9.81 * 0.005**2 / (1.0 * 0.05), rel=1e-12)
    # the leg's reaction m_leg * dz/dt^2 at lever 0.05 m over the weight is the allowed ZMP shift
    assert 1.0 * dz_rate / 0.005**2 * 0.05 / (5.3 * 9.81) == pytest.approx(0.01, rel=1e-12)
    # the boundary grows with dt^2 (a longer sample allows a larger change at the same ZMP shift)
    _, dz_rate2 = stable_boundary(**_HANSARAM7, dt=0.010, zmp_margin=0.5)
    assert dz_rate2 == pytest.approx(4.0 * dz_rate, rel=1e-12)
    with pytest.raises(ParameterError, match="leg_mass_kg"):
        stable_boundary(**{**_HANSARAM7, "leg_mass_kg": 6.0}, dt=0.005)


def test_from_paper_values():
    p = PoPcParams.from_paper()
    assert p.dt == 0.005 and p.stable_samples == 5
    assert p.dz_pc_max_m == pytest.approx(0.02 * 0.07 / 0.25, rel=1e-12)
