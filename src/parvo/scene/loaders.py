"""Mesh files in, :class:`~parvo.scene.Mesh` out, through trimesh (OBJ, PLY, STL, glTF/GLB, ...).

trimesh reads the file; this module turns what it read into parvo's conventions:

- Texture coordinates with t = 0 at the bottom of an image. OBJ and PLY store them so; glTF
  stores v = 0 at the top, and trimesh's glTF reader already converts (``t = 1 - v``), so the
  uvs of every format come out alike.
- A file's scene graph (glTF nodes, OBJ objects) flattened into one mesh, node transforms
  applied.
- Vertices kept as the file has them (no merging), so uv seams and creases stay split.
- Normals from the file where it has them, else angle-weighted smooth normals over the file's
  vertices (an STL file, whose vertices are not shared, so comes out flat-shaded); tangents
  derived from the uvs (:func:`~parvo.scene.vertex_tangents`).

trimesh is an optional dependency: ``pip install trimesh``.
"""

from pathlib import Path

import numpy as np

from ..errors import ShapeError
from .mesh import Mesh, vertex_normals

__all__ = ["load_mesh"]


def load_mesh(path, file_type=None):
    """Read a triangle mesh from a file.

    Parameters
    ----------
    path : str or os.PathLike
        An OBJ, PLY, STL, glTF (``.gltf`` with its buffers, or ``.glb``), OFF, ... file: whatever
        trimesh reads.
    file_type : str, optional
        The format (``"obj"``, ``"glb"``, ...) when the file name does not say it.

    Returns
    -------
    Mesh
        Its triangles as the file winds them (counter-clockwise from outside in every format
        named above), with uvs where the file has texture coordinates (t = 0 at the bottom).

    Raises
    ------
    ImportError
        If trimesh is not installed.
    FileNotFoundError
        If there is no file at ``path``.
    ShapeError
        If the file holds no triangles (a point cloud, a path, an empty scene).
    """
    try:
        import trimesh
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("parvo.scene.load_mesh reads files through trimesh, which is not "
                          "installed: pip install trimesh") from error
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no mesh file at {str(path)!r}")

    # Read, flattening scenes
    loaded = trimesh.load(str(path), file_type=file_type, process=False)
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh) and len(g.faces)]
        if not meshes:
            raise ShapeError(f"{str(path)!r} holds no triangle mesh")
        # Concatenate ourselves: uvs survive only where every part has them.
        parts = [_arrays(m) for m in meshes]
        if any(uv is None for _, _, uv, _ in parts):
            parts = [(p, n, None, f) for p, n, _, f in parts]
    elif isinstance(loaded, trimesh.Trimesh) and len(loaded.faces):
        parts = [_arrays(loaded)]
    else:
        raise ShapeError(f"{str(path)!r} holds no triangle mesh (trimesh read a "
                         f"{type(loaded).__name__})")

    # One mesh from the parts; normals missing from a part are computed for it
    parts = [(p, vertex_normals(p, f) if n is None else n, uv, f) for p, n, uv, f in parts]
    start = np.cumsum([0] + [len(p) for p, _, _, _ in parts])[:-1]
    positions = np.concatenate([p for p, _, _, _ in parts])
    normals = np.concatenate([n for _, n, _, _ in parts])
    uvs = None if parts[0][2] is None else np.concatenate([uv for _, _, uv, _ in parts])
    faces = np.concatenate([f + s for (_, _, _, f), s in zip(parts, start)])
    return Mesh(positions, normals, uvs, faces)


def _arrays(mesh):
    """Positions, normals, uvs (or None) and faces of one trimesh mesh."""
    uv = getattr(mesh.visual, "uv", None)
    if uv is not None:
        uv = np.asarray(uv, np.float64)[:, :2]
        if len(uv) != len(mesh.vertices) or not np.isfinite(uv).all():
            uv = None
    # The file's normals sit in trimesh's cache; asking for mesh.vertex_normals without them
    # would compute them (needing scipy), so look there and let Mesh compute what is missing.
    normals = None
    if "vertex_normals" in getattr(mesh, "_cache", ()):
        normals = np.nan_to_num(np.asarray(mesh.vertex_normals, np.float64))
    return (np.asarray(mesh.vertices, np.float64), normals, uv,
            np.asarray(mesh.faces, np.int64))
