"""Outcome statuses of a stride or a simulation of a passive walker.

A fall is a result, not an exception: every stride ends with one of these statuses, the time and
the state where it happened, and a message saying what it means.
"""

from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    """How a stride (or a run of strides) ended."""

    WALKING = "walking"
    FELL_FORWARD = "fell_forward"
    FELL_BACKWARD = "fell_backward"
    KNEE_NEVER_LOCKED = "knee_never_locked"
    SWING_FOOT_HIT_EARLY = "swing_foot_hit_early"
    TRAILING_LEG_STUCK = "trailing_leg_stuck"
    TIMEOUT = "timeout"
    INTEGRATION_FAILED = "integration_failed"
    STEP_BUDGET_EXCEEDED = "step_budget_exceeded"
    WALL_BUDGET_EXCEEDED = "wall_budget_exceeded"

    @property
    def ok(self) -> bool:
        """Whether the stride completed with a heel strike."""
        return self is Status.WALKING

    @property
    def message(self) -> str:
        """What the status means and what to try."""
        return _MESSAGES[self]


_MESSAGES = {
    Status.WALKING: "stride completed with a heel strike",
    Status.FELL_FORWARD: "the hip came down in front of the stance foot: the walker fell forward "
    "(try a smaller slope or a slower initial state)",
    Status.FELL_BACKWARD: "the stance leg rolled back: the walker fell backward "
    "(try a larger slope or a faster initial state)",
    Status.KNEE_NEVER_LOCKED: "the swing knee did not extend to lock before the stride timed out",
    Status.SWING_FOOT_HIT_EARLY: "the swing foot struck the ground in front of the stance foot "
    "before the knee locked",
    Status.TRAILING_LEG_STUCK: "after heel strike the trailing foot would move into the ground "
    "(no lift-off: double support, not modelled)",
    Status.TIMEOUT: "no heel strike within the stride time limit",
    Status.INTEGRATION_FAILED: "the integration failed",
    Status.STEP_BUDGET_EXCEEDED: "no heel strike within the stride's budget of integrator steps "
    "(a state far from any gait, e.g. very fast rates; raise max_steps to go on)",
    Status.WALL_BUDGET_EXCEEDED: "no heel strike within the stride's wall-clock budget "
    "(raise wall_budget to go on)",
}

#: status codes used by the compiled stride functions
CODES = (
    Status.WALKING,
    Status.FELL_FORWARD,
    Status.FELL_BACKWARD,
    Status.KNEE_NEVER_LOCKED,
    Status.SWING_FOOT_HIT_EARLY,
    Status.TRAILING_LEG_STUCK,
    Status.TIMEOUT,
    Status.INTEGRATION_FAILED,
    Status.STEP_BUDGET_EXCEEDED,
    Status.WALL_BUDGET_EXCEEDED,
)
WALKING, FELL_FORWARD, FELL_BACKWARD, KNEE_NEVER_LOCKED, SWING_FOOT_HIT_EARLY = 0, 1, 2, 3, 4
TRAILING_LEG_STUCK, TIMEOUT, INTEGRATION_FAILED = 5, 6, 7
STEP_BUDGET_EXCEEDED, WALL_BUDGET_EXCEEDED = 8, 9
