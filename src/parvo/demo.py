"""The demo scene, the lecture's showcase, made with the scene API.

A textured floor runs to the horizon (a mip-mapped checkerboard, sampled with anisotropic
filtering); on it stand two spheres of the same coarse mesh and the same material, lit by the
same light, Gouraud-shaded on the left and Phong-shaded beside it, so the one difference is
where the lighting runs: at the vertices, where the tight highlight falls between them and
smears into a polygon, or at the fragments, where it is round; on the right a toon teapot with
outlines. ``parvo demo`` renders it::

    parvo demo -o demo.png --size 640x480

The floor's material is a texture; everything else is a constant colour. The shaders are the
built-in programs of :mod:`parvo.shading.programs`, drawn by :func:`parvo.render`.
"""

import numpy as np

from .rendering import render
from .scene import BlinnPhong, Camera, Object, Scene, Toon, plane, teapot, uv_sphere
from .shading import AmbientLight, PointLight
from .textures import Texture

__all__ = ["render_demo", "demo_scene", "checker_texture"]


def checker_texture(size=1024, checks=8):
    """A checkerboard image (size x size RGB uint8) with ``checks`` squares per side."""
    cell = size // checks
    yy, xx = np.mgrid[0:size, 0:size]
    odd = (xx // cell + yy // cell) % 2
    dark, light = np.array([46, 46, 51]), np.array([230, 230, 219])
    return np.where(odd[..., None] == 1, light, dark).astype(np.uint8)


_FLOOR_TEXTURE = None


def _floor_texture():
    # Built once per process: the mip pyramid of a 1024² image is the demo's slowest setup.
    global _FLOOR_TEXTURE
    if _FLOOR_TEXTURE is None:
        _FLOOR_TEXTURE = Texture(checker_texture(), mipmaps=True,
                                 min_filter="linear_mipmap_linear", max_anisotropy=16)
    return _FLOOR_TEXTURE


def demo_scene(outline_width=2.0):
    """The demo :class:`~parvo.scene.Scene`: floor, Gouraud and Phong spheres, toon teapot."""
    floor = plane(size=200.0)
    floor.uvs *= 12.5  # the 8 x 8 texture repeated: 100 squares across the 200-unit floor

    # Coarse spheres and a tight highlight show where Gouraud and Phong shading differ.
    sphere = uv_sphere(16, 8, radius=0.62)
    red = dict(base_color=(0.8, 0.16, 0.12), specular=(0.9, 0.9, 0.9), shininess=90.0)

    objects = [
        Object(floor, BlinnPhong(base_color=_floor_texture(), specular=0.1, shininess=16.0),
               name="floor"),
        Object(sphere, BlinnPhong(**red), position=(-1.6, 0.62, 0.5), shading="gouraud",
               name="gouraud sphere"),
        Object(sphere, BlinnPhong(**red), position=(-0.15, 0.62, 0.5), shading="phong",
               name="phong sphere"),
        Object(teapot(8), Toon(base_color=(0.15, 0.5, 0.85), specular=(0.6, 0.6, 0.6),
                               shininess=40.0, bands=3),
               position=(1.65, 0.0, -0.6), rotation=(0.0, -30.0, 0.0), scale=0.4,
               outline=dict(width=outline_width, color=(0.05, 0.05, 0.1)), name="toon teapot"),
    ]
    lights = [PointLight(position=(3.0, 6.0, 6.0)), AmbientLight(intensity=0.18)]
    camera = Camera(eye=(0.0, 2.0, 6.0), target=(0.0, 0.55, 0.0), fov=40.0, far=200.0)
    return Scene(objects, lights, camera, background=(0.62, 0.74, 0.88))


def render_demo(width=640, height=480):
    """Render the demo scene; returns a :class:`parvo.Image` (``to_array()``, ``save``)."""
    # Outlines 2 pixels wide at 480 rows, in proportion at other sizes.
    return render(demo_scene(outline_width=max(1.0, 2.0 * height / 480)), width, height)
