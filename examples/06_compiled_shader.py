"""Lesson 6: a fragment shader compiled by Numba.

One shader written twice: a texture lit by a directional light, once with NumPy (whole arrays
at a time, a temporary array for every step) and once as a loop over the fragments compiled
by ``numba.njit``. parvo calls both the same way, on chunks of 2x2 quads; the compiled one
gets its inputs as named tuples (``parvo.jit``), and ``parvo.texture`` works inside it. The
arithmetic is the same, float32 step for step, so the images are the same bit for bit.
"""

import time

import numba
import numpy as np

import parvo
from parvo import transforms as T
from parvo.scene import uv_sphere

yy, xx = np.mgrid[0:256, 0:256]
checker = (xx // 32 + yy // 32) % 2
image = np.stack([60 + 180 * checker, 90 + 60 * checker, 200 - 120 * checker], axis=-1)
sphere = uv_sphere(96, 48)
view = T.look_at((0, 0.8, 3.0), (0, 0, 0), (0, 1, 0))
light = np.array([0.5, 0.7, 0.6], np.float32)
uniforms = {"mvp": T.perspective(40.0, 1.0, 0.1, 10.0) @ view,
            "normal_matrix": T.normal_matrix(view), "light": light / np.linalg.norm(light),
            "ambient": np.float32(0.15), "tex": parvo.Texture(image.astype(np.uint8), mipmaps=True)}


def vertex(v, u):
    p = np.c_[v.position, np.ones(len(v.position), np.float32)]
    return {"gl_Position": p @ u.mvp.T, "normal": v.normal @ u.normal_matrix.T, "uv": v.uv}


def numpy_fragment(f, u):
    n = f.normal / np.linalg.norm(f.normal, axis=1, keepdims=True)
    d = np.maximum((n * u.light).sum(axis=1), np.float32(0.0))
    return parvo.texture(u.tex, f.uv * np.float32(4.0))[:, :3] * (u.ambient + d)[:, None]


# nogil: chunks are shaded on every thread at once; error_model="numpy": a division by zero
# gives inf or NaN, as in NumPy, instead of raising ZeroDivisionError.
@numba.njit(nogil=True, cache=True, error_model="numpy")
def compiled_fragment(f, u):
    base = parvo.texture(u.tex, f.uv * np.float32(4.0))
    out = np.empty((len(f.helper), 3), np.float32)
    for i in range(len(out)):
        x, y, z = f.normal[i, 0], f.normal[i, 1], f.normal[i, 2]
        r = np.sqrt(x * x + y * y + z * z)
        d = max((x / r) * u.light[0] + (y / r) * u.light[1] + (z / r) * u.light[2],
                np.float32(0.0))
        for c in range(3):
            out[i, c] = base[i, c] * (u.ambient + d)
    return out


def render(fragment):
    fb = parvo.Framebuffer(512, 512).clear(color=(0.1, 0.1, 0.12, 1))
    parvo.draw(fb, parvo.Program(vertex, fragment), sphere.attributes, sphere.indices, uniforms,
               depth_test="less", cull_face="back")
    return fb.to_array()


images = {}
for name, fragment in (("NumPy", numpy_fragment), ("compiled", compiled_fragment)):
    t0 = time.perf_counter()
    images[name] = render(fragment)  # the compiled shader is compiled here, the first time
    t1 = time.perf_counter()
    render(fragment)
    t2 = time.perf_counter()
    print(f"{name:8s} shader: first frame {t1 - t0:.2f} s, next frame {1e3 * (t2 - t1):.0f} ms")
print("same image:", np.array_equal(images["NumPy"], images["compiled"]))

from PIL import Image  # noqa: E402

Image.fromarray(images["compiled"]).save("06_compiled_shader.png")
print("wrote 06_compiled_shader.png")
