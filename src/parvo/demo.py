"""The demo scene: a Blinn-Phong sphere above a textured floor that runs to the horizon.

Everything here uses only the public API, with shaders written as NumPy functions, so it is
also an example of how to write them.
"""

import numpy as np

from . import transforms as T
from .framebuffer import Framebuffer
from .pipeline import draw
from .program import Program
from .scene import plane, uv_sphere
from .textures import Texture, texture

__all__ = ["render_demo", "lit_vertex", "blinn_phong_fragment", "textured_fragment",
           "checker_texture"]


def lit_vertex(v, u):
    """Object space to clip space; eye-space position and normal for lighting."""
    p = np.c_[v.position, np.ones(len(v.position), np.float32)]
    eye = p @ u.model_view.T
    return {
        "gl_Position": p @ (u.projection @ u.model_view).T,
        "eye_pos": eye[:, :3],
        "eye_normal": v.normal @ u.normal_matrix.T,
        "uv": v.uv,
    }


def _normalize(a):
    return a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-12)


def _blinn_phong(base, f, u):
    # I = ka + kd max(n.l, 0) + ks max(n.h, 0)^shininess, in eye space (SPEC.md, Shading).
    n = _normalize(f.eye_normal)
    n = np.where(f.front_facing[:, None], n, -n)
    l = _normalize(u.light_eye[None, :] - f.eye_pos)
    v = _normalize(-f.eye_pos)
    h = _normalize(l + v)
    diffuse = np.maximum((n * l).sum(-1), 0.0)[:, None]
    specular = np.maximum((n * h).sum(-1), 0.0)[:, None] ** u.shininess
    rgb = base * (u.ambient + diffuse) + u.specular * specular * (diffuse > 0)
    return np.c_[rgb, np.ones(len(rgb), np.float32)]


def blinn_phong_fragment(f, u):
    """Per-fragment Blinn-Phong with one point light, a uniform base colour."""
    return _blinn_phong(u.color[None, :], f, u)


def textured_fragment(f, u):
    """The floor: a mip-mapped texture, sampled with anisotropic filtering, then lit."""
    return _blinn_phong(texture(u.tex, f.uv)[:, :3], f, u)


def checker_texture(size=1024, checks=8):
    """A checkerboard image (size x size RGB uint8) with ``checks`` squares per side."""
    cell = size // checks
    yy, xx = np.mgrid[0:size, 0:size]
    odd = (xx // cell + yy // cell) % 2
    dark, light = np.array([46, 46, 51]), np.array([230, 230, 219])
    return np.where(odd[..., None] == 1, light, dark).astype(np.uint8)


def render_demo(width=640, height=480):
    """Render the demo scene; returns a :class:`Framebuffer`."""
    fb = Framebuffer(width, height).clear(color=(0.62, 0.74, 0.88, 1.0))
    view = T.look_at((0.0, 1.6, 4.5), (0.0, 0.7, 0.0), (0.0, 1.0, 0.0))
    projection = T.perspective(45.0, width / height, 0.1, 200.0)
    light_eye = (view @ np.array([4.0, 6.0, 5.0, 1.0], np.float32))[:3]
    common = dict(projection=projection, light_eye=light_eye, ambient=0.12, specular=0.6)

    floor = plane(size=200.0)
    model = T.identity()
    mv = view @ model
    floor_tex = Texture(checker_texture(), mipmaps=True, min_filter="linear_mipmap_linear",
                        max_anisotropy=16)
    floor.uvs *= 12.5  # the 8 x 8 texture repeated: 100 squares across the 200-unit floor
    draw(fb, Program(lit_vertex, textured_fragment), floor.attributes, floor.indices,
         dict(common, model_view=mv, normal_matrix=T.normal_matrix(mv), tex=floor_tex,
              shininess=16.0, specular=0.1),
         depth_test="less", cull_face="back")

    sphere = uv_sphere(64, 32)
    model = T.translate(0.0, 1.0, 0.0)
    mv = view @ model
    draw(fb, Program(lit_vertex, blinn_phong_fragment), sphere.attributes, sphere.indices,
         dict(common, model_view=mv, normal_matrix=T.normal_matrix(mv),
              color=np.array([0.85, 0.25, 0.2], np.float32), shininess=48.0),
         depth_test="less", cull_face="back")
    return fb
