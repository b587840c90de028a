"""Scenes: meshes, the primitive shapes, the Utah teapot and mesh files (and, as they come,
cameras, lights and materials).

A :class:`Mesh` holds the vertex arrays a vertex shader reads (``mesh.attributes``: position,
normal, uv, tangent) and triangles counter-clockwise from outside (``mesh.indices``)::

    mesh = parvo.scene.torus()
    parvo.draw(fb, program, mesh.attributes, mesh.indices, uniforms, cull_face="back")
"""

from .loaders import load_mesh
from .mesh import Mesh, face_normals, vertex_normals, vertex_tangents
from .primitives import cube, cylinder, plane, torus, uv_sphere
from .teapot import TEAPOT_PARTS, teapot, teapot_patches

__all__ = ["Mesh", "face_normals", "vertex_normals", "vertex_tangents", "plane", "cube",
           "uv_sphere", "cylinder", "torus", "teapot", "teapot_patches", "TEAPOT_PARTS",
           "load_mesh"]
