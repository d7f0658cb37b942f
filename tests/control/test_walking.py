"""Walking stabiliser (bipedlab.control.walking): signs, closed-loop stability on the LIPM,
the rocking-mode damping, foot-damping time constant, gain design checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab._errors import ParameterError
from bipedlab.control.walking import (
    FootDamping,
    WalkingStabilizer,
    WalkingStabilizerParams,
    ZmpDcmFeedback,
    rocking_mode_zmp_gain,
)

G = 9.81
ZC = 0.6
OMEGA = math.sqrt(G / ZC)


def _params(**kw) -> WalkingStabilizerParams:
    base = dict(
        omega=OMEGA,
        k_zmp=1.0,
        k_dcm=OMEGA,
        t_bias=0.0,
        max_shift=0.05,
        foot_damping=100.0,
        t_recover=0.2,
        max_foot_rotation=0.1,
        dt=0.005,
    )
    base.update(kw)
    return WalkingStabilizerParams(**base)


# ----------------------------------------------------------------------------- signs


def test_zmp_ahead_of_reference_shifts_the_body_forward():
    """Measured ZMP ahead (+x) / left (+y) of the plan: the body moves +x / +y (a CoM
    accelerated toward the error pulls the ZMP back, p = x - x''/omega^2)."""
    fb = ZmpDcmFeedback(_params())
    s = fb.step(np.array([0.01, 0.0]), np.zeros(2))
    assert s[0] > 0.0 and s[1] == 0.0
    fb.reset()
    s = fb.step(np.array([0.0, -0.01]), np.zeros(2))
    assert s[1] < 0.0 and s[0] == 0.0


def test_first_tick_matches_the_solved_implicit_law():
    # hand computed: a = 1 + k_dcm/omega = 2, K = k_zmp/(1 + k_zmp a/omega),
    # rate = K (e - a (delta + b)) with delta = b = 0 (t_bias = 0), shift = dt rate
    p = _params(k_zmp=2.0)
    fb = ZmpDcmFeedback(p)
    e = 0.004
    s = fb.step(np.array([e, 0.0]), np.zeros(2))
    k = 2.0 / (1.0 + 2.0 * 2.0 / OMEGA)
    assert s[0] == pytest.approx(p.dt * k * e, rel=1e-12)
    # desired ZMP = p_ref + a (delta + rate/omega): it moves with the error's sign
    assert fb.zmp_desired[0] == pytest.approx(2.0 * (s[0] + k * e / OMEGA), rel=1e-12)


def test_unloaded_feet_hold_the_shift():
    fb = ZmpDcmFeedback(_params())
    fb.step(np.array([0.01, 0.01]), np.zeros(2))
    s0 = fb.shift.copy()
    s1 = fb.step(np.array([np.nan, np.nan]), np.zeros(2))
    assert np.array_equal(s0, s1)


def test_foot_damping_signs():
    """CoP too far to +y (roll torque above the desired one) raises the +y edge: positive
    roll; CoP too far back (pitch torque tau_y = -x f above the desired) lowers the toes:
    positive pitch. Inactive feet do not move from zero."""
    fd = FootDamping(_params())
    tau = np.array([[1.0, 0.0], [0.0, 1.0]])
    rot = fd.step(tau, np.zeros((2, 2)), np.array([True, True]))
    assert rot[0, 0] > 0 and rot[0, 1] == 0
    assert rot[1, 1] > 0 and rot[1, 0] == 0
    fd.reset()
    rot = fd.step(tau, np.zeros((2, 2)), np.array([False, False]))
    assert np.all(rot == 0.0)


def test_single_support_torque_target_puts_the_cop_on_the_desired_zmp():
    st = WalkingStabilizer(_params(), cop_limit=(0.05, 0.03))
    R = np.stack([np.eye(3), np.eye(3)])
    pos = np.array([[0.1, 0.06, 0.0], [0.0, -0.06, 0.0]])
    fz = np.array([300.0, 0.0])
    tau = st.desired_torques(np.array([0.12, 0.05]), fz, pos, R, np.array([True, False]))
    # CoP (x, y) = (-tau_y/f, tau_x/f) = (0.02, -0.01) relative to the left sole point
    assert -tau[0, 1] / fz[0] == pytest.approx(0.02, abs=1e-15)
    assert tau[0, 0] / fz[0] == pytest.approx(-0.01, abs=1e-15)
    # beyond the CoP limit it is clipped to the limit
    tau = st.desired_torques(np.array([0.3, 0.06]), fz, pos, R, np.array([True, False]))
    assert -tau[0, 1] / fz[0] == pytest.approx(0.05, abs=1e-15)
    # double support: each foot's CoP at its sole point
    tau = st.desired_torques(
        np.array([0.05, 0.0]), np.array([150.0, 150.0]), pos, R, np.array([True, True])
    )
    assert np.all(tau == 0.0)


# ----------------------------------------------------------------------------- dynamics


class _CompliantLipm:
    """Plant of the body-shift loop: a position-controlled LIPM on a compliance. The CoM is the
    commanded body shift ``delta`` plus the compliance's lag ``r``,
    ``r'' = -w_r^2 r - delta''`` (base excitation), so the CoM's acceleration is the spring's,
    ``x'' = -w_r^2 r``, and the cart-table ZMP is
    ``p = delta + r + w_r^2 r / omega^2 + b`` (``b``: a static ZMP bias, e.g. a mass-model
    error). Semi-implicit Euler at ``dt``."""

    def __init__(self, w_r: float, dt: float, b: float = 0.0, r0: float = 0.0) -> None:
        self.w_r, self.dt, self.b = w_r, dt, b
        self.r, self.rd = r0, 0.0
        self.delta = self.v = 0.0

    def zmp(self) -> float:
        return self.delta + self.r * (1.0 + (self.w_r / OMEGA) ** 2) + self.b

    def advance(self, delta_new: float) -> None:
        v_new = (delta_new - self.delta) / self.dt
        a_cmd = (v_new - self.v) / self.dt
        self.rd += self.dt * (-(self.w_r**2) * self.r - a_cmd)
        self.r += self.dt * self.rd
        self.delta, self.v = delta_new, v_new


def _run(plant: _CompliantLipm, law, t_end: float) -> np.ndarray:
    out = []
    for _ in range(int(round(t_end / plant.dt))):
        plant.advance(law(plant.zmp()))
        out.append((plant.delta, plant.zmp(), plant.r))
    return np.array(out)


def test_dcm_loop_removes_a_static_zmp_bias_where_the_leaky_integrator_diverges():
    """The walker's earlier law (delta' = k e - delta/T, k = 2 1/s, T = 1 s: k T > 1) diverges
    on the plant; the DCM law with the same k_zmp drives the ZMP error to zero by shifting the
    body against the bias (delta -> -b)."""
    dt, b, w_r = 0.001, 0.005, 15.0
    plant = _CompliantLipm(w_r, dt, b=b)
    state = {"d": 0.0}

    def leaky(zmp: float) -> float:
        state["d"] += dt * (2.0 * zmp - state["d"] / 1.0)
        return state["d"]

    old = _run(plant, leaky, 10.0)
    # linear divergence exp((kT-1) t/T) = e^10 from a 5 mm start: far beyond 10 cm
    assert abs(old[-1, 0]) > 0.1
    fb = ZmpDcmFeedback(_params(k_zmp=2.0, k_dcm=OMEGA, t_bias=8.0 / OMEGA, dt=dt, max_shift=1.0))
    new = _run(
        _CompliantLipm(w_r, dt, b=b), lambda z: fb.step(np.array([z, 0.0]), np.zeros(2))[0], 40.0
    )
    # slowest pole ~ 1/t_bias = 0.5 1/s: 40 s is 20 time constants (residual ~ 2e-9 of b);
    # 1e-6 m leaves room for the Euler discretisation
    assert new[-1, 0] == pytest.approx(-b, abs=1e-6)
    assert new[-1, 1] == pytest.approx(0.0, abs=1e-6)  # ZMP back on the reference
    # without the static-offset estimate (t_bias = 0) the commanded CoM is the estimate: the
    # loop settles at delta = +b omega/k_dcm instead (it cannot see the bias): the estimate is
    # what makes the correction go the right way
    fb0 = ZmpDcmFeedback(_params(k_zmp=2.0, k_dcm=OMEGA, t_bias=0.0, dt=dt, max_shift=1.0))
    plain = _run(
        _CompliantLipm(w_r, dt, b=b), lambda z: fb0.step(np.array([z, 0.0]), np.zeros(2))[0], 40.0
    )
    assert plain[-1, 0] == pytest.approx(b, abs=1e-6)


def test_rocking_mode_is_damped_as_designed():
    """Free rocking (r0 = 2 mm) of the compliant plant: with k_zmp = rocking_mode_zmp_gain(zeta)
    the amplitude decays at zeta w_r; without feedback it does not decay."""
    w_r, zeta, dt = 15.0, 0.3, 0.0005
    k = rocking_mode_zmp_gain(OMEGA, w_r, zeta, OMEGA)
    fb = ZmpDcmFeedback(_params(k_zmp=k, k_dcm=OMEGA, t_bias=8.0 / OMEGA, dt=dt, max_shift=1.0))
    res = _run(
        _CompliantLipm(w_r, dt, r0=0.002),
        lambda z: fb.step(np.array([z, 0.0]), np.zeros(2))[0],
        1.5,
    )
    r = res[:, 2]
    period = 2 * math.pi / w_r
    n = int(round(period / dt))
    amp = np.array([np.abs(r[i : i + n]).max() for i in range(0, len(r) - n, n)])
    rate = -np.polyfit(np.arange(len(amp)) * period, np.log(amp), 1)[0]
    # the design neglects the slow DCM/bias poles and the delta'' they add: 25 % covers it
    # (undamped would be rate ~ 0, twice the damping 9 1/s)
    assert rate == pytest.approx(zeta * w_r, rel=0.25)
    free = _run(_CompliantLipm(w_r, dt, r0=0.002), lambda z: 0.0, 1.5)[:, 2]
    assert np.abs(free[-n:]).max() > 0.99 * 0.002


def test_rocking_gain_rejects_an_unreachable_damping():
    with pytest.raises(ParameterError, match="zeta"):
        rocking_mode_zmp_gain(OMEGA, 15.0, 9.0, OMEGA)


def test_foot_damping_torque_error_decays_with_t_torque():
    """Foot on the ground: tau = tau0 - K_c dtheta. With D = K_c T the torque error decays as
    (1 - dt/T)^n (explicit Euler of exp(-t/T)); recovery off (t_recover huge)."""
    kc, t_tau, dt = 5000.0, 0.05, 0.005
    p = _params(foot_damping=kc * t_tau, t_recover=100.0, dt=dt, max_foot_rotation=0.5)
    fd = FootDamping(p)
    tau0 = 20.0
    rot = np.zeros((2, 2))
    for n in range(1, 11):
        tau = np.array([[tau0 - kc * rot[0, 0], 0.0], [0.0, 0.0]])
        rot = fd.step(tau, np.zeros((2, 2)), np.array([True, False])).copy()
        err = tau0 - kc * rot[0, 0]
        # hand computed: (1 - dt/T)^n = 0.9^n; the recovery leak (dt/t_recover = 5e-5 of the
        # rotation per tick) shifts it by < 1e-3 relative over 10 ticks: tolerance 2e-3
        assert err == pytest.approx(tau0 * 0.9**n, rel=2e-3)


def test_design_derives_gains_and_checks_them():
    hrp = dict(  # HRP-2LR-like numbers: 31 kg at 0.6 m, 0.17 m sole
        com_height=0.6,
        mass=31.0,
        dt=0.005,
        ankle_stiffness=5714.0,
        rocking_stiffness=3333.0,
        sole_length=0.17,
    )
    p = WalkingStabilizerParams.design(**hrp)
    assert p.omega == pytest.approx(OMEGA, rel=1e-12)
    assert p.k_dcm == pytest.approx(OMEGA, rel=1e-12)
    assert p.foot_damping == pytest.approx(5714.0 * 0.05, rel=1e-12)
    w_r = math.sqrt((3333.0 - 31.0 * G * 0.6) / (31.0 * 0.36))
    k_eff = 2 * 0.3 * w_r / (1 + (w_r / OMEGA) ** 2)  # K of the solved law, a = 2
    assert p.k_zmp == pytest.approx(k_eff / (1 - 2 * k_eff / OMEGA), rel=1e-12)
    assert p.t_bias == pytest.approx(8 / OMEGA, rel=1e-12)
    with pytest.raises(ParameterError, match="rocking_stiffness"):  # softer than gravity
        WalkingStabilizerParams.design(**{**hrp, "rocking_stiffness": 100.0})
    with pytest.raises(ParameterError, match="t_torque"):  # below two control periods
        WalkingStabilizerParams.design(**hrp, t_torque=0.005)
    with pytest.raises(ParameterError, match="t_recover"):  # ankle too soft to hold m g z
        WalkingStabilizerParams.design(**hrp, t_recover=5.0)
    with pytest.raises(ParameterError, match="k_zmp"):
        WalkingStabilizerParams(omega=4.0, k_zmp=-1.0)


def test_no_mujoco_import():
    import subprocess
    import sys

    code = (
        "import sys, bipedlab.control.walking, bipedlab.controllers;"
        "raise SystemExit('mujoco' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
