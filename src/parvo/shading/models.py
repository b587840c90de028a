"""Lighting models: the functions a NumPy shader calls, on arrays of eye-space vectors.

Every vector argument is ``(F, 3)`` (one row per vertex or fragment) or ``(3,)`` (the same for
all), in eye space: the eye at the origin, looking down -z. Results are ``(F,)`` terms or
``(F, 3)`` colours, float32. The formulas are those of SPEC.md, Shading:

    lambert(n, l)                   max(n . l, 0)
    phong(n, l, v, s)               max(r . v, 0)^s,  r = reflect(-l, n)        (Phong 1975)
    blinn_phong(n, l, v, s)         max(n . h, 0)^s,  h = normalize(l + v)      (Blinn 1977)
    shade(lights, p, n, ...)        emission + k_d (ambient + sum_i c_i f_i max(n . l_i, 0))
                                             + k_s sum_i c_i f_i [n . l_i > 0] spec_i

with ``c_i`` a light's colour times intensity and ``f_i`` its attenuation times spot factor
(:func:`each_light`). The specular term is counted only where the light is in front of the
surface (n . l > 0), as GL's fixed-function lighting does (OpenGL 2.1, §2.14.1), so no highlight
appears on the dark side of a thin surface. ``n``, ``l`` and ``v`` must be unit vectors; use
:func:`normalize`, which maps a zero vector to zero instead of NaN (a zero normal then gets the
ambient term only).

:func:`normalize`, :func:`dot`, :func:`reflect`, :func:`lambert`, :func:`phong`,
:func:`blinn_phong`, :func:`lighting` and :func:`shade` also work inside a fragment shader
compiled by Numba (:mod:`parvo.jit`, where ``lights`` is an EyeLights uniform), with the
same results.
"""

import numpy as np
from numba.core import types
from numba.extending import overload

from .._kernels import njit
from .._kernels.lighting import light_planes, light_rows, max0, pow32, pow_batch, pow_rows
from .._kernels.vector import dot_rows, normalize_rows

from ..errors import ShapeError, StateError
from ..program import is_planar
from .lights import DIRECTIONAL, SPOT, EyeLights, LightArrays

__all__ = ["normalize", "dot", "reflect", "lambert", "phong", "blinn_phong", "SPECULAR_MODELS",
           "each_light", "lighting", "shade"]

#: The specular models :func:`lighting` and :func:`shade` accept.
SPECULAR_MODELS = ("blinn_phong", "phong")

_TINY = np.float32(1e-30)


def normalize(v):
    """``v / |v|`` row by row; rows of length 0 (or NaN) stay 0 rather than becoming NaN.

    Parameters
    ----------
    v : (F, k) or (k,) array

    Returns
    -------
    same shape, float32 (in the order of ``v``: C, or Fortran for a planar ``v``)
    """
    v = np.asarray(v, np.float32)
    if v.ndim == 2 and v.shape[0] > 0:
        # One compiled pass (parvo._kernels.vector), the same arithmetic as below; in the
        # order of v, C or Fortran (a program of order "F").
        if is_planar(v):
            out = np.empty(v.shape, np.float32, order="F")
            normalize_rows(v, out)
        else:
            out = np.empty(v.shape, np.float32)
            normalize_rows(np.ascontiguousarray(v), out)
        return out
    length = np.sqrt((v * v).sum(axis=-1, keepdims=True))
    ok = length > _TINY
    return np.where(ok, v / np.where(ok, length, 1.0), 0.0).astype(np.float32)


def dot(a, b):
    """Row-wise dot product: ``(F, k), (F, k) -> (F,)`` (either may be one ``(k,)`` row)."""
    a = np.asarray(a, np.float32)
    b = np.asarray(b, np.float32)
    if a.ndim == 2 and a.shape == b.shape and a.shape[0] > 0:
        out = np.empty(a.shape[0], np.float32)
        if is_planar(a):
            dot_rows(a, np.asfortranarray(b), out)
        else:
            dot_rows(np.ascontiguousarray(a), np.ascontiguousarray(b), out)
        return out
    return (a * b).sum(axis=-1)


def reflect(i, n):
    """GLSL ``reflect``: ``i - 2 (n . i) n``, the mirror image of ``i`` about the plane of ``n``.

    ``n`` must be a unit vector. ``reflect(-l, n)`` is the direction light from ``l`` leaves in.
    """
    i = np.asarray(i, np.float32)
    n = np.asarray(n, np.float32)
    return i - 2.0 * dot(n, i)[..., None] * n


def lambert(n, l):
    """Lambert's diffuse term ``max(n . l, 0)``: (F,)."""
    return np.maximum(dot(n, l), 0.0)


def _power(x, shininess):
    # max(x, 0)^s; x^0 = 1, as the fixed-function pipeline has it. Compiled: pow in float64
    # rounded to float32, the same on every CPU (parvo._kernels.lighting).
    x = np.asarray(x, np.float32)
    s = np.asarray(shininess, np.float32)
    shape = np.broadcast_shapes(x.shape, s.shape)
    x = np.ascontiguousarray(np.broadcast_to(x, shape)).reshape(-1)
    if s.size == 1:
        s = s.reshape(-1)
    else:
        s = np.ascontiguousarray(np.broadcast_to(s, shape)).reshape(-1)
    out = np.empty(x.shape, np.float32)
    pow_rows(x, s, out)
    return out.reshape(shape)


def phong(n, l, v, shininess):
    """Phong's specular term ``max(r . v, 0)^shininess`` with ``r = reflect(-l, n)``: (F,).

    Parameters
    ----------
    n, l, v : (F, 3) or (3,) unit vectors
        Normal, direction to the light, direction to the eye.
    shininess : float or (F,)
    """
    r = reflect(-np.asarray(l, np.float32), n)
    return _power(dot(r, v), shininess)


def blinn_phong(n, l, v, shininess):
    """Blinn's specular term ``max(n . h, 0)^shininess`` with the halfway vector
    ``h = normalize(l + v)``: (F,)."""
    h = normalize(np.asarray(l, np.float32) + np.asarray(v, np.float32))
    return _power(dot(n, h), shininess)


_SPECULAR = {"blinn_phong": blinn_phong, "phong": phong}


def _check_lights(lights):
    if not isinstance(lights, EyeLights):
        raise ShapeError(
            "lights must be eye-space EyeLights, made by parvo.shading.pack_lights(lights, view) "
            f"(or parvo.shading.uniforms), got {type(lights).__name__}")


def _rows(name, a):
    a = np.asarray(a, np.float32)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ShapeError(f"{name} must be an (F, 3) array of eye-space vectors, got shape "
                         f"{a.shape}")
    return a


def each_light(lights, position):
    """The light arriving at eye-space points, light by light (ambient lights excluded).

    Yields, for each non-ambient light of ``lights`` (an :class:`EyeLights`), a tuple
    ``(l, falloff, color)``: ``l`` (F, 3) the unit vectors from the points towards the light,
    ``falloff`` (F,) its attenuation times spot factor, ``color`` (3,) its colour times intensity.

    Attenuation is GL's ``1 / (kc + kl d + kq d^2)``; the spot factor is
    ``max(-l . s, 0)^exponent`` inside the cone ``-l . s >= cos(cutoff)`` and 0 outside
    (OpenGL 2.1, §2.14.1). A point exactly at a light gets no light from it (``l`` = 0).
    """
    _check_lights(lights)
    p = _rows("position", position)
    for i in range(len(lights)):
        if lights.kind[i] == DIRECTIONAL:
            l = np.broadcast_to(lights.to_light[i], p.shape)
            falloff = np.ones(len(p), np.float32)
        else:
            to_light = lights.position[i] - p
            d = np.sqrt((to_light * to_light).sum(-1))
            l = normalize(to_light)
            kc, kl, kq = lights.attenuation[i]
            falloff = 1.0 / np.maximum(kc + kl * d + kq * d * d, _TINY)
            if lights.kind[i] == SPOT:
                cos_axis = -dot(l, lights.spot_direction[i])
                inside = cos_axis >= lights.cos_cutoff[i]
                falloff = falloff * np.where(inside, _power(cos_axis, lights.exponent[i]), 0.0)
            falloff = np.where(d > 0, falloff, 0.0).astype(np.float32)
        yield l, falloff, lights.color[i]


def _specular_model(name):
    if name not in _SPECULAR:
        raise StateError(f"specular_model {name!r} is not accepted; use one of {SPECULAR_MODELS}")
    return _SPECULAR[name]


def lighting(lights, position, normal, shininess=32.0, specular_model="blinn_phong",
             local_viewer=True):
    """The light reflected at eye-space points, before the material's colours multiply it.

    Parameters
    ----------
    lights : EyeLights
    position : (F, 3) eye-space points
    normal : (F, 3) eye-space normals, any length (normalized here; zero stays zero)
    shininess : float or (F,)
    specular_model : "blinn_phong" (default) or "phong"
    local_viewer : bool
        View vectors towards the eye at the origin (perspective), or all (0, 0, 1)
        (GL_LIGHT_MODEL_LOCAL_VIEWER false; right for orthographic views).

    Returns
    -------
    Both Fortran-ordered for Fortran-ordered positions (as a program of order "F" gives them).

    diffuse : (F, 3) float32
        ``ambient + sum_i c_i f_i max(n . l_i, 0)``, to multiply by the base colour.
    specular : (F, 3) float32
        ``sum_i c_i f_i [n . l_i > 0] spec_i``, to multiply by the specular colour.
    """
    _check_lights(lights)
    _specular_model(specular_model)
    p = _rows("position", position)
    n = _rows("normal", normal)
    if len(n) != len(p):
        raise ShapeError(f"position and normal must have the same rows, got {len(p)} and "
                         f"{len(n)}")
    s = np.asarray(shininess, np.float32)
    if s.ndim == 0:
        s = s.reshape(1)
    elif s.shape != (len(p),):
        raise ShapeError(f"shininess must be a number or an ({len(p)},) array, got shape "
                         f"{s.shape}")
    # Compiled (parvo._kernels.lighting): normalize n, then for each light l, its falloff f,
    # n . l and the specular term, summed as written above, stage by stage over the points.
    F = len(p)
    phong, local = specular_model == "phong", bool(local_viewer)
    if is_planar(p):
        # In the order of the positions: Fortran (a program of order "F"), read and written
        # as planes.
        D, S = np.empty((F, 3), np.float32, "F"), np.empty((F, 3), np.float32, "F")
        light_planes(p.T, np.asfortranarray(n).T, *light_arrays(lights),
                     np.ascontiguousarray(s), phong, local, D.T, S.T)
        return D, S
    D, S = np.empty((F, 3), np.float32), np.empty((F, 3), np.float32)
    light_rows(p, n, *light_arrays(lights), np.ascontiguousarray(s), phong, local, D, S)
    return D, S


def light_arrays(lights):
    """The arrays of an :class:`EyeLights` in the order the lighting kernels take them."""
    return (lights.ambient, lights.kind, lights.position, lights.to_light,
            lights.spot_direction, lights.color, lights.attenuation, lights.cos_cutoff,
            lights.exponent)


def shade(lights, position, normal, base_color=(0.8, 0.8, 0.8), specular=(0.5, 0.5, 0.5),
          shininess=32.0, emission=(0.0, 0.0, 0.0), specular_model="blinn_phong",
          local_viewer=True):
    """Ambient + diffuse + specular from every light: the colour of eye-space points.

    ``emission + base_color * diffuse + specular * specular_light`` with
    ``(diffuse, specular_light) = lighting(...)``; see the module docstring for the sum.

    Parameters
    ----------
    lights : EyeLights
    position, normal : (F, 3)
    base_color, specular, emission : (3,) or (F, 3)
        Material colours (already sampled, if they come from textures). ``base_color`` is both
        the diffuse and the ambient reflectance.
    shininess : float or (F,)
    specular_model, local_viewer
        As for :func:`lighting`.

    Returns
    -------
    (F, 3) float32 linear RGB, not clamped
    """
    diffuse, spec = lighting(lights, position, normal, shininess, specular_model, local_viewer)
    rgb = np.asarray(emission, np.float32) + np.asarray(base_color, np.float32)[..., :3] * diffuse
    return (rgb + np.asarray(specular, np.float32) * spec).astype(np.float32)


# The same functions inside a fragment shader compiled by Numba (see :mod:`parvo.jit`), on
# (F, k) arrays and (k,) vectors as above: the same kernels and float32 operations, so the
# same bits. Vectors of length F and 1 broadcast against each other as in NumPy.

def _array(a):
    return isinstance(a, types.Array) and a.ndim in (1, 2) and isinstance(a.dtype, types.Float)


def _rows2d(a):
    """a as C-contiguous float32 rows: (F, k) stays (a copy if it is not), (k,) becomes
    (1, k)."""


@overload(_rows2d)
def _rows2d_typer(a):
    if a.dtype == types.float32 and a.layout == "C":
        if a.ndim == 2:
            return lambda a: a
        return lambda a: a.reshape(1, a.shape[0])
    return lambda a: np.ascontiguousarray(a).astype(np.float32).reshape(-1, a.shape[-1])


@njit(cache=True, nogil=True)
def _pair_rows(a, b):
    na, nb = a.shape[0], b.shape[0]
    if a.shape[1] != b.shape[1] or (na != nb and na != 1 and nb != 1):
        raise ValueError("shading functions: the rows of the two arguments do not broadcast "
                         "((F, k) with (F, k), (1, k) or (k,))")
    return max(na, nb)


@njit(cache=True, nogil=True)
def _dot2d(a, b):
    n = _pair_rows(a, b)
    out = np.empty(n, np.float32)
    if a.shape[0] == b.shape[0]:
        dot_rows(a, b, out)
        return out
    for i in range(n):
        ia, ib = min(i, a.shape[0] - 1), min(i, b.shape[0] - 1)
        s = np.float32(0.0)
        for j in range(a.shape[1]):
            s += a[ia, j] * b[ib, j]
        out[i] = s
    return out


@njit(cache=True, nogil=True)
def _normalize2d(v):
    out = np.empty(v.shape, np.float32)
    normalize_rows(v, out)
    return out


@njit(cache=True, nogil=True)
def _add2d(a, b):
    n = _pair_rows(a, b)
    out = np.empty((n, a.shape[1]), np.float32)
    for i in range(n):
        ia, ib = min(i, a.shape[0] - 1), min(i, b.shape[0] - 1)
        for j in range(a.shape[1]):
            out[i, j] = a[ia, j] + b[ib, j]
    return out


@njit(cache=True, nogil=True)
def _reflect2d(i, n):
    # i - 2 (n . i) n, each step in float32 as NumPy rounds it.
    d = _dot2d(n, i)
    rows = _pair_rows(i, n)
    out = np.empty((rows, i.shape[1]), np.float32)
    two = np.float32(2.0)
    for r in range(rows):
        ii, jn = min(r, i.shape[0] - 1), min(r, n.shape[0] - 1)
        t = two * d[r]
        for j in range(i.shape[1]):
            out[r, j] = i[ii, j] - t * n[jn, j]
    return out


@njit(cache=True, nogil=True)
def _lambert1d(x):
    out = np.empty(x.shape[0], np.float32)
    for i in range(x.shape[0]):
        out[i] = max0(x[i])
    return out


def _power_jit(x, shininess):
    """max(x, 0)^shininess for (F,) float32 x; a number or an (F,) / (1,) array."""


@overload(_power_jit)
def _power_jit_typer(x, shininess):
    if isinstance(shininess, types.Number):
        def one(x, shininess):
            out = np.empty(x.shape[0], np.float32)
            pow_batch(x.shape[0], x, np.float32(shininess), out)
            return out
        return one
    if isinstance(shininess, types.Array) and shininess.ndim == 1:
        def each(x, shininess):
            s = shininess.astype(np.float32)
            if s.shape[0] == 1:
                return _power_jit(x, s[0])
            if s.shape[0] != x.shape[0]:
                raise ValueError("shininess must be a number or an (F,) array")
            out = np.empty(x.shape[0], np.float32)
            for i in range(x.shape[0]):
                out[i] = pow32(x[i], s[i])
            return out
        return each
    return None


def _shape_back(*args):
    """How to give a result of rows back: as rows if any argument has rows, else as the one
    vector (a row) or number (a dot product) the NumPy function gives."""
    return any(a.ndim == 2 for a in args)


@overload(normalize)
def _normalize_jit(v):
    if not _array(v):
        return None
    if v.ndim == 2:
        return lambda v: _normalize2d(_rows2d(v))
    return lambda v: _normalize2d(_rows2d(v))[0]


@njit(cache=True, nogil=True)
def _dot_rows(a, b):
    return _dot2d(_rows2d(a), _rows2d(b))


@njit(cache=True, nogil=True)
def _reflect_rows(a, b):
    return _reflect2d(_rows2d(a), _rows2d(b))


@njit(cache=True, nogil=True)
def _lambert_rows(a, b):
    return _lambert1d(_dot2d(_rows2d(a), _rows2d(b)))


def _two_vectors_jit(rows):
    def typer(a, b):
        if not (_array(a) and _array(b)):
            return None
        if _shape_back(a, b):
            return lambda a, b: rows(a, b)
        return lambda a, b: rows(a, b)[0]
    return typer


overload(dot)(_two_vectors_jit(_dot_rows))
overload(reflect)(_two_vectors_jit(_reflect_rows))
overload(lambert)(_two_vectors_jit(_lambert_rows))


@njit(cache=True, nogil=True)
def _blinn_phong_rows(n, l, v, shininess):
    h = _normalize2d(_add2d(_rows2d(l), _rows2d(v)))
    return _power_jit(_dot2d(_rows2d(n), h), shininess)


@njit(cache=True, nogil=True)
def _phong_rows(n, l, v, shininess):
    r = _reflect2d(-_rows2d(l), _rows2d(n))
    return _power_jit(_dot2d(r, _rows2d(v)), shininess)


def _specular_jit(rows):
    def typer(n, l, v, shininess):
        if not (_array(n) and _array(l) and _array(v)):
            return None
        if _shape_back(n, l, v):
            return lambda n, l, v, shininess: rows(n, l, v, shininess)
        return lambda n, l, v, shininess: rows(n, l, v, shininess)[0]
    return typer


overload(blinn_phong)(_specular_jit(_blinn_phong_rows))
overload(phong)(_specular_jit(_phong_rows))


def _is_lights(t):
    return isinstance(t, types.BaseNamedTuple) and t.instance_class is LightArrays


def _rows_array(a):
    return _array(a) and a.ndim == 2


def _colour_rows(c):
    """A colour argument as float32 rows: an (F, k) or (k,) array, or a tuple of numbers."""


@overload(_colour_rows)
def _colour_rows_typer(c):
    if _array(c):
        return lambda c: _rows2d(c)
    if isinstance(c, types.UniTuple) and isinstance(c.dtype, types.Number):
        return lambda c: np.array(c, np.float32).reshape(1, len(c))
    return None


def _shininess_rows(s, n):
    """shininess as float32 (1,) (a number) or (n,) (one per point)."""


@overload(_shininess_rows)
def _shininess_rows_typer(s, n):
    if isinstance(s, types.Number):
        return lambda s, n: np.full(1, np.float32(s))
    if isinstance(s, types.Array) and s.ndim == 1:
        def each(s, n):
            if s.shape[0] != n:
                raise ValueError("shininess must be a number or an (F,) array")
            return s.astype(np.float32)
        return each
    return None


@njit(cache=True, nogil=True)
def _specular_is_phong(specular_model):
    if specular_model != "blinn_phong" and specular_model != "phong":
        raise ValueError("specular_model must be 'blinn_phong' or 'phong'")
    return specular_model == "phong"


@njit(cache=True, nogil=True)
def _lighting_rows(lights, position, normal, shininess, phong, local_viewer):
    # ``phong`` and ``local_viewer`` as plain bools, not the literals of a shader's default
    # arguments: one compiled function however a shader passes them.
    p, n = _rows2d(position), _rows2d(normal)
    if p.shape[1] != 3 or n.shape[1] != 3 or p.shape[0] != n.shape[0]:
        raise ValueError("position and normal must be (F, 3) arrays with the same rows")
    F = p.shape[0]
    s = _shininess_rows(shininess, F)
    # As lighting() above.
    D, S = np.empty((F, 3), np.float32), np.empty((F, 3), np.float32)
    light_rows(p, n, lights.ambient, lights.kind, lights.position, lights.to_light,
               lights.spot_direction, lights.color, lights.attenuation, lights.cos_cutoff,
               lights.exponent, s, phong, local_viewer, D, S)
    return D, S


@overload(lighting)
def _lighting_jit(lights, position, normal, shininess=32.0, specular_model="blinn_phong",
                  local_viewer=True):
    if not (_is_lights(lights) and _rows_array(position) and _rows_array(normal)):
        return None

    def impl(lights, position, normal, shininess=32.0, specular_model="blinn_phong",
             local_viewer=True):
        return _lighting_rows(lights, position, normal, shininess,
                              _specular_is_phong(specular_model), bool(local_viewer))
    return impl


@njit(cache=True, nogil=True)
def _shade_rows(d, s, base, specular, emission):
    # emission + base * diffuse, then + specular * specular light, in float32 as shade().
    F = d.shape[0]
    for c in (base, specular, emission):
        if (c.shape[0] != F and c.shape[0] != 1) or c.shape[1] < 3:
            raise ValueError("shade: colours must be (3,), (4,), (F, 3) or (F, 4)")
    out = np.empty((F, 3), np.float32)
    for i in range(F):
        ib, isp, ie = min(i, base.shape[0] - 1), min(i, specular.shape[0] - 1), \
            min(i, emission.shape[0] - 1)
        for c in range(3):
            out[i, c] = (emission[ie, c] + base[ib, c] * d[i, c]) + specular[isp, c] * s[i, c]
    return out


@overload(shade)
def _shade_jit(lights, position, normal, base_color=(0.8, 0.8, 0.8), specular=(0.5, 0.5, 0.5),
               shininess=32.0, emission=(0.0, 0.0, 0.0), specular_model="blinn_phong",
               local_viewer=True):
    if not (_is_lights(lights) and _rows_array(position) and _rows_array(normal)):
        return None

    def impl(lights, position, normal, base_color=(0.8, 0.8, 0.8), specular=(0.5, 0.5, 0.5),
             shininess=32.0, emission=(0.0, 0.0, 0.0), specular_model="blinn_phong",
             local_viewer=True):
        d, s = _lighting_rows(lights, position, normal, shininess,
                              _specular_is_phong(specular_model), bool(local_viewer))
        return _shade_rows(d, s, _colour_rows(base_color), _colour_rows(specular),
                           _colour_rows(emission))
    return impl
