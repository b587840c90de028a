"""Analytic tests of the per-fragment operations (§17.3): depth test, depth writes, face
culling, blending (factors of table 17.2, equations of table 17.1), colour mask and discard.

Opaque draws go through the visibility path, draws that blend through the primitive-order path;
a blend that replaces (``Blend("one", "zero")``) runs the same draw through the ordered path,
so the tests run both and expect GL's single result.
"""

import itertools

import numpy as np
import pytest

import parvo
from parvo.state import BLEND_EQUATIONS, BLEND_FACTORS

W, H = 16, 12
# The lower-left half-screen triangle (-1, -1), (1, -1), (-1, 1): centres with x + y < 0 in NDC.
_cy, _cx = np.mgrid[0:H, 0:W] + 0.5
HALF = int(((_cx / W * 2 - 1) + (_cy / H * 2 - 1) < 0).sum())
REPLACE = parvo.Blend("one", "zero")  # GL's result without blending, through the ordered path


def quad(z=0.0, x0=-1.0, x1=1.0, y0=-1.0, y1=1.0, w=1.0):
    """Two ccw triangles (6 vertices) covering [x0, x1] x [y0, y1] in NDC at depth z."""
    p = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y0], [x1, y1], [x0, y1]], np.float64)
    return np.concatenate([p * w, np.full((6, 1), z * w), np.full((6, 1), w)], 1).astype(
        np.float32)


def solid(color):
    """A program drawing one constant colour."""
    c = np.asarray(color, np.float32)
    return parvo.Program(lambda v, u: {"gl_Position": v.p},
                         lambda f, u: np.broadcast_to(c, (len(f), len(c))).copy())


def per_vertex():
    """A program drawing a flat per-vertex colour."""
    return parvo.Program(lambda v, u: {"gl_Position": v.p, "c": v.c}, lambda f, u: f.c,
                         qualifiers={"c": "flat"})


def fresh(color=(0, 0, 0, 0), depth=1.0):
    return parvo.Framebuffer(W, H).clear(color, depth)


# --- depth test -----------------------------------------------------------------------------

DEPTH_RESULT = {
    "never": lambda z, d: False,
    "less": lambda z, d: z < d,
    "equal": lambda z, d: z == d,
    "lequal": lambda z, d: z <= d,
    "greater": lambda z, d: z > d,
    "notequal": lambda z, d: z != d,
    "gequal": lambda z, d: z >= d,
    "always": lambda z, d: True,
}


@pytest.mark.parametrize("blend", [None, REPLACE], ids=["visibility", "ordered"])
@pytest.mark.parametrize("z_ndc", [-0.5, 0.0, 0.5])  # window depth 0.25, 0.5 (equal), 0.75
@pytest.mark.parametrize("func", list(DEPTH_RESULT))
def test_depth_functions(func, z_ndc, blend):
    red, green = (1, 0, 0, 1), (0, 1, 0, 1)
    fb = fresh()
    parvo.draw(fb, solid(red), {"p": quad(0.0)}, depth_test="always")
    assert (fb.depth == 0.5).all()
    # The second quad covers the left half only.
    stats = parvo.draw(fb, solid(green), {"p": quad(z_ndc, x1=0.0)}, depth_test=func, blend=blend)
    z = (z_ndc + 1) / 2
    passed = DEPTH_RESULT[func](z, 0.5)
    left = fb.color[:, : W // 2]
    np.testing.assert_array_equal(left, np.broadcast_to(green if passed else red, left.shape))
    np.testing.assert_array_equal(fb.depth[:, : W // 2], z if passed else 0.5)
    # The right half is untouched.
    assert (fb.color[:, W // 2:] == red).all() and (fb.depth[:, W // 2:] == 0.5).all()
    assert stats.path == ("visibility" if blend is None else "ordered")


@pytest.mark.parametrize("blend", [None, REPLACE], ids=["visibility", "ordered"])
@pytest.mark.parametrize("func", ["less", "lequal", "greater", "gequal", "notequal"])
def test_depth_order_within_one_draw(func, blend):
    # Three overlapping full-screen quads in one draw at depths 0.5, 0.25, 0.75; each fragment
    # is tested against what the earlier triangles of the same draw left.
    zs = [0.0, -0.5, 0.5]
    colours = np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]], np.float32)
    cleared = 0.6 if func in ("greater", "gequal") else 1.0
    fb = fresh(depth=cleared)
    p = np.concatenate([quad(z) for z in zs])
    c = np.repeat(colours, 6, axis=0)
    parvo.draw(fb, per_vertex(), {"p": p, "c": c}, depth_test=func, blend=blend)
    depth, colour = np.float32(cleared), None
    for z_ndc, col in zip(zs, colours):
        z = np.float32((z_ndc + 1) / 2)
        if DEPTH_RESULT[func](z, depth):
            depth, colour = z, col
    assert (fb.depth == depth).all()
    assert (fb.color == (colour if colour is not None else 0)).all()


@pytest.mark.parametrize("blend", [None, REPLACE], ids=["visibility", "ordered"])
def test_depth_mask_false_leaves_depth_untouched(blend):
    fb = fresh(depth=0.5)
    stats = parvo.draw(fb, solid((0, 0, 1, 1)), {"p": quad(-0.5)}, depth_test="less",
                       depth_mask=False, blend=blend)
    assert (fb.depth == 0.5).all()  # not 0.25
    assert (fb.color == (0, 0, 1, 1)).all()  # the test passed and colour was written
    assert stats.fragments == W * H
    # The test still uses the stored depth: a fragment behind fails.
    parvo.draw(fb, solid((1, 0, 0, 1)), {"p": quad(0.5)}, depth_test="less", depth_mask=False,
               blend=blend)
    assert (fb.color == (0, 0, 1, 1)).all()


@pytest.mark.parametrize("blend", [None, REPLACE], ids=["visibility", "ordered"])
def test_depth_test_disabled_writes_colour_but_not_depth(blend):
    fb = fresh(depth=0.5)
    # Far behind the stored depth, but with the test off every fragment passes ...
    parvo.draw(fb, solid((0, 1, 0, 1)), {"p": quad(0.9)}, blend=blend)
    assert (fb.color == (0, 1, 0, 1)).all()
    # ... and depth is not written (GL: depth writes need the test enabled).
    assert (fb.depth == 0.5).all()
    parvo.draw(fb, solid((1, 0, 0, 1)), {"p": quad(-0.9)}, blend=blend)
    assert (fb.depth == 0.5).all() and (fb.color == (1, 0, 0, 1)).all()


def test_visibility_and_ordered_paths_agree_on_random_scenes():
    rng = np.random.default_rng(7)
    for func in ["less", "lequal", "greater", "always", "notequal"]:
        n = 40
        p = np.concatenate([rng.uniform(-1.3, 1.3, (3 * n, 2)),
                            np.repeat(rng.choice([-0.5, 0.0, 0.25], n), 3)[:, None],
                            np.ones((3 * n, 1))], axis=1).astype(np.float32)
        c = np.repeat(rng.uniform(0, 1, (n, 4)), 3, axis=0).astype(np.float32)
        out = []
        for blend in (None, REPLACE):
            fb = parvo.Framebuffer(70, 66).clear((0, 0, 0, 0), 0.6)
            parvo.draw(fb, per_vertex(), {"p": p, "c": c}, depth_test=func, blend=blend)
            out.append((fb.color.copy(), fb.depth.copy()))
        np.testing.assert_array_equal(out[0][0], out[1][0])
        np.testing.assert_array_equal(out[0][1], out[1][1])
        assert len(np.unique(out[0][0].reshape(-1, 4), axis=0)) > 10


def test_visibility_and_ordered_paths_agree_on_many_small_triangles():
    # A dense mesh's triangles are a few pixels wide: the visibility path tests each pixel of
    # a narrow triangle on its own; the ordered path, fragment by fragment, must agree.
    rng = np.random.default_rng(11)
    n = 3000
    centre = rng.uniform(-1.05, 1.05, (n, 1, 2))
    size = rng.choice([0.01, 0.04, 0.1, 0.3], (n, 1, 1))  # ~0.4 to 21 pixels across
    xy = centre + size * rng.uniform(-1, 1, (n, 3, 2))
    z = np.repeat(rng.uniform(-0.9, 0.9, (n, 1)), 3, axis=1)[..., None] + \
        rng.uniform(-0.05, 0.05, (n, 3, 1))
    p = np.concatenate([xy, z, np.ones((n, 3, 1))], axis=2).reshape(-1, 4).astype(np.float32)
    c = np.repeat(rng.uniform(0, 1, (n, 4)), 3, axis=0).astype(np.float32)
    for func in ("less", "lequal"):
        out = []
        for blend in (None, REPLACE):
            fb = parvo.Framebuffer(73, 64).clear((0, 0, 0, 0), 0.7)
            stats = parvo.draw(fb, per_vertex(), {"p": p, "c": c}, depth_test=func, blend=blend)
            assert stats.path == ("visibility" if blend is None else "ordered")
            out.append((fb.color.copy(), fb.depth.copy()))
        np.testing.assert_array_equal(out[0][0], out[1][0])
        np.testing.assert_array_equal(out[0][1], out[1][1])
        assert len(np.unique(out[0][0].reshape(-1, 4), axis=0)) > 300


# --- face culling -----------------------------------------------------------------------------

@pytest.mark.parametrize("winding", ["ccw", "cw"])
@pytest.mark.parametrize("front_face", ["ccw", "cw"])
@pytest.mark.parametrize("cull", [None, "back", "front", "front_and_back"])
def test_face_culling(cull, front_face, winding):
    p = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [-1, 1, 0, 1]], np.float32)
    if winding == "cw":
        p = p[[0, 2, 1]]
    fb = fresh()
    stats = parvo.draw(fb, solid((1, 1, 1, 1)), {"p": p}, cull_face=cull, front_face=front_face)
    front = winding == front_face
    culled = cull == "front_and_back" or (cull == "back" and not front) or (
        cull == "front" and front)
    assert stats.rasterized == (0 if culled else 1)
    assert stats.fragments == (0 if culled else HALF)
    assert (fb.color.any(axis=-1).sum()) == stats.fragments


def test_culling_is_decided_in_window_space_after_projection():
    # Negative w flips the signs of x, y and w alike: the window-space winding is unchanged.
    p = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [-1, 1, 0, 1]], np.float32)
    stats = parvo.draw(fresh(), solid((1, 1, 1, 1)), {"p": p * 2.0}, cull_face="back")
    assert stats.rasterized == 1
    # A viewport transform cannot flip; a mirrored projection (x -> -x) does.
    stats = parvo.draw(fresh(), solid((1, 1, 1, 1)), {"p": p * [-1, 1, 1, 1]}, cull_face="back")
    assert stats.rasterized == 0


# --- blending -----------------------------------------------------------------------------------

CONST = np.array([0.2, 0.4, 0.6, 0.8])


def _images(seed=0):
    rng = np.random.default_rng(seed)
    src = rng.uniform(-0.25, 1.25, (H, W, 4))  # the shader's colours, clamped before blending
    dst = rng.uniform(0, 1, (H, W, 4)).astype(np.float32)
    return src, dst


def _factor(name, s, d, rgb):
    """Table 17.2 in NumPy: (H, W, 3) for rgb, (H, W, 1) for alpha."""
    sl = slice(0, 3) if rgb else slice(3, 4)
    sa, da = s[..., 3:4], d[..., 3:4]
    one = np.ones_like(s[..., sl])
    table = {
        "zero": 0 * one, "one": one,
        "src_color": s[..., sl], "one_minus_src_color": 1 - s[..., sl],
        "dst_color": d[..., sl], "one_minus_dst_color": 1 - d[..., sl],
        "src_alpha": sa * one, "one_minus_src_alpha": (1 - sa) * one,
        "dst_alpha": da * one, "one_minus_dst_alpha": (1 - da) * one,
        "constant_color": CONST[sl] * one, "one_minus_constant_color": (1 - CONST[sl]) * one,
        "constant_alpha": CONST[3] * one, "one_minus_constant_alpha": (1 - CONST[3]) * one,
        "src_alpha_saturate": np.minimum(sa, 1 - da) * one if rgb else one,
    }
    return table[name]


def _equation(name, s, d, fs, fd):
    return {"func_add": s * fs + d * fd, "func_subtract": s * fs - d * fd,
            "func_reverse_subtract": d * fd - s * fs, "min": np.minimum(s, d),
            "max": np.maximum(s, d)}[name]


def expected_blend(src, dst, b):
    s = np.clip(src, 0, 1).astype(np.float64)
    d = dst.astype(np.float64)
    rgb = _equation(b.equation, s[..., :3], d[..., :3], _factor(b.src, s, d, True),
                    _factor(b.dst, s, d, True))
    a = _equation(b.equation_alpha or b.equation, s[..., 3:], d[..., 3:],
                  _factor(b.src_alpha or b.src, s, d, False),
                  _factor(b.dst_alpha or b.dst, s, d, False))
    return np.clip(np.concatenate([rgb, a], axis=-1), 0, 1)


def image_program(src):
    """A full-screen program whose colour at pixel (x, y) is src[y, x] (window rows)."""
    def fragment(f, u):
        x = np.clip(f.frag_coord[:, 0].astype(int), 0, W - 1)
        y = np.clip(f.frag_coord[:, 1].astype(int), 0, H - 1)
        return src[y, x]
    return parvo.Program(lambda v, u: {"gl_Position": v.p}, fragment)


def blend_over(src, dst, blend):
    fb = fresh()
    fb.color[...] = dst
    stats = parvo.draw(fb, image_program(src), {"p": quad()}, blend=blend)
    assert stats.path == "ordered" and stats.fragments == W * H
    return fb.color


@pytest.mark.parametrize("equation", BLEND_EQUATIONS)
def test_every_blend_factor_pair_and_equation(equation):
    src, dst = _images(BLEND_EQUATIONS.index(equation))
    for sf, df in itertools.product(BLEND_FACTORS, BLEND_FACTORS):
        b = parvo.Blend(sf, df, equation, color=tuple(CONST))
        got = blend_over(src, dst, b)
        np.testing.assert_allclose(got, expected_blend(src, dst, b), atol=1e-6, rtol=0,
                                   err_msg=f"{sf}, {df}, {equation}")


def test_separate_alpha_factors_and_equations():
    src, dst = _images(11)
    cases = [
        parvo.Blend("src_alpha", "one_minus_src_alpha", "func_add", "one", "zero", "max"),
        parvo.Blend("one", "one", "func_subtract", "dst_alpha", "src_alpha",
                    "func_reverse_subtract"),
        parvo.Blend("constant_color", "one_minus_dst_color", "func_add", "constant_alpha",
                    "src_alpha_saturate", "min", color=tuple(CONST)),
    ]
    for b in cases:
        np.testing.assert_allclose(blend_over(src, dst, b), expected_blend(src, dst, b),
                                   atol=1e-6, rtol=0)


def test_blend_by_hand():
    # One pixel worked out: src (0.8, 0.4, 0.2, 0.25) over dst (0.2, 0.6, 1.0, 0.5).
    src = np.broadcast_to([0.8, 0.4, 0.2, 0.25], (H, W, 4))
    dst = np.broadcast_to(np.float32([0.2, 0.6, 1.0, 0.5]), (H, W, 4))
    got = blend_over(src, dst, "alpha")
    # rgb: 0.25 src + 0.75 dst; alpha: 0.25 * 0.25 + 0.5 * 0.75.
    np.testing.assert_allclose(got[0, 0], [0.35, 0.55, 0.8, 0.4375], atol=1e-7)
    got = blend_over(src, dst, parvo.Blend("src_alpha_saturate", "one"))
    f = min(0.25, 1 - 0.5)
    np.testing.assert_allclose(got[0, 0], [0.2 + 0.8 * f, 0.6 + 0.4 * f, 1.0, 0.75], atol=1e-7)
    got = blend_over(src, dst, parvo.Blend("constant_color", "one_minus_constant_alpha",
                                           color=(0.5, 1.0, 2.0, 0.25)))  # 2.0 clamps to 1
    np.testing.assert_allclose(got[0, 0], [0.8 * 0.5 + 0.2 * 0.75, 0.4 + 0.6 * 0.75,
                                           0.2 + 0.75, 0.25 * 0.25 + 0.5 * 0.75], atol=1e-7)


@pytest.mark.parametrize("preset, blend", [
    ("alpha", parvo.Blend("src_alpha", "one_minus_src_alpha")),
    ("premultiplied", parvo.Blend("one", "one_minus_src_alpha")),
    ("additive", parvo.Blend("one", "one")),
    ("multiply", parvo.Blend("dst_color", "zero")),
])
def test_blend_presets_and_dict_form(preset, blend):
    src, dst = _images(3)
    want = expected_blend(src, dst, blend)
    np.testing.assert_allclose(blend_over(src, dst, preset), want, atol=1e-6, rtol=0)
    np.testing.assert_allclose(blend_over(src, dst, preset.upper()), want, atol=1e-6, rtol=0)
    as_dict = {"src": blend.src, "dst": blend.dst}
    np.testing.assert_allclose(blend_over(src, dst, as_dict), want, atol=1e-6, rtol=0)


def test_alpha_blending_order_within_one_draw():
    # Two overlapping triangles in one draw: the later one blends over the earlier one.
    a = np.array([0.9, 0.1, 0.2, 0.5])
    b = np.array([0.1, 0.7, 0.3, 0.25])
    d = np.array([0.0, 0.0, 1.0, 1.0], np.float32)
    p = np.concatenate([quad(x1=0.5), quad(x0=-0.5)])
    c = np.repeat(np.array([a, b], np.float32), 6, axis=0)
    fb = fresh(d)
    parvo.draw(fb, per_vertex(), {"p": p, "c": c}, blend="alpha")
    over = lambda s, dst: s * s[3] + dst * (1 - s[3])  # noqa: E731  (alpha: src_alpha factors)
    both = over(b, over(a, d))
    cx = np.arange(W) + 0.5
    only_a, only_b, mid = cx < W / 4, cx > 3 * W / 4, (cx > W / 4) & (cx < 3 * W / 4)
    np.testing.assert_allclose(fb.color[:, mid], np.broadcast_to(both, fb.color[:, mid].shape),
                               atol=1e-6)
    np.testing.assert_allclose(fb.color[:, only_a], np.broadcast_to(over(a, d),
                                                                    fb.color[:, only_a].shape),
                               atol=1e-6)
    np.testing.assert_allclose(fb.color[:, only_b], np.broadcast_to(over(b, d),
                                                                    fb.color[:, only_b].shape),
                               atol=1e-6)
    # The other order gives a different colour: order matters and was kept.
    assert np.abs(over(a, over(b, d)) - both).max() > 0.05


def test_many_layers_blend_in_primitive_order_across_tiles():
    rng = np.random.default_rng(5)
    n = 10
    colours = rng.uniform(0, 1, (n, 4)).astype(np.float32)
    p = np.concatenate([quad() for _ in range(n)])
    c = np.repeat(colours, 6, axis=0)
    fb = parvo.Framebuffer(150, 70).clear((0.5, 0.5, 0.5, 0.5))
    parvo.draw(fb, per_vertex(), {"p": p, "c": c}, blend="alpha")
    d = np.full(4, 0.5)
    for s in colours.astype(np.float64):
        d = s * s[3] + d * (1 - s[3])
    np.testing.assert_allclose(fb.color.reshape(-1, 4), np.broadcast_to(d, (150 * 70, 4)),
                               atol=1e-6)


@pytest.mark.parametrize("blend", [None, REPLACE], ids=["visibility", "ordered"])
def test_shader_colour_is_clamped(blend):
    fb = fresh()
    parvo.draw(fb, solid((1.5, -0.5, np.nan, 0.25)), {"p": quad()}, blend=blend)
    assert (fb.color == (1.0, 0.0, 0.0, 0.25)).all()
    # An RGB result gets alpha 1.
    parvo.draw(fb, solid((0.25, 0.5, 0.75)), {"p": quad()}, blend=blend)
    assert (fb.color == (0.25, 0.5, 0.75, 1.0)).all()


# --- colour mask --------------------------------------------------------------------------------

@pytest.mark.parametrize("blend", [None, REPLACE, "additive"], ids=["visibility", "ordered",
                                                                    "additive"])
@pytest.mark.parametrize("mask", [(True, False, True, False), (False, True, False, True),
                                  (False,) * 4, False, True])
def test_colour_mask(mask, blend):
    dst = np.float32([0.1, 0.2, 0.3, 0.4])
    fb = fresh(dst, depth=0.5)
    src = np.array([0.5, 0.5, 0.5, 0.5], np.float32)
    parvo.draw(fb, solid(src), {"p": quad(-0.5)}, color_mask=mask, blend=blend,
               depth_test="less")
    m = np.broadcast_to(np.asarray(mask), 4)
    new = np.clip(src + dst, 0, 1) if blend == "additive" else src
    assert np.allclose(fb.color, np.where(m, new, dst), atol=1e-7)
    assert (fb.depth == 0.25).all()  # the colour mask does not mask depth


# --- discard ------------------------------------------------------------------------------------

def test_checkerboard_discard_leaves_the_destination():
    def fragment(f, u):
        x, y = f.frag_coord[:, 0].astype(int), f.frag_coord[:, 1].astype(int)
        f.discard((x + y) % 2 == 1)
        return np.tile(np.float32([1, 0, 0, 1]), (len(f), 1))

    dst = (0.0, 0.0, 1.0, 1.0)
    fb = fresh(dst, depth=0.5)
    prog = parvo.Program(lambda v, u: {"gl_Position": v.p}, fragment)
    stats = parvo.draw(fb, prog, {"p": quad(-0.5)}, depth_test="less")
    y, x = np.mgrid[0:H, 0:W]
    kept = (x + y) % 2 == 0
    assert (fb.color[kept] == (1, 0, 0, 1)).all() and (fb.color[~kept] == dst).all()
    # Discarded fragments write no depth either.
    assert (fb.depth[kept] == 0.25).all() and (fb.depth[~kept] == 0.5).all()
    assert stats.path == "ordered"
    assert stats.fragments == W * H and stats.discarded == W * H // 2


@pytest.mark.parametrize("blend", [None, "alpha"])
def test_discarded_front_triangle_does_not_occlude(blend):
    # One draw: a near quad (primitive ids 0, 1) that discards everything, then a far quad
    # (ids 2, 3). Resolving visibility first would pick the near quad and leave holes; parvo
    # falls back to primitive order, so the far quad shows everywhere.
    def fragment(f, u):
        f.discard(f.primitive_id < 2)
        return np.tile(np.float32([0, 1, 0, 1]), (len(f), 1))

    prog = parvo.Program(lambda v, u: {"gl_Position": v.p}, fragment)
    fb = fresh((0, 0, 0, 1))
    stats = parvo.draw(fb, prog, {"p": np.concatenate([quad(-0.5), quad(0.5)])},
                       depth_test="less", blend=blend)
    assert (fb.color == (0, 1, 0, 1)).all()
    assert (fb.depth == 0.75).all()
    assert stats.path == "ordered" and stats.discarded == W * H and stats.fragments == 2 * W * H


def test_partly_discarded_front_triangle():
    # Where the near quad discards, the far quad behind it (drawn later) shows and sets depth.
    def fragment(f, u):
        x = f.frag_coord[:, 0].astype(int)
        near = f.primitive_id < 2
        f.discard(near & (x % 3 == 0))
        return np.where(near[:, None], np.float32([1, 0, 0, 1]), np.float32([0, 1, 0, 1]))

    prog = parvo.Program(lambda v, u: {"gl_Position": v.p}, fragment)
    fb = fresh()
    stats = parvo.draw(fb, prog, {"p": np.concatenate([quad(-0.5), quad(0.5)])},
                       depth_test="less")
    holes = (np.arange(W) % 3 == 0)
    assert (fb.color[:, holes] == (0, 1, 0, 1)).all() and (fb.depth[:, holes] == 0.75).all()
    assert (fb.color[:, ~holes] == (1, 0, 0, 1)).all() and (fb.depth[:, ~holes] == 0.25).all()
    assert stats.discarded == H * holes.sum()


def test_discard_all_with_true_and_discarding_helpers_only():
    prog = parvo.Program(lambda v, u: {"gl_Position": v.p},
                         lambda f, u: (f.discard(), np.ones((len(f), 4)))[1])
    fb = fresh((0.5, 0.5, 0.5, 0.5))
    stats = parvo.draw(fb, prog, {"p": quad()}, depth_test="less")
    assert (fb.color == 0.5).all() and (fb.depth == 1).all() and stats.discarded == W * H

    # Discarding only helper fragments changes nothing visible.
    def fragment(f, u):
        f.discard(f.helper)
        return np.ones((len(f), 4))

    p = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [-1, 1, 0, 1]], np.float32)
    fb = fresh()
    stats = parvo.draw(fb, parvo.Program(lambda v, u: {"gl_Position": v.p}, fragment), {"p": p})
    assert stats.discarded == 0
    assert fb.color[..., 0].sum() == stats.fragments == HALF
