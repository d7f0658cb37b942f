"""Robot descriptions and their MJCF: seed numbers, kinematic conventions, mass model."""

from __future__ import annotations

import subprocess
import sys

import mujoco
import numpy as np
import pytest

from bipedlab._errors import ParameterError, UnknownNameError
from bipedlab.kinematics import LEG_ORDER, leg_fk
from bipedlab.robots import build_mjcf, com_in_body, get_robot, list_robots, register_robot


def _model(name: str) -> tuple[mujoco.MjModel, mujoco.MjData]:
    m = mujoco.MjModel.from_xml_string(build_mjcf(get_robot(name)))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return m, d


def _body_mass(m: mujoco.MjModel, prefix: str) -> float:
    return sum(m.body_mass[i] for i in range(m.nbody) if m.body(i).name.startswith(prefix))


def _top(m: mujoco.MjModel, d: mujoco.MjData) -> tuple[float, float]:
    """Lowest and highest geom point (boxes only) at the zero posture [m]."""
    lo, hi = np.inf, -np.inf
    for g in range(m.ngeom):
        if m.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
            continue
        R = d.geom_xmat[g].reshape(3, 3)
        ext = np.abs(R) @ m.geom_size[g]
        lo = min(lo, d.geom_xpos[g][2] - ext[2])
        hi = max(hi, d.geom_xpos[g][2] + ext[2])
    return lo, hi


def test_registry_lists_both_robots_and_rejects_unknown():
    assert {"hansaram7", "hrp2lr"} <= set(list_robots())
    with pytest.raises(UnknownNameError, match="hansaram7"):
        get_robot("asimo")


def test_register_robot_needs_matching_name():
    with pytest.raises(ParameterError):
        register_robot("other_name", lambda: get_robot("hansaram7"))


def test_hansaram7_matches_seed000():
    # seed 000 Sec. V-A: 50 cm, 5.3 kg; Fig. 20: 4 cm x 6 cm foot rectangle
    m, d = _model("hansaram7")
    assert mujoco.mj_getTotalmass(m) == pytest.approx(5.3, abs=1e-9)
    lo, hi = _top(m, d)
    # zero posture = straight legs, soles on the floor: height = top of the head
    assert lo == pytest.approx(0.0, abs=1e-9)
    assert hi - lo == pytest.approx(0.50, abs=1e-9)
    sole = m.geom("left_sole_geom").size
    assert sorted(2 * sole[:2]) == pytest.approx([0.04, 0.06], abs=1e-12)
    assert m.nu == 12 and get_robot("hansaram7").dof == 12
    assert get_robot("hansaram7").control_period == 0.005  # seed 000: "five steps (25 ms)"
    assert m.opt.timestep <= 0.001


def test_hrp2lr_matches_seed001_table1():
    m, d = _model("hrp2lr")
    assert mujoco.mj_getTotalmass(m) == pytest.approx(31.0, abs=1e-9)
    for side in LEG_ORDER:  # 8.6 kg per leg
        assert _body_mass(m, side) == pytest.approx(8.6, abs=1e-9)
    desc = get_robot("hrp2lr")
    masses = {lk.name: lk.mass for lk in desc.body_links}
    assert masses["controller"] == pytest.approx(7.0)
    assert masses["pelvis"] + masses["upper_structure"] == pytest.approx(6.8)
    lo, hi = _top(m, d)
    assert hi - lo == pytest.approx(1.27, abs=1e-9)

    # link lengths from the compiled joint positions (zero posture)
    def jpos(name):
        return d.xanchor[m.joint(name).id]

    hip_l, hip_r = jpos("left_hip_pitch"), jpos("right_hip_pitch")
    assert np.linalg.norm(hip_l - hip_r) == pytest.approx(0.120, abs=1e-12)
    assert np.linalg.norm(hip_l - jpos("left_knee_pitch")) == pytest.approx(0.300, abs=1e-12)
    assert np.linalg.norm(jpos("left_knee_pitch") - jpos("left_ankle_pitch")) == pytest.approx(
        0.300, abs=1e-12
    )
    ankle_to_sole = jpos("left_ankle_roll")[2] - d.site_xpos[m.site("left_sole").id][2]
    assert ankle_to_sole == pytest.approx(0.093, abs=1e-12)
    assert 2 * m.geom("left_sole_geom").size[0] == pytest.approx(0.170, abs=1e-12)
    # sensors: 6-axis F/T per foot, 3-axis accelerometer, 3 gyros
    for s in (
        "left_ft_force",
        "left_ft_torque",
        "right_ft_force",
        "right_ft_torque",
        "imu_accel",
        "imu_gyro",
    ):
        assert m.sensor(s).dim[0] == 3


@pytest.mark.parametrize("name", ["hansaram7", "hrp2lr"])
def test_mjcf_follows_kinematics_conventions(name):
    """Sole poses of the MJCF equal bipedlab.kinematics.leg_fk for random joint angles (same
    joint order, axes and signs); 1e-12 m is rounding for sub-metre chains."""
    desc = get_robot(name)
    m = mujoco.MjModel.from_xml_string(build_mjcf(desc))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(1)
    qadr = [m.jnt_qposadr[m.joint(n).id] for n in desc.joint_names]
    for _ in range(20):
        q = rng.uniform(-0.5, 0.5, 12)
        d.qpos[qadr] = q
        mujoco.mj_kinematics(m, d)
        Rb = d.xmat[m.body("base").id].reshape(3, 3)
        pb = d.xpos[m.body("base").id]
        for j, side in enumerate(LEG_ORDER):
            p, R = leg_fk(desc.leg, q[6 * j : 6 * j + 6], side)
            site = m.site(f"{side}_sole").id
            np.testing.assert_allclose(Rb.T @ (d.site_xpos[site] - pb), p, atol=1e-12)
            np.testing.assert_allclose(Rb.T @ d.site_xmat[site].reshape(3, 3), R, atol=1e-12)


@pytest.mark.parametrize("name", ["hansaram7", "hrp2lr"])
def test_numpy_com_equals_mujoco_com(name):
    """The controllers' mass model (com_in_body) is the MJCF's: 1e-9 m (rounding of the
    printed MJCF numbers at 9 significant digits)."""
    desc = get_robot(name)
    m = mujoco.MjModel.from_xml_string(build_mjcf(desc))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(2)
    qadr = [m.jnt_qposadr[m.joint(n).id] for n in desc.joint_names]
    for _ in range(5):
        q = rng.uniform(-0.5, 0.5, 12)
        d.qpos[qadr] = q
        mujoco.mj_forward(m, d)
        b = m.body("base").id
        c = d.xmat[b].reshape(3, 3).T @ (d.subtree_com[b] - d.xpos[b])
        np.testing.assert_allclose(com_in_body(desc, q), c, atol=1e-9)


def test_descriptions_and_controller_do_not_import_mujoco():
    code = (
        "import sys, bipedlab.robots, bipedlab.controllers, bipedlab.robots as r;"
        "r.build_mjcf(r.get_robot('hrp2lr'));"
        "print('mujoco' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_bad_description_fails_at_construction():
    import dataclasses

    desc = get_robot("hansaram7")
    with pytest.raises(ParameterError, match="physics_timestep"):
        dataclasses.replace(desc, physics_timestep=0.003)  # does not divide 5 ms
