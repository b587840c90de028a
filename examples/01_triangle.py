"""Lesson 1: one triangle.

The smallest complete draw: a vertex shader that passes clip coordinates through, a fragment
shader that returns one colour, and a framebuffer saved as a PNG.
"""

import numpy as np

import parvo


def vertex(v, u):
    return {"gl_Position": v.position}


def fragment(f, u):
    return np.tile([1.0, 0.6, 0.1, 1.0], (len(f), 1))


positions = np.array([[-0.8, -0.8, 0, 1], [0.8, -0.8, 0, 1], [0.0, 0.8, 0, 1]], np.float32)
fb = parvo.Framebuffer(256, 256).clear(color=(0.1, 0.1, 0.15, 1))
parvo.draw(fb, parvo.Program(vertex, fragment), {"position": positions})
print("wrote", fb.save("01_triangle.png"))
