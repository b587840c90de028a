"""Lesson 4: perspective-correct interpolation, and what happens without it.

A checkerboard on a floor quad that recedes from the camera. Left: the texture coordinate is
interpolated perspective-correctly (GL's default, eq. 14.9: the "homography" of the lecture).
Right: the same coordinate declared ``noperspective``, interpolated linearly in window space,
so the checks bend along the diagonal where the quad's two triangles meet.
"""

import numpy as np

import parvo
from parvo import transforms as T


def vertex(v, u):
    p = np.c_[v.position, np.ones(len(v.position), np.float32)]
    return {"gl_Position": p @ u.mvp.T, "uv": v.uv}


def fragment(f, u):
    cells = np.floor(f.uv * 8).astype(int).sum(axis=1) % 2
    c = 0.15 + 0.8 * cells[:, None]
    return np.c_[c, c * 0.9 + 0.05, c * 0.7 + 0.1, np.ones(len(c))]


positions = np.array([[-1, 0, 1], [1, 0, 1], [1, 0, -1], [-1, 0, -1]], np.float32)
uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
indices = np.array([[0, 1, 2], [0, 2, 3]])
mvp = T.perspective(50.0, 1.0, 0.1, 10.0) @ T.look_at((0, 0.55, 1.5), (0, 0, -0.3), (0, 1, 0))
images = []
for qualifier in ("smooth", "noperspective"):
    fb = parvo.Framebuffer(320, 320).clear(color=(0.1, 0.1, 0.1, 1))
    prog = parvo.Program(vertex, fragment, qualifiers={"uv": qualifier})
    parvo.draw(fb, prog, {"position": positions, "uv": uv}, indices, {"mvp": mvp})
    images.append(fb.to_array())

from PIL import Image  # noqa: E402

Image.fromarray(np.concatenate(images, axis=1)).save("04_perspective_correct.png")
print("wrote 04_perspective_correct.png")
