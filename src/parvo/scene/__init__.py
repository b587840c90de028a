"""Scenes: meshes (and, as they come, cameras, lights, materials and loaders)."""

from .mesh import Mesh, plane, uv_sphere

__all__ = ["Mesh", "plane", "uv_sphere"]
