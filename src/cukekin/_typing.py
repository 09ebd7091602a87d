"""Array aliases, so signatures read alike everywhere.

Parameters say what they accept, results say what they are:

* :data:`ArrayLike` for array arguments: anything numpy turns into an array
  (lists, tuples, arrays of any layout, numpy scalars). The function validates
  it (real numbers, shape, finiteness) and raises an
  :class:`~cukekin.InvalidArgumentError` subclass for anything else.
* :data:`RealLike` for scalar arguments: a Python or numpy real number.
* :data:`FloatArray`, :data:`BoolArray`, :data:`IntArray`, :data:`Int8Array`
  for what comes back: owned, native-endian arrays of exactly that dtype.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["ArrayLike", "BoolArray", "FloatArray", "Int8Array", "IntArray", "RealLike"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.int64]
Int8Array = NDArray[np.int8]

RealLike = float | int | np.floating[Any] | np.integer[Any]
"""A real scalar: Python ``float``/``int`` or a numpy floating/integer scalar."""
