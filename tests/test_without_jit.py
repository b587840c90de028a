"""NUMBA_DISABLE_JIT=1 runs every kernel as plain Python, with the same image."""

import os
import subprocess
import sys

import numpy as np

SCRIPT = """
import sys
import numba
import numpy as np
import parvo
P = np.array([[-0.9, -0.9, 0, 1], [0.9, -0.9, 0, 1], [0, 0.9, 0, 1]], np.float32)
uv = np.array([[0, 0], [1, 0], [0.5, 1]], np.float32)
rng = np.random.default_rng(0)
tex = parvo.Texture(rng.integers(0, 255, (16, 16, 3), dtype=np.uint8), mipmaps=True,
                    min_filter="linear_mipmap_linear", max_anisotropy=4)
prog = parvo.Program(lambda v, u: {"gl_Position": v.p, "uv": v.uv},
                     lambda f, u: parvo.texture(u.tex, f.uv))
fb = parvo.Framebuffer(20, 20).clear()
parvo.draw(fb, prog, {"p": P, "uv": uv}, uniforms={"tex": tex}, depth_test="less")
parvo.draw(fb, prog, {"p": P, "uv": uv}, uniforms={"tex": tex}, blend="alpha")
@numba.njit(nogil=True)  # a compiled shader; plain Python (on NumPy's inputs) without JIT
def jit_fragment(f, u):
    out = parvo.texture(u.tex, f.uv)
    for i in range(len(out)):
        out[i, 3] = 1.0 if f.front_facing[i] else 0.5
    return out
fbj = parvo.Framebuffer(20, 20).clear()
parvo.draw(fbj, parvo.Program(prog.vertex, jit_fragment), {"p": P, "uv": uv},
           uniforms={"tex": tex}, depth_test="less")
ewa = parvo.textures.textureEWA(tex, rng.uniform(0, 1, (8, 2)))
scene = parvo.Scene([parvo.Object(parvo.scene.uv_sphere(8, 4), parvo.Phong(), outline=True)])
img = np.asarray(parvo.render(scene, 24, 16))
np.savez(sys.argv[1], fb=fb.to_array(), fbj=fbj.to_array(), ewa=ewa, img=img)
"""


def _run(tmp_path, disable_jit):
    out = tmp_path / f"jit{disable_jit}.npz"
    env = dict(os.environ, NUMBA_DISABLE_JIT="1" if disable_jit else "0")
    r = subprocess.run([sys.executable, "-c", SCRIPT, str(out)], env=env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return np.load(out)


def test_plain_python_kernels_give_the_same_images(tmp_path):
    plain, compiled = _run(tmp_path, True), _run(tmp_path, False)
    for name in ("fb", "fbj", "img"):
        assert np.array_equal(plain[name], compiled[name]), name
    # EWA's Gaussian weights call exp(), whose last bit may differ between Python's libm
    # and LLVM's.
    np.testing.assert_allclose(plain["ewa"], compiled["ewa"], rtol=0, atol=1e-6)
    assert plain["fb"].std() > 0 and plain["fbj"].std() > 0  # something was drawn
