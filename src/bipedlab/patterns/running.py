"""A dynamically consistent running (and stepping-in-place) pattern for a biped (seed 001).

Seed 001 generated HRP-2LR's running pattern by resolved momentum control (RMC). bipedlab uses a
**CoM-based point-foot model** instead (a spring-mass-like vertical profile with a variable-height
linear inverted pendulum horizontally); ``docs/running.md`` says why. The model:

* **Vertical**: during a support phase of length ``T_s`` the designed vertical force is
  ``f_z = m g (b + A sin(pi tau / T_s))``; during the phase between supports (flight of length
  ``T_f``, ``b = 0``; or, for stepping in place, double support of length ``T_d`` with
  ``f_z = m g b``) it is ``m g b``. ``A = (1 - b)(T_s + T_n) pi / (2 T_s)`` balances gravity's
  impulse over the cycle, so the vertical motion is periodic; in flight the CoM is ballistic
  (``z'' = -g`` exactly, closed form).
* **Horizontal**: the ground force points from the ZMP ``p`` (the sole centre in single support)
  to the CoM, ``f_xy = f_z (c_xy - p) / c_z``: the moment about the CoM is zero, so the designed
  angular momentum about the CoM is identically zero (seed 001: "angular momentum kept near
  zero"). ``c_xy'' = (f_z / (m c_z)) (c_xy - p)`` is linear in ``c_xy`` for the prescribed
  ``f_z, c_z``, so the periodic gait, the start from standing and the stop are found by linear
  algebra (superposition of a few RK4 integrations), not by iterative shooting.
* **Start and stop**: stand -> double support (ZMP moves toward the first support foot, CoM
  height constant) -> a first single support whose force goes from ``m g`` to the periodic
  lift-off value (the double support's ZMP: the least-squares-closest to the feet's midpoint
  that meets the end state, six bases) -> the periodic gait -> a last single support that is
  the first one mirrored
  and time-reversed -> double support to rest (the start's mirror image) -> stand. Time reversal
  with ``x -> -x`` maps solutions of the model onto solutions, so the stop is exact.
* **Feet**: the support foot stays on its foothold (flat); a swing foot moves from lift-off to
  touchdown with a quintic horizontally and a ``64 h s^3 (1-s)^3`` bump vertically (zero
  velocity and acceleration at both ends).
* **Outputs** for the stabiliser: phase (``RunPhase``: RIGHT, LEFT, DOUBLE, FLIGHT), designed
  forces ``f_d`` and moments ``tau_d`` per foot (about the sole centre), body posture (upright)
  and angular velocity (zero), joint angles by IK.

Feet arrays are ordered **left, right** (:data:`FEET` = ``kinematics.LEG_ORDER``, as joint
angles ``q``, simulator logs and the running stabiliser's inputs in :mod:`bipedlab.control`;
seed 001's numbering of the feet is mapped in :mod:`bipedlab.control.distribution`).
Never imports MuJoCo.

This module re-exports the running pattern's public names; the code lives in private modules,
one idea each: ``_running_params`` (:class:`RunningPatternParams`), ``_running_com`` (the CoM
generator: vertical profiles, RK4, periodic gait, start), ``_running_feet`` (footholds and swing
trajectories), ``_running_pattern`` (:class:`RunningPattern`, :data:`FEET`,
:data:`PHASE_CODES`, IK), ``_mass_model`` (:class:`MassModel`, :func:`whole_body_momentum`),
``_running_momentum`` (the momentum-consistent variant of :meth:`RunningPattern.solve_ik`),
``_running_assembly`` (:func:`running_pattern`) and ``_running_replan`` (:func:`regenerate_com`).
"""

from bipedlab.patterns._mass_model import MassModel, whole_body_momentum
from bipedlab.patterns._running_assembly import running_pattern
from bipedlab.patterns._running_params import RunningPatternParams
from bipedlab.patterns._running_pattern import FEET, PHASE_CODES, RunningPattern
from bipedlab.patterns._running_replan import RegeneratedCom, regenerate_com

__all__ = [
    "FEET",
    "PHASE_CODES",
    "MassModel",
    "RunningPattern",
    "RunningPatternParams",
    "RegeneratedCom",
    "regenerate_com",
    "running_pattern",
    "whole_body_momentum",
]
