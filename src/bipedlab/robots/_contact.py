"""Sole-floor contact parameters: friction that takes effect, sole compliance and damping.

Two contact models are written by :func:`bipedlab.robots.build_mjcf`:

* ``rigid`` - the contact of bipedlab up to issue 10, kept so that experiments pinned to the
  ideal plant do not change: sliding friction only (``condim`` 3, pyramidal cone), a critically
  damped contact (MuJoCo ``solref`` 12.5 ms, damping ratio 1: the value that acted before, the
  mean of the sole's 5 ms and the floor's default 20 ms), no restitution.
* ``compliant`` - sliding and torsional friction (``condim`` 4, elliptic cone: Coulomb's
  isotropic cone rather than the four-sided pyramid, whose limit is 1/sqrt(2) of mu at 45 deg
  from its axes), and a sole with its own stiffness and an under-critical damping ratio, so a
  sole dropped on the floor bounces (:attr:`ContactParams.restitution`).

In both models the sole geoms carry MuJoCo ``priority`` 1 and the floor 0. MuJoCo then takes
condim, friction, solref and solimp of a sole-floor contact from the sole alone; without it
(equal priorities) it takes the element-wise maximum of the two geoms' friction, so the floor's
default 1.0 overrode every sole friction below 1 (the bug of issue 10: mu = 0.3 acted as 1.0).

No rolling friction (``condim`` 6): a flat sole resists rolling about its edges through its
several contact points already; MuJoCo's rolling friction models the deformation loss of a
rolling ball or wheel, which a sole that rocks on an edge does not have.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bipedlab._errors import ParameterError
from bipedlab._params import check_range

__all__ = ["CONTACT_MODELS", "ContactParams", "restitution_of_damping_ratio"]

#: The contact models :func:`bipedlab.robots.build_mjcf` can write.
CONTACT_MODELS = ("rigid", "compliant")


def restitution_of_damping_ratio(zeta: float) -> float:
    """Coefficient of restitution of a linear spring-damper contact with damping ratio
    ``zeta`` [-]: the velocity ratio over one half period of the damped oscillation,
    ``exp(-pi zeta / sqrt(1 - zeta^2))`` (0 for ``zeta >= 1``)."""
    if zeta >= 1.0:
        return 0.0
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))


@dataclass(frozen=True)
class ContactParams:
    """The compliant sole-floor contact of one robot.

    MuJoCo's soft contact is a linear spring-damper in the penetration depth, scaled by the
    effective mass of the contact: ``solref = (timeconst, dampratio)`` gives the natural
    frequency ``1 / (timeconst dampratio)`` and the damping ratio ``dampratio``. A sole dropped
    flat on the floor therefore bounces with a restitution close to
    :func:`restitution_of_damping_ratio` (``solimp``'s impedance ramp moves it a little; the
    drop test of ``bipedlab robots characterise`` measures it).

    The robots' values follow one rule: the sole as stiff as the explicit integration of the
    contact allows, ``omega dt = dt / (timeconst dampratio) = 0.2`` (at ``omega dt`` = 0.67 a
    sole resting on the floor kept hopping in a numerical limit cycle; at 0.2 it settles), and
    ``dampratio`` 0.5 for a restitution of 0.16 (linear model). Real rubber soles are stiffer
    (a 2 mm pad of a 1-5 MPa rubber under a 6 x 4 cm sole: 1-6e6 N/m, ~1000 rad/s under
    hansaram7's 5.3 kg, against 200 rad/s here), so the simulated peak forces are lower than a
    rigid-block estimate would give.

    Attributes:
        sole_timeconst_s: MuJoCo contact time constant [s], > 0 (at least twice the physics
            step, as MuJoCo requires for a stable soft contact).
        sole_dampratio: damping ratio of the sole contact [-], in (0, 1].
        torsional_patch_m: radius of the contact patch around each contact point [m], >= 0:
            each point resists spinning up to ``(2/3) mu a N`` (uniform pressure on a disc of
            radius ``a``), MuJoCo's torsional friction coefficient ``(2/3) mu a``.
    """

    sole_timeconst_s: float = 0.01
    sole_dampratio: float = 0.5
    torsional_patch_m: float = 0.005

    def __post_init__(self) -> None:
        check_range("sole_timeconst_s", self.sole_timeconst_s, 0.0, 0.1, lo_open=True, unit="s")
        check_range("sole_dampratio", self.sole_dampratio, 0.0, 1.0, lo_open=True)
        check_range("torsional_patch_m", self.torsional_patch_m, 0.0, 0.05, unit="m")

    @property
    def restitution(self) -> float:
        """Restitution of the linear contact model [-] (see
        :func:`restitution_of_damping_ratio`)."""
        return restitution_of_damping_ratio(self.sole_dampratio)

    def torsional_coefficient(self, mu: float) -> float:
        """MuJoCo's torsional friction coefficient for sliding friction ``mu`` [m]."""
        return 2.0 / 3.0 * mu * self.torsional_patch_m


def check_contact_model(name: str) -> str:
    """``name`` if it is one of :data:`CONTACT_MODELS`.

    Raises:
        ParameterError: otherwise.
    """
    if name not in CONTACT_MODELS:
        raise ParameterError("contact", f"one of {list(CONTACT_MODELS)}", name)
    return name
