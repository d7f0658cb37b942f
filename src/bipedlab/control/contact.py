"""Contact-phase detection from low-pass filtered FSR signals (seed 000 Fig. 4 and Fig. 7).

The sum of a foot's FSR readings is low-passed (:class:`FirstOrderLowPass`) and a small state
machine with hysteresis gives the phase of seed 000 Fig. 4::

    SWING   -> CONTACT  when f_lp >= touchdown_N                      (landing detected)
    CONTACT -> SUPPORT  when f_lp >= support_N and |df_lp/dt| <= settle_rate_N_per_s,
                        or after max_contact_s in CONTACT
    CONTACT/SUPPORT -> SWING when f_lp < liftoff_N (liftoff_N < touchdown_N: hysteresis)
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from bipedlab._constants import GRAVITY as G
from bipedlab._errors import ParameterError
from bipedlab._params import check_range
from bipedlab._typing import FloatArray
from bipedlab.control.filters import FirstOrderLowPass

__all__ = ["ContactPhase", "ContactPhaseDetector", "ContactPhaseParams"]


class ContactPhase(enum.Enum):
    """Phase of one foot (seed 000 Fig. 4)."""

    SWING = "swing"
    CONTACT = "contact"
    SUPPORT = "support"


@dataclass(frozen=True)
class ContactPhaseParams:
    """Parameters of :class:`ContactPhaseDetector`.

    Fields:
        dt: sample period [s], > 0.
        filter_time_constant_s: time constant of the FSR low-pass [s], >= 0.
        touchdown_N: filtered force that starts the contact phase [N], > liftoff_N.
        liftoff_N: filtered force below which the foot is in swing [N], >= 0.
        support_N: filtered force from which a settled foot is in support [N], >= touchdown_N.
        settle_rate_N_per_s: largest |df/dt| of a settled force [N/s], > 0.
        max_contact_s: longest contact phase before support is declared [s], > 0.
    """

    dt: float
    filter_time_constant_s: float
    touchdown_N: float
    liftoff_N: float
    support_N: float
    settle_rate_N_per_s: float
    max_contact_s: float = 0.15

    def __post_init__(self) -> None:
        check_range("dt", self.dt, 0.0, lo_open=True, unit="s")
        check_range("filter_time_constant_s", self.filter_time_constant_s, 0.0, unit="s")
        check_range("liftoff_N", self.liftoff_N, 0.0, unit="N")
        check_range("touchdown_N", self.touchdown_N, self.liftoff_N, lo_open=True, unit="N")
        if self.support_N < self.touchdown_N:
            raise ParameterError(
                "support_N", f">= touchdown_N = {self.touchdown_N:g} N", self.support_N
            )
        check_range("support_N", self.support_N, unit="N")
        check_range("settle_rate_N_per_s", self.settle_rate_N_per_s, 0.0, lo_open=True, unit="N/s")
        check_range("max_contact_s", self.max_contact_s, 0.0, lo_open=True, unit="s")

    @classmethod
    def for_weight(
        cls,
        mass_kg: float,
        dt: float,
        *,
        filter_time_constant_s: float = 0.01,
    ) -> ContactPhaseParams:
        """Thresholds as fractions of the robot weight m g (seed 000 gives none; docs/control.md).

        touchdown 5 %, liftoff 2 %, support 40 % of m g; settled when |df/dt| <= 2 m g per s;
        10 ms FSR low-pass (a few samples at 5 ms, well below the 25 ms the PO/PC needs).
        """
        m = check_range("mass_kg", mass_kg, 0.0, lo_open=True, unit="kg")
        w = m * G
        return cls(
            dt=dt,
            filter_time_constant_s=filter_time_constant_s,
            touchdown_N=0.05 * w,
            liftoff_N=0.02 * w,
            support_N=0.4 * w,
            settle_rate_N_per_s=2.0 * w,
        )


class ContactPhaseDetector:
    """Per-foot swing/contact/support detector from FSR readings.

    Args:
        params: The :class:`ContactPhaseParams`.
    """

    def __init__(self, params: ContactPhaseParams) -> None:
        self.params = params
        self._lpf = FirstOrderLowPass(params.filter_time_constant_s, params.dt)
        self.reset()

    def reset(self, force_N: float = 0.0) -> None:
        """Start with the filter at ``force_N``: SUPPORT if it is >= support_N, else SWING."""
        f = check_range("force_N", force_N, unit="N")
        self._lpf.reset(f)
        self.force = f
        self.touchdown = False
        self._contact_samples = 0
        self.phase = ContactPhase.SUPPORT if f >= self.params.support_N else ContactPhase.SWING

    @property
    def in_contact(self) -> bool:
        """Whether the foot is in CONTACT or SUPPORT."""
        return self.phase is not ContactPhase.SWING

    def step(self, fsr: float | FloatArray) -> ContactPhase:
        """One tick with the FSR readings of the foot (one value or an array, summed) [N]."""
        p = self.params
        raw = float(np.sum(np.asarray(fsr, dtype=float)))
        check_range("fsr", raw, unit="N")
        prev = self.force
        f = float(self._lpf.step(raw))
        self.force = f
        rate = (f - prev) / p.dt
        self.touchdown = False
        if self.phase is ContactPhase.SWING:
            if f >= p.touchdown_N:
                self.phase = ContactPhase.CONTACT
                self.touchdown = True
                self._contact_samples = 0
        elif f < p.liftoff_N:
            self.phase = ContactPhase.SWING
        elif self.phase is ContactPhase.CONTACT:
            self._contact_samples += 1
            settled = f >= p.support_N and abs(rate) <= p.settle_rate_N_per_s
            if settled or self._contact_samples * p.dt >= p.max_contact_s:
                self.phase = ContactPhase.SUPPORT
        return self.phase
