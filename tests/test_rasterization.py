"""Analytic tests of rasterization: coverage, the fill rule and watertightness (§14.6).

Coverage is decided at pixel centres (x + 1/2, y + 1/2). A centre exactly on an edge is inside
for left and bottom edges (y-up window coordinates) and outside for right and top ones, so a
triangulated region covers each of its pixel centres exactly once. Vertices here are placed on
multiples of 1/256 pixel (parvo's fixed-point grid), so every expected value is exact.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import parvo

COUNT = 1.0 / 64.0  # additive colour per fragment: counts stay exact in float32


def to_clip(xy, size, w=None, z=0.0):
    """Clip coordinates (N, 4) whose window position (viewport (0, 0, *size)) is ``xy``."""
    xy = np.asarray(xy, np.float64).reshape(-1, 2)
    w = np.ones(len(xy)) if w is None else np.broadcast_to(np.asarray(w, np.float64), len(xy))
    ndc = xy / np.asarray(size, np.float64) * 2.0 - 1.0
    p = np.stack([ndc[:, 0] * w, ndc[:, 1] * w, np.full(len(xy), z) * w, w], axis=1)
    return p.astype(np.float32)


def _count_program():
    return parvo.Program(lambda v, u: {"gl_Position": v.p},
                         lambda f, u: np.full((len(f), 4), COUNT, np.float32))


def _id_program():
    # Colour (id + 1) / 256 in red: exact in float32, 0 means "no triangle".
    return parvo.Program(
        lambda v, u: {"gl_Position": v.p},
        lambda f, u: np.stack([(f.primitive_id + 1) / 256.0] + [np.ones(len(f))] * 3, axis=1),
    )


def coverage_count(width, height, positions, indices=None, viewport=None):
    """How many fragments each pixel got (additive blending), window rows; and the stats."""
    fb = parvo.Framebuffer(width, height).clear((0, 0, 0, 0))
    stats = parvo.draw(fb, _count_program(), {"p": positions}, indices, blend="additive",
                       viewport=viewport)
    return np.rint(fb.color[..., 0] / COUNT).astype(int), stats


def owners(width, height, positions, indices=None, viewport=None, ordered=False):
    """The triangle id seen at each pixel (-1 for none), window rows."""
    fb = parvo.Framebuffer(width, height).clear((0, 0, 0, 0))
    # A blend that replaces forces the primitive-order path; None takes the visibility path.
    blend = parvo.Blend("one", "zero") if ordered else None
    stats = parvo.draw(fb, _id_program(), {"p": positions}, indices, blend=blend,
                       viewport=viewport)
    assert stats.path == ("ordered" if ordered else "visibility")
    return np.rint(fb.color[..., 0] * 256).astype(int) - 1


def centres(width, height):
    """Pixel-centre coordinates cx, cy (H, W), window rows."""
    cy, cx = np.mgrid[0:height, 0:width] + 0.5
    return cx, cy


def rect_expected(width, height, x0, y0, x1, y1):
    """Fill rule for an axis-aligned rectangle: left and bottom edges in, right and top out."""
    cx, cy = centres(width, height)
    return ((cx >= x0) & (cx < x1) & (cy >= y0) & (cy < y1)).astype(int)


# --- exact point-in-triangle oracle on the 1/256 grid -----------------------------------------

def exact_inside(tri256, width, height):
    """Coverage of a triangle with integer vertices in 1/256 pixel, by the documented rule."""
    (ax, ay), (bx, by), (cx, cy) = [tuple(int(c) for c in v) for v in tri256]
    area = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
    if area == 0:
        return np.zeros((height, width), bool)
    if area < 0:
        (bx, by), (cx, cy) = (cx, cy), (bx, by)
    py, px = np.mgrid[0:height, 0:width].astype(np.int64) * 256 + 128
    inside = np.ones((height, width), bool)
    for (x_a, y_a), (x_b, y_b) in [((ax, ay), (bx, by)), ((bx, by), (cx, cy)),
                                   ((cx, cy), (ax, ay))]:
        e = (x_b - x_a) * (py - y_a) - (y_b - y_a) * (px - x_a)
        # Centres on the edge count only for left edges (going down in a ccw triangle) and the
        # bottom edge (horizontal, going right).
        owns = (y_b - y_a) < 0 or ((y_b - y_a) == 0 and (x_b - x_a) > 0)
        inside &= (e >= 0) if owns else (e > 0)
    return inside


# --- fill rule: exact cases ---------------------------------------------------------------------

@pytest.mark.parametrize("diagonal", ["up", "down"])
@pytest.mark.parametrize("winding", ["ccw", "cw"])
@pytest.mark.parametrize("rect", [
    (2.5, 1.5, 6.5, 4.5),   # every edge through a row or column of pixel centres
    (2.0, 1.0, 6.0, 4.0),   # edges on pixel boundaries
    (0.5, 0.5, 15.5, 15.5),  # one pixel inside each edge of the screen
    (3.5, 3.5, 4.5, 4.5),   # one pixel: left and bottom edges through its centre
    (3.5, 3.5, 3.5, 9.5),   # zero width: nothing
    (2.25, 7.75, 9.75, 8.25),  # between rows of centres: nothing
])
def test_rectangle_fill_rule(rect, winding, diagonal):
    x0, y0, x1, y1 = rect
    corners = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
    tris = [[0, 1, 2], [0, 2, 3]] if diagonal == "up" else [[0, 1, 3], [1, 2, 3]]
    tris = np.array(tris)
    if winding == "cw":
        tris = tris[:, ::-1]
    count, stats = coverage_count(16, 16, to_clip(corners, (16, 16)), tris)
    expected = rect_expected(16, 16, *rect)
    np.testing.assert_array_equal(count, expected)
    assert stats.fragments == expected.sum()


def test_rectangle_fill_rule_by_hand():
    # [2.5, 6.5) x [1.5, 4.5): columns 2..5, rows 1..3 (centres 2.5..5.5 and 1.5..3.5).
    count, _ = coverage_count(8, 6, to_clip([(2.5, 1.5), (6.5, 1.5), (6.5, 4.5), (2.5, 4.5)],
                                            (8, 6)), [[0, 1, 2], [0, 2, 3]])
    expected = np.zeros((6, 8), int)
    expected[1:4, 2:6] = 1
    np.testing.assert_array_equal(count, expected)


def test_shared_vertical_and_horizontal_edges_through_centres_cover_once():
    # Four rectangles meeting at x = 4.5 and y = 3.5, both through pixel centres.
    xs, ys = [1.5, 4.5, 7.5], [0.5, 3.5, 6.5]
    pts, tris = [], []
    for i in range(2):
        for j in range(2):
            k = len(pts)
            pts += [(xs[i], ys[j]), (xs[i + 1], ys[j]), (xs[i + 1], ys[j + 1]), (xs[i], ys[j + 1])]
            tris += [[k, k + 1, k + 2], [k, k + 2, k + 3]]
    count, _ = coverage_count(10, 8, to_clip(pts, (10, 8)), tris)
    np.testing.assert_array_equal(count, rect_expected(10, 8, 1.5, 0.5, 7.5, 6.5))
    # The shared column x = 4.5 belongs to the rectangles on its right, the shared row y = 3.5
    # to those above it: rectangle (i, j) owns centres with xs[i] <= cx < xs[i + 1] and
    # ys[j] <= cy < ys[j + 1], i.e. triangles 4 i + 2 j and 4 i + 2 j + 1.
    ids = owners(10, 8, to_clip(pts, (10, 8)), tris)
    cx, cy = centres(10, 8)
    inside = rect_expected(10, 8, 1.5, 0.5, 7.5, 6.5) == 1
    block = 4 * (cx >= 4.5) + 2 * (cy >= 3.5)
    assert ((ids == block) | (ids == block + 1))[inside].all()
    assert (ids[~inside] == -1).all()
    assert (ids[0:3, 4] >= 4).all() and (ids[3, 1:4] // 2 == 1).all()


def test_right_triangles_with_edges_through_centres():
    # Lower-left triangle: bottom y = 0.5 and left x = 0.5 in, hypotenuse x + y = 9 out (it is a
    # right edge). The upper-right one shares the hypotenuse as its left edge and owns it.
    size = (10, 10)
    cx, cy = centres(*size)
    lower = to_clip([(0.5, 0.5), (8.5, 0.5), (0.5, 8.5)], size)
    upper = to_clip([(8.5, 0.5), (8.5, 8.5), (0.5, 8.5)], size)
    c_low, _ = coverage_count(*size, lower)
    c_up, _ = coverage_count(*size, upper)
    exp_low = (cx >= 0.5) & (cy >= 0.5) & (cx + cy < 9)
    exp_up = (cx < 8.5) & (cy < 8.5) & (cx + cy >= 9)
    np.testing.assert_array_equal(c_low, exp_low)
    np.testing.assert_array_equal(c_up, exp_up)
    # Together they tile [0.5, 8.5)^2: eight columns by eight rows.
    assert ((c_low + c_up) == rect_expected(*size, 0.5, 0.5, 8.5, 8.5)).all()
    assert (c_low + c_up).sum() == 64


def test_viewport_offsets_and_scissors():
    # A quad over the whole NDC square fills exactly the viewport, inside the framebuffer.
    quad = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], np.float32)
    count, _ = coverage_count(20, 12, quad, [[0, 1, 2], [0, 2, 3]], viewport=(3, 2, 8, 6))
    expected = np.zeros((12, 20), int)
    expected[2:8, 3:11] = 1
    np.testing.assert_array_equal(count, expected)
    # A viewport partly outside the framebuffer is cut at its edges.
    count, _ = coverage_count(20, 12, quad, [[0, 1, 2], [0, 2, 3]], viewport=(-4, 6, 10, 10))
    expected = np.zeros((12, 20), int)
    expected[6:12, 0:6] = 1
    np.testing.assert_array_equal(count, expected)


# --- single triangles against the analytic test ---------------------------------------------------

@pytest.mark.parametrize("seed", range(40))
def test_triangle_coverage_equals_point_in_triangle_on_grid(seed):
    rng = np.random.default_rng(seed)
    size = (48, 40)
    # Vertices on the 1/256 grid, some snapped to pixel centres or pixel edges.
    tri = rng.integers(-8 * 256, 56 * 256, size=(3, 2))
    snap = rng.choice([1, 128, 256], size=(3, 2))
    tri = tri // snap * snap
    expected = exact_inside(tri, *size)
    count, stats = coverage_count(*size, to_clip(tri / 256.0, size))
    np.testing.assert_array_equal(count, expected.astype(int))
    assert stats.fragments == expected.sum()
    # The visibility pass (covered runs of each row) gives the same pixels.
    np.testing.assert_array_equal(owners(*size, to_clip(tri / 256.0, size)),
                                  np.where(expected, 0, -1))


@pytest.mark.parametrize("seed", range(12))
def test_triangle_coverage_strictly_inside_and_outside(seed):
    # Arbitrary float vertices: centres clearly inside are covered, clearly outside are not.
    rng = np.random.default_rng(100 + seed)
    size = (40, 40)
    tri = rng.uniform(-10, 50, size=(3, 2))
    w = rng.uniform(0.5, 3.0, size=3)
    count, _ = coverage_count(*size, to_clip(tri, size, w=w))
    cx, cy = centres(*size)
    a, b, c = tri
    area = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
    d = []
    for p, q in [(a, b), (b, c), (c, a)]:
        e = ((q[0] - p[0]) * (cy - p[1]) - (q[1] - p[1]) * (cx - p[0])) * np.sign(area)
        d.append(e / np.hypot(*(q - p)))  # signed distance to the edge, > 0 inside
    d = np.array(d)
    inside = (d > 0.02).all(axis=0)
    outside = (d < -0.02).any(axis=0)
    assert inside.any()
    assert (count[inside] == 1).all()
    assert (count[outside] == 0).all()
    assert count.max() <= 1


def test_degenerate_triangles_draw_nothing():
    size = (16, 16)
    pts = to_clip([(1.5, 1.5), (8.5, 8.5), (12.5, 12.5), (3.5, 1.5), (3.5, 1.5), (3.5, 1.5)],
                  size)
    count, stats = coverage_count(*size, pts)
    assert count.sum() == 0
    assert stats.rasterized == 0 and stats.fragments == 0 and stats.triangles == 2


def test_tiny_triangle_between_centres_draws_nothing():
    size = (8, 8)
    count, stats = coverage_count(*size, to_clip([(2.6, 2.6), (3.4, 2.6), (3.0, 3.4)], size))
    assert count.sum() == 0 and stats.fragments == 0
    count, stats = coverage_count(*size, to_clip([(2.4, 2.4), (2.6, 2.4), (2.5, 2.6)], size))
    expected = np.zeros((8, 8), int)
    expected[2, 2] = 1
    np.testing.assert_array_equal(count, expected)


def test_t_junction_filler_that_is_degenerate_only_before_snapping():
    # P -> Q passes through the pixel centre C = (11.5, 6.5). R lies exactly on P -> Q in
    # floating point, but snaps 1/512 px below it, so the path P -> R -> Q of the triangles
    # below leaves a sliver above it. The filler (P, R, Q) has zero area before snapping and a
    # positive one after; coverage is decided in fixed point, so it must fill the sliver,
    # which holds C (its edge Q -> P goes down: a left edge, inclusive; the triangle above has
    # P -> Q as a right edge).
    size = (32, 32)
    P, Q = (1.5, 1.5), (21.5, 11.5)
    R = (9.5 + 0.625 / 256, 5.5 + 0.3125 / 256)
    S, U = (6.5, 14.5), (16.5, 1.0)
    pts = np.array([P, Q, S, R, U])
    tris = [[0, 1, 2], [0, 4, 3], [3, 4, 1], [0, 3, 1]]
    count, stats = coverage_count(*size, to_clip(pts, size), tris)
    assert count[6, 11] == 1
    # The same as the exact fill rule applied to the snapped vertices, triangle by triangle.
    snapped = np.floor(pts * 256 + 0.5).astype(np.int64)
    expected = sum(exact_inside(snapped[t], *size).astype(int) for t in tris)
    np.testing.assert_array_equal(count, expected)
    assert count.max() == 1 and stats.rasterized == 4
    # The opaque path agrees.
    assert owners(*size, to_clip(pts, size), tris)[6, 11] == 3


# --- watertightness ---------------------------------------------------------------------------

# The framebuffer crosses 64-pixel tile boundaries; the 128x128 viewport keeps the clip <-> window
# mapping exact for coordinates on the 1/256 grid (the scissor cuts the viewport at 96 x 80).
FB, VIEW = (96, 80), (128, 128)


def _lines(rng, lo, hi, n):
    """n + 1 increasing grid lines from lo to hi (in units), gaps >= 5 units."""
    inner = np.sort(rng.choice(np.arange(lo + 5, hi - 4), size=n - 1, replace=False)) \
        if n > 1 else np.zeros(0, np.int64)
    lines = np.concatenate([[lo], inner, [hi]]).astype(np.int64)
    ok = np.all(np.diff(lines) >= 5)
    return lines if ok else np.linspace(lo, hi, n + 1).round().astype(np.int64)


def grid_mesh(rng, x0, y0, x1, y1, nx, ny):
    """A jittered grid over [x0, x1] x [y0, y1] (integer units), random diagonals."""
    xs = _lines(rng, x0, x1, nx)
    ys = _lines(rng, y0, y1, ny)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")  # (nx + 1, ny + 1)
    gx, gy = gx.copy(), gy.copy()
    # Jitter by at most a fifth of the neighbouring gaps: every cell stays strictly convex.
    for i in range(nx + 1):
        for j in range(ny + 1):
            jx = min(xs[max(i, 1)] - xs[max(i, 1) - 1], xs[min(i, nx - 1) + 1] - xs[min(i, nx - 1)])
            jy = min(ys[max(j, 1)] - ys[max(j, 1) - 1], ys[min(j, ny - 1) + 1] - ys[min(j, ny - 1)])
            if 0 < i < nx:  # not on the left or right side: may move in x
                gx[i, j] += rng.integers(-(jx // 5), jx // 5 + 1)
            if 0 < j < ny:
                gy[i, j] += rng.integers(-(jy // 5), jy // 5 + 1)
    vid = lambda i, j: i * (ny + 1) + j  # noqa: E731
    tris = []
    for i in range(nx):
        for j in range(ny):
            a, b, c, d = vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)
            tris += [[a, b, c], [a, c, d]] if rng.random() < 0.5 else [[a, b, d], [b, c, d]]
    return np.stack([gx.ravel(), gy.ravel()], axis=1), np.array(tris)


def fan_mesh(rng, x0, y0, x1, y1, n):
    """A fan from one interior point to points along the rectangle's boundary."""
    per = 2 * (x1 - x0) + 2 * (y1 - y0)
    ts = np.unique(np.concatenate([[0, x1 - x0, x1 - x0 + y1 - y0, 2 * (x1 - x0) + y1 - y0],
                                   rng.integers(0, per, size=n)]))
    pts = []
    for t in ts:  # walk the boundary counter-clockwise from (x0, y0)
        if t < x1 - x0:
            pts.append((x0 + t, y0))
        elif t < x1 - x0 + y1 - y0:
            pts.append((x1, y0 + t - (x1 - x0)))
        elif t < 2 * (x1 - x0) + y1 - y0:
            pts.append((x1 - (t - (x1 - x0 + y1 - y0)), y1))
        else:
            pts.append((x0, y1 - (t - (2 * (x1 - x0) + y1 - y0))))
    centre = (rng.integers(x0 + 1, x1), rng.integers(y0 + 1, y1))
    pts.append(centre)
    k = len(pts) - 1
    tris = [[k, i, (i + 1) % k] for i in range(k)]
    return np.array(pts, np.int64), np.array(tris)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(["grid", "fan"]),
    # Vertex grid in 1/256 px: free on the fixed-point grid, half pixels (centres and pixel
    # edges), whole pixels; 0: off the grid (a 1/8 px grid under a non-dyadic affine map).
    step=st.sampled_from([1, 128, 256, 0]),
    nx=st.integers(1, 5),
    ny=st.integers(1, 5),
    perspective=st.booleans(),
)
def test_watertight_rectangle_triangulations(seed, kind, step, nx, ny, perspective):
    rng = np.random.default_rng(seed)
    exact = step != 0
    step = step or 32
    # The rectangle [x0, x1] x [y0, y1] in integer units of step / 256 pixel; with step 128 its
    # sides and vertices lie on pixel centres and pixel edges.
    units = 256 // step  # units per pixel
    lo_x, hi_x = -4 * units, (FB[0] + 4) * units
    lo_y, hi_y = -4 * units, (FB[1] + 4) * units
    span = max(6 * max(nx, ny), 2 * units)
    x0 = int(rng.integers(lo_x, hi_x - span))
    y0 = int(rng.integers(lo_y, hi_y - span))
    x1 = int(rng.integers(x0 + span, min(hi_x, x0 + span + 60 * units) + 1))
    y1 = int(rng.integers(y0 + span, min(hi_y, y0 + span + 60 * units) + 1))
    if kind == "grid":
        pts, tris = grid_mesh(rng, x0, y0, x1, y1, nx, ny)
    else:
        pts, tris = fan_mesh(rng, x0, y0, x1, y1, nx * ny)
    scale = np.full(2, step / 256.0)
    offset = np.zeros(2)
    if not exact:
        scale *= 1 + rng.uniform(-0.01, 0.01, 2) * np.sqrt(2)
        offset = rng.uniform(-0.5, 0.5, 2) / 3
    xy = pts * scale + offset
    X0, Y0 = np.array([x0, y0]) * scale + offset
    X1, Y1 = np.array([x1, y1]) * scale + offset

    # Check the construction: a tiling, every triangle with positive area.
    a, b, c = (xy[tris[:, k]] for k in range(3))
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    assert (area > 0).all()
    np.testing.assert_allclose(area.sum() / 2, (X1 - X0) * (Y1 - Y0))

    # Random windings, vertex rotations and triangle order; exact power-of-two w per vertex.
    flip = rng.random(len(tris)) < 0.5
    tris[flip] = tris[flip][:, [0, 2, 1]]
    roll = rng.integers(0, 3, len(tris))
    tris = np.array([np.roll(t, r) for t, r in zip(tris, roll)])
    tris = tris[rng.permutation(len(tris))]
    w = 2.0 ** rng.integers(-1, 3, len(xy)) if perspective else None
    # Degenerate slivers along shared edges must add nothing.
    slivers = np.array([[t[0], t[1], t[0]] for t in tris[:3]])
    all_tris = np.concatenate([tris, slivers])
    positions = to_clip(xy, VIEW, w=w)
    viewport = (0, 0, *VIEW)

    expected = rect_expected(*FB, X0, Y0, X1, Y1)
    count, stats = coverage_count(*FB, positions, all_tris, viewport=viewport)
    if exact:
        sure = np.ones(FB[::-1], bool)
    else:
        # Off the grid, the sides move by up to 1/512 px when snapped: skip centres that close.
        cx, cy = centres(*FB)
        sure = (np.minimum(np.abs(cx - X0), np.abs(cx - X1)) > 0.005) & \
               (np.minimum(np.abs(cy - Y0), np.abs(cy - Y1)) > 0.005)
    np.testing.assert_array_equal(count[sure], expected[sure])
    assert count.max() <= 1
    assert stats.fragments == count.sum()
    assert stats.triangles == len(all_tris) and stats.rasterized == len(tris)
    assert stats.clipped == stats.outside == 0

    # The visibility path (opaque draw) picks the same single owner per pixel as the ordered one,
    # and the owner's closed triangle contains the pixel centre (to within the snapping).
    vis = owners(*FB, positions, all_tris, viewport=viewport)
    ordered = owners(*FB, positions, all_tris, viewport=viewport, ordered=True)
    np.testing.assert_array_equal(vis, ordered)
    assert ((vis >= 0) == (count == 1)).all()
    cx, cy = centres(*FB)
    for t in np.unique(vis[vis >= 0]):
        p = xy[all_tris[t]]
        sel = vis == t
        sign = np.sign((p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1])
                       - (p[2, 0] - p[0, 0]) * (p[1, 1] - p[0, 1]))
        for i in range(3):
            q, r = p[i], p[(i + 1) % 3]
            e = (r[0] - q[0]) * (cy[sel] - q[1]) - (r[1] - q[1]) * (cx[sel] - q[0])
            slack = 0 if exact else 0.005 * np.hypot(*(r - q))
            assert (sign * e >= -slack).all()


def test_setup_keeps_its_arrays_for_the_next_draw_once_free():
    # Each thread keeps one set of setup arrays from draw to draw; a draw made while they are
    # in use (from inside a shader) gets its own. On a new thread, which has no set yet.
    import threading

    errors = []

    def body():
        try:
            _setup_reuse()
        except BaseException as err:  # re-raised below, on the test's thread
            errors.append(err)

    t = threading.Thread(target=body)
    t.start()
    t.join()
    if errors:
        raise errors[0]


def _setup_reuse():
    from parvo.rasterization import setup_triangles
    from parvo.state import make_state

    rng = np.random.default_rng(4)
    position = np.c_[rng.uniform(-1, 1, (300, 2)), rng.uniform(0, 1, 300),
                     np.ones(300)].astype(np.float32)
    tris = rng.integers(0, 300, (100, 3))
    state = make_state((64, 64), "less", True, None, "ccw", None, (True,) * 4, None,
                       (0.0, 1.0))
    first = setup_triangles(position, tris, state, (64, 64))
    X, bary = first.X.copy(), first.bary.copy()
    second = setup_triangles(position, tris[::-1], state, (64, 64))
    assert not np.shares_memory(first.X, second.X)
    assert np.array_equal(first.X, X) and np.array_equal(first.bary, bary)
    kept = first.X
    del first, second
    third = setup_triangles(position, tris[::-1], state, (64, 64))
    assert np.shares_memory(third.X, kept)
    fresh = setup_triangles(position, tris[::-1], state, (64, 64))  # third is in use
    for name in ("X", "Y", "Z", "IW", "vid", "area", "bias", "front", "bbox", "bary", "src",
                 "prov", "start", "tris"):
        assert np.array_equal(getattr(third, name), getattr(fresh, name)), name


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_tile_bins_are_the_triangles_touching_each_tile_in_primitive_order(threads):
    from parvo.rasterization import TILE, bin_triangles

    rng = np.random.default_rng(threads)
    ntx, nty, T = 5, 4, 700
    x0 = rng.integers(-10, ntx * TILE, T)
    y0 = rng.integers(-10, nty * TILE, T)
    w = rng.choice([0, 3, 40, 150], T)  # within a tile, across a few, and wide
    bbox = np.stack([np.maximum(x0, 0), np.maximum(y0, 0),
                     np.minimum(x0 + w, ntx * TILE - 1), np.minimum(y0 + w // 2, nty * TILE - 1)],
                    axis=1).astype(np.int32)
    bbox[::13, 0] = bbox[::13, 2] + 1  # empty boxes touch no tile
    area = rng.integers(0, 4, T)  # 0: dropped
    start, tris = bin_triangles(bbox, area, ntx, nty, threads)
    for ty in range(nty):
        for tx in range(ntx):
            want = [t for t in range(T) if area[t] and bbox[t, 0] <= bbox[t, 2]
                    and bbox[t, 1] <= bbox[t, 3]
                    and bbox[t, 0] // TILE <= tx <= bbox[t, 2] // TILE
                    and bbox[t, 1] // TILE <= ty <= bbox[t, 3] // TILE]
            i = ty * ntx + tx
            assert tris[start[i]:start[i + 1]].tolist() == want, (tx, ty)
    assert start[0] == 0 and start[-1] == len(tris) > T


def test_quad_primitives_is_the_repeat_of_each_quads_triangle():
    from types import SimpleNamespace

    from parvo.rasterization import Quads, quad_primitives

    rng = np.random.default_rng(3)
    T, Q = 50, 300
    setup = SimpleNamespace(front=rng.random(T) < 0.5, src=rng.integers(0, 40, T))
    source = rng.integers(0, 1000, 40)
    quads = Quads(rng.integers(0, T, Q), np.zeros(Q, np.int32), np.zeros(Q, np.int32),
                  np.full(Q, 15, np.uint8))
    for q0, q1 in ((0, Q), (17, 230), (5, 5)):
        front, ids = quad_primitives(setup, quads, q0, q1, source)
        tri = quads.tri[q0:q1]
        np.testing.assert_array_equal(front, np.repeat(setup.front[tri], 4))
        np.testing.assert_array_equal(ids, np.repeat(source[setup.src[tri]], 4))
        assert ids.dtype == source.dtype and front.dtype == np.bool_


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("size", [(64, 64), (150, 97)])
def test_visibility_counts_each_tiles_visible_quads(size, threads):
    from parvo.rasterization import (_k, resolve_visibility, setup_triangles,
                                     visible_quads)
    from parvo.state import make_state

    rng = np.random.default_rng(size[0])
    n = 60
    position = np.c_[rng.uniform(-1.2, 1.2, (3 * n, 2)), rng.uniform(0, 1, 3 * n),
                     np.ones(3 * n)].astype(np.float32)
    tris = np.arange(3 * n).reshape(n, 3)
    state = make_state(size, "less", True, None, "ccw", None, (True,) * 4, None, (0.0, 1.0))
    before = parvo.get_num_threads()
    parvo.set_num_threads(threads)
    try:
        fb = parvo.Framebuffer(*size).clear()
        setup = setup_triangles(position, tris, state, size)
        vis, counts = resolve_visibility(setup, fb, state, quads=True)
        alone = resolve_visibility(setup, parvo.Framebuffer(*size).clear(), state)
        assert np.array_equal(vis, alone)
        # The counts visible_quads makes itself from vis.
        offs = np.zeros(len(setup.start), np.int64)
        empty = (np.empty(0, np.int64), np.empty(0, np.int32), np.empty(0, np.int32),
                 np.empty(0, np.uint8))
        _k.visible_quads(0, 1, vis, setup.ntx, setup.start, offs, *empty)
        assert counts.sum() > 0 and np.array_equal(counts, offs)
        given, found = visible_quads(vis, setup, counts.copy()), visible_quads(vis, setup)
        for name in ("tri", "qx", "qy", "mask"):
            assert np.array_equal(getattr(given, name), getattr(found, name))
    finally:
        parvo.set_num_threads(before)


def _visible_quads_by_definition(vis, tile):
    """The quads of a visibility buffer, tile by tile, each tile's 2x2 blocks row by row,
    one quad per triangle in a block in the order of its first pixel."""
    H, W = vis.shape
    out = []
    for ty0 in range(0, H, tile):
        for tx0 in range(0, W, tile):
            for qy in range(ty0, min(ty0 + tile, H), 2):
                for qx in range(tx0, min(tx0 + tile, W), 2):
                    ids = [vis[y, x] if x < W and y < H else -1
                           for y, x in ((qy, qx), (qy, qx + 1), (qy + 1, qx), (qy + 1, qx + 1))]
                    for k, t in enumerate(ids):
                        if t >= 0 and t not in ids[:k]:
                            bits = sum(1 << m for m in range(4) if ids[m] == t)
                            out.append((t, qx, qy, bits))
    return out


@pytest.mark.parametrize("shape", [(64, 64), (37, 91), (1, 1), (130, 5)])
def test_visible_quads_are_those_of_the_definition(shape):
    from types import SimpleNamespace

    from parvo._kernels.raster import TILE
    from parvo.rasterization import visible_quads

    rng = np.random.default_rng(shape[0] * 1000 + shape[1])
    # Regions of a few triangles, with blocks that mix them and empty pixels.
    vis = rng.integers(-1, 4, shape).astype(np.int32)
    vis[: shape[0] // 2] = np.repeat(rng.integers(-1, 3, (shape[0] // 2, 1)), shape[1], axis=1)
    # Rows of whole blocks (one triangle or none at all four pixels), as inside surfaces,
    # one of them with a single mixed block.
    H, W = shape
    blocks = rng.integers(-1, 3, (-(-H // 4), -(-W // 2)))
    vis[H // 2 :] = np.kron(blocks, np.ones((2, 2), np.int64))[: H - H // 2, :W]
    if H - H // 2 > 3 and W > 3:
        vis[H // 2 + 2, 2] = 7
    ntx, nty = -(-W // TILE), -(-H // TILE)
    tiles = np.arange(ntx * nty)
    # Bins with a triangle in every tile: every tile is read.
    setup = SimpleNamespace(ntx=ntx, nty=nty, start=np.arange(len(tiles) + 1, dtype=np.int64))
    q = visible_quads(vis, setup)
    got = list(zip(q.tri.tolist(), q.qx.tolist(), q.qy.tolist(), q.mask.tolist()))
    assert got == _visible_quads_by_definition(vis, TILE)
    # Tiles where the draw binned no triangle are skipped: empty every other tile (vis -1
    # there, as a draw's visibility leaves it) and give it no triangle.
    for t in tiles[1::2]:
        ty, tx = divmod(t, ntx)
        vis[ty * TILE : (ty + 1) * TILE, tx * TILE : (tx + 1) * TILE] = -1
    setup.start = np.zeros(len(tiles) + 1, np.int64)
    setup.start[1:] = np.cumsum(tiles % 2 == 0)
    q = visible_quads(vis, setup)
    got = list(zip(q.tri.tolist(), q.qx.tolist(), q.qy.tolist(), q.mask.tolist()))
    assert got == _visible_quads_by_definition(vis, TILE)
    if len(tiles) > 1:
        assert len(got) and all(((y // TILE) * setup.ntx + x // TILE) % 2 == 0
                                for _, x, y, _ in got)
