"""Primitive assembly: vertices to triangles.

A draw's ``indices`` (``(T, 3)`` or flat ``(3T,)`` integers) name the vertices of each
triangle; without indices, every three consecutive vertices form one (glDrawArrays with
GL_TRIANGLES). The winding is kept as given: facing and culling are decided after clipping, in
window coordinates, by :func:`parvo.rasterization.setup_triangles` (§14.6.1).
"""

import numpy as np

from ._kernels.assembly import index_range
from .errors import ShapeError

__all__ = ["assemble_triangles"]


def assemble_triangles(indices, n_vertices):
    """Turn a draw's indices into a ``(T, 3)`` int64 triangle array.

    Parameters
    ----------
    indices : (T, 3) or (3T,) integer array, or None
        Vertex indices per triangle; None draws vertices 0, 1, 2, then 3, 4, 5, ...
    n_vertices : int
        The number of vertices the indices may refer to.
    """
    if indices is None:
        if n_vertices % 3:
            raise ShapeError(
                f"a draw without indices needs a multiple of 3 vertices (GL_TRIANGLES), got "
                f"{n_vertices}; pass indices to share vertices between triangles"
            )
        return np.arange(n_vertices, dtype=np.int64).reshape(-1, 3)
    idx = np.asarray(indices)
    if idx.dtype.kind not in "iu" and not (idx.dtype.kind == "f" and idx.size == 0):
        raise ShapeError(f"indices must be integers, got dtype {idx.dtype}")
    if idx.ndim == 1 and idx.size % 3 == 0:
        idx = idx.reshape(-1, 3)
    if idx.ndim != 2 or idx.shape[1] != 3:
        raise ShapeError(
            f"indices must have shape (T, 3) or (3T,) for triangles, got shape {idx.shape}"
        )
    if idx.size and idx.dtype.kind == "u" and idx.dtype.itemsize == 8 \
            and int(idx.max()) >= n_vertices:
        raise ShapeError(f"indices must lie in [0, {n_vertices - 1}] (the draw has {n_vertices} "
                         f"vertices), found {int(idx.max())}")
    if idx.size:
        # One pass: the range, and int64 indices (the same array, read and never written,
        # when they already are).
        flat = np.ascontiguousarray(idx).reshape(-1)
        wide = np.empty(0 if idx.dtype == np.int64 else flat.shape, np.int64)
        lo, hi = index_range(flat, wide)
        if len(wide):
            idx = wide.reshape(-1, 3)
        if lo < 0 or hi >= n_vertices:
            bad = lo if lo < 0 else hi
            raise ShapeError(
                f"indices must lie in [0, {n_vertices - 1}] (the draw has {n_vertices} "
                f"vertices), found {bad}"
            )
    return idx.astype(np.int64, copy=False)
