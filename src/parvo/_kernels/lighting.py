"""Lighting kernels behind :mod:`parvo.shading.models` and the compiled built-in programs.

Every operation is float32, in the order the NumPy formulas of :mod:`parvo.shading.models`
write it, so a NumPy shader calling :func:`parvo.shading.lighting` and the compiled shading of
the built-in programs (:mod:`parvo._kernels.shade`) give the same bits. Points come in
structure-of-arrays buffers ((3, n) positions and normals) and are lit stage by stage, each
stage a simple loop over the points, so the long chains of square roots and divisions of many
points overlap.

Powers are ``pow`` in float64 rounded to float32: correctly rounded in practice and the same
on every CPU (NumPy's float32 ``power`` depends on the SIMD extensions it finds).

Lights come as the arrays of :class:`parvo.shading.EyeLights`; kind 0 directional, 1 point,
2 spot.

The stages that the compiled fragment stage calls for every row of fragments take their
scratch from the caller and allocate nothing, so they are compiled without Numba's reference
counting (_nrt=False): its atomic increments of every array argument on every call, from two
threads on the same arrays, cost more than a short row's lighting.
"""

import math

import numpy as np

from . import njit

_TINY = np.float32(1e-30)
_ZERO = np.float32(0.0)
_ONE = np.float32(1.0)
_TWO = np.float32(2.0)


@njit(cache=True, error_model="numpy")
def max0(x):
    """np.maximum(x, 0) for float32: NaN stays NaN."""
    return x if (x >= _ZERO or x != x) else _ZERO


# What the float64 product of n factors may be off by, relative, per factor: each of its
# n - 1 roundings is within 2^-53 and pow's within about 2^-53 too; 2^-50 leaves 8 times that.
_POW_SLACK = 2.0 ** -50


@njit(cache=True, inline="always")
def _whole(sd):
    """Whether the exponent takes the squaring shortcut: whole, 1 to 1024."""
    return 1.0 <= sd <= 1024.0 and sd == math.floor(sd)


@njit(cache=True, inline="always")
def _surely_pow(xd, y, slack):
    """float32(y) for y the squared-out power of xd, and whether it is certainly pow's rounding:
    0 < xd <= 2, y far above underflow, and y +- its error bound round to the same float32."""
    e = y * slack
    r = np.float32(y)
    ok = (0.0 < xd) & (xd <= 2.0) & (y >= 2.0 ** -1000) & (np.float32(y - e) == r) \
        & (np.float32(y + e) == r)
    return r, ok


@njit(cache=True, error_model="numpy")
def pow32(x, s):
    """max(x, 0)^s: float64 pow rounded to float32 (x^0 = 1).

    For a whole exponent 1 <= s <= 1024 and 0 < x <= 2, the power is first formed by repeated
    squaring in float64, a few multiplications instead of a call to pow. Its rounding to
    float32 is kept only when it is certain to be pow's: when every value within the error
    bound of the product rounds to the same float32 (else, about 5 times in 10^7 for shininess
    16 or 48, pow decides). Either way the result is pow's, bit for bit.
    """
    xd = np.float64(max0(x))
    sd = np.float64(s)
    if _whole(sd):
        y = 1.0
        b = xd
        k = np.int64(sd)
        while True:
            if k & 1:
                y *= b
            k >>= 1
            if k == 0:
                break
            b *= b
        r, ok = _surely_pow(xd, y, sd * _POW_SLACK)
        if ok:
            return r
    return np.float32(math.pow(xd, sd))


@njit(cache=True, error_model="numpy")
def pow_batch(count, x, s, out):
    """out[i] = pow32(x[i], s) for i < count, one exponent s for all (:func:`pow_batch_into`
    with scratch of its own)."""
    pow_batch_into(count, x, s, out, np.empty((2, count)))


@njit(cache=True, error_model="numpy", _nrt=False)
def pow_batch_into(count, x, s, out, work):
    """out[i] = pow32(x[i], s) for i < count, one exponent s for all; ``work`` (2, >= count)
    float64 scratch.

    pow32's steps, each a loop over the points so that they run as vector operations: the
    repeated squaring bit by bit of a whole exponent, then pow32's check, then pow for the
    few points it leaves (and for every point when s is not whole).
    """
    sd = np.float64(s)
    if not _whole(sd):
        for i in range(count):
            out[i] = pow32(x[i], s)
        return
    # In blocks of POW_BLOCK points, whose passes stay in the first-level cache.
    for i0 in range(0, count, POW_BLOCK):
        n = min(POW_BLOCK, count - i0)
        _whole_powers(n, x[i0:i0 + n], sd, out[i0:i0 + n], work[0, :n], work[1, :n])


# pow_batch_into takes the points this many at a time.
POW_BLOCK = 512


@njit(cache=True, error_model="numpy", inline="always")
def _whole_powers(count, x, sd, out, y, b):
    # pow_batch_into's passes for a whole exponent sd over points 0 .. count - 1.
    for i in range(count):
        y[i] = 1.0
        b[i] = np.float64(max0(x[i]))
    k = np.int64(sd)
    while True:
        if k & 1:
            for i in range(count):
                y[i] *= b[i]
        k >>= 1
        if k == 0:
            break
        for i in range(count):
            b[i] *= b[i]
    slack = sd * _POW_SLACK
    for i in range(count):
        out[i], ok = _surely_pow(np.float64(max0(x[i])), y[i], slack)
        b[i] = 0.0 if ok else 1.0
    for i in range(count):
        if b[i] != 0.0:
            out[i] = np.float32(math.pow(np.float64(max0(x[i])), sd))


@njit(cache=True, error_model="numpy", inline="always")
def _specular_power(count, T, shininess, W):
    """T[9, i] = pow32(T[8, i], shininess) for i < count (shininess (1,) or one per point);
    returns T[9]."""
    out = T[9]
    if shininess.shape[0] == 1:
        pow_batch_into(count, T[8], shininess[0], out, W)
    else:
        for i in range(count):
            out[i] = pow32(T[8, i], shininess[i])
    return out


@njit(cache=True, error_model="numpy", inline="always")
def _unit(x, y, z):
    """(v / |v|, |v|) as normalize_rows computes them: v / |v| is 0 for |v| <= 1e-30 or NaN."""
    s = x * x
    s += y * y
    s += z * z
    length = np.float32(math.sqrt(s))
    ok = length > _TINY
    return (x / length if ok else _ZERO, y / length if ok else _ZERO,
            z / length if ok else _ZERO, length)


@njit(cache=True, error_model="numpy")
def dot3(ax, ay, az, bx, by, bz):
    s = ax * bx
    s += ay * by
    s += az * bz
    return s


@njit(cache=True, error_model="numpy", nogil=True)
def pow_rows(x, s, out):
    """out[i] = pow32(x[i], s[i]) (s (1,) or like x)."""
    if s.shape[0] == 1:
        pow_batch(x.shape[0], x, s[0], out)
        return
    for i in range(x.shape[0]):
        out[i] = pow32(x[i], s[i])


@njit(cache=True, error_model="numpy", _nrt=False)
def _normalize_into(count, src, sign, dst):
    """dst[:, i] = normalize(sign * src[:, i]) for i < count (a loop that vectorizes)."""
    for i in range(count):
        dst[0, i], dst[1, i], dst[2, i], _ = _unit(sign * src[0, i], sign * src[1, i],
                                                   sign * src[2, i])


@njit(cache=True, error_model="numpy", _nrt=False)
def normalize_in_place(count, A):
    """A[:, i] = normalize(A[:, i]) for i < count: one array, so the loop vectorizes (with two
    that are the same, the compiler's overlap check sends it down its scalar path)."""
    for i in range(count):
        A[0, i], A[1, i], A[2, i], _ = _unit(A[0, i], A[1, i], A[2, i])


@njit(cache=True, error_model="numpy", _nrt=False)
def _view_vectors(count, P, local_viewer, T):
    """T[0:3] = normalize(-p) (local viewer) or (0, 0, 1)."""
    if local_viewer:
        _normalize_into(count, P, -_ONE, T[0:3])
    else:
        for i in range(count):
            T[0, i], T[1, i], T[2, i] = _ZERO, _ZERO, _ONE


@njit(cache=True, error_model="numpy", _nrt=False)
def _light_vectors(li, count, P, kind, position, to_light, spot_direction, attenuation,
                   cos_cutoff, exponent, T):
    """Light li at points 0 .. count - 1: T[3:6] = l, T[6] = falloff (as each_light)."""
    kc, kl, kq = attenuation[li, 0], attenuation[li, 1], attenuation[li, 2]
    if kind[li] == 0:
        for i in range(count):
            T[3, i], T[4, i], T[5, i] = to_light[li, 0], to_light[li, 1], to_light[li, 2]
            T[6, i] = _ONE
        return
    qx, qy, qz = position[li, 0], position[li, 1], position[li, 2]
    for i in range(count):
        T[3, i], T[4, i], T[5, i], dist = _unit(qx - P[0, i], qy - P[1, i], qz - P[2, i])
        a = kc + kl * dist + kq * dist * dist
        a = a if (a >= _TINY or a != a) else _TINY
        T[6, i] = _ONE / a
        T[7, i] = dist
    if kind[li] == 2:
        ax, ay, az = spot_direction[li, 0], spot_direction[li, 1], spot_direction[li, 2]
        for i in range(count):
            cos_axis = -dot3(T[3, i], T[4, i], T[5, i], ax, ay, az)
            if cos_axis >= cos_cutoff[li]:
                T[6, i] = T[6, i] * pow32(cos_axis, exponent[li])
            else:
                T[6, i] = T[6, i] * _ZERO
    for i in range(count):
        if not T[7, i] > _ZERO:
            T[6, i] = _ZERO


@njit(cache=True, error_model="numpy", _nrt=False)
def _start_sums(count, ambient, D, S):
    """D = ambient, S = 0: where the sums over the lights start."""
    for i in range(count):
        D[0, i], D[1, i], D[2, i] = ambient[0], ambient[1], ambient[2]
        S[0, i], S[1, i], S[2, i] = _ZERO, _ZERO, _ZERO


@njit(cache=True, error_model="numpy", _nrt=False)
def _specular_base(count, Nn, phong_model, T):
    """T[7] = n . l; T[8] = what the specular power raises: r . v (Phong) or n . h (Blinn)."""
    for i in range(count):
        T[7, i] = dot3(Nn[0, i], Nn[1, i], Nn[2, i], T[3, i], T[4, i], T[5, i])
        if phong_model:
            # r = reflect(-l, n) = i - 2 (n . i) n with i = -l.
            ix, iy, iz = -T[3, i], -T[4, i], -T[5, i]
            t = _TWO * dot3(Nn[0, i], Nn[1, i], Nn[2, i], ix, iy, iz)
            rx, ry, rz = ix - t * Nn[0, i], iy - t * Nn[1, i], iz - t * Nn[2, i]
            T[8, i] = dot3(rx, ry, rz, T[0, i], T[1, i], T[2, i])
        else:
            hx, hy, hz, _ = _unit(T[3, i] + T[0, i], T[4, i] + T[1, i], T[5, i] + T[2, i])
            T[8, i] = dot3(Nn[0, i], Nn[1, i], Nn[2, i], hx, hy, hz)


@njit(cache=True, error_model="numpy", inline="always")
def _light_terms(li, count, P, Nn, kind, position, to_light, spot_direction, color,
                 attenuation, cos_cutoff, exponent, shininess, phong_model, T, W):
    """Light li at points 0 .. count - 1: T as _light_vectors and _specular_base leave it, and
    (its colour r, g, b, the specular power at each point)."""
    _light_vectors(li, count, P, kind, position, to_light, spot_direction, attenuation,
                   cos_cutoff, exponent, T)
    _specular_base(count, Nn, phong_model, T)
    return color[li, 0], color[li, 1], color[li, 2], _specular_power(count, T, shininess, W)


@njit(cache=True, error_model="numpy", nogil=True, _nrt=False)
def light_batch(count, P, Nn, ambient, kind, position, to_light, spot_direction, color,
                attenuation, cos_cutoff, exponent, shininess, phong_model, local_viewer, D, S,
                T, W):
    """:func:`parvo.shading.lighting` at points 0 .. count - 1.

    P, Nn (3, cap) positions and normals (Nn is normalized in place); shininess (1,) or one
    per point; D, S (3, cap) get the diffuse and specular light; T (10, cap) float32 and
    W (2, cap) float64 are scratch.
    """
    normalize_in_place(count, Nn)
    _view_vectors(count, P, local_viewer, T)
    _start_sums(count, ambient, D, S)
    for li in range(kind.shape[0]):
        cr, cg, cb, power = _light_terms(li, count, P, Nn, kind, position, to_light,
                                         spot_direction, color, attenuation, cos_cutoff,
                                         exponent, shininess, phong_model, T, W)
        for i in range(count):
            k = T[6, i] * max0(T[7, i])
            D[0, i] += k * cr
            D[1, i] += k * cg
            D[2, i] += k * cb
        for i in range(count):
            spec = power[i] if T[7, i] > _ZERO else _ZERO
            k = T[6, i] * spec
            S[0, i] += k * cr
            S[1, i] += k * cg
            S[2, i] += k * cb


# light_rows works on blocks of this many points at a time.
ROWS = 1024


@njit(cache=True, error_model="numpy", nogil=True)
def light_rows(p, n, ambient, kind, position, to_light, spot_direction, color, attenuation,
               cos_cutoff, exponent, shininess, phong_model, local_viewer, D, S):
    """:func:`light_batch` for points given as rows: p, n (F, 3) positions and normals (not
    changed), shininess (1,) or (F,); D, S (F, 3) get the diffuse and specular light.

    The points go through light_batch a block of ROWS at a time, copied into its (3, ROWS)
    layout and back, so nothing of the size of F is transposed or allocated.
    """
    _light_blocks(p, n, ambient, kind, position, to_light, spot_direction, color, attenuation,
                  cos_cutoff, exponent, shininess, phong_model, local_viewer, D, S, False)


@njit(cache=True, error_model="numpy", nogil=True)
def light_planes(p, n, ambient, kind, position, to_light, spot_direction, color, attenuation,
                 cos_cutoff, exponent, shininess, phong_model, local_viewer, D, S):
    """:func:`light_rows` for points given as planes: p, n (3, F) positions and normals (the
    transposes of Fortran-ordered (F, 3) arrays; not changed); D, S (3, F) get the diffuse
    and specular light. Blocks of ROWS points are copied plane by plane."""
    _light_blocks(p, n, ambient, kind, position, to_light, spot_direction, color, attenuation,
                  cos_cutoff, exponent, shininess, phong_model, local_viewer, D, S, True)


@njit(cache=True, error_model="numpy", inline="always")
def _light_blocks(p, n, ambient, kind, position, to_light, spot_direction, color, attenuation,
                  cos_cutoff, exponent, shininess, phong_model, local_viewer, D, S, planes):
    # light_rows (p, n, D, S (F, 3)) and light_planes (``planes``: (3, F)).
    F = p.shape[1] if planes else p.shape[0]
    B = max(min(F, ROWS), 1)
    P, N = np.empty((3, B), np.float32), np.empty((3, B), np.float32)
    Db, Sb = np.empty((3, B), np.float32), np.empty((3, B), np.float32)
    T, W = np.empty((10, B), np.float32), np.empty((2, B))
    for f0 in range(0, F, B):
        count = min(B, F - f0)
        if planes:
            for c in range(3):
                P[c, :count] = p[c, f0:f0 + count]
                N[c, :count] = n[c, f0:f0 + count]
        else:
            _rows_to_planes(p[f0:f0 + count], P)
            _rows_to_planes(n[f0:f0 + count], N)
        sb = shininess if shininess.shape[0] == 1 else shininess[f0:f0 + count]
        light_batch(count, P, N, ambient, kind, position, to_light, spot_direction, color,
                    attenuation, cos_cutoff, exponent, sb, phong_model, local_viewer, Db, Sb,
                    T, W)
        if planes:
            for c in range(3):
                D[c, f0:f0 + count] = Db[c, :count]
                S[c, f0:f0 + count] = Sb[c, :count]
        else:
            _planes_to_rows(Db, D[f0:f0 + count])
            _planes_to_rows(Sb, S[f0:f0 + count])


@njit(cache=True, inline="always")
def _rows_to_planes(rows, planes):
    """planes[c, i] = rows[i, c] for the rows of (n, 3) ``rows``. Each plane is taken as a 1-D
    array and the rows as a slice, which the compiler turns into a far faster loop than
    indexing the 2-D arrays with offsets."""
    a, b, c = planes[0], planes[1], planes[2]
    for i in range(rows.shape[0]):
        a[i], b[i], c[i] = rows[i, 0], rows[i, 1], rows[i, 2]


@njit(cache=True, inline="always")
def _planes_to_rows(planes, rows):
    """rows[i, c] = planes[c, i] for the rows of (n, 3) ``rows`` (as :func:`_rows_to_planes`)."""
    a, b, c = planes[0], planes[1], planes[2]
    for i in range(rows.shape[0]):
        rows[i, 0], rows[i, 1], rows[i, 2] = a[i], b[i], c[i]


@njit(cache=True, error_model="numpy", nogil=True, _nrt=False)
def toon_batch(count, P, Nn, ambient, kind, position, to_light, spot_direction, color,
               attenuation, cos_cutoff, exponent, shininess, phong_model, local_viewer, bands,
               threshold, D, S, T, W):
    """toon_fragment's light for points 0 .. count - 1 (Nn: the facing normal, unit length).

    Each light's falloff x max(n . l, 0) quantised to min(floor(d B), B - 1) / (B - 1) in D;
    S gets the light's colour where n . l > 0 and falloff x specular > ``threshold``
    (float32). Operations in float32 as the NumPy shader's.
    """
    _view_vectors(count, P, local_viewer, T)
    top = np.float32(bands - 1)
    fb = np.float32(bands)
    _start_sums(count, ambient, D, S)
    for li in range(kind.shape[0]):
        cr, cg, cb, power = _light_terms(li, count, P, Nn, kind, position, to_light,
                                         spot_direction, color, attenuation, cos_cutoff,
                                         exponent, shininess, phong_model, T, W)
        for i in range(count):
            x = (T[6, i] * max0(T[7, i])) * fb
            if x != x:
                band = x  # NaN stays NaN through floor and minimum
            elif x >= top:
                band = top  # also +inf
            else:
                band = np.float32(math.floor(x))  # -inf cannot occur: x >= 0 or NaN
            band = band / top
            D[0, i] += band * cr
            D[1, i] += band * cg
            D[2, i] += band * cb
            on = False
            if T[7, i] > _ZERO:
                on = T[6, i] * power[i] > threshold
            k = _ONE if on else _ZERO
            S[0, i] += k * cr
            S[1, i] += k * cg
            S[2, i] += k * cb


@njit(cache=True, error_model="numpy", nogil=True, _nrt=False)
def gooch_batch(count, P, Nn, B, kind, position, to_light, spot_direction, color, attenuation,
                cos_cutoff, exponent, shininess, phong_model, local_viewer, cool, warm, alpha,
                beta, specular, D, S, T, W):
    """gooch_fragment for points 0 .. count - 1 (Nn: the facing normal, unit length; B the
    base colour): D gets the tone t k_warm + (1 - t) k_cool, S the highlight
    (specular x colour) x s.

    The key light is the first non-ambient one (a headlight (0, 0, 1) of colour 1 without);
    ``cool`` = (0, 0, b), ``warm`` = (y, y, 0), ``alpha``, ``beta``: float32.
    """
    _view_vectors(count, P, local_viewer, T)
    if kind.shape[0] > 0:
        _light_vectors(0, count, P, kind, position, to_light, spot_direction, attenuation,
                       cos_cutoff, exponent, T)
        cr, cg, cb = color[0, 0], color[0, 1], color[0, 2]
    else:
        for i in range(count):
            T[3, i], T[4, i], T[5, i] = _ZERO, _ZERO, _ONE
        cr, cg, cb = _ONE, _ONE, _ONE
    _specular_base(count, Nn, phong_model, T)
    half = np.float32(2.0)
    power = _specular_power(count, T, shininess, W)
    for i in range(count):
        t = (_ONE + T[7, i]) / half
        u = _ONE - t
        for c in range(3):
            k_cool = cool[c] + alpha * B[c, i]
            k_warm = warm[c] + beta * B[c, i]
            D[c, i] = t * k_warm + u * k_cool
        s = power[i] if T[7, i] > _ZERO else _ZERO
        S[0, i] = (specular[0] * cr) * s
        S[1, i] = (specular[1] * cg) * s
        S[2, i] = (specular[2] * cb) * s
