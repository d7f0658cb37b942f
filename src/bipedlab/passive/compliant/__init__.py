"""Compliant-contact cross-check of the rigid-impact passive gaits (seed 002's ADAMS model).

The rigid models (:mod:`bipedlab.passive.compass`, :mod:`bipedlab.passive.kneed`) treat heel
strike and knee strike as instantaneous plastic impacts and the stance foot as a pin (or a rolling
arc). Seed 002 simulated its walker in ADAMS instead, with the ``IMPACT`` contact force law. This
module simulates the same walkers as *floating-base* planar chains (hip position free, every link
angle free, a knee joint per leg with a stiff damped stop) whose feet touch a compliant ground:

* normal force (ADAMS ``IMPACT``): ``F_n = max(0, k delta^e + STEP(delta, 0, 0, d_max, c_max)
  delta_dot)`` while the penetration ``delta > 0``;
* tangential force: a stiff spring-damper on the contact's slip displacement while it sticks,
  limited to Coulomb's ``mu F_n`` (the anchor slides when the limit is reached);
* knee: the same ``IMPACT`` law in rotation against hyperextension; after the knee has reached
  the stop it *latches* (the law also resists flexion) until its foot lifts off.

It starts from a rigid gait state, lifted to the floating base, runs fixed-step RK4 for a number
of strides, detects heel strikes (touchdowns of the swing foot) and reports per stride the period,
step length and energy lost, compared with the rigid gait. Model, values and every assumption:
``docs/passive_compliant.md``.

Example:
    >>> from bipedlab.passive import get_model
    >>> from bipedlab.passive.compliant import compliant_cross_check
    >>> r = compliant_cross_check(get_model("compass"), strides=10)  # doctest: +SKIP
    >>> r.period_rel_diff  # doctest: +SKIP
"""

from bipedlab.passive.compliant._chain import (
    FloatingBase,
    energy_of,
    floating_base,
    lift_state,
    numeric_mass_matrix,
)
from bipedlab.passive.compliant._contact import (
    FrictionParams,
    ImpactParams,
    KneeStopParams,
    SimSettings,
    adams_step,
    impact_force,
)
from bipedlab.passive.compliant._cross_check import (
    CrossCheckResult,
    compliant_cross_check,
    fig_cross_check,
)
from bipedlab.passive.compliant._simulate import (
    CompliantRun,
    simulate_compliant,
    simulate_floating,
)

__all__ = [
    "CompliantRun",
    "CrossCheckResult",
    "FloatingBase",
    "FrictionParams",
    "ImpactParams",
    "KneeStopParams",
    "SimSettings",
    "adams_step",
    "compliant_cross_check",
    "energy_of",
    "fig_cross_check",
    "floating_base",
    "impact_force",
    "lift_state",
    "numeric_mass_matrix",
    "simulate_compliant",
    "simulate_floating",
]
