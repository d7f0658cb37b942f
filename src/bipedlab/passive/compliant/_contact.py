"""Contact laws of the compliant ground and the knee stops, and their parameters.

ADAMS ``IMPACT`` normal force, Coulomb-limited stick spring for friction, the same ``IMPACT`` law
in rotation for the knee stops; ``SimSettings`` for the integration (see
``docs/passive_compliant.md`` for every value and assumption).
"""

from __future__ import annotations

from dataclasses import dataclass

from bipedlab._errors import ParameterError
from bipedlab._params import check_int, check_range
from bipedlab.passive.compliant import _core as core


@dataclass(frozen=True)
class ImpactParams:
    """ADAMS ``IMPACT`` contact law of the foot–ground contact (normal direction).

    ``F_n = max(0, k delta^e + STEP(delta, 0, 0, d_max, c_max) * delta_dot)`` for ``delta > 0``.

    Attributes:
        k: Stiffness [N/m^e], > 0.
        e: Force exponent [-], >= 1.
        c_max: Damping coefficient at full damping [N s/m], >= 0.
        d_max: Penetration at which the damping reaches ``c_max`` [m], > 0.
    """

    k: float = 1e8
    e: float = 1.5
    c_max: float = 1e4
    d_max: float = 1e-4

    def __post_init__(self) -> None:
        check_range("k", self.k, 0.0, lo_open=True, unit="N/m^e")
        check_range("e", self.e, 1.0, 5.0, unit="")
        check_range("c_max", self.c_max, 0.0, unit="N s/m")
        check_range("d_max", self.d_max, 0.0, 1.0, lo_open=True, unit="m")

    @classmethod
    def adams_seed002(cls) -> ImpactParams:
        """Seed 002, Sec. 3 (ADAMS IMPACT settings): stiffness 1e8, force exponent 1.5, damping
        1e4 N s/m, full-damping penetration depth printed "10^4 m" — read as 1e-4 m (a 10 km
        penetration is impossible; 1e-4 m is the ADAMS default-order value for metals and rubber).
        """
        return cls(k=1e8, e=1.5, c_max=1e4, d_max=1e-4)


@dataclass(frozen=True)
class FrictionParams:
    """Tangential foot–ground contact: stick spring-damper limited by Coulomb friction.

    While sticking, ``F_t = -k_t z - c_t v_t`` (``z``: slip displacement since touchdown, ``v_t``:
    slip velocity of the contact point), clipped to ``|F_t| <= mu F_n``; when the spring force
    alone exceeds ``mu F_n`` the anchor slides so that ``k_t |z| = mu F_n``.

    Attributes:
        mu: Coulomb friction coefficient [-], > 0.
        k_t: Tangential stick stiffness [N/m], > 0.
        c_t: Tangential stick damping [N s/m], >= 0.
    """

    mu: float = 1.0
    k_t: float = 1e6
    c_t: float = 1e4

    def __post_init__(self) -> None:
        check_range("mu", self.mu, 0.0, 10.0, lo_open=True, unit="")
        check_range("k_t", self.k_t, 0.0, lo_open=True, unit="N/m")
        check_range("c_t", self.c_t, 0.0, unit="N s/m")

    @classmethod
    def default(cls) -> FrictionParams:
        """Our choice (the seed gives no friction settings and assumes no slip): mu = 1.0,
        k_t = 1e6 N/m (stick deflection ~0.1 mm under the walkers' loads), c_t = 100 N s/m."""
        return cls()


@dataclass(frozen=True)
class KneeStopParams:
    """Knee stop: the ``IMPACT`` law in rotation on the knee angle ``phi = th_shank - th_thigh``.

    ``tau = -max(0, k phi^e + STEP(phi, 0, 0, d_max, c_max) phi_dot)`` for ``phi > 0``
    (hyperextension); when latched also ``+max(0, k (-phi)^e - STEP(-phi, ...) phi_dot)`` for
    ``phi < 0``. A knee latches on reaching the stop after having been flexed by more than
    ``phi_arm``, and unlatches when its foot lifts off the ground.

    Attributes:
        k: Stiffness [N m/rad^e], > 0.
        e: Exponent [-], >= 1.
        c_max: Full damping [N m s/rad], >= 0.
        d_max: Angle of full damping [rad], > 0.
        phi_arm: Flexion that arms the latch [rad], > 0.
        latch: Whether the knee latches (``False``: one-sided stop only).
    """

    k: float = 1e5
    e: float = 1.0
    c_max: float = 50.0
    d_max: float = 1e-3
    phi_arm: float = 1e-2
    latch: bool = True

    def __post_init__(self) -> None:
        check_range("k", self.k, 0.0, lo_open=True, unit="N m/rad^e")
        check_range("e", self.e, 1.0, 5.0, unit="")
        check_range("c_max", self.c_max, 0.0, unit="N m s/rad")
        check_range("d_max", self.d_max, 0.0, 1.0, lo_open=True, unit="rad")
        check_range("phi_arm", self.phi_arm, 0.0, 1.0, lo_open=True, unit="rad")

    @classmethod
    def default(cls) -> KneeStopParams:
        """Our choice (seed 002 describes a knee that locks; values are not given): k = 1e5
        N m/rad, linear, c_max = 50 N m s/rad reached at 1e-3 rad, latch armed by 0.01 rad of
        flexion. With the seed-002 shank (inertia about the knee 0.0247 kg m^2) the stop's natural
        period is 3.1 ms and its damping ratio 0.5; once latched the knee cannot rebound, so the
        shank's relative motion dies out within ~10 ms: a near-plastic knee strike."""
        return cls()


@dataclass(frozen=True)
class SimSettings:
    """Integration settings of the compliant simulation.

    Attributes:
        dt: Fixed RK4 time step [s], in (0, 1e-3].
        record_every: Record every this many steps [-], >= 1.
        stride_time_limit: Longest stride before TIMEOUT [s], > 0.
        precompress: Start with the stance foot pressed in by its static penetration under the
            walker's weight (reduces the start-up transient).
    """

    dt: float = 1e-5
    record_every: int = 10
    stride_time_limit: float = 5.0
    precompress: bool = True

    def __post_init__(self) -> None:
        check_range("dt", self.dt, 0.0, 1e-3, lo_open=True, unit="s")
        check_int("record_every", self.record_every, 1, 10**6)
        check_range("stride_time_limit", self.stride_time_limit, 0.0, lo_open=True, unit="s")


def adams_step(x: float, x0: float, h0: float, x1: float, h1: float) -> float:
    """ADAMS ``STEP`` function (cubic, C1)."""
    for name, v in (("x", x), ("x0", x0), ("h0", h0), ("x1", x1), ("h1", h1)):
        check_range(name, v)
    if not x1 > x0:
        raise ParameterError("x1", f"> x0 = {x0:g}", x1)
    return float(core.adams_step(float(x), float(x0), float(h0), float(x1), float(h1)))


def impact_force(delta: float, delta_dot: float, params: ImpactParams | None = None) -> float:
    """ADAMS ``IMPACT`` normal force [N] at penetration ``delta`` [m] and rate ``delta_dot``
    [m/s] (positive = moving into the ground)."""
    p = params or ImpactParams.adams_seed002()
    check_range("delta", delta, unit="m")
    check_range("delta_dot", delta_dot, unit="m/s")
    return float(core.impact_force(float(delta), float(delta_dot), p.k, p.e, p.c_max, p.d_max))
