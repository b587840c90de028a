"""Per-fragment operation kernels: depth test, blending, colour and depth writes (§17.3).

The colour buffer holds values in [0, 1] like GL's normalized (UNORM) buffers: the shader's
colour is clamped before blending and the blended result is clamped again (§17.3.6).
"""

import numpy as np

from . import njit
from .raster import depth_passes
from .simd import store_rgba


@njit(cache=True, inline="always")
def _clamp01(v):
    if v != v:  # NaN: GL leaves it undefined; parvo writes 0.
        return 0.0
    return min(max(v, 0.0), 1.0)


@njit(cache=True, inline="always")
def _factor(code, c, s, d, sa, da, const, ca):
    """Blend factor for channel c (table 17.2); s, d: source, destination RGBA."""
    if code == 0:
        return 0.0
    if code == 1:
        return 1.0
    if code == 2:
        return s[c]
    if code == 3:
        return 1.0 - s[c]
    if code == 4:
        return d[c]
    if code == 5:
        return 1.0 - d[c]
    if code == 6:
        return sa
    if code == 7:
        return 1.0 - sa
    if code == 8:
        return da
    if code == 9:
        return 1.0 - da
    if code == 10:
        return const[c]
    if code == 11:
        return 1.0 - const[c]
    if code == 12:
        return ca
    if code == 13:
        return 1.0 - ca
    # src_alpha_saturate: (f, f, f, 1), f = min(As, 1 - Ad).
    return 1.0 if c == 3 else min(sa, 1.0 - da)


@njit(cache=True, inline="always")
def _equation(code, s, d, fs, fd):
    """Blend equation (table 17.1); min and max ignore the factors."""
    if code == 0:
        return s * fs + d * fd
    if code == 1:
        return s * fs - d * fd
    if code == 2:
        return d * fd - s * fs
    if code == 3:
        return min(s, d)
    return max(s, d)


@njit(cache=True, nogil=True)
def write_visible(color, qx, qy, qmask, q0, q1, rgba, old, cmask, clamp):
    """Opaque path: write each covered fragment's colour, clamped to [0, 1] if ``clamp``
    (pixels have one writer each, so chunks of quads may be written from several threads).

    Fragment 4 i + k of ``rgba`` is pixel k of quad q0 + i. If ``old`` has rows (the shape of
    ``rgba``), the colours replaced go there, so that writing ``old`` back unclamped undoes it.
    """
    H, W = color.shape[0], color.shape[1]
    every = cmask[0] and cmask[1] and cmask[2] and cmask[3]
    keep = old.shape[0] > 0
    for i in range(q1 - q0):
        q = q0 + i
        bits = qmask[q]
        for k in range(4):
            if bits >> k & 1:
                x, y = qx[q] + (k & 1), qy[q] + (k >> 1)
                if x < W and y < H:
                    f = 4 * i + k
                    if every and clamp:
                        # The usual write, its four channels at once.
                        if keep:
                            for c in range(4):
                                old[f, c] = color[y, x, c]
                        store_rgba(color, y, x, _clamp01(rgba[f, 0]), _clamp01(rgba[f, 1]),
                                   _clamp01(rgba[f, 2]), _clamp01(rgba[f, 3]))
                        continue
                    for c in range(4):
                        if every or cmask[c]:
                            if keep:
                                old[f, c] = color[y, x, c]
                            color[y, x, c] = _clamp01(rgba[f, c]) if clamp else rgba[f, c]


@njit(cache=True)
def fragment_ops(color, depth, qx, qy, qmask, q0, q1, rgba, kill, frag_z, depth_func,
                 depth_mask, blend, bconst, cmask):
    """Forward path: GL's per-fragment operations, fragment by fragment in primitive order.

    ``kill`` (F,) bool marks discarded fragments; ``depth_func`` < 0 disables the depth test
    (and, as in GL, depth writes); ``blend`` is (6,) int32 codes or an empty array for none.
    """
    H, W = color.shape[0], color.shape[1]
    do_blend = blend.shape[0] == 6
    s = np.empty(4, np.float64)
    d = np.empty(4, np.float64)
    o = np.empty(4, np.float64)
    for i in range(q1 - q0):
        q = q0 + i
        for k in range(4):
            f = 4 * i + k
            if not (qmask[q] >> k & 1) or kill[f]:
                continue
            x, y = qx[q] + (k & 1), qy[q] + (k >> 1)
            if x >= W or y >= H:
                continue
            if depth_func >= 0:
                z = frag_z[f]
                if not depth_passes(depth_func, z, depth[y, x]):
                    continue
                if depth_mask:
                    depth[y, x] = z
            for c in range(4):
                s[c] = _clamp01(rgba[f, c])
                d[c] = color[y, x, c]
            if do_blend:
                sa, da, ca = s[3], d[3], bconst[3]
                for c in range(4):
                    if c < 3:
                        fs = _factor(blend[0], c, s, d, sa, da, bconst, ca)
                        fd = _factor(blend[1], c, s, d, sa, da, bconst, ca)
                        r = _equation(blend[4], s[c], d[c], fs, fd)
                    else:
                        fs = _factor(blend[2], c, s, d, sa, da, bconst, ca)
                        fd = _factor(blend[3], c, s, d, sa, da, bconst, ca)
                        r = _equation(blend[5], s[c], d[c], fs, fd)
                    o[c] = _clamp01(r)
            else:
                for c in range(4):
                    o[c] = s[c]
            for c in range(4):
                if cmask[c]:
                    color[y, x, c] = o[c]


@njit(cache=True, nogil=True)
def to_unorm8(lane0, step, color, out):
    """out (H, W, 4) uint8, top row first = round(color * 255) of the window-oriented buffer,
    rows lane0, lane0 + step, ... (call it from ``step`` threads, lane0 = 0 .. step - 1; it
    releases the GIL).

    floor(c * 255 + 1/2) in float64, as GL converts to RGBA8 (and as NumPy would). Both
    buffers are C-contiguous; each row is one flat loop, which vectorizes.
    """
    for y in range(lane0, color.shape[0], step):
        unorm8_row(color, y, out)


@njit(cache=True, inline="always")
def unorm8_row(color, y, out):
    """Row y of :func:`to_unorm8`: out[H - 1 - y] = round(color[y] * 255)."""
    src = color[y].reshape(-1)
    dst = out[color.shape[0] - 1 - y].reshape(-1)
    for i in range(src.shape[0]):
        dst[i] = np.uint8(np.int64(np.floor(np.float64(src[i]) * 255.0 + 0.5)))


@njit(cache=True, nogil=True)
def fill_uncovered(lane0, step, color, vis, value):
    """color[y, x] = value (4,) where vis[y, x] < 0: a clear not yet written, at the pixels
    an opaque draw covered none of; rows lane0, lane0 + step, ... (call it from ``step``
    threads, lane0 = 0 .. step - 1; it releases the GIL)."""
    H, W = vis.shape
    r, g, b, a = value[0], value[1], value[2], value[3]
    for y in range(lane0, H, step):
        vrow, crow = vis[y], color[y]
        for x in range(np.uint64(W)):  # unsigned: no wraparound checks
            if vrow[x] < 0:
                crow[x, 0], crow[x, 1], crow[x, 2], crow[x, 3] = r, g, b, a


@njit(cache=True, nogil=True)
def fill_color(lane0, step, color, value):
    """color[y, x] = value (4,) at every pixel (glClear of the colour buffer); rows lane0,
    lane0 + step, ... (call it from ``step`` threads, lane0 = 0 .. step - 1)."""
    for y in range(lane0, color.shape[0], step):
        fill_row(color, y, value)


@njit(cache=True, inline="always")
def fill_row(color, y, value):
    """color[y, x] = value (4,) along row y, one vector store a pixel (the compiler leaves four
    scalar stores a pixel otherwise)."""
    r, g, b, a = value[0], value[1], value[2], value[3]
    for x in range(color.shape[1]):
        store_rgba(color, y, x, r, g, b, a)
