"""``bipedlab robots characterise``: the second-order fit, the report's keys, the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bipedlab.cli import main
from bipedlab.sim.characterise import _bandwidth, _halfcycle_damping_ratio, _second_order_fit


@pytest.mark.parametrize(("f", "zeta"), [(15.0, 0.2), (8.0, 0.6), (5.0, 1.5)])
def test_second_order_fit_recovers_a_known_mode(f, zeta):
    dt = 0.005
    t = np.arange(200) * dt
    wn = 2 * np.pi * f
    s = np.roots([1, 2 * zeta * wn, wn * wn])
    # free response from x(0) = 0, x'(0) = -1, plus an offset: any mix of the two modes
    x = ((np.exp(s[0] * t) - np.exp(s[1] * t)) / (s[0] - s[1])).real * -1 + 1e-3
    f_fit, z_fit = _second_order_fit(x, dt)
    # noise-free samples of an exact second-order system: the fit is exact to rounding
    assert f_fit == pytest.approx(f, rel=1e-6)
    assert z_fit == pytest.approx(zeta, rel=1e-6)


@pytest.mark.parametrize("zeta", [0.1, 0.25, 0.5, 0.8])
def test_halfcycle_decrement_recovers_a_known_damping_ratio(zeta):
    # exact impulse response of a second-order mode, finely sampled (1 us at 15 Hz: the
    # sampled extrema are within (w dt)^2 ~ 1e-8 of the true ones)
    dt = 1e-6
    t = np.arange(int(0.3 / dt)) * dt
    wn = 2 * np.pi * 15.0
    wd = wn * np.sqrt(1 - zeta**2)
    z = -np.exp(-zeta * wn * t) * np.sin(wd * t)
    assert _halfcycle_damping_ratio(z) == pytest.approx(zeta, rel=1e-6)


def test_a_slow_tail_biases_both_damping_estimates_upward():
    # a 20 Hz, zeta 0.75 mode plus a slow creep of the same sign (50 ms; as friction leaves
    # after a kick): the one-mode fit reads a quarter-peak tail as zeta 0.90; a 2 % tail
    # shrinks the 2.8 % overshoot the half-cycle decrement reads (0.78), a 25 % tail hides it
    dt = 0.005
    t = (np.arange(200) + 1) * dt
    wn, zeta = 2 * np.pi * 20.0, 0.75
    y = -np.exp(-zeta * wn * t) * np.sin(wn * np.sqrt(1 - zeta**2) * t)
    tail = y.min() * np.exp(-t / 0.05)
    assert _second_order_fit(y, dt)[1] == pytest.approx(zeta, rel=1e-6)
    assert _second_order_fit(y + 0.25 * tail, dt)[1] > 0.85
    # 5 ms samples straddle the true overshoot peak: 0.1 % off
    assert _halfcycle_damping_ratio(y) == pytest.approx(zeta, rel=2e-3)
    assert _halfcycle_damping_ratio(y + 0.02 * tail) > 0.77
    assert np.isnan(_halfcycle_damping_ratio(y + 0.25 * tail))


def test_bandwidth_of_a_first_order_lag_is_its_corner_frequency():
    tau = 0.01
    t = np.arange(0, 0.5, 1e-4)
    y = 1 - np.exp(-t / tau)
    # |H| = 1/sqrt(1 + (2 pi f tau)^2) = 1/sqrt(2) at f = 1/(2 pi tau) = 15.9 Hz; the
    # transform of the sampled step is exact to O(dt/tau) = 1 %
    assert _bandwidth(t, y) == pytest.approx(1 / (2 * np.pi * tau), rel=0.01)


def test_characterise_geared_hansaram7_json_and_figures(capsys, tmp_path):
    rc = main(["robots", "characterise", "hansaram7", "--drive", "geared", "--json",
               "--out", str(tmp_path)])  # fmt: skip
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for key in (
        "robot",
        "drive",
        "joint_bandwidth_hz",
        "body_vertical_freq_hz",
        "body_vertical_damping_ratio",
        "drop_restitution",
        "drop_peak_force_N",
        "friction_slip_ratio",
        "torsional_limit_Nm",
    ):
        assert key in out
    assert out["robot"] == "hansaram7" and out["drive"] == "geared"
    assert set(out["joint_bandwidth_hz"]) == {
        "hip_yaw", "hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch", "ankle_roll"
    }  # fmt: skip
    assert set(out["drop_restitution"]) == {"5mm", "10mm", "20mm"}
    assert all(e > 0 for e in out["drop_restitution"].values())  # the compliant sole bounces
    assert 0.95 < out["friction_slip_ratio"] < 1.05  # mu = 1 (see tests/sim/test_contact.py)
    assert (tmp_path / "characterise.json").exists()
    assert all((tmp_path / f).exists() for f in ("steps.png", "body.png", "drop.png"))


def test_characterise_bad_drive_is_one_line_exit_2(capsys):
    assert main(["robots", "characterise", "hansaram7", "--drive", "fast"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "drive" in err[0]
