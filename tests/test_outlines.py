"""Toon outlines against analytic silhouettes and edges.

The outline pixels of a sphere, a torus (along its axis and tilted) and a cube are compared
with curves computed from the surfaces themselves, not from the meshes: the sphere's
silhouette circle under perspective, the torus's two circles under an orthographic view along
its axis, the torus's contour n . (p - eye) = 0 found numerically on a fine parametric
sampling (hidden parts removed by ray marching the implicit torus), the cube's edges.
"""

import numpy as np
import pytest

import parvo
from parvo import ShapeError
from parvo import transforms as T
from parvo import shading
from parvo.scene import plane, uv_sphere
from parvo.shading import Material, outlines

RED = np.float32([1, 0, 0, 1])
SIZE = 128


def torus_arrays(R, r, nu, nv):
    """A torus around the z axis, (positions (N, 3), indices (T, 3)) counter-clockwise outside."""
    u = 2 * np.pi * np.arange(nu) / nu
    v = 2 * np.pi * np.arange(nv) / nv
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = R + r * np.cos(vv)
    p = np.stack([ring * np.cos(uu), ring * np.sin(uu), r * np.sin(vv)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    tris = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)]).reshape(-1, 3)
    # Orient outwards: the face normal must point away from the tube's centre circle.
    q = p[tris]
    normal = np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0])
    centroid = q.mean(1)
    axis_point = centroid.copy()
    axis_point[:, 2] = 0
    axis_point[:, :2] *= R / np.linalg.norm(axis_point[:, :2], axis=1, keepdims=True)
    if np.mean((normal * (centroid - axis_point)).sum(1)) < 0:
        tris = tris[:, ::-1]
    return p.astype(np.float32), tris


def cube_arrays():
    """A unit cube centred on the origin, 4 vertices per face (24), 12 triangles."""
    pos, tris = [], []
    for k in range(3):
        for s in (1.0, -1.0):
            n = np.zeros(3)
            n[k] = s
            u = np.zeros(3)
            u[(k + 1) % 3] = 1.0
            w = np.cross(n, u)
            base = len(pos)
            pos += [0.5 * (n + du * u + dw * w) for du, dw in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            tris += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return np.array(pos, np.float32), np.array(tris)


def render_outlined(positions, indices, view, projection, model=None, width=2.0, **kinds):
    """The mesh drawn grey (unlit), its outlines red; returns (outline mask, stats).

    The mask is indexed [y, x] in window coordinates (row 0 at the bottom)."""
    model = T.identity() if model is None else model
    fb = parvo.Framebuffer(SIZE, SIZE).clear(color=(1, 1, 1, 1))
    u = shading.uniforms(view, projection, model, material=Material(base_color=0.5))
    parvo.draw(fb, shading.programs.unlit, {"position": positions}, indices, u,
               depth_test="less", cull_face="back")
    stats = shading.draw_outlines(fb, (positions, indices), projection @ view @ model,
                                  width=width, color=RED, **kinds)
    return np.all(fb.color == RED, axis=-1), stats


def pixel_centres(mask):
    y, x = np.nonzero(mask)
    return np.c_[x + 0.5, y + 0.5]


def nearest(a, b):
    """For each point of a (N, 2), the distance to the nearest point of b (M, 2)."""
    out = np.empty(len(a))
    for s in range(0, len(a), 512):
        d = a[s:s + 512, None, :] - b[None, :, :]
        out[s:s + 512] = np.sqrt((d * d).sum(-1)).min(1)
    return out


def to_window(points, mvp):
    clip = np.c_[points, np.ones(len(points))] @ np.asarray(mvp, np.float64).T
    return (clip[:, :2] / clip[:, 3:] + 1) / 2 * SIZE


def assert_matches_curve(mask, curve, width):
    """>= 95% of the curve within 2 px of an outline pixel, >= 95% of the outline pixels within
    width + 1 px of the curve (outlines lie outside silhouettes, up to one width)."""
    got = pixel_centres(mask)
    assert len(got) > 0
    covered = (nearest(curve, got) <= 2.0).mean()
    near = (nearest(got, curve) <= width + 1.0).mean()
    assert covered >= 0.95, f"only {covered:.1%} of the analytic silhouette has an outline"
    assert near >= 0.95, f"only {near:.1%} of the outline pixels are near the silhouette"
    return covered, near


# --- silhouettes -------------------------------------------------------------------------------


def test_sphere_silhouette_is_the_projected_circle():
    # Looking at the centre of a unit sphere from distance D, the silhouette is the circle of
    # the tangent cone, half-angle asin(1 / D): radius tan(alpha) / tan(fovy / 2) in NDC.
    mesh = uv_sphere(64, 32)
    eye = np.array([1.5, 2.0, 3.0])
    eye *= 4.0 / np.linalg.norm(eye)
    view = T.look_at(eye, (0, 0, 0), (0, 1, 0))
    fovy = 40.0
    projection = T.perspective(fovy, 1, 0.1, 20)
    width = 2.0
    mask, stats = render_outlined(mesh.positions, mesh.indices, view, projection, width=width,
                                  creases=False)
    assert stats.silhouettes > 50 and stats.creases == 0 and stats.boundaries == 0
    alpha = np.arcsin(1 / 4.0)
    rho = np.tan(alpha) / np.tan(np.radians(fovy) / 2) * SIZE / 2
    theta = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    curve = SIZE / 2 + rho * np.c_[np.cos(theta), np.sin(theta)]
    assert_matches_curve(mask, curve, width)
    # The line lies outside the disc, about a width wide.
    radial = np.linalg.norm(pixel_centres(mask) - SIZE / 2, axis=1) - rho
    assert 0.3 * width < np.median(radial) < 1.0 * width
    assert (radial > -1.0).mean() > 0.98


@pytest.mark.parametrize("width", [1.0, 3.0])
def test_outline_width_in_pixels(width):
    # Orthographic view of the sphere along z: the line's thickness along the x axis.
    mesh = uv_sphere(64, 32)
    view = T.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
    mask, _ = render_outlined(mesh.positions, mesh.indices, view, T.ortho(-2, 2, -2, 2, 1, 10),
                              width=width, creases=False)
    row = mask[SIZE // 2]
    left = np.flatnonzero(row[: SIZE // 2])
    assert len(left) == int(width)
    # Just outside the silhouette at x_ndc = -1/2, pixel 32 (x_w = 32 exactly).
    assert left.max() == 31


def test_torus_along_its_axis_gives_two_circles():
    R, r = 1.0, 0.4
    positions, indices = torus_arrays(R, r, 96, 32)
    view = T.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
    half = 1.6
    mask, stats = render_outlined(positions, indices, view, T.ortho(-half, half, -half, half, 1,
                                                                    10), creases=False)
    assert stats.boundaries == 0
    theta = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    scale = SIZE / (2 * half)
    circles = np.concatenate([SIZE / 2 + rad * scale * np.c_[np.cos(theta), np.sin(theta)]
                              for rad in (R + r, R - r)])
    assert_matches_curve(mask, circles, 2.0)
    # Both circles are drawn, the inner one outside the tube too (towards the hole).
    radial = np.linalg.norm(pixel_centres(mask) - SIZE / 2, axis=1) / scale
    assert ((radial > R + r) & (radial < R + r + 0.1)).sum() > 300
    assert ((radial < R - r) & (radial > R - r - 0.1)).sum() > 150


def torus_contour(R, r, model, eye, n_u=800, n_v=2000):
    """Contour points (world space) of the torus, n . (p - eye) = 0 on a fine grid, and which
    of them are visible from the eye."""
    u = np.linspace(0, 2 * np.pi, n_u, endpoint=False)[:, None]
    v = np.linspace(0, 2 * np.pi, n_v + 1)[None, :]
    M = np.asarray(model, np.float64)[:3, :3]
    eye_obj = np.linalg.solve(M, np.asarray(eye, np.float64))  # model is a rotation here
    ring = R + r * np.cos(v)
    p = np.stack([ring * np.cos(u), ring * np.sin(u), r * np.sin(v) + 0 * u], -1)
    n = np.stack([np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v) + 0 * u], -1)
    g = (n * (p - eye_obj)).sum(-1)
    iu, iv = np.nonzero(np.sign(g[:, :-1]) != np.sign(g[:, 1:]))
    t = g[iu, iv] / (g[iu, iv] - g[iu, iv + 1])
    vs = v[0, iv] + t * (v[0, 1] - v[0, 0])
    us = u[iu, 0]
    ring = R + r * np.cos(vs)
    q = np.c_[ring * np.cos(us), ring * np.sin(us), r * np.sin(vs)]

    # Hidden if the segment from the eye meets the solid torus before reaching q
    s = np.linspace(0.0, 0.995, 400)[None, :, None]
    x = eye_obj + s * (q[:, None, :] - eye_obj)
    f = (np.hypot(x[..., 0], x[..., 1]) - R) ** 2 + x[..., 2] ** 2 - r * r
    visible = ~np.any(f < -1e-4, axis=1)
    return q @ M.T, visible


def test_tilted_torus_contour():
    R, r = 1.0, 0.4
    positions, indices = torus_arrays(R, r, 128, 48)
    model = T.rotate_x(-62)
    eye = np.array([0.0, 0.0, 4.0])
    view = T.look_at(eye, (0, 0, 0), (0, 1, 0))
    projection = T.perspective(45, 1, 0.1, 20)
    mask, stats = render_outlined(positions, indices, view, projection, model, creases=False)
    contour, visible = torus_contour(R, r, model, eye)
    curve = to_window(contour[visible], projection @ view)
    assert_matches_curve(mask, curve, 2.0)
    # Part of the contour passes behind the front of the tube: no outline there.
    hidden = to_window(contour[~visible], projection @ view)
    away = nearest(hidden, curve) > 2.0 + 2
    assert away.sum() > 50
    assert not mask[hidden[away, 1].astype(int), hidden[away, 0].astype(int)].any()


def test_hidden_contour_is_not_drawn():
    # A sphere in front of a larger one: the far sphere's silhouette behind the near one is
    # hidden by the depth test.
    near_sphere = uv_sphere(48, 24, radius=0.8)
    far_sphere = uv_sphere(48, 24, radius=1.0)
    p = np.concatenate([near_sphere.positions + [0, 0, 1.2], far_sphere.positions - [0.9, 0, 0]])
    idx = np.concatenate([near_sphere.indices, far_sphere.indices + len(near_sphere.positions)])
    view = T.look_at((0, 0, 6), (0, 0, 0), (0, 1, 0))
    mask, _ = render_outlined(p, idx, view, T.ortho(-2.5, 2.5, -2.5, 2.5, 1, 10), creases=False)
    c = pixel_centres(mask)
    scale = SIZE / 5
    # Pixels well inside the near sphere's disc (centre 0, radius 0.8) show no outline.
    inside_near = np.linalg.norm(c - SIZE / 2, axis=1) / scale < 0.8 - 0.1
    assert not inside_near.any()
    # The far sphere's silhouette is drawn where it is not behind the near sphere.
    far_circle = np.linalg.norm(c - (SIZE / 2 - 0.9 * scale, SIZE / 2), axis=1) / scale
    assert ((far_circle > 1.0) & (far_circle < 1.1)).sum() > 100


# --- creases and boundaries ------------------------------------------------------------------


def test_cube_edges_are_drawn_and_hidden_edges_are_not():
    positions, indices = cube_arrays()
    model = T.rotate_y(35) @ T.rotate_x(25)
    view = T.look_at((0, 0, 3.2), (0, 0, 0), (0, 1, 0))
    projection = T.perspective(45, 1, 0.1, 10)
    width = 2.0
    mask, stats = render_outlined(positions, indices, view, projection, model, width=width)
    assert stats.creases == 12 and stats.silhouettes == 6 and stats.boundaries == 0
    mvp = projection @ view @ model

    # The cube's 12 edges and their faces' outward normals, from its definition.
    corners = np.array([[x, y, z] for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)])
    edges = [(i, j) for i in range(8) for j in range(i + 1, 8)
             if np.abs(corners[i] - corners[j]).sum() == 1.0]
    eye_obj = np.linalg.inv(view @ model) @ [0, 0, 0, 1]
    visible_edges, hidden_edges = [], []
    for i, j in edges:
        mid = (corners[i] + corners[j]) / 2
        normals = [np.sign(mid) * (np.abs(mid) == 0.5) * [k == a for k in range(3)]
                   for a in range(3) if abs(mid[a]) == 0.5]
        front = [float(n @ (eye_obj[:3] - mid)) > 0 for n in normals]
        (visible_edges if any(front) else hidden_edges).append((i, j))
    assert len(visible_edges) == 9

    s = np.linspace(0.1, 0.9, 60)[:, None]
    ok = []
    grown = mask.copy()  # outline pixels within 1 px
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            grown |= np.roll(np.roll(mask, dy, 0), dx, 1)
    for i, j in visible_edges:
        w = to_window(corners[i] + s * (corners[j] - corners[i]), mvp)
        ok.append(grown[w[:, 1].astype(int), w[:, 0].astype(int)])
    assert np.mean(ok) >= 0.95

    # Hidden edges: away from the visible ones, their pixels show the grey cube, not red.
    visible_pts = np.concatenate([to_window(corners[i] + np.linspace(0, 1, 400)[:, None] *
                                            (corners[j] - corners[i]), mvp)
                                  for i, j in visible_edges])
    checked = 0
    for i, j in hidden_edges:
        w = to_window(corners[i] + s * (corners[j] - corners[i]), mvp)
        far = nearest(w, visible_pts) > width + 2
        assert not mask[w[far, 1].astype(int), w[far, 0].astype(int)].any()
        checked += far.sum()
    assert checked > 20


def test_creases_can_be_left_out():
    positions, indices = cube_arrays()
    model = T.rotate_y(35) @ T.rotate_x(25)
    view = T.look_at((0, 0, 3.2), (0, 0, 0), (0, 1, 0))
    projection = T.perspective(45, 1, 0.1, 10)
    with_creases, _ = render_outlined(positions, indices, view, projection, model)
    without, stats = render_outlined(positions, indices, view, projection, model, creases=False)
    assert stats.creases == 0
    assert without.sum() < 0.75 * with_creases.sum()
    assert not (without & ~with_creases).any()


def test_boundary_edges_of_an_open_mesh():
    mesh = plane(2.0, divisions=4)
    view = T.look_at((0, 3, 0.01), (0, 0, 0), (0, 1, 0))
    mask, stats = render_outlined(mesh.positions, mesh.indices, view,
                                  T.ortho(-1.5, 1.5, -1.5, 1.5, 1, 10))
    assert stats.boundaries == 16 and stats.creases == 0 and stats.silhouettes == 0
    # The square's border, 2 units of 3 across: pixels [21.3, 106.7]; the line lies outside.
    lo, hi = SIZE * 0.5 / 3, SIZE * 2.5 / 3
    ys, xs = np.nonzero(mask)
    assert xs.min() >= np.floor(lo) - 3 and xs.max() <= np.ceil(hi) + 2
    assert mask[SIZE // 2, int(lo) - 1] and mask[SIZE // 2, int(hi) + 1]
    assert not mask[SIZE // 2, int(lo) + 3 : int(hi) - 3].any()
    # Seen from below with back faces culled, the plane is not drawn, nor its border.
    below = T.look_at((0, -3, 0.01), (0, 0, 0), (0, 1, 0))
    fb = parvo.Framebuffer(SIZE, SIZE)
    stats = shading.draw_outlines(fb, mesh, T.ortho(-1.5, 1.5, -1.5, 1.5, 1, 10) @ below,
                                  cull_face="back")
    assert stats.boundaries == 0 and stats.edges == 0
    assert shading.draw_outlines(fb, mesh, T.ortho(-1.5, 1.5, -1.5, 1.5, 1, 10) @ below
                                 ).boundaries == 16


# --- edges of a mesh -------------------------------------------------------------------------


def test_mesh_edges_welds_seams_and_poles():
    mesh = uv_sphere(12, 6)  # duplicated seam and pole vertices, degenerate pole triangles
    e = outlines.mesh_edges(mesh)
    assert not e.boundary.any() and not e.crease.any()  # 30-degree dihedrals, threshold 45
    assert len(e.positions) - len(e.edges) + len(e.faces) == 2  # a sphere's Euler number
    assert len(e.positions) == 12 * 5 + 2
    assert outlines.mesh_edges(mesh, crease_degrees=20).crease.sum() > 0
    torus = outlines.mesh_edges(torus_arrays(1, 0.3, 16, 8))
    assert len(torus.positions) - len(torus.edges) + len(torus.faces) == 0
    cube = outlines.mesh_edges(cube_arrays())
    assert len(cube.positions) == 8 and cube.crease.sum() == 12 and not cube.boundary.any()


def test_sphere_silhouette_edges_form_closed_loops():
    e = outlines.mesh_edges(uv_sphere(24, 12))
    view = T.look_at((1, 2, 4), (0, 0, 0), (0, 1, 0))
    sil = outlines.select_edges(e, T.perspective(40, 1, 0.1, 10) @ view)["silhouette"]
    degree = np.bincount(e.edges[sil].ravel(), minlength=len(e.positions))
    assert sil.sum() > 10
    assert set(np.unique(degree[degree > 0])) <= {2, 4}  # every vertex on a loop


def test_bad_outline_input():
    fb = parvo.Framebuffer(8, 8)
    mesh = uv_sphere(8, 4)
    with pytest.raises(ShapeError, match="width"):
        shading.draw_outlines(fb, mesh, np.eye(4), width=0.5)
    with pytest.raises(ShapeError, match="Mesh"):
        shading.draw_outlines(fb, "sphere", np.eye(4))
    with pytest.raises(ShapeError, match="crease_degrees"):
        shading.mesh_edges(mesh, crease_degrees=200)
    with pytest.raises(ShapeError, match="color"):
        shading.draw_outlines(fb, mesh, np.eye(4), color=(1, 0))
