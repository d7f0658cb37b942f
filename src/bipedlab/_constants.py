"""Physical constants shared by every package (one definition each)."""

from __future__ import annotations

__all__ = ["GRAVITY"]

#: Standard gravitational acceleration used throughout bipedlab (and in the MJCF) [m/s^2].
GRAVITY: float = 9.81
