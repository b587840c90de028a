"""Clipping: triangles against the view volume, in homogeneous clip coordinates (§13.7).

The view volume is -w <= x, y, z <= w. A triangle wholly inside passes untouched, one wholly
outside one plane is dropped, and the rest are clipped (Sutherland-Hodgman) into a convex
polygon that is fanned back into triangles. New vertices are interpolated linearly in clip
space, so their smooth varyings are exactly the perspective-correct values on the edge;
``noperspective`` varyings use the matching window-space parameter and ``flat`` ones keep the
provoking vertex's value.

Against x and y parvo clips only with a wide guard band, as GPUs do: fragments outside the
viewport are never produced anyway (the rasterizer scissors to it), and the band only keeps
window coordinates inside the fixed-point range. (Mesa 22's llvmpipe has no guard band: it
clips to the viewport and snaps the new vertices, which can move such edges by up to 1/512
pixel; triangles inside the viewport rasterize identically.) Clipping against the near and far
planes (and w > 0) is exact, so triangles through the eye plane come out right.

Each new point is computed from the inside end of the edge towards the outside end, whichever
triangle the edge belongs to, so two triangles that share a clipped edge get bit-identical new
vertices and the mesh stays watertight.
"""

from dataclasses import dataclass

import numpy as np

from ._kernels import clip as _k
from .vertex import FLAT, NOPERSPECTIVE

__all__ = ["ClipResult", "clip_triangles", "guard_band"]

# Smallest w a vertex may have after clipping: keeps 1/w finite.
W_EPSILON = 1e-20
# Window coordinates stay within this many pixels of the viewport (fixed point fits easily).
GUARD_PIXELS = 1 << 14


def guard_band(viewport):
    """The guard band factor g: x and y are clipped against -g w <= x, y <= g w."""
    return float(GUARD_PIXELS) / max(viewport[2], viewport[3])


@dataclass(frozen=True)
class ClipResult:
    """Triangles after clipping, ready for rasterization.

    ``position`` (V, 4) and ``varyings`` (V, K) hold the original vertices followed by the
    vertices clipping made; ``triangles`` (T', 3) index them; ``source`` (T',) is the input
    triangle each output triangle came from (gl_PrimitiveID).
    """

    position: np.ndarray
    varyings: np.ndarray
    triangles: np.ndarray
    source: np.ndarray
    n_nonfinite: int
    n_clipped: int
    n_outside: int


_IDENTITY = [np.arange(0)]


def _identity(n):
    """np.arange(n), kept from draw to draw (a 1M-triangle draw's takes about 2 ms to make):
    the ``source`` of a draw that clips nothing, which the pipeline only reads."""
    a = _IDENTITY[0]
    if len(a) < n:
        a = _IDENTITY[0] = np.arange(n)
    return a[:n]


def clip_triangles(position, varyings, modes, triangles, viewport):
    """Clip triangles to the view volume.

    Parameters
    ----------
    position : (N, 4) float32 clip coordinates
    varyings : (N, K) float32 packed varyings
    modes : (K,) int8 interpolation code per varying column
    triangles : (T, 3) int64 vertex indices
    viewport : (x, y, width, height)

    Returns
    -------
    ClipResult
    """
    g = guard_band(viewport)
    # Classify with outcodes; triangles with a non-finite vertex are dropped and counted
    # (GL leaves them undefined).
    cls = _k.classify_triangles(position, g, W_EPSILON, triangles)
    counts = None if cls is None else _k.count_classes(cls)
    if cls is None or counts[_k.INSIDE] == len(triangles):  # (None: every vertex inside)
        return ClipResult(position, varyings, triangles, _identity(len(triangles)), 0, 0, 0)
    n_nonfinite, n_outside = int(counts[_k.NONFINITE]), int(counts[_k.OUTSIDE])
    keep = np.flatnonzero(cls == _k.INSIDE)
    to_clip = np.flatnonzero(cls == _k.CROSSING)
    if len(to_clip) == 0:
        return ClipResult(position, varyings, triangles[keep], keep, n_nonfinite, 0, n_outside)

    # Each polygon clipped in float64 (_kernels.clip.clip_polygons): counted, then written.
    flat, nop = modes == FLAT, modes == NOPERSPECTIVE
    args = (position, varyings, flat, nop, triangles, to_clip, g, W_EPSILON, len(position))
    nv, nt = _k.clip_polygons(*args, np.empty((0, 4)), np.empty((0, varyings.shape[1])),
                              np.empty((0, 3), np.int64), np.empty(0, np.int64))
    new_pos, new_var = np.empty((nv, 4)), np.empty((nv, varyings.shape[1]))
    new_tris, new_src = np.empty((nt, 3), np.int64), np.empty(nt, np.int64)
    _k.clip_polygons(*args, new_pos, new_var, new_tris, new_src)

    n_clipped = len(to_clip)
    if nt == 0:
        return ClipResult(position, varyings, triangles[keep], keep, n_nonfinite, n_clipped,
                          n_outside)
    all_pos = np.concatenate([position, new_pos.astype(np.float32)])
    all_var = np.concatenate([varyings, new_var.astype(np.float32)])
    tris = np.concatenate([triangles[keep], new_tris])
    src = np.concatenate([keep, new_src])
    # Keep primitive order: GL draws the pieces of triangle t where t would be drawn.
    order = np.argsort(src, kind="stable")
    return ClipResult(all_pos, all_var, tris[order], src[order], n_nonfinite, n_clipped,
                      n_outside)
