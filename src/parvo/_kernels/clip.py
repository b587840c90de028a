"""Clipping kernels: outcodes of vertices and the class of each triangle (§13.7)."""

import math

import numpy as np
from numba import njit, prange

INSIDE, NONFINITE, OUTSIDE, CROSSING = 0, 1, 2, 3


@njit(cache=True, parallel=True, nogil=True)
def outcodes(pos, g, w_eps):
    """Bit k set: the vertex is outside clip plane k (w > eps, -w <= z <= w, |x|, |y| <= g w),
    in the order of the columns of ``parvo.clipping._plane_distances``.

    A vertex with a non-finite coordinate gets -1.
    """
    V = pos.shape[0]
    out = np.empty(V, np.int32)
    for v in prange(V):
        x, y, z, w = (np.float64(pos[v, 0]), np.float64(pos[v, 1]), np.float64(pos[v, 2]),
                      np.float64(pos[v, 3]))
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z) and math.isfinite(w)):
            out[v] = -1
            continue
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
        out[v] = c
    return out


@njit(cache=True, parallel=True, nogil=True)
def classify_triangles(codes, tris):
    """INSIDE, NONFINITE, OUTSIDE (all three vertices beyond one plane) or CROSSING."""
    T = tris.shape[0]
    out = np.empty(T, np.int8)
    for t in prange(T):
        a, b, c = codes[tris[t, 0]], codes[tris[t, 1]], codes[tris[t, 2]]
        if a < 0 or b < 0 or c < 0:
            out[t] = NONFINITE
        elif (a & b & c) != 0:
            out[t] = OUTSIDE
        elif (a | b | c) == 0:
            out[t] = INSIDE
        else:
            out[t] = CROSSING
    return out
