"""Interpolation kernel: varyings, depth and gl_FragCoord at every fragment of a run of quads.

Window-space barycentrics come from floating-point planes set up from the unsnapped window
coordinates (coverage alone uses the fixed-point edge functions); perspective correction
follows eq. 14.9: b'_k = (b_k / w_k) / sum_j (b_j / w_j). Helper fragments (outside the
triangle) get the same formulas extrapolated, which is what gives them useful derivatives.
"""

import numpy as np
from numba import njit, prange

from .raster import barycentrics, window_depth
from .simd import quad_smooth_to, quad_weights


# Quads are interpolated in blocks of BLOCK, each block with its own weights array.
BLOCK = 256


@njit(cache=True, parallel=True, nogil=True)
def interpolate_quads(qtri, qx, qy, q0, q1, Z, IW, vid, bary, prov, var, modes, base, step,
                      out_var, out_coord):
    """Fill ``out_var`` (F K,) and ``out_coord`` (F, 4) for quads [q0, q1), F = 4 (q1 - q0).

    Fragment 4 i + k is pixel (qx + (k & 1), qy + (k >> 1)) of quad q0 + i. Column c of the
    varyings ``var`` (N, K) is interpolated by ``modes[c]``: 0 smooth, 1 flat (vertex
    ``prov[t]``), 2 noperspective; fragment f's value goes to ``out_var[base[c] + f step[c]]``
    (``VaryingLayout.planes``). ``out_coord`` is gl_FragCoord: (x + 1/2, y + 1/2, z_window,
    1/w), unless it has no rows (then it is not computed). A quad's four pixels are
    interpolated together, as the lanes of vector operations (:mod:`parvo._kernels.simd`).
    """
    n = q1 - q0
    for b in prange((n + BLOCK - 1) // BLOCK):
        pw = np.empty((3, 4))
        for i in range(b * BLOCK, min(n, (b + 1) * BLOCK)):
            _interpolate_quad(i, qtri, qx, qy, q0, Z, IW, vid, bary, prov, var, modes, base,
                              step, out_var, out_coord, pw)


@njit(cache=True, nogil=True)
def interpolate_quads_serial(qtri, qx, qy, q0, q1, Z, IW, vid, bary, prov, var, modes, base,
                             step, out_var, out_coord):
    """:func:`interpolate_quads` on the calling thread: for a chunk that has a thread of its
    own. The same result."""
    pw = np.empty((3, 4))
    for i in range(q1 - q0):
        _interpolate_quad(i, qtri, qx, qy, q0, Z, IW, vid, bary, prov, var, modes, base, step,
                          out_var, out_coord, pw)


@njit(cache=True, inline="always")
def _interpolate_quad(i, qtri, qx, qy, q0, Z, IW, vid, bary, prov, var, modes, base, step,
                      out_var, out_coord, pw):
    q = q0 + i
    t = qtri[q]
    v0, v1, v2, vp = vid[t, 0], vid[t, 1], vid[t, 2], prov[t]
    for k in range(4 if out_coord.shape[0] else 0):
        f = 4 * i + k
        x = qx[q] + (k & 1)
        y = qy[q] + (k >> 1)
        l0, l1, l2 = barycentrics(bary, t, x, y)
        out_coord[f, 0] = x + 0.5
        out_coord[f, 1] = y + 0.5
        # The same expression as raster.resolve_visibility, so both paths agree bit for bit.
        out_coord[f, 2] = window_depth(Z, t, l1, l2)
        out_coord[f, 3] = l0 * IW[t, 0] + l1 * IW[t, 1] + l2 * IW[t, 2]
    # Perspective-correct weights b'_k = (b_k / w_k) / sum_j (b_j / w_j) at the four pixels.
    quad_weights(bary[t, 0], bary[t, 1], bary[t, 2], bary[t, 3], bary[t, 4], bary[t, 5],
                 IW[t, 0], IW[t, 1], IW[t, 2], qx[q], qy[q], pw)
    for c in range(var.shape[1]):
        m = modes[c]
        o = base[c] + 4 * i * step[c]
        if m == 0:
            quad_smooth_to(pw, var[v0, c], var[v1, c], var[v2, c], out_var, o, step[c])
        elif m == 2:
            for k in range(4):
                l0, l1, l2 = barycentrics(bary, t, qx[q] + (k & 1), qy[q] + (k >> 1))
                out_var[o + k * step[c]] = l0 * var[v0, c] + l1 * var[v1, c] + l2 * var[v2, c]
        else:
            for k in range(4):
                out_var[o + k * step[c]] = var[vp, c]
