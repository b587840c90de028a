"""Clipping kernels: outcodes of vertices and the class of each triangle (§13.7)."""

import math

import numpy as np

from . import lane_span, lanes_for, njit

INSIDE, NONFINITE, OUTSIDE, CROSSING = 0, 1, 2, 3


@njit(cache=True, inline="always")
def _outcode(pos, v, g, w_eps):
    """Bit k set: vertex v is outside clip plane k (w > eps, -w <= z <= w, |x|, |y| <= g w),
    in the order of the planes of ``_distance``; -1 if a coordinate is not finite."""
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


@njit(cache=True, nogil=True)
def _classify(lane0, step, pos, g, w_eps, tris, codes, seen, out):
    """With ``out`` empty: the vertices' outcodes into ``codes``, and into seen[lane0] the
    bitwise or of the lane's codes (0: all its vertices inside); then, with ``out`` (T,)
    int8, the triangles' classes (lane0 of step lanes, see ``lane_span``)."""
    if out.shape[0] == 0:
        v0, v1 = lane_span(lane0, step, pos.shape[0])
        any_out = np.int32(0)
        for v in range(v0, v1):
            c = _outcode(pos, v, g, w_eps)
            codes[v] = c
            any_out |= c
        seen[lane0] = any_out
        return
    t0, t1 = lane_span(lane0, step, tris.shape[0])
    for t in range(t0, t1):
        out[t] = _class(codes, tris, t)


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
    """The class of each triangle, from its vertices' outcodes (see ``_outcode``); None when
    every vertex is inside the view volume, so that every triangle is INSIDE (the triangles
    are then not read)."""
    from ..pipeline import in_lanes, pool_threads  # (pipeline imports this module)

    threads = lanes_for(pos.shape[0] + tris.shape[0])
    codes = np.empty(pos.shape[0], np.int32)
    seen = np.zeros(pool_threads() if threads is None else threads, np.int32)
    in_lanes(_classify, pos, g, w_eps, tris, codes, seen, np.empty(0, np.int8),
             threads=threads)
    if not seen.any():
        return None
    out = np.empty(tris.shape[0], np.int8)
    in_lanes(_classify, pos, g, w_eps, tris, codes, seen, out, threads=threads)
    return out


# A polygon can gain a vertex per edge that crosses a plane: at most 3 * 2**7 vertices after
# the seven planes (a convex one gains at most one a plane).
MAX_POLYGON = 3 * 2 ** 7


@njit(cache=True, inline="always")
def _distance(P, s, i, plane, g, w_eps):
    """Signed distance of polygon vertex P[s, i] to clip plane ``plane`` (>= 0 inside): the
    planes w = eps, z = -w, z = w, x = -g w, x = g w, y = -g w, y = g w."""
    x, y, z, w = P[s, i, 0], P[s, i, 1], P[s, i, 2], P[s, i, 3]
    if plane == 0:
        return w - w_eps
    if plane == 1:
        return z + w
    if plane == 2:
        return w - z
    if plane == 3:
        return g * w + x
    if plane == 4:
        return g * w - x
    if plane == 5:
        return g * w + y
    return g * w - y


@njit(cache=True)
def _clip_pass(P, V, s, n, plane, g, w_eps, nop, d):
    """One Sutherland-Hodgman pass of polygon s (n vertices) of P, V against ``plane``, into
    polygon 1 - s; returns its vertex count. New points go from the inside end of the edge
    towards the outside end; noperspective columns (``nop``) use the window-space parameter."""
    o = 1 - s
    K = V.shape[2]
    for i in range(n):
        d[i] = _distance(P, s, i, plane, g, w_eps)
    m = 0
    for i in range(n):
        j = (i + 1) % n
        if d[i] >= 0:
            for c in range(4):
                P[o, m, c] = P[s, i, c]
            for c in range(K):
                V[o, m, c] = V[s, i, c]
            m += 1
        if (d[i] >= 0) != (d[j] >= 0):
            a, b = (i, j) if d[i] >= 0 else (j, i)
            t = d[a] / (d[a] - d[b])
            for c in range(4):
                P[o, m, c] = P[s, a, c] + t * (P[s, b, c] - P[s, a, c])
            for c in range(K):
                V[o, m, c] = V[s, a, c] + t * (V[s, b, c] - V[s, a, c])
            wa, wb = P[s, a, 3], P[s, b, 3]
            den = (1 - t) * wa + t * wb  # the new vertex's w: 0 only on the w = 0 plane
            sw = t * wb / den if den != 0 else t
            for c in range(K):
                if nop[c]:
                    V[o, m, c] = V[s, a, c] + sw * (V[s, b, c] - V[s, a, c])
            m += 1
    return m


@njit(cache=True, nogil=True)
def clip_polygons(pos, var, flat, nop, tris, to_clip, g, w_eps, base, out_pos, out_var, out_tri,
                  out_src):
    """Clip triangles ``to_clip`` of ``tris`` against the seven planes (Sutherland-Hodgman,
    in float64) and fan each polygon left from its last vertex.

    Flat columns (``flat``) take the provoking (last) vertex's value over the polygon. Each
    polygon's vertices go to the next rows of out_pos (M, 4) and out_var (M, K) float64, its
    triangles to out_tri (N, 3) (vertex ids from ``base``, the row of out_pos[0]) with their
    source triangle in out_src (N,). Empty outputs (no rows) only count. Returns (M, N).
    """
    K = var.shape[1]
    P = np.empty((2, MAX_POLYGON, 4))
    V = np.empty((2, MAX_POLYGON, K))
    d = np.empty(MAX_POLYGON)
    write = out_pos.shape[0] > 0
    nv = nt = 0
    for t in to_clip:
        for i in range(3):
            v = tris[t, i]
            for c in range(4):
                P[0, i, c] = pos[v, c]
            for c in range(K):
                V[0, i, c] = var[tris[t, 2] if flat[c] else v, c]
        # int64 from the start: typed as the literals 3 and 0 on a first look, the call
        # below would also compile _clip_pass for those.
        n, s = np.int64(3), np.int64(0)
        for plane in range(7):
            if n == 0:
                break
            n = _clip_pass(P, V, s, n, plane, g, w_eps, nop, d)
            s = 1 - s
        if n < 3:
            continue
        if write:
            for i in range(n):
                for c in range(4):
                    out_pos[nv + i, c] = P[s, i, c]
                for c in range(K):
                    out_var[nv + i, c] = V[s, i, c]
            for j in range(n - 2):
                out_tri[nt + j, 0] = base + nv + j
                out_tri[nt + j, 1] = base + nv + j + 1
                out_tri[nt + j, 2] = base + nv + n - 1
                out_src[nt + j] = t
        nv += n
        nt += n - 2
    return nv, nt
