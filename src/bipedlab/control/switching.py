"""Smooth switching function sigma(f) for the damping / impact-absorbing controllers.

Seed 000 Fig. 11 and seed 001 Fig. 8 show a function that "smoothly changes between 0 and 1 to
avoid chattering"; seed 001 states it is 1 above 410 N and lets the return term act below 400 N.
We take the C1 cubic smoothstep between the two thresholds::

    u = clip((f - f_off) / (f_on - f_off), 0, 1),     sigma = 3 u^2 - 2 u^3

so sigma = 0 for f <= f_off, 1 for f >= f_on, monotone and continuously differentiable in
between (see docs/control.md for why a stateless ramp rather than a hysteresis loop).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_range
from bipedlab._typing import FloatArray

__all__ = ["SmoothSwitch"]


@dataclass(frozen=True)
class SmoothSwitch:
    """Smooth switching function between two force thresholds.

    Fields:
        off_N: force at and below which sigma = 0 [N].
        on_N: force at and above which sigma = 1 [N], > off_N.
    """

    off_N: float
    on_N: float

    def __post_init__(self) -> None:
        check_range("off_N", self.off_N, unit="N")
        check_range("on_N", self.on_N, unit="N")
        if not self.on_N > self.off_N:
            raise ParameterError("on_N", f"> off_N = {self.off_N:g} N", self.on_N)

    def __call__(self, force_N: float | FloatArray) -> float | FloatArray:
        """sigma(f) in [0, 1]."""
        f = np.asarray(force_N, dtype=float)
        u = np.clip((f - self.off_N) / (self.on_N - self.off_N), 0.0, 1.0)
        s = u * u * (3.0 - 2.0 * u)
        return float(s) if np.ndim(s) == 0 else s
