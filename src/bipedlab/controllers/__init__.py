"""bipedlab.controllers: the composed controllers a robot runs (pure numpy, never imports MuJoCo).

Below :mod:`bipedlab.sim` and above the laws of :mod:`bipedlab.control`: each controller here is
a :class:`Controller` - ``reset()``, ``initial_q()``, ``step(obs) -> JointCommand`` - fed with
an :class:`Observation` (sensor readings) once per control period, so the same object runs in
the simulator (:func:`bipedlab.sim.run_closed_loop`), on a robot, or on recorded data.

* :class:`WalkingController` - walking-pattern playback through IK with ZMP/DCM body-shift
  feedback and foot damping;
* :class:`LandingWalker` - seed 000 Fig. 7: the walker plus per-foot contact detection and a
  landing controller (none, damping, PO/PC through :class:`bipedlab.control.LandingController`);
* :class:`RunningController` - seed 001: a running pattern open loop or through the running
  stabiliser (designed by :func:`make_stabilizer`, :func:`build_pattern`).
"""

from bipedlab.controllers._protocol import Controller
from bipedlab.controllers._running_design import (
    CONTACT_FRACTION,
    MOMENTUM_ITERATIONS,
    DesignRelativeAbsorber,
    build_pattern,
    leg_stiffness,
    make_stabilizer,
    mass_model,
    stabilizer_params,
)
from bipedlab.controllers._types import JointCommand, Observation
from bipedlab.controllers.landing import LandingWalker, make_landing_controller
from bipedlab.controllers.running import KALMAN, RunningController
from bipedlab.controllers.walking import (
    WalkingController,
    WalkingControllerParams,
    robot_stiffness,
)

__all__ = [
    "CONTACT_FRACTION",
    "KALMAN",
    "MOMENTUM_ITERATIONS",
    "Controller",
    "DesignRelativeAbsorber",
    "JointCommand",
    "LandingWalker",
    "Observation",
    "RunningController",
    "WalkingController",
    "WalkingControllerParams",
    "build_pattern",
    "leg_stiffness",
    "make_landing_controller",
    "make_stabilizer",
    "mass_model",
    "robot_stiffness",
    "stabilizer_params",
]
