"""GLSL's texture functions, for fragment shaders written with NumPy.

    texture(sampler, uv[, bias])        filtered lookup, LOD from the 2x2 quads of ``uv``
    textureLod(sampler, uv, lod)        explicit level of detail
    textureGrad(sampler, uv, dPdx, dPdy) explicit derivatives
    texelFetch(sampler, ij, lod)        one texel, no filtering, no wrapping
    textureSize(sampler, lod)           (width, height) of a level
    textureQueryLod(sampler, uv)        (level accessed, computed lambda), as GLSL's

``sampler`` is a :class:`parvo.Texture`; ``uv`` is (F, 2) with t = 0 the image's bottom row.
Results are (F, 4) float32 RGBA (Fortran-ordered for Fortran-ordered coordinates, as a
program of order "F" gives them). A non-finite coordinate samples (0, 0, 0, 0).

``texture``, ``textureLod``, ``textureGrad`` and ``textureSize`` also work inside a fragment
shader compiled by Numba (:mod:`parvo.jit`), with the same results.
"""

import numpy as np
from numba.core import types
from numba.extending import overload

from .._kernels import njit
from .._kernels import sampling as _k
from ..errors import ShapeError
from ..program import in_order_of, is_planar
from .texture import LaneSampler, Sampler, Texture

__all__ = ["texture", "textureLod", "textureGrad", "texelFetch", "textureSize",
           "textureQueryLod"]


def _coords(sampler, uv, name):
    if not isinstance(sampler, Texture):
        raise ShapeError(f"{name}: sampler must be a parvo.Texture, got {type(sampler).__name__}")
    st = np.asarray(uv)
    if st.ndim != 2 or st.shape[1] != 2 or st.dtype.kind not in "fiu":
        raise ShapeError(f"{name}: coordinates must be a numeric (F, 2) array, got dtype "
                         f"{st.dtype} and shape {st.shape}")
    return st


def _check(sampler, uv, name):
    return np.ascontiguousarray(_coords(sampler, uv, name), dtype=np.float64)


def _per_fragment(value, n, name, what):
    a = np.asarray(value, np.float64)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape == (n, 1):
        a = a[:, 0]
    if a.shape != (n,):
        raise ShapeError(f"{name}: {what} must be a number or an ({n},) array, got shape {a.shape}")
    return np.ascontiguousarray(a)


def _run(sampler, st, mode, grads, lods, bias):
    from ..pipeline import in_lanes  # (pipeline imports this module)

    out = np.empty((len(st), 4), np.float32)
    in_lanes(_k.sample_2d, *sampler.sampler_arrays(), st, mode, grads, lods, bias, out)
    return out


_NO_GRADS = np.zeros((0, 4))
_NONE = np.zeros(0)


def texture(sampler, uv, bias=0.0):
    """GLSL ``texture``: the level of detail comes from the 2x2 quads of ``uv``.

    ``uv`` must be a per-fragment array in quad order (what a fragment shader gets); ``bias``
    (a number or (F,)) is added to lambda as GLSL's optional bias argument.
    """
    a = _coords(sampler, uv, "texture")
    if len(a) % 4:
        raise ShapeError(
            f"texture: coordinates must come in 2x2 quads (a multiple of 4 rows, as in a "
            f"fragment shader), got {len(a)}; use textureLod or textureGrad elsewhere"
        )
    if np.ndim(bias) == 0 and _own_thread() and a.dtype in (np.float32, np.float64):
        # In a shader's chunk, which has a thread of its own: one bias for all, quad by quad
        # from the coordinates as they are, on this thread. The same result.
        arrays = sampler.sampler_arrays()
        # The usual mipmapped texture by the vector-lane filters alone: a kernel with less to
        # compile and faster to run.
        lanes = sampler.takes_lane_filters()
        if lanes and a.dtype == np.float32 and is_planar(a):
            # Fortran-ordered coordinates (a program of order "F"): the samples in planes.
            out = np.empty((4, len(a)), np.float32)
            _k.sample_quads_planes_in_lanes(*arrays, a.T, float(bias), out)
            return out.T
        out = np.empty((len(a), 4), np.float32)
        if lanes and a.dtype == np.float32:
            kernel = _k.sample_quads_rows_in_lanes  # (in registers, as the planes above)
        else:
            kernel = _k.sample_quads_serial_in_lanes if lanes else _k.sample_quads_serial
        kernel(*arrays, np.ascontiguousarray(a), float(bias), out)
        return in_order_of(out, a)
    st = np.ascontiguousarray(a, dtype=np.float64)
    return in_order_of(_run(sampler, st, 0, _NO_GRADS, _NONE,
                            _per_fragment(bias, len(st), "texture", "bias")), a)


def _own_thread():
    """Whether this thread should do its work alone: a pool thread of a draw (see
    :func:`parvo.pipeline.pool_threads`), or parvo set to one thread."""
    from ..pipeline import pool_threads

    return pool_threads() == 1


def textureLod(sampler, uv, lod):
    """GLSL ``textureLod``: sample with lambda_base = ``lod`` (a number or (F,))."""
    st = _check(sampler, uv, "textureLod")
    lods = _per_fragment(lod, len(st), "textureLod", "lod")
    return in_order_of(_run(sampler, st, 2, _NO_GRADS, lods, np.zeros(len(st))), uv)


def textureGrad(sampler, uv, dPdx, dPdy):
    """GLSL ``textureGrad``: the footprint from explicit derivatives (F, 2) of ``uv``."""
    st = _check(sampler, uv, "textureGrad")
    gx, gy = np.asarray(dPdx, np.float64), np.asarray(dPdy, np.float64)
    if gx.shape != st.shape or gy.shape != st.shape:
        raise ShapeError(f"textureGrad: dPdx and dPdy must have the shape of uv {st.shape}, "
                         f"got {gx.shape} and {gy.shape}")
    grads = np.ascontiguousarray(np.concatenate([gx, gy], axis=1))
    return in_order_of(_run(sampler, st, 1, grads, _NONE, np.zeros(len(st))), uv)


def texelFetch(sampler, ij, lod=0):
    """GLSL ``texelFetch``: texel (i, j) of level base_level + lod; j = 0 is the bottom row.

    Texels outside the level read (0, 0, 0, 0) (GL leaves them undefined).
    """
    if not isinstance(sampler, Texture):
        raise ShapeError(f"texelFetch: sampler must be a parvo.Texture, got "
                         f"{type(sampler).__name__}")
    a = np.asarray(ij)
    if a.ndim != 2 or a.shape[1] != 2 or a.dtype.kind not in "iu":
        raise ShapeError(f"texelFetch: coordinates must be an integer (F, 2) array, got dtype "
                         f"{a.dtype} and shape {a.shape}")
    level = sampler.base_level + int(lod)
    data, offs, ws, hs = sampler.packed()
    if not 0 <= level < len(ws) or sampler._levels[level] is None:
        raise ShapeError(f"texelFetch: lod {lod} (level {level}) does not exist; the texture "
                         f"has levels 0 to {len(ws) - 1}")
    from ..pipeline import in_lanes  # (pipeline imports this module)

    out = np.empty((len(a), 4), np.float32)
    in_lanes(_k.texel_fetch, data, offs[level], ws[level], hs[level],
             np.ascontiguousarray(a, dtype=np.int64), out)
    return in_order_of(out, a)


def textureSize(sampler, lod=0):
    """GLSL ``textureSize``: (width, height) of level base_level + lod."""
    if not isinstance(sampler, Texture):
        raise ShapeError(f"textureSize: sampler must be a parvo.Texture, got "
                         f"{type(sampler).__name__}")
    return sampler.size(int(lod))


def textureQueryLod(sampler, uv):
    """GLSL ``textureQueryLod``: (F, 2) float32.

    x: the mip level accessed, relative to base_level (fractional between two levels for
    *_mipmap_linear); y: the computed lambda' = lambda_base + lod_bias, before clamping.
    """
    st = _check(sampler, uv, "textureQueryLod")
    if len(st) % 4:
        raise ShapeError(f"textureQueryLod: coordinates must come in 2x2 quads, got {len(st)}")
    _, _, ws, hs = sampler.packed()
    from ..pipeline import in_lanes  # (pipeline imports this module)

    out = np.empty((len(st), 2), np.float32)
    s = sampler.state
    in_lanes(_k.query_lod, st, ws, hs, np.array([sampler.base_level, sampler.q], np.int64),
             s.codes(), s.params(), out)
    return in_order_of(out, uv)


# The same functions inside a fragment shader compiled by Numba (see :mod:`parvo.jit`), where
# the sampler is the texture's :data:`Sampler` tuple: the same kernels, on the shader's thread.

def _is_sampler(t):
    return isinstance(t, types.BaseNamedTuple) and t.instance_class in (Sampler, LaneSampler)


@njit(nogil=True, cache=True)
def _jit_sample(data, offs, ws, hs, levels, codes, params, border, uv, mode, grads, lods,
                bias):
    # The sampler's arrays one by one (a Sampler and a LaneSampler share one compiled
    # function); ``mode`` an int64, never a literal (one compiled function for all modes).
    F = uv.shape[0]
    if uv.shape[1] != 2:
        raise ValueError("texture functions: coordinates must be an (F, 2) array")
    st = np.empty((F, 2))
    for i in range(F):
        st[i, 0], st[i, 1] = uv[i, 0], uv[i, 1]
    out = np.empty((F, 4), np.float32)
    _k.sample_2d(np.int64(0), np.int64(1), data, offs, ws, hs, levels, codes, params, border,
                 st, mode, grads, lods, bias, out)
    return out


@njit(nogil=True, cache=True)
def _jit_per_fragment(value, n):
    out = np.empty(n)
    out[:] = value
    return out


@overload(texture)
def _texture_jit(sampler, uv, bias=0.0):
    if not _is_sampler(sampler):
        return None
    if isinstance(bias, types.Array):
        def per_fragment_bias(sampler, uv, bias=0.0):
            _check_quads(uv)
            s = sampler
            return _jit_sample(s.data, s.offs, s.ws, s.hs, s.levels, s.codes, s.params,
                               s.border, uv, np.int64(0), np.zeros((0, 4)), np.zeros(0),
                               _jit_per_fragment(bias, uv.shape[0]))
        return per_fragment_bias

    # A LaneSampler's texture takes the vector-lane filters alone (as from NumPy), in
    # registers for float32 coordinates.
    if sampler.instance_class is not LaneSampler:
        kernel = _k.sample_quads_serial
    elif isinstance(uv, types.Array) and uv.dtype == types.float32 and uv.layout == "C":
        kernel = _k.sample_quads_rows_in_lanes
    else:
        kernel = _k.sample_quads_serial_in_lanes

    def one_bias(sampler, uv, bias=0.0):
        # One bias for every fragment: quad by quad, reading uv as it is.
        _check_quads(uv)
        if uv.shape[1] != 2:
            raise ValueError("texture functions: coordinates must be an (F, 2) array")
        out = np.empty((uv.shape[0], 4), np.float32)
        s = sampler
        kernel(s.data, s.offs, s.ws, s.hs, s.levels, s.codes, s.params, s.border, uv,
               np.float64(bias), out)
        return out
    return one_bias


@njit(nogil=True, cache=True)
def _check_quads(uv):
    if uv.shape[0] % 4:
        raise ValueError("texture: coordinates must come in 2x2 quads (a multiple of 4 rows, "
                         "as in a fragment shader)")


@overload(textureLod)
def _texture_lod_jit(sampler, uv, lod):
    if _is_sampler(sampler):
        def impl(sampler, uv, lod):
            n = uv.shape[0]
            s = sampler
            return _jit_sample(s.data, s.offs, s.ws, s.hs, s.levels, s.codes, s.params,
                               s.border, uv, np.int64(2), np.zeros((0, 4)),
                               _jit_per_fragment(lod, n), np.zeros(n))
        return impl


@overload(textureGrad)
def _texture_grad_jit(sampler, uv, dPdx, dPdy):
    if _is_sampler(sampler):
        def impl(sampler, uv, dPdx, dPdy):
            n = uv.shape[0]
            if dPdx.shape != uv.shape or dPdy.shape != uv.shape:
                raise ValueError("textureGrad: dPdx and dPdy must have the shape of uv")
            grads = np.empty((n, 4))
            for i in range(n):
                grads[i, 0], grads[i, 1] = dPdx[i, 0], dPdx[i, 1]
                grads[i, 2], grads[i, 3] = dPdy[i, 0], dPdy[i, 1]
            s = sampler
            return _jit_sample(s.data, s.offs, s.ws, s.hs, s.levels, s.codes, s.params,
                               s.border, uv, np.int64(1), grads, np.zeros(0), np.zeros(n))
        return impl


@overload(textureSize)
def _texture_size_jit(sampler, lod=0):
    if _is_sampler(sampler):
        def impl(sampler, lod=0):
            level = sampler.levels[0] + lod
            return max(1, sampler.ws[0] >> level), max(1, sampler.hs[0] >> level)
        return impl
