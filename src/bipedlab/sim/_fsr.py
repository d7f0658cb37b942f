"""FSR sensor model: corner contact forces shared by FSRs inside the outline, non-linear
reading, play hysteresis, saturation (see :class:`bipedlab.robots.FsrParams`)."""

from __future__ import annotations

import numpy as np

from bipedlab.robots import FsrParams

__all__ = ["FsrModel", "plate_distribution"]


def plate_distribution(corners: np.ndarray, sensors: np.ndarray) -> np.ndarray:
    """How a rigid plate on four equal supports at ``sensors`` (4, 2) shares a unit vertical
    force at each of ``corners`` (4, 2): matrix ``W`` (4, 4), ``f_sensors = W @ f_corners``.

    Least-norm support forces that balance the force and its two moments:
    ``w_ij = 1/4 + x_j x_i / sum(x^2) + y_j y_i / sum(y^2)``, coordinates about the sensors'
    centre (a rectangle, so the cross terms vanish)."""
    c0 = sensors.mean(axis=0)
    s = sensors - c0
    p = corners - c0
    sx, sy = (s[:, 0] ** 2).sum(), (s[:, 1] ** 2).sum()
    return 0.25 + np.outer(s[:, 0], p[:, 0]) / sx + np.outer(s[:, 1], p[:, 1]) / sy


class FsrModel:
    """The FSRs of both feet.

    Args:
        params: the FSR parameters.
        corners: sole corners per foot (2, 4, 2) [m]; sensors: FSR positions (2, 4, 2) [m].
    """

    def __init__(self, params: FsrParams, corners: np.ndarray, sensors: np.ndarray) -> None:
        self.p = params
        self.W = np.stack([plate_distribution(corners[k], sensors[k]) for k in range(2)])
        self._corners = np.asarray(corners, float)
        # [1, x, y] rows of the sensors per foot, for the three-support solutions
        self._A = np.stack([np.vstack([np.ones(4), s.T]) for s in np.asarray(sensors, float)])
        self._y = np.zeros(8)

    def reset(self, corner_forces: np.ndarray) -> None:
        """Start the hysteresis at the readings of ``corner_forces`` (8,) [N] (no history)."""
        self._y = self._law(self._share(corner_forces))

    def _share(self, corner_forces: np.ndarray) -> np.ndarray:
        cf = np.asarray(corner_forces, float).reshape(2, 4)
        f = np.matmul(self.W, cf[:, :, None])[:, :, 0]
        for k in range(2):
            if f[k].min() < 0.0:
                f[k] = self._lift_off(k, cf[k], f[k])
        return f.reshape(8)

    def _lift_off(self, k: int, cf: np.ndarray, f4: np.ndarray) -> np.ndarray:
        """An FSR cannot pull: the plate lifts off the sensor that would, and rests on the
        other three (statically determinate); if that needs a pull too (the CoP is outside
        the sensors' rectangle), the pulling ones are dropped and the force rescaled."""
        b = np.array([cf.sum(), cf @ self._corners[k, :, 0], cf @ self._corners[k, :, 1]])
        keep = [i for i in range(4) if i != int(np.argmin(f4))]
        sol = np.zeros(4)
        sol[keep] = np.linalg.solve(self._A[k][:, keep], b)
        if sol.min() < 0.0:
            sol = np.maximum(sol, 0.0)
            tot = sol.sum()
            sol = sol * (b[0] / tot) if tot > 0 else np.full(4, b[0] / 4)
        return sol

    def _law(self, f: np.ndarray) -> np.ndarray:
        r = self.p.reference_N
        return r * (f / r) ** self.p.exponent

    def read(self, corner_forces: np.ndarray) -> np.ndarray:
        """Readings (8,) [N] for the corner contact forces (8,) [N] now."""
        u = self._law(self._share(corner_forces))
        h = self.p.hysteresis_N
        self._y = np.clip(self._y, u - h, u + h)  # play operator
        y = np.maximum(self._y, 0.0)
        return y if self.p.saturation_N is None else np.minimum(y, self.p.saturation_N)
