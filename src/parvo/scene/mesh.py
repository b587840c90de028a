"""Triangle meshes: vertex arrays, indices, and the normals and tangents derived from them.

A :class:`Mesh` holds per-vertex arrays and a ``(T, 3)`` index array whose triangles are
counter-clockwise seen from outside (GL's front faces with the default ``front_face="ccw"``).
The arrays are what a vertex shader gets: ``Mesh.attributes`` hands them to :func:`parvo.draw`
by name (``"position"``, ``"normal"``, ``"uv"``, ``"tangent"``).

Conventions
-----------
- Texture coordinate t = 0 is the bottom of an image, as in OpenGL and OBJ files.
- Tangents are ``(N, 4)`` as in glTF: a unit vector ``xyz`` along the direction of increasing
  u (texture s), perpendicular to the normal, and a handedness ``w = ±1`` such that the
  bitangent, the direction of increasing v, is ``w * cross(normal, tangent.xyz)``. This is the
  frame normal mapping needs: a tangent-space normal ``(x, y, z)`` from a normal map is
  ``x * T + y * B + z * N`` in object space.

Derived vectors
---------------
- Smooth normals (:func:`vertex_normals`) are angle-weighted by default: each triangle adds its
  unit normal times the triangle's angle at the vertex (Thürmer and Wüthrich, "Computing vertex
  normals from polygonal facets", 1998). Unlike area weighting, the result does not depend on how
  a polygon was cut into triangles: a cube's corner gets the normalised sum of its three faces'
  normals whichever diagonals its faces were split along. ``weighting="area"`` gives the area
  weighting of Gouraud's era (the sum of the unnormalised cross products).
- Tangents (:func:`vertex_tangents`) are Lengyel's ("Computing tangent space basis vectors for an
  arbitrary mesh", 2001): each triangle's tangent and bitangent from its uv derivatives,
  accumulated per vertex (here each triangle's unit directions weighted by its corner angle, as
  MikkTSpace weights them), Gram-Schmidt orthogonalised against the vertex normal, handedness from
  the accumulated bitangent. This is not full MikkTSpace: vertices are not split where triangles
  of opposite uv handedness meet (mirrored uv islands sharing vertices), and normal maps baked
  with MikkTSpace by other tools can differ slightly.
- Nothing derived is ever NaN: where a direction cannot be determined there is a fallback.
  Triangles of zero area (to float32 precision, which includes a uv sphere's pole slivers)
  contribute nothing. A vertex whose weighted normals cancel takes the normal of one of its
  non-degenerate triangles; a vertex with none (unused, or only in zero-area triangles) gets +z;
  a zero normal given at construction is replaced by the computed one. A tangent that cannot be
  determined (no uv variation, or along the normal) is a unit vector perpendicular to the normal
  (Duff et al., "Building an orthonormal basis, revisited", 2017) with ``w = +1``.

Examples
--------
>>> import numpy as np
>>> quad = Mesh(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]),
...             indices=np.array([[0, 1, 2], [0, 2, 3]]),
...             uvs=np.array([[0, 0], [1, 0], [1, 1], [0, 1]]))
>>> quad.normals[0], quad.tangents[0]
(array([0., 0., 1.], dtype=float32), array([1., 0., 0., 1.], dtype=float32))
>>> sorted(quad.attributes)
['normal', 'position', 'tangent', 'uv']
"""

import numpy as np

from ..errors import ShapeError

__all__ = ["Mesh", "face_normals", "vertex_normals", "vertex_tangents", "uv_sphere", "plane"]

_WEIGHTINGS = ("angle", "area")
_PLUS_Z = np.array([0.0, 0.0, 1.0])


# ---------------------------------------------------------------------------------------------
# Argument checks
# ---------------------------------------------------------------------------------------------

def _float_rows(name, value, width, n=None):
    """``value`` as a finite float64 ``(n, width)`` array, or a ShapeError naming ``name``."""
    a = np.asarray(value)
    expected = f"({'N' if n is None else n}, {width})"
    if a.dtype.kind not in "fiu" or a.ndim != 2 or a.shape[1] != width or (
            n is not None and a.shape[0] != n):
        what = "" if n is None else " (one row per position)"
        raise ShapeError(f"{name} must be a numeric {expected} array{what}, "
                         f"got dtype {a.dtype} and shape {a.shape}")
    a = a.astype(np.float64)
    if not np.isfinite(a).all():
        row = int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0])
        raise ShapeError(f"{name} must be finite, got {a[row].tolist()} in row {row}")
    return a


def _index_rows(value, n):
    """The ``(T, 3)`` index array as int32, checked against ``n`` vertices."""
    if value is None:
        # Like glDrawArrays(GL_TRIANGLES): consecutive vertices make triangles.
        if n % 3:
            raise ShapeError("without indices the positions are taken three by three as "
                             f"triangles, so their count must be a multiple of 3, got {n}")
        return np.arange(n, dtype=np.int32).reshape(-1, 3)
    idx = np.asarray(value)
    if idx.ndim != 2 or idx.shape[1] != 3 or idx.dtype.kind not in "iu":
        raise ShapeError(f"indices must be a (T, 3) integer array, got dtype {idx.dtype} and "
                         f"shape {idx.shape}")
    if idx.size and (idx.min() < 0 or idx.max() >= n):
        bad = idx[(idx < 0) | (idx >= n)][0]
        raise ShapeError(f"indices must lie in [0, {n - 1}] (there are {n} positions), "
                         f"got {int(bad)}")
    return idx.astype(np.int32)


# ---------------------------------------------------------------------------------------------
# Vector helpers
# ---------------------------------------------------------------------------------------------

def _lengths(v):
    return np.sqrt(np.einsum("ij,ij->i", v, v))


def _normalize(v, fallback):
    """Unit rows of ``v``; rows too short to have a direction become ``fallback`` rows."""
    length = _lengths(v)
    ok = length > 1e-30
    out = np.empty_like(v)
    out[ok] = v[ok] / length[ok, None]
    out[~ok] = np.broadcast_to(fallback, v.shape)[~ok]
    return out


def _perpendicular(n):
    """A unit vector perpendicular to each unit row of ``n`` (Duff et al. 2017, listing 3)."""
    sign = np.where(n[:, 2] >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + n[:, 2])
    b = n[:, 0] * n[:, 1] * a
    return np.stack([1.0 + sign * n[:, 0] ** 2 * a, sign * b, -sign * n[:, 0]], axis=1)


def _accumulate(indices, values, n):
    """Sum ``values`` ``(T, 3, k)`` (one row per triangle corner) into the ``n`` vertices."""
    flat = indices.ravel()
    values = values.reshape(len(flat), values.shape[-1])
    return np.stack([np.bincount(flat, weights=values[:, j], minlength=n)
                     for j in range(values.shape[1])], axis=1)


def _corner_angles(p):
    """The interior angle at each corner of triangles ``p`` ``(T, 3, 3)``, shape ``(T, 3)``."""
    a = np.roll(p, -1, axis=1) - p  # towards the next corner
    b = np.roll(p, 1, axis=1) - p   # towards the previous corner
    sin = _lengths(np.cross(a, b).reshape(-1, 3)).reshape(a.shape[:2])
    return np.arctan2(sin, np.einsum("tcj,tcj->tc", a, b))


def _weld(positions, tolerance=None):
    """For each vertex, the index of its group of coincident vertices (and the group count).

    Positions closer than ``tolerance`` (default: 1e-6 of the bounding box's size) fall in one
    group; they are compared on a grid of that spacing, so two points a hair apart on either
    side of a grid line stay apart, which only matters for points that nearly coincide by
    accident.
    """
    if len(positions) == 0:
        return np.zeros(0, np.int64), 0
    if tolerance is None:
        extent = float(np.max(positions.max(axis=0) - positions.min(axis=0)))
        tolerance = max(extent, 1.0) * 1e-6
    keys = np.round(positions / tolerance).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    return inverse, int(inverse.max()) + 1


# ---------------------------------------------------------------------------------------------
# Normals and tangents
# ---------------------------------------------------------------------------------------------

def face_normals(positions, indices):
    """Unit normals of the triangles, by the right-hand rule (counter-clockwise → outward).

    Parameters
    ----------
    positions : (N, 3) array_like of float
    indices : (T, 3) array_like of int

    Returns
    -------
    (T, 3) float32
        ``normalize(cross(p1 - p0, p2 - p0))``; +z for a triangle of zero area (within float32
        precision, see :func:`vertex_normals`).
    """
    p = _float_rows("positions", positions, 3)
    idx = _index_rows(indices, len(p))
    _, unit, good = _triangle_normals(p[idx])
    unit[~good] = _PLUS_Z
    return unit.astype(np.float32)


def _triangle_normals(tri):
    """Cross products, unit normals (zero where degenerate) and the non-degenerate mask.

    A triangle counts as degenerate when twice its area is below 1e-6 of its longest edge
    squared: below float32 precision, its normal is rounding noise. (A sphere's pole triangles
    are such slivers, their two "coincident" corners 1e-17 apart.)
    """
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area2 = _lengths(cross)
    edges = tri - np.roll(tri, 1, axis=1)
    longest = np.einsum("tcj,tcj->tc", edges, edges).max(axis=1) if len(tri) else area2
    good = (area2 > 1e-6 * longest) & (area2 > 1e-30)
    unit = np.zeros_like(cross)
    unit[good] = cross[good] / area2[good, None]
    return cross, unit, good


def vertex_normals(positions, indices, weighting="angle"):
    """Smooth vertex normals: the weighted average of the normals of each vertex's triangles.

    Vertices are shared only where ``indices`` share them: a vertex split along a crease (as a
    cube's are) keeps the crease. :meth:`Mesh.smooth` welds coincident positions first.

    Parameters
    ----------
    positions : (N, 3) array_like of float
    indices : (T, 3) array_like of int
        Triangles, counter-clockwise from outside.
    weighting : {"angle", "area"}
        ``"angle"`` weights each triangle's unit normal by its angle at the vertex (independent of
        the triangulation); ``"area"`` by its area.

    Returns
    -------
    (N, 3) float32
        Unit normals. Triangles of zero area (to float32 precision: twice the area below 1e-6
        of the longest edge squared) add nothing. A vertex whose weighted sum is zero gets the
        normal of one of its non-degenerate triangles, one with none gets +z.
    """
    p = _float_rows("positions", positions, 3)
    idx = _index_rows(indices, len(p))
    return _vertex_normals(p, idx, _weighting(weighting)).astype(np.float32)


def _weighting(weighting):
    if weighting not in _WEIGHTINGS:
        raise ShapeError(f"weighting must be one of {_WEIGHTINGS}, got {weighting!r}")
    return weighting


def _vertex_normals(p, idx, weighting="angle"):
    n = len(p)
    tri = p[idx]
    cross, unit, good = _triangle_normals(tri)
    if weighting == "angle":
        contribution = unit[:, None, :] * _corner_angles(tri)[:, :, None]
    else:
        contribution = np.where(good[:, None], cross, 0.0)[:, None, :].repeat(3, axis=1)
    total = _accumulate(idx, contribution, n)
    # Fallback: the normal of some non-degenerate triangle at the vertex, else +z.
    fallback = np.tile(_PLUS_Z, (n, 1))
    fallback[idx[good].ravel()] = np.repeat(unit[good], 3, axis=0)
    return _normalize(total, fallback)


def vertex_tangents(positions, normals, uvs, indices):
    """Per-vertex tangents ``(N, 4)`` from the uv derivatives of the triangles (Lengyel 2001).

    For a triangle with edges ``e1 = p1 - p0``, ``e2 = p2 - p0`` and uv differences
    ``(du1, dv1)``, ``(du2, dv2)``, the surface's derivatives along u and v are
    ``T = (dv2 e1 - dv1 e2) / r`` and ``B = (du1 e2 - du2 e1) / r`` with
    ``r = du1 dv2 - du2 dv1``. Their unit directions are summed per vertex, weighted by the
    triangle's corner angle; the tangent is the sum made perpendicular to the normal
    (Gram-Schmidt), and ``w = sign(dot(cross(n, t), B))``.

    Parameters
    ----------
    positions : (N, 3) array_like of float
    normals : (N, 3) array_like of float
        Unit vertex normals.
    uvs : (N, 2) array_like of float
    indices : (T, 3) array_like of int

    Returns
    -------
    (N, 4) float32
        Unit tangent ``xyz`` and handedness ``w = ±1``. Where the uvs give no direction (no
        variation, or a tangent along the normal): a unit vector perpendicular to the normal,
        ``w = +1``.
    """
    p = _float_rows("positions", positions, 3)
    n = len(p)
    nrm = _normalize(_float_rows("normals", normals, 3, n), _PLUS_Z)
    uv = _float_rows("uvs", uvs, 2, n)
    idx = _index_rows(indices, n)
    return _vertex_tangents(p, nrm, uv, idx).astype(np.float32)


def _vertex_tangents(p, nrm, uv, idx):
    n = len(p)
    tri, tuv = p[idx], uv[idx]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    d1, d2 = tuv[:, 1] - tuv[:, 0], tuv[:, 2] - tuv[:, 0]
    r = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    # Scale by sign(r) rather than divide by r: only the directions are used. A triangle whose
    # uvs span no area (to float32 precision) has no uv directions.
    longest = np.maximum(np.einsum("ij,ij->i", d1, d1), np.einsum("ij,ij->i", d2, d2))
    s = np.where(np.abs(r) > 1e-6 * longest, np.sign(r), 0.0)[:, None]
    zero = np.zeros(3)
    t_face = _normalize((d2[:, 1:] * e1 - d1[:, 1:] * e2) * s, zero)
    b_face = _normalize((d1[:, :1] * e2 - d2[:, :1] * e1) * s, zero)
    # Weigh by the corner angles, and not at all where the triangle has no area.
    angle = (_corner_angles(tri) * _triangle_normals(tri)[2][:, None])[:, :, None]
    t_sum = _accumulate(idx, t_face[:, None, :] * angle, n)
    b_sum = _accumulate(idx, b_face[:, None, :] * angle, n)
    # Gram-Schmidt against the normal; what is left of a degenerate sum is no direction.
    t = t_sum - nrm * np.einsum("ij,ij->i", nrm, t_sum)[:, None]
    t = _normalize(t, _perpendicular(nrm))
    w = np.where(np.einsum("ij,ij->i", np.cross(nrm, t), b_sum) < 0.0, -1.0, 1.0)
    return np.concatenate([t, w[:, None]], axis=1)


# ---------------------------------------------------------------------------------------------
# The mesh
# ---------------------------------------------------------------------------------------------

class Mesh:
    """A triangle mesh: per-vertex arrays and triangles counter-clockwise from outside.

    Parameters
    ----------
    positions : (N, 3) array_like of float
        Vertex positions in object coordinates.
    normals : (N, 3) array_like of float, optional
        Vertex normals; normalised (rows of unit length, within 1e-6, are kept bit for bit).
        Computed with :func:`vertex_normals` (angle-weighted) when missing; a zero row gets the
        computed one.
    uvs : (N, 2) array_like of float, optional
        Texture coordinates, t = 0 at the bottom of an image. ``None`` for a mesh without them.
    indices : (T, 3) array_like of int, optional
        Triangles, counter-clockwise from outside. ``None`` takes the vertices three by three.
    tangents : (N, 4) array_like of float, optional
        Tangent ``xyz`` and handedness ``w = ±1`` (glTF's layout); normalised. Computed with
        :func:`vertex_tangents` when missing and there are uvs; ``None`` without uvs.

    Attributes
    ----------
    positions : (N, 3) float32
    normals : (N, 3) float32
        Unit vectors.
    uvs : (N, 2) float32 or None
    tangents : (N, 4) float32 or None
    indices : (T, 3) int32

    Raises
    ------
    ShapeError
        If an array has the wrong shape or dtype, holds a non-finite value, an index is out of
        range, or a tangent's ``w`` is not ±1.
    """

    def __init__(self, positions, normals=None, uvs=None, indices=None, tangents=None):
        p = _float_rows("positions", positions, 3)
        n = len(p)
        idx = _index_rows(indices, n)

        # Normals: given ones normalised, missing or zero ones computed.
        if normals is None:
            nrm = _vertex_normals(p, idx)
        else:
            given = _float_rows("normals", normals, 3, n)
            length = _lengths(given)
            nrm = given.copy()
            off = np.abs(length - 1.0) > 1e-6  # leave unit normals bit for bit as given
            if off.any():
                nrm[off] = _normalize(given[off], np.zeros(3))
            zero = length <= 1e-30
            if zero.any():
                nrm[zero] = _vertex_normals(p, idx)[zero]

        uv = None if uvs is None else _float_rows("uvs", uvs, 2, n)

        # Tangents: given ones checked and normalised, missing ones derived from the uvs.
        if tangents is not None:
            tan = _float_rows("tangents", tangents, 4, n)
            w = tan[:, 3]
            if not np.all(np.abs(np.abs(w) - 1.0) <= 1e-3):
                row = int(np.flatnonzero(np.abs(np.abs(w) - 1.0) > 1e-3)[0])
                raise ShapeError("tangents' w is the handedness and must be +1 or -1 (glTF), "
                                 f"got {w[row]!r} in row {row}")
            xyz = _normalize(tan[:, :3], _perpendicular(nrm))
            tan = np.concatenate([xyz, np.sign(w)[:, None]], axis=1)
        elif uv is not None:
            tan = _vertex_tangents(p, nrm, uv, idx)
        else:
            tan = None

        self.positions = p.astype(np.float32)
        self.normals = nrm.astype(np.float32)
        self.uvs = None if uv is None else uv.astype(np.float32)
        self.tangents = None if tan is None else tan.astype(np.float32)
        self.indices = idx

    # -- Reading -------------------------------------------------------------------------------

    @property
    def vertex_count(self):
        """N, the number of vertices."""
        return len(self.positions)

    @property
    def triangle_count(self):
        """T, the number of triangles."""
        return len(self.indices)

    @property
    def attributes(self):
        """The vertex attributes by name, ready for :func:`parvo.draw`.

        ``"position"`` and ``"normal"`` always; ``"uv"`` and ``"tangent"`` when the mesh has them.
        """
        out = {"position": self.positions, "normal": self.normals}
        if self.uvs is not None:
            out["uv"] = self.uvs
        if self.tangents is not None:
            out["tangent"] = self.tangents
        return out

    def require_uvs(self, what):
        """The ``(N, 2)`` uvs, or a :class:`ShapeError` saying that ``what`` needs them.

        For code that needs texture coordinates (a textured program, normal mapping), so that a
        mesh without them fails with a message naming the need.
        """
        if self.uvs is None:
            raise ShapeError(f"mesh has no texture coordinates; {what} needs them")
        return self.uvs

    def bounds(self):
        """The axis-aligned bounding box, ``(lower, upper)``, each ``(3,) float32``."""
        if self.vertex_count == 0:
            raise ShapeError("an empty mesh (no positions) has no bounds")
        return self.positions.min(axis=0), self.positions.max(axis=0)

    def __repr__(self):
        return (f"Mesh({self.vertex_count} vertices, {self.triangle_count} triangles, "
                f"attributes {list(self.attributes)})")

    # -- New meshes from this one --------------------------------------------------------------

    def copy(self):
        """A mesh with copies of the arrays."""
        return Mesh(self.positions, self.normals, self.uvs, self.indices, self.tangents)

    def flat(self):
        """A copy for flat shading: three vertices of its own per triangle, with its normal.

        Vertex ``3i + k`` is corner ``k`` of triangle ``i``; normals are the face normals (+z
        for a triangle of zero area, as :func:`face_normals`), uvs are carried over and
        tangents derived per face.
        """
        corners = self.indices.ravel()
        p = self.positions[corners].astype(np.float64)
        idx = np.arange(len(corners), dtype=np.int32).reshape(-1, 3)
        _, unit, good = _triangle_normals(p[idx])
        unit[~good] = _PLUS_Z
        nrm = np.repeat(unit, 3, axis=0)
        uv = None if self.uvs is None else self.uvs[corners]
        tan = None
        if uv is None and self.tangents is not None:
            tan = _orthogonalised(self.tangents[corners], nrm)
        return Mesh(p, nrm, uv, idx, tan)

    def smooth(self, weighting="angle"):
        """A copy with smooth normals, averaged across vertices at the same position.

        Coincident vertices (a uv seam, a cube's split corners, a sphere's pole) are welded for
        the average, so the normals are continuous over the whole surface while the vertices
        stay split for their uvs. Tangents are derived again for the new normals.

        Parameters
        ----------
        weighting : {"angle", "area"}
            As in :func:`vertex_normals`.
        """
        weighting = _weighting(weighting)
        p = self.positions.astype(np.float64)
        group, count = _weld(p)
        # Any vertex of a group stands for the group's position.
        first = np.zeros(count, np.int64)
        first[group[::-1]] = np.arange(len(p))[::-1]
        nrm = _vertex_normals(p[first], group[self.indices], weighting)[group]
        tan = None
        if self.uvs is None and self.tangents is not None:
            tan = _orthogonalised(self.tangents, nrm)
        return Mesh(p, nrm, self.uvs, self.indices, tan)

    def transformed(self, matrix):
        """The mesh moved by an affine ``(4, 4)`` matrix (acting on column vectors, as in GL).

        Positions go by ``M``, normals by the normal matrix ``(M⁻¹)ᵀ`` (of the upper 3×3) and
        tangents by ``M``'s upper 3×3, both renormalised. A mirroring matrix (negative
        determinant) reverses the triangles' order and the tangents' handedness, so the mesh
        stays counter-clockwise from outside.

        Raises
        ------
        ShapeError
            If ``matrix`` is not a finite affine 4×4 matrix with an invertible upper 3×3.
        """
        from .. import transforms

        m = np.asarray(matrix)
        if m.shape != (4, 4) or m.dtype.kind not in "fiu" or not np.isfinite(m).all():
            raise ShapeError(f"matrix must be a finite (4, 4) array, got shape {m.shape}")
        m = m.astype(np.float64)
        if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0]):
            raise ShapeError("matrix must be affine (last row 0 0 0 1) to move a mesh, got last "
                             f"row {m[3].tolist()}")
        normal_matrix = transforms.normal_matrix(m).astype(np.float64)
        upper = m[:3, :3]
        p = self.positions @ upper.T + m[:3, 3]
        nrm = _normalize(self.normals @ normal_matrix.T, _PLUS_Z)
        mirror = np.linalg.det(upper) < 0.0
        tan = None
        if self.tangents is not None:
            xyz = _normalize(self.tangents[:, :3] @ upper.T, _perpendicular(nrm))
            w = -self.tangents[:, 3:] if mirror else self.tangents[:, 3:]
            tan = np.concatenate([xyz, w], axis=1)
        idx = self.indices[:, ::-1] if mirror else self.indices
        return Mesh(p, nrm, self.uvs, idx, tan)


def _orthogonalised(tangents, normals):
    """Tangents ``(N, 4)`` made perpendicular to new normals, keeping their handedness."""
    t = tangents[:, :3].astype(np.float64)
    t = t - normals * np.einsum("ij,ij->i", normals, t)[:, None]
    return np.concatenate([_normalize(t, _perpendicular(normals)), tangents[:, 3:]], axis=1)


# The primitives used to live here; ``from parvo.scene.mesh import uv_sphere`` still works.
from .primitives import plane, uv_sphere  # noqa: E402
