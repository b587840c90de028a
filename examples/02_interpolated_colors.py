"""Lesson 2: varyings.

Whatever the vertex shader returns besides gl_Position is interpolated across the triangle:
here one colour per corner. The right half draws the same triangle with ``flat``
interpolation: every fragment takes the provoking (last) vertex's colour.
"""

import numpy as np

import parvo


def vertex(v, u):
    return {"gl_Position": v.position + u.offset, "color": v.color}


def fragment(f, u):
    return f.color


positions = np.array([[-0.45, -0.7, 0, 1], [0.45, -0.7, 0, 1], [0.0, 0.7, 0, 1]], np.float32)
colors = np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]], np.float32)
fb = parvo.Framebuffer(512, 256).clear(color=(0.1, 0.1, 0.1, 1))
attributes = {"position": positions, "color": colors}
parvo.draw(fb, parvo.Program(vertex, fragment), attributes,
           uniforms={"offset": np.array([-0.5, 0, 0, 0], np.float32)})
parvo.draw(fb, parvo.Program(vertex, fragment, qualifiers={"color": "flat"}), attributes,
           uniforms={"offset": np.array([0.5, 0, 0, 0], np.float32)})
print("wrote", fb.save("02_interpolated_colors.png"))
