"""Whole-body outcome metrics of a run: fall criterion, torso tilt, yaw and lateral drift.

Pure numpy, no simulator. Definitions: docs/running.md, "Second pass: definitions"
(committed before the reruns). The fall criterion: torso tilt above 20 deg, or whole-body
CoM below 0.75 of the standing CoM height, or a non-finite state (a diverged simulation is not
standing), whichever comes first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_int, check_range

__all__ = [
    "FallCriterion",
    "FallEvent",
    "fall_index",
    "fall_part",
    "lateral_drift",
    "tilt",
    "yaw_drift",
]


def _series(name: str, x: object) -> np.ndarray:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, "a 1-D array of numbers", x) from None
    if a.ndim != 1 or a.size == 0:
        raise ParameterError(name, "a non-empty 1-D array", f"shape {a.shape}")
    return a


def tilt(roll: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    """Angle between the body's z axis and the vertical [rad] from roll and pitch [rad].

    For R = Rz(yaw) Ry(pitch) Rx(roll) the body z axis has vertical component
    cos(pitch) cos(roll), independent of yaw, so the tilt is its arccos.

    Raises:
        ParameterError: ``roll`` and ``pitch`` not 1-D arrays of one length.
    """
    r, p = _series("roll", roll), _series("pitch", pitch)
    if r.shape != p.shape:
        raise ParameterError("pitch", f"{len(r)} samples (as roll)", len(p))
    return np.arccos(np.clip(np.cos(r) * np.cos(p), -1.0, 1.0))


@dataclass(frozen=True)
class FallCriterion:
    """When a robot counts as fallen (docs/running.md, second pass).

    Fields:
        standing_com_height_m: whole-body CoM height standing [m], > 0 (0.604 m hrp2lr).
        tilt_limit_deg: torso tilt above which the robot has fallen [deg], in (0, 90] (20:
            four times seed 001's 5 deg largest posture error and the ~6 deg designed tilt).
        com_height_ratio: fallen when the CoM is below this fraction of the standing height,
            in (0, 1) (0.75: the designed CoM dips to 0.90 h0, the hardest impact seen adds
            ~0.06 h0).
    """

    standing_com_height_m: float
    tilt_limit_deg: float = 20.0
    com_height_ratio: float = 0.75

    def __post_init__(self) -> None:
        check_range(
            "standing_com_height_m", self.standing_com_height_m, 0.0, lo_open=True, unit="m"
        )
        check_range("tilt_limit_deg", self.tilt_limit_deg, 0.0, 90.0, lo_open=True, unit="deg")
        check_range("com_height_ratio", self.com_height_ratio, 0.0, 1.0, lo_open=True, hi_open=True)


@dataclass(frozen=True)
class FallEvent:
    """The first sample of a fall.

    Fields:
        k: the sample.
        reason: ``"tilt"``, ``"com_height"`` or ``"non_finite"`` (tilt wins a tie).
    """

    k: int
    reason: str


def fall_index(
    tilt_rad: np.ndarray, com_z: np.ndarray, criterion: FallCriterion
) -> FallEvent | None:
    """The first sample where the robot has fallen, or ``None`` if it never does.

    Args:
        tilt_rad: true torso tilt per sample [rad] (:func:`tilt`).
        com_z: true whole-body CoM height per sample [m].
        criterion: limits.

    Returns:
        The first sample with tilt > limit, CoM < ratio x standing height, or a non-finite
        tilt or CoM height.

    Raises:
        ParameterError: the two series not 1-D of one length.
    """
    t, z = _series("tilt_rad", tilt_rad), _series("com_z", com_z)
    if t.shape != z.shape:
        raise ParameterError("com_z", f"{len(t)} samples (as tilt_rad)", len(z))
    bad = ~(np.isfinite(t) & np.isfinite(z))
    with np.errstate(invalid="ignore"):
        tilted = t > math.radians(criterion.tilt_limit_deg)
        low = z < criterion.com_height_ratio * criterion.standing_com_height_m
    any_ = bad | tilted | low
    if not any_.any():
        return None
    k = int(np.argmax(any_))
    reason = "non_finite" if bad[k] else ("tilt" if tilted[k] else "com_height")
    return FallEvent(k, reason)


def fall_part(k: int | None, k_run_begin: int, k_run_end: int) -> str:
    """Where a fall at sample ``k`` happened: ``"none"`` (no fall), ``"start"`` (before the
    running window), ``"running"`` (inside ``[k_run_begin, k_run_end)``) or ``"stop"``.

    Raises:
        ParameterError: ``k_run_end`` before ``k_run_begin``.
    """
    b = check_int("k_run_begin", k_run_begin, 0)
    e = check_int("k_run_end", k_run_end, b)
    if k is None:
        return "none"
    k = check_int("k", k, 0)
    return "start" if k < b else ("running" if k < e else "stop")


def _window(n: int, k0: int, k1: int) -> tuple[int, int]:
    a = check_int("k0", k0, 0, n - 1)
    b = check_int("k1", k1, a + 1, n)
    return a, b


def yaw_drift(yaw: np.ndarray, k0: int, k1: int) -> tuple[float, float]:
    """Yaw drift over the window ``[k0, k1)`` [deg].

    Args:
        yaw: true base yaw per sample [rad] (wrapped or not; it is unwrapped here).
        k0: first sample of the running window.
        k1: first sample after it.

    Returns:
        ``(yaw_drift_deg, yaw_max_abs_deg)``: yaw at ``k1 - 1`` minus yaw at ``k0`` (signed),
        and the largest ``|yaw - yaw[k0]|`` in the window.

    Raises:
        ParameterError: ``yaw`` not finite 1-D in the window, a window outside the series.
    """
    y = _series("yaw", yaw)
    a, b = _window(len(y), k0, k1)
    w = y[a:b]
    if not np.all(np.isfinite(w)):
        raise ParameterError("yaw", "finite angles in the window", "non-finite")
    w = np.unwrap(w)
    d = w - w[0]
    return math.degrees(d[-1]), math.degrees(float(np.max(np.abs(d))))


def lateral_drift(y: np.ndarray, y_design: np.ndarray, k0: int, k1: int) -> tuple[float, float]:
    """Sideways drift of the CoM against the design over the window ``[k0, k1)`` [m].

    Args:
        y: true CoM lateral position per sample [m] (world y, x = running direction).
        y_design: the design's CoM lateral position at the pattern sample in effect [m].
        k0: first sample of the running window.
        k1: first sample after it.

    Returns:
        ``(lateral_drift_m, lateral_max_abs_m)``: ``e[k1 - 1]`` and ``max |e|`` with
        ``e = (y - y[k0]) - (y_design - y_design[k0])``.

    Raises:
        ParameterError: mis-shaped or non-finite series in the window, a bad window.
    """
    a_, d_ = _series("y", y), _series("y_design", y_design)
    if a_.shape != d_.shape:
        raise ParameterError("y_design", f"{len(a_)} samples (as y)", len(d_))
    a, b = _window(len(a_), k0, k1)
    e = (a_[a:b] - a_[a]) - (d_[a:b] - d_[a])
    if not np.all(np.isfinite(e)):
        raise ParameterError("y", "finite positions in the window", "non-finite")
    return float(e[-1]), float(np.max(np.abs(e)))
