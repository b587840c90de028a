"""Primitive assembly kernel: a draw's indices checked and widened in one pass."""

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def index_range(idx, out):
    """(min, max) of a non-empty 1-D array of integers, in one pass; if ``out`` has rows
    (as many as ``idx``), it gets ``idx`` as int64 in the same pass."""
    widen = out.shape[0] > 0
    lo = hi = np.int64(idx[0])
    for i in range(idx.shape[0]):
        v = np.int64(idx[i])
        lo = min(lo, v)
        hi = max(hi, v)
        if widen:
            out[i] = v
    return lo, hi
