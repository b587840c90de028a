"""Lesson 3: a mesh in 3D, with the depth test.

Object -> world -> eye -> clip with parvo.transforms, a sphere lit by its normals, and the
depth test so nearer fragments hide farther ones. Eight frames of a rotation, side by side.
"""

import numpy as np

import parvo
from parvo import transforms as T
from parvo.scene import uv_sphere


def vertex(v, u):
    p = np.c_[v.position, np.ones(len(v.position), np.float32)]
    return {"gl_Position": p @ u.mvp.T, "normal": v.normal @ u.normal_matrix.T}


def fragment(f, u):
    n = f.normal / np.linalg.norm(f.normal, axis=1, keepdims=True)
    light = np.array([0.4, 0.6, 0.7]) / np.linalg.norm([0.4, 0.6, 0.7])
    d = np.maximum(n @ light, 0.0)[:, None]
    # Lambert, plus the normal's direction as colour so the rotation is visible.
    rgb = (0.1 + 0.9 * d) * (0.55 + 0.45 * n)
    return np.c_[rgb, np.ones(len(d))]


mesh = uv_sphere(24, 12)
frames = []
for k in range(8):
    fb = parvo.Framebuffer(160, 160).clear(color=(0.05, 0.05, 0.08, 1))
    model = T.rotate(k * 45.0, (0.3, 1.0, 0.2)) @ T.scale(1.0, 0.6, 0.8)
    view = T.look_at((0, 0, 3.2), (0, 0, 0), (0, 1, 0))
    mv = view @ model
    mvp = T.perspective(45.0, 1.0, 0.5, 10.0) @ mv
    # A squashed sphere, so the rotation shows; the normal matrix keeps its normals right.
    parvo.draw(fb, parvo.Program(vertex, fragment), mesh.attributes, mesh.indices,
               {"mvp": mvp, "normal_matrix": T.normal_matrix(mv)},
               depth_test="less", cull_face="back")
    frames.append(fb.to_array())

from PIL import Image  # noqa: E402

Image.fromarray(np.concatenate(frames, axis=1)).save("03_rotating_mesh.png")
print("wrote 03_rotating_mesh.png")
