"""2-DOF torque controller of seed 001 eqs. (23)-(27): sign, G_r step and disturbance rejection."""

import math

import numpy as np
import pytest
from scipy import signal

from bipedlab import ParameterError
from bipedlab.control import TwoDofParams, TwoDofTorqueController

K_E = 800.0  # N m/rad, a plausible foot + rubber-bush stiffness
DT = 0.001


def _closed_loop(params, ref, q_e, gain):
    """Plant y = gain (u - u_e) (tau = -k_e (q - q_e) for gain = -k_e), controller per tick."""
    c = TwoDofTorqueController(params)
    u, ys = 0.0, []
    for k in range(len(ref)):
        y = gain * (u - q_e[k])
        ys.append(y)
        u = c.step(y, ref[k])
    return np.array(ys)


@pytest.mark.parametrize("t_const", [0.04, 0.07])
def test_step_response_is_g_r_and_reaches_63_percent_at_t(t_const):
    p = TwoDofParams(dt=DT, plant_gain=-K_E, ref_time_constant_s=t_const, q_time_constant_s=t_const)
    n = 400
    y = _closed_loop(p, np.ones(n), np.zeros(n), -K_E)
    k = round(t_const / DT)
    # tau measured at sample k responds to the command of sample k-1: y[k] = 1 - a^k exactly
    # (the discrete G_r), i.e. 63.2 % at t = T; tolerance 1e-9 (rounding of a 400-step loop).
    assert y[k] == pytest.approx(1.0 - math.exp(-1.0), abs=1e-9)
    a = math.exp(-DT / t_const)
    np.testing.assert_allclose(y, 1.0 - a ** np.arange(n), atol=1e-9)


def test_sign_derived_from_plant_wrong_sign_diverges():
    # The controller's gains carry 1/g: with the plant sign flipped the loop is unstable.
    p = TwoDofParams.foot_torque(K_E, DT)
    assert p.c_a < 0 and p.c_b < 0  # C_A, C_B ~ -1/(k_e T): more torque wanted -> rotate back
    y_wrong = _closed_loop(p, np.ones(300), np.zeros(300), +K_E)
    assert abs(y_wrong[-1]) > 1e3


def test_ground_rotation_rejected_as_one_minus_q_one_minus_gr_p():
    t_const = 0.04
    p = TwoDofParams.foot_torque(K_E, DT)
    n = 400
    q0 = 0.01  # rad step of the ground rotation
    y = _closed_loop(p, np.zeros(n), q0 * np.ones(n), -K_E)
    a = math.exp(-DT / t_const)
    # Discrete prediction: tau = k_e (1-Q)(1-G_r) q_e with (1-Q) = (1-G_r) = (z-1)/(z-a).
    tf = signal.dlti([K_E, -2 * K_E, K_E], [1.0, -2 * a, a * a], dt=DT)
    _, yd = signal.dlsim(tf, q0 * np.ones(n))
    np.testing.assert_allclose(y, yd[:, 0], atol=1e-9 * K_E * q0)
    # Continuous prediction: k_e q0 (1 - t/T) exp(-t/T) (inverse Laplace of
    # k_e q0 T^2 s / (T s + 1)^2). The ZOH design matches it to O(dt/T) = 2.5 %; seen < 2 %.
    t = DT * np.arange(n)
    yc = K_E * q0 * (1.0 - t / t_const) * np.exp(-t / t_const)
    assert np.max(np.abs(y - yc)) < 0.03 * K_E * q0
    assert abs(y[-1]) < 1e-3 * K_E * q0  # fully rejected after 10 T


def test_force_difference_plant_sign_and_release_and_limit():
    p = TwoDofParams.force_distribution(2.0e5, DT)
    assert p.plant_gain > 0 and p.ref_time_constant_s == 0.07
    n = 300
    y = _closed_loop(p, 100.0 * np.ones(n), np.zeros(n), 2.0e5)
    assert y[70] == pytest.approx(100.0 * (1 - math.exp(-1.0)), abs=1e-7)
    c = TwoDofTorqueController(p)
    c.step(0.0, 100.0)
    u0 = c.u
    assert c.step(0.0, 100.0, active=False) == pytest.approx(u0 * math.exp(-DT / 0.05), rel=1e-12)
    lim = TwoDofTorqueController(
        TwoDofParams(
            dt=DT,
            plant_gain=-K_E,
            ref_time_constant_s=0.04,
            q_time_constant_s=0.04,
            output_limit=1e-4,
        )
    )
    for _ in range(100):
        lim.step(0.0, 50.0)
    assert abs(lim.u) == 1e-4
    with pytest.raises(ParameterError, match="plant_gain"):
        TwoDofParams(dt=DT, plant_gain=0.0, ref_time_constant_s=0.04, q_time_constant_s=0.04)
