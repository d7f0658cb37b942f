"""Damping landing control (seed 000 eq. (12), after Kajita) and the no-control baseline.

Eq. (12)::

    d(dz_d)/dt = sigma(f) v + (1 - sigma(f)) (-omega dz_d)

``dz_d`` [m] is added to the planned foot height (z up): with sigma = 1 the foot is lifted at
``v`` (leg shortened), with sigma = 0 the modification decays with rate ``omega``. Per tick the
equation is integrated exactly with sigma held over the sample (zero-order hold)::

    c = (1 - sigma) omega,  b = sigma v
    dz(k+1) = dz(k) exp(-c dt) + b (1 - exp(-c dt)) / c      (-> dz(k) + b dt as c -> 0)

Units: the seed's ``v = 15, omega = 32`` are taken as v = 15 cm/s = 0.15 m/s and omega = 32 1/s
(docs/control.md gives the reasons).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bipedlab._constants import GRAVITY as G
from bipedlab._params import check_range
from bipedlab.control.contact import ContactPhase
from bipedlab.control.landing import LandingOutput
from bipedlab.control.switching import SmoothSwitch

__all__ = [
    "DampingLandingController",
    "DampingLandingParams",
    "NoLandingControl",
    "damping_step",
]


def damping_step(dz: float, sigma: float, v: float, omega: float, dt: float) -> float:
    """Exact one-sample solution of eq. (12) with sigma held constant.

    Args:
        dz: current modification dz_d(k) [m].
        sigma: switching value in [0, 1].
        v: lifting speed [m/s].
        omega: return rate [1/s].
        dt: sample period [s].

    Returns:
        dz_d(k+1) [m].
    """
    c = (1.0 - sigma) * omega
    b = sigma * v
    x = c * dt
    decay = math.exp(-x)
    # (1 - exp(-x)) / c = dt * (-expm1(-x)) / x, with the limit dt at x = 0.
    gain = dt if x < 1e-12 else dt * (-math.expm1(-x)) / x
    return dz * decay + b * gain


@dataclass(frozen=True)
class DampingLandingParams:
    """Parameters of :class:`DampingLandingController`.

    Fields:
        dt: control period [s], > 0.
        v_mps: lifting speed v [m/s], >= 0.
        omega_per_s: return rate omega [1/s], > 0.
        sigma_off_N: force at and below which sigma = 0 [N].
        sigma_on_N: force at and above which sigma = 1 [N], > sigma_off_N.
        max_offset_m: largest modification [m], > 0, or ``None`` for none (the seed has none).
    """

    dt: float
    v_mps: float
    omega_per_s: float
    sigma_off_N: float
    sigma_on_N: float
    max_offset_m: float | None = None

    def __post_init__(self) -> None:
        check_range("dt", self.dt, 0.0, lo_open=True, unit="s")
        check_range("v_mps", self.v_mps, 0.0, unit="m/s")
        check_range("omega_per_s", self.omega_per_s, 0.0, lo_open=True, unit="1/s")
        SmoothSwitch(self.sigma_off_N, self.sigma_on_N)  # checks both thresholds
        if self.max_offset_m is not None:
            check_range("max_offset_m", self.max_offset_m, 0.0, lo_open=True, unit="m")

    @classmethod
    def from_paper(cls, dt: float = 0.005, *, mass_kg: float = 5.3) -> DampingLandingParams:
        """Seed 000 section V-B-2: v = 15 (taken as cm/s), omega = 32 (1/s).

        The seed does not give the thresholds of sigma (Fig. 11); we ramp it from 20 % to 40 %
        of the weight m g of HanSaRam-VII (5.3 kg), i.e. 10.4 N to 20.8 N (docs/control.md).
        """
        m = check_range("mass_kg", mass_kg, 0.0, lo_open=True, unit="kg")
        return cls(
            dt=dt, v_mps=0.15, omega_per_s=32.0, sigma_off_N=0.2 * m * G, sigma_on_N=0.4 * m * G
        )


class DampingLandingController:
    """Damping control of seed 000 eq. (12) for one foot.

    The switch is forced to 0 outside the contact phase (the seed's controller acts "when the
    huge landing force was detected", Fig. 7 runs the landing controller in the contact phase).

    Args:
        params: The :class:`DampingLandingParams`.
    """

    def __init__(self, params: DampingLandingParams) -> None:
        self.params = params
        self.switch = SmoothSwitch(params.sigma_off_N, params.sigma_on_N)
        self.reset()

    def reset(self) -> None:
        """Modification back to zero."""
        self.dz = 0.0
        self.sigma = 0.0

    def step(
        self, force_N: float, z_plan_next_m: float = 0.0, *, in_contact: bool | None = None
    ) -> float:
        """One tick; returns the modified desired foot height z_plan_next + dz_d(k+1) [m].

        Args:
            force_N: landing force, positive pushing the foot up [N].
            z_plan_next_m: planned foot height for the next sample [m].
            in_contact: contact-phase flag; ``None`` means always eligible.
        """
        p = self.params
        f = check_range("force_N", force_N, unit="N")
        z2 = check_range("z_plan_next_m", z_plan_next_m, unit="m")
        self.sigma = 0.0 if in_contact is False else float(self.switch(f))
        dz = damping_step(self.dz, self.sigma, p.v_mps, p.omega_per_s, p.dt)
        if p.max_offset_m is not None:
            dz = min(dz, p.max_offset_m)
        self.dz = dz
        return z2 + dz

    def land(self, force_N: float, z_plan_next_m: float, *, phase: ContactPhase) -> LandingOutput:
        """:class:`~bipedlab.control.LandingController` tick: :meth:`step` with the switch
        enabled in the contact phase only (seed 000 Fig. 7); energy and dz_pc are NaN."""
        return LandingOutput(
            self.step(force_N, z_plan_next_m, in_contact=phase is ContactPhase.CONTACT)
        )


class NoLandingControl:
    """Baseline: follows the planned foot height unchanged (same interface)."""

    def __init__(self) -> None:
        self.dz = 0.0

    def reset(self) -> None:
        """Nothing to reset (kept for the common interface)."""
        self.dz = 0.0

    def step(
        self, force_N: float, z_plan_next_m: float = 0.0, *, in_contact: bool | None = None
    ) -> float:
        """Returns ``z_plan_next_m`` unchanged [m]."""
        check_range("force_N", force_N, unit="N")
        return check_range("z_plan_next_m", z_plan_next_m, unit="m")

    def land(self, force_N: float, z_plan_next_m: float, *, phase: ContactPhase) -> LandingOutput:
        """:class:`~bipedlab.control.LandingController` tick: the plan unchanged; energy and
        dz_pc are NaN."""
        return LandingOutput(self.step(force_N, z_plan_next_m))
