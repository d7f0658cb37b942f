"""The per-foot landing-controller interface shared by seed 000's three landing controllers.

:class:`~bipedlab.control.NoLandingControl` (the baseline),
:class:`~bipedlab.control.DampingLandingController` (eq. (12)) and
:class:`~bipedlab.control.PassivityObserverController` (PO/PC) each keep their own control law
(one law per file) and all three offer the same per-tick method
:meth:`LandingController.land`, so a loop (e.g. :class:`bipedlab.controllers.LandingWalker`)
drives any of them without knowing which it has.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol, runtime_checkable

from bipedlab.control.contact import ContactPhase

__all__ = ["LandingController", "LandingOutput"]


class LandingOutput(NamedTuple):
    """What one landing-controller tick gives (an immutable named tuple: cheap per tick).

    Fields:
        z1_next: modified desired foot height z1(k+1) [m].
        energy: observed energy W(k) of the passivity observer [J]; NaN for controllers
            without one.
        dz_pc: PC offset above the plan after the stable boundary [m]; NaN for controllers
            without a passivity controller.
    """

    z1_next: float
    energy: float = math.nan
    dz_pc: float = math.nan


@runtime_checkable
class LandingController(Protocol):
    """One foot's landing controller (seed 000 Fig. 7: landing force in, foot height out).

    Admittance causality: the (low-pass filtered) landing force of the foot and the planned
    foot height for the next sample in, the modified desired foot height out. The contact
    phase of the foot (from :class:`~bipedlab.control.ContactPhaseDetector`) is given each
    tick; each law decides in which phases it acts (damping: the contact phase only, seed 000
    Fig. 7; PO/PC: contact and support).
    """

    def reset(self) -> None:
        """Forget all state (the next tick is the first)."""
        ...

    def land(self, force_N: float, z_plan_next_m: float, *, phase: ContactPhase) -> LandingOutput:
        """One control tick.

        Args:
            force_N: landing force f1(k), positive pushing the foot up [N].
            z_plan_next_m: planned foot height z2(k+1) [m].
            phase: contact phase of the foot this tick.

        Returns:
            The modified desired height and the diagnostics of this tick.
        """
        ...
