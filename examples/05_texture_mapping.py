"""Lesson 5: texture mapping and MIP mapping.

A checkerboard image on a floor that runs to the horizon, sampled three ways: GL_LINEAR with
no mipmaps (minification aliases into moire), trilinear MIP mapping (Williams 1983: the
level whose texels are about one pixel in size), and the mip levels themselves shown as
colours, the classic picture of which level each pixel reads.
"""

import numpy as np

import parvo
from parvo import transforms as T
from parvo.textures import LEVEL_COLORS

yy, xx = np.mgrid[0:256, 0:256]
checker = ((xx // 32 + yy // 32) % 2 * 200 + 40).astype(np.uint8)
image = np.stack([checker, checker, checker * 0.9], axis=-1).astype(np.uint8)

positions = np.array([[-1, 0, 1], [1, 0, 1], [1, 0, -1], [-1, 0, -1]], np.float32) * 60
uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32) * 30
indices = np.array([[0, 1, 2], [0, 2, 3]])
mvp = T.perspective(50.0, 1.25, 0.1, 200.0) @ T.look_at((0, 1.5, 2), (0, 1.0, -10), (0, 1, 0))


def vertex(v, u):
    p = np.c_[v.position, np.ones(len(v.position), np.float32)]
    return {"gl_Position": p @ u.mvp.T, "uv": v.uv}


def fragment(f, u):
    return parvo.texture(u.tex, f.uv)


linear = parvo.Texture(image, min_filter="linear")
trilinear = parvo.Texture(image, mipmaps=True, min_filter="linear_mipmap_linear")
# Level i of a 256 x 256 texture is solid LEVEL_COLORS[i]: glTexImage2D once per level.
levels = [np.tile(LEVEL_COLORS[i % len(LEVEL_COLORS)], (256 >> i, 256 >> i, 1)) for i in range(9)]
coloured = parvo.Texture.from_levels(levels, min_filter="linear_mipmap_linear")

images = []
for tex in (linear, trilinear, coloured):
    fb = parvo.Framebuffer(300, 240).clear(color=(0.55, 0.7, 0.9, 1))
    parvo.draw(fb, parvo.Program(vertex, fragment), {"position": positions, "uv": uv}, indices,
               {"mvp": mvp, "tex": tex})
    images.append(fb.to_array())

from PIL import Image  # noqa: E402

Image.fromarray(np.concatenate(images, axis=1)).save("05_texture_mapping.png")
print("wrote 05_texture_mapping.png")
