"""Triangle meshes and the primitive shapes.

A :class:`Mesh` holds per-vertex arrays (positions, normals, texture coordinates) and a
``(T, 3)`` index array, counter-clockwise seen from outside (GL's front faces). Texture
coordinate t = 0 is the bottom of an image, as in OpenGL.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import ShapeError

__all__ = ["Mesh", "uv_sphere", "plane"]


@dataclass
class Mesh:
    """A triangle mesh.

    positions : (N, 3) float32, normals : (N, 3) float32 unit vectors, uvs : (N, 2) float32,
    indices : (T, 3) int32, counter-clockwise from outside.
    """

    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    indices: np.ndarray

    def __post_init__(self):
        p = np.asarray(self.positions, np.float32)
        n = len(p)
        if p.ndim != 2 or p.shape[1] != 3:
            raise ShapeError(f"positions must be (N, 3), got shape {p.shape}")
        for name, k in (("normals", 3), ("uvs", 2)):
            a = np.asarray(getattr(self, name), np.float32)
            if a.shape != (n, k):
                raise ShapeError(f"{name} must be ({n}, {k}) to match positions, got {a.shape}")
            setattr(self, name, a)
        idx = np.asarray(self.indices)
        if idx.ndim != 2 or idx.shape[1] != 3 or idx.dtype.kind not in "iu":
            raise ShapeError(f"indices must be (T, 3) integers, got {idx.dtype} {idx.shape}")
        if idx.size and (idx.min() < 0 or idx.max() >= n):
            raise ShapeError(f"indices must lie in [0, {n - 1}]")
        self.positions = p
        self.indices = idx.astype(np.int32)

    @property
    def attributes(self):
        """The vertex attributes by name, ready for :func:`parvo.draw`."""
        return {"position": self.positions, "normal": self.normals, "uv": self.uvs}


def _count(name, value, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ShapeError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def uv_sphere(segments=32, rings=16, radius=1.0):
    """A sphere of ``segments`` x ``rings`` quads around the y axis (2 triangles per quad).

    u runs once around (seam duplicated), v from 0 at the south pole to 1 at the north.
    """
    segments = _count("segments", segments, 3)
    rings = _count("rings", rings, 2)
    u = np.linspace(0.0, 1.0, segments + 1)
    v = np.linspace(0.0, 1.0, rings + 1)
    uu, vv = np.meshgrid(u, v)
    phi = uu * 2 * np.pi
    theta = vv * np.pi  # 0 at the south pole
    n = np.stack([-np.sin(theta) * np.sin(phi), -np.cos(theta), -np.sin(theta) * np.cos(phi)],
                 axis=-1).reshape(-1, 3)
    # Rotate so u grows counter-clockwise seen from +y, with (u, v) = (0, 1/2) facing +z.
    n = np.stack([-n[:, 0], n[:, 1], -n[:, 2]], axis=-1)
    i = np.arange(rings)[:, None] * (segments + 1) + np.arange(segments)[None, :]
    a, b, c, d = i, i + 1, i + segments + 2, i + segments + 1
    tris = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], axis=-1)
    tris = tris.reshape(-1, 3)
    uvs = np.stack([uu, vv], -1).reshape(-1, 2)
    return Mesh(n * radius, n, uvs, tris)


def plane(size=2.0, divisions=1):
    """A square in the xz plane, facing +y, centred on the origin; uv (0, 0) at (-x, +z)."""
    divisions = _count("divisions", divisions, 1)
    s = np.linspace(-size / 2, size / 2, divisions + 1)
    xx, zz = np.meshgrid(s, -s)  # rows go from +z to -z, so v grows away from the viewer
    pos = np.stack([xx, np.zeros_like(xx), zz], -1).reshape(-1, 3)
    t = np.linspace(0.0, 1.0, divisions + 1)
    uu, vv = np.meshgrid(t, t)
    uvs = np.stack([uu, vv], -1).reshape(-1, 2)
    k = divisions + 1
    i = np.arange(divisions)[:, None] * k + np.arange(divisions)[None, :]
    a, b, c, d = i, i + 1, i + k + 1, i + k
    tris = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], -1).reshape(-1, 3)
    normals = np.tile([0.0, 1.0, 0.0], (len(pos), 1))
    return Mesh(pos, normals, uvs, tris)
