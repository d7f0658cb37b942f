"""ZMP from force/torque sensors and FSRs; support polygons."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bipedlab import ParameterError
from bipedlab.estimation import (
    point_in_polygon,
    polygon_margin,
    support_polygon,
    zmp_from_point_forces,
    zmp_from_wrenches,
)
from bipedlab.kinematics import rpy_to_matrix


def _wrench_at(sensor: np.ndarray, points: np.ndarray, forces: np.ndarray):
    """Total force and torque about ``sensor`` of point forces applied at ground points."""
    f = forces.sum(axis=0)
    tau = np.cross(points - sensor, forces).sum(axis=0)
    return f, tau


def test_zmp_from_wrenches_recovers_the_centre_of_pressure() -> None:
    rng = np.random.default_rng(5)
    for _ in range(100):
        feet = []
        all_pts, all_f = [], []
        for y0 in (0.06, -0.06):
            pts = np.column_stack(
                [rng.uniform(-0.08, 0.1, 6), y0 + rng.uniform(-0.04, 0.04, 6), np.zeros(6)]
            )
            fz = rng.uniform(5, 60, 6)
            f = np.column_stack([rng.normal(0, 5, 6), rng.normal(0, 5, 6), fz])  # with friction
            sensor = np.array([0.01, y0, 0.093 - 0.02])  # ankle sensor 73 mm above the sole
            feet.append((sensor, *_wrench_at(sensor, pts, f)))
            all_pts.append(pts)
            all_f.append(f)
        est = zmp_from_wrenches([w[1] for w in feet], [w[2] for w in feet], [w[0] for w in feet])
        for k in range(2):
            cop = (all_pts[k][:, :2] * all_f[k][:, 2:]).sum(0) / all_f[k][:, 2].sum()
            # exact algebra; 1e-12 m covers rounding of moments ~1 N m
            np.testing.assert_allclose(est.per_foot[k], cop, atol=1e-12)
        P, F = np.vstack(all_pts), np.vstack(all_f)
        np.testing.assert_allclose(
            est.combined, (P[:, :2] * F[:, 2:]).sum(0) / F[:, 2].sum(), atol=1e-12
        )
    # an unloaded (swing) foot: NaN for it; the combined ZMP still weighs its 0.2 N exactly
    est = zmp_from_wrenches(
        [[0, 0, 0.2], [0, 0, 100]], [[0, 0, 0], [0, -5, 0]], [[0, 0.06, 0.07], [0, -0.06, 0.07]]
    )
    assert np.all(np.isnan(est.per_foot[0]))
    np.testing.assert_allclose(est.per_foot[1], [0.05, -0.06])
    np.testing.assert_allclose(
        est.combined, [0.05 * 100 / 100.2, (0.06 * 0.2 - 0.06 * 100) / 100.2]
    )


def test_zmp_on_ground_when_sensor_height_and_shear() -> None:
    # a pure shear force through the sole point under the sensor: torque = d x f, ZMP stays
    sensor = np.array([0.1, 0.2, 0.05])
    f = np.array([10.0, -4.0, 50.0])
    tau = np.cross(np.array([0.1, 0.2, 0.0]) - sensor, f)
    est = zmp_from_wrenches(f, tau, sensor)
    np.testing.assert_allclose(est.per_foot[0], [0.1, 0.2], atol=1e-14)
    # the same wrench read as if the sensor were on the ground would be wrong by d*f/fz
    wrong = zmp_from_wrenches(f, tau, sensor, ground_z=0.05)
    assert abs(wrong.per_foot[0, 0] - 0.1) == pytest.approx(0.05 * 10 / 50)


def test_fsr_centre_of_pressure() -> None:
    corners = np.array([[0.03, 0.02], [-0.03, 0.02], [-0.03, -0.02], [0.03, -0.02]])
    np.testing.assert_allclose(zmp_from_point_forces(corners, [10, 10, 10, 10]), [0, 0], atol=1e-15)
    np.testing.assert_allclose(zmp_from_point_forces(corners, [0, 0, 26, 0]), [-0.03, -0.02])
    # lever rule: 3:1 between the front and rear pairs
    np.testing.assert_allclose(
        zmp_from_point_forces(corners, [15, 5, 5, 15]), [0.015, 0.0], atol=1e-15
    )
    # negative noise readings are clipped; too little force -> NaN
    np.testing.assert_allclose(
        zmp_from_point_forces(corners, [10, -1, 0, 10]), [0.03, 0.0], atol=1e-15
    )
    assert np.all(np.isnan(zmp_from_point_forces(corners, [0.1, 0.1, 0.1, 0.1])))
    with pytest.raises(ParameterError, match="forces"):
        zmp_from_point_forces(corners, [1, 2, 3])


def _area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def test_support_polygon_and_point_test() -> None:
    one = support_polygon([(0.1, 0.2, 0.7)], (0.06, 0.04))
    assert _area(one) == pytest.approx(0.06 * 0.04, rel=1e-12)  # CCW: positive area
    assert point_in_polygon([0.1, 0.2], one)
    # centre of a 6 x 4 cm sole is 2 cm from its long edges
    assert polygon_margin([0.1, 0.2], one) == pytest.approx(0.02, abs=1e-12)
    two = support_polygon([(0.0, 0.035, 0.0), (0.04, -0.035, 0.0)], (0.06, 0.04))
    # hull of two offset rectangles: bounding box minus the two missing corner triangles
    box = (0.04 + 0.06) * (0.07 + 0.04)
    assert _area(two) == pytest.approx(box - 2 * 0.5 * 0.04 * 0.07, rel=1e-12)
    assert point_in_polygon([0.02, 0.0], two)
    assert not point_in_polygon([0.2, 0.0], two)
    assert polygon_margin([0.2, -0.03], two) == pytest.approx(-(0.2 - 0.07), abs=1e-12)
    assert not point_in_polygon([np.nan, 0.0], two)
    # (p, R) poses work and a tilted foot is projected
    R = rpy_to_matrix(0.0, 0.0, math.pi / 2)
    rot = support_polygon([(np.array([0.0, 0.0, 0.0]), R)], (0.06, 0.04))
    np.testing.assert_allclose(rot[:, 0].max() - rot[:, 0].min(), 0.04, atol=1e-12)
    assert support_polygon([], (0.06, 0.04)).shape == (0, 2)
    with pytest.raises(ParameterError, match="sole_size"):
        support_polygon([(0, 0, 0)], (0.06, -0.04))
