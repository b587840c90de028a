"""Analytic tests of interpolation (§14.6): smooth, noperspective and flat varyings,
gl_FragCoord, depth, derivatives over 2x2 quads, helper fragments and gl_FrontFacing.

Window-space barycentrics (a, b, c) of a pixel centre are computed here in float64 from the
window positions of the vertices; smooth varyings follow eq. 14.9,
f = (a f_a / w_a + b f_b / w_b + c f_c / w_c) / (a / w_a + b / w_b + c / w_c),
noperspective ones a f_a + b f_b + c f_c, and depth z = a z_a + b z_b + c z_c.
"""

import numpy as np
import pytest

import parvo
from parvo import transforms as T

SIZE = (32, 32)


def to_clip(xy, size=SIZE, w=None, z=None):
    xy = np.asarray(xy, np.float64).reshape(-1, 2)
    n = len(xy)
    w = np.ones(n) if w is None else np.broadcast_to(np.asarray(w, np.float64), n)
    z = np.zeros(n) if z is None else np.broadcast_to(np.asarray(z, np.float64), n)
    ndc = xy / np.asarray(size, np.float64) * 2.0 - 1.0
    return np.stack([ndc[:, 0] * w, ndc[:, 1] * w, z * w, w], axis=1).astype(np.float32)


class Capture:
    """A program whose fragment shader records every fragment it sees, helpers included."""

    def __init__(self, qualifiers=None, derivative=None, colour=None):
        self.calls = []
        self.derivative = derivative
        self.colour = colour
        self.program = parvo.Program(self._vertex, self._fragment, qualifiers=qualifiers)

    @staticmethod
    def _vertex(v, u):
        return {"gl_Position": v.p, **{k: v[k] for k in v if k != "p"}}

    def _fragment(self, f, u):
        rec = {"coord": f.frag_coord.copy(), "helper": f.helper.copy(),
               "front": f.front_facing.copy(), "prim": f.primitive_id.copy()}
        rec.update({k: np.array(f[k]) for k in f})
        if self.derivative is not None:
            rec["derivative"] = self.derivative(f)
        self.calls.append(rec)
        if self.colour is not None:
            return self.colour(f)
        return np.ones((len(f), 4), np.float32)

    def get(self, key):
        return np.concatenate([c[key] for c in self.calls])


def draw(attrs, indices=None, qualifiers=None, size=SIZE, derivative=None, **state):
    cap = Capture(qualifiers, derivative)
    fb = parvo.Framebuffer(*size).clear((0, 0, 0, 0))
    stats = parvo.draw(fb, cap.program, attrs, indices, **state)
    return cap, stats, fb


def barycentrics(win, px, py):
    """Window-space barycentrics (3, F) of points (px, py) in triangle ``win`` (3, 2)."""
    (ax, ay), (bx, by), (cx, cy) = np.asarray(win, np.float64)
    area = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
    a = ((bx - px) * (cy - py) - (cx - px) * (by - py)) / area
    b = ((cx - px) * (ay - py) - (ax - px) * (cy - py)) / area
    return np.stack([a, b, 1 - a - b])


# A triangle in window coordinates with some vertices on the 1/256 grid off pixel centres.
WIN = np.array([[2.25, 1.5], [29.75, 6.0], [9.0, 30.5]])
W3 = np.array([1.0, 2.0, 4.0])
VALUES = np.array([[1.0, -2.0, 0.5], [3.0, 0.0, 7.0], [-1.0, 5.0, 2.0]], np.float32)


# --- smooth, noperspective, flat ------------------------------------------------------------

@pytest.mark.parametrize("w", [(1.0, 1.0, 1.0), (1.0, 2.0, 4.0), (0.1, 3.0, 0.7)])
def test_smooth_is_perspective_correct(w):
    w = np.array(w)
    cap, stats, _ = draw({"p": to_clip(WIN, w=w), "v": VALUES})
    coord, v, helper = cap.get("coord"), cap.get("v"), cap.get("helper")
    lam = barycentrics(WIN, coord[:, 0], coord[:, 1])
    expected = ((lam / w[:, None]).T @ VALUES) / (lam / w[:, None]).sum(axis=0)[:, None]
    np.testing.assert_allclose(v[~helper], expected[~helper], atol=2e-5, rtol=1e-5)
    # Helpers get the same formula, extrapolated (that is what makes derivatives work).
    np.testing.assert_allclose(v[helper], expected[helper], atol=2e-4, rtol=1e-4)
    # gl_FragCoord.w = 1 / w_clip, linear in window space.
    np.testing.assert_allclose(coord[:, 3], (lam / w[:, None]).sum(axis=0), rtol=1e-5)
    assert stats.fragments == (~helper).sum()


def test_smooth_differs_from_linear_when_w_varies():
    cap, _, _ = draw({"p": to_clip(WIN, w=W3), "v": VALUES})
    coord, v = cap.get("coord"), cap.get("v")
    lam = barycentrics(WIN, coord[:, 0], coord[:, 1])
    linear = lam.T @ VALUES
    assert np.abs(v - linear).max() > 0.5


@pytest.mark.parametrize("w", [(1.0, 1.0, 1.0), (1.0, 2.0, 4.0), (5.0, 0.2, 1.3)])
def test_noperspective_is_linear_in_window_space(w):
    cap, _, _ = draw({"p": to_clip(WIN, w=np.array(w)), "v": VALUES},
                     qualifiers={"v": "noperspective"})
    coord, v = cap.get("coord"), cap.get("v")
    lam = barycentrics(WIN, coord[:, 0], coord[:, 1])
    np.testing.assert_allclose(v, lam.T @ VALUES, atol=2e-5, rtol=1e-5)


def test_mixed_qualifiers_in_one_program():
    attrs = {"p": to_clip(WIN, w=W3), "s": VALUES, "n": VALUES[:, 0], "f": VALUES}
    cap, _, _ = draw(attrs, qualifiers={"n": "noperspective", "f": "flat"})
    coord = cap.get("coord")
    lam = barycentrics(WIN, coord[:, 0], coord[:, 1])
    persp = (lam / W3[:, None]) / (lam / W3[:, None]).sum(axis=0)
    np.testing.assert_allclose(cap.get("s"), persp.T @ VALUES, atol=2e-5, rtol=1e-5)
    assert cap.get("n").shape == (len(coord),)  # a scalar varying stays (F,)
    np.testing.assert_allclose(cap.get("n"), lam.T @ VALUES[:, 0], atol=2e-5, rtol=1e-5)
    assert (cap.get("f") == VALUES[2]).all()


def test_flat_takes_the_last_vertex_of_each_triangle():
    # Two triangles sharing vertices; each one's flat value is its own last vertex's.
    pts = np.array([[1, 1], [31, 1], [31, 31], [1, 31]], float)
    vals = np.array([10.0, 20.0, 30.0, 40.0], np.float32)
    tris = np.array([[0, 1, 2], [2, 3, 0]])
    cap, _, _ = draw({"p": to_clip(pts, w=[1, 2, 3, 4]), "v": vals}, tris,
                     qualifiers={"v": "flat"})
    prim, v = cap.get("prim"), cap.get("v")
    assert set(prim.tolist()) == {0, 1}
    assert (v[prim == 0] == 30.0).all() and (v[prim == 1] == 10.0).all()
    # Rotating the indices moves the provoking vertex with them.
    cap, _, _ = draw({"p": to_clip(pts), "v": vals}, tris[:, [1, 2, 0]], qualifiers={"v": "flat"})
    prim, v = cap.get("prim"), cap.get("v")
    assert (v[prim == 0] == 10.0).all() and (v[prim == 1] == 30.0).all()
    # The winding (cw, stored swapped internally) does not change which vertex provokes.
    cap, _, _ = draw({"p": to_clip(pts), "v": vals}, tris[:, [0, 2, 1]], qualifiers={"v": "flat"})
    prim, v = cap.get("prim"), cap.get("v")
    assert (v[prim == 0] == 20.0).all() and (v[prim == 1] == 40.0).all()


@pytest.mark.parametrize("provoking_behind", [True, False])
def test_flat_after_clipping_keeps_the_provoking_vertex(provoking_behind):
    # A floor triangle through the eye plane: the clipped polygon is fanned into several
    # triangles, each showing the original last vertex's value.
    view = T.look_at((0, 0, 0), (0, -0.3, -1), (0, 1, 0)).astype(np.float64)
    proj = T.perspective(60, 1, 0.25, 30).astype(np.float64)
    world = np.array([(-3, -1, -6), (3, -1, -6), (0, -1, 4)], float)
    if not provoking_behind:
        world = world[[2, 0, 1]]
    clip = (np.concatenate([world, np.ones((3, 1))], axis=1) @ (proj @ view).T).astype(np.float32)
    vals = np.array([[1, 2], [3, 4], [5, 6]], np.float32)
    cap, stats, _ = draw({"p": clip, "v": vals}, qualifiers={"v": "flat"})
    assert stats.clipped == 1 and stats.rasterized >= 2
    v = cap.get("v")
    assert len(v) > 100
    assert (v == vals[2]).all()


# --- gl_FragCoord and depth ---------------------------------------------------------------------

@pytest.mark.parametrize("depth_range", [(0.0, 1.0), (0.25, 0.75), (1.0, 0.0), (0.5, 0.5)])
def test_frag_coord_xy_at_centres_and_z_window_depth(depth_range):
    z_ndc = np.array([-0.5, 0.25, 0.9])
    cap, stats, fb = draw({"p": to_clip(WIN, w=W3, z=z_ndc)}, depth_test="always",
                          depth_range=depth_range)
    coord, helper = cap.get("coord"), cap.get("helper")
    # x, y are pixel centres.
    assert (coord[:, 0] % 1 == 0.5).all() and (coord[:, 1] % 1 == 0.5).all()
    n, f = depth_range
    zw = (z_ndc * (f - n) + (f + n)) / 2  # viewport depth mapping (§13.8)
    lam = barycentrics(WIN, coord[:, 0], coord[:, 1])
    np.testing.assert_allclose(coord[:, 2], lam.T @ zw, atol=1e-6)  # linear, not perspective
    # The depth buffer receives the same values at covered pixels.
    x, y = coord[~helper, 0].astype(int), coord[~helper, 1].astype(int)
    np.testing.assert_array_equal(fb.depth[y, x], coord[~helper, 2])


def test_frag_coord_read_by_an_opaque_draw_is_that_of_an_ordered_draw():
    # An opaque draw computes gl_FragCoord only when the shader reads it; a blended draw (in
    # primitive order) computes it with the varyings. The same fragments, the same values.
    attrs = {"p": to_clip(WIN, w=W3, z=np.array([-0.5, 0.25, 0.9])), "c": np.eye(3)}
    got = []
    for blend in (None, "additive"):
        cap, stats, _ = draw(attrs, depth_test="less", blend=blend)
        assert stats.path == ("visibility" if blend is None else "ordered")
        coord = cap.get("coord")
        got.append(coord[np.lexsort((coord[:, 1], coord[:, 0]))])
    assert len(got[0]) > 100
    np.testing.assert_array_equal(got[0], got[1])


def test_fragments_come_in_aligned_quads():
    cap, stats, _ = draw({"p": to_clip(WIN)})
    coord = cap.get("coord").reshape(-1, 4, 4)
    x, y = coord[..., 0] - 0.5, coord[..., 1] - 0.5
    # Fragment 4 i + k is pixel k of quad i: k = 0 lower-left, 1 lower-right, 2 upper-left,
    # 3 upper-right; quads start at even pixels.
    assert (x[:, 0] % 2 == 0).all() and (y[:, 0] % 2 == 0).all()
    np.testing.assert_array_equal(x - x[:, :1], np.broadcast_to([0, 1, 0, 1], x.shape))
    np.testing.assert_array_equal(y - y[:, :1], np.broadcast_to([0, 0, 1, 1], y.shape))
    assert stats.quads == len(coord)


# --- derivatives -----------------------------------------------------------------------------

def test_derivatives_of_window_linear_functions_are_the_slopes():
    # g = 3 x - 5 y + 2 from gl_FragCoord: dFdx = 3, dFdy = -5 exactly, in every quad
    # (helpers included).
    def deriv(f):
        g = 3 * f.frag_coord[:, 0] - 5 * f.frag_coord[:, 1] + 2
        return np.stack([parvo.dFdx(g), parvo.dFdy(g), parvo.fwidth(g),
                         parvo.dFdxCoarse(g), parvo.dFdyCoarse(g)], axis=1)

    cap, _, _ = draw({"p": to_clip(WIN, w=W3)}, derivative=deriv)
    d = cap.get("derivative")
    np.testing.assert_array_equal(d, np.broadcast_to([3, -5, 8, 3, -5], d.shape))


@pytest.mark.parametrize("qualifier", ["noperspective", "smooth"])
def test_derivatives_of_linear_varyings(qualifier):
    # A varying whose vertex values are a linear function of window position is that function
    # of window position at every fragment (smooth too, with w = 1), so its derivatives are the
    # slopes: 0.25 per pixel in x, -1.5 in y.
    vals = (0.25 * WIN[:, 0] - 1.5 * WIN[:, 1] + 4).astype(np.float32)
    cap, _, _ = draw({"p": to_clip(WIN), "g": vals}, qualifiers={"g": qualifier},
                     derivative=lambda f: np.stack([parvo.dFdx(f.g), parvo.dFdy(f.g)], axis=1))
    coord, d = cap.get("coord"), cap.get("derivative")
    np.testing.assert_allclose(cap.get("g"), 0.25 * coord[:, 0] - 1.5 * coord[:, 1] + 4,
                               atol=1e-5)
    np.testing.assert_allclose(d[:, 0], 0.25, atol=2e-5)
    np.testing.assert_allclose(d[:, 1], -1.5, atol=2e-5)


def test_derivative_of_perspective_varying_matches_finite_difference():
    # Fine derivatives are differences within each quad row / column of the analytic values.
    cap, _, _ = draw({"p": to_clip(WIN, w=W3), "v": VALUES[:, 0]},
                     derivative=lambda f: np.stack([parvo.dFdx(f.v), parvo.dFdy(f.v)], axis=1))
    coord, d = cap.get("coord"), cap.get("derivative")
    lam = barycentrics(WIN, coord[:, 0], coord[:, 1])
    exact = (lam / W3[:, None]).T @ VALUES[:, 0] / (lam / W3[:, None]).sum(axis=0)
    q = exact.reshape(-1, 4)
    np.testing.assert_allclose(d[:, 0].reshape(-1, 4)[:, 0], q[:, 1] - q[:, 0], atol=1e-4)
    np.testing.assert_allclose(d[:, 0].reshape(-1, 4)[:, 3], q[:, 3] - q[:, 2], atol=1e-4)
    np.testing.assert_allclose(d[:, 1].reshape(-1, 4)[:, 1], q[:, 3] - q[:, 1], atol=1e-4)
    np.testing.assert_allclose(d[:, 1].reshape(-1, 4)[:, 2], q[:, 2] - q[:, 0], atol=1e-4)


def test_derivative_functions_on_plain_arrays():
    a = np.array([1.0, 3.0, 6.0, 10.0, 0.0, 0.0, 0.0, 1.0])
    np.testing.assert_array_equal(parvo.dFdx(a), [2, 2, 4, 4, 0, 0, 1, 1])
    np.testing.assert_array_equal(parvo.dFdy(a), [5, 7, 5, 7, 0, 1, 0, 1])
    np.testing.assert_array_equal(parvo.fwidth(a), [7, 9, 9, 11, 0, 1, 1, 2])
    np.testing.assert_array_equal(parvo.dFdxCoarse(a), [2, 2, 2, 2, 0, 0, 0, 0])
    np.testing.assert_array_equal(parvo.dFdyCoarse(a), [5, 5, 5, 5, 0, 0, 0, 0])
    # Vector-valued arrays: per component.
    v = np.stack([a, 2 * a], axis=1)
    np.testing.assert_array_equal(parvo.dFdx(v), np.stack([parvo.dFdx(a), 2 * parvo.dFdx(a)], 1))
    with pytest.raises(parvo.ShapeError, match="multiple of 4"):
        parvo.dFdx(np.zeros(6))


# --- helper fragments -----------------------------------------------------------------------------

def test_helper_fragments_fill_quads_at_edges():
    cap, stats, _ = draw({"p": to_clip(WIN)})
    coord, helper = cap.get("coord"), cap.get("helper")
    lam = barycentrics(WIN, coord[:, 0], coord[:, 1])
    inside = (lam > 1e-9).all(axis=0)
    outside = (lam < -1e-9).any(axis=0)
    # Covered fragments are inside the triangle, helpers outside it.
    assert not (helper & inside).any() and not (~helper & outside).any()
    assert helper.sum() > 0
    # Every quad has at least one covered fragment, and edge quads have helpers.
    h = helper.reshape(-1, 4)
    assert (~h).any(axis=1).all()
    assert (h.any(axis=1)).sum() > 10
    assert stats.fragments == (~helper).sum() and stats.quads == len(h)
    # Each covered pixel appears once.
    px = coord[~helper, :2]
    assert len(np.unique(px, axis=0)) == len(px)


def test_single_pixel_triangle_has_three_helpers():
    cap, stats, _ = draw({"p": to_clip([(4.3, 5.3), (4.8, 5.3), (4.4, 5.8)])})
    coord, helper = cap.get("coord"), cap.get("helper")
    assert len(coord) == 4 and helper.sum() == 3
    assert tuple(coord[~helper][0, :2]) == (4.5, 5.5)
    assert stats.quads == 1 and stats.fragments == 1


# --- gl_FrontFacing and gl_PrimitiveID ------------------------------------------------------------

@pytest.mark.parametrize("front_face", ["ccw", "cw"])
def test_front_facing_per_winding(front_face):
    ccw = [(1, 1), (15, 1), (1, 15)]
    cw = [(17, 17), (17, 31), (31, 17)]
    ccw2 = [(17, 1), (31, 1), (17, 15)]
    pts = np.array(ccw + cw + ccw2, float)
    cap, stats, _ = draw({"p": to_clip(pts)}, front_face=front_face)
    prim, front = cap.get("prim"), cap.get("front")
    assert set(prim.tolist()) == {0, 1, 2}
    ccw_front = front_face == "ccw"
    assert (front[prim == 0] == ccw_front).all()
    assert (front[prim == 1] == (not ccw_front)).all()
    assert (front[prim == 2] == ccw_front).all()


def test_front_facing_under_y_flip_of_the_projection():
    # A ccw triangle seen through a matrix that mirrors y becomes cw on screen: back facing.
    pts = to_clip([(1, 1), (15, 1), (1, 15)])
    flipped = pts * np.array([1, -1, 1, 1], np.float32)
    cap, _, _ = draw({"p": flipped})
    assert not cap.get("front").any()


def test_primitive_id_counts_input_triangles():
    pts = np.array([(1, 1), (7, 1), (1, 7), (9, 9), (15, 9), (9, 15), (20, 20), (30, 20),
                    (20, 30)], float)
    # Triangle 1 is culled as back-facing, yet triangle 2 keeps id 2.
    tris = np.array([[0, 1, 2], [3, 5, 4], [6, 7, 8]])
    cap, stats, _ = draw({"p": to_clip(pts)}, tris, cull_face="back")
    assert set(cap.get("prim").tolist()) == {0, 2}
    assert stats.triangles == 3 and stats.rasterized == 2
