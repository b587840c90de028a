"""Toon outlines: silhouette, crease and boundary edges drawn as lines of a width in pixels.

The method is geometric, in three steps, so it works for any triangle mesh:

1. **Edges, once per mesh** (:func:`mesh_edges`). Vertices at the same position are welded
   first (meshes duplicate vertices along uv seams and at poles, which would otherwise look
   like open boundaries), degenerate triangles dropped, and every edge is listed with the
   triangles on either side. An edge is a *crease* where the angle between its two faces'
   normals exceeds ``crease_degrees`` (a dihedral angle sharper than that), a *boundary* where
   it has only one triangle; edges with more than two triangles (non-manifold) count as
   creases.
2. **Silhouettes, once per view** (:func:`select_edges`). A triangle is front-facing when its
   projected vertices run counter-clockwise; the sign of ``det[x y w]`` of its three clip
   coordinates tells that without dividing by w (it is the window-space signed area times
   w0 w1 w2, and stays meaningful for triangles behind the eye). Silhouette edges are those
   between a front-facing and a back-facing triangle.
3. **Lines as quads** (:func:`outline_quads`, :data:`outline_program`). Each selected edge
   becomes a screen-aligned quad; its vertex shader (:func:`outline_vertex`) projects both end
   points, clips the segment to the near plane, and offsets the corners in clip space by the
   line width in pixels, converted with the viewport size: across the edge, and half the width
   past each end (square caps, so consecutive edges join without gaps). The quads are drawn
   with depth test ``lequal`` over the mesh's depth, so hidden edges stay hidden.

Which side of an edge the line lies on:

- **Silhouettes and boundaries** get a one-sided quad, from the edge outwards (away from the
  edge's front face, or its only face), one width wide. The surface bends towards the viewer
  just inside a silhouette, so the inner half of a centred line would be buried in it; outside
  there is only what lies behind the object, and the full width shows. A small constant
  ``depth_offset`` (window depth units) settles the tie along the edge itself.
- **Creases** get a quad centred on the edge, which lies over both neighbouring faces. As
  glPolygonOffset does, it is moved towards the viewer by ``depth_offset`` plus
  ``slope_factor`` times DZ, the largest window-space depth slope per pixel (GL's
  max(|dz/dx|, |dz/dy|)) of its visible neighbouring faces (``slope_factor`` defaults to half
  the width plus one pixel), the slope term clamped to the depth extent of those faces so an
  edge never comes forward past its own neighbourhood. Valley creases then show their full
  width; surfaces farther in front still hide them.

Why geometry rather than a screen-space edge detector over depth and normal buffers: the edges
are exact (no thresholds that depend on the scene's depth range, no missed creases between
faces of equal depth, no doubled lines), the width is exactly the width asked for at any
resolution, creases follow the mesh rather than the shading, and it needs nothing beyond
:func:`parvo.draw`. Its costs: it needs the mesh (not just an image), and silhouettes are
those of the polygonal mesh, so coarse meshes have polygonal outlines.
"""

from dataclasses import dataclass

import numpy as np

from .. import transforms as T
from ..errors import ShapeError, StateError
from ..framebuffer import Framebuffer
from ..program import Program

__all__ = ["MeshEdges", "mesh_edges", "select_edges", "outline_quads", "outline_vertex",
           "outline_fragment", "outline_program", "draw_outlines", "OutlineStats"]


# ---------------------------------------------------------------------------------------------
# Edges of a mesh, view-independent
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class MeshEdges:
    """The edges of a welded triangle mesh and their neighbouring faces.

    positions : (V, 3) float64, welded vertex positions (object space)
    faces : (T, 3) int64, triangles over the welded vertices (degenerate ones dropped)
    face_normals : (T, 3) float64, unit normals (counter-clockwise = outward)
    edges : (E, 2) int64, vertex pairs
    edge_faces : (E, 2) int64, the faces on either side; -1 on a boundary
    crease : (E,) bool, dihedral angle above ``crease_degrees`` (or non-manifold)
    boundary : (E,) bool, only one face
    crease_degrees : float
    """

    positions: np.ndarray
    faces: np.ndarray
    face_normals: np.ndarray
    edges: np.ndarray
    edge_faces: np.ndarray
    crease: np.ndarray
    boundary: np.ndarray
    crease_degrees: float

    def __len__(self):
        return len(self.edges)


def _mesh_arrays(mesh):
    if isinstance(mesh, tuple) and len(mesh) == 2:
        positions, indices = mesh
    elif hasattr(mesh, "positions") and hasattr(mesh, "indices"):
        positions, indices = mesh.positions, mesh.indices
    else:
        raise ShapeError("mesh must be a parvo.scene.Mesh (anything with positions and "
                         "indices), a (positions, indices) pair or MeshEdges, got "
                         f"{type(mesh).__name__}")
    p = np.asarray(positions)
    if p.ndim != 2 or p.shape[1] != 3 or p.dtype.kind not in "iuf" or not np.all(np.isfinite(p)):
        raise ShapeError(f"mesh positions must be a finite (N, 3) array, got shape {p.shape}")
    idx = np.asarray(indices)
    if idx.dtype.kind not in "iu" or idx.size % 3:
        raise ShapeError(f"mesh indices must be (T, 3) integers, got {idx.dtype} {idx.shape}")
    idx = idx.reshape(-1, 3).astype(np.int64)
    if idx.size and (idx.min() < 0 or idx.max() >= len(p)):
        raise ShapeError(f"mesh indices must lie in [0, {len(p) - 1}]")
    return p.astype(np.float64), idx


def mesh_edges(mesh, crease_degrees=45.0, weld_tolerance=None):
    """The edges of ``mesh`` with their faces, creases and boundaries (see the module docs).

    Parameters
    ----------
    mesh : Mesh, or (positions (N, 3), indices (T, 3))
    crease_degrees : float in [0, 180]
        Edges whose two faces' normals differ by more than this are creases (a cube's edges,
        90 degrees, are; a 12-segment sphere's, 30 degrees, are not at the default 45).
    weld_tolerance : float, optional
        Vertices closer than this (per coordinate) are one vertex; default 1e-6 times the
        mesh's bounding-box diagonal.

    Returns
    -------
    MeshEdges
    """
    crease_degrees = T._number("crease_degrees", crease_degrees)
    if not 0.0 <= crease_degrees <= 180.0:
        raise ShapeError(f"crease_degrees must be in [0, 180], got {crease_degrees!r}")
    p, idx = _mesh_arrays(mesh)

    # Weld vertices at the same position
    if weld_tolerance is None:
        extent = float(np.linalg.norm(p.max(0) - p.min(0))) if len(p) else 0.0
        weld_tolerance = 1e-6 * extent if extent > 0 else 1e-12
    weld_tolerance = T._number("weld_tolerance", weld_tolerance)
    if weld_tolerance <= 0:
        raise ShapeError(f"weld_tolerance must be > 0, got {weld_tolerance!r}")
    keys = np.round(p / weld_tolerance).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    positions = p[first]
    faces = inverse.reshape(-1)[idx]

    # Drop degenerate triangles (two corners welded together, or zero area)
    a, b, c = positions[faces[:, 0]], positions[faces[:, 1]], positions[faces[:, 2]]
    cross = np.cross(b - a, c - a)
    area2 = np.linalg.norm(cross, axis=1)
    distinct = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & \
               (faces[:, 0] != faces[:, 2])
    keep = distinct & (area2 > 0)
    faces, cross, area2 = faces[keep], cross[keep], area2[keep]
    normals = cross / area2[:, None] if len(faces) else np.zeros((0, 3))

    # Group the 3T half-edges by their unordered vertex pair
    half = np.stack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]], axis=1).reshape(-1, 2)
    owner = np.repeat(np.arange(len(faces)), 3)
    pair = np.sort(half, axis=1)
    order = np.lexsort((pair[:, 1], pair[:, 0]))
    pair, owner = pair[order], owner[order]
    new = np.ones(len(pair), bool)
    new[1:] = np.any(pair[1:] != pair[:-1], axis=1)
    start = np.flatnonzero(new)
    count = np.diff(np.r_[start, len(pair)])
    edges = pair[start]
    edge_faces = np.full((len(edges), 2), -1, np.int64)
    edge_faces[:, 0] = owner[start]
    two = count >= 2
    edge_faces[two, 1] = owner[start[two] + 1]

    # Creases: the angle between the two faces' normals
    boundary = count == 1
    crease = count > 2
    f0, f1 = edge_faces[two, 0], edge_faces[two, 1]
    cos_angle = np.clip((normals[f0] * normals[f1]).sum(1), -1.0, 1.0)
    crease[two] |= np.degrees(np.arccos(cos_angle)) > crease_degrees
    return MeshEdges(positions, faces, normals, edges, edge_faces, crease, boundary,
                     crease_degrees)


# ---------------------------------------------------------------------------------------------
# Edges seen from one view
# ---------------------------------------------------------------------------------------------

def _clip(edges, mvp):
    mvp = T._matrix("mvp", mvp)
    return np.c_[edges.positions, np.ones(len(edges.positions))] @ mvp.T


def _front_facing(edges, clip, front_face):
    # det [x y w] of the three clip vertices: the window-space signed area times w0 w1 w2.
    f = edges.faces
    m = np.stack([clip[f[:, k]][:, [0, 1, 3]] for k in range(3)], axis=1)
    det = np.linalg.det(m) if len(f) else np.zeros(0)
    return det > 0 if front_face == "ccw" else det < 0


def select_edges(edges, mvp, silhouettes=True, creases=True, boundaries=True, front_face="ccw",
                 cull_face=None):
    """Which edges to draw from this view: silhouettes, creases and boundaries as asked.

    Parameters
    ----------
    edges : MeshEdges
    mvp : (4, 4)
        Object to clip (projection @ view @ model).
    silhouettes, creases, boundaries : bool
    front_face : "ccw" or "cw", as for the draw of the mesh
    cull_face : None, "back" or "front", as for the draw of the mesh
        Creases and boundaries whose faces are all culled are left out (they border nothing
        that was drawn).

    Returns
    -------
    kinds : dict of "silhouette", "crease", "boundary" -> (E,) bool
        Each kind's edges (a silhouette may also be a crease); the union is what is drawn.
    """
    if front_face not in ("ccw", "cw"):
        raise StateError(f"front_face must be 'ccw' or 'cw', got {front_face!r}")
    if cull_face not in (None, "back", "front"):
        raise StateError(f"cull_face must be None, 'back' or 'front', got {cull_face!r}")
    clip = _clip(edges, mvp)
    front = _front_facing(edges, clip, front_face)
    ef = edges.edge_faces
    paired = ef[:, 1] >= 0
    sil = np.zeros(len(ef), bool)
    sil[paired] = front[ef[paired, 0]] != front[ef[paired, 1]]
    drawn = np.ones(len(ef), bool)
    if cull_face is not None:
        kept = front if cull_face == "back" else ~front
        drawn = kept[ef[:, 0]] | (paired & kept[np.maximum(ef[:, 1], 0)])
    none = np.zeros(len(ef), bool)
    return {"silhouette": sil if silhouettes else none,
            "crease": edges.crease & drawn if creases else none,
            "boundary": edges.boundary & drawn if boundaries else none}


def _depth_offsets(edges, clip, front, chosen, viewport, depth_offset, slope_factor):
    """Per chosen edge: depth_offset + min(slope_factor * DZ, depth extent) of its visible
    neighbouring faces (window depth units), as glPolygonOffset's factor and units."""
    x, y, w, h = viewport
    f = edges.faces
    ok = np.all(clip[f][:, :, 3] > 0, axis=1)  # faces wholly in front of the eye
    win = np.zeros((len(f), 3, 3))
    cw = np.where(clip[:, 3:] > 0, clip[:, 3:], 1.0)
    ndc = clip[:, :3] / cw
    vw = np.c_[(ndc[:, 0] + 1) * w / 2 + x, (ndc[:, 1] + 1) * h / 2 + y, (ndc[:, 2] + 1) / 2]
    win[:] = vw[f]
    normal = np.cross(win[:, 1] - win[:, 0], win[:, 2] - win[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        dz = np.maximum(np.abs(normal[:, 0]), np.abs(normal[:, 1])) / np.abs(normal[:, 2])
    span = win[:, :, 2].max(1) - win[:, :, 2].min(1)
    slope = np.where(ok, np.minimum(np.nan_to_num(dz, nan=np.inf, posinf=np.inf) * slope_factor,
                                    span), 0.0)
    ef = edges.edge_faces[chosen]
    visible = np.zeros(ef.shape, bool)
    valid = ef >= 0
    visible[valid] = front[ef[valid]]
    # An edge with no front-facing neighbour (a boundary seen from behind) uses its faces.
    use = np.where(visible.any(1, keepdims=True), visible, valid)
    per_face = np.where(use, slope[np.maximum(ef, 0)], 0.0)
    return depth_offset + per_face.max(1)


def _left_of(clip, a, b, c):
    """Whether c lies to the left of a -> b in window space (det [x y w] > 0, all w > 0)."""
    m = np.stack([clip[a][:, [0, 1, 3]], clip[b][:, [0, 1, 3]], clip[c][:, [0, 1, 3]]], axis=1)
    return np.linalg.det(m) > 0 if len(m) else np.zeros(0, bool)


def outline_quads(edges, mvp, viewport, silhouettes=True, creases=True, boundaries=True,
                  depth_offset=1e-5, slope_factor=2.0, front_face="ccw", cull_face=None):
    """The attributes and indices of the outline quads of one view, for :data:`outline_program`.

    Silhouette and boundary edges get a quad on their outer side only, from the edge to one
    line width away from the face they belong to (the front face of a silhouette); crease
    edges get a quad centred on the edge, lifted by the slope term of the depth offset.

    Returns
    -------
    attributes : dict
        ``p0``, ``p1`` (4E, 3) the edge's end points (object space), ``corner`` (4E, 2): which
        end (0 or 1) each quad vertex is at and how far across the edge it lies, in line widths
        (-0.5 and 0.5 centred; 0 and +-1 one-sided), ``depth_offset`` (4E,) window depth units.
    indices : (2E, 3) int64
    kinds : dict of (E_all,) bool masks, as :func:`select_edges` returns
    """
    kinds = select_edges(edges, mvp, silhouettes, creases, boundaries, front_face, cull_face)
    outer = kinds["silhouette"] | kinds["boundary"]
    chosen = outer | kinds["crease"]
    clip = _clip(edges, mvp)
    front = _front_facing(edges, clip, front_face)
    offsets = _depth_offsets(edges, clip, front, chosen, viewport, depth_offset, slope_factor)
    outer = outer[chosen]
    offsets = np.where(outer, depth_offset, offsets)
    e = edges.edges[chosen]
    n = len(e)

    # One-sided quads lie on the side away from the edge's (front) face
    ef = edges.edge_faces[chosen]
    pick_second = (ef[:, 1] >= 0) & ~front[ef[:, 0]]
    face = np.where(pick_second, ef[:, 1], ef[:, 0])
    tri = edges.faces[face]
    third = np.where(tri[:, 0] == e[:, 0], np.where(tri[:, 1] == e[:, 1], tri[:, 2], tri[:, 1]),
                     np.where(tri[:, 0] == e[:, 1],
                              np.where(tri[:, 1] == e[:, 0], tri[:, 2], tri[:, 1]), tri[:, 0]))
    away = np.where(_left_of(clip, e[:, 0], e[:, 1], third), -1.0, 1.0)
    across = np.where(outer[:, None], np.c_[np.zeros(n), away], [[-0.5, 0.5]])

    corner = np.empty((n, 4, 2), np.float32)
    corner[:, :, 0] = [0, 0, 1, 1]
    corner[:, :, 1] = across[:, [0, 1, 0, 1]]
    attributes = {
        "p0": np.repeat(edges.positions[e[:, 0]], 4, axis=0).astype(np.float32),
        "p1": np.repeat(edges.positions[e[:, 1]], 4, axis=0).astype(np.float32),
        "corner": corner.reshape(-1, 2),
        "depth_offset": np.repeat(offsets, 4).astype(np.float32),
    }
    base = 4 * np.arange(n)[:, None]
    indices = np.concatenate([base + [0, 1, 2], base + [2, 1, 3]], axis=1).reshape(-1, 3)
    return attributes, indices, kinds


# ---------------------------------------------------------------------------------------------
# The outline program
# ---------------------------------------------------------------------------------------------

def outline_vertex(v, u):
    """Expand each edge into a screen-aligned quad ``u.width`` pixels wide, in clip space.

    Uniforms: ``mvp`` (4, 4), ``viewport`` (x, y, width, height), ``width`` (pixels),
    ``color``. Each vertex knows both end points of its edge, which end it is and which side
    (``corner``), as a geometry shader would.
    """
    mvp = np.asarray(u.mvp, np.float32)
    ones = np.ones((len(v.p0), 1), np.float32)
    c0 = np.c_[v.p0, ones] @ mvp.T
    c1 = np.c_[v.p1, ones] @ mvp.T

    # Clip the segment to the near plane (z >= -w), so the divide by w below is defined
    d0 = (c0[:, 2] + c0[:, 3])[:, None]
    d1 = (c1[:, 2] + c1[:, 3])[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(d0 / (d0 - d1), 0.0, 1.0)
    c0, c1 = np.where(d0 < 0, c0 + t * (c1 - c0), c0), np.where(d1 < 0, c0 + t * (c1 - c0), c1)
    behind = ((d0 < 0) & (d1 < 0))[:, 0] | (c0[:, 3] <= 0) | (c1[:, 3] <= 0)
    c0[behind] = c1[behind] = (0.0, 0.0, 0.0, -1.0)  # outside every plane: dropped

    # Direction of the edge in window space, and the perpendicular
    half = np.float32([u.viewport[2], u.viewport[3]]) / 2
    w0 = np.where(behind, 1.0, c0[:, 3])[:, None]
    w1 = np.where(behind, 1.0, c1[:, 3])[:, None]
    along = (c1[:, :2] / w1 - c0[:, :2] / w0) * half
    length = np.linalg.norm(along, axis=1, keepdims=True)
    along = np.where(length > 1e-6, along / np.maximum(length, 1e-6), (1.0, 0.0))
    across = np.c_[-along[:, 1], along[:, 0]]

    # Offset this corner across the edge, and half the width past its end (square caps)
    end = v.corner[:, :1]
    clip = np.where(end > 0, c1, c0).astype(np.float32)
    pixels = (v.corner[:, 1:] * across + (end - 0.5) * along) * np.float32(u.width)
    clip[:, :2] += pixels / half * clip[:, 3:]
    # Towards the viewer by depth_offset window units: z_ndc by 2x that, times w.
    clip[:, 2] -= 2 * v.depth_offset * clip[:, 3]
    return {"gl_Position": clip}


def outline_fragment(f, u):
    """The outline colour."""
    return np.broadcast_to(np.asarray(u.color, np.float32), (len(f), 4))


#: The program that draws outline quads (see :func:`outline_quads`).
outline_program = Program(outline_vertex, outline_fragment)


@dataclass
class OutlineStats:
    """How many edges of each kind were drawn, and the draw's own statistics."""

    silhouettes: int
    creases: int
    boundaries: int
    edges: int
    draw: object


def _rgba(color):
    c = np.asarray(color, np.float32)
    if c.shape not in ((3,), (4,)) or not np.all(np.isfinite(c)):
        raise ShapeError(f"color must be 3 or 4 numbers (RGB or RGBA), got {color!r}")
    return np.r_[c, 1.0].astype(np.float32) if len(c) == 3 else c


def draw_outlines(framebuffer, mesh, mvp, *, width=2.0, color=(0.0, 0.0, 0.0, 1.0),
                  silhouettes=True, creases=True, boundaries=True, crease_degrees=45.0,
                  depth_offset=1e-5, slope_factor=None, viewport=None, front_face="ccw",
                  cull_face=None):
    """Draw the outlines of ``mesh`` over what is in ``framebuffer`` (the mesh drawn first).

    Parameters
    ----------
    framebuffer : Framebuffer
        Holding the mesh's depth (draw the mesh with a depth test first).
    mesh : Mesh, (positions, indices) or MeshEdges
        Give :func:`mesh_edges`' result to reuse the edge list across frames.
    mvp : (4, 4)
        The mesh's projection @ view @ model.
    width : float >= 1
        Line width in pixels.
    color : RGB or RGBA
    silhouettes, creases, boundaries : bool
        Which kinds of edge to draw.
    crease_degrees : float
        Dihedral threshold for creases (ignored when ``mesh`` is MeshEdges).
    depth_offset : float
        Constant depth offset towards the viewer, window depth units.
    slope_factor : float, optional
        Multiplies the neighbouring faces' depth slope; default ``width / 2 + 1``.
    viewport : (x, y, w, h), optional
        As given to the mesh's draw; default the whole framebuffer.
    front_face : "ccw" or "cw"
        As for the mesh's draw.
    cull_face : None, "back" or "front"
        As for the mesh's draw: creases and boundaries of culled faces are left out.

    Returns
    -------
    OutlineStats
    """
    from ..pipeline import draw

    if not isinstance(framebuffer, Framebuffer):
        raise ShapeError(f"framebuffer must be a parvo.Framebuffer, got "
                         f"{type(framebuffer).__name__}")
    width = T._number("width", width)
    if width < 1.0:
        raise ShapeError(f"width must be >= 1 pixel, got {width!r}")
    edges = mesh if isinstance(mesh, MeshEdges) else mesh_edges(mesh, crease_degrees)
    if viewport is None:
        viewport = (0, 0, *framebuffer.size)
    viewport = tuple(float(x) for x in viewport)
    if len(viewport) != 4 or viewport[2] <= 0 or viewport[3] <= 0:
        raise ShapeError(f"viewport must be (x, y, width, height) with a positive size, got "
                         f"{viewport!r}")
    depth_offset = T._number("depth_offset", depth_offset)
    slope_factor = width / 2 + 1 if slope_factor is None else T._number("slope_factor",
                                                                        slope_factor)
    attributes, indices, kinds = outline_quads(edges, mvp, viewport, silhouettes, creases,
                                               boundaries, depth_offset, slope_factor, front_face,
                                               cull_face)
    counts = {k: int(m.sum()) for k, m in kinds.items()}
    n = len(indices) // 2
    stats = None
    if n:
        stats = draw(framebuffer, outline_program, attributes, indices,
                     {"mvp": np.asarray(mvp, np.float32), "viewport": viewport, "width": width,
                      "color": _rgba(color)},
                     depth_test="lequal", viewport=tuple(int(x) for x in viewport))
    return OutlineStats(counts["silhouette"], counts["crease"], counts["boundary"], n, stats)
