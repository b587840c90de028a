"""The primitive shapes: plane, cube, sphere, cylinder, torus (and the teapot, in its own module).

Every primitive returns a :class:`~parvo.scene.Mesh` centred on the origin with y up, triangles
counter-clockwise from outside, unit normals pointing out, texture coordinates with t = 0 at the
bottom (as OpenGL and OBJ files have it) and exact tangents along u with ``w = +1``: seen from
outside, u runs to the right and v up, so textures are not mirrored. Surfaces of revolution go
around the y axis with u growing counter-clockwise seen from +y (from +z through +x), starting
and ending at +z, where the seam's vertices are duplicated for their uvs. Their normals and
tangents are the analytic ones of the smooth surface, not averages of the facets.

Examples
--------
>>> mesh = cube(2.0)
>>> mesh.vertex_count, mesh.triangle_count
(24, 12)
>>> [float(x) for x in mesh.bounds()[1]]
[1.0, 1.0, 1.0]
"""

import numpy as np

from ..errors import ShapeError
from .mesh import Mesh

__all__ = ["plane", "cube", "uv_sphere", "cylinder", "torus"]


# ---------------------------------------------------------------------------------------------
# Argument checks and shared pieces
# ---------------------------------------------------------------------------------------------

def _count(name, value, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ShapeError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _length(name, value):
    if isinstance(value, (bool, np.bool_)) or np.ndim(value) != 0 or \
            np.asarray(value).dtype.kind not in "fiu" or not np.isfinite(value) or value <= 0:
        raise ShapeError(f"{name} must be a positive finite number, got {value!r}")
    return float(value)


def _grid_triangles(rows, columns):
    """Two counter-clockwise triangles per cell of a ``(rows + 1) x (columns + 1)`` grid.

    Vertex ``(j, i)`` is at ``j * (columns + 1) + i``; with i growing to the right and j up (seen
    from outside), the cell's corners a, b, c, d run counter-clockwise from the lower left.
    """
    i = np.arange(rows)[:, None] * (columns + 1) + np.arange(columns)[None, :]
    a, b, c, d = i, i + 1, i + columns + 2, i + columns + 1
    return np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], -1).reshape(-1, 3)


def _around(u):
    """Unit directions and tangents at ``phi = 2 pi u`` around y: (sin, 0, cos) and d/dphi."""
    phi = 2 * np.pi * u
    zero = np.zeros_like(phi)
    return (np.stack([np.sin(phi), zero, np.cos(phi)], -1),
            np.stack([np.cos(phi), zero, -np.sin(phi)], -1))


def _with_w(tangents):
    return np.concatenate([tangents, np.ones((len(tangents), 1))], axis=1)


# ---------------------------------------------------------------------------------------------
# The primitives
# ---------------------------------------------------------------------------------------------

def plane(size=2.0, divisions=1):
    """A square in the xz plane, facing +y, centred on the origin.

    Parameters
    ----------
    size : float
        Side length.
    divisions : int
        Quads per side (2 triangles each).

    Returns
    -------
    Mesh
        ``(divisions + 1)²`` vertices; uv (0, 0) at (-x, +z), u along +x, v along -z (away from
        a viewer at +z), so the plane seen from above-front shows an image upright.
    """
    divisions = _count("divisions", divisions, 1)
    size = _length("size", size)
    s = np.linspace(-size / 2, size / 2, divisions + 1)
    xx, zz = np.meshgrid(s, -s)  # rows go from +z to -z, so v grows away from the viewer
    pos = np.stack([xx, np.zeros_like(xx), zz], -1).reshape(-1, 3)
    t = np.linspace(0.0, 1.0, divisions + 1)
    uu, vv = np.meshgrid(t, t)
    uvs = np.stack([uu, vv], -1).reshape(-1, 2)
    tris = _grid_triangles(divisions, divisions)
    normals = np.tile([0.0, 1.0, 0.0], (len(pos), 1))
    tangents = np.tile([1.0, 0.0, 0.0, 1.0], (len(pos), 1))
    return Mesh(pos, normals, uvs, tris, tangents)


# Each cube face: its normal, the direction of u and the direction of v (u x v = normal).
_CUBE_FACES = np.array([
    [[1, 0, 0], [0, 0, -1], [0, 1, 0]],    # +x: seen from +x, -z is to the right
    [[-1, 0, 0], [0, 0, 1], [0, 1, 0]],    # -x
    [[0, 1, 0], [1, 0, 0], [0, 0, -1]],    # +y: top, as seen from above-front
    [[0, -1, 0], [1, 0, 0], [0, 0, 1]],    # -y: bottom, as seen from below-front
    [[0, 0, 1], [1, 0, 0], [0, 1, 0]],     # +z: front
    [[0, 0, -1], [-1, 0, 0], [0, 1, 0]],   # -z: back
], dtype=np.float64)


def cube(size=2.0):
    """An axis-aligned cube centred on the origin: 6 faces of 4 vertices of their own.

    Parameters
    ----------
    size : float
        Edge length.

    Returns
    -------
    Mesh
        24 vertices, 12 triangles. Each face has its face normal and the whole texture, uv
        (0, 0) at its lower left seen from outside (the four sides upright, the top as seen from
        the front and above, the bottom as seen from the front and below). Vertices
        ``4f .. 4f + 3`` are face ``f`` in the order +x, -x, +y, -y, +z, -z.
    """
    size = _length("size", size)
    corner_uv = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    n, u, v = (np.repeat(_CUBE_FACES[:, k], 4, axis=0) for k in range(3))
    uvs = np.tile(corner_uv, (6, 1))
    pos = (n + (2 * uvs[:, :1] - 1) * u + (2 * uvs[:, 1:] - 1) * v) * (size / 2)
    base = 4 * np.arange(6)[:, None]
    tris = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=1).reshape(-1, 3)
    return Mesh(pos, n, uvs, tris, _with_w(u))


def uv_sphere(segments=32, rings=16, radius=1.0):
    """A sphere around the y axis: ``segments`` x ``rings`` quads (2 triangles each).

    Parameters
    ----------
    segments : int
        Divisions around the y axis (>= 3).
    rings : int
        Divisions from pole to pole (>= 2).
    radius : float

    Returns
    -------
    Mesh
        ``(segments + 1) (rings + 1)`` vertices; u runs once around (seam at +z duplicated), v
        from 0 at the south pole to 1 at the north, (u, v) = (0, 1/2) faces +z. Each pole is a
        row of coincident vertices, one per u, and the triangle of each pole quad that touches
        the pole twice has zero area.
    """
    segments = _count("segments", segments, 3)
    rings = _count("rings", rings, 2)
    radius = _length("radius", radius)
    u = np.linspace(0.0, 1.0, segments + 1)
    v = np.linspace(0.0, 1.0, rings + 1)
    uu, vv = np.meshgrid(u, v)
    phi = uu * 2 * np.pi
    theta = vv * np.pi  # 0 at the south pole
    n = np.stack([-np.sin(theta) * np.sin(phi), -np.cos(theta), -np.sin(theta) * np.cos(phi)],
                 axis=-1).reshape(-1, 3)
    # Rotate so u grows counter-clockwise seen from +y, with (u, v) = (0, 1/2) facing +z.
    n = np.stack([-n[:, 0], n[:, 1], -n[:, 2]], axis=-1)
    uvs = np.stack([uu, vv], -1).reshape(-1, 2)
    # d/du is along the parallel, defined at the poles too (the limit along each meridian).
    tangents = _with_w(_around(uvs[:, 0])[1])
    return Mesh(n * radius, n, uvs, _grid_triangles(rings, segments), tangents)


def cylinder(radius=1.0, height=2.0, segments=32, stacks=1, caps=True):
    """A cylinder around the y axis from ``y = -height/2`` to ``height/2``, closed by two discs.

    Parameters
    ----------
    radius, height : float
    segments : int
        Divisions around the axis (>= 3).
    stacks : int
        Divisions of the side along the axis (>= 1).
    caps : bool
        Close the ends with discs (a fan of ``segments`` triangles each); ``False`` leaves an
        open tube.

    Returns
    -------
    Mesh
        The side: ``(segments + 1) (stacks + 1)`` vertices, u once around (seam at +z
        duplicated), v from 0 at the bottom to 1 at the top, radial normals. Each cap: a centre
        and ``segments`` rim vertices of its own (the edge is sharp), normal ±y, and the disc
        mapped onto the unit square (u along +x; v along -z on the top, +z on the bottom, so
        each reads upright seen from the front).
    """
    radius = _length("radius", radius)
    height = _length("height", height)
    segments = _count("segments", segments, 3)
    stacks = _count("stacks", stacks, 1)
    if not isinstance(caps, (bool, np.bool_)):
        raise ShapeError(f"caps must be True or False, got {caps!r}")

    # The side
    u = np.linspace(0.0, 1.0, segments + 1)
    v = np.linspace(0.0, 1.0, stacks + 1)
    uu, vv = (a.ravel() for a in np.meshgrid(u, v))
    radial, along = _around(uu)
    pos = [radial * radius + np.outer(vv - 0.5, [0.0, height, 0.0])]
    normals, uvs, tangents = [radial], [np.stack([uu, vv], -1)], [along]
    tris, start = [_grid_triangles(stacks, segments)], len(uu)

    # The caps: a fan around the centre of each end
    if caps:
        ring, _ = _around(np.arange(segments) / segments)
        k = np.arange(segments)
        for side in (1.0, -1.0):
            centre = np.array([[0.0, side * height / 2, 0.0]])
            pos.append(np.concatenate([centre, ring * radius + centre]))
            normals.append(np.tile([0.0, side, 0.0], (segments + 1, 1)))
            disc = np.concatenate([[[0.0, 0.0, 0.0]], ring])
            uvs.append(0.5 + 0.5 * np.stack([disc[:, 0], -side * disc[:, 2]], -1))
            tangents.append(np.tile([1.0, 0.0, 0.0], (segments + 1, 1)))
            rim = start + 1 + k, start + 1 + (k + 1) % segments
            fan = (np.full(segments, start),) + (rim if side > 0 else rim[::-1])
            tris.append(np.stack(fan, -1))
            start += segments + 1

    return Mesh(np.concatenate(pos), np.concatenate(normals), np.concatenate(uvs),
                np.concatenate(tris), _with_w(np.concatenate(tangents)))


def torus(major_radius=1.0, minor_radius=0.25, segments=48, sides=24):
    """A ring torus around the y axis, in the xz plane.

    Parameters
    ----------
    major_radius : float
        Distance from the centre to the middle of the tube.
    minor_radius : float
        Radius of the tube; less than ``major_radius``.
    segments : int
        Divisions around the y axis (>= 3).
    sides : int
        Divisions around the tube (>= 3).

    Returns
    -------
    Mesh
        ``(segments + 1) (sides + 1)`` vertices. u runs around the y axis (seam at +z), v around
        the tube from the inner equator, down, out over the outer equator (v = 1/2) and back over
        the top, so the seams hide in the hole and on the outside v grows upwards.
    """
    major_radius = _length("major_radius", major_radius)
    minor_radius = _length("minor_radius", minor_radius)
    if minor_radius >= major_radius:
        raise ShapeError("minor_radius must be less than major_radius (a ring torus), got "
                         f"{minor_radius} and {major_radius}")
    segments = _count("segments", segments, 3)
    sides = _count("sides", sides, 3)
    u = np.linspace(0.0, 1.0, segments + 1)
    v = np.linspace(0.0, 1.0, sides + 1)
    uu, vv = (a.ravel() for a in np.meshgrid(u, v))
    radial, along = _around(uu)
    psi = np.pi + 2 * np.pi * vv  # angle around the tube, 0 at the outer equator
    up = np.array([0.0, 1.0, 0.0])
    normals = radial * np.cos(psi)[:, None] + up * np.sin(psi)[:, None]
    pos = radial * major_radius + normals * minor_radius
    return Mesh(pos, normals, np.stack([uu, vv], -1), _grid_triangles(sides, segments),
                _with_w(along))
