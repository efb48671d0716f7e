"""Array type aliases, defined once for the whole package."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
"""A float array (any shape)."""
BoolArray = NDArray[np.bool_]
"""A boolean mask (any shape)."""
IntArray = NDArray[np.intp]
"""An index array (any shape)."""

__all__ = ["Array", "BoolArray", "IntArray"]
