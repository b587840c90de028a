"""Small fixed scenes whose images must not change: optimisations keep them bit for bit.

``python tests/images.py`` rewrites ``tests/data/reference_images.npz``; do that only for a
deliberate change of what parvo renders, and say so in the commit.
"""

from pathlib import Path

import numpy as np

import parvo
from parvo import transforms as T

REFERENCE = Path(__file__).parent / "data" / "reference_images.npz"


def _textured_floor_and_sphere(program_kind):
    from parvo.shading import AmbientLight, Material, PointLight, programs, uniforms
    from parvo.scene import plane, uv_sphere

    rng = np.random.default_rng(7)
    tex = parvo.Texture(rng.integers(0, 256, (64, 64, 4), dtype=np.uint8), mipmaps=True,
                        min_filter="linear_mipmap_linear", max_anisotropy=4)
    view = T.look_at((0.0, 1.5, 4.0), (0.0, 0.6, 0.0), (0.0, 1.0, 0.0))
    proj = T.perspective(50.0, 1.0, 0.1, 50.0)
    lights = [PointLight(position=(3.0, 5.0, 4.0)), AmbientLight(intensity=0.15)]
    fb = parvo.Framebuffer(96, 96).clear(color=(0.2, 0.3, 0.4, 1.0))
    floor = plane(size=20.0)
    floor.uvs = floor.uvs * 10
    sphere = uv_sphere(24, 12)
    prog = getattr(programs, program_kind)
    for mesh, model, base in ((floor, T.identity(), tex),
                              (sphere, T.translate(0.0, 1.0, 0.0), (0.8, 0.3, 0.2))):
        u = uniforms(view, proj, model, lights, Material(base_color=base, shininess=40.0))
        parvo.draw(fb, prog, mesh.attributes, mesh.indices, u, depth_test="less",
                   cull_face="back")
    return fb


def _blended_triangles():
    rng = np.random.default_rng(3)
    p = rng.uniform(-1.3, 1.3, (240, 4)).astype(np.float32)
    p[:, 3] = np.abs(p[:, 3]) + 0.4
    c = rng.uniform(0, 1, (240, 4)).astype(np.float32)
    fb = parvo.Framebuffer(80, 64).clear(color=(0.0, 0.0, 0.0, 1.0))
    prog = parvo.Program(lambda v, u: {"gl_Position": v.p, "c": v.c}, lambda f, u: f.c)
    parvo.draw(fb, prog, {"p": p, "c": c}, blend="alpha", depth_test="lequal")
    return fb


def render_all():
    """name -> (H, W, 4) uint8 image (and depth as uint16 for the blended scene)."""
    out = {}
    for kind in ("phong", "gouraud", "toon"):
        out[kind] = _textured_floor_and_sphere(kind).to_array()
    fb = _blended_triangles()
    out["blended"] = fb.to_array()
    out["blended_depth"] = np.round(fb.depth_array() * 65535).astype(np.uint16)
    return out


if __name__ == "__main__":
    REFERENCE.parent.mkdir(exist_ok=True)
    np.savez_compressed(REFERENCE, **render_all())
    print("wrote", REFERENCE)
