"""Primitive assembly kernels: a draw's indices checked and widened in one pass; the vertex
shader's varyings packed into one array."""

import numpy as np
from numba import prange

from . import njit
from .clip import SERIAL_BELOW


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


@njit(cache=True, nogil=True, parallel=True)
def _pack_parallel(dst, src, start):
    for i in prange(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, start + j] = src[i, j]


@njit(cache=True, nogil=True)
def _pack_serial(dst, src, start):
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, start + j] = src[i, j]


def pack_columns(dst, src, start):
    """dst[:, start:start + k] = src, (n, k) float32 of any strides: NumPy's copy into a
    column slice is several times slower."""
    (_pack_serial if src.shape[0] < SERIAL_BELOW else _pack_parallel)(dst, src, start)
