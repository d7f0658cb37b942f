"""Walking and running patterns. Walking: footstep plans, 3-D LIPM and ZMP-preview CoM
generators, swing feet, per-foot phases, planned ZMP and foot forces, joint angles by IK.
Running (seed 001): a spring-mass / variable-height LIP CoM, feet, designed forces, the
momentum-consistent variant and online re-planning (also importable from
:mod:`bipedlab.patterns.running`). Never imports MuJoCo.

See ``docs/kinematics_patterns.md`` and ``docs/running.md``.
"""

from bipedlab.patterns._com import PreviewGains, lipm_com, preview_com, preview_gains
from bipedlab.patterns._feet import (
    foot_phases,
    foot_trajectories,
    force_share,
    swing_height,
    zmp_knots,
    zmp_reference,
)
from bipedlab.patterns._mass_model import MassModel, whole_body_momentum
from bipedlab.patterns._pattern import (
    GENERATORS,
    WalkingPattern,
    lipm_pattern,
    preview_pattern,
)
from bipedlab.patterns._plan import Foothold, FootPhase, FootstepPlan, SwingProfile
from bipedlab.patterns._running_assembly import running_pattern
from bipedlab.patterns._running_params import RunningPatternParams
from bipedlab.patterns._running_pattern import FEET, PHASE_CODES, RunningPattern
from bipedlab.patterns._running_replan import RegeneratedCom, regenerate_com

__all__ = [
    "FEET",
    "GENERATORS",
    "PHASE_CODES",
    "Foothold",
    "FootPhase",
    "FootstepPlan",
    "MassModel",
    "PreviewGains",
    "RegeneratedCom",
    "RunningPattern",
    "RunningPatternParams",
    "SwingProfile",
    "WalkingPattern",
    "foot_phases",
    "foot_trajectories",
    "force_share",
    "lipm_com",
    "lipm_pattern",
    "preview_com",
    "preview_gains",
    "preview_pattern",
    "regenerate_com",
    "running_pattern",
    "swing_height",
    "zmp_knots",
    "whole_body_momentum",
    "zmp_reference",
]
