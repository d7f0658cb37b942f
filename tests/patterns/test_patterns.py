"""Walking patterns: plan numbers, preview-control ZMP tracking, LIPM dynamics, swing feet,
phases, planned forces and joint angles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bipedlab import ParameterError
from bipedlab.estimation import point_in_polygon, support_polygon
from bipedlab.kinematics import LegGeometry, ReachabilityError, leg_fk, rpy_to_matrix
from bipedlab.patterns import (
    FootPhase,
    FootstepPlan,
    SwingProfile,
    lipm_pattern,
    preview_pattern,
    swing_height,
)

G = 9.81
DT = 0.005  # seed 000's control period (5 ms)
CASES = [  # (plan, z_c, geometry): the two robots' gaits at a knee bend of ~1 rad
    (FootstepPlan.from_seed000(), 0.21, LegGeometry.hansaram7()),
    (FootstepPlan.hrp2lr_walk(), 0.62, LegGeometry.hrp2lr()),
]
IDS = ["hansaram7-seed000", "hrp2lr-walk"]


def _fd_zmp(pat) -> np.ndarray:
    """Cart-table ZMP p = x - z_c/g x'' with x'' from central second differences of the CoM."""
    x = pat.com[:, :2]
    acc = (x[2:] - 2 * x[1:-1] + x[:-2]) / pat.dt**2
    return x[1:-1] - pat.z_c / G * acc


def test_seed000_plan_numbers_and_range_checks() -> None:
    plan = FootstepPlan.from_seed000()
    assert plan.step_length == 0.040 and plan.t_single == 0.60 and plan.t_double == 0.15
    assert plan.speed == pytest.approx(0.053, abs=0.0005)  # seed 000: 5.3 cm/s
    assert plan.n_steps == 20
    with pytest.raises(ParameterError, match="t_single"):
        FootstepPlan(0.04, 0.07, 0.0, 0.15, 10)
    with pytest.raises(ParameterError, match="t_contact"):
        FootstepPlan(0.04, 0.07, 0.6, 0.15, 10, t_contact=0.2)
    with pytest.raises(ParameterError, match="n_steps"):
        FootstepPlan(0.04, 0.07, 0.6, 0.15, 2.5)
    with pytest.raises(ParameterError, match="first_swing"):
        FootstepPlan(0.04, 0.07, 0.6, 0.15, 2, first_swing="up")


def test_footholds_geometry_straight_and_turning() -> None:
    plan = FootstepPlan(0.05, 0.08, 0.5, 0.1, 6)
    h = plan.footholds()
    assert [f.side for f in h[2:]] == ["right", "left"] * 3
    xs = [f.x for f in h[2:]]
    np.testing.assert_allclose(np.diff(xs), 0.05, atol=1e-15)
    assert all(abs(abs(f.y) - 0.04) < 1e-15 for f in h)
    turn = FootstepPlan(0.05, 0.08, 0.5, 0.1, 8, turn=0.1)
    h = turn.footholds()
    assert h[-1].yaw == pytest.approx(0.8)
    # consecutive footholds: the path advances step_length, the feet stay step_width apart
    for a, b in zip(h[2:-1], h[3:], strict=False):
        mid_a = np.array([a.x, a.y]) + (0.04 if a.side == "right" else -0.04) * np.array(
            [-math.sin(a.yaw), math.cos(a.yaw)]
        )
        mid_b = np.array([b.x, b.y]) + (0.04 if b.side == "right" else -0.04) * np.array(
            [-math.sin(b.yaw), math.cos(b.yaw)]
        )
        assert np.linalg.norm(mid_b - mid_a) == pytest.approx(0.05, abs=1e-12)


@pytest.mark.parametrize(("plan", "z_c", "geom"), CASES, ids=IDS)
def test_preview_control_tracks_zmp_within_1cm_rms(plan, z_c, geom) -> None:
    pat = preview_pattern(plan, z_c, DT, swing=SwingProfile.from_seed000())
    err = _fd_zmp(pat) - pat.zmp_ref[1:-1]
    rms = math.sqrt(np.mean(np.sum(err**2, axis=1)))
    # issue 3 "Done when": <= 1 cm RMS on the planned steps (we see ~0.5 mm / ~1.2 mm)
    assert rms <= 0.01
    # the preview is what makes it track: with a 50 ms horizon the same servo lags badly
    short = preview_pattern(plan, z_c, DT, preview_time=0.05)
    err_s = _fd_zmp(short) - short.zmp_ref[1:-1]
    assert math.sqrt(np.mean(np.sum(err_s**2, axis=1))) > 3 * rms
    # the CoM ends over the final feet midpoint, at rest (1 s of standing, ~e^-7 residual)
    np.testing.assert_allclose(pat.com[-1, :2], pat.zmp_ref[-1], atol=2e-3)


@pytest.mark.parametrize(("plan", "z_c", "geom"), CASES, ids=IDS)
def test_lipm_pattern_satisfies_lipm_ode(plan, z_c, geom) -> None:
    pat = lipm_pattern(plan, z_c, DT)
    w2 = G / z_c
    # (1) x'' = (g/z_c)(x - p_ref) with x'' from finite differences of the sampled CoM. The
    # second difference errs by ~dt^2/12 x'''' away from ZMP kinks and by up to ~w^2 dt |p'|
    # next to a kink; 2 mm bounds both (max seen ~0.4 mm).
    err = _fd_zmp(pat) - pat.zmp_ref[1:-1]
    assert np.max(np.abs(err)) < 2e-3
    assert math.sqrt(np.mean(np.sum(err**2, axis=1))) < 2e-4
    # (2) integrate the ODE independently over one step from the pattern's state: the
    # pattern's closed form and RK45 agree (tolerance: rtol 1e-10 integration, growth e^{w T})
    k0 = pat.index_at(plan.t_start + 2 * plan.step_period)
    k1 = k0 + int(round(plan.step_period / DT))
    tt = pat.t

    def rhs(t, s):
        p = np.array([np.interp(t, tt, pat.zmp_ref[:, 0]), np.interp(t, tt, pat.zmp_ref[:, 1])])
        return np.concatenate([s[2:], w2 * (s[:2] - p)])

    s0 = np.concatenate([pat.com[k0, :2], pat.com_vel[k0, :2]])
    sol = solve_ivp(rhs, (tt[k0], tt[k1]), s0, rtol=1e-10, atol=1e-12, max_step=DT)
    np.testing.assert_allclose(sol.y[:2, -1], pat.com[k1, :2], atol=1e-6)
    # (3) starts at rest over the midpoint of the feet, velocity consistent with positions
    assert np.linalg.norm(pat.com_vel[0]) < 1e-3
    v_fd = (pat.com[2:, :2] - pat.com[:-2, :2]) / (2 * DT)
    # central-difference error dt^2/6 |x'''|, x''' = w^2 (x' - p') <= ~25 m/s^3 -> ~1e-4 m/s
    assert np.max(np.abs(v_fd - pat.com_vel[1:-1, :2])) < 3e-4
    # (4) cart-table ZMP from the analytic acceleration equals the reference exactly
    np.testing.assert_allclose(pat.cart_table_zmp(), pat.zmp_ref, atol=1e-12)


def test_lateral_sway_is_toward_the_support_foot() -> None:
    plan = FootstepPlan.from_seed000(n_steps=6)
    for gen in (lipm_pattern, preview_pattern):
        pat = gen(plan, 0.21, DT)
        for f in plan.footholds()[2:]:
            i = pat.index_at((f.t_liftoff + f.t_touchdown) / 2)
            # mid-swing of a right-foot step the CoM leans to the left (support) side
            sgn = 1.0 if f.side == "right" else -1.0
            if f.step < plan.n_steps:
                assert sgn * (pat.com[i, 1] - 0.0) > 0.003


def test_swing_foot_lift_height_and_touchdown_velocity() -> None:
    swing = SwingProfile(lift_height=0.03, touchdown_velocity=0.10)
    plan = FootstepPlan(0.05, 0.08, 0.6, 0.1, 4)
    dt = 0.001
    pat = lipm_pattern(plan, 0.21, dt, swing=swing)
    for f in plan.footholds()[2:]:
        z = pat.foot_pos[f.side][:, 2]
        m = (pat.t >= f.t_liftoff) & (pat.t < f.t_touchdown)
        # peak at mid-swing = lift height; the quintic is flat there (O(dt^3) sampling error)
        assert z[m].max() == pytest.approx(0.03, abs=1e-9)
        assert z[m].max() <= 0.03 + 1e-12
        # touchdown: the last airborne samples descend at the configured speed
        j = np.flatnonzero(m)[-1]
        vz_fd = (z[j] - z[j - 1]) / dt  # backward difference: O(dt * z'') with z''(T)=0
        assert vz_fd == pytest.approx(-0.10, abs=2e-3)
        assert pat.foot_vel[f.side][j, 2] == pytest.approx(-0.10, abs=1e-3)
        # horizontal velocity at touchdown is ~0 and the foot lands on its foothold
        assert np.all(np.abs(pat.foot_vel[f.side][j, :2]) < 1e-3)
        np.testing.assert_allclose(pat.foot_pos[f.side][j + 1], [f.x, f.y, 0.0], atol=1e-12)
    # the descent is monotone over the allowed range of touchdown speeds
    s = np.linspace(0.5, 1.0, 2001)
    vmax = swing.max_touchdown_velocity(0.6)
    for v in np.linspace(0.0, vmax, 6):
        z, zd = swing_height(s, 0.6, SwingProfile(0.03, v))
        assert np.all(np.diff(z) <= 1e-15) and zd[-1] == pytest.approx(-v)
    with pytest.raises(ParameterError, match="touchdown_velocity"):
        swing_height(s, 0.6, SwingProfile(0.03, 1.01 * vmax))


def test_phase_flags_follow_the_plan_timing() -> None:
    plan = FootstepPlan.from_seed000(n_steps=8)
    pat = preview_pattern(plan, 0.21, DT)
    ph_l, ph_r = pat.phase["left"], pat.phase["right"]
    t = pat.t
    # never both feet in the air; support flags mean "not swinging"
    assert not np.any((ph_l == FootPhase.SWING) & (ph_r == FootPhase.SWING))
    for s in ("left", "right"):
        np.testing.assert_array_equal(pat.support[s], pat.phase[s] != FootPhase.SWING)
    # time in swing per foot = its number of steps * t_single (to one sample)
    n_right = sum(1 for f in plan.footholds()[2:] if f.side == "right")
    assert np.sum(ph_r == FootPhase.SWING) * DT == pytest.approx(n_right * 0.60, abs=DT)
    for f in plan.footholds()[2:]:
        mine, other = pat.phase[f.side], pat.phase["left" if f.side == "right" else "right"]
        sw = (t >= f.t_liftoff) & (t < f.t_touchdown)
        assert np.all(mine[sw] == FootPhase.SWING) and np.all(other[sw] == FootPhase.SUPPORT)
        ct = (t >= f.t_touchdown) & (t < f.t_touchdown + plan.t_contact)
        assert ct.sum() == pytest.approx(plan.t_contact / DT, abs=1)
        assert np.all(mine[ct] == FootPhase.CONTACT)
        ds = (t >= f.t_touchdown + plan.t_contact) & (t < f.t_touchdown + plan.t_double)
        assert np.all(mine[ds] == FootPhase.DOUBLE_SUPPORT)
    # before the first step and after the last: double support
    assert np.all(ph_l[t < plan.t_start] == FootPhase.DOUBLE_SUPPORT)
    assert np.all(ph_r[t > plan.duration - plan.t_end] == FootPhase.DOUBLE_SUPPORT)


@pytest.mark.parametrize("gen", [lipm_pattern, preview_pattern], ids=["lipm", "preview"])
def test_planned_zmp_and_forces_are_consistent(gen) -> None:
    plan = FootstepPlan.from_seed000(n_steps=6)
    pat = gen(plan, 0.21, DT)
    forces = pat.foot_forces(mass=5.3)
    np.testing.assert_allclose(forces["left"] + forces["right"], 5.3 * G, atol=1e-9)
    for s in ("left", "right"):
        assert np.all(forces[s][~pat.support[s]] == 0.0)
    # planned ZMP inside the support polygon of the 6 x 4 cm soles (seed 000 Fig. 20)
    for i in range(0, len(pat), 5):
        feet = [
            (pat.foot_pos[s][i], pat.foot_rotation(i, s))
            for s in ("left", "right")
            if pat.support[s][i]
        ]
        poly = support_polygon(feet, (0.06, 0.04))
        assert point_in_polygon(pat.zmp_ref[i], poly, margin=-1e-12)
    # double support mid-transfer: both feet carry load
    f = plan.footholds()[3]
    i = pat.index_at(f.t_touchdown + plan.t_double / 2)
    assert 0.3 < pat.force_share["left"][i] < 0.7


@pytest.mark.parametrize(("plan", "z_c", "geom"), CASES, ids=IDS)
def test_joint_angles_reproduce_the_foot_poses(plan, z_c, geom) -> None:
    plan = FootstepPlan(
        plan.step_length, plan.step_width, plan.t_single, plan.t_double, 4, turn=0.1
    )
    pat = preview_pattern(plan, z_c, DT)
    q = pat.joint_angles(geom)
    assert q.shape == (len(pat), 12)
    for i in range(0, len(pat), 7):
        Rb = rpy_to_matrix(*pat.body_rpy[i])
        for j, s in enumerate(("left", "right")):
            p, R = leg_fk(geom, q[i, 6 * j : 6 * j + 6], s)
            np.testing.assert_allclose(pat.body_pos[i] + Rb @ p, pat.foot_pos[s][i], atol=1e-9)
            np.testing.assert_allclose(Rb @ R, pat.foot_rotation(i, s), atol=1e-9)
    # knees bent forward throughout
    assert np.all(q[:, 3] > 0.1) and np.all(q[:, 9] > 0.1)


def test_joint_angles_report_unreachable_sample() -> None:
    geom = LegGeometry.hansaram7()
    pat = lipm_pattern(FootstepPlan.from_seed000(n_steps=2), 0.30, DT)  # hips above reach
    with pytest.raises(ReachabilityError) as ei:
        pat.joint_angles(geom)
    assert ei.value.sample == 0 and ei.value.reason == "too far"
    assert ei.value.excess == pytest.approx(0.30 - 0.235 - 0.0, abs=1e-3)
