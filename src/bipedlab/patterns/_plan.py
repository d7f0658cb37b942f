"""Footstep plans, swing-foot profiles and the per-foot phase of seed 000 Fig. 4."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_int, check_range


class FootPhase(enum.IntEnum):
    """Phase of one foot (seed 000 Fig. 4: swing -> contact -> support / double support).

    ``SWING``: in the air. ``CONTACT``: just landed, the planned contact window (landing-force
    control acts here). ``SUPPORT``: the only foot on the ground. ``DOUBLE_SUPPORT``: both feet
    on the ground (and this one is past its contact window).
    """

    SWING = 0
    CONTACT = 1
    SUPPORT = 2
    DOUBLE_SUPPORT = 3


@dataclass(frozen=True)
class Foothold:
    """One planned foot placement.

    Attributes:
        side: ``"left"`` or ``"right"``.
        x: sole-centre x in the world [m].
        y: sole-centre y in the world [m].
        yaw: foot heading [rad].
        t_liftoff: when the foot leaves its previous foothold for this one [s] (``-inf`` for
            the initial footholds).
        t_touchdown: when it lands here [s] (``-inf`` for the initial footholds).
        step: step number, 1..n_steps (0 for the initial footholds).
    """

    side: str
    x: float
    y: float
    yaw: float
    t_liftoff: float
    t_touchdown: float
    step: int

    @property
    def xy(self) -> np.ndarray:
        """``[x, y]`` [m]."""
        return np.array([self.x, self.y])


@dataclass(frozen=True)
class FootstepPlan:
    """A straight or turning walk of ``n_steps`` steps, starting and ending in double support.

    Footholds: the feet start side by side at ``(0, ±step_width/2)`` with heading 0. Step k
    (k = 1..n_steps) moves the swing foot (``first_swing`` first, then alternating) to the
    k-th point of the walking path, which advances ``step_length`` per step along the heading;
    the heading turns by ``turn`` per step. So the first step moves a foot by one step length
    and every later one by two (step length = distance between consecutive footholds, the
    definition that gives seed 000's 5.3 cm/s = 4.0 cm / 0.75 s).

    Timing: ``t_start`` of double support, then per step ``t_single`` of single support (the
    swing) followed by ``t_double`` of double support; after the last step ``t_end`` more of
    standing.

    Attributes:
        step_length: advance per step along the heading [m], in [-0.5, 1] (negative: backward).
        step_width: lateral distance between the left and right sole centres [m], in (0, 1].
        turn: heading change per step [rad], in [-pi/4, pi/4] (> 0 turns left).
        t_single: single-support (swing) duration [s], in (0, 10].
        t_double: double-support duration between steps [s], in [0, 10].
        n_steps: number of steps, integer in [0, 10000].
        t_start: initial double support [s], >= t_double and <= 60.
        t_end: final standing time after the last double support [s], in [0, 60].
        t_contact: planned contact window after each touchdown [s], in [0, t_double].
        first_swing: ``"right"`` or ``"left"``, the first swing foot.
    """

    step_length: float
    step_width: float
    t_single: float
    t_double: float
    n_steps: int
    turn: float = 0.0
    t_start: float = 1.0
    t_end: float = 1.0
    t_contact: float = 0.0
    first_swing: str = "right"

    def __post_init__(self) -> None:
        check_range("step_length", self.step_length, -0.5, 1.0, unit="m")
        check_range("step_width", self.step_width, 0.0, 1.0, lo_open=True, unit="m")
        check_range("turn", self.turn, -math.pi / 4, math.pi / 4, unit="rad")
        check_range("t_single", self.t_single, 0.0, 10.0, lo_open=True, unit="s")
        check_range("t_double", self.t_double, 0.0, 10.0, unit="s")
        check_int("n_steps", self.n_steps, 0, 10000)
        check_range("t_start", self.t_start, self.t_double, 60.0, unit="s")
        check_range("t_end", self.t_end, 0.0, 60.0, unit="s")
        check_range("t_contact", self.t_contact, 0.0, self.t_double, unit="s")
        if self.first_swing not in ("left", "right"):
            raise ParameterError("first_swing", "'left' or 'right'", self.first_swing)

    @classmethod
    def from_seed000(cls, n_steps: int = 20) -> FootstepPlan:
        """Seed 000 (Kim et al.), Sec. V-B: 4.0 cm steps, 0.60 s single and 0.15 s double
        support (5.3 cm/s). Not in the paper, assumed: step width 7 cm (= the hip spacing of
        :meth:`bipedlab.kinematics.LegGeometry.hansaram7`), 25 ms contact window (the time the
        paper's PO/PC needed to make the landing passive, "five steps (25 ms)"), 1 s of
        standing before and after."""
        return cls(
            step_length=0.040,
            step_width=0.070,
            t_single=0.60,
            t_double=0.15,
            n_steps=n_steps,
            t_contact=0.025,
        )

    @classmethod
    def hrp2lr_walk(cls, n_steps: int = 20) -> FootstepPlan:
        """A walking gait for HRP-2LR (seed 001 reports running only; this gait is bipedlab's
        choice): 0.15 m steps, 0.12 m width (= the hip spacing, Table I), 0.7 s single and
        0.1 s double support, 25 ms contact window."""
        return cls(
            step_length=0.15,
            step_width=0.12,
            t_single=0.70,
            t_double=0.10,
            n_steps=n_steps,
            t_contact=0.025,
        )

    @property
    def step_period(self) -> float:
        """Single plus double support [s]."""
        return self.t_single + self.t_double

    @property
    def speed(self) -> float:
        """Mean walking speed ``step_length / step_period`` [m/s]."""
        return self.step_length / self.step_period

    @property
    def duration(self) -> float:
        """Total plan duration [s]."""
        return self.t_start + self.n_steps * self.step_period + self.t_end

    def swing_side(self, k: int) -> str:
        """The swing foot of step k (1-based)."""
        other = "left" if self.first_swing == "right" else "right"
        return self.first_swing if k % 2 == 1 else other

    def footholds(self) -> list[Foothold]:
        """All footholds in time order: the two initial ones (left, right), then one per step."""
        half = self.step_width / 2.0
        out = [
            Foothold("left", 0.0, half, 0.0, -math.inf, -math.inf, 0),
            Foothold("right", 0.0, -half, 0.0, -math.inf, -math.inf, 0),
        ]
        cx = cy = heading = 0.0
        for k in range(1, self.n_steps + 1):
            heading += self.turn
            cx += self.step_length * math.cos(heading)
            cy += self.step_length * math.sin(heading)
            side = self.swing_side(k)
            sgn = 1.0 if side == "left" else -1.0
            t0 = self.t_start + (k - 1) * self.step_period
            out.append(
                Foothold(
                    side,
                    cx - sgn * half * math.sin(heading),
                    cy + sgn * half * math.cos(heading),
                    heading,
                    t0,
                    t0 + self.t_single,
                    k,
                )
            )
        return out


@dataclass(frozen=True)
class SwingProfile:
    """Vertical profile of a swing foot.

    The sole rises from the ground (zero velocity and acceleration) to ``lift_height`` at
    mid-swing (zero velocity and acceleration), then descends and reaches the ground at the
    planned touchdown with downward speed ``touchdown_velocity`` and zero acceleration; two
    quintic polynomials. Horizontal position and yaw follow a quintic with zero velocity and
    acceleration at lift-off and touchdown.

    Attributes:
        lift_height: maximum sole height above the ground [m], in (0, 1].
        touchdown_velocity: downward sole speed at the planned touchdown [m/s], in [0, 5];
            at most ``2.5 * lift_height / (t_single / 2)`` so the descent stays monotone
            (checked by the pattern generators).
    """

    lift_height: float = 0.02
    touchdown_velocity: float = 0.0

    def __post_init__(self) -> None:
        check_range("lift_height", self.lift_height, 0.0, 1.0, lo_open=True, unit="m")
        check_range("touchdown_velocity", self.touchdown_velocity, 0.0, 5.0, unit="m/s")

    @classmethod
    def from_seed000(cls) -> SwingProfile:
        """HanSaRam-VII: seed 000 plots the foot height (Fig. 8) but does not state it; assumed
        2 cm lift and zero planned touchdown speed."""
        return cls(lift_height=0.02, touchdown_velocity=0.0)

    @classmethod
    def hrp2lr_walk(cls) -> SwingProfile:
        """HRP-2LR walking gait (bipedlab's choice): 5 cm lift, zero touchdown speed."""
        return cls(lift_height=0.05, touchdown_velocity=0.0)

    def max_touchdown_velocity(self, t_single: float) -> float:
        """Largest touchdown speed that keeps the descent monotone for a swing of
        ``t_single`` seconds [m/s]."""
        return 2.5 * self.lift_height / (t_single / 2.0)
