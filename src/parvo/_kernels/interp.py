"""Interpolation kernel: varyings, depth and gl_FragCoord at every fragment of a run of quads.

Window-space barycentrics come from floating-point planes set up from the unsnapped window
coordinates (coverage alone uses the fixed-point edge functions); perspective correction
follows eq. 14.9: b'_k = (b_k / w_k) / sum_j (b_j / w_j). Helper fragments (outside the
triangle) get the same formulas extrapolated, which is what gives them useful derivatives.
"""

import numpy as np

from . import njit
from .raster import barycentrics
from .simd import quad_coords, quad_smooth_to, quad_weights


# Quads are interpolated in blocks of BLOCK, each block with its own weights array.
BLOCK = 256


@njit(cache=True, nogil=True)
def interpolate_quads(lane0, lanes, qtri, qx, qy, q0, q1, Z, IW, vid, bary, prov, var, modes,
                      base, step, out_var, out_coord):
    """Fill ``out_var`` (F K,) and ``out_coord`` (F, 4) for quads [q0, q1), F = 4 (q1 - q0):
    the blocks of BLOCK quads lane0, lane0 + lanes, ... (call it from ``lanes`` threads, lane0
    = 0 .. lanes - 1, or with 0, 1 for all on the calling thread; it releases the GIL).

    Fragment 4 i + k is pixel (qx + (k & 1), qy + (k >> 1)) of quad q0 + i. Column c of the
    varyings ``var`` (N, K) is interpolated by ``modes[c]``: 0 smooth, 1 flat (vertex
    ``prov[t]``), 2 noperspective; fragment f's value goes to ``out_var[base[c] + f step[c]]``
    (``VaryingLayout.planes``). ``out_coord`` is gl_FragCoord: (x + 1/2, y + 1/2, z_window,
    1/w), unless it has no rows (then it is not computed). A quad's four pixels are
    interpolated together, as the lanes of vector operations (:mod:`parvo._kernels.simd`).
    """
    n = q1 - q0
    # Every column smooth (the usual case), and each in a plane of its own (step 1): loops
    # without the per-column branches, which cost more than the columns' arithmetic.
    smooth, unit = True, True
    for c in range(var.shape[1]):
        smooth = smooth and modes[c] == 0
        unit = unit and step[c] == 1
    for b in range(lane0, (n + BLOCK - 1) // BLOCK, lanes):
        i0, i1 = b * BLOCK, min(n, (b + 1) * BLOCK)
        # The kind of run, a constant at each call: 0 any columns, 1 all smooth with step 1,
        # 2 all smooth.
        if not smooth:
            _interpolate_run(i0, i1, qtri, qx, qy, q0, Z, IW, vid, bary, prov, var, modes, base,
                             step, out_var, out_coord, 0)
        elif unit:
            _interpolate_run(i0, i1, qtri, qx, qy, q0, Z, IW, vid, bary, prov, var, modes, base,
                             step, out_var, out_coord, 1)
        else:
            _interpolate_run(i0, i1, qtri, qx, qy, q0, Z, IW, vid, bary, prov, var, modes, base,
                             step, out_var, out_coord, 2)


@njit(cache=True, inline="always")
def _interpolate_run(i0, i1, qtri, qx, qy, q0, Z, IW, vid, bary, prov, var, modes, base, step,
                     out_var, out_coord, kind):
    # Quads q0 + i0 .. q0 + i1 - 1 of the ``kind`` interpolate_quads names; one loop with
    # gl_FragCoord, one without (a branch on it inside the loop would cost more than the
    # quad's arithmetic).
    pw = np.empty((3, 4))
    if out_coord.shape[0]:
        for i in range(i0, i1):
            t = qtri[q0 + i]
            quad_coords(bary[t, 0], bary[t, 1], bary[t, 2], bary[t, 3], bary[t, 4], bary[t, 5],
                        IW[t, 0], IW[t, 1], IW[t, 2], Z[t, 0], Z[t, 1], Z[t, 2], qx[q0 + i],
                        qy[q0 + i], pw, out_coord, 4 * i)
            _run_quad(i, qtri, qx, qy, q0, IW, vid, bary, prov, var, modes, base, step, out_var,
                      pw, kind)
    else:
        for i in range(i0, i1):
            t = qtri[q0 + i]
            quad_weights(bary[t, 0], bary[t, 1], bary[t, 2], bary[t, 3], bary[t, 4], bary[t, 5],
                         IW[t, 0], IW[t, 1], IW[t, 2], qx[q0 + i], qy[q0 + i], pw)
            _run_quad(i, qtri, qx, qy, q0, IW, vid, bary, prov, var, modes, base, step, out_var,
                      pw, kind)


@njit(cache=True, inline="always")
def _run_quad(i, qtri, qx, qy, q0, IW, vid, bary, prov, var, modes, base, step, out_var, pw,
              kind):
    if kind == 0:
        _interpolate_quad(i, qtri, qx, qy, q0, IW, vid, bary, prov, var, modes, base, step,
                          out_var, pw)
    else:
        _smooth_quad(i, vid[qtri[q0 + i]], var, base, step, out_var, pw, kind == 1)


@njit(cache=True, inline="always")
def _smooth_quad(i, v, var, base, step, out_var, pw, unit):
    # Every column of quad i smooth, with the weights pw; v: its triangle's vertices; unit:
    # every step is 1.
    v0, v1, v2 = v[0], v[1], v[2]
    if unit:
        for c in range(var.shape[1]):
            quad_smooth_to(pw, var[v0, c], var[v1, c], var[v2, c], out_var, base[c] + 4 * i, 1)
    else:
        for c in range(var.shape[1]):
            quad_smooth_to(pw, var[v0, c], var[v1, c], var[v2, c], out_var,
                           base[c] + 4 * i * step[c], step[c])


@njit(cache=True, inline="always")
def _interpolate_quad(i, qtri, qx, qy, q0, IW, vid, bary, prov, var, modes, base, step, out_var,
                      pw):
    # The varyings of quad q0 + i, with the perspective-correct weights pw of its four pixels,
    # b'_k = (b_k / w_k) / sum_j (b_j / w_j) (simd.quad_weights; simd.quad_coords also gives
    # gl_FragCoord from the same barycentrics, its depth by raster.window_depth's expression,
    # as raster.resolve_visibility computes it, so both paths agree bit for bit).
    q = q0 + i
    t = qtri[q]
    v0, v1, v2, vp = vid[t, 0], vid[t, 1], vid[t, 2], prov[t]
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
