"""Primitive assembly kernel: a draw's indices checked and widened in one pass."""

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def widen_indices(idx, out):
    """out[i] = idx[i] as int64 (``out`` may be ``idx`` itself); returns (min, max) of idx.

    ``idx`` is a non-empty 1-D array of integers.
    """
    lo = hi = np.int64(idx[0])
    for i in range(idx.shape[0]):
        v = np.int64(idx[i])
        lo = min(lo, v)
        hi = max(hi, v)
        out[i] = v
    return lo, hi


@njit(cache=True, nogil=True)
def index_range(idx):
    """(min, max) of a non-empty 1-D array of integers, in one pass."""
    lo = hi = np.int64(idx[0])
    for i in range(idx.shape[0]):
        v = np.int64(idx[i])
        lo = min(lo, v)
        hi = max(hi, v)
    return lo, hi
