"""Rasterization: triangles in clip coordinates to 2x2 quads of fragments (§14.5, §14.6).

Steps, each a kernel in :mod:`parvo._kernels.raster`:

1. **Triangle setup**: perspective divide, viewport transform (§13.8), snap to fixed point
   (8 subpixel bits), facing from the signed area and face culling (§14.6.1), pixel bounds.
2. **Binning**: triangles listed per 64x64 tile, in primitive order; tiles run in parallel.
3. **Coverage**: a pixel centre is inside when all three edge functions are >= 0, and on an
   edge only for left and bottom edges (Direct3D's top-left rule in framebuffer memory order,
   as llvmpipe and GPUs apply it to framebuffer objects), so every pixel centre of a
   triangulated region is covered exactly once.
4. Either **visibility** (opaque draws: the winning triangle per pixel, in primitive order)
   then its **quads**, or all covered **quads** in primitive order (blending, discard).

A quad is (triangle, lower-left pixel x, y, 4-bit coverage mask); bit k is pixel
(x + (k & 1), y + (k >> 1)). Uncovered pixels of a quad become helper fragments.
"""

import threading
import weakref
from dataclasses import dataclass

import numpy as np

from ._kernels import raster as _k
from .framebuffer import pixel_buffer

__all__ = ["TriangleSetup", "Quads", "setup_triangles", "rasterize", "resolve_visibility",
           "covered_fragments", "visible_quads", "SUBPIXEL_BITS", "TILE"]

SUBPIXEL_BITS = _k.SUBPIXEL_BITS
TILE = _k.TILE
# Draws of fewer triangles are set up on the calling thread (waking the pool costs more).
SERIAL_SETUP_BELOW = 16384


@dataclass
class TriangleSetup:
    """Per-triangle data from setup; arrays have one row per triangle drawn (after culling and
    dropping degenerate ones), in primitive order.

    X, Y : (T, 3) int64 fixed-point window coordinates, counter-clockwise.
    Z : (T, 3) float64 window depth. IW : (T, 3) float64 1 / w_clip.
    vid : (T, 3) int64 vertex ids in that order. prov : (T,) int64 provoking vertex.
    area : (T,) int64 twice the fixed-point area, 0 for dropped (culled, degenerate) ones.
    bias : (T, 3) int64 fill-rule bias per edge. front : (T,) bool front facing.
    bbox : (T, 4) int32 inclusive pixel bounds (x0, y0, x1, y1) inside the scissor.
    bary : (T, 6) float64 barycentric planes from the unsnapped window coordinates.
    start, tris : tile bins (see :func:`bin_triangles`); ntx, nty: tiles across and up.
    src : (T,) int64 each row's index among the clipped triangles.
    """

    X: np.ndarray
    Y: np.ndarray
    Z: np.ndarray
    IW: np.ndarray
    vid: np.ndarray
    prov: np.ndarray
    area: np.ndarray
    bias: np.ndarray
    front: np.ndarray
    bbox: np.ndarray
    bary: np.ndarray
    start: np.ndarray
    tris: np.ndarray
    ntx: int
    nty: int
    src: np.ndarray

    @property
    def n_drawn(self):
        """Triangles left after culling and degenerate ones."""
        return len(self.area)


@dataclass
class Quads:
    """2x2 fragment quads: tri (Q,) int64, qx, qy (Q,) int32, mask (Q,) uint8."""

    tri: np.ndarray
    qx: np.ndarray
    qy: np.ndarray
    mask: np.ndarray

    def __len__(self):
        return len(self.tri)


def setup_triangles(position, triangles, state, fb_size):
    """Set up clipped triangles for rasterization (steps 1 and 2 above).

    Parameters
    ----------
    position : (V, 4) float32 clip coordinates
    triangles : (T, 3) int64 vertex ids, in primitive order
    state : parvo.state.RenderState
    fb_size : (width, height)
    """
    from .pipeline import in_lanes  # (pipeline imports this module)

    vx, vy, vw, vh = state.viewport
    zn, zf = state.depth_range
    width, height = fb_size
    # The scissor: the viewport inside the framebuffer.
    sx0, sy0 = max(vx, 0), max(vy, 0)
    sx1, sy1 = min(vx + vw, width), min(vy + vh, height)
    tris = np.ascontiguousarray(triangles, dtype=np.int64).reshape(-1, 3)
    per_vertex = _k.window_coords(position, float(vx), float(vy), float(vw), float(vh), zn, zf)
    spare = _Spare.take(len(tris))
    row, *out = spare.arrays if spare is not None else _setup_arrays(len(tris))
    # Small draws on this thread alone: waking the pool's threads costs more than the work.
    threads = None if len(tris) >= SERIAL_SETUP_BELOW else 1
    in_lanes(_k.count_drawn, per_vertex[4], per_vertex[5], tris, state.front_ccw, state.cull,
             row, np.zeros(1, np.int64), threads=threads)
    T = int(row.sum())
    row[1:] = np.cumsum(row[:-1])  # each block's first row of the outputs
    row[0] = 0
    in_lanes(_k.setup_triangles, *per_vertex, tris, state.front_ccw, state.cull, sx0, sy0, sx1,
             sy1, row, *out, np.zeros(1, np.int64), threads=threads)
    X, Y, Z, IW, vid, prov, area, bias, front, bbox, bary, src = (a[:T] for a in out)
    ntx, nty = -(-width // TILE), -(-height // TILE)
    start, tile_tris = bin_triangles(bbox, area, ntx, nty, threads)
    setup = TriangleSetup(X, Y, Z, IW, vid, prov, area, bias, front, bbox, bary, start,
                          tile_tris, ntx, nty, src)
    if spare is not None:
        weakref.finalize(setup, spare.release)  # its arrays are free again with it
    return setup


def bin_triangles(bbox, area, ntx, nty, threads=None):
    """Lists of the set-up triangles per TILE x TILE tile, in primitive order, binned by
    ``threads`` lanes (default: the pool's threads) with ``_kernels.raster.bin_lanes``.

    Returns start (ntx nty + 1,) int64 and tris (total,) int64: tile i holds
    tris[start[i]:start[i + 1]].
    """
    from .pipeline import in_lanes, pool_threads  # (pipeline imports this module)

    step = pool_threads() if threads is None else threads
    # Blocks of triangles: a few a thread, taken by the next thread free (one alone).
    bins = np.zeros((1 if step == 1 else 4 * step, ntx * nty), np.int64)
    in_lanes(_k.bin_lanes, bbox, area, ntx, bins, np.empty(0, np.int64), False,
             np.zeros(1, np.int64), threads=step)
    start = np.zeros(ntx * nty + 1, np.int64)
    np.cumsum(bins.sum(axis=0), out=start[1:])
    # Each block's first place in each tile: the tile's start, then the blocks before it.
    bins = start[:-1] + (np.cumsum(bins, axis=0) - bins)
    tris = np.empty(start[-1], np.int64)
    in_lanes(_k.bin_lanes, bbox, area, ntx, bins, tris, True, np.zeros(1, np.int64),
             threads=step)
    return start, tris


def _setup_arrays(n):
    """Scratch and outputs of the setup kernel for up to n triangles (see its doc)."""
    return (np.empty(_k.LANES, np.int64), np.empty((n, 3), np.int64),
            np.empty((n, 3), np.int64), np.empty((n, 3), np.float64),
            np.empty((n, 3), np.float64), np.empty((n, 3), np.int64), np.empty(n, np.int64),
            np.empty(n, np.int64), np.empty((n, 3), np.int64), np.empty(n, np.bool_),
            np.empty((n, 4), np.int32), np.empty((n, 6), np.float64), np.empty(n, np.int64))


class _Spare:
    """Sets of setup arrays kept per thread from draw to draw (at most KEPT). Fresh memory is
    costly for big draws: its pages are mapped and zeroed as they are first written (a
    1M-triangle draw writes about 80 MB). A draw takes the smallest free set large enough,
    else a new one in place of a free set too small; a set is in use while its draw's setup
    lives (a draw whose shading waits, or a draw made from inside a shader, keeps it), and a
    draw that finds all KEPT sets in use gets arrays of its own."""

    KEPT = 4
    _local = threading.local()

    def __init__(self, n):
        self.arrays = _setup_arrays(n)
        self.busy = False

    def capacity(self):
        return len(self.arrays[-1])

    @classmethod
    def take(cls, n):
        kept = cls._local.__dict__.setdefault("kept", [])
        free = [s for s in kept if not s.busy]
        fits = [s for s in free if s.capacity() >= n]
        if fits:
            spare = min(fits, key=cls.capacity)
        else:
            if free:
                kept.remove(max(free, key=cls.capacity))
            elif len(kept) >= cls.KEPT:
                return None
            spare = cls(n)
            kept.append(spare)
        spare.busy = True
        return spare

    def release(self):
        self.busy = False


def resolve_visibility(setup, framebuffer, state, batch=None, quads=False):
    """The winning triangle of each pixel for an opaque draw.

    Updates the framebuffer's depth (H, W) float32 in place (when the depth test is on and
    the mask allows; a clear not yet written is written first, tile by tile) and returns
    ``vis`` (H, W) int32: the triangle seen at each pixel, -1 where none.

    With ``batch`` (vis, base, fresh) from :meth:`Framebuffer.defer_batch`, the draw shares
    that ``vis`` with the draws before it in the batch: triangle t is written as base + t,
    over theirs where it wins.

    With ``quads`` (a draw without ``batch``), returns (vis, counts): counts[tile + 1] is
    the number of quads :func:`visible_quads` finds in each tile, for it to take, counted
    as each tile is resolved.
    """
    from .pipeline import in_lanes  # (pipeline imports this module)

    depth, clear = framebuffer.take_depth_clear()
    if batch is None:
        vis = pixel_buffer(depth.shape, np.int32)  # every pixel written by the kernel's tiles
        base, fresh = 0, np.zeros(len(setup.start) - 1, np.uint8)
    else:
        vis, base, fresh = batch
    counts = np.zeros(len(setup.start) if quads else 0, np.int64)
    s = setup
    in_lanes(_k.resolve_visibility, s.X, s.Y, s.Z, s.area, s.bias, s.bary, s.bbox, s.start,
             s.tris, s.ntx, depth, vis, state.depth_func, state.depth_mask, clear, base, fresh,
             np.zeros(1, np.int64), counts)
    return (vis, counts) if quads else vis


def covered_fragments(quads):
    """(4 Q,) bool: whether fragment 4 q + k (pixel k of quad q) is covered."""
    out = np.empty(4 * len(quads), np.bool_)
    _k.covered_fragments(quads.mask, out)
    return out


def quad_primitives(setup, quads, q0, q1, source):
    """For the fragments of quads [q0, q1): front_facing (F,) bool and primitive_id (F,), the
    input primitive ``source[setup.src[t]]`` of each fragment's triangle t."""
    F = 4 * (q1 - q0)
    front, ids = np.empty(F, np.bool_), np.empty(F, source.dtype)
    _k.quad_primitives(quads.tri, q0, q1, setup.front, setup.src, source, front, ids)
    return front, ids


def visible_quads(vis, setup, counts=None):
    """Quads of a draw's own visibility buffer: one per (2x2 block, triangle seen in it).
    Tiles where setup binned no triangle (``setup.start``) show none and are not read.
    ``counts``: each tile's, from :func:`resolve_visibility` (else they are counted first)."""
    return _quads_of_tiles(_k.visible_quads, setup, vis, setup.ntx, setup.start, counts=counts)


def rasterize(setup):
    """Every covered quad of every triangle, in primitive order within each tile."""
    s = setup
    return _quads_of_tiles(_k.raster_quads, s, s.X, s.Y, s.bias, s.bbox, s.start, s.tris, s.ntx)


def _quads_of_tiles(kernel, setup, *args, counts=None):
    """The quads that ``kernel`` (raster.visible_quads, raster.raster_quads) finds, tile by
    tile: it counts each tile's quads (unless given their ``counts``), then writes them
    where the counts' sums say."""
    from .pipeline import in_lanes  # (pipeline imports this module)

    if counts is None:
        offs = np.zeros(setup.ntx * setup.nty + 1, np.int64)
        in_lanes(kernel, *args, offs, *_quad_arrays(0))
    else:
        offs = counts
    np.cumsum(offs, out=offs)
    quads = _quad_arrays(int(offs[-1]))
    in_lanes(kernel, *args, offs, *quads)
    return Quads(*quads)


def _quad_arrays(n):
    """tri, qx, qy, mask of n quads (see :class:`Quads`)."""
    return (np.empty(n, np.int64), np.empty(n, np.int32), np.empty(n, np.int32),
            np.empty(n, np.uint8))
