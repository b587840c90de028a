"""The compiled fragment stages give the NumPy shaders' result bit for bit.

Each case draws the same scene twice: with the built-in program (its compiled stage runs) and
with a plain Program made of the same NumPy vertex and fragment shaders (no compiled stage).
Colour and depth buffers, float32, must be identical, and so must the draw statistics.
"""

import numpy as np
import pytest

import parvo
from parvo import pipeline as _pipeline
from parvo import transforms as T
from parvo._kernels import ahead as _ahead
from parvo._kernels.shade import shade_visible
from parvo.scene import plane, torus, uv_sphere
from parvo.shading import (AmbientLight, DirectionalLight, Material, PointLight, SpotLight,
                           programs, uniforms)
from parvo.shading.compiled import (faceted_visible, gooch_visible, gouraud_visible,
                                    phong_visible, toon_visible, unlit_visible)


def _texture(filter_="linear_mipmap_linear", wrap="repeat", aniso=1.0, size=(48, 40), **lod):
    rng = np.random.default_rng(11)
    img = rng.integers(0, 256, size + (4,), dtype=np.uint8)
    return parvo.Texture(img, mipmaps=True, min_filter=filter_, wrap_s=wrap, wrap_t=wrap,
                         max_anisotropy=aniso, **lod)


LIGHTS = {
    "point": [PointLight(position=(3.0, 5.0, 4.0)), AmbientLight(intensity=0.15)],
    "all kinds": [PointLight(position=(-2.0, 3.0, 2.0), color=(1.0, 0.8, 0.6),
                             attenuation=(1.0, 0.2, 0.05)),
                  DirectionalLight((-1.0, -2.0, -0.5), intensity=0.7),
                  SpotLight(position=(0.0, 4.0, 1.0), direction=(0.0, -1.0, -0.3),
                            cutoff_degrees=35.0, exponent=8.0),
                  AmbientLight(color=(0.2, 0.2, 0.3))],
    "none": [],
}


def _draw(program, material, lights, size=(70, 53), cull="back", options=None, ortho=False,
          color_mask=(True, True, True, True)):
    view = T.look_at((0.3, 1.4, 3.5), (0.0, 0.5, 0.0), (0.0, 1.0, 0.0))
    proj = (T.ortho(-2.5, 2.5, -2.0, 2.0, 0.1, 20.0) if ortho
            else T.perspective(55.0, size[0] / size[1], 0.1, 30.0))
    fb = parvo.Framebuffer(*size).clear(color=(0.1, 0.2, 0.3, 0.5))
    floor = plane(size=14.0)
    floor.uvs = floor.uvs * 6
    stats = []
    for mesh, model, mat in ((floor, T.identity(), material),
                             (uv_sphere(20, 10), T.translate(-0.6, 0.8, 0.0), material),
                             (torus(0.5, 0.2, 24, 12),
                              T.translate(0.9, 0.6, 0.3) @ T.rotate_x(60.0),
                              Material(base_color=(0.2, 0.6, 0.3), specular=0.8,
                                       shininess=12.0, emission=(0.05, 0.0, 0.0)))):
        u = uniforms(view, proj, model, lights, mat, **(options or {}))
        stats.append(parvo.draw(fb, program, mesh.attributes, mesh.indices, u,
                                depth_test="less", cull_face=cull, color_mask=color_mask))
        # Counted now, the stage's draw is shaded now, as the NumPy shaders' is (else it
        # waits, and skips what the next draws cover: tests/test_deferred.py).
        stats[-1].fragments
    return fb, stats


def _plain(program):
    return parvo.Program(program.vertex, program.fragment, program.qualifiers)


CASES = {
    "textured, trilinear": dict(material=Material(base_color=_texture(), shininess=40.0)),
    # Powers of two, repeating, LINEAR in each level: the stage built with the vector-lane
    # filters alone (shade.sampler_tag).
    "textured, trilinear, power-of-two sizes": dict(material=Material(
        base_color=_texture(size=(64, 16)), shininess=40.0)),
    "textured, linear mipmap nearest, power-of-two sizes": dict(material=Material(
        base_color=_texture("linear_mipmap_nearest", size=(32, 32)))),
    "textured, linear, power-of-two sizes": dict(material=Material(
        base_color=_texture("linear", size=(16, 64)))),
    # Magnified quads whose level of detail is clamped up (min_lod > 0), or biased, or
    # clamped below 0: the stage skips log2 where the levels cannot depend on it.
    "textured, trilinear, power-of-two sizes, min_lod 0.6": dict(material=Material(
        base_color=_texture(size=(8, 8), min_lod=0.6))),
    "textured, trilinear, power-of-two sizes, lod bias 1.3": dict(material=Material(
        base_color=_texture(size=(16, 8), lod_bias=1.3))),
    "textured, trilinear, power-of-two sizes, max_lod -0.5": dict(material=Material(
        base_color=_texture(size=(8, 16), max_lod=-0.5))),
    "textured, anisotropic, clamped": dict(material=Material(
        base_color=_texture(aniso=8.0, wrap="clamp_to_edge"), specular=(0.9, 0.5, 0.2))),
    "textured, nearest, mirrored, odd size": dict(material=Material(
        base_color=_texture("nearest_mipmap_nearest", "mirrored_repeat", size=(37, 23)))),
    "constant, phong model, all light kinds": dict(
        material=Material(base_color=(0.7, 0.4, 0.9, 0.6), specular_model="phong"),
        lights="all kinds"),
    "no culling, one-sided": dict(material=Material(base_color=_texture()), cull=None,
                                  options=dict(two_sided=False)),
    "no culling, two-sided": dict(material=Material(base_color=(0.8, 0.8, 0.8)), cull=None),
    "orthographic (infinite viewer)": dict(material=Material(base_color=_texture()),
                                           ortho=True, lights="all kinds"),
    "no lights": dict(material=Material(emission=(0.1, 0.2, 0.0)), lights="none"),
    "colour mask": dict(material=Material(base_color=_texture()),
                        color_mask=(True, False, True, False)),
    "culling front faces": dict(material=Material(base_color=(0.5, 0.5, 0.9)), cull="front"),
    # Odd width and height over three tiles: runs of whole blocks that cross tiles and reach
    # the last column, whose blocks lie half outside.
    "textured, odd size over three tiles": dict(material=Material(base_color=_texture()),
                                                size=(141, 75)),
}


def test_the_stage_variant_follows_the_sampler_state():
    from parvo._kernels.shade import sampler_tag

    lanes, general = (0,), ()
    assert sampler_tag(None) == lanes
    for texture, tag in [(_texture(size=(64, 16)), lanes),
                         (_texture("linear", size=(16, 64)), lanes),
                         (_texture("linear_mipmap_nearest", size=(32, 32)), lanes),
                         (_texture(), general),  # 48 x 40
                         (_texture(size=(64, 16), wrap="clamp_to_edge"), general),
                         (_texture(size=(64, 16), aniso=4.0), general),
                         (_texture("nearest_mipmap_linear", size=(64, 16)), general)]:
        assert sampler_tag(texture.sampler_arrays()) == tag, texture
    single = parvo.Texture(np.zeros((16, 64, 4), np.uint8), min_filter="linear")
    assert sampler_tag(single.sampler_arrays()) == lanes  # no mipmaps: the base level alone
    nearest = parvo.Texture(np.zeros((16, 64, 4), np.uint8), mipmaps=True,
                            min_filter="linear_mipmap_linear", mag_filter="nearest")
    assert sampler_tag(nearest.sampler_arrays()) == general


def test_an_untextured_draw_takes_the_sampler_tag_a_textured_draw_needed(monkeypatch):
    # Its pixels are the same with either tag (it reads no texel): after a draw that needed
    # the general filters, and none with the vector-lane ones, it takes the former's stage.
    from parvo.shading import compiled

    class Stage(compiled._Stage):
        def __init__(self, *args):
            super().__init__(*args)
            seen.add(self.sampler)

    monkeypatch.setattr(compiled, "_Stage", Stage)
    material = Material(base_color=(0.8, 0.3, 0.2), specular=0.6)
    images, tags = [], []
    for shaded in [set(), {()}, {(), (0,)}]:
        monkeypatch.setattr(compiled, "_SHADED_TAGS", set(shaded))
        seen = set()
        fb, _ = _draw(programs.phong, material, LIGHTS["point"])
        images.append(fb.color.copy())
        tags.append(seen)
    assert tags == [{(0,)}, {()}, {(0,)}]
    assert all((image == images[0]).all() for image in images[1:])
    fb, _ = _draw(_plain(programs.phong), material, LIGHTS["point"])
    assert (fb.color == images[0]).all()


def test_an_untextured_draw_passes_a_sampler_of_the_real_dtypes():
    # Then the stage compiled for a textured draw of the program also serves an untextured
    # one (with the same tags) instead of being compiled again for other argument types.
    from parvo.shading.compiled import _NO_TEXTURE

    real = _texture(size=(64, 16)).sampler_arrays()
    assert [(a.dtype, a.ndim) for a in _NO_TEXTURE] == [(a.dtype, a.ndim) for a in real]


def test_no_kernel_is_compiled_for_literal_argument_types():
    # A kernel called from another with a value the compiler first sees as a constant (0 before
    # a loop counts up) is compiled for that literal's type as well as for int64, a second
    # compile of the whole kernel for nothing.
    import importlib
    import pkgutil

    from numba import types
    from numba.core.dispatcher import Dispatcher

    import parvo._kernels

    for name in ("textured, trilinear", "textured, trilinear, power-of-two sizes"):
        case = CASES[name]
        _draw(programs.phong, case["material"], LIGHTS["point"])
        _draw(_plain(programs.phong), case["material"], LIGHTS["point"])
    checked = 0
    for info in pkgutil.iter_modules(parvo._kernels.__path__):
        module = importlib.import_module(f"parvo._kernels.{info.name}")
        for attr, kernel in vars(module).items():
            if isinstance(kernel, Dispatcher) and kernel.__module__ == module.__name__:
                for sig in kernel.signatures:
                    checked += 1
                    literal = [t for t in sig if isinstance(t, types.Literal)]
                    assert not literal, f"{info.name}.{attr} compiled for {literal}"
    assert checked > 20


def test_no_kernel_is_a_parallel_loop():
    # Numba compiles a parallel loop's body several times more slowly than a plain loop's
    # (a kernel and its serial twin took 1-2.6 s more); parvo's kernels deal their work to
    # lanes on its own thread pool instead (pipeline.in_lanes).
    import importlib
    import pkgutil

    from numba.core.dispatcher import Dispatcher

    import parvo._kernels

    kernels = 0
    for info in pkgutil.iter_modules(parvo._kernels.__path__):
        module = importlib.import_module(f"parvo._kernels.{info.name}")
        for attr, kernel in vars(module).items():
            if isinstance(kernel, Dispatcher) and kernel.__module__ == module.__name__:
                kernels += 1
                assert not kernel.targetoptions.get("parallel"), f"{info.name}.{attr}"
    assert kernels > 50


@pytest.mark.parametrize("name", sorted(CASES))
def test_compiled_phong_matches_the_numpy_shaders(name):
    _check_same(programs.phong, CASES[name])


OTHER_CASES = ("textured, trilinear", "textured, trilinear, power-of-two sizes",
               "constant, phong model, all light kinds",
               "no culling, one-sided", "no culling, two-sided", "colour mask",
               "textured, nearest, mirrored, odd size", "no lights",
               "textured, odd size over three tiles")


@pytest.mark.parametrize("program", ["gouraud", "flat", "unlit", "toon", "gooch", "faceted"])
@pytest.mark.parametrize("name", OTHER_CASES)
def test_the_other_compiled_programs_match_their_numpy_shaders(program, name):
    _check_same(getattr(programs, program), CASES[name])


@pytest.mark.parametrize("options", [dict(toon_bands=5, toon_specular_threshold=0.3),
                                     dict(toon_bands=2, toon_specular_threshold=0.9,
                                          local_viewer=False)])
def test_compiled_toon_matches_with_its_options(options):
    _check_same(programs.toon, dict(material=Material(base_color=_texture(), shininess=20.0),
                                    lights="all kinds", options=options))


@pytest.mark.parametrize("options", [dict(gooch_blue=0.7, gooch_yellow=0.1, gooch_alpha=0.05,
                                          gooch_beta=0.9), dict(local_viewer=False)])
def test_compiled_gooch_matches_with_its_options(options):
    _check_same(programs.gooch, dict(material=Material(base_color=_texture(), shininess=20.0,
                                                       specular=(0.3, 0.6, 0.9)),
                                     lights="all kinds", options=options))


def _check_same(program, case):
    case = dict(case)
    material = case.pop("material")
    lights = LIGHTS[case.pop("lights", "point")]
    fast, fast_stats = _draw(program, material, lights, **case)
    slow, slow_stats = _draw(_plain(program), material, lights, **case)
    assert np.array_equal(fast.color, slow.color), (
        f"{np.count_nonzero(fast.color != slow.color)} colour values differ")
    assert np.array_equal(fast.depth, slow.depth)
    assert fast_stats == slow_stats
    assert np.count_nonzero(fast.color != 0) > 0


def test_the_built_in_programs_have_a_compiled_stage_for_their_own_varyings():
    from parvo.vertex import VaryingLayout
    u = uniforms(T.identity(), T.perspective(50, 1, 0.1, 10), lights=[])
    eye = VaryingLayout((("eye_position", 0, 3, False), ("eye_normal", 3, 3, False)),
                        np.zeros(6, np.int8))
    assert phong_visible(u, eye) is not None
    names = ("diffuse_light", "specular_light", "back_diffuse_light", "back_specular_light")
    light = VaryingLayout(tuple((n, 3 * i, 3, False) for i, n in enumerate(names)),
                          np.zeros(12, np.int8))
    assert gouraud_visible(u, light) is not None
    flat = VaryingLayout(light.fields, np.ones(12, np.int8))
    assert gouraud_visible(u, flat) is not None
    assert unlit_visible(u, VaryingLayout((), np.zeros(0, np.int8))) is not None
    assert toon_visible(u, eye) is not None
    assert gooch_visible(u, eye) is not None
    assert faceted_visible(u, VaryingLayout(eye.fields[:1], np.zeros(3, np.int8))) is not None
    for program in programs.PROGRAMS.values():
        assert program.compiled is not None


def test_cases_it_does_not_cover_fall_back_to_the_numpy_shaders():
    from parvo.vertex import VaryingLayout
    layout = VaryingLayout((("eye_position", 0, 3, False), ("eye_normal", 3, 3, False),
                            ("uv", 6, 2, False)), np.zeros(8, np.int8))
    u = uniforms(T.identity(), T.perspective(50, 1, 0.1, 10), lights=[],
                 material=Material(specular=_texture()))
    assert phong_visible(u, layout) is None
    flat_normal = VaryingLayout(layout.fields, np.array([0, 0, 0, 1, 1, 1, 0, 0], np.int8))
    assert phong_visible(uniforms(T.identity(), T.perspective(50, 1, 0.1, 10)),
                         flat_normal) is None


def test_a_textured_specular_channel_still_renders_the_same_through_the_fallback():
    material = Material(base_color=_texture(), specular=_texture("linear"))
    fast, _ = _draw(programs.phong, material, LIGHTS["point"])
    slow, _ = _draw(_plain(programs.phong), material, LIGHTS["point"])
    assert np.array_equal(fast.color, slow.color)


def test_vector_operations_are_their_scalar_definitions():
    # parvo._kernels.simd writes some operations as LLVM vector instructions; compiled, they
    # must give the bits of their plain Python definitions (what NUMBA_DISABLE_JIT runs).
    from numba import njit

    from parvo._kernels import simd

    rng = np.random.default_rng(5)

    @njit
    def weights(b, iw, qx, qy, pw):
        simd.quad_weights(b[0], b[1], b[2], b[3], b[4], b[5], iw[0], iw[1], iw[2], qx, qy, pw)

    @njit
    def coords(b, iw, z, qx, qy, pw, coord):
        simd.quad_coords(b[0], b[1], b[2], b[3], b[4], b[5], iw[0], iw[1], iw[2], z[0], z[1],
                         z[2], qx, qy, pw, coord, 2)

    @njit
    def smooth(pw, a, out, row):
        simd.quad_smooth(pw, a[0], a[1], a[2], out, row)

    @njit
    def smooth_to(pw, a, out, o, step):
        simd.quad_smooth_to(pw, a[0], a[1], a[2], out, o, step)

    @njit
    def blend(acc, data, k, w):
        simd.blend_texels(acc, 1, data, k[0], k[1], k[2], k[3], w[0], w[1], w[2], w[3])
        simd.blend_texel(acc, 2, data, k[1], w[0])

    for _ in range(200):
        b = rng.normal(size=6) * 10.0 ** rng.uniform(-4, 2, 6)
        iw = rng.uniform(0.01, 3.0, 3)
        qx, qy = (int(v) for v in rng.integers(0, 4096, 2))
        got, want = np.empty((3, 4)), np.empty((3, 4))
        weights(b, iw, qx, qy, got)
        simd.quad_weights(*b, *iw, qx, qy, want)
        assert got.tobytes() == want.tobytes()
        z = rng.uniform(0, 1, 3)
        got_c, want_c = np.zeros((7, 4), np.float32), np.zeros((7, 4), np.float32)
        got_pw, want_pw = np.empty((3, 4)), np.empty((3, 4))
        coords(b, iw, z, qx, qy, got_pw, got_c)
        simd.quad_coords(*b, *iw, *z, qx, qy, want_pw, want_c, 2)
        assert got_c.tobytes() == want_c.tobytes() and got_pw.tobytes() == want.tobytes()
        assert not got_c[[0, 1, 6]].any() and (got_c[2:6, :2] % 1 == 0.5).all()
        a = rng.normal(size=3).astype(np.float32)
        got32, want32 = np.zeros((3, 4), np.float32), np.zeros((3, 4), np.float32)
        smooth(got, a, got32, 1)
        simd.quad_smooth(want, a[0], a[1], a[2], want32, 1)
        assert got32.tobytes() == want32.tobytes()
        for step in (1, 3):
            o = int(rng.integers(0, 3))
            got1, want1 = np.zeros(16, np.float32), np.zeros(16, np.float32)
            smooth_to(got, a, got1, o, step)
            simd.quad_smooth_to(want, a[0], a[1], a[2], want1, o, step)
            assert got1.tobytes() == want1.tobytes()
            assert np.array_equal(got1[o:o + 4 * step:step], want32[1])
        data = rng.random((16, 4)).astype(np.float32)
        k = rng.integers(0, 16, 4)
        w = rng.random(4)
        acc0 = rng.normal(size=(4, 4))
        got_acc, want_acc = acc0.copy(), acc0.copy()
        blend(got_acc, data, k, w)
        simd.blend_texels(want_acc, 1, data, *k, *w)
        simd.blend_texel(want_acc, 2, data, k[1], w[0])
        assert got_acc.tobytes() == want_acc.tobytes()


def _check_packing():
    # The covered pixels of a quad are appended to structure-of-arrays buffers (compressed in
    # a register and stored with a mask on AVX-512, compress stores elsewhere): in pixel
    # order, nothing written past them, for every coverage mask.
    from numba import njit

    from parvo._kernels import simd

    @njit
    def pack(pw, a, out, acc, channels, pixels, at, bits):
        simd.quad_smooth_packed(pw, a[0], a[1], a[2], out, 1, at, bits)
        simd.pack_channels(acc, bits, channels, at)
        simd.pack_pixels(37, 1022, bits, pixels, at)

    rng = np.random.default_rng(8)
    for bits in range(16):
        pw = rng.normal(size=(3, 4))
        a = rng.normal(size=3).astype(np.float32)
        acc = rng.normal(size=(4, 4)) * 1e3
        at = int(rng.integers(0, 5))
        bufs = [np.full((3, 12), -7.0, np.float32), np.full((4, 12), -7.0, np.float32),
                np.full((2, 12), -7, np.int64)]
        got, want = [b.copy() for b in bufs], [b.copy() for b in bufs]
        pack(pw, a, got[0], acc, got[1], got[2], at, bits)
        simd.quad_smooth_packed(pw, a[0], a[1], a[2], want[0], 1, at, bits)
        simd.pack_channels(acc, bits, want[1], at)
        simd.pack_pixels(37, 1022, bits, want[2], at)
        for g, w in zip(got, want):
            assert g.tobytes() == w.tobytes()
        covered = [m for m in range(4) if bits >> m & 1]
        n = len(covered)
        assert got[0][1, at:at + n].tolist() == [
            np.float32(pw[0, m] * a[0] + pw[1, m] * a[1] + pw[2, m] * a[2]) for m in covered]
        assert np.array_equal(got[1][:, at:at + n], acc[covered].T.astype(np.float32))
        assert got[2][:, at:at + n].tolist() == [[37 + (m & 1) for m in covered],
                                                 [1022 + (m >> 1) for m in covered]]
        assert (got[1][:, at + n:] == -7).all() and (got[0][[0, 2]] == -7).all()




def test_packing_a_quads_covered_pixels_is_the_scalar_definition():
    _check_packing()


def test_packing_without_avx512_is_the_scalar_definition():
    # The same check compiled for a processor without AVX-512 (Haswell's features alone),
    # which takes the other code path.
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_CPU_NAME="haswell", NUMBA_CPU_FEATURES="")
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import test_compiled; "
            "from numba.core.registry import cpu_target; "
            "assert '+avx512f' not in cpu_target.target_context.codegen()._tm_features; "
            "test_compiled._check_packing()")
    r = subprocess.run([sys.executable, "-c", code, os.path.dirname(__file__)], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr


def test_repeat_filter_in_vector_lanes_is_the_scalar_filter():
    # A LINEAR level with both axes repeating and power-of-two sizes is filtered with the
    # quad's four fragments as vector lanes: the bits of the plain definition and of the
    # general filter, for coordinates far outside [0, 1], negative ones, and any lanes used.
    from numba import njit

    from parvo._kernels import sampling, simd

    @njit
    def lanes(acc, data, off, w, h, weight, st, use):
        simd.blend_quad_repeat(acc, data, off, w, h, weight, st, use)

    @njit
    def two_levels(acc, data, off, w, h, weight, off2, w2, h2, weight2, st, use):
        simd.blend_quad_repeat2(acc, data, off, w, h, weight, off2, w2, h2, weight2, st, use)

    rng = np.random.default_rng(11)
    border = np.zeros(4, np.float32)
    for _ in range(300):
        w, h = (int(v) for v in 2 ** rng.integers(0, 7, 2))
        off = int(rng.integers(0, 5))
        data = rng.random((off + w * h, 4)).astype(np.float32)
        st = rng.uniform(-3, 3, (4, 2)) * 10.0 ** rng.uniform(-3, 3)
        use = rng.random(4) < 0.7
        weight = float(rng.choice([1.0, rng.random()]))
        acc0 = rng.normal(size=(4, 4))
        got, plain, general = acc0.copy(), acc0.copy(), acc0.copy()
        lanes(got, data, off, w, h, weight, st, use)
        simd.blend_quad_repeat(plain, data, off, w, h, weight, st, use)
        sampling.filter_level_quad(data, off, w, h, st, use, True, 0, 0, border, weight,
                                   general)
        assert got.tobytes() == plain.tobytes() == general.tobytes()
        assert np.array_equal(got[~use], acc0[~use])
        # Two levels (a *_MIPMAP_LINEAR sample) in one pass: the two filters in turn.
        w2, h2 = max(w // 2, 1), max(h // 2, 1)
        off2 = off + w * h
        data2 = np.concatenate([data, rng.random((w2 * h2, 4)).astype(np.float32)])
        got2, general2 = acc0.copy(), acc0.copy()
        two_levels(got2, data2, off, w, h, 1.0 - weight, off2, w2, h2, weight, st, use)
        for o, lw, lh, lweight in ((off, w, h, 1.0 - weight), (off2, w2, h2, weight)):
            sampling.filter_level_quad(data2, o, lw, lh, st, use, True, 0, 0, border, lweight,
                                       general2)
        assert got2.tobytes() == general2.tobytes()


def test_interleaved_pairs_of_a_quad_are_the_scalar_definition():
    # quad_smooth_pairs: a quad's two texture coordinates, pixel by pixel, into (n, 4, 2).
    from numba import njit

    from parvo._kernels import simd

    @njit
    def pairs(pw, a, b, out, k):
        simd.quad_smooth_pairs(pw, a[0], a[1], a[2], b[0], b[1], b[2], out, k)

    rng = np.random.default_rng(13)
    for _ in range(20):
        pw = rng.normal(size=(3, 4))
        a, b = (rng.normal(size=3).astype(np.float32) for _ in range(2))
        got, want = np.full((3, 4, 2), -7.0, np.float32), np.full((3, 4, 2), -7.0, np.float32)
        pairs(pw, a, b, got, 1)
        simd.quad_smooth_pairs(pw, *a, *b, want, 1)
        assert got.tobytes() == want.tobytes()
        assert got[1, :, 1].tolist() == [np.float32(pw[0, m] * b[0] + pw[1, m] * b[1]
                                                    + pw[2, m] * b[2]) for m in range(4)]
        assert (got[[0, 2]] == -7).all()


def test_a_pixel_stored_as_one_vector_is_the_scalar_definition():
    from numba import njit

    from parvo._kernels import simd

    @njit
    def store(color, y, x, v):
        simd.store_rgba(color, y, x, v[0], v[1], v[2], v[3])

    for dtype in (np.float32, np.float64):
        v = np.array([0.25, -1.5, 3e38, np.nan], dtype)
        got, want = np.full((3, 5, 4), -7.0, dtype), np.full((3, 5, 4), -7.0, dtype)
        store(got, 2, 3, v)
        simd.store_rgba(want, 2, 3, *v)
        assert got.tobytes() == want.tobytes()
        assert np.array_equal(got[2, 3], v, equal_nan=True)
        assert (np.delete(got.reshape(-1, 4), 2 * 5 + 3, axis=0) == -7).all()  # nothing else


def test_sampling_and_packing_a_quad_in_one_pass_is_the_two_steps():
    # sample_pack_repeat(2) keep a quad's coordinates and samples in registers from the load
    # of its coordinates to the packed stores: the bits of the steps one after the other
    # (clamped coordinates, the repeat filter, the packing), for every coverage mask, with
    # coordinates far outside [0, 1], past the clamp, and not finite.
    from numba import njit

    from parvo._kernels import sampling, simd

    @njit
    def fused(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, bits, out, at, two):
        if two:
            simd.sample_pack_repeat2(data, off, w, h, weight, off2, w2, h2, weight2, uv, k,
                                     bits, out, at)
        else:
            simd.sample_pack_repeat(data, off, w, h, weight, uv, k, bits, out, at)

    @njit
    def steps(data, off, w, h, weight, off2, w2, h2, weight2, uv, k, bits, out, at, two, st,
              use, acc):
        sampling._load_quad(uv[k:k + 1], bits, 0, st, use)
        for m in range(4):
            for c in range(4):
                acc[m, c] = 0.0
            if use[m]:
                if np.isfinite(st[m, 0]) and np.isfinite(st[m, 1]):
                    st[m, 0] = sampling._finite_coord(st[m, 0])
                    st[m, 1] = sampling._finite_coord(st[m, 1])
                else:
                    use[m] = False
        if two:
            simd.blend_quad_repeat2(acc, data, off, w, h, weight, off2, w2, h2, weight2, st,
                                    use)
        else:
            simd.blend_quad_repeat(acc, data, off, w, h, weight, st, use)
        simd.pack_channels(acc, bits, out, at)

    rng = np.random.default_rng(12)
    specials = np.array([np.nan, np.inf, -np.inf, 3e12, -3e12, 1e30], np.float32)
    for trial in range(400):
        w, h = (int(v) for v in 2 ** rng.integers(0, 7, 2))
        w2, h2 = max(w // 2, 1), max(h // 2, 1)
        off = int(rng.integers(0, 5))
        off2 = off + w * h
        data = rng.random((off2 + w2 * h2, 4)).astype(np.float32)
        uv = (rng.uniform(-3, 3, (3, 4, 2)) * 10.0 ** rng.uniform(-3, 3)).astype(np.float32)
        if trial % 3 == 0:
            uv[1].flat[rng.integers(0, 8, 2)] = rng.choice(specials, 2)
        bits, at, two = trial % 16, int(rng.integers(0, 5)), trial % 2 == 1
        weight = float(rng.choice([1.0, rng.random()]))
        args = (data, off, w, h, 1.0 - weight if two else weight, off2, w2, h2, weight, uv, 1,
                bits)
        got, want, plain = (np.full((4, 12), -7.0, np.float32) for _ in range(3))
        fused(*args, got, at, two)
        steps(*args, want, at, two, np.empty((4, 2)), np.empty(4, np.bool_), np.empty((4, 4)))
        definition = simd.sample_pack_repeat2 if two else simd.sample_pack_repeat
        definition(*(args[:5] + args[5:] if two else args[:5] + args[9:]), plain, at)
        assert got.tobytes() == want.tobytes() == plain.tobytes(), trial
        n = bin(bits).count("1")
        assert (got[:, :at] == -7).all() and (got[:, at + n:] == -7).all()


@pytest.mark.parametrize("program, case", [
    (programs.phong, "textured, trilinear"),
    (programs.phong, "textured, trilinear, power-of-two sizes"),
    (programs.phong, "colour mask"),
    (programs.phong, "no lights"),
    (programs.toon, "textured, anisotropic, clamped"),
    (programs.gooch, "constant, phong model, all light kinds"),
    (programs.gouraud, "textured, trilinear"),
    (programs.flat, "no culling, two-sided"),
    (programs.unlit, "textured, nearest, mirrored, odd size"),
    (programs.faceted, "orthographic (infinite viewer)"),
])
def test_a_stage_is_compiled_ahead_for_the_signature_it_is_called_with(monkeypatch, program,
                                                                        case):
    # The stage declares the types of arrays that do not exist yet when the draw starts; if
    # they drifted from the real ones, the helper would compile a function nobody calls.
    asked = []
    monkeypatch.setattr(_ahead, "compile_ahead", asked.append)
    monkeypatch.setattr(_pipeline, "_first_draw", lambda: True)
    c = CASES[case]
    _draw(program, c["material"], LIGHTS[c.get("lights", "point")], cull=c.get("cull", "back"),
          options=c.get("options"), ortho=c.get("ortho", False),
          color_mask=c.get("color_mask", (True, True, True, True)))
    assert [len(tasks) for tasks in asked] == [1, 1, 1]  # one a draw: the stage
    for [(kernel, sig)] in asked:
        assert kernel is shade_visible
        assert tuple(sig) in [tuple(s) for s in shade_visible.signatures]


def test_only_the_first_draw_of_a_process_compiles_ahead(monkeypatch):
    asked = []
    monkeypatch.setattr(_ahead, "compile_ahead", asked.append)
    _draw(programs.phong, CASES["no lights"]["material"], LIGHTS["none"])
    assert asked == []  # this process has drawn before: its rasterizer is compiled
