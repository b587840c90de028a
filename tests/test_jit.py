"""Fragment shaders compiled by Numba (parvo.jit): the same images as NumPy shaders."""

import pickle

import numba
import numpy as np
import pytest

import parvo
import parvo.jit
from parvo.jit import fragment_inputs, uniform_inputs
from parvo.shading import (blinn_phong, dot, lambert, lighting, normalize, phong, reflect,
                           shade)

RNG = np.random.default_rng(7)
TEX = parvo.Texture(RNG.integers(0, 256, (32, 32, 4), dtype=np.uint8), mipmaps=True,
                    min_filter="linear_mipmap_linear", max_anisotropy=4)
# A triangle leaning away from the camera, so the level of detail changes across it.
P = np.array([[-0.9, -0.9, 0.2, 1.0], [2.7, -2.7, 0.0, 3.0], [0.0, 2.4, 1.0, 3.0]], np.float32)
UV = np.array([[0, 0], [3, 0], [1, 4]], np.float32)
SHADE = np.array([0.2, 1.0, 0.6], np.float32)


def vertex(v, u):
    return {"gl_Position": v.p, "uv": v.uv, "shade": v.shade}


def numpy_fragment(f, u):
    base = parvo.texture(u.tex, f.uv)
    out = base * f.shade[:, None]
    out[:, 3] = parvo.fwidth(f.uv)[:, 0] * u.gain
    f.discard(f.frag_coord[:, 0] < u.cut)
    return out


@numba.njit(nogil=True)
def compiled_fragment(f, u):
    base = parvo.texture(u.tex, f.uv)
    width = parvo.fwidth(f.uv)
    out = np.empty((len(f.helper), 4), np.float32)
    for i in range(len(out)):
        for c in range(4):
            out[i, c] = base[i, c] * f.shade[i]
        out[i, 3] = width[i, 0] * u.gain
        if f.frag_coord[i, 0] < u.cut:
            f.discarded[i] = True
    return out


@numba.njit  # holds the GIL: its chunks are shaded one at a time
def compiled_no_nogil(f, u):
    return parvo.texture(u.tex, f.uv)


def _draw(fragment, size=48, **state):
    fb = parvo.Framebuffer(size, size).clear(color=(0.1, 0.2, 0.3, 1.0))
    stats = parvo.draw(fb, parvo.Program(vertex, fragment), {"p": P, "uv": UV, "shade": SHADE},
                       uniforms={"tex": TEX, "gain": np.float32(0.25), "cut": 9.0,
                                 "unused": [1, 2, 3]}, **state)
    return fb.to_array(), stats


@pytest.mark.parametrize("state", [dict(depth_test="less"), dict(blend="alpha")])
def test_compiled_shader_gives_the_numpy_shaders_image(state):
    want, want_stats = _draw(numpy_fragment, **state)
    got, got_stats = _draw(compiled_fragment, **state)
    assert np.array_equal(got, want)
    assert got_stats == want_stats
    assert got_stats.discarded > 0 and got_stats.fragments > 500
    assert len(np.unique(want.reshape(-1, 4), axis=0)) > 100  # textured, not flat


def test_compiled_shader_images_do_not_depend_on_threads():
    threads = parvo.get_num_threads()
    try:
        parvo.set_num_threads(1)
        one = _draw(compiled_fragment, size=300, depth_test="less")[0]
        parvo.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        every = _draw(compiled_fragment, size=300, depth_test="less")[0]
        held = _draw(compiled_no_nogil, size=300, depth_test="less")[0]
    finally:
        parvo.set_num_threads(threads)
    assert np.array_equal(one, every)
    assert np.array_equal(held, _draw(lambda f, u: parvo.texture(u.tex, f.uv), size=300,
                                      depth_test="less")[0])


# The compiled chunk loop of an opaque draw (parvo._kernels.chunks): chunks of a few quads, so
# that a draw has many, shared out between the threads.

@numba.njit(nogil=True)
def _rgb64(f, u):
    # (F, 3) float64 with values out of [0, 1]: converted to float32, clamped, alpha 1.
    out = np.empty((len(f.helper), 3))
    for i in range(len(out)):
        out[i, 0] = f.uv[i, 0] - 0.5
        out[i, 1] = f.uv[i, 1] * 0.3
        out[i, 2] = f.shade[i] * 1.7 + f.primitive_id[i] + f.front_facing[i]
    return out


def _rgb64_numpy(f, u):
    uv, shade = f.uv.astype(np.float64), f.shade.astype(np.float64)  # as Numba computes
    return np.stack([uv[:, 0] - 0.5, uv[:, 1] * 0.3, shade * 1.7 + f.primitive_id
                     + f.front_facing], axis=1)


@numba.njit(nogil=True)
def _fails_late(f, u):
    # Raises in the chunks of the upper rows only, after others may have been written.
    for i in range(len(f.helper)):
        if f.frag_coord[i, 1] > u.cut:
            raise ValueError("shader failed")
    return parvo.texture(u.tex, f.uv)


@numba.njit(nogil=True)
def _wrong_shape_late(f, u):
    n = len(f.helper)
    return np.zeros((n - 4 if f.frag_coord[0, 1] > u.cut else n, 4), np.float32)


@numba.njit(nogil=True)
def _discards_late(f, u):
    out = parvo.texture(u.tex, f.uv)
    for i in range(len(f.helper)):
        if f.frag_coord[i, 1] > u.cut and f.frag_coord[i, 0] < 45.0:
            f.discarded[i] = True
    return out


def _discards_late_numpy(f, u):
    f.discard((f.frag_coord[:, 1] > u.cut) & (f.frag_coord[:, 0] < 45.0))
    return parvo.texture(u.tex, f.uv)


ATTRS = {"p": P, "uv": UV, "shade": SHADE}


def _first_draw(cut):
    """A framebuffer with a first draw in it (so a second one replaces colours, not the
    clear), and what it holds."""
    fb = parvo.Framebuffer(96, 96).clear(color=(0.1, 0.2, 0.3, 1.0))
    parvo.draw(fb, parvo.Program(vertex, compiled_fragment), ATTRS, depth_test="less",
               uniforms={"tex": TEX, "gain": np.float32(0.5), "cut": cut})
    return fb, (fb.color.copy(), fb.depth.copy())


def _second_draw(fb, fragment, cut, threads, **state):
    """A draw over the first one, with ``threads`` threads: a mirrored triangle that covers
    part of it."""
    flipped = dict(ATTRS, p=P * np.array([-1, 1, 0.5, 1], np.float32))
    saved = parvo.get_num_threads()
    try:
        parvo.set_num_threads(threads)
        return parvo.draw(fb, parvo.Program(vertex, fragment), flipped, depth_test="less",
                          uniforms={"tex": TEX, "gain": np.float32(0.5), "cut": cut}, **state)
    finally:
        parvo.set_num_threads(saved)


def _both_draws(fragment, cut, threads, **state):
    fb, _ = _first_draw(cut)
    return fb, _second_draw(fb, fragment, cut, threads, **state)


@pytest.fixture
def small_chunks(monkeypatch):
    from parvo import pipeline

    monkeypatch.setattr(pipeline, "COMPILED_CHUNK_QUADS", 4)


THREADS = [1, numba.config.NUMBA_NUM_THREADS]


@pytest.mark.parametrize("threads", THREADS)
@pytest.mark.parametrize("state", [{}, dict(color_mask=(True, False, True, False))])
def test_compiled_chunks_give_the_numpy_shaders_image(small_chunks, threads, state):
    got, got_stats = _both_draws(_rgb64, 0.0, threads, **state)
    want, want_stats = _both_draws(_rgb64_numpy, 0.0, threads, **state)
    assert np.array_equal(got.color, want.color) and np.array_equal(got.depth, want.depth)
    assert got_stats == want_stats and got_stats.quads > 100  # many chunks
    assert got_stats.path == "visibility"
    assert (got.color == 0).any() and (got.color == 1).any()  # clamped


@pytest.mark.parametrize("threads", THREADS)
def test_compiled_chunks_that_discard_give_the_ordered_image(small_chunks, threads):
    got, got_stats = _both_draws(_discards_late, 60.0, threads)
    want, want_stats = _both_draws(_discards_late_numpy, 60.0, threads)
    assert got_stats.path == "ordered" and got_stats.discarded > 0
    assert np.array_equal(got.color, want.color) and np.array_equal(got.depth, want.depth)


@pytest.mark.parametrize("threads", THREADS)
@pytest.mark.parametrize("fragment, error, match", [
    (_fails_late, ValueError, "shader failed"),
    (_wrong_shape_late, parvo.ShaderError, r"must return a numeric \(16, 4\) RGBA or "
                                           r"\(16, 3\) RGB array .*got shape \(12, 4\)"),
])
def test_compiled_chunks_that_fail_leave_the_framebuffer(small_chunks, threads, fragment,
                                                         error, match):
    fb, (color, depth) = _first_draw(60.0)
    with pytest.raises(error, match=match):
        _second_draw(fb, fragment, 60.0, threads)
    assert np.array_equal(fb.color, color) and np.array_equal(fb.depth, depth)


@numba.njit
def _one_channel(f, u):
    return np.zeros(len(f.helper), np.float32)


def test_compiled_shader_returning_no_colour_array_is_an_error():
    fb = parvo.Framebuffer(16, 16).clear()
    with pytest.raises(parvo.ShaderError, match=r"must return a numeric \(\d+, 4\) RGBA.*got "
                                                r"array\(float32, 1d, C\)"):
        parvo.draw(fb, parvo.Program(vertex, _one_channel), ATTRS, depth_test="less")
    assert np.all(fb.depth == 1.0)


SHADER_SOURCE = """
import numba, numpy as np

@numba.njit(cache=True, nogil=True)
def grey(f, u):
    out = np.empty((len(f.helper), 4), np.float32)
    out[:] = {value}
    return out
"""


def test_the_compiled_chunk_loop_is_cached_per_shader_source(tmp_path, monkeypatch):
    import importlib

    from parvo._kernels.chunks import Shader

    monkeypatch.syspath_prepend(str(tmp_path))
    path = tmp_path / "parvo_test_grey.py"
    images, keys = [], []
    for value in (0.25, 0.75):
        path.write_text(SHADER_SOURCE.format(value=value) + "\n" * int(value * 4))
        module = importlib.import_module("parvo_test_grey")
        module = importlib.reload(module)
        shader = Shader(module.grey)
        assert shader.cached  # cache=True, found again by its module and name
        keys.append(shader.type.name)
        fb = parvo.Framebuffer(32, 32).clear()
        parvo.draw(fb, parvo.Program(vertex, module.grey), ATTRS, depth_test="less")
        images.append(fb.color[16, 16].copy())
    assert "parvo_test_grey.grey@" in keys[0] and keys[0] != keys[1]  # edited: a new loop
    assert np.array_equal(images[0], [0.25] * 4) and np.array_equal(images[1], [0.75] * 4)
    # A shader not cached, or not found by its name, gets a loop of its own per object.
    lam = numba.njit(lambda f, u: parvo.texture(u.tex, f.uv))
    again = numba.njit(lambda f, u: parvo.texture(u.tex, f.uv))
    assert not Shader(compiled_fragment).cached and not Shader(lam).cached
    assert Shader(lam).type == Shader(lam).type != Shader(again).type


@numba.njit
def _derivatives(a):
    return (parvo.dFdx(a), parvo.dFdy(a), parvo.dFdxFine(a), parvo.dFdyFine(a),
            parvo.dFdxCoarse(a), parvo.dFdyCoarse(a), parvo.fwidth(a), parvo.fwidthCoarse(a))


@pytest.mark.parametrize("shape", [(64,), (64, 3)])
def test_compiled_derivatives_are_the_numpy_ones(shape):
    a = RNG.normal(size=shape).astype(np.float32)
    want = (parvo.dFdx(a), parvo.dFdy(a), parvo.dFdxFine(a), parvo.dFdyFine(a),
            parvo.dFdxCoarse(a), parvo.dFdyCoarse(a), parvo.fwidth(a), parvo.fwidthCoarse(a))
    for got, w in zip(_derivatives(a), want, strict=True):
        assert got.dtype == w.dtype and np.array_equal(got, w)
    with pytest.raises(ValueError, match="multiple of 4"):
        _derivatives(a[:6])


@numba.njit
def _lookups(s, uv, bias, lod, gx, gy):
    return (parvo.texture(s, uv), parvo.texture(s, uv, bias), parvo.texture(s, uv, 0.75),
            parvo.textureLod(s, uv, lod), parvo.textureLod(s, uv, 1.5),
            parvo.textureGrad(s, uv, gx, gy), parvo.textureSize(s, 2))


def test_compiled_texture_functions_are_the_numpy_ones():
    n = 256
    uv = RNG.uniform(-1, 2, (n, 2)).astype(np.float32)
    uv[1::4] = uv[::4] + RNG.normal(scale=0.05, size=(n // 4, 2))  # quads of varied size
    bias, lod = RNG.uniform(-1, 2, n), RNG.uniform(0, 5, n)
    gx, gy = RNG.normal(scale=0.1, size=(2, n, 2))
    s = uniform_inputs({"tex": TEX}).tex
    got = _lookups(s, uv, bias, lod, gx, gy)
    want = (parvo.texture(TEX, uv), parvo.texture(TEX, uv, bias), parvo.texture(TEX, uv, 0.75),
            parvo.textureLod(TEX, uv, lod), parvo.textureLod(TEX, uv, 1.5),
            parvo.textureGrad(TEX, uv, gx, gy), parvo.textureSize(TEX, 2))
    for g, w in zip(got[:6], want[:6], strict=True):
        assert np.array_equal(g, w)
    assert got[6] == want[6] == (8, 8)
    with pytest.raises(ValueError, match="2x2 quads"):
        _lookups(s, uv[:6], bias[:6], lod[:6], gx[:6], gy[:6])


@numba.njit
def _models(n, l, v, shininess):
    return (normalize(n), dot(n, l), reflect(n, normalize(l)),
            lambert(normalize(n), normalize(l)),
            blinn_phong(normalize(n), normalize(l), normalize(v), shininess),
            phong(normalize(n), normalize(l), normalize(v), shininess))


def _numpy_models(n, l, v, shininess):
    return (normalize(n), dot(n, l), reflect(n, normalize(l)),
            lambert(normalize(n), normalize(l)),
            blinn_phong(normalize(n), normalize(l), normalize(v), shininess),
            phong(normalize(n), normalize(l), normalize(v), shininess))


N3 = RNG.normal(size=(3, 500, 3)).astype(np.float32)
N3[0, 0] = 0.0  # a zero normal stays zero


@pytest.mark.parametrize("n, l, v, shininess", [
    (N3[0], N3[1], N3[2], 16.0),                           # rows of every argument
    (N3[0], N3[1, 0], N3[2], 37.5),                        # one light direction for all
    (N3[0, 3], N3[1], N3[2, 7], 8.0),                      # one normal, one view vector
    (N3[0, 4], N3[1, 4], N3[2, 4], 5.0),                   # vectors only: numbers back
    (N3[0].astype(np.float64), N3[1][::-1], N3[2], RNG.uniform(1, 90, 500)),  # any layout
    (N3[0], N3[1], N3[2], np.array([48.0])),
], ids=["rows", "one light", "one normal", "vectors", "float64 and reversed", "(1,) shininess"])
def test_compiled_lighting_models_are_the_numpy_ones(n, l, v, shininess):
    got, want = _models(n, l, v, shininess), _numpy_models(n, l, v, shininess)
    for g, w in zip(got, want, strict=True):
        g = np.asarray(g, np.float32)
        assert g.shape == np.shape(w) and np.array_equal(g.view(np.uint32),
                                                         np.asarray(w).view(np.uint32))


def test_compiled_lighting_models_refuse_rows_that_do_not_broadcast():
    with pytest.raises(ValueError, match="do not broadcast"):
        _models(N3[0], N3[1, :7], N3[2], 16.0)


@numba.njit
def _lighting(u, p, n, shininess, base):
    d, s = lighting(u.lights, p, n, shininess)
    d2, s2 = lighting(u.lights, p, n, shininess, "phong", False)
    return (d, s, d2, s2, shade(u.lights, p, n), shade(u.lights, p, n, base, base[0, :3],
                                                      shininess, (0.1, 0.0, 0.2), "phong"))


def test_compiled_lighting_and_shade_are_the_numpy_ones():
    from parvo.shading import AmbientLight, DirectionalLight, PointLight, SpotLight, pack_lights

    view = parvo.transforms.look_at((1.0, 2.0, 4.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    lights = pack_lights([PointLight(position=(2, 3, 1), attenuation=(1, 0.1, 0.02)),
                          DirectionalLight(direction=(-1, -1, 0), color=(1, 0.5, 0.2)),
                          SpotLight(position=(0, 4, 0), direction=(0, -1, 0), cutoff_degrees=30,
                                    exponent=8), AmbientLight(intensity=0.1)], view)
    p = RNG.normal(size=(400, 3)).astype(np.float32) - np.float32([0, 0, 5])
    n, base = N3[0, :400], RNG.uniform(0, 1, (400, 4)).astype(np.float32)
    shininess = RNG.uniform(1, 80, 400)
    got = _lighting(uniform_inputs({"lights": lights}), p, n, shininess, base)
    want = (*lighting(lights, p, n, shininess), *lighting(lights, p, n, shininess, "phong", False),
            shade(lights, p, n), shade(lights, p, n, base, base[0, :3], shininess,
                                       (0.1, 0.0, 0.2), "phong"))
    for g, w in zip(got, want, strict=True):
        assert g.shape == w.shape and np.array_equal(g.view(np.uint32), w.view(np.uint32))


def test_inputs_are_named_tuples_of_arrays():
    f = fragment_inputs({"uv": np.zeros((8, 2), np.float32)}, np.zeros((8, 4), np.float32),
                        np.ones(8, bool), np.zeros(8, bool), np.arange(8))
    assert f._fields == ("uv", "frag_coord", "front_facing", "helper", "primitive_id",
                         "discarded")
    assert not f.discarded.any()
    u = uniform_inputs({"tex": TEX, "k": 2.0, "m": [[1, 0], [0, 1]], "on": True})
    assert u.tex.data is TEX.sampler_arrays().data and u.m.shape == (2, 2) and u.on is True
    # The same names give the same class, so Numba compiles a shader once for them, and it
    # pickles by a name that gives it back in another process (Numba's cache of a shader).
    assert type(u) is type(uniform_inputs({"tex": TEX, "k": 3.0, "m": [0], "on": False}))
    assert pickle.loads(pickle.dumps(type(u))) is type(u)
    name = type(f).__name__
    assert name == "Fragments_2uv_10frag_coord_12front_facing_6helper_12primitive_id_9discarded"
    del parvo.jit._TUPLES["Fragments", f._fields]
    again = getattr(parvo.jit, name)
    assert again.__name__ == name and again._fields == f._fields
    with pytest.raises(AttributeError):
        getattr(parvo.jit, name + "x")


@pytest.mark.parametrize("uniforms, match", [
    ({"tex": TEX, "gain": 1.0, "cut": 0.0, "name": "bricks"}, "uniform 'name' \\(str\\)"),
    ({"tex": TEX, "gain": 1.0, "cut": 0.0, "light": None}, "uniform 'light' \\(NoneType\\)"),
    ({"tex": TEX, "gain": 1.0, "cut": 0.0, "my-gain": 1.0}, "uniform 'my-gain'"),
])
def test_uniforms_a_compiled_shader_cannot_take_are_named(uniforms, match):
    fb = parvo.Framebuffer(8, 8).clear()
    before = fb.to_array()
    with pytest.raises(parvo.ShaderError, match=match):
        parvo.draw(fb, parvo.Program(vertex, compiled_fragment),
                   {"p": P, "uv": UV, "shade": SHADE}, uniforms=uniforms)
    assert np.array_equal(fb.to_array(), before)


@numba.njit
def _wrong_shape(f, u):
    return np.zeros((len(f.helper), 2), np.float32)


@numba.njit
def _does_not_type(f, u):
    return f.no_such_varying


@numba.njit
def _unsupported(f, u):
    import math  # Numba compiles no import statement

    return np.full((len(f.helper), 4), math.pi, np.float32)


def test_compiled_shader_errors_say_what_is_wrong():
    fb = parvo.Framebuffer(16, 16).clear()
    before = fb.to_array()
    attrs = {"p": P, "uv": UV, "shade": SHADE}
    with pytest.raises(parvo.ShaderError, match=r"must return a numeric \(\d+, 4\) RGBA"):
        parvo.draw(fb, parvo.Program(vertex, _wrong_shape), attrs, depth_test="less")
    with pytest.raises(parvo.ShaderError, match="'_does_not_type' does not compile"):
        parvo.draw(fb, parvo.Program(vertex, _does_not_type), attrs, depth_test="less")
    with pytest.raises(parvo.ShaderError, match="'_unsupported' does not compile"):
        parvo.draw(fb, parvo.Program(vertex, _unsupported), attrs, depth_test="less")
    assert np.array_equal(fb.to_array(), before)
    assert np.all(fb.depth == 1.0)
    with pytest.raises(parvo.ShaderError, match="only the fragment shader may be compiled"):
        parvo.Program(compiled_fragment, compiled_fragment)
