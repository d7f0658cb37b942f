"""The running experiment (seed 001) end to end, shortened for CI.

With the attitude-filter fix (docs/running.md, third follow-up) the full closed loop runs 24
supports without falling (noise seeds 0-9). What the quick run (8 supports, default realism)
asserts: one flight per step in the open loop, most steps in the closed loop, no fall while
running, the closed loop's running-window bounds (pitch, roll, LIP, yaw; fourth round, issue
12); stepping in place stays within the seed's posture bounds.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("mujoco")

from bipedlab.experiments._running_realism import RunningRealism  # noqa: E402
from bipedlab.experiments._running_trial import TASK_METRICS, run_trial, running_trial  # noqa: E402
from bipedlab.experiments.running import GAINS, run, speed_config, speed_curve  # noqa: E402
from bipedlab.patterns.running import RunningPatternParams  # noqa: E402

KEYS = (
    "fell",
    "time_to_fall_s",
    "steps",
    "speed_mps",
    "flight_time_s_mean",
    "max_pitch_error_deg",
    "max_roll_error_deg",
    "max_lip_error_m",
    "impact_peak_N",
    "impact_peak_over_weight",
)


#: second-pass keys every variant carries (docs/running.md, "Second pass: definitions")
SECOND_PASS = (
    "airborne_phases_per_step",
    "flight_time_s_median",
    "impact_peak_N_median",
    "yaw_drift_deg",
    "lateral_drift_m",
    "one_flight_fraction",
    "fall_part",
    "running_window_s",
    "start",
    "stop",
)


def sim(r: dict) -> dict:
    """A :func:`running_trial` result's metrics without the wall-clock time (what two runs of
    the same simulation share)."""
    return {k: r["metrics"][k] for k in TASK_METRICS if k != "wall_time_s"}


def test_quick_reproduction_writes_metrics(tmp_path):
    s = run(tmp_path, quick=True)
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["seeds"] == [0, 1]
    for key in ("open_loop", "closed_loop"):
        assert set(KEYS) <= set(m[key])
        assert set(SECOND_PASS) <= set(m[key])
        for k in ("max_pitch_error_deg", "max_roll_error_deg", "max_lip_error_m", "speed_mps"):
            assert {f"{k}_median", f"{k}_iqr", f"{k}_worst", f"{k}_n"} <= set(m[key]), k
        # a fall has a time, no fall has null
        assert (m[key]["time_to_fall_s"] is None) == (not m[key]["fell"])
    # The running window (first to last designed flight, half a support either side) by the
    # pattern clock: the quick pattern's first flight starts 1.4 s into the pattern (0.5 s
    # stand, 0.6 s start double support, 0.3 s first support), so the window opens at
    # 1.4 - 0.15 = 1.25 s for every variant that runs (the clock is only held in flights);
    # start and stop are the record before and after it.
    for key in ("open_loop", "closed_loop"):
        d = m[key]
        w0, w1 = d["running_window_s"]
        assert w0 == pytest.approx(1.25, abs=1e-9)
        assert w0 < w1 <= d["sim_time_s"] + 0.005
        assert d["start"]["duration_s"] == pytest.approx(w0, abs=1e-9)
        assert d["start"]["duration_s"] + (w1 - w0) + d["stop"]["duration_s"] == pytest.approx(
            d["sim_time_s"] + 0.005, abs=1e-6
        )
    # The open loop of the second-pass design makes exactly one flight per designed flight and
    # no airborne phase >= 30 ms inside a support (seen: 7 of 7 steps, both seeds; the open
    # loop plays the pattern clock without holds, its flights are longer, ~0.1 s).
    ol = m["open_loop"]
    assert ol["one_flight_fraction_pooled"] == 1.0
    assert ol["extra_airborne_30ms_steps"] == 0
    assert ol["airborne_phases_per_step_median"] == 1.0
    # The closed loop (eleventh round: the fourth round's loop, i.e. the third round's heading
    # control, 5 ms lead and posture-only flight hold plus the LIP loop's 0.2 Hz integral,
    # and the 3 mm landing-foot clearance): no fall while running on these seeds (seen 0 of 2)
    # and one flight in every step (seen 14 of 14; the fourth round's loop 12 of 14; the bound
    # 0.95 fails on one lost step; the first pass had 0.04-0.07: a double hop in ~22 of 23
    # supports; the 95 % is judged on the 10-seed slow test).
    cl = m["closed_loop"]
    assert cl["falls_while_running"] == 0
    assert cl["one_flight_fraction_pooled"] >= 0.95
    # The running-window bounds of the quick run (8 supports, seeds 0 and 1), as seen with
    # the margins stated (eleventh round, MuJoCo 4.0.1; on the sixth session's machine the
    # fourth round's loop gave the fifth session's quick-run values: pitch 4.49 / 3.99 deg,
    # 12 of 14): median max pitch error seen 5.48 deg (seed 0: 6.15 deg, at t = 3.73 s, the
    # window's last half support, the one before the stop; seed 1: 4.82; the fourth round's
    # loop 4.24): bound 6.0 deg, 0.52 deg above it (10-seed interquartile widths seen:
    # 0.3-0.8 deg); the 5 deg is judged on the 10-seed slow
    # test (seen 4.67 there); worst roll seen 1.23 deg (seed 001's 3 deg); median LIP error
    # seen 3.7 cm (bound 4.5 cm: the 10-seed interquartile width above it; the fourth round's
    # loop saw 3.9 cm); worst max |yaw| seen 8.31 deg (bound 12 deg; the heading's 10 deg is
    # judged on the 10-seed median). The second-pass loop had 6.4 deg / 6.1 cm on 10 seeds,
    # the first pass 21 deg roll excursions.
    assert cl["max_pitch_error_deg_median"] < 6.0
    assert cl["max_roll_error_deg_worst"] < 3.0
    assert cl["max_lip_error_m_median"] < 0.045
    assert cl["yaw_max_abs_deg_worst"] < 12.0
    # stepping in place under the stabiliser: seed 001 Fig. 11 bounds roll 3 deg, pitch 5 deg
    # (seen worst over 10 seeds 1.5 / 3.1 deg with noise, lag and model errors), no fall
    st = m["stepping_in_place"]
    assert st["falls"] == 0
    assert st["max_roll_error_deg_worst"] < 3.0 and st["max_pitch_error_deg_worst"] < 5.0
    for f in s["figures"]:
        assert (tmp_path / f).stat().st_size > 0
    # The sweep task is the experiment's closed loop: same pattern, stabiliser flags and
    # controller (closed_loop_settings) and noise seed; the simulation is deterministic, so
    # every metric but the wall time is equal exactly (JSON round-trips floats exactly). The
    # task seed (12345) is unused when noise_seed is given.
    tr = running_trial({"speed": 0.25, "n_steps": 8, "noise_seed": 0}, 12345)
    assert tr["status"] == ("fell" if cl["fell"] else "ok")
    for k in TASK_METRICS:
        if k != "wall_time_s":
            assert tr["metrics"][k] == cl[k], k


def test_stabiliser_holds_standing_posture():
    """In the ideal simulation (no lag, no noise, exact model) the full stabiliser with the
    experiment's gains keeps the robot standing for the pattern's first second, quietly: the
    load moves between the feet by at most ~0.07 of the weight (seen 0.068 w; 0.28 w before the
    attitude filter's priors and the settling stand were fixed) and the estimated tilt stays
    below ~0.2 deg (seen 0.10 / 0.21 deg; 4.7 deg before), docs/running.md."""
    pp = RunningPatternParams.from_seed001(n_steps=3, t_stand=1.0)
    r = run_trial(pp, RunningRealism.ideal(), flags=dict(GAINS), max_time_s=1.0)
    assert not r.metrics["fell"]
    fz = r.series["fz"][50:]  # after 0.25 s
    w = 31.0 * 9.81
    # bound 0.12 w: above the 0.068 w seen, far below the 0.28 w of the former oscillation
    assert np.all(np.abs(fz - w / 2) < 0.12 * w)
    rp = np.degrees(np.abs(r.series["rp"]).max(axis=0))
    # 1 deg: 5x the tilt seen, a third of seed 001's roll bound (3 deg)
    assert rp[0] < 1.0 and rp[1] < 1.0


def test_design_relative_absorber_matches_the_seed_at_the_weight():
    """DesignRelativeAbsorber feeds eq. (32) with f_z - f_z^d + m g: where the design is the
    weight it is the seed's absorber exactly; a measured force equal to a design of 573 N
    (the pattern's peak, above the seed's 410 N) leaves it inactive, 150 N above it lifts the
    feet at v_a."""
    from bipedlab.control.impact import ImpactAbsorber, ImpactAbsorberParams
    from bipedlab.controllers import DesignRelativeAbsorber

    prm = ImpactAbsorberParams.from_paper(dt=0.005)
    w = 31.0 * 9.81
    a, ref = DesignRelativeAbsorber(ImpactAbsorber(prm), w), ImpactAbsorber(prm)
    for f in (100.0, 300.0, 420.0, 800.0, 405.0, 200.0):  # both sides of the 400/410 N band
        a.set_design(w)
        # exactly the seed's when f_z^d = m g (same arithmetic)
        assert a.step_feet(np.array([f / 2, f / 2]), np.zeros(2))[0] == ref.step(f)
    a.reset()
    a.set_design(573.0)
    assert a.step_feet(np.array([573.0, 0.0]), np.zeros(2))[0] == 0.0
    a.set_design(573.0)
    dz = a.step_feet(np.array([573.0 + 150.0, 0.0]), np.zeros(2))[0]
    # sigma = 1 over the tick: dz = v_a dt exactly (damping_step with sigma held)
    assert dz == pytest.approx(prm.v_a_mps * prm.dt, rel=1e-12)


def test_touchdown_event_holds_the_flight_until_contact():
    """The pattern clock holds at a flight's last sample while the landing foot measures no
    contact (at most max_hold_s), and jumps to the touchdown sample on early contact."""
    from bipedlab.controllers import CONTACT_FRACTION, RunningController, build_pattern
    from bipedlab.robots import get_robot

    robot = get_robot("hrp2lr")
    pat = build_pattern(RunningPatternParams.from_seed001(n_steps=3), robot)
    ctrl = RunningController(robot, pat, None, touchdown_event=True, max_hold_s=0.05)
    fl = np.flatnonzero(pat.phase == 3)  # FLIGHT code
    first, last = (
        int(fl[0]),
        int(fl[np.flatnonzero(np.diff(fl) > 1)[0]] if np.any(np.diff(fl) > 1) else fl[-1]),
    )
    td = last + 1
    land = int(np.flatnonzero(pat.contact[td])[0])
    thr = CONTACT_FRACTION * pat.params.mass * 9.81
    air, touch = np.zeros(2), np.zeros(2)
    touch[land] = thr + 1.0
    ctrl.k = first
    seen = [ctrl._clock(air) for _ in range(td - first + 10)]
    # plays the flight, then holds its last sample for 0.05 s / 5 ms = 10 ticks, then goes on
    assert seen[: td - first] == list(range(first, td))
    assert seen[td - first : td - first + 10] == [last] * 10
    ctrl.k = first
    assert ctrl._clock(touch) == td  # early contact ends the flight


def test_support_wait_holds_early_support_until_the_landing_foot_is_loaded():
    """Sixth round's support wait: in the first support_wait_s of a support after a flight the
    clock holds while the landing foot measures no contact (at most max_hold_s), goes on as soon
    as it does, and later in the support (and with the wait off) it never holds."""
    from bipedlab._errors import ParameterError
    from bipedlab.controllers import CONTACT_FRACTION, RunningController, build_pattern
    from bipedlab.robots import get_robot

    robot = get_robot("hrp2lr")
    pat = build_pattern(RunningPatternParams.from_seed001(n_steps=3), robot)
    fl = pat.phase == 3  # FLIGHT code
    td = int(np.flatnonzero(fl[:-1] & ~fl[1:])[0]) + 1  # first sample after the first flight
    land = int(np.flatnonzero(pat.contact[td])[0])
    thr = CONTACT_FRACTION * pat.params.mass * 9.81
    air, loaded = np.zeros(2), np.zeros(2)
    loaded[land] = thr + 1.0
    ctrl = RunningController(robot, pat, None, support_wait_s=0.02, max_hold_s=0.05)
    # at the first support sample with the landing foot unloaded: 0.05 s / 5 ms = 10 held ticks
    ctrl.k = td
    assert [ctrl._clock(air) for _ in range(12)] == [td] * 11 + [td + 1]
    ctrl.k = td
    assert ctrl._clock(loaded) == td and ctrl.k == td + 1  # loaded: no hold
    # 0.02 s = 4 samples of wait: from td + 4 on the unloaded foot does not hold the clock
    ctrl.k = td + 3
    assert [ctrl._clock(air) for _ in range(3)] == [td + 3, td + 3, td + 3]
    ctrl.k = td + 4
    assert [ctrl._clock(air) for _ in range(3)] == [td + 4, td + 5, td + 6]
    off = RunningController(robot, pat, None)
    off.k = td
    assert [off._clock(air) for _ in range(3)] == [td, td + 1, td + 2]
    with pytest.raises(ParameterError, match="support_wait_s"):
        RunningController(robot, pat, None, support_wait_s=0.5)
    # after contact only (seventh round): an unloaded landing foot that has not touched yet is
    # not waited for; once it has, it is (within the window), and a new support starts afresh
    after = RunningController(
        robot, pat, None, support_wait_s=0.02, max_hold_s=0.05, support_wait_after_contact=True
    )
    after.k = td
    assert [after._clock(air) for _ in range(2)] == [td, td + 1]
    assert after._clock(loaded) == td + 2
    assert [after._clock(air) for _ in range(3)] == [td + 3, td + 3, td + 3]
    after.reset()
    after.k = td + 1
    assert [after._clock(air) for _ in range(2)] == [td + 1, td + 2]


def test_support_force_tracking_reaches_the_run():
    """RunningController(support_force_hz=...) (eighth round) and support_wait_s (sixth round),
    both off by default, change the closed-loop run (3 supports, noise seed 0); the range of
    support_force_hz is checked."""
    short = {"speed": 0.25, "n_steps": 3, "noise_seed": 0}

    base = sim(running_trial(short, 0))
    assert sim(running_trial(dict(short, support_force_hz=0.0), 0)) == base
    assert sim(running_trial(dict(short, support_force_hz=4.0), 0)) != base
    # the support wait (sixth round) reaches the run too
    assert sim(running_trial(dict(short, support_wait_s=0.06), 0)) != base
    from bipedlab._errors import ParameterError

    with pytest.raises(ParameterError, match="support_force_hz"):
        running_trial(dict(short, support_force_hz=-1.0), 0)


def test_landing_clearance_profile_and_that_it_reaches_the_run():
    """RunningController(landing_clearance_m=c) (eleventh round, docs/running.md): per flight
    the landing foot's sole is raised by c (1 - cos(pi s)) / 2 (s = fraction of the flight
    done: exactly c at the flight's last sample and at the touchdown sample), given back as
    c (1 + cos(pi s)) / 2 over the release time, zero elsewhere and on the other foot; the
    per-tick change is at most c pi / (2 n) for n samples of a ramp (a smooth profile, no step
    of the sole reference). The experiment's closed loop has c = 3 mm; c = 0 changes the
    closed-loop run (3 supports, noise seed 0); the ranges are checked."""
    from bipedlab._errors import ParameterError
    from bipedlab.controllers import RunningController
    from bipedlab.experiments._running_realism import sim_robot
    from bipedlab.experiments._running_trial import _pattern, closed_loop_settings
    from bipedlab.experiments.running import experiment_pattern

    real = RunningRealism(seed=0)
    robot = sim_robot(real)
    pat = _pattern(experiment_pattern(speed=0.25, n_steps=3), real, 0)
    c, release = 0.003, 0.06
    ctrl = RunningController(
        robot, pat, None, landing_clearance_m=c, landing_clearance_release_s=release
    )
    z = ctrl._clearance
    assert z is not None and z.shape == (len(pat), 2)
    n_rel = round(release / pat.dt)
    flights = [
        (k0, k1)
        for k0, k1 in zip(
            np.flatnonzero(np.diff(np.r_[0, (ctrl._td >= 0).astype(int)]) == 1),
            np.flatnonzero(np.diff(np.r_[(ctrl._td >= 0).astype(int), 0]) == -1) + 1,
            strict=True,
        )
    ]
    assert len(flights) == 2  # 3 supports, 2 flights
    covered = np.zeros(len(pat), dtype=bool)
    for k0, k1 in flights:
        foot = int(ctrl._land[k0])
        other = 1 - foot
        assert z[k1 - 1, foot] == pytest.approx(c, abs=1e-15)
        assert z[k1, foot] == pytest.approx(c, abs=1e-15)
        assert z[k1 + n_rel, foot] == 0.0 or k1 + n_rel >= len(pat)
        assert z[k0 - 1, foot] == 0.0
        assert np.all(z[k0 - 1 : k1 + n_rel + 1, other] == 0.0)
        steps = np.abs(np.diff(z[k0 - 1 : k1 + n_rel + 1, foot]))
        assert steps.max() <= c * np.pi / (2 * min(k1 - k0, n_rel)) + 1e-15
        covered[k0 - 1 : k1 + n_rel + 1] = True
    assert np.all(z[~covered] == 0.0)
    assert RunningController(robot, pat, None)._clearance is None  # off by default
    _, ctrl_kw = closed_loop_settings(robot, pat)
    assert ctrl_kw["landing_clearance_m"] == 0.003
    short = {"speed": 0.25, "n_steps": 3, "noise_seed": 0}

    base = sim(running_trial(short, 0))
    assert sim(running_trial(dict(short, landing_clearance_m=0.003), 0)) == base
    assert sim(running_trial(dict(short, landing_clearance_m=0.0), 0)) != base
    with pytest.raises(ParameterError, match="landing_clearance_m"):
        running_trial(dict(short, landing_clearance_m=0.05), 0)
    with pytest.raises(ParameterError, match="landing_clearance_release_s"):
        RunningController(robot, pat, None, landing_clearance_m=c, landing_clearance_release_s=0.0)


def test_speed_sweep_example_is_the_experiments_design():
    """examples/running_speed.toml holds exactly the design speed_curve runs."""
    from pathlib import Path

    from bipedlab.sweep import load_sweep_config, parse_sweep_config

    path = Path(__file__).resolve().parents[2] / "examples" / "running_speed.toml"
    a, b = load_sweep_config(path), parse_sweep_config(speed_config())
    assert (a.name, a.task, a.seed, a.repeats, a.fixed, a.design) == (
        b.name,
        b.task,
        b.seed,
        b.repeats,
        b.fixed,
        b.design,
    )


def test_running_trial_seed_handling_and_errors():
    """Without noise_seed the task seed (mod 2**31) seeds the sensor noise; unknown names and a
    missing speed are ParameterErrors (cheap: they fail before simulating)."""
    from bipedlab._errors import ParameterError

    with pytest.raises(ParameterError, match="speed"):
        running_trial({"n_steps": 3}, 0)
    with pytest.raises(ParameterError, match="spede"):
        running_trial({"speed": 0.25, "spede": 1.0}, 0)
    with pytest.raises(ParameterError, match="noise_seed"):
        running_trial({"speed": 0.25, "noise_seed": 1.5}, 0)
    short = {"speed": 0.25, "n_steps": 3}

    a = running_trial(short, 2**31 + 3)
    b = running_trial(dict(short, noise_seed=3), 0)
    c = running_trial(dict(short, noise_seed=4), 0)
    assert a["metrics"]["noise_seed"] == 3
    # same noise seed -> the same run (deterministic); another seed -> other noise, which
    # changes the continuous metrics (impact peak, errors; seen different)
    assert sim(a) == sim(b)
    assert sim(c) != sim(b)


def test_running_trial_reaches_every_controller_parameter():
    """Stabiliser gains and flags and the RunningController keywords are sweep parameters under
    their own names (issue 9): the closed loop's defaults given explicitly are the default run
    (bit-equal metrics); a changed gain changes the run; bad values are rejected by the owner
    naming the field."""
    from bipedlab._errors import ParameterError
    from bipedlab.experiments._running_trial import GAINS

    short = {"speed": 0.25, "n_steps": 3, "noise_seed": 0}
    explicit = dict(short, touchdown_event=False, design_relative_impact=False, **GAINS)
    a = running_trial(short, 0)
    assert sim(running_trial(explicit, 0)) == sim(a)
    assert sim(running_trial(dict(short, posture_hz=1.0), 0)) != sim(a)
    with pytest.raises(ParameterError, match="max_hold_s"):
        running_trial(dict(short, max_hold_s=-1.0), 0)
    with pytest.raises(ParameterError, match="lip_on"):
        running_trial(dict(short, lip_on=1), 0)
    with pytest.raises(ParameterError, match="lip_hz"):
        running_trial(dict(short, closed_loop=False, lip_hz=1.0), 0)


def test_speed_curve_smoke(tmp_path):
    """The speed sweep end to end on the sweep engine (2 speeds x 1 seed, 3 supports): rows are
    recorded, the table and the figure are written, and a second call resumes (runs nothing).
    Not a physics check: 3 supports are too short to say anything about stability."""
    r = speed_curve(tmp_path, quick=True, workers=1)
    assert [row["designed_speed_mps"] for row in r["table"]] == [0.15, 0.25]
    assert all(row["trials"] == 1 and row["errors"] == 0 for row in r["table"])
    assert r["sweep"]["done"] == 2
    assert (tmp_path / r["figure"]).stat().st_size > 0
    assert (tmp_path / r["json"]).exists()
    again = speed_curve(tmp_path, quick=True, workers=1)
    assert again["sweep"]["skipped"] == 2 and again["sweep"]["done"] == 0
    assert again["table"] == r["table"]


def test_online_regeneration_closed_loop_smoke():
    """Online re-planning (``RunningController(regenerate=True)``, docs/running.md, beyond the
    paper) in the closed loop, 8 supports, noise seed 0: it re-plans at every touchdown after
    a flight (the pattern has 7), shifts the design by at most its 5 cm clip, and the robot
    does not fall (seen: no fall also over 24 supports for noise seeds 0-2)."""
    from bipedlab.controllers import build_pattern
    from bipedlab.experiments._running_realism import pattern_model, sim_robot
    from bipedlab.experiments._running_trial import closed_loop_settings

    pp = RunningPatternParams.from_seed001(n_steps=8)
    rr = RunningRealism()
    robot = sim_robot(rr)
    pat = build_pattern(pp, pattern_model(robot, rr))
    # the first pass's closed loop (its additions, the frozen hold), where the option was
    # measured; with the second-pass closed loop (no additions) this run falls in the stop
    flags, ctrl = closed_loop_settings(robot, pat, additions=True)
    ctrl = dict(ctrl, hold_extend=False, regenerate=True)
    res = run_trial(pp, rr, flags=flags, pattern=pat, controller=ctrl)
    off = np.asarray(res.series["regen_offset"])
    assert not res.metrics["fell"]
    n_td = sum(1 for td in pat.touchdowns if td[2])
    # one re-plan per landing after a flight: the offset becomes nonzero once per landing
    starts = np.flatnonzero(
        (np.abs(off).sum(axis=1) > 0) & (np.r_[0.0, np.abs(off[:-1]).sum(axis=1)] == 0)
    )
    assert 1 <= len(starts) <= n_td
    # the clips act per axis: |d| <= |d0| h0 + |dv0| T h1 with 0 <= h0 <= 1, 0 <= h1 <= 16/81
    # on [0, 1], |d0| <= 0.05 m, |dv0| <= 0.5 m/s, T < 0.3 s: < 0.05 + 0.03 m
    assert np.abs(off).max() < 0.05 + 0.03
    assert np.all(off[:, 2] == 0.0)  # horizontal only by default


def test_friction_reaches_the_running_robot():
    """The sole-floor friction coefficient reaches the physics (issues 10, 12): before the
    friction fix every mu < 1 acted as the floor's 1.0 and these runs were bit-identical. The
    experiment's closed loop (third round) over 8 supports (noise seed 0): at mu = 0.3 the feet
    slip, the speed over the running window differs by more than 5 % (measured 0.390 vs
    0.263 m/s at mu = 1.0) and the run falls while running (3.1 s); at mu = 0.15 it does not
    fall but one flight per step goes (measured 1 of 7 steps against 6 of 7; max |yaw| 19 deg
    against 9). Seen also: mu = 0.1 falls at 2.8 s. The run is chaotic (docs/running.md): the
    second pass's loop measured other values at the same mu (0.308 m/s at 0.15). The loop is
    pinned to the third round's (``lip_integral_hz = 0``, ``landing_clearance_m = 0``): with the fourth round's default
    the mu = 0.15 run kept 4 of 7 steps with one flight against 6 of 7 at mu = 1.0 (seen
    once, 2026-12-15), so the numbers above are the third round's."""
    out = {}
    for mu in (1.0, 0.3, 0.15):
        p = {
            "speed": 0.25,
            "n_steps": 8,
            "noise_seed": 0,
            "friction": mu,
            "lip_integral_hz": 0.0,
            "landing_clearance_m": 0.0,
        }
        out[mu] = running_trial(p, 0)["metrics"]
    assert out[0.3]["one_flight_fraction"] != out[1.0]["one_flight_fraction"]
    assert out[0.15]["one_flight_fraction"] < out[1.0]["one_flight_fraction"] - 0.3
    v1, v03 = out[1.0]["speed_mps"], out[0.3]["speed_mps"]
    assert abs(v03 - v1) > 0.05 * abs(v1), (v1, v03)


@pytest.mark.slow
def test_one_flight_per_step_over_ten_seeds():
    """Issue 12's run, closed loop (eleventh round: the fourth round's loop plus the 3 mm
    landing-foot clearance), reporting noise seeds 0-9 with the model-error draws, 24
    supports, default realism, MuJoCo 4.0.1. Met and asserted at the issue's targets: one
    airborne phase per designed flight in >= 95 % of the steps (seen 97.8 %, 225 of 230, on
    the sixth session's machine; the fourth round's loop there 93.9 %), median max pitch error
    <= 5 deg (seen 4.67), median max roll error <= 3 deg (seen 1.30), median max |yaw| <= 10
    deg (the heading held; seen 8.26), no fall while running (seen 0 of 10). NOT met: median
    LIP error <= 4 cm (seen 4.015 cm; the fourth round's loop there 3.97 cm; 3.4 / 3.5 cm on
    seeds 10-29 / 30-49); asserted is a regression bound of 4.5 cm (0.5 cm above the seen
    value, about half the 10-seed interquartile width of 1.1 cm). The run is chaotic: the last bits
    of numpy's BLAS move a 10-seed one-flight fraction by points between machines
    (docs/reproducibility.md), so the one-flight bound has the 2.8-point margin seen here.
    About 3 min on 2 cores where the compiled kernels are not used, ~40 s where they are."""
    from bipedlab.experiments._running_seeds import SEEDS, seed_runs, seed_statistics

    runs = seed_runs({"closed": {"speed": 0.25}}, SEEDS)["closed"]
    st = seed_statistics(runs)
    assert st["one_flight_fraction_pooled"] >= 0.95
    assert st["extra_airborne_30ms_steps"] <= 0.05 * 23 * len(SEEDS)
    assert st["falls_while_running"] == 0
    assert st["max_roll_error_deg_median"] <= 3.0
    assert st["yaw_max_abs_deg_median"] <= 10.0
    assert st["max_pitch_error_deg_median"] <= 5.0
    assert st["max_lip_error_m_median"] <= 0.045


def test_model_errors_drawn_per_seed_with_the_noise_unchanged():
    """Third round (docs/running.md): seed s draws the pattern model's errors from a stream of
    its own (``default_rng([s, 12])``): two seeds give different pattern models (and patterns),
    spread 0 gives the fixed centre, and the sensor noise of a seed does not depend on the
    draw. The noise is read as measured minus true vertical foot force over 0.3 s of standing
    (2 N F/T noise): with and without the draw the same seed's differ by < 0.05 N (seen
    0.005 N: the two patterns' stances differ slightly), another seed's by several newtons
    (seen 8.7 N)."""
    from bipedlab.experiments._running_realism import model_errors, pattern_model, sim_robot
    from bipedlab.experiments._running_trial import _pattern, experiment_pattern

    r0, r1 = RunningRealism(seed=0), RunningRealism(seed=1)
    robot = sim_robot(r0)
    (m0, c0), (m1, c1) = model_errors(r0), model_errors(r1)
    assert 0.0 <= m0 <= 0.1 and 0.0 <= m1 <= 0.1 and 0.0 <= c0 <= 0.02 and 0.0 <= c1 <= 0.02
    assert m0 != m1 and c0 != c1
    assert pattern_model(robot, r0).mass != pattern_model(robot, r1).mass
    assert model_errors(RunningRealism(seed=1, model_error_spread=0.0)) == (0.05, 0.01)
    assert model_errors(RunningRealism(seed=1, mass_error=0.0, com_error_m=0.02)) == (
        pytest.approx(m1 - 0.05),
        pytest.approx(c1 + 0.01),
    )
    pp = experiment_pattern(speed=0.25, n_steps=3)
    p0, p1 = _pattern(pp, r0, 0), _pattern(pp, r1, 0)
    assert np.abs(p0.q - p1.q).max() > 1e-4
    noise = {}
    for seed, spread in ((3, 1.0), (3, 0.0), (4, 0.0)):
        rr = RunningRealism(seed=seed, model_error_spread=spread)
        r = run_trial(pp, rr, flags=dict(GAINS), pattern=_pattern(pp, rr, 0), max_time_s=0.3)
        noise[seed, spread] = r.series["fz"] - r.series["fz_true"]
    assert np.abs(noise[3, 1.0] - noise[3, 0.0]).max() < 0.05
    assert np.abs(noise[3, 0.0] - noise[4, 0.0]).max() > 2.0
