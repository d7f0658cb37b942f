"""Time-domain passivity landing-force control (seed 000, Kim et al.): PO/PC with admittance
causality, its stable boundary and the return to the planned trajectory.

Signs (seed 000 Fig. 3b): z up, the landing force ``f`` positive when the ground pushes the foot
up. The energy that enters the foot port is ``f * dz``: positive when the foot yields (moves up
under load), negative when it "kicks" the ground (moves down under load).

Per tick ``k`` the controller receives the (low-pass filtered) landing force ``f1(k)`` and the
planned foot height for the next sample ``z2(k+1)`` and returns the modified desired height
``z1(k+1)``. Steps 1-8 of seed 000 section IV-B::

    dz1(k)    = z1(k) - z1(k-1)
    dz2(k+1)  = z2(k+1) - z1(k)
    W(k)      = W(k-1) + f1(k) dz1(k)                       (6)
    Wo(k+1)   = W(k) + f1(k) dz2(k+1)                       (7)
    dz_pc     = -Wo(k+1) / f1(k)  if Wo(k+1) < 0 else 0     (step 6)
    dz_pc     = min(dz_pc, dz_pc_MAX)                        (step 7)
    z1(k+1)   = z1(k) + dz2(k+1) + dz_pc = z2(k+1) + dz_pc  (step 8)

so ``dz_pc`` is the PC's offset of the commanded height from the plan. Decisions where the seed
is silent (all in docs/control.md): the PC acts only while ``f1 >= min_force_N`` (guard against
division by a force near zero); step 7 bounds the offset to ``[0, dz_pc_max_m]`` and, optionally,
its change per sample to ``dz_pc_rate_max_m`` in both directions; a landing is *stable* after
``stable_samples`` consecutive contact samples with ``W >= 0`` and ``|f(k)-f(k-1)| <=
settle_force_step_N``, or after ``max_contact_s`` at the latest; then the PO is reset (W = 0)
and the offset returns to the plan by seed 000 eq. (11) (optionally eq. (10) with its force term).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import NamedTuple

from bipedlab._constants import GRAVITY as G
from bipedlab._params import check_int, check_range
from bipedlab.control.contact import ContactPhase
from bipedlab.control.landing import LandingOutput

__all__ = [
    "LandingMode",
    "PassivityObserverController",
    "PoPcParams",
    "PoPcStep",
    "recovery_gains",
    "stable_boundary",
]


class LandingMode(enum.Enum):
    """State of the PO/PC landing logic (seed 000 Fig. 4: swing -> contact -> support)."""

    SWING = "swing"  #: not in contact; PO frozen; any offset returns to the plan by eq. (11)
    CONTACT = "contact"  #: contact phase: PO integrates, PC trims the foot height
    SUPPORT = "support"  #: stable landing reached: PO reset, offset returns to the plan, PC off


def recovery_gains(time_constant_s: float, dt: float) -> tuple[float, float]:
    """Gains K, D of seed 000 eq. (11) giving a critically damped discrete return.

    Eq. (11) on the offset ``e`` from the plan reads ``e(k+1) = e(k) + (1-D)(e(k)-e(k-1)) -
    K e(k)``, characteristic polynomial ``l^2 + (K + D - 2) l + (1 - D)``. A double root at
    ``rho = exp(-dt/T)`` gives ``D = 1 - rho^2`` and ``K = (1 - rho)^2``.

    Args:
        time_constant_s: T, time constant of each of the two discrete poles [s], > 0.
        dt: Sample period [s], > 0.

    Returns:
        (K, D), both dimensionless.
    """
    t = check_range("time_constant_s", time_constant_s, 0.0, lo_open=True, unit="s")
    h = check_range("dt", dt, 0.0, lo_open=True, unit="s")
    rho = math.exp(-h / t)
    return (1.0 - rho) ** 2, 1.0 - rho * rho


def stable_boundary(
    *,
    mass_kg: float,
    leg_mass_kg: float,
    sole_half_width_m: float,
    foot_separation_m: float,
    com_height_m: float,
    hip_to_support_m: float,
    dt: float,
    zmp_margin: float = 1.0,
    g: float = G,
) -> tuple[float, float]:
    """The stable boundary of seed 000 step 7, from foot size, leg mass and geometry.

    Two bounds, both keeping the ZMP inside a fraction ``zmp_margin`` of the sole half-width
    ``s`` (see docs/control.md for the derivation):

    - offset (``dz_pc_max``): a foot held ``dz`` above the plan tilts the robot by ``dz / w``
      (w: lateral foot separation) once it bears weight, moving the CoM at height ``z_c`` by
      ``z_c dz / w``; keeping that below ``margin * s`` gives ``dz_max = margin s w / z_c``.
    - rate (``dz_pc_rate_max``): a change ``d`` within one sample accelerates the leg (mass
      ``m_leg``) by about ``d / dt^2``; the reaction acts at horizontal distance ``r`` (hip to
      support-foot centre) and shifts the ZMP by ``m_leg d r / (m g dt^2)``; keeping that below
      ``margin * s`` gives ``d_max = margin s m g dt^2 / (m_leg r)``.

    Args:
        mass_kg: Total robot mass m [kg], > 0.
        leg_mass_kg: Mass of one leg m_leg [kg], in (0, m).
        sole_half_width_m: Half of the smaller sole dimension s [m], > 0.
        foot_separation_m: Lateral distance between the feet centres w [m], > 0.
        com_height_m: CoM height z_c [m], > 0.
        hip_to_support_m: Horizontal distance from the landing leg's hip to the support foot
            centre r [m], > 0.
        dt: Control period [s], > 0.
        zmp_margin: Fraction of the half-width the ZMP may use [-], in (0, 1].
        g: Gravitational acceleration [m/s^2], > 0.

    Returns:
        (dz_pc_max_m, dz_pc_rate_max_m) [m], [m per sample].
    """
    m = check_range("mass_kg", mass_kg, 0.0, lo_open=True, unit="kg")
    ml = check_range("leg_mass_kg", leg_mass_kg, 0.0, m, lo_open=True, hi_open=True, unit="kg")
    s = check_range("sole_half_width_m", sole_half_width_m, 0.0, lo_open=True, unit="m")
    w = check_range("foot_separation_m", foot_separation_m, 0.0, lo_open=True, unit="m")
    zc = check_range("com_height_m", com_height_m, 0.0, lo_open=True, unit="m")
    r = check_range("hip_to_support_m", hip_to_support_m, 0.0, lo_open=True, unit="m")
    h = check_range("dt", dt, 0.0, lo_open=True, unit="s")
    c = check_range("zmp_margin", zmp_margin, 0.0, 1.0, lo_open=True)
    gg = check_range("g", g, 0.0, lo_open=True, unit="m/s^2")
    return c * s * w / zc, c * s * m * gg * h * h / (ml * r)


@dataclass(frozen=True)
class PoPcParams:
    """Parameters of :class:`PassivityObserverController`.

    Fields:
        dt: control period T [s], > 0.
        dz_pc_max_m: stable boundary of step 7, the largest PC offset above the plan [m], > 0.
        dz_pc_rate_max_m: largest change of the PC offset per sample [m], > 0, or ``None`` for no
            rate limit (the seed's printed algorithm).
        min_force_N: force below which the PC does not act (division guard) and the foot counts as
            not in contact when no contact flag is given [N], > 0.
        stable_samples: consecutive contact samples with W >= 0 and a settled force after which
            the landing counts as stable [-], >= 1.
        settle_force_step_N: largest |f(k) - f(k-1)| of a settled force [N per sample], > 0.
        max_contact_s: longest contact phase before the landing is declared stable anyway [s],
            > 0.
        recovery_K: proportional gain K of eq. (11) [-]; with D, in the discrete stability region
            0 < D < 2, 0 < K < 4 - 2 D.
        recovery_D: differential gain D of eq. (11) [-].
        recovery_tol_m: offset below which (with its last change) recovery is complete and the
            offset is set exactly to zero [m], >= 0.
        mass_kg: robot mass m for the force term of eq. (10) [kg], > 0, or ``None`` to use
            eq. (11) (the seed's law after a stable landing).
        g: gravitational acceleration [m/s^2], > 0.
    """

    dt: float
    dz_pc_max_m: float
    dz_pc_rate_max_m: float | None = None
    min_force_N: float = 1.0
    stable_samples: int = 5
    settle_force_step_N: float = 0.5
    max_contact_s: float = 0.15
    recovery_K: float = 0.00906
    recovery_D: float = 0.181
    recovery_tol_m: float = 1e-6
    mass_kg: float | None = None
    g: float = G

    def __post_init__(self) -> None:
        check_range("dt", self.dt, 0.0, lo_open=True, unit="s")
        check_range("dz_pc_max_m", self.dz_pc_max_m, 0.0, lo_open=True, unit="m")
        if self.dz_pc_rate_max_m is not None:
            check_range("dz_pc_rate_max_m", self.dz_pc_rate_max_m, 0.0, lo_open=True, unit="m")
        check_range("min_force_N", self.min_force_N, 0.0, lo_open=True, unit="N")
        check_int("stable_samples", self.stable_samples, 1)
        check_range("settle_force_step_N", self.settle_force_step_N, 0.0, lo_open=True, unit="N")
        check_range("max_contact_s", self.max_contact_s, 0.0, lo_open=True, unit="s")
        d = check_range("recovery_D", self.recovery_D, 0.0, 2.0, lo_open=True, hi_open=True)
        check_range("recovery_K", self.recovery_K, 0.0, 4.0 - 2.0 * d, lo_open=True, hi_open=True)
        check_range("recovery_tol_m", self.recovery_tol_m, 0.0, unit="m")
        if self.mass_kg is not None:
            check_range("mass_kg", self.mass_kg, 0.0, lo_open=True, unit="kg")
        check_range("g", self.g, 0.0, lo_open=True, unit="m/s^2")

    @classmethod
    def from_paper(cls, dt: float = 0.005) -> PoPcParams:
        """HanSaRam-VII (seed 000 section V): 5.3 kg, 4 cm x 6 cm sole, 5 ms control period.

        The seed gives neither the boundary nor the recovery gains. Assumptions (docs/control.md):
        leg mass 1.0 kg, lateral foot separation 0.07 m, CoM height 0.25 m, hip to support-foot
        centre 0.05 m, ZMP margin 1 (the ZMP reaches the sole edge at the bound); recovery
        critically damped with 50 ms poles; stable after 5 samples (the seed's "five steps
        (25 ms)"); min force 2 % of the weight.
        """
        h = check_range("dt", dt, 0.0, lo_open=True, unit="s")
        dz_max, dz_rate = stable_boundary(
            mass_kg=5.3,
            leg_mass_kg=1.0,
            sole_half_width_m=0.02,
            foot_separation_m=0.07,
            com_height_m=0.25,
            hip_to_support_m=0.05,
            dt=h,
        )
        k, d = recovery_gains(0.05, h)
        return cls(
            dt=h,
            dz_pc_max_m=dz_max,
            dz_pc_rate_max_m=dz_rate,
            min_force_N=0.02 * 5.3 * G,
            recovery_K=k,
            recovery_D=d,
        )


class PoPcStep(NamedTuple):
    """What one PO/PC tick computed (for logging and figures; an immutable named tuple, cheap
    per tick).

    Fields:
        z1_next: modified desired foot height z1(k+1) [m].
        dz_pc: PC output (offset above the plan) after step 7 [m].
        dz_pc_raw: PC output of step 6 before the boundary [m].
        energy: observed energy W(k) [J].
        energy_predicted: one-step prediction Wo(k+1) [J].
        mode: landing mode after this tick.
    """

    z1_next: float
    dz_pc: float
    dz_pc_raw: float
    energy: float
    energy_predicted: float
    mode: LandingMode


class PassivityObserverController:
    """PO/PC landing-force controller for one foot (seed 000 section IV, steps 1-8).

    Admittance causality: measured landing force in, modified foot height out.

    Args:
        params: The :class:`PoPcParams`.
    """

    def __init__(self, params: PoPcParams) -> None:
        self.params = params
        self.reset()

    def reset(self, z0: float | None = None) -> None:
        """Forget all state.

        Args:
            z0: initial foot height z1(0) = z1(-1) [m]; ``None`` takes the first plan value.
        """
        self._z1: float | None = None if z0 is None else check_range("z0", z0, unit="m")
        self._z1_prev: float | None = self._z1
        self._zm_prev: float | None = None
        self._offset_prev = 0.0  # offset e(k-1) = z1(k-1) - z2(k-1), for eq. (11)
        self._offset = 0.0  # offset e(k) = z1(k) - z2(k)
        self._w = 0.0
        self._f_prev: float | None = None
        self._settled = 0
        self._contact_samples = 0
        self.mode = LandingMode.SWING
        self.last: PoPcStep | None = None

    @property
    def energy(self) -> float:
        """The observed energy W(k) [J]."""
        return self._w

    def step(
        self,
        force_N: float,
        z_plan_next_m: float,
        *,
        in_contact: bool | None = None,
        z_measured_m: float | None = None,
        total_force_N: float | None = None,
    ) -> float:
        """One control tick.

        Args:
            force_N: landing force f1(k) (low-pass filtered), positive pushing the foot up [N].
            z_plan_next_m: planned foot height z2(k+1) [m].
            in_contact: contact flag (e.g. from :class:`ContactPhaseDetector`); ``None`` means
                ``force_N >= min_force_N``.
            z_measured_m: measured foot height z(k) [m]; if given the PO uses its increments for
                dz1(k) instead of the commanded ones.
            total_force_N: total vertical ground force for the force term of eq. (10) (used only
                when ``params.mass_kg`` is set) [N].

        Returns:
            The modified desired foot height z1(k+1) [m].
        """
        p = self.params
        f = check_range("force_N", force_N, unit="N")
        z2n = check_range("z_plan_next_m", z_plan_next_m, unit="m")
        contact = (f >= p.min_force_N) if in_contact is None else bool(in_contact)
        if self._z1 is None:
            self._z1 = self._z1_prev = z2n
        z1, z1p = self._z1, self._z1_prev
        assert z1 is not None and z1p is not None
        if z_measured_m is not None:
            zm = check_range("z_measured_m", z_measured_m, unit="m")
            dz1 = 0.0 if self._zm_prev is None else zm - self._zm_prev
            self._zm_prev = zm
        else:
            dz1 = z1 - z1p  # step 2
        # Mode transitions decided on this tick's measurements.
        if contact and self.mode is LandingMode.SWING:
            self.mode = LandingMode.CONTACT
            self._settled = 0
            self._contact_samples = 0
        elif not contact and self.mode is not LandingMode.SWING:
            self.mode = LandingMode.SWING  # W is kept (frozen) through a bounce
            self._offset_prev = self._offset  # the return starts at rest (no PC velocity)
        dz2 = z2n - z1  # step 2
        raw = 0.0
        if self.mode is LandingMode.CONTACT:
            self._w += f * dz1  # step 4, eq. (6)
            wo = self._w + f * dz2  # step 5, eq. (7)
            if wo < 0.0 and f >= p.min_force_N:
                raw = -wo / f  # step 6 (guarded)
            dz_pc = min(max(raw, 0.0), p.dz_pc_max_m)  # step 7
            if p.dz_pc_rate_max_m is not None:
                r = p.dz_pc_rate_max_m
                dz_pc = min(max(dz_pc, self._offset - r), self._offset + r)
            z1n = z2n + dz_pc  # step 8
            new_offset = dz_pc
            # Stable-landing test (docs/control.md).
            self._contact_samples += 1
            fstep = math.inf if self._f_prev is None else abs(f - self._f_prev)
            if self._w >= 0.0 and fstep <= p.settle_force_step_N:
                self._settled += 1
            else:
                self._settled = 0
            if self._settled >= p.stable_samples or self._contact_samples * p.dt >= p.max_contact_s:
                self.mode = LandingMode.SUPPORT
                self._w = 0.0  # PO reset (seed 000 section IV-C)
                self._offset = new_offset  # the return of eq. (11) starts at rest
        else:
            wo = self._w  # no prediction outside the contact phase
            new_offset = self._recover(f if total_force_N is None else total_force_N)
            dz_pc = new_offset
            z1n = z2n + new_offset
        self._f_prev = f
        self._offset_prev, self._offset = self._offset, new_offset
        self._z1_prev, self._z1 = z1, z1n
        self.last = PoPcStep(z1n, dz_pc, raw, self._w, wo, self.mode)
        return z1n

    def land(self, force_N: float, z_plan_next_m: float, *, phase: ContactPhase) -> LandingOutput:
        """:class:`~bipedlab.control.LandingController` tick: :meth:`step` with the foot in
        contact in the contact and support phases; gives W(k) and the PC offset."""
        z1n = self.step(force_N, z_plan_next_m, in_contact=phase is not ContactPhase.SWING)
        last = self.last
        assert last is not None  # set by step()
        return LandingOutput(z1n, self._w, last.dz_pc)

    def _recover(self, total_force_N: float) -> float:
        """Offset e(k+1) by eq. (11) (or (10) with its force term), reference offset 0."""
        p = self.params
        e, ep = self._offset, self._offset_prev
        if e == 0.0 and ep == 0.0:
            return 0.0
        # COG deviation x = -e; eq. (10): dx(k+1) = dx(k) + (f/m - g) T^2 + K (-x) + D (-dx)
        force_term = 0.0
        if p.mass_kg is not None:
            force_term = (total_force_N / p.mass_kg - p.g) * p.dt * p.dt
        en = e + (1.0 - p.recovery_D) * (e - ep) - p.recovery_K * e - force_term
        if abs(en) <= p.recovery_tol_m and abs(en - e) <= p.recovery_tol_m:
            return 0.0
        return en
