"""The running pattern's conventions (foot order, public names) and the shared smoothstep."""

from __future__ import annotations

import numpy as np
import pytest

import bipedlab.patterns as patterns
import bipedlab.patterns.running as running
from bipedlab._errors import UnknownNameError
from bipedlab._math import smoothstep5
from bipedlab.kinematics import LEG_ORDER
from bipedlab.patterns import RunningPattern, RunningPatternParams, running_pattern


@pytest.fixture(scope="module")
def pat():
    return running_pattern(RunningPatternParams.from_seed001(n_steps=4))


def test_smoothstep5_ends_and_derivatives():
    s, ds, dds = smoothstep5(np.array([0.0, 1.0]))
    # the polynomial's coefficients are integers: exact at the ends
    assert s.tolist() == [0.0, 1.0] and ds.tolist() == [0.0, 0.0] and dds.tolist() == [0.0, 0.0]
    u = np.linspace(0.05, 0.95, 19)
    h = 1e-5
    s, ds, dds = smoothstep5(u)
    # central differences err by h^2/6 max|s'''| = 1e-10 / 6 * 60 = 1e-9 (s''' <= 60), plus
    # rounding 1e-16 / h = 1e-11 (first) and 1e-16 / h^2 = 1e-6 (second); bounds 1e-8, 1e-5
    fd1 = (smoothstep5(u + h)[0] - smoothstep5(u - h)[0]) / (2 * h)
    fd2 = (smoothstep5(u + h)[1] - smoothstep5(u - h)[1]) / (2 * h)
    assert np.max(np.abs(fd1 - ds)) < 1e-8
    assert np.max(np.abs(fd2 - dds)) < 1e-5
    # point symmetry s(1 - u) = 1 - s(u), to rounding of values <= 1
    assert np.max(np.abs(smoothstep5(1 - u)[0] - (1 - s))) < 1e-15
    # a float in gives numpy scalars out (the pattern's ZMP closures pass floats)
    assert np.ndim(smoothstep5(0.5)[0]) == 0 and smoothstep5(0.5)[0] == 0.5


def test_foot_order_matches_the_geometry(pat):
    left, right = RunningPattern.foot_index("left"), RunningPattern.foot_index("right")
    # one foot order in the whole package: the pattern's arrays follow kinematics.LEG_ORDER
    assert (left, right) == (0, 1) and running.FEET == LEG_ORDER == ("left", "right")
    # y points left: at the start the left foot stands at +w/2, the right one at -w/2
    w = pat.params.step_width
    assert pat.foot_pos[0, left, 1] == pytest.approx(w / 2, abs=1e-15)
    assert pat.foot_pos[0, right, 1] == pytest.approx(-w / 2, abs=1e-15)
    # the first single support is the left foot's (RunPhase.LEFT, left foot alone in contact)
    single = np.flatnonzero(pat.contact.sum(axis=1) == 1)
    assert pat.run_phase(int(single[0])).value == "left"
    assert pat.contact[single[0]].tolist() == [True, False]
    # each planned touchdown puts the named foot on the ground at that sample
    for t_td, foot, after_flight in pat.touchdowns:
        i = int(round(t_td / pat.dt))
        assert pat.contact[i, foot] and not pat.contact[i - 1, foot]
        if after_flight:  # the support force m g A sin(pi tau / T_s) is 0 at tau = 0, then > 0
            assert pat.f_d[i + 1, foot, 2] > 0.0 and pat.f_d[i + 1, 1 - foot, 2] == 0.0
    with pytest.raises(UnknownNameError):
        RunningPattern.foot_index("middle")


def test_running_module_reexports_the_package_names():
    for name in running.__all__:
        assert getattr(running, name) is getattr(patterns, name)
