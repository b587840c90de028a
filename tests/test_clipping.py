"""Analytic tests of clipping (§13.7): triangles through the eye plane, the near and far planes,
far outside the screen, and with non-finite vertices.

The oracle is a ray cast: the world-space ray through each pixel centre, from the near plane
(NDC z = -1) to the far plane (z = +1), hits a triangle or not. A pixel is covered exactly when
it does, and a smooth varying that is a linear function of world position must equal that
function at the hit point (perspective-correct interpolation, eq. 14.9). Pixels whose centre
is within 0.01 pixel of an edge of the visible region are left out of the comparison.
"""

import numpy as np
import pytest

import parvo
from parvo import transforms as T

SIZE = (64, 64)


# --- the ray-casting oracle ---------------------------------------------------------------------

def camera(eye, target, near=0.5, far=20.0, fovy=60.0):
    """The world-to-clip matrix (float64) of a camera."""
    view = T.look_at(eye, target, (0, 1, 0)).astype(np.float64)
    proj = T.perspective(fovy, SIZE[0] / SIZE[1], near, far).astype(np.float64)
    return proj @ view


def hits(M, triangle, dx=0.0, dy=0.0):
    """Ray cast of one world triangle (3, 3) at pixel centres offset by (dx, dy) pixels.

    Returns covered (H, W) bool, the hit point (H, W, 3) and window depth (H, W).
    """
    W, H = SIZE
    cy, cx = np.mgrid[0:H, 0:W] + 0.5
    ndc = np.stack([(cx + dx) / W * 2 - 1, (cy + dy) / H * 2 - 1], axis=-1)
    inv = np.linalg.inv(M)

    def unproject(z):
        p = np.concatenate([ndc, np.full(ndc.shape[:2] + (1,), z), np.ones(ndc.shape[:2] + (1,))],
                           axis=-1) @ inv.T
        return p[..., :3] / p[..., 3:]

    near, far = unproject(-1.0), unproject(1.0)
    a, b, c = np.asarray(triangle, np.float64)
    # near + t (far - near) = a + u (b - a) + v (c - a)
    A = np.stack([np.broadcast_to(b - a, near.shape), np.broadcast_to(c - a, near.shape),
                  near - far], axis=-1)
    rhs = (near - a)[..., None]
    with np.errstate(all="ignore"):
        u, v, t = np.moveaxis(np.linalg.solve(A, rhs)[..., 0], -1, 0)
    covered = (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & (t <= 1)
    point = near + t[..., None] * (far - near)
    clip = np.concatenate([point, np.ones(point.shape[:2] + (1,))], axis=-1) @ M.T
    depth = (clip[..., 2] / clip[..., 3] + 1) / 2
    return covered, point, depth


def oracle(M, triangles):
    """Coverage count, hit point, depth and a mask of unambiguous pixels for world triangles."""
    count = np.zeros(SIZE[::-1], int)
    point = np.zeros(SIZE[::-1] + (3,))
    depth = np.zeros(SIZE[::-1])
    certain = np.ones(SIZE[::-1], bool)
    for tri in triangles:
        cov, p, d = hits(M, tri)
        for dx, dy in [(0.01, 0), (-0.01, 0), (0, 0.01), (0, -0.01)]:
            certain &= hits(M, tri, dx, dy)[0] == cov
        count += cov
        point[cov] = p[cov]
        depth[cov] = d[cov]
    # How far the hit point and the depth move per pixel: the scale of fixed-point snapping.
    fp = np.zeros(SIZE[::-1])
    fd = np.zeros(SIZE[::-1])
    for axis in (0, 1):
        g = np.abs(np.diff(point, axis=axis)).max(axis=-1)
        gd = np.abs(np.diff(depth, axis=axis))
        pad = [(0, 1) if a == axis else (0, 0) for a in (0, 1)]
        fp = np.maximum(fp, np.pad(g, pad, mode="edge"))
        fd = np.maximum(fd, np.pad(gd, pad, mode="edge"))
    return count, point, depth, certain, fp, fd


# --- rendering with captured fragments ------------------------------------------------------------

def render(M, world, tris, **state):
    """Draw world-space triangles; capture each covered fragment's pixel, world position and
    depth. The colour is a checker computed in the fragment shader from the world position."""
    world = np.asarray(world, np.float64)
    clip = (np.concatenate([world, np.ones((len(world), 1))], axis=1) @ M.T).astype(np.float32)
    records = []

    def vertex(v, u):
        return {"gl_Position": v.position, "world": v.world}

    def fragment(f, u):
        keep = ~f.helper
        records.append((f.frag_coord[keep].copy(), f.world[keep].copy()))
        x, z = f.world[:, 0], f.world[:, 2]
        check = (np.floor(x) + np.floor(z)) % 2
        return np.stack([check, np.zeros_like(x), np.zeros_like(x), np.ones_like(x)], axis=1)

    fb = parvo.Framebuffer(*SIZE).clear((0, 0, 1, 1))
    stats = parvo.draw(fb, parvo.Program(vertex, fragment),
                       {"position": clip, "world": world.astype(np.float32)}, tris, **state)
    W, H = SIZE
    count = np.zeros((H, W), int)
    value = np.full((H, W, 3), np.nan)
    depth = np.full((H, W), np.nan)
    for coord, wv in records:
        x = coord[:, 0].astype(int)
        y = coord[:, 1].astype(int)
        np.add.at(count, (y, x), 1)
        value[y, x] = wv
        depth[y, x] = coord[:, 2]
    return stats, fb, count, value, depth


def check_against_oracle(M, world, tris, min_covered=50, **state):
    """Coverage, world position and depth of a draw against the ray cast."""
    # Additive blending: the ordered path, so every fragment of every triangle is counted.
    stats, fb, count, value, depth = render(M, world, tris, blend="additive", **state)
    world = np.asarray(world, np.float64)
    exp_count, exp_point, exp_depth, certain, fp, fd = oracle(M, world[np.asarray(tris)])
    assert (exp_count[certain] <= 1).all()  # the cases here do not overlap
    np.testing.assert_array_equal(count[certain], exp_count[certain])
    assert count.max() <= 1
    sel = certain & (exp_count == 1)
    assert sel.sum() >= min_covered
    # Within 1e-4 (relative), plus the 1/256-pixel snapping of vertices times the footprint.
    err = np.abs(value[sel] - exp_point[sel]).max(axis=1)
    tol = 1e-4 * (1 + np.abs(exp_point[sel]).max(axis=1)) + fp[sel] / 256
    assert (err <= tol).all(), (err - tol).max()
    derr = np.abs(depth[sel] - exp_depth[sel])
    assert (derr <= 1e-5 + fd[sel] / 256).all(), derr.max()
    return stats, fb, count, exp_count, certain, value, exp_point


# --- triangles through the eye plane and the near and far planes -------------------------------

def test_ground_plane_through_eye_near_and_far_planes():
    # A 2000 x 2000 ground plane under a camera 2 units up: it reaches behind the eye (w < 0),
    # through the near plane and far beyond the far plane; the horizon is in view.
    M = camera((0, 2, 0), (0, 1.2, -4))
    s = 1000.0
    world = [(-s, 0, -s), (s, 0, -s), (s, 0, s), (-s, 0, s)]
    clip = np.concatenate([np.array(world), np.ones((4, 1))], axis=1) @ M.T
    assert (clip[:, 3] < 0).sum() == 2  # the two vertices behind the eye
    stats, fb, count, exp_count, certain, value, exp = check_against_oracle(
        M, world, [[0, 1, 2], [0, 2, 3]], min_covered=1500)
    assert stats.clipped == 2 and stats.outside == 0 and stats.nonfinite == 0
    assert stats.rasterized > 2  # clipped polygons are fanned into several triangles
    # The far plane cuts the plane: between the horizon and the far plane's line on the ground,
    # rays go down towards the ground but reach it only beyond the far plane.
    W, H = SIZE
    cy, cx = np.mgrid[0:H, 0:W] + 0.5
    M_inv = np.linalg.inv(M)

    def unproject(z):
        p = np.stack([cx / W * 2 - 1, cy / H * 2 - 1, np.full_like(cx, z), np.ones_like(cx)],
                     -1) @ M_inv.T
        return p[..., :3] / p[..., 3:]

    y_near, y_far = unproject(-1)[..., 1], unproject(1)[..., 1]
    beyond = (y_far > 0) & (y_far < y_near) & certain
    assert beyond.sum() >= 2 * W  # at least two rows lost to the far plane
    assert (count[beyond] == 0).all()
    assert (count[certain & (y_far < 0)] == 1).all()
    # The checker the fragment shader computed from the interpolated world position equals the
    # analytic checker wherever the hit point is not within 1e-3 of a checker line.
    x, z = exp[..., 0], exp[..., 2]
    away = (np.abs(x - np.round(x)) > 1e-3) & (np.abs(z - np.round(z)) > 1e-3)
    sel = certain & (exp_count == 1) & away
    checker = (np.floor(x) + np.floor(z)) % 2
    np.testing.assert_array_equal(fb.color[..., 0][sel], checker[sel])
    # Uncovered pixels keep the clear colour.
    assert (fb.color[count == 0] == [0, 0, 1, 1]).all()


@pytest.mark.parametrize("behind", [1, 2])
def test_triangle_with_vertices_behind_the_eye(behind):
    # A floor triangle under the eye, which looks down -z from the origin; vertices with
    # z > 0 are behind it (clip w = -z < 0).
    M = camera((0, 0, 0), (0, -0.3, -1), near=0.25, far=30)
    if behind == 1:
        world = [(-3, -1, -6), (3, -1, -6), (0, -1, 4)]
    else:
        world = [(-3, -1, 4), (3, -1, 4), (0.5, -1, -8)]
    clip = np.concatenate([np.array(world, float), np.ones((3, 1))], axis=1) @ M.T
    assert (clip[:, 3] < 0).sum() == behind
    stats, *_ = check_against_oracle(M, world, [[0, 1, 2]], min_covered=200)
    assert stats.clipped == 1 and stats.outside == 0
    assert stats.rasterized >= 1


def test_triangle_crossing_near_plane_only():
    # All w > 0, but part of the triangle is nearer than the near plane.
    M = camera((0, 0, 0), (0, 0, -1), near=2.0, far=50)
    world = [(-2, -1.5, -1.0), (2, -1.0, -1.2), (0.3, 1.5, -6.0)]
    clip = np.concatenate([np.array(world), np.ones((3, 1))], axis=1) @ M.T
    assert (clip[:, 3] > 0).all() and (clip[:, 2] < -clip[:, 3]).sum() == 2
    stats, *_ = check_against_oracle(M, world, [[0, 1, 2]], min_covered=100)
    assert stats.clipped == 1 and stats.outside == 0


def test_triangle_crossing_far_plane():
    M = camera((0, 0, 0), (0, 0, -1), near=0.5, far=10)
    world = [(-3, -2, -4), (3, -2, -4), (0, 2, -30)]
    stats, fb, count, exp_count, certain, *_ = check_against_oracle(M, world, [[0, 1, 2]],
                                                                  min_covered=200)
    assert stats.clipped == 1 and stats.outside == 0
    # With the far plane at 100 (same rays: x and y project alike) it covers more pixels;
    # parvo left those out.
    whole, *_ = hits(camera((0, 0, 0), (0, 0, -1), near=0.5, far=100), np.array(world, float))
    cut = whole & (exp_count == 0) & certain
    assert cut.sum() > 50 and (count[cut] == 0).all()


def test_mesh_through_the_near_plane_stays_watertight():
    # A grid on the floor through the eye plane: clipped edges shared by two triangles get the
    # same new vertices, so no pixel is covered twice or missed.
    M = camera((0, 1, 0), (0, 0.2, -2), near=0.3, far=40)
    n = 6
    xs = np.linspace(-8, 8, n + 1)
    zs = np.linspace(-25, 6, n + 1)
    world = np.array([(x, 0, z) for x in xs for z in zs])
    vid = lambda i, j: i * (n + 1) + j  # noqa: E731
    tris = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)
            tris += [[a, b, c], [a, c, d]] if (i + j) % 2 else [[a, b, d], [b, c, d]]
    stats, fb, count, *_ = check_against_oracle(M, world, tris, min_covered=1000)
    assert stats.clipped > 0
    # The union is the floor rectangle: away from its outline, every pixel it covers is covered
    # once (on shared edges too, where the per-triangle oracle above is ambiguous).
    rect = np.array([[(xs[0], 0, zs[0]), (xs[-1], 0, zs[0]), (xs[-1], 0, zs[-1])],
                     [(xs[0], 0, zs[0]), (xs[-1], 0, zs[-1]), (xs[0], 0, zs[-1])]])

    def union(dx=0.0, dy=0.0):
        return hits(M, rect[0], dx, dy)[0] | hits(M, rect[1], dx, dy)[0]

    inside = union()
    outline = np.zeros_like(inside)
    for dx, dy in [(0.01, 0), (-0.01, 0), (0, 0.01), (0, -0.01)]:
        outline |= union(dx, dy) != inside
    np.testing.assert_array_equal(count[~outline], inside[~outline].astype(int))
    assert count.max() == 1 and inside.sum() > 1000


# --- triangles wholly outside, and far outside the screen ---------------------------------------

def _draw_clip(positions, indices=None, varying=None, qualifiers=None, **state):
    rec = []

    def vertex(v, u):
        out = {"gl_Position": v.p}
        if varying is not None:
            out["val"] = v.val
        return out

    def fragment(f, u):
        keep = ~f.helper
        rec.append((f.frag_coord[keep].copy(),
                    f.val[keep].copy() if varying is not None else None))
        return np.ones((len(f), 4), np.float32)

    attrs = {"p": np.asarray(positions, np.float32)}
    if varying is not None:
        attrs["val"] = np.asarray(varying, np.float32)
    fb = parvo.Framebuffer(*SIZE).clear((0, 0, 0, 0))
    stats = parvo.draw(fb, parvo.Program(vertex, fragment, qualifiers), attrs, indices,
                       blend="additive", **state)
    W, H = SIZE
    count = np.zeros((H, W), int)
    val = np.full((H, W), np.nan)
    for coord, v in rec:
        x, y = coord[:, 0].astype(int), coord[:, 1].astype(int)
        np.add.at(count, (y, x), 1)
        if v is not None:
            val[y, x] = v
    return stats, fb, count, val


@pytest.mark.parametrize("case", ["behind_eye", "beyond_far", "before_near", "right_1e6",
                                  "below_1e6"])
def test_triangles_wholly_outside_are_dropped_and_counted(case):
    if case == "behind_eye":
        p = [[0, 0, 0, -1], [1, 0, 0, -2], [0, 1, 0, -1]]
    elif case == "beyond_far":
        p = [[0, 0, 1.5, 1], [1, 0, 2, 1], [0, 1, 3, 1]]
    elif case == "before_near":
        p = [[0, 0, -1.5, 1], [1, 0, -2, 1], [0, 1, -3, 1]]
    elif case == "right_1e6":
        p = [[1e6, 0, 0, 1], [1e6 + 5, 0, 0, 1], [1e6, 5, 0, 1]]
    else:
        p = [[-3, -1e6, 0, 1], [3, -1e6, 0, 1], [0, -2e6, 0, 1]]
    # A visible triangle in the same draw still draws.
    visible = [[-1, -1, 0, 1], [1, -1, 0, 1], [-1, 1, 0, 1]]
    stats, fb, count, _ = _draw_clip(p + visible)
    assert stats.outside == 1 and stats.clipped == 0 and stats.nonfinite == 0
    assert stats.triangles == 2 and stats.rasterized == 1
    cy, cx = np.mgrid[0:SIZE[1], 0:SIZE[0]] + 0.5
    np.testing.assert_array_equal(count, (cx + cy < SIZE[0]).astype(int))
    # Alone, nothing is drawn and the framebuffer is untouched.
    stats, fb, count, _ = _draw_clip(p)
    assert stats.outside == 1 and stats.rasterized == 0 and stats.fragments == 0
    assert (fb.color == 0).all() and (fb.depth == 1).all()


@pytest.mark.parametrize("w", [1.0, 3.0])
def test_huge_triangle_edge_through_the_screen(w):
    # Vertices at +-1e6 NDC: the hypotenuse is the line x + y = 0 through the screen's middle.
    # The guard band clips the triangle; coverage and a varying linear in NDC x stay exact.
    ndc = np.array([[-1e6, -1e6], [1e6, -1e6], [-1e6, 1e6]])
    ws = np.array([w, 1.0, 2.0 * w])  # different w per vertex: the same screen triangle
    p = np.concatenate([ndc * ws[:, None], np.zeros((3, 1)), ws[:, None]], axis=1)
    # x_ndc is linear in window space: interpolate it noperspective.
    stats, fb, count, val = _draw_clip(p, varying=ndc[:, 0], qualifiers={"val": "noperspective"})
    assert stats.clipped == 1 and stats.outside == 0
    W, H = SIZE
    cy, cx = np.mgrid[0:H, 0:W] + 0.5
    s = cx + cy - W  # < 0 inside
    assert (count[s < -0.01] == 1).all() and (count[s > 0.01] == 0).all()
    sel = count == 1
    np.testing.assert_allclose(val[sel], (cx / W * 2 - 1)[sel], atol=1e-4, rtol=0)


def test_huge_triangle_containing_the_screen():
    p = np.array([[-1e6, -1e6, 0.2, 1], [3e6, -1e6, 0.2, 1], [-1e6, 3e6, 0.2, 1]])
    stats, fb, count, v = _draw_clip(p, varying=p[:, 0], depth_test="less")
    assert stats.clipped == 1 and stats.outside == 0
    assert (count == 1).all()
    # The varying is x_ndc: at each pixel centre 2 (x + 1/2) / W - 1.
    W = SIZE[0]
    np.testing.assert_allclose(v, np.broadcast_to((np.arange(W) + 0.5) / W * 2 - 1, v.shape),
                               atol=1e-4, rtol=0)
    np.testing.assert_allclose(fb.depth, 0.6, atol=1e-6)  # window z = (0.2 + 1) / 2


def test_noperspective_after_near_clipping_stays_linear_in_window_space():
    # All w > 0, two vertices in front of the near plane: the clipped polygon's new vertices get
    # noperspective values at their window-space parameter, so a varying equal to each vertex's
    # window x is the pixel centre's x everywhere.
    M = camera((0, 0, 0), (0, 0, -1), near=2.0, far=50)
    world = np.array([(-2, -1.5, -1.0), (2, -1.0, -1.2), (0.3, 1.5, -6.0)])
    clip = np.concatenate([world, np.ones((3, 1))], axis=1) @ M.T
    win_x = (clip[:, 0] / clip[:, 3] + 1) / 2 * SIZE[0]
    stats, fb, count, val = _draw_clip(clip, varying=win_x, qualifiers={"val": "noperspective"})
    assert stats.clipped == 1
    sel = count == 1
    assert sel.sum() > 100
    cx = np.broadcast_to(np.arange(SIZE[0]) + 0.5, sel.shape)
    np.testing.assert_allclose(val[sel], cx[sel], atol=2e-3)


# --- non-finite vertices ------------------------------------------------------------------------

@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("column", [0, 1, 2, 3])
def test_nonfinite_vertices_are_dropped_and_counted(bad, column):
    good = [[-1, -1, 0, 1], [1, -1, 0, 1], [-1, 1, 0, 1]]
    broken = [[0.5, 0.5, 0, 1], [0.9, 0.5, 0, 1], [0.5, 0.9, 0, 1]]
    broken[1][column] = bad
    also_broken = [[-1, 1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1]]
    also_broken[2][column] = bad
    stats, fb, count, _ = _draw_clip(broken + good + also_broken)
    assert stats.nonfinite == 2 and stats.triangles == 3 and stats.rasterized == 1
    assert stats.outside == 0 and stats.clipped == 0
    cy, cx = np.mgrid[0:SIZE[1], 0:SIZE[0]] + 0.5
    np.testing.assert_array_equal(count, (cx + cy < SIZE[0]).astype(int))


def test_shared_nonfinite_vertex_drops_every_triangle_using_it():
    p = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1],
                  [np.nan, 0, 0, 1]], np.float32)
    tris = [[0, 1, 2], [0, 2, 3], [4, 0, 1], [2, 3, 4]]
    stats, fb, count, _ = _draw_clip(p, tris)
    assert stats.nonfinite == 2 and stats.rasterized == 2
    assert (count == 1).all()
    # With the visibility path (opaque) too.
    fb = parvo.Framebuffer(*SIZE).clear((0, 0, 0, 0))
    prog = parvo.Program(lambda v, u: {"gl_Position": v.p},
                         lambda f, u: np.ones((len(f), 4), np.float32))
    stats = parvo.draw(fb, prog, {"p": p}, tris)
    assert stats.nonfinite == 2 and stats.path == "visibility" and (fb.color == 1).all()


def test_clipped_count_and_pieces_keep_primitive_id():
    # Triangle 0 inside, triangle 1 through the near plane, triangle 2 wholly beyond far.
    inside = [[-1, -1, 0, 1], [0, -1, 0, 1], [-1, 0, 0, 1]]
    through = [[0, 0, -2, 1], [1, 0, 0.5, 1], [0, 1, 0.5, 1]]
    beyond = [[0, 0, 2, 1], [1, 0, 2, 1], [0, 1, 2, 1]]
    rec = []

    def fragment(f, u):
        rec.append(f.primitive_id[~f.helper])
        return np.ones((len(f), 4), np.float32)

    fb = parvo.Framebuffer(*SIZE)
    prog = parvo.Program(lambda v, u: {"gl_Position": v.p}, fragment)
    stats = parvo.draw(fb, prog, {"p": np.array(inside + through + beyond, np.float32)})
    assert (stats.clipped, stats.outside, stats.nonfinite) == (1, 1, 0)
    assert set(np.concatenate(rec).tolist()) == {0, 1}


@pytest.mark.parametrize("n", [0, 1, 1000, 4099])
def test_class_counts_are_bincount(n):
    from parvo._kernels.clip import count_classes

    cls = np.random.default_rng(n).integers(0, 4, n).astype(np.int8)
    np.testing.assert_array_equal(count_classes(cls), np.bincount(cls, minlength=4))


@pytest.mark.parametrize("bad", [None, 0, 199_999, "nan"])
def test_classes_skip_the_triangles_only_when_every_vertex_is_inside(bad):
    # Enough vertices for two lanes: a vertex outside in either lane's part must be seen.
    from parvo._kernels.clip import INSIDE, NONFINITE, CROSSING, classify_triangles

    n = 200_000
    rng = np.random.default_rng(3)
    pos = np.c_[rng.uniform(-0.5, 0.5, (n, 3)), np.ones(n)].astype(np.float32)
    tris = rng.integers(0, n, (n, 3))
    if bad == "nan":
        pos[n // 2, 1] = np.nan
        bad = n // 2
    elif bad is not None:
        pos[bad, 2] = -2.0  # beyond z = -w
    cls = classify_triangles(pos, 1.0, 1e-5, tris)
    if bad is None:
        assert cls is None
        return
    uses = (tris == bad).any(axis=1)
    assert uses.any()
    assert (cls[~uses] == INSIDE).all()
    assert (cls[uses] == (NONFINITE if np.isnan(pos[bad]).any() else CROSSING)).all()
