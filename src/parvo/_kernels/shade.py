"""Compiled fragment stage of the built-in Phong program, fused with interpolation and writes.

For an opaque draw, after visibility is resolved, one pass over the visibility buffer does
what the NumPy path does in several: form each 2x2 quad (as :func:`raster.visible_quads`),
interpolate its varyings (as :func:`interp.interpolate_quads`), sample the base colour
(:func:`sampling.sample_fragment`, the quad's level of detail from its lower-left pixel),
light it (:func:`lighting.light_point`) and write the covered pixels (as
:func:`ops.write_visible`). Every step calls the same functions or repeats the same float32
and float64 expressions as the NumPy path, so the two give the same bits; a test checks it.

Only what a fragment needs is computed: texture coordinates at the three pixels the level of
detail uses and at covered ones, positions and normals at covered ones.
"""

import numpy as np
from numba import njit, prange

from .lighting import light_point, normalize3
from .ops import _clamp01
from .raster import barycentrics
from .sampling import footprint_lod, sample_fragment

# Rows of 2x2 blocks are dealt to LANES lanes in turn, so every thread gets rows from the
# whole height of the image (the costly ones are rarely spread evenly).
LANES = 64


@njit(cache=True, inline="always")
def _smooth(var, v0, v1, v2, p0, p1, p2, c):
    # interpolate_quads' expression: float64 weights, float32 result.
    return np.float32(p0 * var[v0, c] + p1 * var[v1, c] + p2 * var[v2, c])


@njit(cache=True, parallel=True)
def shade_phong(vis, IW, vid, bary, front, var, cols, textured, tdata, toffs, tws, ths, tlevels,
                tcodes, tparams, tborder, base_color, specular, emission, ambient, kind,
                position, to_light, spot_direction, lcolor, attenuation, cos_cutoff, exponent,
                shininess, phong_model, local_viewer, two_sided, color, cmask, counts):
    """Shade every visible pixel of ``vis`` (H, W) with the Phong program into ``color``.

    ``cols`` = (eye_position, eye_normal, uv) column starts in ``var``; the base colour is the
    texture ``tdata...`` when ``textured``, else ``base_color`` (4,); ``specular``,
    ``emission`` (3,) constants. ``counts`` (LANES, 2) gets the quads and fragments shaded.
    """
    H, W = vis.shape
    nby = (H + 1) // 2
    for lane in prange(LANES):
        ids = np.empty(4, np.int64)
        st = np.empty((4, 2))
        pw = np.empty((4, 3))
        light = np.empty(6, np.float32)
        nq = 0
        nf = 0
        for by in range(lane, nby, LANES):
            q, f = _phong_row(by, vis, IW, vid, bary, front, var, cols, textured, tdata, toffs,
                              tws, ths, tlevels, tcodes, tparams, tborder, base_color, specular,
                              emission, ambient, kind, position, to_light, spot_direction, lcolor,
                              attenuation, cos_cutoff, exponent, shininess, phong_model,
                              local_viewer, two_sided, color, cmask, ids, st, pw, light)
            nq += q
            nf += f
        counts[lane, 0] = nq
        counts[lane, 1] = nf


@njit(cache=True, error_model="numpy", _nrt=False)
def _phong_row(by, vis, IW, vid, bary, front, var, cols, textured, tdata, toffs, tws, ths,
               tlevels, tcodes, tparams, tborder, base_color, specular, emission, ambient, kind,
               position, to_light, spot_direction, lcolor, attenuation, cos_cutoff, exponent,
               shininess, phong_model, local_viewer, two_sided, color, cmask, ids, st, pw, light):
    """One row of 2x2 blocks (serial, so that everything it calls can be inlined)."""
    H, W = vis.shape
    nbx = (W + 1) // 2
    cp, cn, cu = cols[0], cols[1], cols[2]
    base, q = tlevels[0], tlevels[1]
    wb, hb = tws[base], ths[base]
    max_aniso = tparams[3] if tcodes[0] >= 2 else 1.0
    nq = 0
    nf = 0
    qy = 2 * by
    for bx in range(nbx):
        qx = 2 * bx
        for k in range(4):
            x, y = qx + (k & 1), qy + (k >> 1)
            ids[k] = vis[y, x] if (x < W and y < H) else -1
        for k in range(4):
            t = ids[k]
            if t < 0:
                continue
            first = True
            for m in range(k):
                if ids[m] == t:
                    first = False
            if not first:
                continue
            bits = 0
            for m in range(k, 4):
                if ids[m] == t:
                    bits |= 1 << m
            nq += 1
            v0, v1, v2 = vid[t, 0], vid[t, 1], vid[t, 2]
            # Perspective-correct weights of the pixels needed: 0, 1, 2 for the level of
            # detail when textured, and the covered ones (interpolate_quads' arithmetic).
            for m in range(4):
                if (textured and m < 3) or bits >> m & 1:
                    l0, l1, l2 = barycentrics(bary, t, qx + (m & 1), qy + (m >> 1))
                    p0, p1, p2 = l0 * IW[t, 0], l1 * IW[t, 1], l2 * IW[t, 2]
                    s = p0 + p1 + p2
                    pw[m, 0], pw[m, 1], pw[m, 2] = p0 / s, p1 / s, p2 / s
            if textured:
                # Texture coordinates as sample_2d reads them: float64 of float32.
                for m in range(4):
                    if m < 3 or bits >> m & 1:
                        p0, p1, p2 = pw[m, 0], pw[m, 1], pw[m, 2]
                        st[m, 0] = _smooth(var, v0, v1, v2, p0, p1, p2, cu)
                        st[m, 1] = _smooth(var, v0, v1, v2, p0, p1, p2, cu + 1)
                lam_q, n_q, ms_q, mt_q = footprint_lod(
                    st[1, 0] - st[0, 0], st[1, 1] - st[0, 1], st[2, 0] - st[0, 0],
                    st[2, 1] - st[0, 1], wb, hb, max_aniso)
            for m in range(k, 4):
                if not bits >> m & 1:
                    continue
                nf += 1
                x, y = qx + (m & 1), qy + (m >> 1)
                p0, p1, p2 = pw[m, 0], pw[m, 1], pw[m, 2]
                px = _smooth(var, v0, v1, v2, p0, p1, p2, cp)
                py = _smooth(var, v0, v1, v2, p0, p1, p2, cp + 1)
                pz = _smooth(var, v0, v1, v2, p0, p1, p2, cp + 2)
                nx = _smooth(var, v0, v1, v2, p0, p1, p2, cn)
                ny = _smooth(var, v0, v1, v2, p0, p1, p2, cn + 1)
                nz = _smooth(var, v0, v1, v2, p0, p1, p2, cn + 2)
                if textured:
                    a0, a1, a2, a3 = sample_fragment(tdata, toffs, tws, ths, base, q, tcodes,
                                                     tparams, tborder, st[m, 0], st[m, 1],
                                                     lam_q, n_q, ms_q, mt_q, 0.0)
                    b0, b1 = np.float32(a0), np.float32(a1)
                    b2, b3 = np.float32(a2), np.float32(a3)
                else:
                    b0, b1, b2, b3 = (base_color[0], base_color[1], base_color[2],
                                      base_color[3])
                # phong_fragment: the facing normal, then lighting().
                nx, ny, nz = normalize3(nx, ny, nz)
                if two_sided and not front[t]:
                    nx, ny, nz = -nx, -ny, -nz
                light_point(px, py, pz, nx, ny, nz, ambient, kind, position, to_light,
                            spot_direction, lcolor, attenuation, cos_cutoff, exponent,
                            shininess, phong_model, local_viewer, light)
                r = (emission[0] + b0 * light[0]) + specular[0] * light[3]
                g = (emission[1] + b1 * light[1]) + specular[1] * light[4]
                b = (emission[2] + b2 * light[2]) + specular[2] * light[5]
                if cmask[0]:
                    color[y, x, 0] = _clamp01(r)
                if cmask[1]:
                    color[y, x, 1] = _clamp01(g)
                if cmask[2]:
                    color[y, x, 2] = _clamp01(b)
                if cmask[3]:
                    color[y, x, 3] = _clamp01(b3)
    return nq, nf
