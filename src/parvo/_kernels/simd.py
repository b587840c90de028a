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


# A quad's four pixels are the lanes: pixel m is (qx + (m & 1), qy + (m >> 1)).

def quad_weights(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw):
    """pw[k, m] (3, 4) float64: the perspective-correct weight of vertex k at pixel m of the
    quad at (qx, qy), from the barycentric planes b0..b5 of ``raster.barycentrics`` and the
    vertices' 1 / w (the arithmetic of ``interp.interpolate_quads``)."""
    for m in range(4):
        dx = (qx + (m & 1)) + 0.5 - b0
        dy = (qy + (m >> 1)) + 0.5 - b1
        l1 = b2 * dx + b3 * dy
        l2 = b4 * dx + b5 * dy
        l0 = 1.0 - l1 - l2
        p0, p1, p2 = l0 * iw0, l1 * iw1, l2 * iw2
        s = p0 + p1 + p2
        pw[0, m], pw[1, m], pw[2, m] = p0 / s, p1 / s, p2 / s


def quad_smooth(pw, a0, a1, a2, out, row):
    """out[row, m] = float32(pw[0, m] a0 + pw[1, m] a1 + pw[2, m] a2) for the four pixels: a
    varying with float32 values a0, a1, a2 at the vertices, interpolated with the weights of
    :func:`quad_weights`; out (n, 4) float32."""
    for m in range(4):
        out[row, m] = np.float32(pw[0, m] * a0 + pw[1, m] * a1 + pw[2, m] * a2)


# --- LLVM ----------------------------------------------------------------------------------

_I64 = ir.IntType(64)
_D4 = ir.VectorType(ir.DoubleType(), 4)
_F4 = ir.VectorType(ir.FloatType(), 4)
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


def _row(context, builder, ary_t, ary, i, i_t, vector):
    """Pointer to ary[i, 0:4] as one vector."""
    a = context.make_array(ary_t)(context, builder, ary)
    i = context.cast(builder, i, i_t, types.int64)
    p = cgutils.get_item_pointer(context, builder, ary_t, a, [i, ir.Constant(_I64, 0)])
    return builder.bitcast(p, vector.as_pointer())


def _blend_codegen(n):
    """acc[m, :] += w_i data[k_i, :] for i = 0 .. n - 1 in turn, as <4 x double>."""

    def codegen(context, builder, sig, args):
        row = _row(context, builder, sig.args[0], args[0], args[1], sig.args[1], _D4)
        o = builder.load(row, align=8)
        ks, ws = slice(3, 3 + n), slice(3 + n, 3 + 2 * n)
        for k, k_t, w, w_t in zip(args[ks], sig.args[ks], args[ws], sig.args[ws]):
            texel = _row(context, builder, sig.args[2], args[2], k, k_t, _F4)
            t = builder.fpext(builder.load(texel, align=4), _D4)
            o = builder.fadd(o, builder.fmul(_f64(context, builder, w, w_t), t))
        builder.store(o, row, align=8)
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


@intrinsic
def _quad_weights(typingctx, b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw):
    if not _c2d(pw, types.float64):
        return None
    sig = types.void(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw)

    def codegen(context, builder, sig, args):
        b0, b1, b2, b3, b4, b5, iw0, iw1, iw2 = (
            _f64(context, builder, v, t) for v, t in zip(args[:9], sig.args[:9]))
        i64x4 = ir.VectorType(_I64, 4)

        def centres(origin, origin_t, steps):
            # float64(origin + step) + 1/2 for the four pixels.
            o = _splat(builder, context.cast(builder, origin, origin_t, types.int64), i64x4)
            x = builder.sitofp(builder.add(o, ir.Constant(i64x4, steps)), _D4)
            return builder.fadd(x, ir.Constant(_D4, [0.5] * 4))

        dx = builder.fsub(centres(args[9], sig.args[9], [0, 1, 0, 1]), b0)
        dy = builder.fsub(centres(args[10], sig.args[10], [0, 0, 1, 1]), b1)
        l1 = builder.fadd(builder.fmul(b2, dx), builder.fmul(b3, dy))
        l2 = builder.fadd(builder.fmul(b4, dx), builder.fmul(b5, dy))
        l0 = builder.fsub(builder.fsub(ir.Constant(_D4, [1.0] * 4), l1), l2)
        p = (builder.fmul(l0, iw0), builder.fmul(l1, iw1), builder.fmul(l2, iw2))
        s = builder.fadd(builder.fadd(p[0], p[1]), p[2])
        for k in range(3):
            row = _row(context, builder, sig.args[11], args[11], ir.Constant(_I64, k),
                       types.int64, _D4)
            builder.store(builder.fdiv(p[k], s), row, align=8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _quad_smooth(typingctx, pw, a0, a1, a2, out, row):
    if not (_c2d(pw, types.float64) and _c2d(out, types.float32)):
        return None
    sig = types.void(pw, a0, a1, a2, out, row)

    def codegen(context, builder, sig, args):
        total = None
        for k in range(3):
            w = builder.load(_row(context, builder, sig.args[0], args[0], ir.Constant(_I64, k),
                                  types.int64, _D4), align=8)
            term = builder.fmul(w, _f64(context, builder, args[1 + k], sig.args[1 + k]))
            total = term if total is None else builder.fadd(total, term)
        dst = _row(context, builder, sig.args[4], args[4], args[5], sig.args[5], _F4)
        builder.store(builder.fptrunc(total, _F4), dst, align=4)
        return context.get_dummy_value()

    return sig, codegen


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


@overload(quad_weights, inline="always")
def _quad_weights_overload(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw):
    def impl(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw):
        _quad_weights(b0, b1, b2, b3, b4, b5, iw0, iw1, iw2, qx, qy, pw)

    return impl


@overload(quad_smooth, inline="always")
def _quad_smooth_overload(pw, a0, a1, a2, out, row):
    def impl(pw, a0, a1, a2, out, row):
        _quad_smooth(pw, a0, a1, a2, out, row)

    return impl
