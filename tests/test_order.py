"""Program(order="F"): a NumPy fragment shader's arrays in Fortran order, the same images."""

import numba
import numpy as np
import pytest

import parvo
from parvo import transforms as T
from parvo.errors import ShaderError, StateError
from parvo.interpolation import dFdx, dFdxCoarse, dFdy, fwidth
from parvo.scene import plane, uv_sphere
from parvo.shading import AmbientLight, PointLight, lighting, normalize, pack_lights, shade
from parvo.shading.models import dot

VIEW = T.look_at((0.0, 1.4, 3.5), (0.0, 0.5, 0.0), (0.0, 1.0, 0.0))
PROJ = T.perspective(50.0, 1.0, 0.1, 50.0)
RNG = np.random.default_rng(11)
TEX = parvo.Texture(RNG.integers(0, 256, (64, 64, 4), dtype=np.uint8), mipmaps=True,
                    min_filter="linear_mipmap_linear")
TEX_CLAMP = parvo.Texture(RNG.integers(0, 256, (32, 32, 4), dtype=np.uint8), mipmaps=True,
                          min_filter="nearest_mipmap_linear", wrap_s="clamp_to_edge",
                          wrap_t="mirrored_repeat")


def vertex(v, u):
    p = np.c_[v.position, np.ones(len(v.position), np.float32)]
    eye = p @ u.mv.T
    return {"gl_Position": p @ (PROJ @ u.mv).T, "eye_pos": eye[:, :3],
            "eye_normal": v.normal @ T.normal_matrix(u.mv).T, "uv": v.uv,
            "height": v.position[:, 1], "tint": np.c_[v.normal, v.uv[:, :1]],
            "flat_n": v.normal}


def numpy_blinn_phong(f, u):
    # Broadcasting of (F, 1) against (F, 3), np.where, sums over rows, a power, np.c_.
    def unit(a):
        return a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-12)

    n = unit(f.eye_normal)
    n = np.where(f.front_facing[:, None], n, -n)
    light = unit(u.light_eye[None, :] - f.eye_pos)
    h = unit(light + unit(-f.eye_pos))
    d = np.maximum((n * light).sum(-1), 0.0)[:, None]
    s = np.maximum((n * h).sum(-1), 0.0)[:, None] ** 24.0 * (d > 0)
    base = parvo.texture(TEX, f.uv)[:, :3]
    return np.c_[base * (0.1 + d) + 0.5 * s, np.ones(len(d), np.float32)]


def library_shading(f, u):
    n = np.where(f.front_facing[:, None], f.eye_normal, -f.eye_normal)
    d, s = lighting(u.lights, f.eye_pos, n, 32.0)
    base = parvo.texture(TEX, f.uv, 0.5)[:, :3] * parvo.texture(TEX_CLAMP, f.uv * 3.0)[:, :3]
    return base * d + 0.4 * s  # (F, 3): alpha 1


def derivatives_and_builtins(f, u):
    # Derivatives, explicit levels and gradients, gl_FragCoord, the scalar, 4-wide and flat
    # varyings, and a discard (the draw then runs in primitive order).
    w = fwidth(f.uv)
    lod = parvo.textureLod(TEX, f.uv, 1.5)
    grad = parvo.textureGrad(TEX, f.uv, dFdx(f.uv), dFdy(f.uv) * 2.0)
    rgb = (lod[:, :3] + grad[:, :3]) * 0.5 + w.sum(-1, keepdims=True)
    rgb = rgb * (0.5 + 0.5 * normalize(f.flat_n)) + dFdxCoarse(f.tint)[:, :3]
    rgb = rgb + (f.frag_coord[:, :2] * 0.001).sum(-1, keepdims=True) * f.height[:, None]
    f.discard(f.frag_coord[:, 0] % 17 < 2)
    return np.c_[rgb, f.tint[:, 3:] * 0.5 + 0.5]


def _scene():
    light_world = np.array([3.0, 5.0, 4.0, 1.0], np.float32)
    lights = pack_lights([PointLight(position=light_world[:3]), AmbientLight(intensity=0.1)],
                         VIEW)
    out = []
    ground = plane(size=8.0)
    ground.uvs = ground.uvs * 4.0
    for mesh, model in ((ground, T.identity()), (uv_sphere(32, 16), T.translate(0, 0.8, 0))):
        mv = VIEW @ model
        out.append((mesh, dict(mv=mv, light_eye=(VIEW @ light_world)[:3], lights=lights)))
    return out


def _render(fragment, order, **state):
    prog = parvo.Program(vertex, fragment, qualifiers={"flat_n": "flat", "height":
                                                       "noperspective"}, order=order)
    fb = parvo.Framebuffer(72, 64).clear(color=(0.1, 0.1, 0.1, 1.0))
    for mesh, u in _scene():
        parvo.draw(fb, prog, mesh.attributes, mesh.indices, u, depth_test="less",
                   cull_face="back", **state)
    return fb


@pytest.mark.parametrize("fragment", [numpy_blinn_phong, library_shading,
                                      derivatives_and_builtins])
@pytest.mark.parametrize("state", [{}, {"blend": "alpha"}])
def test_order_f_gives_the_images_of_order_c_bit_for_bit(fragment, state):
    c = _render(fragment, "C", **state)
    f = _render(fragment, "F", **state)
    assert np.array_equal(c.color.view(np.uint32), f.color.view(np.uint32))
    assert np.array_equal(c.depth, f.depth)
    assert np.array_equal(c.to_array(), f.to_array())
    assert (c.to_array()[..., :3] > 40).any()  # something lit was drawn


@pytest.mark.parametrize("threads", [1, 2])
def test_order_f_is_the_same_on_one_thread_and_on_all(threads):
    before = parvo.get_num_threads()
    parvo.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    try:
        image = _render(library_shading, "F").to_array()
    finally:
        parvo.set_num_threads(before)
    assert np.array_equal(image, _render(library_shading, "C").to_array())


@pytest.mark.parametrize("order", ["C", "F"])
def test_a_shader_gets_its_arrays_in_the_programs_order(order):
    seen = {}

    def fragment(f, u):
        for name in ("eye_pos", "uv", "tint", "frag_coord"):
            a = getattr(f, name)
            seen[name] = (a.flags.c_contiguous, a.flags.f_contiguous)
        seen["height"] = f.height.ndim
        seen["texture"] = parvo.texture(TEX, f.uv).flags.f_contiguous
        return f.tint

    _render(fragment, order)
    fortran = order == "F"
    for name in ("eye_pos", "uv", "tint", "frag_coord"):
        assert seen[name] == (not fortran, fortran), name
    assert seen["height"] == 1  # scalar varyings stay (F,)
    assert seen["texture"] == fortran


def test_shader_side_functions_answer_in_the_order_of_their_input():
    n = 64
    uv = RNG.uniform(-2, 2, (n, 2)).astype(np.float32)
    v = RNG.normal(size=(n, 3)).astype(np.float32)
    p = RNG.normal(size=(n, 3)).astype(np.float32) - np.float32([0, 0, 4])
    lights = pack_lights([PointLight(position=(1.0, 2.0, 3.0)), AmbientLight(intensity=0.2)],
                         VIEW)
    calls = {
        "texture": lambda a: parvo.texture(TEX, a[0]),
        "texture, clamped": lambda a: parvo.texture(TEX_CLAMP, a[0]),
        "textureLod": lambda a: parvo.textureLod(TEX, a[0], 0.7),
        "textureGrad": lambda a: parvo.textureGrad(TEX, a[0], dFdx(a[0]), dFdy(a[0])),
        "textureQueryLod": lambda a: parvo.textureQueryLod(TEX, a[0]),
        "normalize": lambda a: normalize(a[1]),
        "lighting": lambda a: lighting(lights, a[2], a[1], 16.0)[1],
        "shade": lambda a: shade(lights, a[2], a[1], base_color=a[1] * 0.5),
        "dFdxCoarse": lambda a: dFdxCoarse(a[1]),
    }
    inputs_c = (uv * 3, v, p)
    inputs_f = tuple(np.asfortranarray(a) for a in inputs_c)
    previous = parvo.get_num_threads()
    parvo.set_num_threads(1)  # texture()'s path in a shader's chunk
    try:
        for name, call in calls.items():
            c, f = call(inputs_c), call(inputs_f)
            assert c.flags.c_contiguous and f.flags.f_contiguous and not f.flags.c_contiguous, \
                name
            assert np.array_equal(c.view(np.uint32), f.view(np.uint32)), name
    finally:
        parvo.set_num_threads(previous)
    d = dot(inputs_f[1], inputs_f[2])
    assert d.shape == (n,) and np.array_equal(d, dot(v, p))


def test_order_is_checked():
    with pytest.raises(StateError, match=r"order='K' is not accepted; use one of \('C', 'F'\)"):
        parvo.Program(vertex, numpy_blinn_phong, order="K")

    @numba.njit
    def compiled(f, u):
        return f.tint

    with pytest.raises(ShaderError, match="order='F' is for NumPy fragment shaders"):
        parvo.Program(vertex, compiled, order="F")
    assert "order='F'" in repr(parvo.Program(vertex, numpy_blinn_phong, order="F"))
    assert "order" not in repr(parvo.Program(vertex, numpy_blinn_phong))
