"""FSR sensor model (issue 10): FSRs inside the sole outline, non-linear, hysteretic,
saturating; off by default."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bipedlab._errors import ParameterError
from bipedlab.robots import FsrParams, get_robot
from bipedlab.sim import SimOptions, Simulator
from bipedlab.sim._fsr import FsrModel, plate_distribution


def test_plate_distribution_keeps_force_and_moments():
    desc = dataclasses.replace(get_robot("hansaram7"), fsr=FsrParams(inset_m=0.01))
    corners = desc.sole.corners("left")
    sensors = desc.fsr_positions[0]
    w = plate_distribution(corners, sensors)
    # every corner force is shared in full, and its moment about any point is kept
    np.testing.assert_allclose(w.sum(axis=0), 1.0, atol=1e-12)
    np.testing.assert_allclose(sensors.T @ w, corners.T, atol=1e-12)
    # the sensors are inside the outline by the inset
    np.testing.assert_allclose(np.abs(sensors - corners), 0.01, atol=1e-12)


def test_fsr_inside_the_outline_read_the_weight_and_the_true_cop_standing():
    desc = dataclasses.replace(get_robot("hansaram7"), fsr=FsrParams(inset_m=0.01))
    sim = Simulator(desc, SimOptions(noise=False, foot_lowpass_s=0.0))
    q = sim.robot.standing_joint_angles()
    q[[4, 10]] -= 0.01  # ankles: lean the body a little forward, CoP ahead of the ankles
    obs = sim.reset(q, settle_s=1.0)
    for _ in range(20):
        obs = sim.step(q)
    # total force: the weight (standing still: 0.5 % is the remaining sway)
    assert obs.fsr.sum() == pytest.approx(sim.mass * 9.81, rel=5e-3)
    # per foot, the CoP from the inset FSRs equals the one from the corner forces (it lies
    # inside the FSR rectangle, so no FSR is asked to pull)
    raw = sim.data.sensordata[sim._s_foot].reshape(2, 4)
    corners = np.stack([sim.robot.sole.corners(s) for s in ("left", "right")])
    cop_true = np.einsum("fk,fkd->fd", raw, corners) / raw.sum(axis=1, keepdims=True)
    cop_fsr = np.einsum("fk,fkd->fd", obs.fsr, sim.robot.fsr_positions) / obs.fsr.sum(
        axis=1, keepdims=True
    )
    assert np.all(obs.fsr > 0)
    np.testing.assert_allclose(cop_fsr, cop_true, atol=1e-9)
    assert cop_true[0, 0] > 0.001  # it did move forward


def test_fsr_law_hysteresis_and_saturation():
    p = FsrParams(inset_m=0.0, exponent=0.8, reference_N=10.0, hysteresis_N=1.0, saturation_N=25)
    c = np.array([[0.03, 0.02], [0.03, -0.02], [-0.03, -0.02], [-0.03, 0.02]])
    m = FsrModel(p, np.stack([c, c]), np.stack([c, c]))
    m.reset(np.zeros(8))

    def reading(f0):
        return m.read(np.r_[f0, 0, 0, 0, np.zeros(4)])[0]

    up = [reading(f) for f in np.linspace(0, 40, 81)]
    down = [reading(f) for f in np.linspace(40, 0, 81)][::-1]
    law = 10 * (np.linspace(0, 40, 81) / 10) ** 0.8
    # loading reads the law minus the half-width, unloading plus it (play operator), both
    # capped by the saturation
    mid = 20  # 10 N
    assert up[mid] == pytest.approx(law[mid] - 1.0)
    assert down[mid] == pytest.approx(law[mid] + 1.0)
    assert max(up) == pytest.approx(25.0)
    # with inset 0 a force at a corner sits on that FSR: the plate lifts off the opposite
    # one (it cannot pull) and rests on three, which puts it all on the one below it
    m0 = FsrModel(FsrParams(), np.stack([c, c]), np.stack([c, c]))
    m0.reset(np.zeros(8))
    np.testing.assert_allclose(m0.read(np.r_[7.0, np.zeros(7)]), np.r_[7.0, np.zeros(7)], atol=1e-9)


def test_fsr_off_by_default_and_checked():
    assert get_robot("hansaram7").fsr is None
    with pytest.raises(ParameterError, match="inset_m"):
        dataclasses.replace(get_robot("hansaram7"), fsr=FsrParams(inset_m=0.05))
    with pytest.raises(ParameterError, match="exponent"):
        FsrParams(exponent=0.0)


def test_fsr_total_force_is_kept_when_the_cop_leaves_their_rectangle():
    desc = dataclasses.replace(get_robot("hansaram7"), fsr=FsrParams(inset_m=0.01))
    sim = Simulator(desc, SimOptions(noise=False, foot_lowpass_s=0.0))
    q = sim.robot.standing_joint_angles()
    q[[4, 10]] -= 0.03  # a stronger lean: the load goes to the toe edge, ahead of the FSRs
    obs = sim.reset(q, settle_s=1.0)
    for _ in range(20):
        obs = sim.step(q)
    raw = sim.data.sensordata[sim._s_foot].reshape(2, 4)
    assert raw[:, 2:].max() < 1e-9  # the heel corners carry nothing
    np.testing.assert_allclose(obs.fsr.sum(axis=1), raw.sum(axis=1), rtol=1e-12)
    assert obs.fsr.min() >= 0.0
