"""What a zero of a walker's swing-foot height means (shared by the walkers' event handling).

Every walker watches the height of its swing foot above the slope. A zero of it is a heel strike
only if the foot comes down in front of the stance contact; the mid-swing zero (legs parallel)
is the *scuff* that Garcia and McGeer ignore, unless the stance leg rolls back (a fall backward).
"""

from __future__ import annotations

import numba as nb

_jit = nb.njit(cache=True)

#: what a crossing of the swing-foot height means (``classify_foot_crossing``)
CROSS_CONTINUE, CROSS_SCUFF, CROSS_HEEL_STRIKE, CROSS_FELL_BACKWARD = 0, 1, 2, 3

#: a heel strike needs the swing foot at least this many leg lengths in front of the stance
#: contact; the mid-swing scuff root (legs parallel) has s ~ 1e-15 and must not count
S_MIN = 1e-6


@_jit
def classify_foot_crossing(hdot, s, leg_length, stance_rate):
    """A zero of the swing-foot height: heel strike if the foot comes down in front of the
    stance contact; coming down behind it is the mid-swing scuff (ignored, as Garcia and McGeer
    do) unless the stance leg rolls back (a fall backward); coming up is the foot re-emerging."""
    if hdot >= 0.0:
        return CROSS_CONTINUE
    if s > S_MIN * leg_length:
        return CROSS_HEEL_STRIKE
    if stance_rate > 0.0:
        return CROSS_FELL_BACKWARD
    return CROSS_SCUFF
