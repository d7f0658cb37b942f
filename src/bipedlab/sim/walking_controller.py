"""Compatibility shim: the walking controller lives in :mod:`bipedlab.controllers.walking`."""

from bipedlab.controllers.walking import (
    WalkingController,
    WalkingControllerParams,
    robot_stiffness,
)

__all__ = ["WalkingController", "WalkingControllerParams", "robot_stiffness"]
