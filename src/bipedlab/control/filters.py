"""Discrete first-order filters: an exact (zero-order-hold) low-pass and a generic first-order
transfer function.

Both are per-tick objects (``reset()`` / ``step(x)``) and accept scalars or numpy arrays (the
state takes the shape of the input, by broadcasting).

Discretisation of the low-pass ``T dy/dt = x - y`` with the input held constant over each
sample (zero-order hold, exact for piecewise-constant input)::

    y[k+1] = a y[k] + (1 - a) x[k],     a = exp(-dt / T)

``step(x)`` takes the input held over the coming sample and returns the output at its end, so
after ``n`` unit steps from rest ``y = 1 - exp(-n dt / T)``: exactly ``1 - 1/e`` at ``n dt = T``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_range
from bipedlab._typing import FloatArray

__all__ = ["FirstOrderLowPass", "DiscreteFirstOrder", "first_order_lag_zoh"]


def _as_state(value: float | FloatArray) -> float | FloatArray:
    arr = np.asarray(value, dtype=float)
    if not np.isfinite(arr).all():
        raise ParameterError("value", "finite number(s)", value)
    return float(arr) if arr.ndim == 0 else arr.copy()


class FirstOrderLowPass:
    """First-order low-pass ``1/(T s + 1)``, discretised exactly for a zero-order-hold input.

    Args:
        time_constant_s: Time constant T [s], >= 0 (0 means pass-through).
        dt: Sample period [s], > 0.

    Example:
        >>> f = FirstOrderLowPass(0.04, 0.001)
        >>> f.reset(0.0)
        >>> y = f.step(1.0)  # 1 - exp(-0.001/0.04)
    """

    def __init__(self, time_constant_s: float, dt: float) -> None:
        self.time_constant_s = check_range("time_constant_s", time_constant_s, 0.0, unit="s")
        self.dt = check_range("dt", dt, 0.0, lo_open=True, unit="s")
        self.a = 0.0 if self.time_constant_s == 0.0 else math.exp(-self.dt / self.time_constant_s)
        self._y: float | FloatArray = 0.0

    @property
    def value(self) -> float | FloatArray:
        """The current output y[k]."""
        return self._y

    def reset(self, value: float | FloatArray = 0.0) -> None:
        """Set the state (and output) to ``value`` (scalar or array)."""
        self._y = _as_state(value)

    def step(self, x: float | FloatArray) -> float | FloatArray:
        """Advance one sample with input ``x`` held over it; return the new output."""
        y = self.a * self._y + (1.0 - self.a) * np.asarray(x, dtype=float)
        self._y = float(y) if np.ndim(y) == 0 else y
        return self._y


@dataclass(frozen=True)
class DiscreteFirstOrder:
    """Coefficients of a discrete first-order transfer function.

    ``H(z) = (b0 + b1 z^-1) / (1 + a1 z^-1)``, i.e. ``y[k] = -a1 y[k-1] + b0 x[k] + b1 x[k-1]``.

    Fields:
        b0: Direct-feedthrough coefficient [-].
        b1: One-sample-delayed input coefficient [-].
        a1: Feedback coefficient [-], |a1| <= 1 (stable or marginally stable, integrator a1 = -1).
    """

    b0: float
    b1: float
    a1: float

    def __post_init__(self) -> None:
        check_range("b0", self.b0)
        check_range("b1", self.b1)
        check_range("a1", self.a1, -1.0, 1.0)

    @property
    def dc_gain(self) -> float:
        """H(z=1) = (b0 + b1) / (1 + a1); ``inf`` for an integrator (a1 = -1)."""
        den = 1.0 + self.a1
        return math.inf if den == 0.0 else (self.b0 + self.b1) / den

    def make(self) -> DiscreteFirstOrderFilter:
        """A fresh per-tick filter with these coefficients."""
        return DiscreteFirstOrderFilter(self)


def first_order_lag_zoh(
    time_constant_s: float, dt: float, *, gain: float = 1.0
) -> DiscreteFirstOrder:
    """ZOH discretisation of ``gain / (T s + 1)`` with the output one sample behind the input.

    ``y[k] = a y[k-1] + gain (1 - a) x[k-1]``, ``a = exp(-dt/T)``: the same recursion as
    :class:`FirstOrderLowPass`, written as a transfer function ``b1 z^-1 / (1 + a1 z^-1)``.

    Args:
        time_constant_s: T [s], > 0.
        dt: Sample period [s], > 0.
        gain: Static gain [-].
    """
    t = check_range("time_constant_s", time_constant_s, 0.0, lo_open=True, unit="s")
    h = check_range("dt", dt, 0.0, lo_open=True, unit="s")
    k = check_range("gain", gain)
    a = math.exp(-h / t)
    return DiscreteFirstOrder(b0=0.0, b1=k * (1.0 - a), a1=-a)


class DiscreteFirstOrderFilter:
    """Per-tick realisation of a :class:`DiscreteFirstOrder` transfer function (vector-capable)."""

    def __init__(self, coeffs: DiscreteFirstOrder) -> None:
        self.coeffs = coeffs
        self._y: float | FloatArray = 0.0
        self._x: float | FloatArray = 0.0

    def reset(
        self,
        value: float | FloatArray = 0.0,
        *,
        input_value: float | FloatArray | None = None,
    ) -> None:
        """Set the previous output to ``value`` and the previous input to ``input_value``.

        If ``input_value`` is omitted it is set to the input that keeps a stable filter at rest at
        ``value`` (``value / dc_gain``), or 0 for a zero/infinite DC gain.
        """
        self._y = _as_state(value)
        if input_value is None:
            g = self.coeffs.dc_gain
            input_value = 0.0 * np.asarray(self._y) if (g == 0.0 or math.isinf(g)) else self._y / g
        self._x = _as_state(input_value)

    def step(self, x: float | FloatArray) -> float | FloatArray:
        """One sample: ``y[k] = -a1 y[k-1] + b0 x[k] + b1 x[k-1]``."""
        c = self.coeffs
        xa = np.asarray(x, dtype=float)
        y = -c.a1 * self._y + c.b0 * xa + c.b1 * self._x
        self._x = float(xa) if xa.ndim == 0 else xa.copy()
        self._y = float(y) if np.ndim(y) == 0 else y
        return self._y
