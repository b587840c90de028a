"""Lighting kernels behind :mod:`parvo.shading.models`: one fragment (or vertex) at a time.

Every operation is float32, in the order the NumPy formulas of :mod:`parvo.shading.models`
write it, so a NumPy shader calling :func:`parvo.shading.lighting` and the compiled shading of
the built-in programs (:mod:`parvo._kernels.shade`) give the same bits.

Powers are ``pow`` in float64 rounded to float32: correctly rounded in practice and the same
on every CPU (NumPy's float32 ``power`` depends on the SIMD extensions it finds).

Lights come as the arrays of :class:`parvo.shading.EyeLights`; kind 0 directional, 1 point,
2 spot.
"""

import math

import numpy as np
from numba import njit

_TINY = np.float32(1e-30)
_ZERO = np.float32(0.0)
_ONE = np.float32(1.0)
_TWO = np.float32(2.0)


@njit(cache=True, error_model="numpy")
def max0(x):
    """np.maximum(x, 0) for float32: NaN stays NaN."""
    return x if (x >= _ZERO or x != x) else _ZERO


@njit(cache=True, error_model="numpy")
def pow32(x, s):
    """max(x, 0)^s: float64 pow rounded to float32 (x^0 = 1)."""
    return np.float32(math.pow(np.float64(max0(x)), np.float64(s)))


@njit(cache=True, error_model="numpy")
def normalize3(x, y, z):
    """v / |v| as normalize_rows computes it; 0 for |v| <= 1e-30 or NaN."""
    s = x * x
    s += y * y
    s += z * z
    length = np.float32(math.sqrt(s))
    if length > _TINY:
        return x / length, y / length, z / length
    return _ZERO, _ZERO, _ZERO


@njit(cache=True, error_model="numpy")
def dot3(ax, ay, az, bx, by, bz):
    s = ax * bx
    s += ay * by
    s += az * bz
    return s


@njit(cache=True, error_model="numpy", inline="always")
def light_point(px, py, pz, nx, ny, nz, ambient, kind, position, to_light, spot_direction,
                color, attenuation, cos_cutoff, exponent, shininess, phong_model, local_viewer,
                out):
    """:func:`parvo.shading.lighting` at one point: out[0:3] diffuse, out[3:6] specular.

    ``(px, py, pz)`` eye-space position, ``(nx, ny, nz)`` normal (normalized here), float32.
    """
    nx, ny, nz = normalize3(nx, ny, nz)
    if local_viewer:
        vx, vy, vz = normalize3(-px, -py, -pz)
    else:
        vx, vy, vz = _ZERO, _ZERO, _ONE
    d0, d1, d2 = ambient[0], ambient[1], ambient[2]
    s0, s1, s2 = _ZERO, _ZERO, _ZERO
    for i in range(kind.shape[0]):
        if kind[i] == 0:
            lx, ly, lz = to_light[i, 0], to_light[i, 1], to_light[i, 2]
            falloff = _ONE
        else:
            tx = position[i, 0] - px
            ty = position[i, 1] - py
            tz = position[i, 2] - pz
            dist = np.float32(math.sqrt(dot3(tx, ty, tz, tx, ty, tz)))
            lx, ly, lz = normalize3(tx, ty, tz)
            a = attenuation[i, 0] + attenuation[i, 1] * dist + attenuation[i, 2] * dist * dist
            if not (a >= _TINY or a != a):
                a = _TINY
            falloff = _ONE / a
            if kind[i] == 2:
                cos_axis = -dot3(lx, ly, lz, spot_direction[i, 0], spot_direction[i, 1],
                                 spot_direction[i, 2])
                if cos_axis >= cos_cutoff[i]:
                    falloff = falloff * pow32(cos_axis, exponent[i])
                else:
                    falloff = falloff * _ZERO
            if not dist > _ZERO:
                falloff = _ZERO
        n_dot_l = dot3(nx, ny, nz, lx, ly, lz)
        k = falloff * max0(n_dot_l)
        d0 += k * color[i, 0]
        d1 += k * color[i, 1]
        d2 += k * color[i, 2]
        spec = _ZERO
        if n_dot_l > _ZERO:
            if phong_model:
                # r = reflect(-l, n) = i - 2 (n . i) n with i = -l.
                ix, iy, iz = -lx, -ly, -lz
                t = _TWO * dot3(nx, ny, nz, ix, iy, iz)
                rx, ry, rz = ix - t * nx, iy - t * ny, iz - t * nz
                spec = pow32(dot3(rx, ry, rz, vx, vy, vz), shininess)
            else:
                hx, hy, hz = normalize3(lx + vx, ly + vy, lz + vz)
                spec = pow32(dot3(nx, ny, nz, hx, hy, hz), shininess)
        k = falloff * spec
        s0 += k * color[i, 0]
        s1 += k * color[i, 1]
        s2 += k * color[i, 2]
    out[0], out[1], out[2] = d0, d1, d2
    out[3], out[4], out[5] = s0, s1, s2


@njit(cache=True, error_model="numpy")
def lighting_rows(p, n, ambient, kind, position, to_light, spot_direction, color, attenuation,
                  cos_cutoff, exponent, shininess, phong_model, local_viewer, diffuse, specular):
    """:func:`light_point` for every row: p, n (F, 3) float32; shininess (1,) or (F,)."""
    out = np.empty(6, np.float32)
    per_row = shininess.shape[0] > 1
    for f in range(p.shape[0]):
        light_point(p[f, 0], p[f, 1], p[f, 2], n[f, 0], n[f, 1], n[f, 2], ambient, kind,
                    position, to_light, spot_direction, color, attenuation, cos_cutoff, exponent,
                    shininess[f] if per_row else shininess[0], phong_model, local_viewer, out)
        for c in range(3):
            diffuse[f, c] = out[c]
            specular[f, c] = out[3 + c]


@njit(cache=True, error_model="numpy")
def pow_rows(x, s, out):
    """out[i] = pow32(x[i], s[i]) (s (1,) or like x)."""
    per_row = s.shape[0] > 1
    for i in range(x.shape[0]):
        out[i] = pow32(x[i], s[i] if per_row else s[0])
