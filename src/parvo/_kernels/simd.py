"""Vector operations the compiler does not form on its own.

Numba leaves LLVM's SLP vectorizer off (it has miscompiled code), so straight-line code over
the four channels of a texel stays scalar. The operations here are written as LLVM vector
instructions instead: the same IEEE operations in the same order, lane by lane, so the
results are those of the scalar code bit for bit. With ``NUMBA_DISABLE_JIT=1`` their plain
Python definitions run.
"""

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, overload


def blend_texels(acc, m, data, k0, k1, k2, k3, w0, w1, w2, w3):
    """acc[m, c] = (((acc[m, c] + w0 data[k0, c]) + w1 data[k1, c]) + w2 data[k2, c])
    + w3 data[k3, c] for the four channels c: acc (n, 4) float64, data (total, 4) float32,
    both C-contiguous."""
    for c in range(4):
        o = acc[m, c]
        o = o + w0 * data[k0, c]
        o = o + w1 * data[k1, c]
        o = o + w2 * data[k2, c]
        acc[m, c] = o + w3 * data[k3, c]


def _arrays_ok(acc, data):
    return (isinstance(acc, types.Array) and acc.dtype == types.float64 and acc.ndim == 2
            and acc.layout == "C" and isinstance(data, types.Array)
            and data.dtype == types.float32 and data.ndim == 2 and data.layout == "C")


def _blend_codegen(n):
    """LLVM for acc[m, :] += w_i data[k_i, :], i = 0 .. n - 1 in order, as <4 x double>."""

    def codegen(context, builder, sig, args):
        acc_t, m_t, data_t = sig.args[0], sig.args[1], sig.args[2]
        i64 = ir.IntType(64)
        d4 = ir.VectorType(ir.DoubleType(), 4)
        f4 = ir.VectorType(ir.FloatType(), 4)
        zero = ir.Constant(i64, 0)
        acc_a = context.make_array(acc_t)(context, builder, args[0])
        data_a = context.make_array(data_t)(context, builder, args[2])

        def index(value, ty):
            return context.cast(builder, value, ty, types.int64)

        row = cgutils.get_item_pointer(context, builder, acc_t, acc_a,
                                       [index(args[1], m_t), zero])
        row = builder.bitcast(row, d4.as_pointer())
        o = builder.load(row, align=8)
        ks, ws = slice(3, 3 + n), slice(3 + n, 3 + 2 * n)
        for k, k_t, w, w_t in zip(args[ks], sig.args[ks], args[ws], sig.args[ws]):
            texel = cgutils.get_item_pointer(context, builder, data_t, data_a,
                                             [index(k, k_t), zero])
            t = builder.load(builder.bitcast(texel, f4.as_pointer()), align=4)
            w = context.cast(builder, w, w_t, types.float64)
            wv = builder.insert_element(ir.Constant(d4, ir.Undefined), w, ir.Constant(i64, 0))
            wv = builder.shuffle_vector(wv, ir.Constant(d4, ir.Undefined),
                                        ir.Constant(ir.VectorType(ir.IntType(32), 4), [0] * 4))
            o = builder.fadd(o, builder.fmul(wv, builder.fpext(t, d4)))
        builder.store(o, row, align=8)
        return context.get_dummy_value()

    return codegen


@intrinsic
def _blend_texels(typingctx, acc, m, data, k0, k1, k2, k3, w0, w1, w2, w3):
    if not _arrays_ok(acc, data):
        return None
    return types.void(acc, m, data, k0, k1, k2, k3, w0, w1, w2, w3), _blend_codegen(4)


@intrinsic
def _blend_texel(typingctx, acc, m, data, k, w):
    if not _arrays_ok(acc, data):
        return None
    return types.void(acc, m, data, k, w), _blend_codegen(1)


def blend_texel(acc, m, data, k, w):
    """acc[m, c] = acc[m, c] + w data[k, c] for the four channels c (see blend_texels)."""
    for c in range(4):
        acc[m, c] = acc[m, c] + w * data[k, c]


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
