"""Compiled fragment stage of the built-in programs, fused with interpolation and writes.

For an opaque draw, after visibility is resolved, one pass over the visibility buffer does
what the NumPy path does in several: form each 2x2 quad (as :func:`raster.visible_quads`),
interpolate its varyings (as :func:`interp.interpolate_quads`), sample the base colour
(as :func:`sampling.sample_2d`, the quad's level of detail from its lower-left pixel), light
it (:func:`lighting.light_batch`) and write the covered pixels (as :func:`ops.write_visible`).
Every step calls the same functions or repeats the same float32 and float64 expressions as
the NumPy path, so the two give the same bits; a test checks it.

Work goes row of 2x2 blocks by row: the covered fragments of a row are gathered into
structure-of-arrays buffers, then textured (:func:`sampling.sample_quads_packed`) and lit
stage by stage over the whole row, so the square roots, logarithms and divisions of many
fragments overlap instead of waiting on each other. A quad's four pixels are interpolated
together, as the lanes of vector operations (:mod:`parvo._kernels.simd`); a run of whole
blocks of one triangle along a row (inside a surface, most of them), as the pixels of one
vector loop, with the triangle's values loaded once.
"""

import numpy as np

from . import claim, njit
from .lighting import gooch_batch, light_batch, normalize_in_place, toon_batch
from .ops import _clamp01, fill_row, unorm8_row
from .raster import TILE, block_ids, quad_mask
from .sampling import filters_in_lanes, sample_quads_packed, sample_quads_packed_in_lanes
from .simd import (pack_pixels, pixel_weights, quad_smooth, quad_smooth_packed,
                   quad_smooth_pairs, quad_weights, store_rgba)

# Bands of BAND rows of 2x2 blocks are dealt to LANES lanes in turn, so every thread gets
# work from the whole height of the image (the costly rows are rarely spread evenly), while a
# lane works down neighbouring rows, whose texels are still in the cache.
LANES = 64
BAND = 8
# Runs of at least this many whole blocks of one triangle along a row are interpolated
# together (_gather_run); fewer, as quads one by one, which is faster for them.
RUN_MIN = 4
_ONE = np.float32(1.0)
# What the fragment stage computes (the built-in fragment shaders it stands for).
PHONG = 0  # phong_fragment: lighting from the interpolated position and normal
GOURAUD = 1  # gouraud_fragment: interpolated (or flat) light from the vertex processor
UNLIT = 2  # unlit_fragment: base colour plus emission
TOON = 3  # toon_fragment: banded diffuse light, hard-edged highlight
GOOCH = 4  # gooch_fragment: warm-to-cool tone from the key light, and its highlight
FACETED = 5  # faceted_fragment: lighting with the normal dFdx(p) x dFdy(p)
# The lighting kernel of each program: 0 light_batch, 1 toon_batch, 2 gooch_batch, 3 none.
_KERNEL = {PHONG: 0, FACETED: 0, TOON: 1, GOOCH: 2, GOURAUD: 3, UNLIT: 3}


def kernel_tag(program):
    """``program``'s lighting kernel as a type, for :func:`shade_visible`: a tuple of that
    many zeros. The stage is then compiled once per kernel, with that kernel alone (a branch
    on the program number would compile all of them into every stage)."""
    return (0,) * _KERNEL[program]


def sampler_tag(sampler):
    """Which texture filters :func:`shade_visible` is compiled with, as a type: (0,) for the
    vector-lane filters alone, when every sample of ``sampler`` takes them
    (:func:`sampling.filters_in_lanes`) or there is no texture (None); () for all of them.
    Like a shader variant for the sampler's state: less code to compile for the usual
    texture. (A draw with no texture may take either: ``shading.compiled`` picks the one
    already compiled for a textured draw.)"""
    return (0,) if sampler is None or filters_in_lanes(sampler) else ()


@njit(cache=True, nogil=True, error_model="numpy", _nrt=False)
def shade_visible(lane0, step, program, kernel, sampler, vis, first, start, ntx, IW, vid, prov,
                  bary, front, var, cols, flat, textured, tdata, toffs, tws, ths, tlevels,
                  tcodes, tparams, tborder, base_color, specular, emission, ambient, kind,
                  position, to_light, spot_direction, lcolor, attenuation, cos_cutoff, exponent,
                  shininess, phong_model, local_viewer, two_sided, bands, threshold, gooch,
                  color, cmask, clear, counts, claims, out8, scratch):
    """Shade every visible pixel of ``vis`` (H, W) into ``color`` as the built-in fragment
    shader ``program`` (PHONG, GOURAUD, UNLIT, TOON with its ``bands`` and float32 specular
    ``threshold``, GOOCH with ``gooch`` (4,) float32 = blue, yellow, alpha, beta, or FACETED)
    would; ``kernel`` is :func:`kernel_tag` of the program, ``sampler`` :func:`sampler_tag` of
    its texture. ``start``, ``ntx``: the draw's tile bins (``TriangleSetup.start``, tiles
    across); tiles that no triangle touches are skipped. The draw's triangle t is ``first`` + t
    in ``vis``; other values there are other draws' pixels (or -1, none) and are left alone.

    ``cols`` (7,) column starts in ``var``: eye_position, eye_normal, uv, diffuse_light,
    specular_light, back_diffuse_light, back_specular_light (those the program does not read
    are ignored); ``flat``: the light varyings are flat (the provoking vertex ``prov[t]``).
    The base colour is the texture ``tdata...`` when ``textured``, else ``base_color`` (4,);
    ``specular``, ``emission`` (3,) constants; ``shininess`` (1,). ``clear`` (4,) float32,
    unless empty, is written to every pixel of a row just before its fragments are (a clear
    not yet written; every channel of ``cmask`` must be on). ``counts`` (LANES, 2) gets the
    quads and fragments shaded. ``out8`` (H, W, 4) uint8, unless it has no rows, gets the
    8-bit image of the whole colour buffer (:func:`ops.to_unorm8`), each row of pixels right
    after the draw's fragments in it are written, while it is in the cache: for the last
    draw before the colours are read.

    Its threads share the LANES lanes, each taking the next lane (:func:`claim` on
    ``claims``, (1,) int64 zero) until none is left: call it from ``step`` threads with
    lane0 = 0 .. step - 1 (it releases the GIL) to use them all. A Python thread pool rather
    than a parallel loop, whose body Numba compiles very slowly.

    ``scratch``: :func:`stage_scratch` (step, W), the threads' working arrays. The
    stage allocates nothing, so it is compiled without reference counting: its calls for
    each row, with their many arrays, then count no references to each (atomic operations
    on counts the threads share).
    """
    # This thread's part of each array (see stage_scratch).
    one, row = lane0 * SMALL_APART, lane0 * ROW_APART
    cool, warm, ids, st = scratch[0][one], scratch[1][one], scratch[2][one], scratch[3][one]
    pw, Q, use, acc = scratch[4][one], scratch[5][one], scratch[6][one], scratch[7][one]
    P, Nn, B, SG = scratch[8][row], scratch[9][row], scratch[10][row], scratch[11][row]
    XY, D, S, T = scratch[12][row], scratch[13][row], scratch[14][row], scratch[15][row]
    W, UV, QB, QA = scratch[16][row], scratch[17][row], scratch[18][row], scratch[19][row]
    LOD, RW = scratch[20][row], scratch[21][row]
    cool[0], cool[1], cool[2] = 0.0, 0.0, gooch[0]
    warm[0], warm[1], warm[2] = gooch[1], gooch[1], 0.0
    nby = (vis.shape[0] + 1) // 2
    while True:
        lane = claim(claims)
        if lane >= LANES:
            break
        nq = 0
        nf = 0
        # Bands lane, lane + LANES, ... of BAND rows of 2x2 blocks.
        for band in range(lane, (nby + BAND - 1) // BAND, LANES):
            for by in range(band * BAND, min(nby, (band + 1) * BAND)):
                if len(clear):
                    _clear_row(by, clear, color)
                q, count = _gather_row(program, sampler, by, vis, first, start, ntx, IW, vid,
                                       prov, bary, front, var, cols, flat, textured, tdata,
                                       toffs, tws, ths, tlevels, tcodes, tparams, tborder,
                                       base_color, two_sided, ids, st, pw, Q, use, acc, P,
                                       Nn, B, SG, XY, D, S, UV, QB, QA, LOD, RW)
                nq += q
                nf += count
                _finish_row(program, kernel, count, P, Nn, B, SG, XY, D, S, T, W, ambient, kind,
                            position, to_light, spot_direction, lcolor, attenuation, cos_cutoff,
                            exponent, shininess, phong_model, local_viewer, bands, threshold,
                            cool, warm, gooch, specular, emission, color, cmask)
                if out8.shape[0]:
                    for y in range(2 * by, min(2 * by + 2, color.shape[0])):
                        unorm8_row(color, y, out8)
        counts[lane, 0] = nq
        counts[lane, 1] = nf


# In stage_scratch's arrays, thread lane0's part is at lane0 x SMALL_APART (the small
# ones: at least 256 bytes apart) or lane0 x ROW_APART (a row's, one part between two
# threads'): no two threads write one cache line.
SMALL_APART = 64
ROW_APART = 2


def stage_scratch(step, width):
    """The working arrays of :func:`shade_visible`'s ``step`` threads for an image ``width``
    pixels wide: a tuple, each with a leading axis of the threads' parts (thread lane0's at
    lane0 SMALL_APART in the eight small ones, lane0 ROW_APART in the others).

    cool, warm (3,) float32: gooch_fragment's tones; ids, st, pw, Q, use, acc: a quad's; P,
    Nn, B, SG, XY, D, S, T, W: a row's fragments and their lighting's scratch (a row of
    blocks holds at most 2 width covered fragments, and a quad's stores of one value to all
    four lanes may reach 3 past them); UV, QB, QA, LOD: the row's textured quads, sampled
    together once it is gathered (coordinates, coverage, first column in B, footprints); RW:
    the weights of a run of whole blocks (:func:`_gather_run`)."""
    cap = 2 * width + 8
    f32, i64 = np.float32, np.int64
    small = (((3,), f32), ((3,), f32), ((4,), i64), ((4, 2), float), ((3, 4), float),
             ((3, 4), f32), ((4,), np.bool_), ((4, 4), float))
    rows = (((3, cap), f32), ((3, cap), f32), ((4, cap), f32), ((cap,), f32), ((2, cap), i64),
            ((3, cap), f32), ((3, cap), f32), ((10, cap), f32), ((2, cap), float),
            ((cap, 4, 2), f32), ((cap,), i64), ((cap,), i64), ((4, cap), float),
            ((3, cap), float))
    return (tuple(np.empty((SMALL_APART * step,) + shape, dtype) for shape, dtype in small)
            + tuple(np.empty((ROW_APART * step,) + shape, dtype) for shape, dtype in rows))


@njit(cache=True, _nrt=False)
def _clear_row(by, clear, color):
    """The clear colour at every pixel of row ``by`` of 2x2 blocks, just before the row's
    fragments are written over it (while its pixels are in the cache)."""
    for y in range(2 * by, min(2 * by + 2, color.shape[0])):
        fill_row(color, y, clear)


@njit(cache=True, error_model="numpy", _nrt=False)
def _finish_row(program, kernel, count, P, Nn, B, SG, XY, D, S, T, W, ambient, kind, position,
                to_light, spot_direction, lcolor, attenuation, cos_cutoff, exponent, shininess,
                phong_model, local_viewer, bands, threshold, cool, warm, gooch, specular,
                emission, color, cmask):
    """The fragments 0 .. count - 1 gathered from a row: light them and write their pixels
    (T, W: the lighting's scratch; nothing allocated, so no reference counting)."""
    lit = program == PHONG or program == TOON or program == GOOCH or program == FACETED
    if lit:
        # The facing normal, normalized and flipped for back faces...
        normalize_in_place(count, Nn)
        for i in range(count):
            Nn[0, i] = SG[i] * Nn[0, i]
            Nn[1, i] = SG[i] * Nn[1, i]
            Nn[2, i] = SG[i] * Nn[2, i]
    # ... then lighting(), toon_fragment's bands and highlight or gooch_fragment's tones: the
    # kernel kernel_tag names. The tag's length is a constant of the compiled stage, so the
    # compiler keeps that branch alone (GOURAUD and UNLIT take none: their light is given).
    if len(kernel) == 0:
        light_batch(count, P, Nn, ambient, kind, position, to_light, spot_direction, lcolor,
                    attenuation, cos_cutoff, exponent, shininess, phong_model, local_viewer, D,
                    S, T, W)
    elif len(kernel) == 1:
        toon_batch(count, P, Nn, ambient, kind, position, to_light, spot_direction, lcolor,
                   attenuation, cos_cutoff, exponent, shininess, phong_model, local_viewer,
                   bands, threshold, D, S, T, W)
    elif len(kernel) == 2:
        gooch_batch(count, P, Nn, B, kind, position, to_light, spot_direction, lcolor,
                    attenuation, cos_cutoff, exponent, shininess, phong_model, local_viewer,
                    cool, warm, gooch[2], gooch[3], specular, D, S, T, W)
    # emission + base * diffuse + specular * specular light (unlit: base + emission),
    # alpha from the base, clamped: into D and B[3], vector loops (one per program: a branch
    # inside keeps the compiler from vectorizing) ...
    for c in range(3):
        e, k = emission[c], specular[c]
        if program == UNLIT:
            for i in range(count):
                D[c, i] = _clamp01(B[c, i] + e)
        elif program == GOOCH:
            for i in range(count):
                D[c, i] = _clamp01((e + D[c, i]) + S[c, i])
        else:
            for i in range(count):
                D[c, i] = _clamp01((e + B[c, i] * D[c, i]) + k * S[c, i])
    for i in range(count):
        B[3, i] = _clamp01(B[3, i])
    # ... then to the pixels.
    if cmask[0] and cmask[1] and cmask[2] and cmask[3]:
        for i in range(count):
            store_rgba(color, XY[1, i], XY[0, i], D[0, i], D[1, i], D[2, i], B[3, i])
    else:
        for i in range(count):
            x, y = XY[0, i], XY[1, i]
            for c in range(3):
                if cmask[c]:
                    color[y, x, c] = D[c, i]
            if cmask[3]:
                color[y, x, 3] = B[3, i]


@njit(cache=True, error_model="numpy", _nrt=False)
def _gather_row(program, sampler, by, vis, first, start, ntx, IW, vid, prov, bary, front, var,
                cols, flat, textured, tdata, toffs, tws, ths, tlevels, tcodes, tparams, tborder,
                base_color, two_sided, ids, st, pw, Q, use, acc, P, Nn, B, SG, XY, D, S, UV, QB,
                QA, LOD, RW):
    """Quads of one row of 2x2 blocks: interpolate and sample each covered fragment into the
    buffers (B base colour, XY pixel; PHONG: P position, Nn normal, SG normal sign; GOURAUD:
    D, S the light of the fragment's side). Textured quads are listed in UV, QB, QA and
    sampled after the row's last quad. RW (3, cap) float64: scratch for the weights of a
    run of whole blocks (:func:`_gather_run`).

    Returns (quads, fragments).
    """
    H, W = vis.shape
    nbx = (W + 1) // 2
    ntri = IW.shape[0]
    cp, cn, cu = cols[0], cols[1], cols[2]
    base, q = tlevels[0], tlevels[1]
    faceted = program == FACETED
    # (int64, not the literal 0: called with a literal, _gather_run would be compiled for it
    # too.)
    nq = 0
    count = np.int64(0)
    nb = np.int64(0)
    qy = 2 * by
    row = qy // TILE * ntx
    # Whole blocks of one triangle side by side (a run) are gathered together, by
    # _gather_run, for the programs that interpolate a position and a normal.
    runs = program == PHONG or program == TOON or program == GOOCH
    run_t, run_x, run_n = np.int64(-1), np.int64(0), np.int64(0)
    for tx in range(ntx):
        if start[row + tx] == start[row + tx + 1]:
            continue  # a tile no triangle of the draw touches: vis is -1 throughout
        bx, bx_end = tx * (TILE // 2), min(nbx, (tx + 1) * (TILE // 2))
        while bx < bx_end:
            qx = 2 * bx
            bx += 1
            block_ids(vis, qx, qy, ids)
            for k in range(4):
                # The draw's own triangles; other draws' pixels as none.
                t = ids[k] - first
                ids[k] = t if 0 <= t < ntri else -1
            # One triangle over the whole block (the usual case inside a surface), or none.
            whole = ids[0] == ids[1] and ids[0] == ids[2] and ids[0] == ids[3]
            if whole and ids[0] < 0:
                continue
            # A block that does not extend the run before it ends the run, which is gathered.
            extends = run_n > 0 and whole and ids[0] == run_t and qx == run_x + 2 * run_n
            if run_n > 0 and not extends:
                nb, count = _gather_run(run_t, run_x, qy, run_n, nb, count, IW, vid, bary,
                                        front, var, cp, cn, cu, textured, base_color, two_sided,
                                        P, Nn, B, SG, XY, UV, QB, QA, RW)
                nq += run_n
                run_n = 0
            if runs and whole:
                # The blocks after it in the tile that the triangle covers whole join it
                # without the steps above; a run shorter than RUN_MIN blocks (of a small
                # triangle) is gathered block by block instead, below.
                more = _whole_until(vis, qy, bx, bx_end, ids[0] + first) - bx
                if extends or more + 1 >= RUN_MIN:
                    if not extends:
                        run_t, run_x = ids[0], qx
                    run_n += 1 + more
                    bx += more
                    continue
            for k in range(1 if whole else 4):
                bits = 15 if whole else quad_mask(ids, k)
                if bits == 0:
                    continue
                t = ids[k]
                nq += 1
                v0, v1, v2, vp = vid[t, 0], vid[t, 1], vid[t, 2], prov[t]
                # Perspective-correct weights at the quad's four pixels (interpolate_quads'
                # arithmetic, the four pixels as vector lanes).
                quad_weights(bary[t, 0], bary[t, 1], bary[t, 2], bary[t, 3], bary[t, 4],
                             bary[t, 5], IW[t, 0], IW[t, 1], IW[t, 2], qx, qy, pw)
                if textured:
                    # The texture coordinates of all four pixels (for the footprint), sampled
                    # with the row's other textured quads.
                    quad_smooth_pairs(pw, var[v0, cu], var[v1, cu], var[v2, cu],
                                      var[v0, cu + 1], var[v1, cu + 1], var[v2, cu + 1], UV, nb)
                    QB[nb], QA[nb] = bits, count
                    nb += 1
                # The covered fragments' varyings, packed into the row's buffers in pixel
                # order (faceted: the position of all four, for the derivatives).
                n = (bits & 1) + (bits >> 1 & 1) + (bits >> 2 & 1) + (bits >> 3)
                if faceted:
                    for c in range(3):
                        quad_smooth(pw, var[v0, cp + c], var[v1, cp + c], var[v2, cp + c], Q,
                                    c)
                elif program == PHONG or program == TOON or program == GOOCH:
                    for c in range(3):
                        quad_smooth_packed(pw, var[v0, cp + c], var[v1, cp + c],
                                           var[v2, cp + c], P, c, count, bits)
                        quad_smooth_packed(pw, var[v0, cn + c], var[v1, cn + c],
                                           var[v2, cn + c], Nn, c, count, bits)
                elif program == GOURAUD:
                    # The light of the quad's side (np.where(front_facing, front light, back
                    # light)): diffuse into D, specular into S.
                    cd, cs = (cols[3], cols[4]) if front[t] else (cols[5], cols[6])
                    for c in range(3):
                        if flat:
                            d, sp = var[vp, cd + c], var[vp, cs + c]
                            for j in range(4):
                                D[c, count + j], S[c, count + j] = d, sp
                        else:
                            quad_smooth_packed(pw, var[v0, cd + c], var[v1, cd + c],
                                               var[v2, cd + c], D, c, count, bits)
                            quad_smooth_packed(pw, var[v0, cs + c], var[v1, cs + c],
                                               var[v2, cs + c], S, c, count, bits)
                if not textured:
                    for c in range(4):
                        for j in range(4):
                            B[c, count + j] = base_color[c]
                if faceted:
                    # One-sided: back faces keep their outward normal (faceted_fragment).
                    sign = -_ONE if (not two_sided and not front[t]) else _ONE
                else:
                    sign = -_ONE if (two_sided and not front[t]) else _ONE
                for j in range(4):
                    SG[count + j] = sign
                pack_pixels(qx, qy, bits, XY, count)
                if faceted:
                    j = count
                    for m in range(4):
                        if not bits >> m & 1:
                            continue
                        # n = dFdx(p) x dFdy(p) (fine), as np.cross computes it.
                        r0, r1 = (0, 1) if m < 2 else (2, 3)
                        c0, c1 = (0, 2) if (m & 1) == 0 else (1, 3)
                        ax, ay, az = (Q[0, r1] - Q[0, r0], Q[1, r1] - Q[1, r0],
                                      Q[2, r1] - Q[2, r0])
                        bx_, by_, bz = (Q[0, c1] - Q[0, c0], Q[1, c1] - Q[1, c0],
                                        Q[2, c1] - Q[2, c0])
                        for c in range(3):
                            P[c, j] = Q[c, m]
                        Nn[0, j] = ay * bz - az * by_
                        Nn[1, j] = az * bx_ - ax * bz
                        Nn[2, j] = ax * by_ - ay * bx_
                        j += 1
                count += n
    if run_n > 0:
        nb, count = _gather_run(run_t, run_x, qy, run_n, nb, count, IW, vid, bary, front, var,
                                cp, cn, cu, textured, base_color, two_sided, P, Nn, B, SG, XY,
                                UV, QB, QA, RW)
        nq += run_n
    # The row's textured quads: by the vector-lane filters alone where sampler_tag says
    # they take every sample (the tag's length, a constant, keeps one branch).
    # (nb as int64: typed while it still looks like the literal 0, the call would compile
    # the filter for that too.)
    nt = np.int64(nb)
    if len(sampler) == 1:
        if nt:
            sample_quads_packed_in_lanes(tdata, toffs, tws, ths, base, q, tcodes, tparams,
                                         tborder, nt, UV, QB, QA, LOD, B)
    elif nt:
        sample_quads_packed(tdata, toffs, tws, ths, base, q, tcodes, tparams, tborder, nt, UV,
                            QB, QA, LOD, st, use, acc, B)
    return nq, count


@njit(cache=True, inline="always")
def _whole_until(vis, qy, bx, bx_end, raw):
    """The first block b >= bx of row qy of 2x2 blocks, up to bx_end, that is not wholly
    inside the buffer and shown as ``raw`` in all four of its pixels of vis."""
    H, W = vis.shape
    if qy + 1 >= H:
        return bx
    end = min(bx_end, W // 2)
    r0, r1 = vis[qy], vis[qy + 1]
    b = bx
    while b < end:
        x = np.uint64(2 * b)
        if r0[x] != raw or r0[x + 1] != raw or r1[x] != raw or r1[x + 1] != raw:
            break
        b += 1
    return b


@njit(cache=True, error_model="numpy", _nrt=False)
def _gather_run(t, qx0, qy, n, nb, count, IW, vid, bary, front, var, cp, cn, cu, textured,
                base_color, two_sided, P, Nn, B, SG, XY, UV, QB, QA, W):
    """_gather_row for n whole blocks of triangle t side by side, the first at (qx0, qy), of
    a program that interpolates a position and a normal (PHONG, TOON, GOOCH): the same
    weights and varyings (quad_weights' and quad_smooth's arithmetic), pixel by pixel in one
    loop over the run's 4 n pixels, with the triangle's values loaded once. Returns (nb,
    count) after the run's quads and fragments; W (3, >= 4 n) float64 scratch."""
    b0, b1, b2, b3, b4, b5 = bary[t, 0], bary[t, 1], bary[t, 2], bary[t, 3], bary[t, 4], \
        bary[t, 5]
    iw0, iw1, iw2 = IW[t, 0], IW[t, 1], IW[t, 2]
    v0, v1, v2 = vid[t, 0], vid[t, 1], vid[t, 2]
    sign = -_ONE if (two_sided and not front[t]) else _ONE
    F = 4 * n
    for i in range(F):
        # Pixel m = i & 3 of block i >> 2: (qx + (m & 1), qy + (m >> 1)).
        W[0, i], W[1, i], W[2, i] = pixel_weights(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2,
                                                  qx0 + 2 * (i >> 2) + (i & 1),
                                                  qy + (i >> 1 & 1))
    # (Into slices of the buffers: indices that start at 0 let the compiler store to
    # consecutive places, where at + i, which could wrap around, would make it scatter.)
    for c in range(3):
        _smooth_run(W, F, var[v0, cp + c], var[v1, cp + c], var[v2, cp + c],
                    P[c, count:count + F])
        _smooth_run(W, F, var[v0, cn + c], var[v1, cn + c], var[v2, cn + c],
                    Nn[c, count:count + F])
    sg, xs, ys = SG[count:count + F], XY[0, count:count + F], XY[1, count:count + F]
    for i in range(F):
        sg[i] = sign
        xs[i] = qx0 + 2 * (i >> 2) + (i & 1)
        ys[i] = qy + (i >> 1 & 1)
    if textured:
        # Each pixel's (s, t), interleaved: block j's pixels are UV[nb + j].
        st = UV.reshape(-1)[8 * nb:8 * nb + 2 * F]
        u0, u1, u2 = var[v0, cu], var[v1, cu], var[v2, cu]
        t0, t1, t2 = var[v0, cu + 1], var[v1, cu + 1], var[v2, cu + 1]
        w0, w1, w2 = W[0], W[1], W[2]
        for i in range(F):
            st[2 * i] = np.float32(w0[i] * u0 + w1[i] * u1 + w2[i] * u2)
            st[2 * i + 1] = np.float32(w0[i] * t0 + w1[i] * t1 + w2[i] * t2)
        qb, qa = QB[nb:nb + n], QA[nb:nb + n]
        for j in range(n):
            qb[j] = 15
            qa[j] = count + 4 * j
        nb += n
    else:
        for c in range(4):
            bc = B[c, count:count + F]
            for i in range(F):
                bc[i] = base_color[c]
    return nb, count + F


@njit(cache=True, error_model="numpy", _nrt=False, inline="always")
def _smooth_run(W, F, a0, a1, a2, out):
    """out[i] = float32(W[0, i] a0 + W[1, i] a1 + W[2, i] a2), i < F (quad_smooth's
    arithmetic)."""
    w0, w1, w2 = W[0], W[1], W[2]
    for i in range(F):
        out[i] = np.float32(w0[i] * a0 + w1[i] * a1 + w2[i] * a2)
