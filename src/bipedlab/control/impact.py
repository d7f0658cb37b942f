"""Impact absorber of seed 001 eq. (32) (Kajita; the damping control of seed 000 eq. (12)).

::

    d(dz_a)/dt = sigma(f_z) v_a + (1 - sigma(f_z)) (-omega_a dz_a),   f_z = f_1z + f_2z

The seed prints ``dz_a = ...``; the right-hand side is a rate (``v_a`` is a speed), so the left
side is the time derivative, as in seed 000 eq. (12). sigma ramps smoothly from 0 at 400 N to 1 at
410 N (:class:`SmoothSwitch`), integrated exactly per tick (:func:`damping_step`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bipedlab._params import check_range
from bipedlab._typing import FloatArray
from bipedlab.control.damping import damping_step
from bipedlab.control.switching import SmoothSwitch

__all__ = ["ImpactAbsorber", "ImpactAbsorberParams"]

HRP2LR_MASS_KG = 31.0  # seed 001 Table I


@dataclass(frozen=True)
class ImpactAbsorberParams:
    """Parameters of :class:`ImpactAbsorber`.

    Fields:
        dt: servo period [s], > 0.
        v_a_mps: lifting speed v_a [m/s], >= 0.
        omega_a_per_s: return rate omega_a [1/s], > 0.
        off_N: total vertical force at and below which sigma = 0 [N].
        on_N: total vertical force at and above which sigma = 1 [N], > off_N.
        max_offset_m: largest dz_a [m], > 0, or ``None``.
    """

    dt: float
    v_a_mps: float
    omega_a_per_s: float
    off_N: float
    on_N: float
    max_offset_m: float | None = None

    def __post_init__(self) -> None:
        check_range("dt", self.dt, 0.0, lo_open=True, unit="s")
        check_range("v_a_mps", self.v_a_mps, 0.0, unit="m/s")
        check_range("omega_a_per_s", self.omega_a_per_s, 0.0, lo_open=True, unit="1/s")
        SmoothSwitch(self.off_N, self.on_N)
        if self.max_offset_m is not None:
            check_range("max_offset_m", self.max_offset_m, 0.0, lo_open=True, unit="m")

    @classmethod
    def from_paper(cls, dt: float = 0.001) -> ImpactAbsorberParams:
        """Seed 001 section V-C: thresholds 410 N (on) / 400 N (off) for HRP-2LR (31.0 kg).

        v_a and omega_a are not given in seed 001; we take the values of the same controller in
        seed 000 (v = 15 cm/s, omega = 32 1/s). dt = 1 ms is an assumption (docs/control.md).
        """
        return cls(dt=dt, v_a_mps=0.15, omega_a_per_s=32.0, off_N=400.0, on_N=410.0)

    @classmethod
    def scaled_to_weight(cls, mass_kg: float, dt: float = 0.001) -> ImpactAbsorberParams:
        """The seed's thresholds scaled by weight: on = 410 N m/31 kg, off = 400 N m/31 kg
        (1.348 and 1.315 times the weight m g)."""
        m = check_range("mass_kg", mass_kg, 0.0, lo_open=True, unit="kg")
        s = m / HRP2LR_MASS_KG
        return cls(dt=dt, v_a_mps=0.15, omega_a_per_s=32.0, off_N=400.0 * s, on_N=410.0 * s)


class ImpactAbsorber:
    """Eq. (32): one height modification dz_a for both feet.

    Args:
        params: The :class:`ImpactAbsorberParams`.
    """

    def __init__(self, params: ImpactAbsorberParams) -> None:
        self.params = params
        self.switch = SmoothSwitch(params.off_N, params.on_N)
        self.reset()

    def reset(self) -> None:
        """dz_a back to zero."""
        self.dz = 0.0
        self.sigma = 0.0

    def step(self, total_force_N: float) -> float:
        """One tick with f_z = f_1z + f_2z [N]; returns dz_a(k+1) [m] (up: legs shortened)."""
        p = self.params
        f = check_range("total_force_N", total_force_N, unit="N")
        self.sigma = float(self.switch(f))
        dz = damping_step(self.dz, self.sigma, p.v_a_mps, p.omega_a_per_s, p.dt)
        if p.max_offset_m is not None:
            dz = min(dz, p.max_offset_m)
        self.dz = dz
        return dz

    def step_feet(self, f_z: FloatArray, z_plan_next: FloatArray) -> FloatArray:
        """Common per-foot interface of the running stabiliser: the same dz_a for both feet."""
        dz = self.step(float(np.sum(f_z)))
        return np.array([dz, dz])
