"""Tests of parvo.mesa, the Mesa (llvmpipe / softpipe) oracle.

The rendering tests need moderngl and Mesa's EGL drivers; they are skipped where those are
missing, unless PARVO_REQUIRE_MESA=1, where they fail instead. Input validation is tested
everywhere (it runs before any subprocess starts).
"""

import numpy as np
import pytest

from conformance import require_mesa

from parvo import mesa
from parvo.errors import ParvoError, ShaderError, ShapeError, StateError


@pytest.fixture(scope="module")
def gl():
    return require_mesa()


# A full-screen quad as two counter-clockwise triangles, and its texture coordinates.
QUAD = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1],
                 [-1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], np.float32)
QUAD_UV = (QUAD[:, :2] + 1) / 2
CONST_FS = "out vec4 frag_color;\nuniform vec4 c;\nvoid main() { frag_color = c; }\n"
VARY_FS = "out vec4 frag_color;\nvoid main() { frag_color = color; }\n"
TEX_FS = "out vec4 frag_color;\nuniform sampler2D tex;\nvoid main() { frag_color = texture(tex, uv); }\n"


def quad(z=0.0, x0=-1.0, x1=1.0):
    p = QUAD.copy()
    p[:, 0] = np.where(p[:, 0] < 0, x0, x1)
    p[:, 2] = z
    return p


def test_constant_colour_fills_screen(gl):
    res = gl.render_both(8, 5, QUAD, fragment_glsl=CONST_FS, uniforms={"c": (0.2, 0.4, 0.6, 1.0)})
    for driver, r in res.items():
        assert r["color"].shape == (5, 8, 4) and r["color"].dtype == np.uint8
        assert r["depth"].shape == (5, 8) and r["depth"].dtype == np.float32
        assert (r["color"] == [51, 102, 153, 255]).all(), driver
        np.testing.assert_allclose(r["depth"], 1.0)  # no depth test: depth left as cleared


def test_renderer_strings(gl):
    res = gl.render_both(2, 2, QUAD, fragment_glsl=CONST_FS)
    assert res["llvmpipe"]["renderer"].startswith("llvmpipe")
    assert res["softpipe"]["renderer"].startswith("softpipe")


def test_smooth_and_noperspective_interpolation(gl):
    # The lower-left half of an 8x8 screen, colour (r, g) = window barycentrics of vertices 1, 2.
    # With w = 1, or with any w and noperspective, r and g are linear in window space; smooth
    # with w = (1, 2, 4) is perspective-correct (eq. 14.9). The triangle stays inside the clip
    # volume: Mesa 22.3 (draw module) mis-clips noperspective varyings when w differs.
    W = 8
    xy = np.array([[-1, -1], [1, -1], [-1, 1]], np.float32)
    col = np.array([[0, 0, 0, 1], [1, 0, 0, 1], [0, 1, 0, 1]], np.float32)
    ndc = np.concatenate([xy, np.zeros((3, 1)), np.ones((3, 1))], 1).astype(np.float32)
    w = np.array([1.0, 2.0, 4.0], np.float32)
    j, i = np.mgrid[0:W, 0:W]  # top-first rows j, columns i
    b1, b2 = (i + 0.5) / W, (W - j - 0.5) / W  # window barycentrics of vertices 1 and 2
    inside = (i + (W - 1 - j)) < W - 1  # centres strictly inside the triangle
    b0 = 1 - b1 - b2
    den = b0 / w[0] + b1 / w[1] + b2 / w[2]
    cases = [
        (ndc, "smooth", b1, b2),
        (ndc * w[:, None], "noperspective", b1, b2),
        (ndc * w[:, None], "smooth", (b1 / w[1]) / den, (b2 / w[2]) / den),
    ]
    for positions, qualifier, er, eg in cases:
        res = gl.render_both(W, W, positions, varyings={"color": (col, qualifier)},
                             fragment_glsl=VARY_FS)
        for driver, r in res.items():
            c = r["color"].astype(int)
            assert np.abs(c[..., 0] - np.round(er * 255))[inside].max() <= 1, (driver, qualifier)
            assert np.abs(c[..., 1] - np.round(eg * 255))[inside].max() <= 1, (driver, qualifier)
            assert (c[..., 3][inside] == 255).all()
            assert (c[..., 3][(i + (W - 1 - j)) > W - 1] == 0).all()  # outside: cleared


def test_flat_uses_last_vertex(gl):
    pos = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], np.float32)
    col = np.eye(4, dtype=np.float32)[[0, 1, 2, 3]]
    col[:, 3] = 1
    idx = np.array([[0, 1, 2], [2, 3, 0]])  # provoking vertices: 2 (blue), then 0 (red)
    res = gl.render_both(4, 4, pos, varyings={"color": (col, "flat")}, indices=idx,
                         fragment_glsl=VARY_FS)
    for r in res.values():
        c = r["color"]
        assert (c[3, 3] == [0, 0, 255, 255]).all()  # bottom right: first triangle
        assert (c[0, 0] == [255, 0, 0, 255]).all()  # top left: second triangle


def test_depth_less_across_draws(gl):
    near_left = dict(positions=quad(0.0, -1.0, 0.0), uniforms={"c": (0, 1, 0, 1)})
    far_all = dict(positions=quad(0.5), uniforms={"c": (1, 0, 0, 1)})
    for order in ([far_all, near_left], [near_left, far_all]):
        res = gl.render_both(4, 2, fragment_glsl=CONST_FS, depth_test="less", draws=order)
        for r in res.values():
            assert (r["color"][:, :2] == [0, 255, 0, 255]).all()
            assert (r["color"][:, 2:] == [255, 0, 0, 255]).all()
            np.testing.assert_allclose(r["depth"][:, :2], 0.5, atol=1e-6)
            np.testing.assert_allclose(r["depth"][:, 2:], 0.75, atol=1e-6)


def test_depth_mask_false_keeps_depth(gl):
    res = gl.render("llvmpipe", 2, 2, quad(0.0), fragment_glsl=CONST_FS, uniforms={"c": (1, 1, 1, 1)},
                    depth_test="always", depth_mask=False, clear_depth=0.25)
    assert (res["color"] == 255).all()
    np.testing.assert_allclose(res["depth"], 0.25, atol=1e-6)


def test_blending_over_and_constant_colour(gl):
    over = dict(src_rgb="src_alpha", dst_rgb="one_minus_src_alpha", src_alpha="one",
                dst_alpha="one_minus_src_alpha")
    res = gl.render_both(2, 2, fragment_glsl=CONST_FS, draws=[
        dict(positions=QUAD, uniforms={"c": (1, 0, 0, 1)}),
        dict(positions=QUAD, uniforms={"c": (0, 0, 1, 0.5)}, blend=over),
    ])
    for r in res.values():
        c = r["color"].astype(int)
        assert np.abs(c - [128, 0, 128, 255]).max() <= 1
    res = gl.render_both(2, 2, QUAD, fragment_glsl=CONST_FS, uniforms={"c": (1, 1, 1, 1)},
                         clear_color=(0, 0, 0, 1),
                         blend=dict(src="constant_color", dst="one", color=(0.25, 0.5, 0.75, 0)))
    for r in res.values():
        assert np.abs(r["color"].astype(int) - [64, 128, 191, 255]).max() <= 1


@pytest.mark.parametrize("func, passes", [
    ("never", False), ("less", True), ("equal", False), ("lequal", True), ("greater", False),
    ("notequal", True), ("gequal", False), ("always", True)])
def test_depth_functions(gl, func, passes):
    # Stored depth 0.5 (z = 0, written by an "always" draw); then a draw at depth 0.25.
    res = gl.render("llvmpipe", 2, 2, fragment_glsl=CONST_FS, draws=[
        dict(positions=quad(0.0), uniforms={"c": (0, 1, 0, 1)}, depth_test="always"),
        dict(positions=quad(-0.5), uniforms={"c": (1, 0, 0, 1)}, depth_test=func),
    ])
    assert (res["color"] == ([255, 0, 0, 255] if passes else [0, 255, 0, 255])).all()
    np.testing.assert_allclose(res["depth"], 0.25 if passes else 0.5, atol=1e-6)


@pytest.mark.parametrize("equation, expect", [
    ("func_add", (0.75, 1.0, 1.0, 1.0)), ("func_subtract", (0.0, 0.25, 0.5, 0.0)),
    ("func_reverse_subtract", (0.25, 0.0, 0.0, 0.0)), ("min", (0.25, 0.5, 0.5, 0.5)),
    ("max", (0.5, 0.75, 1.0, 0.5))])
def test_blend_equations(gl, equation, expect):
    res = gl.render("softpipe", 2, 2, QUAD, fragment_glsl=CONST_FS,
                    uniforms={"c": (0.25, 0.75, 1.0, 0.5)}, clear_color=(0.5, 0.5, 0.5, 0.5),
                    blend=dict(src="one", dst="one", equation=equation))
    assert np.abs(res["color"].astype(int) - np.round(np.array(expect) * 255)).max() <= 1


def test_cull_and_colour_mask(gl):
    cw = QUAD[[0, 2, 1]]  # clockwise: the bottom-right triangle, back-facing
    res = gl.render("softpipe", 4, 4, np.concatenate([QUAD[3:], cw]), fragment_glsl=CONST_FS,
                    uniforms={"c": (1, 1, 1, 1)}, cull_face="back", color_mask=(True, False, True, True))
    c = res["color"]
    assert (c[0, 0] == [255, 0, 255, 255]).all()  # front triangle drawn, green masked
    assert (c[3, 3] == 0).all()  # back triangle culled


def test_texture_nearest_reproduces_texels(gl):
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (6, 10, 4), dtype=np.uint8)
    tex = dict(levels=[img], min_filter="nearest", mag_filter="nearest", wrap_s="clamp_to_edge",
               wrap_t="clamp_to_edge")
    res = gl.render_both(10, 6, QUAD, varyings={"uv": (QUAD_UV, "smooth")}, fragment_glsl=TEX_FS,
                         textures={"tex": tex})
    for r in res.values():
        np.testing.assert_array_equal(r["color"], img)  # top row first in and out


def test_texture_float_rgb_and_border(gl):
    img = np.array([[[0.25, 0.5, 0.75]]], np.float32)  # 1x1 RGB float
    uv = QUAD_UV * 3 - 1  # [-1, 2]: the middle third samples the texel, the rest the border
    tex = dict(levels=[img], min_filter="nearest", mag_filter="nearest", wrap_s="clamp_to_border",
               wrap_t="clamp_to_border", border_color=(1, 0, 1, 1))
    res = gl.render_both(6, 6, QUAD, varyings={"uv": (uv, "smooth")}, fragment_glsl=TEX_FS,
                         textures={"tex": tex})
    for r in res.values():
        c = r["color"].astype(int)
        assert np.abs(c[2:4, 2:4] - [64, 128, 191, 255]).max() <= 1
        assert (c[0, 0] == [255, 0, 255, 255]).all() and (c[5, 3] == [255, 0, 255, 255]).all()


def test_texture_mipmaps_given_and_generated(gl):
    colours = [(255, 0, 0, 255), (0, 255, 0, 255), (0, 0, 255, 255), (255, 255, 0, 255)]
    levels = [np.full((8 >> i, 8 >> i, 4), colours[i], np.uint8) for i in range(4)]
    base = dict(levels=levels, min_filter="nearest_mipmap_nearest", mag_filter="nearest")
    # An 8x8 texture over 2x2 pixels: rho = 4, lambda = 2 -> level 2 (blue).
    res = gl.render_both(2, 2, QUAD, varyings={"uv": (QUAD_UV, "smooth")}, fragment_glsl=TEX_FS,
                         textures={"tex": base})
    for r in res.values():
        assert (r["color"] == colours[2]).all()
    # A 2x2 checker averaged by glGenerateMipmap into a 1x1 level: ~127.5 grey.
    checker = np.array([[0, 255], [255, 0]], np.uint8)[:, :, None].repeat(3, 2)
    gen = dict(levels=[checker], generate_mipmaps=True, min_filter="linear_mipmap_nearest")
    res = gl.render_both(1, 1, QUAD, varyings={"uv": (QUAD_UV, "smooth")}, fragment_glsl=TEX_FS,
                         textures={"tex": gen})
    for r in res.values():
        assert np.abs(r["color"][0, 0, :3].astype(int) - 127.5).max() <= 1
        assert r["color"][0, 0, 3] == 255


def test_texture_lod_parameters_and_mirrored_repeat(gl):
    # Four 2x2-pixel quads side by side, each showing an 8x8 texture (lambda = 2) with different
    # LOD state; a fifth draw on top of the right half samples a 1x2 texture with mirrored_repeat.
    colours = [(255, 0, 0, 255), (0, 255, 0, 255), (0, 0, 255, 255), (255, 255, 0, 255)]
    levels = [np.full((8 >> i, 8 >> i, 4), colours[i], np.uint8) for i in range(4)]
    params = [{}, dict(lod_bias=1.0), dict(max_level=1), dict(min_lod=-5.0, lod_bias=-2.0)]
    expect = [colours[2], colours[3], colours[1], colours[0]]
    draws = []
    for k, extra in enumerate(params):
        tex = dict(levels=levels, min_filter="nearest_mipmap_nearest", mag_filter="nearest", **extra)
        draws.append(dict(positions=quad(0.0, -1 + k / 2, -0.5 + k / 2), textures={"tex": tex}))
    res = gl.render_both(8, 2, varyings={"uv": (QUAD_UV, "smooth")}, fragment_glsl=TEX_FS,
                         draws=draws)
    for r in res.values():
        for k, colour in enumerate(expect):
            assert (r["color"][:, 2 * k:2 * k + 2] == colour).all(), k
        assert r["seconds"] >= 0
    img = np.array([[[255, 0, 0, 255], [0, 255, 0, 255]]], np.uint8)  # red, green
    tex = dict(levels=[img], min_filter="nearest", mag_filter="nearest", wrap_s="mirrored_repeat")
    res = gl.render_both(8, 1, QUAD, varyings={"uv": (QUAD_UV * 2, "smooth")}, fragment_glsl=TEX_FS,
                         textures={"tex": tex})
    for r in res.values():  # s in [0, 2): R G then mirrored G R, each texel 2 pixels wide
        assert [int(np.argmax(p[:3])) for p in r["color"][0]] == [0, 0, 1, 1, 1, 1, 0, 0]


def test_glsl_error_is_shader_error(gl):
    with pytest.raises(ShaderError, match="frag_color"):
        gl.render("llvmpipe", 2, 2, QUAD, fragment_glsl="out vec4 frag_color;\nvoid main() { frag_color = nope; }")


# --- validation: no Mesa needed -------------------------------------------------------------


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(driver="swrast"), StateError, "driver"),
    (dict(positions=np.zeros((3, 3))), ShapeError, r"\(N, 4\)"),
    (dict(positions=np.zeros((4, 4))), ShapeError, "multiple of 3"),
    (dict(indices=[[0, 1, 7]]), ShapeError, r"\[0, 3\)"),
    (dict(varyings={"c": (np.zeros((2, 3)), "smooth")}), ShapeError, "N = 3"),
    (dict(varyings={"c": (np.zeros((3, 3)), "centroid")}), StateError, "qualifier"),
    (dict(varyings={"gl_c": np.zeros((3, 3))}), StateError, "identifier"),
    (dict(depth_test="lesser"), StateError, "lequal"),
    (dict(cull_face="left"), StateError, "front_and_back"),
    (dict(blend=dict(src_rgb="one", dst="two")), StateError, "one_minus_src_alpha"),
    (dict(blend=dict(source="one")), StateError, "unknown keys"),
    (dict(color_mask=(True, False)), StateError, "4 bools"),
    (dict(textures={"t": dict(levels=[np.zeros((4, 4, 5), np.uint8)])}), ShapeError, "C in 1..4"),
    (dict(textures={"t": dict(levels=[np.zeros((4, 4, 3), np.uint8), np.zeros((3, 2, 3), np.uint8)])}),
     ShapeError, r"\(2, 2, 3\)"),
    (dict(textures={"t": dict(levels=[np.zeros((4, 4, 3))], wrap_s="wrap")}), StateError, "mirrored_repeat"),
    (dict(textures={"t": dict(image=np.zeros((4, 4, 3)))}), StateError, "unknown keys"),
    (dict(draws=[dict(position=QUAD)]), StateError, "unknown keys"),
    (dict(fragment_glsl=""), ShaderError, "frag_color"),
])
def test_validation(kwargs, error, match):
    args = dict(driver="llvmpipe", positions=QUAD[:3], fragment_glsl=CONST_FS)
    args.update(kwargs)
    with pytest.raises(error, match=match):
        mesa.render(args.pop("driver"), 4, 4, args.pop("positions"), **args)


def test_error_classes():
    assert issubclass(mesa.MesaUnavailable, ParvoError)
    assert issubclass(mesa.MesaUnavailable, RuntimeError)
    assert issubclass(mesa.MesaError, ParvoError)
    with pytest.raises(StateError):
        mesa.render_both(2, 2, QUAD, fragment_glsl=CONST_FS, driver="llvmpipe")


def test_egl_failure_is_mesa_unavailable(monkeypatch):
    # A glvnd vendor list naming no driver: EGL finds no device. Works with or without Mesa.
    monkeypatch.setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/parvo_no_vendor.json")
    with pytest.raises(mesa.MesaUnavailable, match="apt-get install|moderngl"):
        mesa.render("llvmpipe", 2, 2, QUAD, fragment_glsl=CONST_FS)


def test_missing_moderngl_is_mesa_unavailable(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a, **k: None if name == "moderngl" else real(name, *a, **k))
    with pytest.raises(mesa.MesaUnavailable, match="moderngl is not installed"):
        mesa.render("softpipe", 2, 2, QUAD, fragment_glsl=CONST_FS)
