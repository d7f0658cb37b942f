"""Type aliases shared by the typed packages (no runtime behaviour)."""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
import numpy.typing as npt

__all__ = ["BoolArray", "FloatArray"]

#: A numpy array of float64 values (any shape); what the controllers and control laws take and
#: return. Spelled out so that type-checked signatures hold no implicit ``Any`` dtype.
FloatArray: TypeAlias = npt.NDArray[np.float64]
#: A numpy array of booleans (masks: loaded feet, contact flags).
BoolArray: TypeAlias = npt.NDArray[np.bool_]
