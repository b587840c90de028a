"""Scenes: meshes, the primitive shapes, the Utah teapot, mesh files, cameras, material kinds,
objects and the :class:`Scene` that :func:`parvo.render` draws.

A :class:`Mesh` holds the vertex arrays a vertex shader reads (``mesh.attributes``: position,
normal, uv, tangent) and triangles counter-clockwise from outside (``mesh.indices``)::

    mesh = parvo.scene.torus()
    parvo.draw(fb, program, mesh.attributes, mesh.indices, uniforms, cull_face="back")

The scene API puts meshes in the world and draws them with the built-in shading programs::

    scene = Scene([Object(mesh, Toon(base_color=(0.2, 0.6, 0.9)), position=(0, 1, 0),
                          outline=dict(width=2))],
                  lights=[PointLight((4, 6, 5)), AmbientLight()],
                  camera=Camera(eye=(0, 2, 6), target=(0, 1, 0)))
    image = parvo.render(scene, 640, 480)

    camera      Camera: look_at with a perspective or orthographic projection
    materials   BlinnPhong, Phong, Toon, Gooch, Unlit: a Material and how it is shaded
    scene       Object (a mesh, a material, a transform, outlines), Scene

Meshes and cameras import without Numba; the material kinds, ``Object`` and ``Scene`` (which
need the shading programs) load on first use.
"""

from importlib import import_module

from .camera import PROJECTIONS, Camera
from .loaders import load_mesh
from .mesh import Mesh, face_normals, vertex_normals, vertex_tangents
from .primitives import cube, cylinder, plane, torus, uv_sphere
from .teapot import TEAPOT_PARTS, teapot, teapot_patches

# Names that need the shading programs (and so Numba) load on first use.
_LAZY = {
    "Object": "scene",
    "Scene": "scene",
    "default_lights": "scene",
    "OUTLINE_DEFAULTS": "scene",
    "BlinnPhong": "materials",
    "Phong": "materials",
    "Toon": "materials",
    "Gooch": "materials",
    "Unlit": "materials",
    "material": "materials",
    "MATERIAL_KINDS": "materials",
    "SHADING_MODES": "materials",
}

__all__ = ["Mesh", "face_normals", "vertex_normals", "vertex_tangents", "plane", "cube",
           "uv_sphere", "cylinder", "torus", "teapot", "teapot_patches", "TEAPOT_PARTS",
           "load_mesh", "Camera", "PROJECTIONS", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'parvo.scene' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
