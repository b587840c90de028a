"""Clipping kernels: outcodes of vertices and the class of each triangle (§13.7)."""

import math

import numpy as np
from numba import njit, prange

INSIDE, NONFINITE, OUTSIDE, CROSSING = 0, 1, 2, 3


# Below this many elements the serial versions run: waking the worker threads costs more
# than the work (on some machines milliseconds, when they have gone to sleep).
SERIAL_BELOW = 1 << 17


@njit(cache=True, inline="always")
def _outcode(pos, v, g, w_eps):
    """Bit k set: vertex v is outside clip plane k (w > eps, -w <= z <= w, |x|, |y| <= g w),
    in the order of the columns of ``parvo.clipping._plane_distances``; -1 if a coordinate is
    not finite."""
    x, y, z, w = (np.float64(pos[v, 0]), np.float64(pos[v, 1]), np.float64(pos[v, 2]),
                  np.float64(pos[v, 3]))
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z) and math.isfinite(w)):
        return -1
    c = 0
    if w - w_eps < 0:
        c |= 1
    if z + w < 0:
        c |= 2
    if w - z < 0:
        c |= 4
    if g * w + x < 0:
        c |= 8
    if g * w - x < 0:
        c |= 16
    if g * w + y < 0:
        c |= 32
    if g * w - y < 0:
        c |= 64
    return c


@njit(cache=True, inline="always")
def _class(codes, tris, t):
    """INSIDE, NONFINITE, OUTSIDE (all three vertices beyond one plane) or CROSSING."""
    a, b, c = codes[tris[t, 0]], codes[tris[t, 1]], codes[tris[t, 2]]
    if a < 0 or b < 0 or c < 0:
        return NONFINITE
    if (a & b & c) != 0:
        return OUTSIDE
    if (a | b | c) == 0:
        return INSIDE
    return CROSSING


@njit(cache=True, parallel=True, nogil=True)
def _classify_parallel(pos, g, w_eps, tris):
    codes = np.empty(pos.shape[0], np.int32)
    for v in prange(pos.shape[0]):
        codes[v] = _outcode(pos, v, g, w_eps)
    out = np.empty(tris.shape[0], np.int8)
    for t in prange(tris.shape[0]):
        out[t] = _class(codes, tris, t)
    return out


@njit(cache=True, nogil=True)
def _classify_serial(pos, g, w_eps, tris):
    codes = np.empty(pos.shape[0], np.int32)
    for v in range(pos.shape[0]):
        codes[v] = _outcode(pos, v, g, w_eps)
    out = np.empty(tris.shape[0], np.int8)
    for t in range(tris.shape[0]):
        out[t] = _class(codes, tris, t)
    return out


@njit(cache=True, nogil=True)
def count_classes(cls):
    """(4,) int64: how many of ``cls`` (T,) int8 are each class (np.bincount, in one vector
    loop without a cast to int64)."""
    n0 = n1 = n2 = n3 = 0
    for i in range(cls.shape[0]):
        c = cls[i]
        n0 += c == 0
        n1 += c == 1
        n2 += c == 2
        n3 += c == 3
    return np.array([n0, n1, n2, n3], np.int64)


def classify_triangles(pos, g, w_eps, tris):
    """The class of each triangle, from its vertices' outcodes (see ``_outcode``)."""
    if pos.shape[0] + tris.shape[0] < SERIAL_BELOW:
        return _classify_serial(pos, g, w_eps, tris)
    return _classify_parallel(pos, g, w_eps, tris)
