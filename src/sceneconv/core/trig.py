"""The trigonometry of rotations through the C library, so that the same input gives the
same bytes.

numpy computes ``sin``, ``cos``, ``arcsin``... of an array in SIMD loops of its own. Those
loops are not the C library's and differ between releases (on a machine with AVX-512, numpy
1.24's are up to 3 units in the last place away from it), and for some releases their result
for one value depends on where the value sits in memory: the same conversion run twice in one
process gave an animation curve whose last digits differed. A last-bit difference reaches the
10 significant digits a .ma holds where a rotation is built and taken apart again (an angle
near 0 turns into -0, 180 into -180). These functions take every value through Python's
``math`` module instead, which calls the C library whatever numpy is installed; they accept a
number or an array and return float64 of the broadcast shape. (Matrix work goes through
:mod:`sceneconv.core.smallmat` for the same reason: numpy's BLAS and LAPACK differ between
numpy releases in the last bit.)
"""

from __future__ import annotations

import math

import numpy as np

_SIN = np.frompyfunc(math.sin, 1, 1)
_COS = np.frompyfunc(math.cos, 1, 1)
_ASIN = np.frompyfunc(math.asin, 1, 1)
_ACOS = np.frompyfunc(math.acos, 1, 1)
_ATAN2 = np.frompyfunc(math.atan2, 2, 1)


def _floats(values: object) -> np.ndarray:
    return np.asarray(values, dtype=np.float64)


def sin(x: object) -> np.ndarray:
    return _floats(_SIN(_floats(x)))


def cos(x: object) -> np.ndarray:
    return _floats(_COS(_floats(x)))


def arcsin(x: object) -> np.ndarray:
    """``x`` in [-1, 1] (outside it ValueError, as ``math.asin``; NaN gives NaN)."""
    return _floats(_ASIN(_floats(x)))


def arccos(x: object) -> np.ndarray:
    """``x`` in [-1, 1] (outside it ValueError, as ``math.acos``; NaN gives NaN)."""
    return _floats(_ACOS(_floats(x)))


def arctan2(y: object, x: object) -> np.ndarray:
    return _floats(_ATAN2(_floats(y), _floats(x)))
