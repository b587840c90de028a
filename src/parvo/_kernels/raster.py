"""Rasterization kernels: triangle setup, tile binning, coverage, visibility, quads.

Window coordinates are snapped to fixed point with ``SUBPIXEL_BITS`` fractional bits; edge
functions are then exact 64-bit integers, so coverage is decided exactly and the fill rule
(see ``_owns_edge``; §14.6.1 leaves the choice open) makes shared edges watertight.

Conventions: window y grows upwards (GL), rows of the buffers are window y. A triangle is
stored counter-clockwise; edge k is the edge opposite vertex k, and its edge function at a
pixel centre, divided by twice the area, is vertex k's window-space barycentric coordinate.
"""

import math

import numpy as np

from . import claim, claim_block, lane_span, lanes_for, njit

SUBPIXEL_BITS = 8
ONE = 1 << SUBPIXEL_BITS
HALF = ONE >> 1
TILE = 64  # tile edge in pixels; even, so 2x2 quads never straddle tiles
LANES = 64  # the tile kernels deal their tiles to this many lanes in turn


@njit(cache=True, inline="always")
def _edge(xa, ya, xb, yb, px, py):
    # (b - a) x (p - a): >= 0 when p is left of a -> b (inside a ccw triangle).
    return (xb - xa) * (py - ya) - (yb - ya) * (px - xa)


@njit(cache=True, inline="always")
def _owns_edge(xa, ya, xb, yb):
    """Whether pixel centres exactly on edge a -> b of a ccw triangle are inside.

    The fill rule is Direct3D's top-left rule applied in framebuffer memory order (row 0
    first), as GPUs and llvmpipe rasterize into framebuffer objects. Row 0 is GL's bottom
    row, so in y-up window coordinates left and *bottom* edges are inclusive: a ccw
    triangle's left edges go down (dy < 0), its bottom edge goes right (dy == 0, dx > 0).
    """
    dy = yb - ya
    return dy < 0 or (dy == 0 and xb - xa > 0)


@njit(cache=True, inline="always")
def _window(pos, v, vx, vy, vw, vh, zn, zf, xw, yw, zw, iw, X, Y):
    w = 1.0 / np.float64(pos[v, 3])
    x = (np.float64(pos[v, 0]) * w + 1.0) * (vw * 0.5) + vx
    y = (np.float64(pos[v, 1]) * w + 1.0) * (vh * 0.5) + vy
    xw[v] = x
    yw[v] = y
    zw[v] = (np.float64(pos[v, 2]) * w * (zf - zn) + (zf + zn)) * 0.5
    iw[v] = w
    # Vertices behind the guard band never reach here (clipping), so this fits easily.
    X[v] = np.int64(np.floor(x * ONE + 0.5))
    Y[v] = np.int64(np.floor(y * ONE + 0.5))


@njit(cache=True, nogil=True)
def _windows(lane0, step, pos, vx, vy, vw, vh, zn, zf, xw, yw, zw, iw, X, Y):
    v0, v1 = lane_span(lane0, step, pos.shape[0])
    for v in range(v0, v1):
        _window(pos, v, vx, vy, vw, vh, zn, zf, xw, yw, zw, iw, X, Y)


def window_coords(pos, vx, vy, vw, vh, zn, zf):
    """Perspective divide and viewport transform (§13.8) of every vertex, once.

    Returns xw, yw, zw, iw (V,) float64 (iw = 1 / w_clip) and X, Y (V,) int64 snapped to
    fixed point (round to nearest).
    """
    V = pos.shape[0]
    out = tuple(np.empty(V) for _ in range(4)) + (np.empty(V, np.int64), np.empty(V, np.int64))
    from ..pipeline import in_lanes  # (pipeline imports this module)

    in_lanes(_windows, pos, vx, vy, vw, vh, zn, zf, *out, threads=lanes_for(V))
    return out


@njit(cache=True, inline="always")
def _drawn(XV, YV, a, b, c, front_ccw, cull):
    """Twice the signed fixed-point area of triangle (a, b, c), and whether it is drawn:
    not degenerate, and not culled (§14.6.1; cull 1 back, 2 front, 3 front_and_back)."""
    a2 = (XV[b] - XV[a]) * (YV[c] - YV[a]) - (XV[c] - XV[a]) * (YV[b] - YV[a])
    if a2 == 0:
        return a2, False
    is_front = (a2 > 0) == front_ccw
    culled = cull == 3 or (cull == 1 and not is_front) or (cull == 2 and is_front)
    return a2, not culled


@njit(cache=True, nogil=True, _nrt=False)
def count_drawn(lane0, step, XV, YV, tris, front_ccw, cull, row, claims):
    """The first pass of triangle setup: row[k] = how many triangles of block k of the
    LANES blocks of ``tris`` are drawn (not degenerate, not culled), each block taken by the
    next thread free (:func:`claim` on ``claims``, (1,) int64 zero; call it from ``step``
    threads, lane0 = 0 .. step - 1; it releases the GIL). Then row is turned into each
    block's first row of the outputs (the sum of the counts before it) for
    :func:`setup_triangles`."""
    while True:
        k, n0, n1 = claim_block(claims, LANES, tris.shape[0])
        if k < 0:
            break
        count = 0
        for n in range(n0, n1):
            count += _drawn(XV, YV, tris[n, 0], tris[n, 1], tris[n, 2], front_ccw, cull)[1]
        row[k] = count


@njit(cache=True, nogil=True, _nrt=False)
def setup_triangles(lane0, step, xw, yw, zw, iw, XV, YV, tris, front_ccw, cull, sx0, sy0, sx1,
                    sy1, row, X, Y, Z, IW, vid, prov, area, bias, front, bbox, bary, src,
                    claims):
    """Triangle setup: facing, culling, bounding boxes, barycentric planes; the LANES blocks
    of ``tris``, each taken by the next thread free (as :func:`count_drawn`, whose row it
    takes; ``claims`` (1,) int64 zero).

    Takes the per-vertex results of :func:`window_coords`. Only the triangles drawn (not
    degenerate, not culled) get a row, in primitive order; ``src`` gives each one's index in
    ``tris``. Rows 0 .. T - 1 of the outputs, T the number drawn (arrays with at least as
    many rows as ``tris``) get:

    X, Y (T, 3) int64 fixed-point window coordinates (ccw order), Z (T, 3) float64 window
    depth, IW (T, 3) float64 1/w_clip, vid (T, 3) vertex ids in that order, prov (T,) int64
    the provoking vertex (the input triangle's last), area (T,) int64
    twice the fixed-point area (> 0), bias (T, 3) int64 fill-rule bias per edge, front (T,)
    bool, bbox (T, 4) int32 inclusive pixel box (x0, y0, x1, y1) clamped to the scissor
    [sx0, sx1) x [sy0, sy1) (empty: x0 > x1), bary (T, 6) float64 barycentric planes (see
    ``barycentrics``) and src (T,) int64.
    """
    while True:
        k, n0, n1 = claim_block(claims, LANES, tris.shape[0])
        if k < 0:
            break
        t = row[k]
        for n in range(n0, n1):
            t += _setup_one(xw, yw, zw, iw, XV, YV, tris, front_ccw, cull, sx0, sy0, sx1, sy1, n,
                            t, X, Y, Z, IW, vid, prov, area, bias, front, bbox, bary, src)


@njit(cache=True, inline="always")
def _setup_one(xw, yw, zw, iw, XV, YV, tris, front_ccw, cull, sx0, sy0, sx1, sy1, n, t, X, Y, Z,
               IW, vid, prov, area, bias, front, bbox, bary, src):
    """Set up triangle n of ``tris`` into row t of the outputs if it is drawn; returns 1 if
    it is, else 0."""
    a, b, c = tris[n, 0], tris[n, 1], tris[n, 2]
    a2, drawn = _drawn(XV, YV, a, b, c, front_ccw, cull)
    if not drawn:
        return 0
    src[t] = n
    prov[t] = c
    ccw = a2 > 0
    front[t] = ccw == front_ccw
    if not ccw:
        # Store every triangle ccw: swap vertices 1 and 2.
        a2 = -a2
        b, c = c, b
    vid[t, 0], vid[t, 1], vid[t, 2] = a, b, c
    for k in range(3):
        v = vid[t, k]
        X[t, k] = XV[v]
        Y[t, k] = YV[v]
        Z[t, k] = zw[v]
        IW[t, k] = iw[v]
    for k in range(3):
        p, q = vid[t, (k + 1) % 3], vid[t, (k + 2) % 3]
        bias[t, k] = 0 if _owns_edge(XV[p], YV[p], XV[q], YV[q]) else 1
    area[t] = a2
    # Barycentric planes from the unsnapped window coordinates, as llvmpipe sets up its
    # attribute planes: coverage is decided in fixed point, values are interpolated in
    # floating point. l1 = bary[2] (x - x0) + bary[3] (y - y0), likewise l2, l0 = 1 - l1 - l2.
    x0, y0 = xw[a], yw[a]
    x1, y1 = xw[b], yw[b]
    x2, y2 = xw[c], yw[c]
    af = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    if af <= 0.0:
        # Snapping gave the triangle an area its float coordinates lack (a degenerate
        # filler at a T-junction, say): coverage is fixed point's, so keep it, with planes
        # over the snapped coordinates (area a2 > 0).
        x0, y0 = XV[a] / ONE, YV[a] / ONE
        x1, y1 = XV[b] / ONE, YV[b] / ONE
        x2, y2 = XV[c] / ONE, YV[c] / ONE
        af = a2 / (ONE * ONE)
    bary[t, 0] = x0
    bary[t, 1] = y0
    bary[t, 2] = (y2 - y0) / af
    bary[t, 3] = (x0 - x2) / af
    bary[t, 4] = (y0 - y1) / af
    bary[t, 5] = (x1 - x0) / af
    # Pixel centres px + 1/2 that can lie inside: ceil((min - HALF) / ONE) ...
    mnx = min(XV[a], XV[b], XV[c])
    mxx = max(XV[a], XV[b], XV[c])
    mny = min(YV[a], YV[b], YV[c])
    mxy = max(YV[a], YV[b], YV[c])
    bbox[t, 0] = max(-((HALF - mnx) // ONE), sx0)
    bbox[t, 1] = max(-((HALF - mny) // ONE), sy0)
    bbox[t, 2] = min((mxx - HALF) // ONE, sx1 - 1)
    bbox[t, 3] = min((mxy - HALF) // ONE, sy1 - 1)
    return 1


@njit(cache=True, inline="always")
def barycentrics(bary, t, x, y):
    """Window-space barycentrics (l0, l1, l2) of triangle t at pixel centre (x + 1/2, y + 1/2)."""
    dx = x + 0.5 - bary[t, 0]
    dy = y + 0.5 - bary[t, 1]
    l1 = bary[t, 2] * dx + bary[t, 3] * dy
    l2 = bary[t, 4] * dx + bary[t, 5] * dy
    return 1.0 - l1 - l2, l1, l2


@njit(cache=True, inline="always")
def window_depth(Z, t, l1, l2):
    """Depth is linear in window space: z = z0 + l1 (z1 - z0) + l2 (z2 - z0), as float32."""
    return np.float32(Z[t, 0] + l1 * (Z[t, 1] - Z[t, 0]) + l2 * (Z[t, 2] - Z[t, 0]))


@njit(cache=True, nogil=True, _nrt=False)
def bin_lanes(lane0, step, bbox, area, ntx, bins, tris, place, claims):
    """Lists of triangles per TILE x TILE tile, in primitive order, made in two passes over
    the B = bins.shape[0] equal blocks of the triangles, each block taken by the next thread
    free (:func:`claim` on ``claims``, (1,) int64 zero; call it from ``step`` threads, lane0
    = 0 .. step - 1; it releases the GIL).

    First pass (``place`` False): bins[k, i] += how many of block k's triangles touch tile i
    (bins (B, ntiles) int64 zeros). Second (``place`` True): bins[k, i] is where block k's
    first triangle in tile i goes in ``tris``, the tile's start plus the counts of the blocks
    before (advanced as they are placed), so tile i's list is in primitive order.
    """
    while True:
        k, t0, t1 = claim_block(claims, bins.shape[0], bbox.shape[0])
        if k < 0:
            break
        _bin_block(bbox, area, ntx, bins[k], tris, place, t0, t1)


@njit(cache=True, inline="always")
def _bin_block(bbox, area, ntx, row, tris, place, t0, t1):
    # bin_lanes for the triangles t0 .. t1 - 1 of one block, its row of bins ``row``.
    for t in range(t0, t1):
        if area[t] == 0 or bbox[t, 0] > bbox[t, 2] or bbox[t, 1] > bbox[t, 3]:
            continue
        x0, x1 = bbox[t, 0] // TILE, bbox[t, 2] // TILE
        for ty in range(bbox[t, 1] // TILE, bbox[t, 3] // TILE + 1):
            if place:
                for i in range(ty * ntx + x0, ty * ntx + x1 + 1):
                    tris[row[i]] = t
                    row[i] += 1
            else:
                for i in range(ty * ntx + x0, ty * ntx + x1 + 1):
                    row[i] += 1


@njit(cache=True, inline="always")
def _tile_span(bbox, t, tx0, ty0):
    """Triangle t's pixel box inside the tile at (tx0, ty0): x0, x1, y0, y1 (inclusive)."""
    return (max(bbox[t, 0], tx0), min(bbox[t, 2], tx0 + TILE - 1), max(bbox[t, 1], ty0),
            min(bbox[t, 3], ty0 + TILE - 1))


@njit(cache=True, inline="always")
def block_ids(vis, qx, qy, ids):
    """ids (4,) = the triangles vis shows at the 2x2 block (qx, qy); -1 outside the buffer."""
    for k in range(4):
        ids[k] = _shown(vis, qx + (k & 1), qy + (k >> 1))


@njit(cache=True, inline="always")
def quad_mask(ids, k):
    """The coverage mask of the quad of triangle ids[k], if pixel k is the first of the block
    to show it; else 0 (no triangle, or its quad was already formed). ``ids``: (4,) array or
    tuple."""
    t = ids[k]
    if t < 0:
        return 0
    for m in range(k):
        if ids[m] == t:
            return 0
    bits = 0
    for m in range(k, 4):
        if ids[m] == t:
            bits |= 1 << m
    return bits


@njit(cache=True, nogil=True)
def quad_primitives(tri, q0, q1, front, src, source, out_front, out_id):
    """Per fragment of quads [q0, q1): whether its triangle faces front (``front`` (T,)) and
    the input primitive it comes from (``source[src[t]]``), into out_front, out_id (F,)."""
    for i in range(q1 - q0):
        t = tri[q0 + i]
        f, p = front[t], source[src[t]]
        for k in range(4):
            out_front[4 * i + k] = f
            out_id[4 * i + k] = p


@njit(cache=True, nogil=True)
def covered_fragments(mask, out):
    """out (4 Q,) bool: whether pixel k of quad q is covered, bit k of mask[q] (Q,) uint8."""
    for q in range(mask.shape[0]):
        m = mask[q]
        for k in range(4):
            out[4 * q + k] = (m >> k) & 1 == 1


@njit(cache=True, inline="always")
def depth_passes(func, z, stored):
    """glDepthFunc comparison (§17.3.4); func codes follow state.DEPTH_FUNCS."""
    if func == 1:
        return z < stored
    if func == 2:
        return z == stored
    if func == 3:
        return z <= stored
    if func == 4:
        return z > stored
    if func == 5:
        return z != stored
    if func == 6:
        return z >= stored
    if func == 7:
        return True
    return False


@njit(cache=True, nogil=True, _nrt=False)
def resolve_visibility(lane0, step, X, Y, Z, area, bias, bary, bbox, start, tris, ntx, depth,
                       vis, depth_func, depth_mask, clear_depth, base, fresh, claims, counts):
    """Opaque draws: the winning triangle of every pixel, in primitive order; tiles lane,
    lane + LANES, ... of lane 0 .. LANES - 1, each lane taken by the next thread free
    (:func:`claim` on ``claims``, (1,) int64 zero; call it from ``step`` threads, lane0 =
    0 .. step - 1; it releases the GIL).

    For each covered pixel centre, in primitive order, the depth test (func < 0: disabled,
    every fragment passes) decides whether triangle t replaces the pixel's winner in ``vis``
    (H, W) int32, as ``base`` + t; ``depth`` (H, W) float32 is updated when ``depth_mask``.
    A tile whose ``fresh`` (tiles,) uint8 is 0 first sets its pixels of ``vis`` to -1 (no
    triangle), and its ``fresh`` to 1: the draws of a batch that share ``vis`` clear it once
    (:meth:`parvo.Framebuffer.defer`). This is exactly the outcome of GL's
    per-fragment operations when nothing blends or discards. Unless ``clear_depth`` is NaN,
    each tile first sets its pixels' depth to it: a clear not yet written (glClear).

    With ``counts`` (tiles + 1,) int64 rather than empty, counts[tile + 1] is set to the
    number of quads that :func:`visible_quads` finds in the tile, counted while its pixels
    are still in the cache (a draw whose ``vis`` is its own).
    """
    ntiles = start.shape[0] - 1
    count = counts.shape[0] > 0
    # (_tile_quads only counts with empty arrays for the quads: empty views of these.)
    none64, none32, none8 = counts[:0], vis[0, :0], fresh[:0]
    # Tiles dealt to LANES lanes in turn: each lane has tiles from the whole image.
    while True:
        lane = claim(claims)
        if lane >= LANES:
            break
        for tile in range(lane, ntiles, LANES):
            _resolve_tile(tile, X, Y, Z, bias, bary, bbox, start, tris, ntx, depth, vis,
                          depth_func, depth_mask, clear_depth, base, fresh)
            if count:
                counts[tile + 1] = 0 if start[tile + 1] == start[tile] else _tile_quads(
                    vis, tile, ntx, np.int64(0), none64, none32, none32, none8)


@njit(cache=True, _nrt=False)
def _resolve_tile(tile, X, Y, Z, bias, bary, bbox, start, tris, ntx, depth, vis, depth_func,
                  depth_mask, clear_depth, base, fresh):
    """resolve_visibility for one tile (no reference counting: it allocates nothing)."""
    tx0 = (tile % ntx) * TILE
    ty0 = (tile // ntx) * TILE
    H, W = vis.shape
    # Row by row, with unsigned indices: contiguous vector stores (2D indices with
    # wraparound checks compile to scatters).
    n = np.uint64(min(TILE, W - tx0))
    clear = not np.isnan(clear_depth)
    z = np.float32(clear_depth)
    unset = fresh[tile] == 0
    fresh[tile] = 1
    for y in range(ty0, min(ty0 + TILE, H)):
        if unset:
            vrow = vis[y]
            for i in range(n):
                vrow[np.uint64(tx0) + i] = -1
        if clear:
            drow = depth[y]
            for i in range(n):
                drow[np.uint64(tx0) + i] = z
    for j in range(start[tile], start[tile + 1]):
        t = tris[j]
        x0, x1, y0, y1 = _tile_span(bbox, t, tx0, ty0)
        if x0 > x1 or y0 > y1:
            continue
        tid = np.int32(base + t)
        ax, ay, bx, by, cx, cy = X[t, 0], Y[t, 0], X[t, 1], Y[t, 1], X[t, 2], Y[t, 2]
        px = x0 * ONE + HALF
        py = y0 * ONE + HALF
        r0 = _edge(bx, by, cx, cy, px, py)
        r1 = _edge(cx, cy, ax, ay, px, py)
        r2 = _edge(ax, ay, bx, by, px, py)
        # Steps of the edge functions per pixel in x and y.
        dx0, dy0 = -(cy - by) * ONE, (cx - bx) * ONE
        dx1, dy1 = -(ay - cy) * ONE, (ax - cx) * ONE
        dx2, dy2 = -(by - ay) * ONE, (bx - ax) * ONE
        c0, c1, c2 = r0 - bias[t, 0], r1 - bias[t, 1], r2 - bias[t, 2]
        z0, z1, z2 = Z[t, 0], Z[t, 1], Z[t, 2]
        o0, o1, l1x, l1y, l2x, l2y = (bary[t, 0], bary[t, 1], bary[t, 2], bary[t, 3],
                                      bary[t, 4], bary[t, 5])
        less = depth_func == 1 and depth_mask
        if less and x1 - x0 < 8:
            # A narrow triangle (most of a dense mesh's): each pixel of its rows tested on its
            # own, without the search for the covered run; the same pixels and depths.
            for y in range(y0, y1 + 1):
                drow = depth[y]
                vrow = vis[y]
                dy = y + 0.5 - o1
                for i in range(x1 - x0 + 1):
                    if (c0 + i * dx0 >= 0) & (c1 + i * dx1 >= 0) & (c2 + i * dx2 >= 0):
                        x = x0 + i
                        z = _depth_at(x, dy, o0, l1x, l1y, l2x, l2y, z0, z1, z2)
                        if z < drow[x]:
                            vrow[x] = tid
                            drow[x] = z
                c0 += dy0
                c1 += dy1
                c2 += dy2
            continue
        for y in range(y0, y1 + 1):
            # The covered pixels of the row are one run: where all three edge functions,
            # less their fill-rule bias, are >= 0.
            lo, hi = _covered_run(c0, c1, c2, dx0, dx1, dx2, x1 - x0)
            c0 += dy0
            c1 += dy1
            c2 += dy2
            if lo > hi:
                continue
            drow = depth[y]
            vrow = vis[y]
            dy = y + 0.5 - o1
            if less:
                # GL_LESS with depth writes, the usual case, in a loop the compiler turns
                # into vector code (unsigned indices: no wraparound of negative ones).
                for i in range(np.uint64(hi - lo + 1)):
                    x = np.uint64(x0 + lo) + i
                    z = _depth_at(np.int64(x), dy, o0, l1x, l1y, l2x, l2y, z0, z1, z2)
                    if z < drow[x]:
                        vrow[x] = tid
                        drow[x] = z
                continue
            for x in range(x0 + lo, x0 + hi + 1):
                z = _depth_at(x, dy, o0, l1x, l1y, l2x, l2y, z0, z1, z2)
                if depth_func < 0 or depth_passes(depth_func, z, drow[x]):
                    vrow[x] = tid
                    if depth_mask and depth_func >= 0:
                        drow[x] = z


@njit(cache=True, inline="always")
def _depth_at(x, dy, o0, l1x, l1y, l2x, l2y, z0, z1, z2):
    """barycentrics() and window_depth() at pixel x of a row, dy from the row's centre."""
    dx = x + 0.5 - o0
    l1 = l1x * dx + l1y * dy
    l2 = l2x * dx + l2y * dy
    return np.float32(z0 + l1 * (z1 - z0) + l2 * (z2 - z0))


@njit(cache=True)
def _edge_run(c, d, n, lo, hi):
    """Narrow [lo, hi] to the i in [0, n] with c + i d >= 0.

    The bound is first estimated by a float64 division (an integer one costs far more),
    then moved until the integer test holds exactly: the result is exact. (Compiled once
    and called, rather than inlined three times into every caller: visibility compiles in
    0.5-1.5 s less, and runs as fast.)
    """
    if d > 0:
        # The least i with c + i d >= 0.
        i = np.int64(math.ceil(-c / d))
        while c + i * d < 0:
            i += 1
        while c + (i - 1) * d >= 0:
            i -= 1
        return max(lo, i), hi
    if d < 0:
        # The greatest i with c + i d >= 0.
        i = np.int64(math.floor(c / -d))
        while c + i * d < 0:
            i -= 1
        while c + (i + 1) * d >= 0:
            i += 1
        return lo, min(hi, i)
    return (lo, hi) if c >= 0 else (1, 0)


@njit(cache=True, inline="always")
def _covered_run(c0, c1, c2, d0, d1, d2, n):
    """The first and last i in [0, n] where all of c_k + i d_k >= 0 (lo > hi: none)."""
    if n < 8:
        # A narrow span: test its pixels from either end (the covered ones are one run).
        lo, hi = 0, n
        while lo <= n and not (c0 + lo * d0 >= 0 and c1 + lo * d1 >= 0 and c2 + lo * d2 >= 0):
            lo += 1
        while hi > lo and not (c0 + hi * d0 >= 0 and c1 + hi * d1 >= 0 and c2 + hi * d2 >= 0):
            hi -= 1
        return lo, hi
    lo, hi = _edge_run(c0, d0, n, np.int64(0), n)  # int64: one compiled _edge_run
    lo, hi = _edge_run(c1, d1, n, lo, hi)
    return _edge_run(c2, d2, n, lo, hi)


@njit(cache=True, nogil=True)
def visible_quads(lane0, step, vis, ntx, start, offs, tri, qxs, qys, mask):
    """2x2 quads of the visibility buffer, one per (quad, triangle) pair, for tiles lane0,
    lane0 + step, ... (call it from ``step`` threads, lane0 = 0 .. step - 1; it releases the
    GIL), in two passes. With ``tri`` empty, offs[tile + 1] = the number of quads of each
    tile. Then, with ``offs`` (ntiles + 1,) int64 the cumulative sums of those counts and the
    arrays of that many quads: tri (Q,) int64, qx, qy (Q,) int32 (the quad's lower-left
    pixel) and mask (Q,) uint8 (bit k set: pixel k of the quad shows the triangle;
    k = dx + 2 dy), tile by tile, each tile's blocks row by row, a block's quads in the order
    of their first pixel.

    ``start`` (ntiles + 1,): the draw's bins (:func:`bin_lanes`), whose tiles without a
    triangle show none in ``vis`` and are not read.
    """
    count = tri.shape[0] == 0
    for tile in range(lane0, offs.shape[0] - 1, step):
        if start[tile + 1] == start[tile]:
            if count:
                offs[tile + 1] = 0
            continue
        if count:
            offs[tile + 1] = _tile_quads(vis, tile, ntx, np.int64(0), tri, qxs, qys, mask)
        else:
            _tile_quads(vis, tile, ntx, offs[tile], tri, qxs, qys, mask)


@njit(cache=True, _nrt=False)
def _tile_quads(vis, tile, ntx, n, tri, qxs, qys, mask):
    """visible_quads for one tile, its quads written from index n on (only counted if ``tri``
    is empty). Returns the index after its last quad."""
    H, W = vis.shape
    write = tri.shape[0] > 0
    tx0 = (tile % ntx) * TILE
    ty0 = (tile // ntx) * TILE
    tx1, ty1 = min(tx0 + TILE, W), min(ty0 + TILE, H)
    for qy in range(ty0, ty1, 2):
        if qy + 1 >= H or (tx1 - tx0) & 1:
            n = _edge_quads(vis, qy, tx0, tx1, n, write, tri, qxs, qys, mask)
            continue
        r0, r1 = vis[qy], vis[qy + 1]
        if not write:
            # Counting: the usual blocks (one triangle over all four pixels, or none) in a
            # loop the compiler vectorizes; a row with any other block is counted block by
            # block below.
            whole, mixed = _count_whole(r0, r1, tx0 >> 1, tx1 >> 1)
            if mixed == 0:
                n += whole
                continue
        for qx in range(tx0, tx1, 2):
            a, b, c, d = r0[qx], r0[qx + 1], r1[qx], r1[qx + 1]
            if a == b and a == c and a == d:
                # The usual block: one triangle at all four pixels, or none.
                if a >= 0:
                    if write:
                        tri[n], qxs[n], qys[n], mask[n] = a, qx, qy, 15
                    n += 1
                continue
            n = _block_quads((np.int64(a), np.int64(b), np.int64(c), np.int64(d)), qx, qy, n,
                             write, tri, qxs, qys, mask)
    return n


@njit(cache=True, inline="always")
def _count_whole(r0, r1, b0, b1):
    """Over blocks b0 .. b1 - 1 of rows r0, r1: how many show one triangle at all four
    pixels, and how many show more than one, or a triangle and none."""
    whole, mixed = 0, 0
    for b in range(b0, b1):
        a = r0[2 * b]
        same = (a == r0[2 * b + 1]) & (a == r1[2 * b]) & (a == r1[2 * b + 1])
        whole += same & (a >= 0)
        mixed += not same
    return whole, mixed


@njit(cache=True, inline="always")
def _block_quads(ids, qx, qy, n, write, tri, qxs, qys, mask):
    # The quads of a block that shows the triangles ``ids`` (-1: none), written from n on.
    for k in range(4):
        bits = quad_mask(ids, k)
        if bits == 0:
            continue
        if write:
            tri[n], qxs[n], qys[n], mask[n] = ids[k], qx, qy, bits
        n += 1
    return n


@njit(cache=True, inline="always")
def _edge_quads(vis, qy, tx0, tx1, n, write, tri, qxs, qys, mask):
    # _tile_quads' blocks of row qy at the buffer's top or right edge (past it: none).
    for qx in range(tx0, tx1, 2):
        ids = (_shown(vis, qx, qy), _shown(vis, qx + 1, qy), _shown(vis, qx, qy + 1),
               _shown(vis, qx + 1, qy + 1))
        n = _block_quads(ids, qx, qy, n, write, tri, qxs, qys, mask)
    return n


@njit(cache=True, inline="always")
def _shown(vis, x, y):
    # The triangle vis shows at pixel (x, y); -1 outside the buffer.
    return np.int64(vis[y, x]) if x < vis.shape[1] and y < vis.shape[0] else np.int64(-1)


@njit(cache=True, nogil=True)
def raster_quads(lane0, step, X, Y, bias, bbox, start, tris, ntx, offs, tri, qxs, qys, mask):
    """All covered 2x2 quads of all triangles, in primitive order within each tile, for tiles
    lane0, lane0 + step, ... in two passes, as :func:`visible_quads` (the same arrays)."""
    count = tri.shape[0] == 0
    for tile in range(lane0, start.shape[0] - 1, step):
        tx0 = (tile % ntx) * TILE
        ty0 = (tile // ntx) * TILE
        n = np.int64(0) if count else offs[tile]
        for j in range(start[tile], start[tile + 1]):
            t = tris[j]
            x0, x1, y0, y1 = _tile_span(bbox, t, tx0, ty0)
            if x0 > x1 or y0 > y1:
                continue
            ax, ay, bx, by, cx, cy = X[t, 0], Y[t, 0], X[t, 1], Y[t, 1], X[t, 2], Y[t, 2]
            b0, b1, b2 = bias[t, 0], bias[t, 1], bias[t, 2]
            for qy in range(y0 & ~1, y1 + 1, 2):
                for qx in range(x0 & ~1, x1 + 1, 2):
                    bits = 0
                    for k in range(4):
                        x, y = qx + (k & 1), qy + (k >> 1)
                        if x < x0 or x > x1 or y < y0 or y > y1:
                            continue
                        px = x * ONE + HALF
                        py = y * ONE + HALF
                        if (_edge(bx, by, cx, cy, px, py) - b0 >= 0
                                and _edge(cx, cy, ax, ay, px, py) - b1 >= 0
                                and _edge(ax, ay, bx, by, px, py) - b2 >= 0):
                            bits |= 1 << k
                    if bits:
                        if not count:
                            tri[n], qxs[n], qys[n], mask[n] = t, qx, qy, bits
                        n += 1
        if count:
            offs[tile + 1] = n
