"""Online re-planning of the running pattern's CoM from a measured state (not in seed 001)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab.control.distribution import RunPhase
from bipedlab.patterns._running_pattern import PHASE_CODES, RunningPattern

__all__ = ["RegeneratedCom", "regenerate_com"]


@dataclass(frozen=True)
class RegeneratedCom:
    """A CoM trajectory re-planned from a measured state (:func:`regenerate_com`).

    Attributes:
        start: pattern sample of the measured state.
        lift_off: first flight (or between-supports) sample after ``start``; the correction is
            zero from there on.
        end: last sample covered (the sample before the next support), ``end >= lift_off``.
        com, com_vel, com_acc: re-planned CoM (end - start + 1, 3) [m, m/s, m/s^2].
        offset: ``com`` minus the pattern's CoM over the same samples (n, 3) [m].
        force: total ground force that the re-planned CoM needs, ``m (c'' + g e_z)`` (n, 3) [N].
    """

    start: int
    lift_off: int
    end: int
    com: np.ndarray
    com_vel: np.ndarray
    com_acc: np.ndarray
    offset: np.ndarray
    force: np.ndarray


def regenerate_com(pattern: RunningPattern, start: int, com0: Any, vel0: Any) -> RegeneratedCom:
    """Re-plan the rest of a support phase from a measured CoM state (not in seed 001).

    Seed 001 names "a pattern regenerated online from the measured state" as future work. Here
    the CoM of sample ``start`` (in a support phase) is set to the measured ``com0``, ``vel0``
    and blended to the pattern's periodic trajectory by the end of that support: the offset
    ``c - c^pattern`` is the quintic with the measured offset and offset rate and zero offset
    acceleration at ``start``, and zero offset, rate and acceleration at lift-off. From lift-off
    the CoM is the pattern's again, i.e. ballistic (``z'' = -g``, constant horizontal velocity)
    up to the next touchdown, and the next cycle is nominal. The offset's acceleration changes
    the required ground force (:attr:`RegeneratedCom.force`) and, horizontally, the ZMP.

    Args:
        pattern: the nominal pattern.
        start: sample index in a support phase (not FLIGHT / DOUBLE), ``0 <= start < len``.
        com0: measured CoM at ``start`` (3,) [m], the pattern's world frame.
        vel0: measured CoM velocity at ``start`` (3,) [m/s].

    Returns:
        :class:`RegeneratedCom` over samples ``start .. end``.

    Raises:
        ParameterError: ``start`` out of range or not in a single support followed by a phase
            between supports; ``com0``/``vel0`` not finite 3-vectors.
    """
    n = len(pattern)
    if not (isinstance(start, (int, np.integer)) and 0 <= start < n):
        raise ParameterError("start", f"a sample index in [0, {n - 1}]", start)
    i0 = int(start)
    between = (PHASE_CODES.index(RunPhase.FLIGHT), PHASE_CODES.index(RunPhase.DOUBLE))
    if int(pattern.phase[i0]) in between:
        raise ParameterError(
            "start",
            "a sample in a single support phase",
            f"{i0} ({PHASE_CODES[int(pattern.phase[i0])].name})",
        )
    after = np.flatnonzero(np.isin(pattern.phase[i0:], between))
    if len(after) == 0:
        raise ParameterError("start", "a support followed by a flight or double support", i0)
    i_lo = i0 + int(after[0])
    rest = np.flatnonzero(~np.isin(pattern.phase[i_lo:], between))
    i_end = i_lo + int(rest[0]) - 1 if len(rest) else n - 1
    c0 = np.asarray(com0, float).reshape(-1)
    v0 = np.asarray(vel0, float).reshape(-1)
    for name, v in (("com0", c0), ("vel0", v0)):
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ParameterError(name, "a finite 3-vector", v.tolist())
    dt = pattern.dt
    big_t = (i_lo - i0) * dt
    d0 = c0 - pattern.com[i0]
    dv0 = v0 - pattern.com_vel[i0]
    # quintic offset d(s), s = t/T: d(0) = d0, d'(0) = dv0, d''(0) = 0, d = d' = d'' = 0 at s = 1
    # (a = d0, b = dv0 T on the bases below; solved once in closed form)
    s = np.clip((np.arange(i_end - i0 + 1) * dt) / big_t, 0.0, 1.0)[:, None]
    # h0: h(0)=1, rest 0; h1: h'(0)=1 (per unit s), rest 0; both with h''(0) = 0
    h0 = 1 - 10 * s**3 + 15 * s**4 - 6 * s**5
    h0d = (-30 * s**2 + 60 * s**3 - 30 * s**4) / big_t
    h0dd = (-60 * s + 180 * s**2 - 120 * s**3) / big_t**2
    h1 = s - 6 * s**3 + 8 * s**4 - 3 * s**5
    h1d = (1 - 18 * s**2 + 32 * s**3 - 15 * s**4) / big_t
    h1dd = (-36 * s + 96 * s**2 - 60 * s**3) / big_t**2
    b = dv0 * big_t
    off = d0 * h0 + b * h1
    off_v = d0 * h0d + b * h1d
    off_a = d0 * h0dd + b * h1dd
    sl = slice(i0, i_end + 1)
    com = pattern.com[sl] + off
    vel = pattern.com_vel[sl] + off_v
    acc = pattern.com_acc[sl] + off_a
    force = pattern.params.mass * (acc + np.array([0.0, 0.0, pattern.params.g]))
    return RegeneratedCom(i0, i_lo, i_end, com, vel, acc, off, force)
