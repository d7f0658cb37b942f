"""Small numeric helpers shared by several packages (numpy only, no bipedlab imports)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["smoothstep5"]


def smoothstep5(u: Any) -> tuple[Any, Any, Any]:
    """The quintic smoothstep ``u^3 (10 - 15 u + 6 u^2)`` and its first two derivatives.

    It goes from 0 at ``u = 0`` to 1 at ``u = 1`` with zero first and second derivatives at both
    ends (the minimum-jerk rest-to-rest profile). No clipping: callers pass ``u`` in [0, 1].

    Args:
        u: normalised time [-], a float or an array.

    Returns:
        ``(s, ds/du, d2s/du2)``, each shaped like ``u`` (numpy scalars for a float ``u``).
    """
    u = np.asarray(u, float)
    return (
        u**3 * (10 - 15 * u + 6 * u * u),
        30 * u * u * (1 - u) ** 2,
        60 * u * (1 - u) * (1 - 2 * u),
    )
