"""Interpolation: varyings at fragments, and derivatives over 2x2 quads.

Fragments always come in quads: fragment ``4 i + k`` is pixel ``k`` of quad ``i``, with
k = 0 lower-left, 1 lower-right, 2 upper-left, 3 upper-right (window y up). That makes
screen-space derivatives a property of any per-fragment array:

    dFdx(a)   difference between the right and left pixel of the same row   (fine)
    dFdy(a)   difference between the upper and lower pixel of the same column (fine)
    dFdxCoarse / dFdyCoarse   one value per quad, from its lower-left pixel
    fwidth(a) = |dFdx(a)| + |dFdy(a)|

Each works on NumPy arrays, and inside a fragment shader compiled by Numba (:mod:`parvo.jit`)
on (F,) and (F, k) arrays, with the same results.

Smooth varyings are perspective-correct (eq. 14.9), ``noperspective`` ones linear in window
space, ``flat`` ones the provoking vertex's value (§14.6).
"""

import numpy as np
from numba.core import types
from numba.extending import overload

from ._kernels import njit
from ._kernels.interp import interpolate_quads
from .errors import ShapeError
from .program import in_order_of

__all__ = ["interpolate", "dFdx", "dFdy", "dFdxFine", "dFdyFine", "dFdxCoarse", "dFdyCoarse",
           "fwidth", "fwidthCoarse"]


def interpolate(setup, quads, q0, q1, varyings, layout, serial=False, coords=True,
                planar=False):
    """Varyings and gl_FragCoord at the fragments of quads [q0, q1); ``serial``: on the
    calling thread only (for a chunk that has a thread of its own).

    Returns
    -------
    values : dict name -> (F,) or (F, k) float32, C-contiguous (Fortran-ordered if
        ``planar``), F = 4 (q1 - q0)
    frag_coord : (F, 4) float32, (x + 1/2, y + 1/2, z_window, 1 / w_clip); without
        ``coords``, None (see :func:`frag_coords`)
    """
    F = 4 * (q1 - q0)
    flat = np.empty(F * varyings.shape[1], np.float32)
    coord = np.empty((F if coords else 0, 4), np.float32)
    base, step = layout.planes(F, planar)
    s = setup
    from .pipeline import in_lanes  # (pipeline imports this module)

    in_lanes(interpolate_quads, quads.tri, quads.qx, quads.qy, q0, q1, s.Z, s.IW, s.vid, s.bary,
             s.prov, varyings, layout.modes, base, step, flat, coord,
             threads=1 if serial else None)
    return layout.split(flat, F, planar), (coord if coords else None)


_NO_VARYINGS = (np.zeros((1, 0), np.float32), np.zeros(0, np.int8), np.zeros(0, np.int64))


def frag_coords(setup, quads, q0, q1):
    """gl_FragCoord (F, 4) float32 of the fragments of quads [q0, q1), as :func:`interpolate`
    gives it, on the calling thread."""
    coord = np.empty((4 * (q1 - q0), 4), np.float32)
    s = setup
    var, modes, planes = _NO_VARYINGS  # no columns: planes serves as both base and step
    interpolate_quads(0, 1, quads.tri, quads.qx, quads.qy, q0, q1, s.Z, s.IW, s.vid, s.bary,
                      s.prov, var, modes, planes, planes, np.empty(0, np.float32), coord)
    return coord


def _quads(a, name):
    a = np.asarray(a)
    if a.ndim == 0 or a.shape[0] % 4:
        raise ShapeError(
            f"{name} needs a per-fragment array whose first axis is a multiple of 4 (fragments "
            f"come in 2x2 quads), got shape {a.shape}"
        )
    return a.reshape((a.shape[0] // 4, 4) + a.shape[1:])


def dFdxFine(a):
    """d a / d x_window per row of each quad (GLSL dFdxFine)."""
    q = _quads(a, "dFdx")
    d = np.empty_like(q)
    d[:, 0] = d[:, 1] = q[:, 1] - q[:, 0]
    d[:, 2] = d[:, 3] = q[:, 3] - q[:, 2]
    return d.reshape(np.shape(a))


def dFdyFine(a):
    """d a / d y_window per column of each quad (GLSL dFdyFine)."""
    q = _quads(a, "dFdy")
    d = np.empty_like(q)
    d[:, 0] = d[:, 2] = q[:, 2] - q[:, 0]
    d[:, 1] = d[:, 3] = q[:, 3] - q[:, 1]
    return d.reshape(np.shape(a))


def dFdxCoarse(a):
    """d a / d x_window, one value per quad (GLSL dFdxCoarse)."""
    q = _quads(a, "dFdxCoarse")
    d = np.broadcast_to((q[:, 1] - q[:, 0])[:, None], q.shape)
    return in_order_of(np.ascontiguousarray(d).reshape(np.shape(a)), a)


def dFdyCoarse(a):
    """d a / d y_window, one value per quad (GLSL dFdyCoarse)."""
    q = _quads(a, "dFdyCoarse")
    d = np.broadcast_to((q[:, 2] - q[:, 0])[:, None], q.shape)
    return in_order_of(np.ascontiguousarray(d).reshape(np.shape(a)), a)


# GLSL leaves dFdx/dFdy fine or coarse; parvo's are fine, as llvmpipe's are.
dFdx = dFdxFine
dFdy = dFdyFine


def fwidth(a):
    """|dFdx(a)| + |dFdy(a)| (GLSL fwidth)."""
    return np.abs(dFdx(a)) + np.abs(dFdy(a))


def fwidthCoarse(a):
    """|dFdxCoarse(a)| + |dFdyCoarse(a)|."""
    return np.abs(dFdxCoarse(a)) + np.abs(dFdyCoarse(a))


# The same functions inside a compiled fragment shader: pixel m of each quad gets the
# difference between pixels HI[m] and LO[m] of its quad.
_PAIRS = {dFdxFine: ((0, 0, 2, 2), (1, 1, 3, 3)), dFdyFine: ((0, 1, 0, 1), (2, 3, 2, 3)),
          dFdxCoarse: ((0, 0, 0, 0), (1, 1, 1, 1)), dFdyCoarse: ((0, 0, 0, 0), (2, 2, 2, 2))}


@njit(nogil=True, cache=True)
def _quad_difference(a, lo, hi):
    """(F, k) a: d[4 q + m] = a[4 q + hi[m]] - a[4 q + lo[m]], column by column."""
    n, k = a.shape
    if n % 4:
        raise ValueError("derivatives need a per-fragment array whose first axis is a "
                         "multiple of 4 (fragments come in 2x2 quads)")
    d = np.empty_like(a)
    for q in range(0, n, 4):
        for m in range(4):
            for c in range(k):
                d[q + m, c] = a[q + hi[m], c] - a[q + lo[m], c]
    return d


def _derivative_jit(fn):
    lo, hi = _PAIRS[fn]

    def typer(a):
        if isinstance(a, types.Array) and a.ndim == 1:
            return lambda a: _quad_difference(a[:, np.newaxis], lo, hi)[:, 0]
        if isinstance(a, types.Array) and a.ndim == 2:
            return lambda a: _quad_difference(a, lo, hi)
        return None

    overload(fn)(typer)


for _fn in _PAIRS:
    _derivative_jit(_fn)


@overload(fwidth)
def _fwidth_jit(a):
    if isinstance(a, types.Array):
        return lambda a: np.abs(dFdxFine(a)) + np.abs(dFdyFine(a))


@overload(fwidthCoarse)
def _fwidth_coarse_jit(a):
    if isinstance(a, types.Array):
        return lambda a: np.abs(dFdxCoarse(a)) + np.abs(dFdyCoarse(a))
