"""Vector operations the compiler does not form on its own.

Numba leaves LLVM's SLP vectorizer off (it has miscompiled code), so straight-line code over
the four channels of a texel, or over the four pixels of a quad, stays scalar. The operations
here are written as LLVM vector instructions instead: the same IEEE operations in the same
order, lane by lane, so the results are those of the scalar code bit for bit (a test checks
it). Each has a plain Python definition, which ``NUMBA_DISABLE_JIT=1`` runs.
"""

import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, overload

from . import njit

# --- Definitions -------------------------------------------------------------------------


def blend_texels(acc, m, data, k0, k1, k2, k3, w0, w1, w2, w3):
    """acc[m, c] = (((acc[m, c] + w0 data[k0, c]) + w1 data[k1, c]) + w2 data[k2, c])
    + w3 data[k3, c] for the four channels c: acc (n, 4) float64, data (total, 4) float32."""
    for c in range(4):
        o = acc[m, c]
        o = o + w0 * data[k0, c]
        o = o + w1 * data[k1, c]
        o = o + w2 * data[k2, c]
        acc[m, c] = o + w3 * data[k3, c]


def blend_texel(acc, m, data, k, w):
    """acc[m, c] = acc[m, c] + w data[k, c] for the four channels c (as blend_texels)."""
    for c in range(4):
        acc[m, c] = acc[m, c] + w * data[k, c]


def blend_quad_repeat(acc, data, off, w, h, weight, st, use):
    """acc[m] += ``weight`` x the LINEAR sample at st[m] (4, 2) of a level of w x h texels
    starting at row ``off`` of ``data``, for the fragments m of a quad with use[m], when w and
    h are powers of two and both axes repeat: the arithmetic of
    ``sampling.filter_level_quad``, with the four fragments as vector lanes up to the
    blends."""
    for m in range(4):
        if use[m]:
            cu = st[m, 0] * w - 0.5
            cv = st[m, 1] * h - 0.5
            fu, fv = np.floor(cu), np.floor(cv)
            a, b = cu - fu, cv - fv
            i0, j0 = int(fu) & (w - 1), int(fv) & (h - 1)
            i1, j1 = (i0 + 1) & (w - 1), (j0 + 1) & (h - 1)
            r0, r1 = off + j0 * w, off + j1 * w
            blend_texels(acc, m, data, r0 + i0, r0 + i1, r1 + i0, r1 + i1,
                         weight * (1 - a) * (1 - b), weight * a * (1 - b),
                         weight * (1 - a) * b, weight * a * b)


def blend_quad_repeat2(acc, data, off, w, h, weight, off2, w2, h2, weight2, st, use):
    """:func:`blend_quad_repeat` of one level, then of a second: the two levels of a
    *_MIPMAP_LINEAR sample in one pass."""
    blend_quad_repeat(acc, data, off, w, h, weight, st, use)
    blend_quad_repeat(acc, data, off2, w2, h2, weight2, st, use)


# Texture coordinates are clamped to this magnitude before floor(), so texel indices always
# fit in int64 (far beyond any texture size; repeat and mirror modes are unaffected at the
# float32 precision coordinates arrive with).
COORD_LIMIT = 2.0 ** 40


def _quad_start(uv, k, bits):
    """st (4, 2) float64 = uv[k] clamped to +-COORD_LIMIT, use[m] = bit m of bits set and both
    of fragment m's coordinates finite, acc (4, 4) zeros: a quad's sample before its filter."""
    st, use, acc = np.zeros((4, 2)), np.zeros(4, np.bool_), np.zeros((4, 4))
    for m in range(4):
        s, t = np.float64(uv[k, m, 0]), np.float64(uv[k, m, 1])
        use[m] = bits >> m & 1 == 1 and np.isfinite(s) and np.isfinite(t)
        if use[m]:
            st[m, 0] = min(max(s, -COORD_LIMIT), COORD_LIMIT)
            st[m, 1] = min(max(t, -COORD_LIMIT), COORD_LIMIT)
    return st, use, acc


def sample_pack_repeat(data, off, w, h, weight, uv, k, bits, out, at):
    """Quad k of a row sampled and packed in one pass: its fragments' coordinates uv[k]
    ((n, 4, 2) float32) clamped to +-COORD_LIMIT, :func:`blend_quad_repeat` of them (from
    zero; a fragment with a non-finite coordinate gets 0) and :func:`pack_channels` of the
    samples of the fragments with bit m of ``bits`` set into out[:, at:]."""
    st, use, acc = _quad_start(uv, k, bits)
    blend_quad_repeat(acc, data, off, w, h, weight, st, use)
    pack_channels(acc, bits, out, at)


def sample_pack_repeat2(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, bits, out, at):
    """:func:`sample_pack_repeat` with the two levels of :func:`blend_quad_repeat2`."""
    st, use, acc = _quad_start(uv, k, bits)
    blend_quad_repeat2(acc, data, off, w, h, weight, off2, w2, h2, weight2, st, use)
    pack_channels(acc, bits, out, at)


def _plane_quad(uvp, k):
    # Quad k's coordinates from planes uvp (2, F) as the (1, 4, 2) array _quad_start reads.
    q = np.empty((1, 4, 2), np.float32)
    for m in range(4):
        q[0, m, 0], q[0, m, 1] = uvp[0, 4 * k + m], uvp[1, 4 * k + m]
    return q


def sample_planes_repeat(data, off, w, h, weight, uvp, k, out, at):
    """:func:`sample_pack_repeat` of all four fragments of quad k, its coordinates read from
    planes: uvp (2, F) float32, s then t, fragment 4 k + m's at column 4 k + m."""
    sample_pack_repeat(data, off, w, h, weight, _plane_quad(uvp, k), 0, 15, out, at)


def sample_planes_repeat2(data, off, w, h, weight, off2, w2, h2, weight2, uvp, k, out, at):
    """:func:`sample_planes_repeat` with the two levels of :func:`blend_quad_repeat2`."""
    sample_pack_repeat2(data, off, w, h, weight, off2, w2, h2, weight2, _plane_quad(uvp, k), 0,
                        15, out, at)


def sample_rows_repeat(data, off, w, h, weight, uv, k, out, at):
    """:func:`sample_pack_repeat` of all four fragments of quad k, each fragment's sample a
    row: out[at + m] (``out`` (F, 4) float32) = fragment m's RGBA."""
    st, use, acc = _quad_start(uv, k, 15)
    blend_quad_repeat(acc, data, off, w, h, weight, st, use)
    for m in range(4):
        for c in range(4):
            out[at + m, c] = np.float32(acc[m, c])


def sample_rows_repeat2(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, out, at):
    """:func:`sample_rows_repeat` with the two levels of :func:`blend_quad_repeat2`."""
    st, use, acc = _quad_start(uv, k, 15)
    blend_quad_repeat2(acc, data, off, w, h, weight, off2, w2, h2, weight2, st, use)
    for m in range(4):
        for c in range(4):
            out[at + m, c] = np.float32(acc[m, c])


# A quad's four pixels are the lanes: pixel m is (qx + (m & 1), qy + (m >> 1)).

def quad_weights(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw):
    """pw[k, m] (3, 4) float64: the perspective-correct weight of vertex k at pixel m of the
    quad at (qx, qy), from the barycentric planes b0..b5 of ``raster.barycentrics`` and the
    vertices' 1 / w (the arithmetic of ``interp.interpolate_quads``)."""
    for m in range(4):
        pw[0, m], pw[1, m], pw[2, m] = pixel_weights(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2,
                                                     qx + (m & 1), qy + (m >> 1))


@njit(cache=True, inline="always")
def pixel_weights(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, x, y):
    """The perspective-correct weights of the three vertices at pixel (x, y), its centre
    (x + 1/2, y + 1/2): the arithmetic of :func:`quad_weights` at one pixel (for loops
    over many pixels that the compiler vectorizes)."""
    dx = x + 0.5 - b0
    dy = y + 0.5 - b1
    l1 = b2 * dx + b3 * dy
    l2 = b4 * dx + b5 * dy
    l0 = 1.0 - l1 - l2
    p0, p1, p2 = l0 * iw0, l1 * iw1, l2 * iw2
    s = p0 + p1 + p2
    return p0 / s, p1 / s, p2 / s


def quad_coords(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, z0, z1, z2, qx, qy, pw, coord, f0):
    """:func:`quad_weights`, and gl_FragCoord of the quad's pixels into rows f0 .. f0 + 3 of
    ``coord`` (n, 4) float32: (x + 1/2, y + 1/2, window depth, 1 / w) from the same
    barycentrics, with the arithmetic of ``raster.window_depth`` for the depth (z0..z2 the
    vertices' window depths) and (l0 iw0 + l1 iw1) + l2 iw2 for 1 / w."""
    quad_weights(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw)
    for m in range(4):
        x, y = (qx + (m & 1)) + 0.5, (qy + (m >> 1)) + 0.5
        dx, dy = x - b0, y - b1
        l1 = b2 * dx + b3 * dy
        l2 = b4 * dx + b5 * dy
        l0 = 1.0 - l1 - l2
        coord[f0 + m, 0], coord[f0 + m, 1] = x, y
        coord[f0 + m, 2] = np.float32(z0 + l1 * (z1 - z0) + l2 * (z2 - z0))
        coord[f0 + m, 3] = l0 * iw0 + l1 * iw1 + l2 * iw2


def quad_smooth(pw, a0, a1, a2, out, row):
    """out[row, m] = float32(pw[0, m] a0 + pw[1, m] a1 + pw[2, m] a2) for the four pixels: a
    varying with float32 values a0, a1, a2 at the vertices, interpolated with the weights of
    :func:`quad_weights`; out (n, 4) float32."""
    for m in range(4):
        out[row, m] = np.float32(pw[0, m] * a0 + pw[1, m] * a1 + pw[2, m] * a2)


def quad_smooth_pairs(pw, a0, a1, a2, b0, b1, b2, out, k):
    """out[k, m] = (:func:`quad_smooth` of a, of b) at the four pixels m: two varyings (a
    quad's texture coordinates) interleaved pixel by pixel into out (n, 4, 2) float32."""
    for m in range(4):
        out[k, m, 0] = np.float32(pw[0, m] * a0 + pw[1, m] * a1 + pw[2, m] * a2)
        out[k, m, 1] = np.float32(pw[0, m] * b0 + pw[1, m] * b1 + pw[2, m] * b2)


def quad_smooth_to(pw, a0, a1, a2, out, o, step):
    """out[o + m step] = float32(pw[0, m] a0 + pw[1, m] a1 + pw[2, m] a2) for the four pixels
    m: :func:`quad_smooth` into every step-th element of a 1D float32 ``out``."""
    for m in range(4):
        out[o + m * step] = np.float32(pw[0, m] * a0 + pw[1, m] * a1 + pw[2, m] * a2)


def quad_smooth_packed(pw, a0, a1, a2, out, row, at, bits):
    """:func:`quad_smooth` of the pixels m of the quad with bit m of ``bits`` set, packed in
    order into out[row, at:at + n] (n of them): the covered fragments of a quad appended to a
    structure-of-arrays buffer."""
    for m in range(4):
        if bits >> m & 1:
            out[row, at] = np.float32(pw[0, m] * a0 + pw[1, m] * a1 + pw[2, m] * a2)
            at += 1


def pack_channels(acc, bits, out, at):
    """out[c, at:at + n] = float32(acc[m, c]) for the four channels c and the pixels m with
    bit m of ``bits`` set, in order: acc (4, 4) float64 of a quad's samples, transposed into
    the channel rows of ``out`` (4, cap) float32."""
    for m in range(4):
        if bits >> m & 1:
            for c in range(4):
                out[c, at] = np.float32(acc[m, c])
            at += 1


def pack_pixels(qx, qy, bits, out, at):
    """out[0, at:at + n], out[1, at:at + n] = x, y of the pixels m of the quad at (qx, qy)
    with bit m of ``bits`` set, in order: out (2, cap) int64."""
    for m in range(4):
        if bits >> m & 1:
            out[0, at], out[1, at] = qx + (m & 1), qy + (m >> 1)
            at += 1


# --- LLVM ----------------------------------------------------------------------------------

_I64 = ir.IntType(64)
_D4 = ir.VectorType(ir.DoubleType(), 4)
_F4 = ir.VectorType(ir.FloatType(), 4)
_D8 = ir.VectorType(ir.DoubleType(), 8)
_SPLAT = ir.Constant(ir.VectorType(ir.IntType(32), 4), [0] * 4)


def _c2d(ary, dtype):
    """A C-contiguous 2D array of ``dtype`` (rows of four are then one vector each)."""
    return (isinstance(ary, types.Array) and ary.dtype == dtype and ary.ndim == 2
            and ary.layout == "C")


def _splat(builder, value, vector):
    v = builder.insert_element(ir.Constant(vector, ir.Undefined), value, ir.Constant(_I64, 0))
    return builder.shuffle_vector(v, ir.Constant(vector, ir.Undefined), _SPLAT)


def _f64(context, builder, value, ty):
    return _splat(builder, context.cast(builder, value, ty, types.float64), _D4)


def _at(context, builder, ary_t, ary, row, row_t, at, at_t):
    """Pointer to ary[row, at] of a C-contiguous 2D array."""
    a = context.make_array(ary_t)(context, builder, ary)
    idx = [context.cast(builder, row, row_t, types.int64),
           context.cast(builder, at, at_t, types.int64)]
    return cgutils.get_item_pointer(context, builder, ary_t, a, idx)


def _row(context, builder, ary_t, ary, i, i_t, vector):
    """Pointer to ary[i, 0:4] as one vector."""
    p = _at(context, builder, ary_t, ary, i, i_t, ir.Constant(_I64, 0), types.int64)
    return builder.bitcast(p, vector.as_pointer())


def _blend(context, builder, acc_t, acc, m, m_t, data_t, data, ks, ws):
    """acc[m, :] += w data[k, :] for the (k, w) of ks (int64) and ws (splat <4 x double>) in
    turn, as <4 x double>."""
    row = _row(context, builder, acc_t, acc, m, m_t, _D4)
    builder.store(_add_texels(context, builder, builder.load(row, align=8), data_t, data, ks,
                              ws), row, align=8)


def _add_texels(context, builder, o, data_t, data, ks, ws):
    """o + w data[k, :] for the (k, w) of ks and ws in turn (o, the ws: <4 x double>)."""
    for k, w in zip(ks, ws):
        texel = _row(context, builder, data_t, data, k, types.int64, _F4)
        o = builder.fadd(o, builder.fmul(w, builder.fpext(builder.load(texel, align=4), _D4)))
    return o


def _blend_codegen(n):
    """acc[m, :] += w_i data[k_i, :] for i = 0 .. n - 1 in turn, as <4 x double>."""

    def codegen(context, builder, sig, args):
        ks = [context.cast(builder, k, k_t, types.int64)
              for k, k_t in zip(args[3:3 + n], sig.args[3:3 + n])]
        ws = [_f64(context, builder, w, w_t)
              for w, w_t in zip(args[3 + n:3 + 2 * n], sig.args[3 + n:3 + 2 * n])]
        _blend(context, builder, sig.args[0], args[0], args[1], sig.args[1], sig.args[2],
               args[2], ks, ws)
        return context.get_dummy_value()

    return codegen


@intrinsic
def _blend_texels(typingctx, acc, m, data, k0, k1, k2, k3, w0, w1, w2, w3):
    if not (_c2d(acc, types.float64) and _c2d(data, types.float32)):
        return None
    return types.void(acc, m, data, k0, k1, k2, k3, w0, w1, w2, w3), _blend_codegen(4)


@intrinsic
def _blend_texel(typingctx, acc, m, data, k, w):
    if not (_c2d(acc, types.float64) and _c2d(data, types.float32)):
        return None
    return types.void(acc, m, data, k, w), _blend_codegen(1)


def _repeat_texels(context, builder, level_args, level_t, lanes):
    """The texels and weights of the LINEAR repeat filter of each level (off, w, h, weight)
    at the fragments' s and t (``lanes``, two <4 x double>): [<4 x i64>] (each texel's first
    element in ``data``, 4 x its row), [<4 x double>], four of each a level, in the order the
    blends add them. Two levels are computed together, as the 8 lanes of one vector (level
    l's in lanes 4 l .. 4 l + 3): the same operations lane by lane."""
    i32 = ir.IntType(32)
    n = 4 * len(level_args)
    d, q = ir.VectorType(ir.DoubleType(), n), ir.VectorType(_I64, n)
    floor = cgutils.get_or_insert_function(builder.module, ir.FunctionType(d, [d]),
                                           f"llvm.floor.v{n}f64")
    cttz = cgutils.get_or_insert_function(
        builder.module, ir.FunctionType(_I64, [_I64, ir.IntType(1)]), "llvm.cttz.i64")
    half, one = ir.Constant(d, [0.5] * n), ir.Constant(d, [1.0] * n)

    def per_level(values, vector):
        # Lanes 4 l .. 4 l + 3 = values[l].
        v = ir.Constant(vector, ir.Undefined)
        for lv, x in enumerate(values):
            v = builder.insert_element(v, x, ir.Constant(i32, 4 * lv))
        return builder.shuffle_vector(v, ir.Constant(vector, ir.Undefined), ir.Constant(
            ir.VectorType(i32, n), [4 * (i // 4) for i in range(n)]))

    def consts(x):
        return ir.Constant(q, [x] * n)

    levels = [[context.cast(builder, v, t, types.int64) for v, t in zip(args[:3], types_[:3])]
              for args, types_ in zip(level_args, level_t)]
    wv = per_level([context.cast(builder, args[3], types_[3], types.float64)
                    for args, types_ in zip(level_args, level_t)], d)
    # Each fragment's s and t in the lanes of every level.
    st = [builder.shuffle_vector(c, ir.Constant(_D4, ir.Undefined), ir.Constant(
        ir.VectorType(i32, n), [i % 4 for i in range(n)])) for c in lanes]

    def axis(c, size, scale):
        # _linear_axis(c * size, size, repeat) for powers of two: i0, i1 (times 4 where
        # ``scale``: the first elements of those texels of a row) and alpha.
        c = builder.fsub(builder.fmul(c, builder.sitofp(size, d)), half)
        f = builder.call(floor, [c])
        mask = builder.sub(size, consts(1))
        i0 = builder.fptosi(f, q)
        if scale:
            mask = builder.shl(mask, consts(2))
            i0 = builder.shl(i0, consts(2))
        i0 = builder.and_(i0, mask)
        i1 = builder.and_(builder.add(i0, consts(4 if scale else 1)), mask)
        return i0, i1, builder.fsub(c, f)

    w = per_level([lv[1] for lv in levels], q)
    i0, i1, fa = axis(st[0], w, True)
    j0, j1, fb = axis(st[1], per_level([lv[2] for lv in levels], q), False)
    wa0 = builder.fmul(wv, builder.fsub(one, fa))
    wa1 = builder.fmul(wv, fa)
    nb = builder.fsub(one, fb)
    weights = [builder.fmul(wa0, nb), builder.fmul(wa1, nb), builder.fmul(wa0, fb),
               builder.fmul(wa1, fb)]
    # Row j starts at element 4 (off + j w): shifts, w being a power of two.
    shift = per_level([builder.add(builder.call(cttz, [lv[1], ir.Constant(ir.IntType(1), 1)]),
                                   ir.Constant(_I64, 2)) for lv in levels], q)
    start = per_level([builder.shl(lv[0], ir.Constant(_I64, 2)) for lv in levels], q)
    r0 = builder.add(start, builder.shl(j0, shift))
    r1 = builder.add(start, builder.shl(j1, shift))
    texels = [builder.add(r0, i0), builder.add(r0, i1), builder.add(r1, i0),
              builder.add(r1, i1)]

    def level(v, lv):
        return builder.shuffle_vector(v, ir.Constant(v.type, ir.Undefined), ir.Constant(
            ir.VectorType(i32, 4), list(range(4 * lv, 4 * lv + 4))))

    return ([level(k, lv) for lv in range(len(levels)) for k in texels],
            [level(x, lv) for lv in range(len(levels)) for x in weights])


def _levels(args, arg_types):
    """Split the (off, w, h, weight) of each level out of a flat argument list."""
    return ([args[i:i + 4] for i in range(0, len(args), 4)],
            [arg_types[i:i + 4] for i in range(0, len(arg_types), 4)])


def _pair_lanes(builder, v, half):
    """Lanes 2 half and 2 half + 1 of a 4-lane vector, each repeated four times (8 lanes):
    a pair of fragments' values against their eight channels."""
    i32 = ir.IntType(32)
    picks = [2 * half] * 4 + [2 * half + 1] * 4
    return builder.shuffle_vector(v, ir.Constant(v.type, ir.Undefined),
                                  ir.Constant(ir.VectorType(i32, 8), picks))


def _add_texels_pairs(context, builder, sums, data_t, data, texels, weights):
    """sums[h] + w data[k, :] for the taps' (k, w) in turn, all four fragments of a quad at
    once: sums (two <8 x double>, fragments 0, 1 and 2, 3, each its four channels), the
    taps' ``texels`` and ``weights`` (<4 x i64>, <4 x double>, a fragment a lane). Lane by
    lane the operations and their order are :func:`_add_texels`'s. A texel is given by its
    first element in ``data``, whose rows are 4 float32 (its shape is (total, 4)): row k's
    at 4 k. (A 512-bit vector a pair of fragments: on a processor with 512-bit units, half
    the instructions of a vector a fragment.)
    """
    i32 = ir.IntType(32)
    base = context.make_array(data_t)(context, builder, data).data
    sums = list(sums)
    for start, w in zip(texels, weights):
        for h in range(2):
            pair = [builder.load(builder.bitcast(
                builder.gep(base, [builder.extract_element(start, ir.Constant(i32, m))]),
                _F4.as_pointer()), align=4) for m in (2 * h, 2 * h + 1)]
            texel = builder.fpext(builder.shuffle_vector(
                pair[0], pair[1], ir.Constant(ir.VectorType(i32, 8), list(range(8)))), _D8)
            sums[h] = builder.fadd(sums[h], builder.fmul(_pair_lanes(builder, w, h), texel))
    return sums


def _pair_mask(builder, mask):
    """<4 x i1> (a fragment a lane) as <8 x i1> for each pair of :func:`_add_texels_pairs`."""
    return [_pair_lanes(builder, mask, h) for h in range(2)]


def _repeat_codegen(context, builder, sig, args):
    """Code for :func:`blend_quad_repeat` and :func:`blend_quad_repeat2`: args acc, data,
    (off, w, h, weight) for each level, st, use. Each fragment's texels of the first level,
    then of the second, are added to its accumulator in turn, as the calls one after the other
    would."""
    acc, data, *level_args, st, use = args
    acc_t, data_t, *level_t, st_t, use_t = sig.args
    # The fragments' s and t as two vectors, from the 8 float64 of st.
    st8 = builder.load(_row(context, builder, st_t, st, ir.Constant(_I64, 0), types.int64,
                            ir.VectorType(ir.DoubleType(), 8)), align=8)
    lanes = _st_lanes(builder, st8)
    # Lanes not sampled may hold anything (a non-finite coordinate): use 0 there.
    a = context.make_array(use_t)(context, builder, use)
    used = builder.load(builder.bitcast(a.data, ir.VectorType(ir.IntType(8), 4)
                                        .as_pointer()), align=1)
    used = builder.icmp_unsigned("!=", used, ir.Constant(ir.VectorType(ir.IntType(8), 4),
                                                         [0] * 4))
    lanes = [builder.select(used, c, ir.Constant(_D4, [0.0] * 4)) for c in lanes]
    texels, weights = _repeat_texels(context, builder, *_levels(level_args, level_t), lanes)
    # Every lane is blended (a lane not sampled reads texels of s = t = 0, in the level);
    # the sums of those sampled are stored.
    rows = [builder.bitcast(_row(context, builder, acc_t, acc, ir.Constant(_I64, 2 * h),
                                 types.int64, _D4), _D8.as_pointer()) for h in range(2)]
    old = [builder.load(r, align=8) for r in rows]
    new = _add_texels_pairs(context, builder, old, data_t, data, texels, weights)
    for r, o, n, u in zip(rows, old, new, _pair_mask(builder, used)):
        builder.store(builder.select(u, n, o), r, align=8)
    return context.get_dummy_value()


def _st_lanes(builder, st8):
    """s and t of the four fragments as two <4 x double>, from (s0, t0, s1, t1, ...)."""
    undef8 = ir.Constant(st8.type, ir.Undefined)
    return [builder.shuffle_vector(st8, undef8, ir.Constant(
        ir.VectorType(ir.IntType(32), 4), [c, c + 2, c + 4, c + 6])) for c in (0, 1)]


def _sample_pack_codegen(context, builder, sig, args):
    """Code for :func:`sample_pack_repeat` and :func:`sample_pack_repeat2`: args data,
    (off, w, h, weight) for each level, uv, k, bits, out, at. The quad's coordinates, their
    clamping and the four samples stay in registers, from the load of uv[k] to the packed
    stores."""
    data, *level_args, uv, k, bits, out, at = args
    data_t, *level_t, uv_t, k_t, bits_t, out_t, at_t = sig.args
    _sample_quad_code(context, builder, data, data_t, level_args, level_t,
                      _quad_st(context, builder, uv, uv_t, k, k_t),
                      _mask4(context, builder, bits, bits_t), _pack_rows, out, out_t, at, at_t)
    return context.get_dummy_value()


def _sample_rows_codegen(context, builder, sig, args):
    """Code for :func:`sample_rows_repeat` and :func:`sample_rows_repeat2`: args data,
    (off, w, h, weight) for each level, uv, k, out, at; each fragment's sample stored as
    one row."""
    data, *level_args, uv, k, out, at = args
    data_t, *level_t, uv_t, k_t, out_t, at_t = sig.args
    _sample_quad_code(context, builder, data, data_t, level_args, level_t,
                      _quad_st(context, builder, uv, uv_t, k, k_t), _EVERY, _store_rows, out,
                      out_t, at, at_t)
    return context.get_dummy_value()


def _sample_planes_codegen(context, builder, sig, args):
    """Code for :func:`sample_planes_repeat` and :func:`sample_planes_repeat2`: args data,
    (off, w, h, weight) for each level, uvp, k, out, at; the coordinates read from planes
    (uvp (2, F): s, t), the samples stored in planes (out (4, F))."""
    data, *level_args, uvp, k, out, at = args
    data_t, *level_t, uvp_t, k_t, out_t, at_t = sig.args
    a = context.make_array(uvp_t)(context, builder, uvp)
    j = builder.mul(context.cast(builder, k, k_t, types.int64), ir.Constant(_I64, 4))
    lanes = []
    for c in range(2):
        ptr = cgutils.get_item_pointer(context, builder, uvp_t, a, [ir.Constant(_I64, c), j])
        lanes.append(builder.fpext(builder.load(builder.bitcast(ptr, _F4.as_pointer()),
                                                align=4), _D4))
    _sample_quad_code(context, builder, data, data_t, level_args, level_t, lanes, _EVERY,
                      _pack_rows, out, out_t, at, at_t)
    return context.get_dummy_value()


_EVERY = ir.Constant(ir.VectorType(ir.IntType(1), 4), [1] * 4)


def _store_rows(context, builder, rows, mask, out_t, out, at, at_t):
    """out[at + m, :] = rows[m] (pixel m's four channels, <4 x float>) for the four pixels
    (``mask``: all of them)."""
    start = context.cast(builder, at, at_t, types.int64)
    for m in range(4):
        i = builder.add(start, ir.Constant(_I64, m))
        builder.store(rows[m], _row(context, builder, out_t, out, i, types.int64, _F4),
                      align=4)


def _quad_st(context, builder, uv, uv_t, k, k_t):
    """Quad k's s and t (uv (n, 4, 2) float32) as two <4 x double>."""
    d8 = ir.VectorType(ir.DoubleType(), 8)
    a = context.make_array(uv_t)(context, builder, uv)
    zero = ir.Constant(_I64, 0)
    ptr = cgutils.get_item_pointer(context, builder, uv_t, a,
                                   [context.cast(builder, k, k_t, types.int64), zero, zero])
    st8 = builder.fpext(builder.load(builder.bitcast(
        ptr, ir.VectorType(ir.FloatType(), 8).as_pointer()), align=4), d8)
    return _st_lanes(builder, st8)


def _sample_quad_code(context, builder, data, data_t, level_args, level_t, st, covered, store,
                      out, out_t, at, at_t):
    # The body of the sample-and-store codegens: the quad's samples at its s and t (``st``,
    # two <4 x double>) where ``covered``, then store(context, builder, rows, covered, out_t,
    # out, at, at_t).
    s4, t4 = st
    zero4 = ir.Constant(_D4, [0.0] * 4)
    # Finite where x - x is 0 (NaN for a NaN or an infinity).
    fin = [builder.fcmp_ordered("==", builder.fsub(c, c), zero4) for c in (s4, t4)]
    used = builder.and_(covered, builder.and_(fin[0], fin[1]))
    lo, hi = ir.Constant(_D4, [-COORD_LIMIT] * 4), ir.Constant(_D4, [COORD_LIMIT] * 4)
    lanes = []
    for c in (s4, t4):
        # min(max(c, -limit), limit), as sampling's _finite_coord; 0 where not sampled.
        c = builder.select(builder.fcmp_ordered(">", c, lo), c, lo)
        c = builder.select(builder.fcmp_ordered("<", c, hi), c, hi)
        lanes.append(builder.select(used, c, zero4))
    texels, weights = _repeat_texels(context, builder, *_levels(level_args, level_t), lanes)
    # Every lane is blended from zero (a lane not sampled reads texels of s = t = 0); those
    # not sampled give 0.
    zero8 = ir.Constant(_D8, [0.0] * 8)
    sums = _add_texels_pairs(context, builder, [zero8, zero8], data_t, data, texels, weights)
    i32 = ir.IntType(32)
    rows = []
    for s, u in zip(sums, _pair_mask(builder, used)):
        pair = builder.fptrunc(builder.select(u, s, zero8), ir.VectorType(ir.FloatType(), 8))
        rows += [builder.shuffle_vector(pair, ir.Constant(pair.type, ir.Undefined),
                                        ir.Constant(ir.VectorType(i32, 4), list(range(c, c + 4))))
                 for c in (0, 4)]
    store(context, builder, rows, covered, out_t, out, at, at_t)


def _repeat_arrays(acc, data, st, use):
    return (_c2d(acc, types.float64) and _c2d(data, types.float32) and _c2d(st, types.float64)
            and isinstance(use, types.Array) and use.dtype == types.boolean and use.ndim == 1
            and use.layout == "C")


@intrinsic
def _blend_quad_repeat(typingctx, acc, data, off, w, h, weight, st, use):
    if not _repeat_arrays(acc, data, st, use):
        return None
    return types.void(acc, data, off, w, h, weight, st, use), _repeat_codegen


@intrinsic
def _blend_quad_repeat2(typingctx, acc, data, off, w, h, weight, off2, w2, h2, weight2, st,
                        use):
    if not _repeat_arrays(acc, data, st, use):
        return None
    sig = types.void(acc, data, off, w, h, weight, off2, w2, h2, weight2, st, use)
    return sig, _repeat_codegen


def _sample_pack_arrays(data, uv, out):
    return (_c2d(data, types.float32) and _c2d(out, types.float32)
            and isinstance(uv, types.Array) and uv.dtype == types.float32 and uv.ndim == 3
            and uv.layout == "C")


@intrinsic
def _sample_pack_repeat(typingctx, data, off, w, h, weight, uv, k, bits, out, at):
    if not _sample_pack_arrays(data, uv, out):
        return None
    return types.void(data, off, w, h, weight, uv, k, bits, out, at), _sample_pack_codegen


@intrinsic
def _sample_pack_repeat2(typingctx, data, off, w, h, weight, off2, w2, h2, weight2, uv, k, bits,
                         out, at):
    if not _sample_pack_arrays(data, uv, out):
        return None
    sig = types.void(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, bits, out, at)
    return sig, _sample_pack_codegen


def _sample_planes_arrays(data, uvp, out):
    return _c2d(data, types.float32) and _c2d(out, types.float32) and _c2d(uvp, types.float32)


@intrinsic
def _sample_planes_repeat(typingctx, data, off, w, h, weight, uvp, k, out, at):
    if not _sample_planes_arrays(data, uvp, out):
        return None
    return types.void(data, off, w, h, weight, uvp, k, out, at), _sample_planes_codegen


@intrinsic
def _sample_planes_repeat2(typingctx, data, off, w, h, weight, off2, w2, h2, weight2, uvp, k,
                           out, at):
    if not _sample_planes_arrays(data, uvp, out):
        return None
    sig = types.void(data, off, w, h, weight, off2, w2, h2, weight2, uvp, k, out, at)
    return sig, _sample_planes_codegen


@intrinsic
def _sample_rows_repeat(typingctx, data, off, w, h, weight, uv, k, out, at):
    if not _sample_pack_arrays(data, uv, out):
        return None
    return types.void(data, off, w, h, weight, uv, k, out, at), _sample_rows_codegen


@intrinsic
def _sample_rows_repeat2(typingctx, data, off, w, h, weight, off2, w2, h2, weight2, uv, k, out,
                         at):
    if not _sample_pack_arrays(data, uv, out):
        return None
    sig = types.void(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, out, at)
    return sig, _sample_rows_codegen


@intrinsic
def _quad_weights(typingctx, b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw):
    if not _c2d(pw, types.float64):
        return None
    sig = types.void(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw)

    def codegen(context, builder, sig, args):
        _weights(context, builder, sig.args[:11], args[:11], sig.args[11], args[11])
        return context.get_dummy_value()

    return sig, codegen


def _weights(context, builder, arg_types, args, pw_t, pw):
    """quad_weights' lanes from args (b0..b5, iw0..iw2, qx, qy): stores pw, returns the pixel
    centres x, y, the barycentrics l0, l1, l2 and the sum s = l0 iw0 + l1 iw1 + l2 iw2, as
    <4 x double>."""
    b0, b1, b2, b3, b4, b5, iw0, iw1, iw2 = (
        _f64(context, builder, v, t) for v, t in zip(args[:9], arg_types[:9]))
    i64x4 = ir.VectorType(_I64, 4)

    def centres(origin, origin_t, steps):
        # float64(origin + step) + 1/2 for the four pixels.
        o = _splat(builder, context.cast(builder, origin, origin_t, types.int64), i64x4)
        x = builder.sitofp(builder.add(o, ir.Constant(i64x4, steps)), _D4)
        return builder.fadd(x, ir.Constant(_D4, [0.5] * 4))

    x = centres(args[-2], arg_types[-2], [0, 1, 0, 1])
    y = centres(args[-1], arg_types[-1], [0, 0, 1, 1])
    dx, dy = builder.fsub(x, b0), builder.fsub(y, b1)
    l1 = builder.fadd(builder.fmul(b2, dx), builder.fmul(b3, dy))
    l2 = builder.fadd(builder.fmul(b4, dx), builder.fmul(b5, dy))
    l0 = builder.fsub(builder.fsub(ir.Constant(_D4, [1.0] * 4), l1), l2)
    p = (builder.fmul(l0, iw0), builder.fmul(l1, iw1), builder.fmul(l2, iw2))
    s = builder.fadd(builder.fadd(p[0], p[1]), p[2])
    for k in range(3):
        row = _row(context, builder, pw_t, pw, ir.Constant(_I64, k), types.int64, _D4)
        builder.store(builder.fdiv(p[k], s), row, align=8)
    return x, y, l0, l1, l2, s


@intrinsic
def _quad_coords(typingctx, b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, z0, z1, z2, qx, qy, pw,
                 coord, f0):
    if not (_c2d(pw, types.float64) and _c2d(coord, types.float32)):
        return None
    sig = types.void(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, z0, z1, z2, qx, qy, pw, coord, f0)

    def codegen(context, builder, sig, args):
        t = sig.args
        x, y, _, l1, l2, s = _weights(context, builder, t[:9] + t[12:14],
                                      args[:9] + args[12:14], t[14], args[14])
        z0, z1, z2 = (_f64(context, builder, v, ty) for v, ty in zip(args[9:12], t[9:12]))
        z = builder.fadd(builder.fadd(z0, builder.fmul(l1, builder.fsub(z1, z0))),
                         builder.fmul(l2, builder.fsub(z2, z0)))
        xy = builder.shuffle_vector(builder.fptrunc(x, _F4), builder.fptrunc(y, _F4),
                                    ir.Constant(ir.VectorType(ir.IntType(32), 8), list(range(8))))
        zw = builder.shuffle_vector(builder.fptrunc(z, _F4), builder.fptrunc(s, _F4),
                                    ir.Constant(ir.VectorType(ir.IntType(32), 8), list(range(8))))
        # Row m of the four: (x[m], y[m], z[m], w[m]).
        rows = builder.shuffle_vector(xy, zw, ir.Constant(
            ir.VectorType(ir.IntType(32), 16), [4 * c + m for m in range(4) for c in range(4)]))
        dst = _row(context, builder, t[15], args[15], args[16], t[16],
                   ir.VectorType(ir.FloatType(), 16))
        builder.store(rows, dst, align=4)
        return context.get_dummy_value()

    return sig, codegen


def _smooth(context, builder, sig, args):
    """float32(pw[0] a0 + pw[1] a1 + pw[2] a2) as <4 x float>, from args (pw, a0, a1, a2)."""
    total = None
    for k in range(3):
        w = builder.load(_row(context, builder, sig.args[0], args[0], ir.Constant(_I64, k),
                              types.int64, _D4), align=8)
        term = builder.fmul(w, _f64(context, builder, args[1 + k], sig.args[1 + k]))
        total = term if total is None else builder.fadd(total, term)
    return builder.fptrunc(total, _F4)


@intrinsic
def _quad_smooth(typingctx, pw, a0, a1, a2, out, row):
    if not (_c2d(pw, types.float64) and _c2d(out, types.float32)):
        return None
    sig = types.void(pw, a0, a1, a2, out, row)

    def codegen(context, builder, sig, args):
        dst = _row(context, builder, sig.args[4], args[4], args[5], sig.args[5], _F4)
        builder.store(_smooth(context, builder, sig, args), dst, align=4)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _quad_smooth_pairs(typingctx, pw, a0, a1, a2, b0, b1, b2, out, k):
    if not (_c2d(pw, types.float64) and isinstance(out, types.Array)
            and out.dtype == types.float32 and out.ndim == 3 and out.layout == "C"):
        return None
    sig = types.void(pw, a0, a1, a2, b0, b1, b2, out, k)

    def codegen(context, builder, sig, args):
        t = sig.args
        a = _smooth(context, builder, types.void(*t[:4]), args[:4])
        b = _smooth(context, builder, types.void(t[0], *t[4:7]), [args[0], *args[4:7]])
        pairs = builder.shuffle_vector(a, b, ir.Constant(ir.VectorType(ir.IntType(32), 8),
                                                         [0, 4, 1, 5, 2, 6, 3, 7]))
        ary = context.make_array(t[7])(context, builder, args[7])
        zero = ir.Constant(_I64, 0)
        ptr = cgutils.get_item_pointer(context, builder, t[7], ary,
                                       [context.cast(builder, args[8], t[8], types.int64),
                                        zero, zero])
        builder.store(pairs, builder.bitcast(ptr, pairs.type.as_pointer()), align=4)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _store_rgba(typingctx, color, y, x, r, g, b, a):
    if not (isinstance(color, types.Array) and color.dtype in (types.float32, types.float64)
            and color.ndim == 3 and color.layout == "C"):
        return None
    sig = types.void(color, y, x, r, g, b, a)

    def codegen(context, builder, sig, args):
        t = sig.args
        dtype = t[0].dtype
        vector = _F4 if dtype == types.float32 else _D4
        ary = context.make_array(t[0])(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, t[0], ary,
                                       [context.cast(builder, args[1], t[1], types.int64),
                                        context.cast(builder, args[2], t[2], types.int64),
                                        ir.Constant(_I64, 0)])
        v = ir.Constant(vector, ir.Undefined)
        for c in range(4):
            v = builder.insert_element(v, context.cast(builder, args[3 + c], t[3 + c], dtype),
                                       ir.Constant(_I64, c))
        builder.store(v, builder.bitcast(ptr, vector.as_pointer()),
                      align=4 if dtype == types.float32 else 8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _quad_smooth_to(typingctx, pw, a0, a1, a2, out, o, step):
    if not (_c2d(pw, types.float64) and isinstance(out, types.Array)
            and out.dtype == types.float32 and out.ndim == 1 and out.layout == "C"):
        return None
    sig = types.void(pw, a0, a1, a2, out, o, step)

    def codegen(context, builder, sig, args):
        value = _smooth(context, builder, sig, args)
        data = context.make_array(sig.args[4])(context, builder, args[4]).data
        o = context.cast(builder, args[5], sig.args[5], types.int64)
        step = context.cast(builder, args[6], sig.args[6], types.int64)
        with builder.if_else(builder.icmp_signed("==", step, ir.Constant(_I64, 1))) as (
                one, strided):
            with one:
                # Consecutive elements: one vector store.
                dst = builder.bitcast(builder.gep(data, [o]), _F4.as_pointer())
                builder.store(value, dst, align=4)
            with strided:
                for m in range(4):
                    at = builder.add(o, builder.mul(step, ir.Constant(_I64, m)))
                    builder.store(builder.extract_element(value, ir.Constant(ir.IntType(32), m)),
                                  builder.gep(data, [at]))
        return context.get_dummy_value()

    return sig, codegen


def _mask4(context, builder, bits, bits_t):
    """Bits 0-3 of an integer as <4 x i1> (lane m: bit m)."""
    b = context.cast(builder, bits, bits_t, types.int64)
    return builder.bitcast(builder.trunc(b, ir.IntType(4)), ir.VectorType(ir.IntType(1), 4))


def _register_compress(context):
    """Whether the target compiles for has AVX-512's compress in registers (AVX512F and VL).
    Some processors that have it run the compress to memory far slower (Zen 4: microcoded)
    than a compress in a register followed by a masked store, which all run fast."""
    features = getattr(context.codegen(), "_tm_features", "")
    return "+avx512f" in features and "+avx512vl" in features


def _compress(context, builder, value, ptr, mask):
    """Stores the lanes of ``value`` where ``mask`` is set to consecutive elements from
    ``ptr``, nothing past them: on AVX-512, compressed in a register (vcompressps, vpcompressq)
    and stored with a mask of its first lanes; elsewhere llvm.masked.compressstore (which LLVM
    turns into scalar conditional stores)."""
    vec = value.type
    name = {ir.FloatType(): "f32", ir.DoubleType(): "f64", _I64: "i64"}[vec.element]
    if not _register_compress(context):
        fnty = ir.FunctionType(ir.VoidType(), [vec, vec.element.as_pointer(), mask.type])
        fn = cgutils.get_or_insert_function(builder.module, fnty,
                                            f"llvm.masked.compressstore.v{vec.count}{name}")
        builder.call(fn, [value, ptr, mask])
        return
    compress = cgutils.get_or_insert_function(
        builder.module, ir.FunctionType(vec, [vec, vec, mask.type]),
        f"llvm.x86.avx512.mask.compress.v{vec.count}{name}")
    packed = builder.call(compress, [value, ir.Constant(vec, None), mask])
    # The first n lanes, n the number of lanes set.
    i32 = ir.IntType(32)
    ctpop = cgutils.get_or_insert_function(builder.module, ir.FunctionType(i32, [i32]),
                                           "llvm.ctpop.i32")
    n = builder.call(ctpop, [builder.zext(builder.bitcast(mask, ir.IntType(vec.count)), i32)])
    lanes = ir.VectorType(i32, vec.count)
    first = builder.icmp_unsigned("<", ir.Constant(lanes, list(range(vec.count))),
                                  _splat(builder, n, lanes))
    store = cgutils.get_or_insert_function(
        builder.module, ir.FunctionType(ir.VoidType(), [vec, vec.element.as_pointer(), i32,
                                                        first.type]),
        f"llvm.masked.store.v{vec.count}{name}.p0")
    align = 4 if name == "f32" else 8
    builder.call(store, [packed, ptr, ir.Constant(i32, align), first])


@intrinsic
def _quad_smooth_packed(typingctx, pw, a0, a1, a2, out, row, at, bits):
    if not (_c2d(pw, types.float64) and _c2d(out, types.float32)):
        return None
    sig = types.void(pw, a0, a1, a2, out, row, at, bits)

    def codegen(context, builder, sig, args):
        t = sig.args
        dst = _at(context, builder, t[4], args[4], args[5], t[5], args[6], t[6])
        _compress(context, builder, _smooth(context, builder, sig, args), dst,
                  _mask4(context, builder, args[7], t[7]))
        return context.get_dummy_value()

    return sig, codegen


def _pack_rows(context, builder, rows, mask, out_t, out, at, at_t):
    """out[c, at:] = channel c of the pixels' rows (four <4 x float>, pixel m's channels)
    where ``mask`` is set, in pixel order, for the four channels c."""
    i32 = ir.IntType(32)
    lo = builder.shuffle_vector(rows[0], rows[1], ir.Constant(ir.VectorType(i32, 8),
                                                              list(range(8))))
    hi = builder.shuffle_vector(rows[2], rows[3], ir.Constant(ir.VectorType(i32, 8),
                                                              list(range(8))))
    for c in range(4):
        # Channel c of the four pixels: elements c, 4 + c of lo and of hi.
        column = builder.shuffle_vector(lo, hi, ir.Constant(ir.VectorType(i32, 4),
                                                            [c, 4 + c, 8 + c, 12 + c]))
        dst = _at(context, builder, out_t, out, ir.Constant(_I64, c), types.int64, at, at_t)
        _compress(context, builder, column, dst, mask)


@intrinsic
def _pack_channels(typingctx, acc, bits, out, at):
    if not (_c2d(acc, types.float64) and _c2d(out, types.float32)):
        return None
    sig = types.void(acc, bits, out, at)

    def codegen(context, builder, sig, args):
        t = sig.args
        rows = [builder.fptrunc(builder.load(_row(context, builder, t[0], args[0],
                                                  ir.Constant(_I64, m), types.int64, _D4),
                                             align=8), _F4) for m in range(4)]
        _pack_rows(context, builder, rows, _mask4(context, builder, args[1], t[1]), t[2],
                   args[2], args[3], t[3])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _pack_pixels(typingctx, qx, qy, bits, out, at):
    if not (isinstance(out, types.Array) and out.dtype == types.int64 and out.ndim == 2
            and out.layout == "C"):
        return None
    sig = types.void(qx, qy, bits, out, at)

    def codegen(context, builder, sig, args):
        t = sig.args
        i64x4 = ir.VectorType(_I64, 4)
        mask = _mask4(context, builder, args[2], t[2])
        for k, steps in ((0, [0, 1, 0, 1]), (1, [0, 0, 1, 1])):
            o = _splat(builder, context.cast(builder, args[k], t[k], types.int64), i64x4)
            dst = _at(context, builder, t[3], args[3], ir.Constant(_I64, k), types.int64,
                      args[4], t[4])
            _compress(context, builder, builder.add(o, ir.Constant(i64x4, steps)), dst, mask)
        return context.get_dummy_value()

    return sig, codegen


def store_rgba(color, y, x, r, g, b, a):
    """color[y, x] = (r, g, b, a): one pixel of an (H, W, 4) float32 (or float64) buffer, one
    vector store."""
    color[y, x, 0], color[y, x, 1], color[y, x, 2], color[y, x, 3] = r, g, b, a


# --- Compiled versions of the definitions ---------------------------------------------------

@overload(blend_texels, inline="always")
def _blend_texels_overload(acc, m, data, k0, k1, k2, k3, w0, w1, w2, w3):
    def impl(acc, m, data, k0, k1, k2, k3, w0, w1, w2, w3):
        _blend_texels(acc, m, data, k0, k1, k2, k3, w0, w1, w2, w3)

    return impl


@overload(blend_texel, inline="always")
def _blend_texel_overload(acc, m, data, k, w):
    def impl(acc, m, data, k, w):
        _blend_texel(acc, m, data, k, w)

    return impl


@overload(blend_quad_repeat, inline="always")
def _blend_quad_repeat_overload(acc, data, off, w, h, weight, st, use):
    def impl(acc, data, off, w, h, weight, st, use):
        _blend_quad_repeat(acc, data, off, w, h, weight, st, use)

    return impl


@overload(blend_quad_repeat2, inline="always")
def _blend_quad_repeat2_overload(acc, data, off, w, h, weight, off2, w2, h2, weight2, st, use):
    def impl(acc, data, off, w, h, weight, off2, w2, h2, weight2, st, use):
        _blend_quad_repeat2(acc, data, off, w, h, weight, off2, w2, h2, weight2, st, use)

    return impl


@overload(sample_pack_repeat, inline="always")
def _sample_pack_repeat_overload(data, off, w, h, weight, uv, k, bits, out, at):
    def impl(data, off, w, h, weight, uv, k, bits, out, at):
        _sample_pack_repeat(data, off, w, h, weight, uv, k, bits, out, at)

    return impl


@overload(sample_pack_repeat2, inline="always")
def _sample_pack_repeat2_overload(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, bits,
                                  out, at):
    def impl(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, bits, out, at):
        _sample_pack_repeat2(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, bits, out,
                             at)

    return impl


@overload(sample_planes_repeat, inline="always")
def _sample_planes_repeat_overload(data, off, w, h, weight, uvp, k, out, at):
    def impl(data, off, w, h, weight, uvp, k, out, at):
        _sample_planes_repeat(data, off, w, h, weight, uvp, k, out, at)

    return impl


@overload(sample_planes_repeat2, inline="always")
def _sample_planes_repeat2_overload(data, off, w, h, weight, off2, w2, h2, weight2, uvp, k,
                                    out, at):
    def impl(data, off, w, h, weight, off2, w2, h2, weight2, uvp, k, out, at):
        _sample_planes_repeat2(data, off, w, h, weight, off2, w2, h2, weight2, uvp, k, out,
                               at)

    return impl


@overload(sample_rows_repeat, inline="always")
def _sample_rows_repeat_overload(data, off, w, h, weight, uv, k, out, at):
    def impl(data, off, w, h, weight, uv, k, out, at):
        _sample_rows_repeat(data, off, w, h, weight, uv, k, out, at)

    return impl


@overload(sample_rows_repeat2, inline="always")
def _sample_rows_repeat2_overload(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, out,
                                  at):
    def impl(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, out, at):
        _sample_rows_repeat2(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, out, at)

    return impl


@overload(quad_smooth_pairs, inline="always")
def _quad_smooth_pairs_overload(pw, a0, a1, a2, b0, b1, b2, out, k):
    def impl(pw, a0, a1, a2, b0, b1, b2, out, k):
        _quad_smooth_pairs(pw, a0, a1, a2, b0, b1, b2, out, k)

    return impl


@overload(store_rgba, inline="always")
def _store_rgba_overload(color, y, x, r, g, b, a):
    def impl(color, y, x, r, g, b, a):
        _store_rgba(color, y, x, r, g, b, a)

    return impl


@overload(quad_smooth_to, inline="always")
def _quad_smooth_to_overload(pw, a0, a1, a2, out, o, step):
    def impl(pw, a0, a1, a2, out, o, step):
        _quad_smooth_to(pw, a0, a1, a2, out, o, step)

    return impl


@overload(quad_weights, inline="always")
def _quad_weights_overload(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw):
    def impl(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw):
        _quad_weights(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw)

    return impl


@overload(quad_coords, inline="always")
def _quad_coords_overload(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, z0, z1, z2, qx, qy, pw, coord,
                          f0):
    def impl(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, z0, z1, z2, qx, qy, pw, coord, f0):
        _quad_coords(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, z0, z1, z2, qx, qy, pw, coord, f0)

    return impl


@overload(quad_smooth, inline="always")
def _quad_smooth_overload(pw, a0, a1, a2, out, row):
    def impl(pw, a0, a1, a2, out, row):
        _quad_smooth(pw, a0, a1, a2, out, row)

    return impl


@overload(quad_smooth_packed, inline="always")
def _quad_smooth_packed_overload(pw, a0, a1, a2, out, row, at, bits):
    def impl(pw, a0, a1, a2, out, row, at, bits):
        _quad_smooth_packed(pw, a0, a1, a2, out, row, at, bits)

    return impl


@overload(pack_channels, inline="always")
def _pack_channels_overload(acc, bits, out, at):
    def impl(acc, bits, out, at):
        _pack_channels(acc, bits, out, at)

    return impl


@overload(pack_pixels, inline="always")
def _pack_pixels_overload(qx, qy, bits, out, at):
    def impl(qx, qy, bits, out, at):
        _pack_pixels(qx, qy, bits, out, at)

    return impl
