"""Texture sampling kernels (§8.14, §8.15): wrap, fetch, filter inside a level, filter
between levels, level of detail, anisotropy.

A texture reaches these kernels as one packed array: ``data`` (total, 4) float32 holding every
level's texels row after row (row 0 is t = 0, the image's bottom), with ``offs``, ``ws``, ``hs``
(L,) giving where each level starts and its size. ``codes`` = (min_filter, mag_filter, wrap_s,
wrap_t) follow :mod:`parvo.textures.state`; ``params`` = (lod_bias, min_lod, max_lod,
max_anisotropy); ``levels`` = (level_base, q) with q the last level sampled.

Careful with negative coordinates: texel indices come from ``floor``, never from truncation,
or the texels left of s = 0 come out one off and you get 1-texel bands.
"""

import math

import numpy as np

from . import lane_span, njit
from ..textures.state import MAX_TEXTURE_LOD_BIAS
from .simd import (COORD_LIMIT, blend_quad_repeat, blend_quad_repeat2, blend_texel,
                   blend_texels, pack_channels, sample_pack_repeat, sample_pack_repeat2,
                   sample_planes_repeat, sample_planes_repeat2, sample_rows_repeat,
                   sample_rows_repeat2)

# Quads are handed to threads in blocks of BLOCK, block b to lane b mod LANES: the costly
# quads (near a horizon, say) are spread over every thread instead of landing on one.
BLOCK = 64
LANES = 64
# The per-sample functions allocate nothing, so they are compiled without Numba's reference
# counting (_nrt=False): its atomic increments of every array argument on every call cost
# more than the filtering itself.


@njit(cache=True, inline="always")
def wrap(c, n, mode):
    """Wrap an integer texel coordinate c of a level with n texels (table 8.20).

    Returns the texel index, or -1 for a texel that reads the border colour.
    """
    if mode == 0:  # repeat
        if n & (n - 1) == 0:
            return c & (n - 1)  # the same as c % n for a power of two, without a division
        return c % n
    if mode == 1:  # clamp_to_edge
        return min(max(c, 0), n - 1)
    if mode == 2:  # clamp_to_border: -1 and n (and beyond) read the border
        return c if 0 <= c < n else -1
    if mode == 3:  # mirrored_repeat: (n - 1) - mirror((c mod 2n) - n)
        m = c % (2 * n) - n
        return (n - 1) - (m if m >= 0 else -(1 + m))
    # mirror_clamp_to_edge: clamp(mirror(c), 0, n - 1)
    return min(c if c >= 0 else -(1 + c), n - 1)


@njit(cache=True, inline="always")
def _texel(data, off, w, i, j, border):
    """The 4 channels of texel (i, j) of a level, or the border colour for i or j = -1."""
    if i < 0 or j < 0:
        return border[0], border[1], border[2], border[3]
    k = off + j * w + i
    return data[k, 0], data[k, 1], data[k, 2], data[k, 3]


@njit(cache=True, inline="always")
def _linear_axis(c, n, mode):
    """LINEAR along one axis at coordinate c (s x w): the texels i0, i1 (wrapped; -1 reads
    the border) and the weight alpha of i1. i0 = floor(c - 1/2), alpha = frac(c - 1/2)."""
    f = math.floor(c - 0.5)
    alpha = (c - 0.5) - f
    i0 = np.int64(f)
    if mode == 0:  # repeat: (i0 + 1) mod n from i0 mod n, one division fewer
        i0 = wrap(i0, n, 0)
        return i0, (i0 + 1 if i0 + 1 < n else 0), alpha
    return wrap(i0, n, mode), wrap(i0 + 1, n, mode), alpha


@njit(cache=True, _nrt=False, error_model="numpy")
def filter_level(data, off, w, h, s, t, linear, ws, wt, border, weight, o0, o1, o2, o3):
    """(o0, o1, o2, o3) + ``weight`` x the NEAREST or LINEAR sample of one level at (s, t).

    The accumulators are added to texel by texel, in a fixed order.
    """
    u = s * w
    v = t * h
    if not linear:
        # NEAREST: i = wrap(floor(u)).
        i = wrap(np.int64(math.floor(u)), w, ws)
        j = wrap(np.int64(math.floor(v)), h, wt)
        c0, c1, c2, c3 = _texel(data, off, w, i, j, border)
        return o0 + weight * c0, o1 + weight * c1, o2 + weight * c2, o3 + weight * c3
    # LINEAR: bilinear blend of four texels.
    i0, i1, a = _linear_axis(u, w, ws)
    j0, j1, b = _linear_axis(v, h, wt)
    wgt = weight * (1 - a) * (1 - b)
    c0, c1, c2, c3 = _texel(data, off, w, i0, j0, border)
    o0, o1, o2, o3 = o0 + wgt * c0, o1 + wgt * c1, o2 + wgt * c2, o3 + wgt * c3
    wgt = weight * a * (1 - b)
    c0, c1, c2, c3 = _texel(data, off, w, i1, j0, border)
    o0, o1, o2, o3 = o0 + wgt * c0, o1 + wgt * c1, o2 + wgt * c2, o3 + wgt * c3
    wgt = weight * (1 - a) * b
    c0, c1, c2, c3 = _texel(data, off, w, i0, j1, border)
    o0, o1, o2, o3 = o0 + wgt * c0, o1 + wgt * c1, o2 + wgt * c2, o3 + wgt * c3
    wgt = weight * a * b
    c0, c1, c2, c3 = _texel(data, off, w, i1, j1, border)
    return o0 + wgt * c0, o1 + wgt * c1, o2 + wgt * c2, o3 + wgt * c3


@njit(cache=True, _nrt=False)
def sample_level(data, off, w, h, s, t, linear, ws, wt, border, weight, out):
    """Add ``weight`` x the NEAREST or LINEAR sample of one level at (s, t) to ``out``."""
    out[0], out[1], out[2], out[3] = filter_level(data, off, w, h, s, t, linear, ws, wt, border,
                                                  weight, out[0], out[1], out[2], out[3])


@njit(cache=True, _nrt=False)
def select_levels(lam, codes, base, q):
    """The levels a sample with level of detail lam reads (§8.14.2, §8.14.3).

    Returns (d1, d2, f, linear, two): level d1, and d2 with weight f when ``two``
    (*_MIPMAP_LINEAR between levels); ``linear``: LINEAR rather than NEAREST inside a level.
    """
    min_code = codes[0]
    if lam <= 0.0:
        # Magnification: mag_filter on the base level.
        return base, base, 0.0, codes[1] == 1, False
    mip = min_code >> 1
    lin = (min_code & 1) == 1
    d1 = base  # mip == 0: no mipmaps, the base level
    f = 0.0
    if mip == 1:
        # *_MIPMAP_NEAREST: d = base if lam <= 1/2, else base + ceil(lam + 1/2) - 1, <= q.
        if lam > 0.5:
            d1 = min(base + np.int64(math.ceil(lam + 0.5)) - 1, q)
    elif mip == 2:
        # *_MIPMAP_LINEAR: blend levels floor(lam) and floor(lam) + 1 by frac(lam).
        if lam >= q - base:
            d1 = q
        else:
            d1 = base + np.int64(math.floor(lam))
            f = lam - math.floor(lam)
    return d1, min(d1 + 1, q), f, lin, mip == 2 and d1 != q


@njit(cache=True, _nrt=False, inline="always")
def _sample_lod(data, offs, ws_, hs_, base, q, codes, border, s, t, lam, weight, o0, o1, o2,
                o3):
    """(o0..o3) + weight x the sample at (s, t) with level of detail lam."""
    d1, d2, f, lin, two = select_levels(lam, codes, base, q)
    ws, wt = codes[2], codes[3]
    if not two:
        return filter_level(data, offs[d1], ws_[d1], hs_[d1], s, t, lin, ws, wt, border, weight,
                            o0, o1, o2, o3)
    o0, o1, o2, o3 = filter_level(data, offs[d1], ws_[d1], hs_[d1], s, t, lin, ws, wt, border,
                                  weight * (1 - f), o0, o1, o2, o3)
    return filter_level(data, offs[d2], ws_[d2], hs_[d2], s, t, lin, ws, wt, border,
                        weight * f, o0, o1, o2, o3)


@njit(cache=True, _nrt=False, error_model="numpy")
def filter_level_quad(data, off, w, h, st, use, linear, ws, wt, border, weight, acc):
    """acc[m] += weight x :func:`filter_level` at st[m] for the fragments m of a quad with
    use[m]: the same operations in the same order; where no texel read is the border's, the
    four channels of each texel are blended together (:mod:`parvo._kernels.simd`)."""
    for m in range(4):
        if not use[m]:
            continue
        s, t = st[m, 0], st[m, 1]
        if linear:
            i0, i1, a = _linear_axis(s * w, w, ws)
            j0, j1, b = _linear_axis(t * h, h, wt)
            if min(i0, i1, j0, j1) >= 0:
                r0, r1 = off + j0 * w, off + j1 * w
                blend_texels(acc, m, data, r0 + i0, r0 + i1, r1 + i0, r1 + i1,
                             weight * (1 - a) * (1 - b), weight * a * (1 - b),
                             weight * (1 - a) * b, weight * a * b)
                continue
        else:
            i = wrap(np.int64(math.floor(s * w)), w, ws)
            j = wrap(np.int64(math.floor(t * h)), h, wt)
            if i >= 0 and j >= 0:
                blend_texel(acc, m, data, off + j * w + i, weight)
                continue
        # A border texel (clamp_to_border): filter_level itself (a call: rarely taken).
        acc[m, 0], acc[m, 1], acc[m, 2], acc[m, 3] = filter_level(
            data, off, w, h, s, t, linear, ws, wt, border, weight, acc[m, 0], acc[m, 1],
            acc[m, 2], acc[m, 3])


@njit(cache=True, _nrt=False)
def sample_quad(data, offs, ws_, hs_, base, q, codes, params, border, st, use, lam_b, bias,
                acc):
    """:func:`sample_fragment` for the fragments m of a quad with use[m], all with the same
    isotropic footprint (N = 1) and bias: acc (4, 4) float64 gets their samples.

    The level of detail and the levels (:func:`select_levels`) are chosen once for the quad;
    st is clamped in place; a non-finite coordinate gives (0, 0, 0, 0).
    """
    _quad_any_filter(data, offs, ws_, hs_, base, q, codes, params, border, st, use, lam_b, bias,
                     acc)


@njit(cache=True, _nrt=False, inline="always")
def _quad_any_filter(data, offs, ws_, hs_, base, q, codes, params, border, st, use, lam_b, bias,
                     acc):
    # sample_quad's body, compiled into sample_quads_packed's loop as well.
    d1, d2, f, lin, two = _quad_levels(codes, params, base, q, st, use, lam_b, bias, acc)
    ws, wt = codes[2], codes[3]
    # LINEAR with both axes repeating on levels whose sizes are powers of two (the usual
    # mipmapped texture): the same arithmetic with the four fragments as vector lanes, the
    # two levels of *_MIPMAP_LINEAR in one pass (the same additions in the same order).
    if not two:
        if _repeats(lin, ws, wt, ws_[d1], hs_[d1]):
            blend_quad_repeat(acc, data, offs[d1], ws_[d1], hs_[d1], 1.0, st, use)
        else:
            filter_level_quad(data, offs[d1], ws_[d1], hs_[d1], st, use, lin, ws, wt, border,
                              1.0, acc)
        return
    if _repeats(lin, ws, wt, ws_[d1], hs_[d1]) and _repeats(lin, ws, wt, ws_[d2], hs_[d2]):
        _blend_two_levels(data, offs, ws_, hs_, st, use, d1, d2, f, acc)
        return
    filter_level_quad(data, offs[d1], ws_[d1], hs_[d1], st, use, lin, ws, wt, border,
                      1.0 * (1 - f), acc)
    filter_level_quad(data, offs[d2], ws_[d2], hs_[d2], st, use, lin, ws, wt, border, 1.0 * f,
                      acc)


@njit(cache=True, _nrt=False, inline="always")
def _quad_lanes_filter(data, offs, ws_, hs_, base, q, codes, params, border, st, use, lam_b,
                       bias, acc):
    """:func:`sample_quad` for a sampler whose every sample takes the vector-lane filters
    (:func:`filters_in_lanes`): the same result, compiled without the general filters."""
    d1, d2, f, lin, two = _quad_levels(codes, params, base, q, st, use, lam_b, bias, acc)
    if not two:
        blend_quad_repeat(acc, data, offs[d1], ws_[d1], hs_[d1], 1.0, st, use)
    else:
        _blend_two_levels(data, offs, ws_, hs_, st, use, d1, d2, f, acc)


@njit(cache=True, _nrt=False)
def sample_quads_packed(data, offs, ws_, hs_, base, q, codes, params, border, n, uv, bits, at,
                        lod, st, use, acc, out):
    """``texture()`` with shader bias 0 for the n quads of a row of a compiled stage, each
    quad's level of detail from its own footprint (:func:`sample_2d` in mode 0), the samples
    packed into the channel rows of ``out`` (4, cap) float32 as :func:`simd.pack_channels`
    packs them: quad k's fragments m with bit m of ``bits[k]`` set, at the float32
    coordinates ``uv[k, m]`` (all four pixels, for the derivatives) read as float64, from
    column ``at[k]`` on. ``lod`` (4, cap) float64, ``st``, ``use``, ``acc``: scratch.

    One call for a row's quads rather than one a quad (the arrays a call passes cost more
    than a quad's filtering), the footprints first, all together, so that their square
    roots and logarithms overlap."""
    _footprints(0, n, uv, ws_[base], hs_[base], params[3] if codes[0] >= 2 else 1.0, lod)
    for k in range(n):
        if lod[1, k] <= 1.0:
            # One isotropic footprint for the quad: its covered fragments sampled together.
            _load_quad(uv, bits[k], k, st, use)
            _quad_any_filter(data, offs, ws_, hs_, base, q, codes, params, border, st, use,
                             lod[0, k], 0.0, acc)
            pack_channels(acc, bits[k], out, at[k])
            continue
        j = at[k]
        for m in range(4):
            if bits[k] >> m & 1:
                a0, a1, a2, a3 = sample_fragment(
                    data, offs, ws_, hs_, base, q, codes, params, border,
                    np.float64(uv[k, m, 0]), np.float64(uv[k, m, 1]), lod[0, k],
                    np.int64(lod[1, k]), lod[2, k], lod[3, k], 0.0)
                out[0, j], out[1, j] = np.float32(a0), np.float32(a1)
                out[2, j], out[3, j] = np.float32(a2), np.float32(a3)
                j += 1


@njit(cache=True, _nrt=False)
def sample_quads_packed_in_lanes(data, offs, ws_, hs_, base, q, codes, params, border, n, uv,
                                 bits, at, lod, out):
    """:func:`sample_quads_packed` for a sampler that :func:`filters_in_lanes` accepts (every
    footprint isotropic), compiled with the vector-lane filters alone: each quad's steps of
    :func:`_quad_lanes_filter` and its packing in one pass (:func:`simd.sample_pack_repeat`),
    its coordinates and samples kept in registers (no scratch but ``lod``)."""
    _isotropic_lods(0, n, uv, ws_[base], hs_[base], 0.0, params, lod)
    for k in range(n):
        d1, d2, f, _, two = select_levels(_final_lod(lod[0, k], 0.0, params), codes, base, q)
        if not two:
            sample_pack_repeat(data, offs[d1], ws_[d1], hs_[d1], 1.0, uv, k, bits[k], out,
                               at[k])
        else:
            sample_pack_repeat2(data, offs[d1], ws_[d1], hs_[d1], 1.0 * (1 - f), offs[d2],
                                ws_[d2], hs_[d2], 1.0 * f, uv, k, bits[k], out, at[k])


@njit(cache=True, inline="always")
def _footprints(k0, n, uv, wb, hb, max_aniso, lod):
    """lod[:, k] = :func:`footprint_lod` of quad k0 + k, k < n (lambda_base, N, major axis ds,
    dt), from its coordinates' :func:`_differences`."""
    for k in range(n):
        dsdx, dtdx, dsdy, dtdy = _differences(uv, k0 + k)
        lam, n_q, ms, mt = footprint_lod(dsdx, dtdx, dsdy, dtdy, wb, hb, max_aniso)
        lod[0, k], lod[1, k], lod[2, k], lod[3, k] = lam, n_q, ms, mt


@njit(cache=True, inline="always")
def _differences(uv, j):
    """Quad j's coordinate differences (ds/dx, dt/dx, ds/dy, dt/dy) in float64: right minus
    left, top minus bottom."""
    s0, t0 = np.float64(uv[j, 0, 0]), np.float64(uv[j, 0, 1])
    return (np.float64(uv[j, 1, 0]) - s0, np.float64(uv[j, 1, 1]) - t0,
            np.float64(uv[j, 2, 0]) - s0, np.float64(uv[j, 2, 1]) - t0)


@njit(cache=True, inline="always")
def _isotropic_lods(k0, n, uv, wb, hb, bias, params, lod):
    """lod[0, k] = lambda_base of quad k0 + k's isotropic footprint, k < n, from its
    coordinates' :func:`_differences` (log2 of the scale factor rho, as :func:`footprint_lod`
    finds it), for a sample with shader ``bias``.

    Where rho <= 1 (lambda_base <= 0: magnified) and the biases add to 0, log2 is not called
    and lod[0, k] is 0: lambda = min(max(lambda_base, min_lod), max_lod) is then either
    min(min_lod, max_lod), whatever lambda_base is (min_lod > 0), or <= 0, magnification,
    whose level does not depend on lambda; lambda_base = 0 gives the same levels."""
    # The scale factors first, in a loop the compiler vectorizes, then their logarithms.
    for k in range(n):
        dsdx, dtdx, dsdy, dtdy = _differences(uv, k0 + k)
        rx, ry = _axes(dsdx, dtdx, dsdy, dtdy, wb, hb)
        lod[0, k] = max(rx, ry)
    _log2_rhos(n, params[0] + bias == 0.0, lod)


@njit(cache=True, inline="always")
def _isotropic_lods_planes(k0, n, uvp, wb, hb, bias, params, lod):
    """:func:`_isotropic_lods` for coordinates in planes: uvp (2, F), s then t."""
    for k in range(n):
        j = 4 * (k0 + k)
        s0, t0 = np.float64(uvp[0, j]), np.float64(uvp[1, j])
        rx, ry = _axes(np.float64(uvp[0, j + 1]) - s0, np.float64(uvp[1, j + 1]) - t0,
                       np.float64(uvp[0, j + 2]) - s0, np.float64(uvp[1, j + 2]) - t0, wb, hb)
        lod[0, k] = max(rx, ry)
    _log2_rhos(n, params[0] + bias == 0.0, lod)


@njit(cache=True, inline="always")
def _log2_rhos(n, unbiased, lod):
    # lod[0, k] = lambda_base = log2 of the scale factor rho there, k < n (0 where magnified
    # and unbiased: see _isotropic_lods).
    for k in range(n):
        rho = lod[0, k]
        if unbiased and rho <= 1.0:
            lod[0, k] = 0.0
        else:
            lod[0, k] = math.log2(rho) if rho > 0 else -math.inf


@njit(cache=True, inline="always")
def _load_quad(uv, bits, k, st, use):
    for m in range(4):
        st[m, 0], st[m, 1] = np.float64(uv[k, m, 0]), np.float64(uv[k, m, 1])
        use[m] = bits >> m & 1 == 1


@njit(cache=True, _nrt=False, inline="always")
def _quad_levels(codes, params, base, q, st, use, lam_b, bias, acc):
    """sample_quad's first steps: acc zeroed, st clamped (use[m] cleared for a non-finite
    coordinate), the levels (:func:`select_levels`) of the quad's level of detail."""
    for m in range(4):
        for c in range(4):
            acc[m, c] = 0.0
        if use[m]:
            if math.isfinite(st[m, 0]) and math.isfinite(st[m, 1]):
                st[m, 0], st[m, 1] = _finite_coord(st[m, 0]), _finite_coord(st[m, 1])
            else:
                use[m] = False
    return select_levels(_final_lod(lam_b, bias, params), codes, base, q)


@njit(cache=True, _nrt=False, inline="always")
def _blend_two_levels(data, offs, ws_, hs_, st, use, d1, d2, f, acc):
    blend_quad_repeat2(acc, data, offs[d1], ws_[d1], hs_[d1], 1.0 * (1 - f), offs[d2],
                       ws_[d2], hs_[d2], 1.0 * f, st, use)


def filters_in_lanes(sampler):
    """Whether every sample of ``sampler`` (:meth:`Texture.sampler_arrays`) with one isotropic
    footprint per quad takes the vector-lane filters: LINEAR inside every level (minification
    and magnification), both axes repeating, no anisotropy, and every level it may read with
    power-of-two sizes. A compiled stage for such a texture is built with those filters
    alone, like a shader variant for the sampler's state."""
    codes, params = sampler.codes, sampler.params
    base = int(sampler.levels[0])
    last = int(sampler.levels[1]) if codes[0] >= 2 else base  # without mipmaps: the base
    sizes = [(int(sampler.ws[d]), int(sampler.hs[d])) for d in range(base, last + 1)]
    return bool(codes[0] & 1 == 1 and codes[1] == 1 and codes[2] == 0 and codes[3] == 0
                and not (codes[0] >= 2 and params[3] > 1.0)
                and all(w & (w - 1) == 0 and h & (h - 1) == 0 for w, h in sizes))


@njit(cache=True, inline="always")
def _repeats(linear, ws, wt, w, h):
    """LINEAR with both axes repeating on a level whose sizes are powers of two (the usual
    mipmapped texture): what :mod:`parvo._kernels.simd`'s repeat filters handle."""
    return linear and ws == 0 and wt == 0 and w & (w - 1) == 0 and h & (h - 1) == 0


@njit(cache=True, inline="always")
def _finite_coord(x):
    return min(max(x, -COORD_LIMIT), COORD_LIMIT)


@njit(cache=True, inline="always")
def _axes(dsdx, dtdx, dsdy, dtdy, w, h):
    """The lengths of the footprint's x and y axes in texels: |d(u, v)/dx|, |d(u, v)/dy|."""
    return (math.sqrt((dsdx * w) ** 2 + (dtdx * h) ** 2),
            math.sqrt((dsdy * w) ** 2 + (dtdy * h) ** 2))


@njit(cache=True, _nrt=False)
def footprint_lod(dsdx, dtdx, dsdy, dtdy, w, h, max_aniso):
    """lambda_base, N and the major axis (ds, dt) of a pixel's footprint.

    Scale factor rho = max(|d(u,v)/dx|, |d(u,v)/dy|) (eq. 8.11); with anisotropy
    (ARB_texture_filter_anisotropic) N = min(ceil(rho_max / rho_min), max_anisotropy) samples
    along the major axis at lambda = log2(rho_max / N).
    """
    rx, ry = _axes(dsdx, dtdx, dsdy, dtdy, w, h)
    if max_aniso <= 1.0 or not (math.isfinite(rx) and math.isfinite(ry)):
        # Isotropic; also for non-finite derivatives, which have no axis to sample along
        # (and whose N would be undefined).
        rho = max(rx, ry)
        lam = math.log2(rho) if rho > 0 else -math.inf
        return lam, 1, 0.0, 0.0
    rmax, rmin = max(rx, ry), min(rx, ry)
    if rmax == 0.0:
        return -math.inf, 1, 0.0, 0.0
    n = max_aniso if rmin == 0.0 else min(math.ceil(rmax / rmin), max_aniso)
    n_int = max(np.int64(n), 1)
    lam = math.log2(rmax / n_int)
    if rx >= ry:
        return lam, n_int, dsdx, dtdx
    return lam, n_int, dsdy, dtdy


@njit(cache=True, inline="always")
def _final_lod(lam_base, shader_bias, params):
    # lambda' = lambda_base + clamp(bias_texobj + bias_shader); lambda = clamp(lambda', min, max)
    bias = min(max(params[0] + shader_bias, -MAX_TEXTURE_LOD_BIAS), MAX_TEXTURE_LOD_BIAS)
    lam = lam_base + bias
    if lam != lam:  # NaN derivatives: sample the base level
        lam = 0.0
    return min(max(lam, params[1]), params[2])


@njit(cache=True, nogil=True)
def sample_2d(lane0, step, data, offs, ws_, hs_, levels, codes, params, border, st, mode, grads,
              lods, bias, out):
    """Sample a 2D texture at every fragment: the blocks of quads of lanes lane0, lane0 + step,
    ... of LANES (call it from ``step`` threads, lane0 = 0 .. step - 1, or with 0, 1 for all
    on the calling thread, as a compiled shader's chunk does; it releases the GIL).

    st : (F, 2) texture coordinates. mode 0: LOD from the 2x2 quads of ``st`` (``texture``),
    one lambda per quad from its lower-left pixel as llvmpipe does; mode 1: from ``grads``
    (F, 4) = (ds/dx, dt/dx, ds/dy, dt/dy) (``textureGrad``); mode 2: lambda_base = ``lods``
    (F,) (``textureLod``: no shader bias, no anisotropy; the texture's lod_bias still applies,
    eq. 8.7 with lambda_base = lod, as llvmpipe and softpipe do). ``bias`` (F,) is the shader's
    bias.
    Fragments with a non-finite coordinate get (0, 0, 0, 0). ``out`` is (F, 4) float32.
    """
    F = st.shape[0]
    max_aniso = params[3] if codes[0] >= 2 else 1.0
    nq = (F + 3) // 4
    nblk = (nq + BLOCK - 1) // BLOCK
    qst = np.empty((4, 2))
    use = np.empty(4, np.bool_)
    acc = np.empty((4, 4))
    for lane in range(lane0, LANES, step):
        for blk in range(lane, nblk, LANES):
            for g in range(blk * BLOCK, min(nq, (blk + 1) * BLOCK)):
                _sample_quad(g, data, offs, ws_, hs_, levels, codes, params, border, st, mode,
                             grads, lods, bias, max_aniso, qst, use, acc, out)


@njit(cache=True, nogil=True)
def sample_quads_serial(data, offs, ws_, hs_, levels, codes, params, border, uv, bias, out):
    """``texture()`` in a compiled shader's chunk, on the calling thread: :func:`sample_2d` in
    mode 0 (the level of detail from each 2x2 quad) with one shader ``bias`` for all, reading
    the float32 coordinates ``uv`` (F, 2), F a multiple of 4, as float64. The same result."""
    max_aniso = params[3] if codes[0] >= 2 else 1.0
    base, q = levels[0], levels[1]
    wb, hb = ws_[base], hs_[base]
    st = np.empty((4, 2))
    use = np.empty(4, np.bool_)
    acc = np.empty((4, 4))
    for g in range(uv.shape[0] // 4):
        f0 = 4 * g
        for m in range(4):
            st[m, 0], st[m, 1] = np.float64(uv[f0 + m, 0]), np.float64(uv[f0 + m, 1])
            use[m] = True
        lam, n, ms, mt = footprint_lod(st[1, 0] - st[0, 0], st[1, 1] - st[0, 1],
                                       st[2, 0] - st[0, 0], st[2, 1] - st[0, 1], wb, hb,
                                       max_aniso)
        if n <= 1:
            # One isotropic footprint for the quad: its four samples together.
            sample_quad(data, offs, ws_, hs_, base, q, codes, params, border, st, use, lam,
                        bias, acc)
            for m in range(4):
                for c in range(4):
                    out[f0 + m, c] = acc[m, c]
        else:
            for m in range(4):
                out[f0 + m, 0], out[f0 + m, 1], out[f0 + m, 2], out[f0 + m, 3] = \
                    sample_fragment(data, offs, ws_, hs_, base, q, codes, params, border,
                                    st[m, 0], st[m, 1], lam, n, ms, mt, bias)



# sample_quads_serial_in_lanes finds the footprints of this many quads at a time.
QUAD_BLOCK = 64


@njit(cache=True, nogil=True)
def sample_quads_serial_in_lanes(data, offs, ws_, hs_, levels, codes, params, border, uv, bias,
                                 out):
    """:func:`sample_quads_serial` for a sampler that :func:`filters_in_lanes` accepts,
    compiled without the general filters: as a compiled stage samples a row
    (:func:`sample_quads_packed_in_lanes`), the footprints of QUAD_BLOCK quads first, all
    together, then their samples by the vector-lane filters. The same result."""
    quads = np.ascontiguousarray(uv).reshape((uv.shape[0] // 4, 4, 2))
    _quads_in_lanes_serial(data, offs, ws_, hs_, levels, codes, params, border, quads, bias,
                           np.empty((4, QUAD_BLOCK)), np.empty((4, 2)), np.empty(4, np.bool_),
                           np.empty((4, 4)), out)


@njit(cache=True, nogil=True, _nrt=False)
def _quads_in_lanes_serial(data, offs, ws_, hs_, levels, codes, params, border, uv, bias, lod,
                           st, use, acc, out):
    # sample_quads_serial_in_lanes' loop, uv (F / 4, 4, 2) a quad a row, lod (4, QUAD_BLOCK),
    # st, use, acc scratch. Without reference counts (it allocates nothing): with them, the
    # inlined filter counted its arrays in and out for every quad (half as slow again).
    base, q = levels[0], levels[1]
    nq = uv.shape[0]
    for k0 in range(0, nq, QUAD_BLOCK):
        n = min(QUAD_BLOCK, nq - k0)
        _footprints(k0, n, uv, ws_[base], hs_[base], 1.0, lod)
        for k in range(n):
            _load_quad(uv, 15, k0 + k, st, use)
            _quad_lanes_filter(data, offs, ws_, hs_, base, q, codes, params, border, st, use,
                               lod[0, k], bias, acc)
            f = 4 * (k0 + k)
            for m in range(4):
                for c in range(4):
                    out[f + m, c] = acc[m, c]


@njit(cache=True, nogil=True)
def sample_quads_rows_in_lanes(data, offs, ws_, hs_, levels, codes, params, border, uv, bias,
                               out):
    """:func:`sample_quads_serial_in_lanes` for float32 coordinates ``uv`` (F, 2), C-contiguous:
    each quad is sampled as a compiled stage's row is (:func:`sample_quads_packed_in_lanes`),
    its coordinates and samples in registers, and its four samples stored as rows of ``out``
    (F, 4) float32. The same result."""
    _quads_in_rows(data, offs, ws_, hs_, levels, codes, params,
                   uv.reshape((uv.shape[0] // 4, 4, 2)), bias, np.empty((4, QUAD_BLOCK)), out)


@njit(cache=True, nogil=True)
def sample_quads_planes_in_lanes(data, offs, ws_, hs_, levels, codes, params, border, uvp, bias,
                                 out):
    """:func:`sample_quads_rows_in_lanes` in planes: the coordinates ``uvp`` (2, F) float32 (s,
    then t: the transpose of a Fortran-ordered (F, 2) array), the samples ``out`` (4, F)
    float32, channel c of fragment f at out[c, f] (the transpose of the (F, 4) result,
    Fortran-ordered). The same result."""
    _quads_in_planes(data, offs, ws_, hs_, levels, codes, params, uvp, bias,
                     np.empty((4, QUAD_BLOCK)), out)


@njit(cache=True, nogil=True, _nrt=False)
def _quads_in_planes(data, offs, ws_, hs_, levels, codes, params, uvp, bias, lod, out):
    # sample_quads_planes_in_lanes' loop, as _quads_in_rows' (uvp (2, F) planes).
    base, q = levels[0], levels[1]
    nq = uvp.shape[1] // 4
    for k0 in range(0, nq, QUAD_BLOCK):
        n = min(QUAD_BLOCK, nq - k0)
        _isotropic_lods_planes(k0, n, uvp, ws_[base], hs_[base], bias, params, lod)
        for k in range(n):
            d1, d2, f, _, two = select_levels(_final_lod(lod[0, k], bias, params), codes, base,
                                              q)
            if not two:
                sample_planes_repeat(data, offs[d1], ws_[d1], hs_[d1], 1.0, uvp, k0 + k, out,
                                     4 * (k0 + k))
            else:
                sample_planes_repeat2(data, offs[d1], ws_[d1], hs_[d1], 1.0 * (1 - f), offs[d2],
                                      ws_[d2], hs_[d2], 1.0 * f, uvp, k0 + k, out, 4 * (k0 + k))


@njit(cache=True, nogil=True, _nrt=False)
def _quads_in_rows(data, offs, ws_, hs_, levels, codes, params, uv, bias, lod, out):
    # sample_quads_rows_in_lanes' loop, uv (F / 4, 4, 2) a quad a row, lod (4, QUAD_BLOCK)
    # scratch: the levels of detail of QUAD_BLOCK quads, then their samples.
    base, q = levels[0], levels[1]
    nq = uv.shape[0]
    for k0 in range(0, nq, QUAD_BLOCK):
        n = min(QUAD_BLOCK, nq - k0)
        _isotropic_lods(k0, n, uv, ws_[base], hs_[base], bias, params, lod)
        for k in range(n):
            d1, d2, f, _, two = select_levels(_final_lod(lod[0, k], bias, params), codes, base,
                                              q)
            if not two:
                sample_rows_repeat(data, offs[d1], ws_[d1], hs_[d1], 1.0, uv, k0 + k, out,
                                   4 * (k0 + k))
            else:
                sample_rows_repeat2(data, offs[d1], ws_[d1], hs_[d1], 1.0 * (1 - f), offs[d2],
                                    ws_[d2], hs_[d2], 1.0 * f, uv, k0 + k, out, 4 * (k0 + k))


@njit(cache=True, _nrt=False)
def _sample_quad(g, data, offs, ws_, hs_, levels, codes, params, border, st, mode, grads, lods,
                 bias, max_aniso, qst, use, acc, out):
    F = st.shape[0]
    base, q = levels[0], levels[1]
    wb, hb = ws_[base], hs_[base]
    f0 = 4 * g
    f1 = min(f0 + 4, F)
    # Level of detail for the quad (mode 0) or per fragment.
    lam_q, n_q, ms_q, mt_q = 0.0, 1, 0.0, 0.0
    if mode == 0 and f1 - f0 == 4:
        lam_q, n_q, ms_q, mt_q = footprint_lod(
            st[f0 + 1, 0] - st[f0, 0], st[f0 + 1, 1] - st[f0, 1],
            st[f0 + 2, 0] - st[f0, 0], st[f0 + 2, 1] - st[f0, 1], wb, hb, max_aniso)
        if n_q <= 1 and bias[f0] == bias[f0 + 1] == bias[f0 + 2] == bias[f0 + 3]:
            # One isotropic footprint and bias for the whole quad: its four samples together.
            for m in range(4):
                qst[m, 0], qst[m, 1] = st[f0 + m, 0], st[f0 + m, 1]
                use[m] = True
            sample_quad(data, offs, ws_, hs_, base, q, codes, params, border, qst, use, lam_q,
                        bias[f0], acc)
            for m in range(4):
                for c in range(4):
                    out[f0 + m, c] = acc[m, c]
            return
    for f in range(f0, f1):
        if mode == 0:
            lam_b, n, ms, mt = lam_q, n_q, ms_q, mt_q
        elif mode == 1:
            lam_b, n, ms, mt = footprint_lod(grads[f, 0], grads[f, 1], grads[f, 2],
                                             grads[f, 3], wb, hb, max_aniso)
        else:
            lam_b, n, ms, mt = lods[f], 1, 0.0, 0.0
        out[f, 0], out[f, 1], out[f, 2], out[f, 3] = sample_fragment(
            data, offs, ws_, hs_, base, q, codes, params, border, st[f, 0], st[f, 1], lam_b, n,
            ms, mt, bias[f])


@njit(cache=True, _nrt=False)
def sample_fragment(data, offs, ws_, hs_, base, q, codes, params, border, s, t, lam_b, n, ms,
                    mt, bias):
    """The sample (4 float64) at (s, t) for a footprint (lambda_base, N, major axis ms, mt) from
    :func:`footprint_lod`, with the shader's ``bias``; (0, 0, 0, 0) for a non-finite (s, t)."""
    o0, o1, o2, o3 = 0.0, 0.0, 0.0, 0.0
    if not (math.isfinite(s) and math.isfinite(t)):
        return o0, o1, o2, o3
    s, t = _finite_coord(s), _finite_coord(t)
    lam = _final_lod(lam_b, bias, params)
    if n <= 1:
        return _sample_lod(data, offs, ws_, hs_, base, q, codes, border, s, t, lam, 1.0, o0, o1,
                           o2, o3)
    # N samples spread evenly along the footprint's major axis, each filtered at
    # lambda = log2(rho_max / N), which may be a magnification (lambda <= 0) when the
    # major axis spans fewer than N texels: the N samples still cover the footprint.
    for k in range(n):
        o = (k + 0.5) / n - 0.5
        # Clamped again: a huge footprint must not push floor() past int64.
        o0, o1, o2, o3 = _sample_lod(data, offs, ws_, hs_, base, q, codes, border,
                                     _finite_coord(s + o * ms), _finite_coord(t + o * mt), lam,
                                     1.0 / n, o0, o1, o2, o3)
    return o0, o1, o2, o3


@njit(cache=True, nogil=True)
def query_lod(lane0, step, st, ws_, hs_, levels, codes, params, out):
    """textureQueryLod: (F, 2) = (level accessed relative to base, lambda' relative to base),
    the quads of lane lane0 of ``step`` (``lane_span``)."""
    F = st.shape[0]
    base, q = levels[0], levels[1]
    wb, hb = ws_[base], hs_[base]
    g0, g1 = lane_span(lane0, step, (F + 3) // 4)
    for g in range(g0, g1):
        f0 = 4 * g
        lam_b = 0.0
        if f0 + 3 < F:
            lam_b, n, ms, mt = footprint_lod(
                st[f0 + 1, 0] - st[f0, 0], st[f0 + 1, 1] - st[f0, 1],
                st[f0 + 2, 0] - st[f0, 0], st[f0 + 2, 1] - st[f0, 1], wb, hb,
                params[3] if codes[0] >= 2 else 1.0)
        lam_prime = lam_b + params[0]
        lam = _final_lod(lam_b, 0.0, params)
        mip = codes[0] >> 1
        if mip == 0 or lam <= 0.0:
            x = 0.0
        elif mip == 1:
            x = 0.0 if lam <= 0.5 else float(min(math.ceil(lam + 0.5) - 1, q - base))
        else:
            x = min(lam, float(q - base))
        for f in range(f0, min(f0 + 4, F)):
            out[f, 0] = x
            out[f, 1] = lam_prime


@njit(cache=True, nogil=True)
def texel_fetch(lane0, step, data, off, w, h, ij, out):
    """texelFetch: texel (i, j) of one level, no filtering or wrapping; outside: zeros. The
    fragments of lane lane0 of ``step`` (``lane_span``)."""
    f0, f1 = lane_span(lane0, step, ij.shape[0])
    for f in range(f0, f1):
        i, j = ij[f, 0], ij[f, 1]
        if 0 <= i < w and 0 <= j < h:
            k = off + j * w + i
            for c in range(4):
                out[f, c] = data[k, c]
        else:
            for c in range(4):
                out[f, c] = 0.0


@njit(cache=True)
def _ewa_level(data, off, w, h, ws, wt, border, s, t, ds0, dt0, ds1, dt1, weight, out):
    """Add weight x the EWA average of one level over the ellipse spanned by the two axes.

    Heckbert's elliptical weighted average, as pbrt's MIPMap::EWA: the ellipse
    A u^2 + B u v + C v^2 < 1 in texel space (axes grown by one texel so it never falls
    between texels), Gaussian weights exp(-2 r^2) - exp(-2).
    """
    u = s * w - 0.5
    v = t * h - 0.5
    a0, b0, a1, b1 = ds0 * w, dt0 * h, ds1 * w, dt1 * h
    A = b0 * b0 + b1 * b1 + 1.0
    B = -2.0 * (a0 * b0 + a1 * b1)
    C = a0 * a0 + a1 * a1 + 1.0
    inv_f = 1.0 / (A * C - B * B * 0.25)
    A *= inv_f
    B *= inv_f
    C *= inv_f
    # Bounding box of the ellipse.
    det = -B * B + 4.0 * A * C
    inv_det = 1.0 / det
    us = math.sqrt(det * C)
    vs = math.sqrt(A * det)
    i0 = np.int64(math.ceil(u - 2.0 * inv_det * us))
    i1 = np.int64(math.floor(u + 2.0 * inv_det * us))
    j0 = np.int64(math.ceil(v - 2.0 * inv_det * vs))
    j1 = np.int64(math.floor(v + 2.0 * inv_det * vs))
    acc = np.zeros(4)
    total = 0.0
    floor_w = math.exp(-2.0)
    for j in range(j0, j1 + 1):
        dv = j - v
        jj = wrap(j, h, wt)
        for i in range(i0, i1 + 1):
            du = i - u
            r2 = A * du * du + B * du * dv + C * dv * dv
            if r2 < 1.0:
                g = math.exp(-2.0 * r2) - floor_w
                ii = wrap(i, w, ws)
                if ii < 0 or jj < 0:
                    for c in range(4):
                        acc[c] += g * border[c]
                else:
                    k = off + jj * w + ii
                    for c in range(4):
                        acc[c] += g * data[k, c]
                total += g
    if total > 0.0:
        for c in range(4):
            out[c] += weight * acc[c] / total
    else:
        sample_level(data, off, w, h, s, t, True, ws, wt, border, weight, out)


@njit(cache=True, nogil=True)
def sample_ewa(lane0, step, data, offs, ws_, hs_, levels, codes, border, st, max_ecc, out):
    """EWA filtering of every fragment (st in 2x2 quads; one footprint per quad), the blocks of
    quads of lanes lane0, lane0 + step, ... of LANES (call it from ``step`` threads).

    The footprint's axes are the quad's derivatives; the minor axis is lengthened so the
    ellipse is at most ``max_ecc`` times longer than wide (pbrt's eccentricity clamp); the level
    is lambda = log2(minor axis in base-level texels), blended linearly between two levels.
    """
    nq = (st.shape[0] + 3) // 4
    nblk = (nq + BLOCK - 1) // BLOCK
    acc = np.zeros(4)
    for lane in range(lane0, LANES, step):
        for blk in range(lane, nblk, LANES):
            for g in range(blk * BLOCK, min(nq, (blk + 1) * BLOCK)):
                _ewa_quad(g, data, offs, ws_, hs_, levels, codes, border, st, max_ecc, acc, out)


@njit(cache=True)
def _ewa_quad(g, data, offs, ws_, hs_, levels, codes, border, st, max_ecc, acc, out):
    F = st.shape[0]
    base, q = levels[0], levels[1]
    wb, hb = ws_[base], hs_[base]
    ws, wt = codes[2], codes[3]
    f0 = 4 * g
    if f0 + 3 < F:
        ds0, dt0 = st[f0 + 1, 0] - st[f0, 0], st[f0 + 1, 1] - st[f0, 1]
        ds1, dt1 = st[f0 + 2, 0] - st[f0, 0], st[f0 + 2, 1] - st[f0, 1]
    else:
        ds0, dt0, ds1, dt1 = 0.0, 0.0, 0.0, 0.0
    # Order the axes: (ds0, dt0) major; measured in base-level texels.
    l0 = math.sqrt((ds0 * wb) ** 2 + (dt0 * hb) ** 2)
    l1 = math.sqrt((ds1 * wb) ** 2 + (dt1 * hb) ** 2)
    if l1 > l0:
        ds0, dt0, ds1, dt1, l0, l1 = ds1, dt1, ds0, dt0, l1, l0
    # Clamp the eccentricity by lengthening the minor axis.
    if l1 * max_ecc < l0:
        if l1 > 0.0:
            k = l0 / (l1 * max_ecc)
            ds1 *= k
            dt1 *= k
        else:
            # A degenerate footprint: take a minor axis perpendicular to the major one.
            ds1, dt1 = -dt0 * hb / wb / max_ecc, ds0 * wb / hb / max_ecc
        l1 = l0 / max_ecc
    lam = math.log2(l1) if l1 > 0.0 else 0.0
    if not math.isfinite(lam):
        lam = 0.0
    lam = min(max(lam, 0.0), float(q - base))
    d1 = base + np.int64(math.floor(lam))
    frac = lam - math.floor(lam)
    d2 = min(d1 + 1, q)
    for f in range(f0, min(f0 + 4, F)):
        s, t = st[f, 0], st[f, 1]
        if not (math.isfinite(s) and math.isfinite(t)):
            for c in range(4):
                out[f, c] = 0.0
            continue
        s, t = _finite_coord(s), _finite_coord(t)
        acc[:] = 0.0
        _ewa_level(data, offs[d1], ws_[d1], hs_[d1], ws, wt, border, s, t, ds0, dt0, ds1,
                   dt1, 1.0 - frac, acc)
        if frac > 0.0:
            _ewa_level(data, offs[d2], ws_[d2], hs_[d2], ws, wt, border, s, t, ds0, dt0,
                       ds1, dt1, frac, acc)
        for c in range(4):
            out[f, c] = acc[c]


@njit(cache=True, nogil=True)
def footprint_stats(lane0, step, st, wb, hb, out):
    """Per quad: (lambda_base isotropic, rho_max / rho_min) for the debug views; the quads of
    lane lane0 of ``step`` (``lane_span``)."""
    F = st.shape[0]
    g0, g1 = lane_span(lane0, step, (F + 3) // 4)
    for g in range(g0, g1):
        f0 = 4 * g
        lam, ratio = 0.0, 1.0
        if f0 + 3 < F:
            dsdx, dtdx = st[f0 + 1, 0] - st[f0, 0], st[f0 + 1, 1] - st[f0, 1]
            dsdy, dtdy = st[f0 + 2, 0] - st[f0, 0], st[f0 + 2, 1] - st[f0, 1]
            rx = math.sqrt((dsdx * wb) ** 2 + (dtdx * hb) ** 2)
            ry = math.sqrt((dsdy * wb) ** 2 + (dtdy * hb) ** 2)
            rmax, rmin = max(rx, ry), min(rx, ry)
            lam = math.log2(rmax) if rmax > 0 else -math.inf
            ratio = rmax / rmin if rmin > 0 else math.inf
        for f in range(f0, min(f0 + 4, F)):
            out[f, 0] = lam
            out[f, 1] = ratio
