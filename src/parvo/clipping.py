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


def _plane_distances(p, g):
    """Signed distances (V, 7) of clip positions to the clip planes (>= 0 is inside)."""
    x, y, z, w = (p[..., i] for i in range(4))
    return np.stack(
        [w - W_EPSILON, z + w, w - z, g * w + x, g * w - x, g * w + y, g * w - y], axis=-1
    )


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
    counts = _k.count_classes(cls)
    n_nonfinite, n_outside = int(counts[_k.NONFINITE]), int(counts[_k.OUTSIDE])
    if counts[_k.INSIDE] == len(triangles):
        return ClipResult(position, varyings, triangles, np.arange(len(triangles)), 0, 0, 0)
    keep = np.flatnonzero(cls == _k.INSIDE)
    to_clip = np.flatnonzero(cls == _k.CROSSING)
    if len(to_clip) == 0:
        return ClipResult(position, varyings, triangles[keep], keep, n_nonfinite, 0, n_outside)

    new_pos, new_var, new_tris, new_src = [], [], [], []
    base = len(position)
    pos64 = position.astype(np.float64)
    var64 = varyings.astype(np.float64)
    flat_cols = modes == FLAT
    nop_cols = modes == NOPERSPECTIVE
    for t in to_clip:
        ids = triangles[t]
        poly_p = [pos64[i] for i in ids]
        poly_v = [var64[i].copy() for i in ids]
        # Flat varyings take the provoking (last) vertex's value over the whole polygon.
        poly_v = [_set_flat(v, var64[ids[2]], flat_cols) for v in poly_v]
        for plane in range(7):
            if not poly_p:
                break
            poly_p, poly_v = _clip_polygon(poly_p, poly_v, plane, g, nop_cols)
        if len(poly_p) < 3:
            continue
        k = len(poly_p)
        start = base + sum(len(p) for p in new_pos)
        new_pos.append(np.array(poly_p))
        new_var.append(np.array(poly_v).reshape(k, -1))
        # Fan from the polygon's last vertex, so each sub-triangle keeps the original order.
        for j in range(k - 2):
            new_tris.append((start + j, start + j + 1, start + k - 1))
            new_src.append(t)

    n_clipped = len(to_clip)
    if not new_pos:
        return ClipResult(position, varyings, triangles[keep], keep, n_nonfinite, n_clipped,
                          n_outside)
    all_pos = np.concatenate([position, np.concatenate(new_pos).astype(np.float32)])
    all_var = np.concatenate([varyings, np.concatenate(new_var).astype(np.float32)])
    tris = np.concatenate([triangles[keep], np.array(new_tris, dtype=np.int64)])
    src = np.concatenate([keep, np.array(new_src, dtype=np.int64)])
    # Keep primitive order: GL draws the pieces of triangle t where t would be drawn.
    order = np.argsort(src, kind="stable")
    return ClipResult(all_pos, all_var, tris[order], src[order], n_nonfinite, n_clipped,
                      n_outside)


def _set_flat(v, provoking, flat_cols):
    v[flat_cols] = provoking[flat_cols]
    return v


def _clip_polygon(poly_p, poly_v, plane, g, nop_cols):
    """One Sutherland-Hodgman pass of a convex polygon against one plane."""
    d = [_plane_distances(p, g)[plane] for p in poly_p]
    out_p, out_v = [], []
    n = len(poly_p)
    for i in range(n):
        j = (i + 1) % n
        if d[i] >= 0:
            out_p.append(poly_p[i])
            out_v.append(poly_v[i])
        if (d[i] >= 0) != (d[j] >= 0):
            # Interpolate from the inside end to the outside end (watertight, see above).
            a, b = (i, j) if d[i] >= 0 else (j, i)
            t = d[a] / (d[a] - d[b])
            p = poly_p[a] + t * (poly_p[b] - poly_p[a])
            v = poly_v[a] + t * (poly_v[b] - poly_v[a])
            if nop_cols.any():
                # Window-space parameter of the same point, for noperspective varyings.
                wa, wb = poly_p[a][3], poly_p[b][3]
                den = (1 - t) * wa + t * wb  # the new vertex's w: 0 only on the w = 0 plane
                s = t * wb / den if den != 0 else t
                v[nop_cols] = poly_v[a][nop_cols] + s * (poly_v[b][nop_cols] - poly_v[a][nop_cols])
            out_p.append(p)
            out_v.append(v)
    return out_p, out_v
