"""Physics checks of the running pattern (seed 001: 0.3 s support, 0.06 s flight, 0.25 m/s)."""

from __future__ import annotations

import numpy as np
import pytest

from bipedlab._errors import ParameterError
from bipedlab.control.distribution import RunPhase
from bipedlab.kinematics import LegGeometry, feet_fk
from bipedlab.patterns.running import (
    FEET,
    PHASE_CODES,
    RunningPatternParams,
    regenerate_com,
    running_pattern,
)

G = 9.81
FLIGHT = PHASE_CODES.index(RunPhase.FLIGHT)


@pytest.fixture(scope="module")
def run_pat():
    return running_pattern(RunningPatternParams.from_seed001(n_steps=6))


@pytest.fixture(scope="module")
def step_pat():
    return running_pattern(RunningPatternParams.stepping_seed001(n_steps=6))


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    m = mask.astype(int)
    s = np.flatnonzero(np.diff(np.r_[0, m]) == 1)
    e = np.flatnonzero(np.diff(np.r_[m, 0]) == -1)
    return list(zip(s, e, strict=True))


def test_flight_is_ballistic(run_pat):
    p = run_pat
    fl = p.phase == FLIGHT
    runs = _runs(fl)
    # n_steps = 6 supports -> 5 flights of 0.06 s (12 samples each)
    assert len(runs) == 5
    assert all(e - s + 1 == 12 for s, e in runs)
    for s, e in runs:
        z = p.com[s : e + 1, 2]
        zdd = np.diff(z, 2) / p.dt**2
        # closed-form parabola: the second difference is exact up to rounding of z ~ 0.6 m,
        # 1e-16 * 0.6 / dt^2 ~ 3e-12 m/s^2; 1e-7 leaves room for the summation of terms
        assert np.max(np.abs(zdd + G)) < 1e-7
        # horizontal velocity constant in flight (no horizontal force): same tolerance class
        assert np.ptp(p.com_vel[s : e + 1, :2], axis=0).max() < 1e-12
    # flight phases have zero designed force and moment on both feet, exactly
    assert np.all(p.f_d[fl] == 0.0) and np.all(p.tau_d[fl] == 0.0)
    assert not p.contact[fl].any()


def test_designed_force_integrates_to_momentum_change(run_pat, step_pat):
    for p in (run_pat, step_pat):
        m = p.params.mass
        f = p.total_force() - np.array([0.0, 0.0, m * G])
        # trapezoidal impulse per sample vs the change of the pattern's momentum m v
        imp = 0.5 * (f[1:] + f[:-1]) * p.dt
        dP = m * np.diff(p.com_vel, axis=0)
        # The trapezoid rule errs by dt^3 |f''| / 12 per sample (and the sign of that error is
        # the same over a sine support, ~0.025 N s per support: 2.3e-4 of its 110 N s bump).
        # Bound each sample by that, with f'' from the pattern's own second differences (x1.5
        # for the finite-difference estimate) plus 1e-6 N s for the RK4 fine-grid solution.
        fdd = np.abs(np.diff(f, 2, axis=0)) / p.dt**2
        fdd = np.vstack([fdd[:1], np.maximum(fdd[1:], fdd[:-1]), fdd[-1:]])
        bound = 1.5 * p.dt**3 * fdd / 12 + 1e-6
        assert np.all(np.abs(imp - dP) <= bound)
        assert np.all(np.abs(imp.sum(axis=0) - dP.sum(axis=0)) <= bound.sum(axis=0))
        # and the momentum change of a support is the impulse to 1e-3 (not a tautology: a wrong
        # sine amplitude A or a mismatched first support would miss by whole N s)
        assert np.max(np.abs(imp.sum(axis=0) - dP.sum(axis=0))) < 1e-3 * np.abs(imp).sum()


def test_vertical_impulse_balances_gravity_over_a_cycle(run_pat):
    p = run_pat
    prm = p.params
    # one periodic cycle: support 2 (touchdown) to support 3 (touchdown)
    t_a, t_b = p.touchdowns[0][0], p.touchdowns[1][0]
    ia, ib = int(round(t_a / p.dt)), int(round(t_b / p.dt))
    assert ib - ia == round(prm.cycle / p.dt)
    # periodic: the vertical velocity and height return (closed form, rounding only)
    assert abs(p.com_vel[ib, 2] - p.com_vel[ia, 2]) < 1e-9
    assert abs(p.com[ib, 2] - p.com[ia, 2]) < 1e-9
    # touchdown speed is -g T_f / 2 (symmetric ballistic flight)
    assert p.com_vel[ia, 2] == pytest.approx(-G * prm.t_flight / 2, abs=1e-12)
    # the designed speed: footholds advance by v (T_s + T_f) per step
    assert p.extras["step_length_m"] == pytest.approx(0.25 * 0.36, abs=1e-12)
    # periodic horizontal velocity (RK4 on a 0.625 ms grid: 1e-9 m/s)
    assert np.max(np.abs(p.com_vel[ib, :1] - p.com_vel[ia, :1])) < 1e-7


def test_zero_moment_about_com(run_pat, step_pat):
    """The designed wrench has zero moment about the CoM: the model's angular momentum about
    the CoM stays zero (seed 001: angular momentum kept near zero)."""
    for p in (run_pat, step_pat):
        tot = np.zeros((len(p), 3))
        for k in range(2):
            r = p.foot_pos[:, k] - p.com
            tot += np.cross(r, p.f_d[:, k]) + p.tau_d[:, k]
        # moments of ~600 N at ~0.6 m lever: rounding 1e-13; 1e-9 N m is still "exactly"
        assert np.max(np.abs(tot)) < 1e-9


def test_contact_forces_are_feasible(run_pat, step_pat):
    for p in (run_pat, step_pat):
        fz = p.f_d[:, :, 2]
        assert fz.min() >= -1e-9  # the ground only pushes
        # ZMP on the sole centre in single support (tau = 0 about it)
        single = p.contact.sum(axis=1) == 1
        assert np.max(np.abs(p.tau_d[single][:, :, :2])) < 1e-9
        # in double support the designed CoP of each foot stays on its sole (HRP-2LR sole
        # 0.17 m x 0.11 m, seed 001 Table I / docs/robots.md)
        dbl = p.contact.all(axis=1) & (fz.min(axis=1) > 1.0)
        for k in range(2):
            cop_x = -p.tau_d[dbl, k, 1] / fz[dbl, k]
            cop_y = p.tau_d[dbl, k, 0] / fz[dbl, k]
            assert np.max(np.abs(cop_x)) < 0.085 and np.max(np.abs(cop_y)) < 0.055
    # stepping in place: always in contact, no flight, peak ~500 N (seed 001 Fig. 13); ours is
    # the base b plus the sine bump A of the support phase, (b + A) m g (1.53 m g = 465 N for b = 0.4)
    fz = step_pat.f_d[:, :, 2].sum(axis=1)
    assert not (step_pat.phase == FLIGHT).any()
    assert fz.min() > 0.3 * step_pat.params.mass * G
    prm = step_pat.params
    # sampled at dt = 5 ms the sine's peak is hit within cos(pi dt / T_s) ~ 0.3 %: 1 % tolerance
    assert fz.max() == pytest.approx((prm.base_ratio + prm.bump_ratio) * prm.mass * G, rel=1e-2)
    assert np.ptp(step_pat.com[:, 0]) == 0.0


def test_start_zmp_keeps_a_margin_inside_the_support_polygon(run_pat, step_pat):
    """The start double support launches the CoM into the periodic gait. Its designed ZMP must
    stay well inside the feet: with the former two-basis solution it reached 2 mm from the
    outer edge of the right sole when stepping in place (the simulated robot then tipped over
    that edge even open loop, docs/running.md). Bound: 2.5 cm from the outer sole edges
    (HRP-2LR sole 0.11 m wide at feet +-0.06 m -> edges at +-0.115 m; seen ~3.4 cm)."""
    for p in (run_pat, step_pat):
        prm = p.params
        i0 = int(round(prm.t_stand / prm.dt))
        i1 = i0 + int(np.flatnonzero(p.phase[i0:] != PHASE_CODES.index(RunPhase.DOUBLE))[0])
        y = p.zmp[i0:i1, 1]
        edge = prm.step_width / 2 + 0.055
        assert np.all(np.abs(y) < edge - 0.025)


def test_continuity(run_pat):
    p = run_pat
    # CoM position/velocity continuous: per-sample change bounded by v dt and a dt
    # (|v| < 0.6 m/s, |a| < 15 m/s^2 with margins)
    assert np.abs(np.diff(p.com, axis=0)).max() < 0.6 * p.dt
    assert np.abs(np.diff(p.com_vel, axis=0)).max() < 15.0 * p.dt
    # feet: the support foot does not move; swing feet continuous
    for k in range(2):
        c = p.contact[:, k]
        both = c[1:] & c[:-1]
        assert np.abs(np.diff(p.foot_pos[:, k], axis=0)[both]).max() == 0.0
    # a quintic swing peaks at 1.875 d / T: the first right swing moves 0.29 m (0.2 m stagger +
    # one step) in 0.36 s -> 1.51 m/s; no sample may jump more than 2 m/s x dt
    assert np.abs(np.diff(p.foot_pos, axis=0)).max() < 2.0 * p.dt


def test_ik_round_trip(run_pat):
    geom = LegGeometry.hrp2lr()
    p = run_pat
    q = p.solve_ik(geom, body_offset=(0.02, 0.0, -0.017))
    eye = np.eye(3)
    for i in range(0, len(p), 7):
        pl, rl, pr, rr = feet_fk(geom, p.body_pos[i], eye, q[i])
        # analytic IK/FK are exact to rounding (docs/kinematics_patterns.md: <= 1e-9)
        assert np.max(np.abs(pl - p.foot_pos[i, FEET.index("left")])) < 1e-9
        assert np.max(np.abs(pr - p.foot_pos[i, FEET.index("right")])) < 1e-9
        assert np.max(np.abs(rl - eye)) < 1e-9 and np.max(np.abs(rr - eye)) < 1e-9


def test_parameter_checks():
    with pytest.raises(ParameterError, match="t_flight, t_double"):
        RunningPatternParams(t_flight=0.06, t_double=0.06)
    with pytest.raises(ParameterError, match="multiple of dt"):
        RunningPatternParams(t_support=0.303)
    with pytest.raises(ParameterError, match="speed"):
        RunningPatternParams(speed=-0.1)


# ----------------------------------------------------------------- whole-body momentum
def _hrp2lr_mass_model():
    from bipedlab.controllers import mass_model
    from bipedlab.robots import get_robot

    robot = get_robot("hrp2lr")
    return robot, mass_model(robot)


def test_whole_body_momentum_of_rigid_motions():
    """Locked joints: a translation has L = 0 and P = m v; a rotation about the CoM at rate w
    has L = I_c w (rigid-body mechanics). Central differences of a uniform translation are
    exact; of a rotation at 0.5 rad/s sampled every 1 ms their relative error is
    (w dt)^2 / 6 ~ 4e-8, so 1e-6 relative is a safe bound."""
    from bipedlab.patterns.running import whole_body_momentum

    robot, mm = _hrp2lr_mass_model()
    assert mm.mass == pytest.approx(robot.mass, rel=1e-12)
    q = np.tile(robot.standing_joint_angles(), (41, 1))
    dt = 1e-3
    t = np.arange(41) * dt
    v = np.array([0.3, -0.1, 0.2])
    com, p, ang, _ = whole_body_momentum(mm, robot.leg, t[:, None] * v, np.zeros((41, 3)), q, dt)
    assert np.allclose(p, robot.mass * v, rtol=1e-12, atol=1e-9)
    assert np.abs(ang).max() < 1e-9
    # rotation about the CoM: body origin chosen so the CoM stays put while pitching
    c0 = com[0]
    rpy = np.zeros((41, 3))
    rpy[:, 1] = 0.5 * t
    rpy[:, 0] = -0.2 * t
    from bipedlab.kinematics import rpy_to_matrix

    body = np.array([-(rpy_to_matrix(*r) @ c0) for r in rpy])
    com, _, ang, i_c = whole_body_momentum(mm, robot.leg, body, rpy, q, dt)
    assert np.abs(com - com[0]).max() < 1e-12
    k = 20
    r = rpy_to_matrix(*rpy[k])
    w_body = np.array([-0.2, 0.0, 0.0]) + rpy_to_matrix(-0.2 * t[k], 0, 0).T @ [0, 0.5, 0]
    w = r @ w_body
    assert np.allclose(ang[k], i_c[k] @ w, rtol=1e-6, atol=1e-9)


def test_whole_body_com_equals_the_simulator_helper():
    """The pattern's mass model gives the same CoM as bipedlab.robots.com_in_body (itself tested
    equal to MuJoCo's to 1e-9 m), to rounding."""
    from bipedlab.patterns.running import whole_body_momentum
    from bipedlab.robots import com_in_body

    robot, mm = _hrp2lr_mass_model()
    rng = np.random.default_rng(3)
    q = robot.standing_joint_angles() + 0.2 * rng.standard_normal((5, 12))
    com, _, _, _ = whole_body_momentum(mm, robot.leg, np.zeros((5, 3)), np.zeros((5, 3)), q, 0.01)
    assert np.abs(com - com_in_body(robot, q)).max() < 1e-12


def test_momentum_compensated_pattern_keeps_centroidal_momentum_small():
    """solve_ik with the multibody model: the whole-body CoM follows the designed CoM and the
    roll/pitch centroidal angular momentum of the IK'd motion is cut from the uncompensated
    pattern's (seen, 24 supports: |L_y| 2.28 -> 0.35, |L_x| 0.60 -> 0.18 kg m^2/s after 4
    iterations). Bounds: CoM within 0.1 mm (seen 3e-6 m; the fixed point converges
    geometrically), |L_x|, |L_y| below 0.5 kg m^2/s, which is a ZMP shift |dL/dt| / f_z below
    1 cm in mid support (seen 0.9 cm; 3.5 cm uncompensated), and at most a third of the
    uncompensated peak."""
    from bipedlab.patterns.running import whole_body_momentum

    robot, mm = _hrp2lr_mass_model()
    prm = RunningPatternParams.from_seed001(n_steps=6, mass=robot.mass)
    plain = running_pattern(prm)
    plain.solve_ik(robot.leg, mass_model=mm, momentum_iterations=0, iterations=5)
    comp = running_pattern(prm)
    comp.solve_ik(robot.leg, mass_model=mm, momentum_iterations=4, iterations=5)
    com, _, ang, _ = whole_body_momentum(
        mm, robot.leg, comp.body_pos, comp.body_rpy, comp.q, prm.dt
    )
    assert np.abs(com - comp.com).max() < 1e-4
    l0 = np.abs(plain.extras["L"][:, :2]).max(axis=0)
    l1 = np.abs(ang[:, :2]).max(axis=0)
    assert np.all(l1 < 0.5)
    assert np.all(l1 < l0 / 3)
    # the designed attitude is what the IK used, and its rate is in the body frame
    assert np.abs(comp.body_rpy[:, 2]).max() == 0.0
    assert np.abs(np.degrees(comp.body_rpy[:, :2])).max() < 15.0


def test_regenerated_com_starts_at_the_measured_state_and_is_ballistic_in_flight(run_pat):
    """Online re-planning (docs/running.md, beyond the paper): from a measured state 4 samples
    after a touchdown the CoM starts exactly there, rejoins the pattern at lift-off with equal
    position, velocity and acceleration, and the following flight is ballistic."""
    p = run_pat
    td = [i for i in range(1, len(p)) if p.phase[i - 1] == FLIGHT and p.phase[i] != FLIGHT]
    i0 = td[1] + 4
    d0, dv0 = np.array([0.02, -0.01, 0.005]), np.array([0.1, -0.05, 0.02])
    r = regenerate_com(p, i0, p.com[i0] + d0, p.com_vel[i0] + dv0)
    # the initial state is imposed, not approximated: exact to rounding
    np.testing.assert_allclose(r.com[0], p.com[i0] + d0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.com_vel[0], p.com_vel[i0] + dv0, rtol=0, atol=1e-12)
    # lift-off is the first flight sample after the support; the plan ends before the next
    # support
    assert p.phase[r.lift_off] == FLIGHT and (p.phase[i0 : r.lift_off] != FLIGHT).all()
    assert p.phase[r.end] == FLIGHT and p.phase[r.end + 1] != FLIGHT
    k = r.lift_off - i0
    # from lift-off the pattern again: the quintic offset and its two derivatives vanish at
    # s = 1 (1e-12 m, 1e-10 m/s, 1e-9 m/s^2: rounding of terms <= 0.02 m, / T, / T^2)
    np.testing.assert_allclose(r.offset[k:], 0.0, atol=1e-12)
    np.testing.assert_allclose(r.com_vel[k:], p.com_vel[r.lift_off : r.end + 1], atol=1e-10)
    np.testing.assert_allclose(r.com_acc[k:], p.com_acc[r.lift_off : r.end + 1], atol=1e-9)
    # ballistic flight: z'' = -g and x'' = y'' = 0 by second differences of the re-planned
    # samples (exact for the parabola; 1e-7 m/s^2 as the pattern's own flight test)
    fl = r.com[k:]
    assert len(fl) >= 3
    d2 = np.diff(fl, 2, axis=0) / p.dt**2
    np.testing.assert_allclose(d2[:, 2], -G, atol=1e-7)
    np.testing.assert_allclose(d2[:, :2], 0.0, atol=1e-7)
    np.testing.assert_allclose(r.force[k:], 0.0, atol=1e-6)  # no ground force in flight
    # in support the needed force is m (g + z'') of the re-planned CoM, not the pattern's
    m = p.params.mass
    np.testing.assert_allclose(r.force[:, 2], m * (G + r.com_acc[:, 2]), rtol=1e-12)
    # velocity and acceleration are the derivatives of the offset: central differences agree
    # within their O(dt^2) error dt^2/6 max|d'''| (and dt^2/6 max|d''''|); for the quintic
    # bases |h0'''| <= 60, |h1'''| <= 36, |h0''''| <= 360, |h1''''| <= 192 on [0, 1], with
    # d = d0 h0 + dv0 T h1 and s = t / T
    big_t = k * p.dt
    jerk = (60 * np.abs(d0) + 36 * np.abs(dv0) * big_t) / big_t**3
    snap = (360 * np.abs(d0) + 192 * np.abs(dv0) * big_t) / big_t**4
    off_v = r.com_vel - p.com_vel[i0 : r.end + 1]
    off_a = r.com_acc - p.com_acc[i0 : r.end + 1]
    for ax in range(3):
        np.testing.assert_allclose(
            np.gradient(r.offset[: k + 1, ax], p.dt)[1:-1],
            off_v[1:k, ax],
            rtol=0,
            atol=p.dt**2 / 6 * jerk[ax],
        )
        np.testing.assert_allclose(
            np.gradient(off_v[: k + 1, ax], p.dt)[1:-1],
            off_a[1:k, ax],
            rtol=0,
            atol=p.dt**2 / 6 * snap[ax],
        )


def test_regenerate_com_rejects_a_start_outside_a_support(run_pat):
    p = run_pat
    i_fl = int(np.flatnonzero(p.phase == FLIGHT)[0])
    with pytest.raises(ParameterError, match="start"):
        regenerate_com(p, i_fl, p.com[i_fl], p.com_vel[i_fl])
    with pytest.raises(ParameterError, match="start"):
        regenerate_com(p, len(p), p.com[0], p.com_vel[0])
    i_td = int(np.flatnonzero(p.phase == FLIGHT)[-1]) + 1
    with pytest.raises(ParameterError, match="com0"):
        regenerate_com(p, i_td, [0.0, np.nan, 0.0], p.com_vel[i_td])
