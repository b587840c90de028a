"""Primitive assembly kernels: a draw's indices checked and widened in one pass; the vertex
shader's varyings packed into one array; points made homogeneous."""

import numpy as np

from . import lane_span, lanes_for, njit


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


@njit(cache=True, nogil=True)
def _pack(lane0, step, dst, src, start):
    i0, i1 = lane_span(lane0, step, src.shape[0])
    k = np.uint64(src.shape[1])
    at = np.uint64(start)
    for i in range(i0, i1):
        # Row by row, unsigned: stores the compiler knows to be consecutive (with signed 2D
        # indices it vectorizes over i with scatters, slow on every processor).
        drow, srow = dst[i], src[i]
        for j in range(k):
            drow[at + j] = srow[j]


def pack_columns(dst, src, start):
    """dst[:, start:start + k] = src, (n, k) float32 of any strides: NumPy's copy into a
    column slice is several times slower."""
    from ..pipeline import in_lanes  # (pipeline imports this module)

    in_lanes(_pack, dst, src, start, threads=lanes_for(src.shape[0]))


@njit(cache=True, nogil=True)
def _homogeneous(lane0, step, dst, src):
    i0, i1 = lane_span(lane0, step, src.shape[0])
    one = np.float32(1.0)
    for i in range(i0, i1):
        drow, srow = dst[i], src[i]
        drow[0], drow[1], drow[2], drow[3] = srow[0], srow[1], srow[2], one


def homogeneous(points):
    """(n, 4) float32 [x, y, z, 1] of (n, 3) float32 ``points``: np.hstack with a column of
    ones, without its slow copies into column slices."""
    from ..pipeline import in_lanes  # (pipeline imports this module)

    out = np.empty((points.shape[0], 4), np.float32)
    in_lanes(_homogeneous, out, points, threads=lanes_for(points.shape[0]))
    return out
