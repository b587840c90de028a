"""Meshes, their derived normals and tangents, the primitives and the teapot."""

import numpy as np
import pytest

from parvo import ShapeError
from parvo import transforms as T
from parvo.scene import (
    TEAPOT_PARTS,
    Mesh,
    cube,
    cylinder,
    face_normals,
    plane,
    teapot,
    teapot_patches,
    torus,
    uv_sphere,
    vertex_normals,
    vertex_tangents,
)

CLOSED = {
    "cube": lambda: cube(2.0),
    "uv_sphere": lambda: uv_sphere(32, 16),
    "cylinder": lambda: cylinder(1.0, 2.0, 32, stacks=3),
    "torus": lambda: torus(1.0, 0.25, 48, 24),
}
ALL = {**CLOSED, "plane": lambda: plane(2.0, 3), "teapot": lambda: teapot(12)}


# ---------------------------------------------------------------------------------------------
# Helpers: welding, edges, volume
# ---------------------------------------------------------------------------------------------

def welded_triangles(mesh, decimals=5):
    """Triangles over welded positions, without those that weld to zero area (sphere poles)."""
    keys = np.round(mesh.positions.astype(np.float64), decimals)
    _, group = np.unique(keys, axis=0, return_inverse=True)
    tris = group.ravel()[mesh.indices]
    keep = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 2] != tris[:, 0])
    return tris[keep]


def directed_edges(tris):
    return np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])


def edge_counts(tris):
    """How often each undirected edge is used, and the most any directed edge is used."""
    edges = directed_edges(tris)
    _, undirected = np.unique(np.sort(edges, axis=1), axis=0, return_counts=True)
    _, directed = np.unique(edges, axis=0, return_counts=True)
    return undirected, directed.max()


def signed_volume(mesh, origin=(0.0, 0.0, 0.0)):
    p = mesh.positions.astype(np.float64) - origin
    t = p[mesh.indices]
    return np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def triangle_frames(mesh):
    """Per triangle: unnormalised face normal and the surface's d/du, d/dv (Lengyel)."""
    p = mesh.positions.astype(np.float64)[mesh.indices]
    uv = mesh.uvs.astype(np.float64)[mesh.indices]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
    r = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    face = np.cross(e1, e2)
    area = np.linalg.norm(face, axis=1)
    ok = (np.abs(r) > 1e-12) & (area > 1e-9 * area.max())
    with np.errstate(divide="ignore", invalid="ignore"):
        tu = (d2[:, 1:] * e1 - d1[:, 1:] * e2) / r[:, None]
        tv = (d1[:, :1] * e2 - d2[:, :1] * e1) / r[:, None]
    return face, tu, tv, ok


# ---------------------------------------------------------------------------------------------
# The primitives: closed, outward, unit normals, uvs, tangents
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", CLOSED)
def test_closed_primitives_are_watertight_and_consistently_oriented(name):
    undirected, most = edge_counts(welded_triangles(CLOSED[name]()))
    assert np.all(undirected == 2)  # every edge between exactly two triangles
    assert most == 1                # ... which run along it in opposite directions


def test_signed_volumes_match_the_analytic_ones():
    n = 32
    polygon = n / (2 * np.pi) * np.sin(2 * np.pi / n)  # inscribed n-gon area / circle area
    assert signed_volume(cube(3.0)) == pytest.approx(27.0, rel=1e-6)
    assert signed_volume(cylinder(0.5, 3.0, n)) == pytest.approx(
        np.pi * 0.25 * 3.0 * polygon, rel=1e-6)
    sphere = 4 / 3 * np.pi * 2.0**3
    coarse, fine = signed_volume(uv_sphere(16, 8, 2.0)), signed_volume(uv_sphere(64, 32, 2.0))
    assert 0.93 * sphere < coarse < fine < sphere  # inscribed, converging
    assert fine == pytest.approx(sphere, rel=0.005)
    ring = 2 * np.pi**2 * 1.5 * 0.4**2
    coarse, fine = signed_volume(torus(1.5, 0.4, 32, 16)), signed_volume(torus(1.5, 0.4, 96, 48))
    assert 0.95 * ring < coarse < fine < ring
    assert fine == pytest.approx(ring, rel=0.005)


@pytest.mark.parametrize("name", ALL)
def test_normals_are_unit_and_agree_with_the_winding(name):
    mesh = ALL[name]()
    assert mesh.normals.dtype == np.float32 and mesh.positions.dtype == np.float32
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-6)
    face, _, _, _ = triangle_frames(mesh)
    area = np.linalg.norm(face, axis=1)
    good = area > 1e-6 * area.max()
    # Each corner's vertex normal is on the triangle's front (counter-clockwise) side.
    dots = np.einsum("tj,tcj->tc", face[good], mesh.normals[mesh.indices[good]])
    assert np.all(dots > 0)


def test_normals_point_outward_and_are_exact():
    for mesh in (cube(), uv_sphere(), cylinder()):
        assert np.all(np.einsum("ij,ij->i", mesh.normals, mesh.positions) > 0)
    s = uv_sphere(20, 10, radius=3.0)
    assert np.allclose(s.normals, s.positions / 3.0, atol=1e-6)
    t = torus(2.0, 0.5)
    p = t.positions.astype(np.float64)
    centre = 2.0 * unit(p * [1, 0, 1])  # the nearest point of the tube's middle circle
    assert np.allclose(t.normals, (p - centre) / 0.5, atol=1e-5)
    c = cylinder(1.0, 2.0)
    side = np.abs(np.abs(c.positions[:, 1]) - 1.0) < 1e-6
    assert np.all(np.einsum("ij,ij->i", c.normals, c.positions) > 0)
    assert np.allclose(c.normals[~side], c.normals[~side] * [0, 1, 0])  # caps face ±y


@pytest.mark.parametrize("name", ALL)
def test_uvs_in_range_and_tangents_follow_u(name):
    mesh = ALL[name]()
    assert mesh.uvs.min() >= 0.0 and mesh.uvs.max() <= 1.0
    t, w, n = mesh.tangents[:, :3], mesh.tangents[:, 3], mesh.normals
    assert mesh.tangents.shape == (mesh.vertex_count, 4)
    assert np.allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-5)
    assert np.abs(np.einsum("ij,ij->i", t, n)).max() < 1e-5  # perpendicular to the normal
    assert set(np.unique(w)) <= {-1.0, 1.0}
    # Along each triangle's d/du, and w * (n x t) on the side of its d/dv (not along it: d/dv
    # need not be perpendicular to d/du, as on the teapot's spout tip).
    face, tu, tv, ok = triangle_frames(mesh)
    corner_t, corner_n = t[mesh.indices[ok]], n[mesh.indices[ok]]
    bitangent = w[mesh.indices[ok], None] * np.cross(corner_n, corner_t)
    assert np.all(np.einsum("tj,tcj->tc", unit(tu[ok]), corner_t) > 0.5)
    assert np.all(np.einsum("tj,tcj->tc", unit(tv[ok]), bitangent) > 0.2)


def test_analytic_tangents_agree_with_the_derived_ones():
    for mesh in (plane(), cube(), uv_sphere(), cylinder(), torus()):
        derived = vertex_tangents(mesh.positions, mesh.normals, mesh.uvs, mesh.indices)
        # The u = 1 column at the sphere's poles has only zero-area triangles: no direction.
        known = np.abs(np.abs(mesh.normals[:, 1]) - 1.0) > 1e-6
        known |= mesh.uvs[:, 0] < 1.0
        dots = np.einsum("ij,ij->i", derived[known, :3], mesh.tangents[known, :3])
        assert dots.min() > 0.95
        assert np.array_equal(derived[known, 3], mesh.tangents[known, 3])


def test_primitive_layouts():
    c = cube(2.0)
    assert (c.vertex_count, c.triangle_count) == (24, 12)
    assert np.array_equal(c.normals[::4], [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0],
                                           [0, 0, 1], [0, 0, -1]])
    lower, upper = c.bounds()
    assert np.array_equal(lower, [-1, -1, -1]) and np.array_equal(upper, [1, 1, 1])
    # The front face: uv (0, 0) at the lower left seen from +z, t = 0 at the bottom.
    front = c.positions[16:20]
    assert np.array_equal(front[np.argmin(c.uvs[16:20].sum(1))], [-1, -1, 1])
    s = uv_sphere(8, 4)
    assert s.vertex_count == 9 * 5 and s.triangle_count == 2 * 8 * 4
    south = s.uvs[:, 1] == 0
    assert np.allclose(s.positions[south], [0, -1, 0])  # v = 0 at the bottom
    assert np.allclose(s.positions[(s.uvs[:, 0] == 0) & (s.uvs[:, 1] == 0.5)], [0, 0, 1])
    assert cylinder(segments=8).triangle_count == 2 * 8 + 2 * 8
    assert cylinder(segments=8, caps=False).triangle_count == 2 * 8
    lower, upper = torus(1.0, 0.25).bounds()
    assert np.allclose(upper, [1.25, 0.25, 1.25], atol=1e-3)
    tor = torus(1.0, 0.25, 16, 8)
    outer = tor.uvs[:, 1] == 0.5
    assert np.allclose(np.linalg.norm(tor.positions[outer][:, [0, 2]], axis=1), 1.25)


def test_plane_keeps_its_layout():
    p = plane(4.0, 2)
    assert p.vertex_count == 9 and p.triangle_count == 8
    assert np.array_equal(p.positions[0], [-2, 0, 2]) and np.array_equal(p.uvs[0], [0, 0])
    assert np.array_equal(p.positions[-1], [2, 0, -2]) and np.array_equal(p.uvs[-1], [1, 1])
    assert np.all(p.normals == [0, 1, 0]) and np.all(p.tangents == [1, 0, 0, 1])


# ---------------------------------------------------------------------------------------------
# Derived normals: smooth, flat, degenerate
# ---------------------------------------------------------------------------------------------

# A cube of 8 shared corners; each face split along one diagonal, so a corner lies in one
# triangle of some faces and in two of others.
CORNERS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
QUADS = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
SHARED = np.array([t for a, b, c, d in QUADS for t in ((a, b, c), (a, c, d))])


def test_smooth_cube_corner_is_the_normalised_sum_of_its_faces():
    corner = CORNERS / np.sqrt(3.0)
    assert signed_volume(Mesh(CORNERS, indices=SHARED)) == pytest.approx(8.0)
    assert np.allclose(Mesh(CORNERS, indices=SHARED).normals, corner, atol=1e-6)
    assert np.allclose(vertex_normals(CORNERS, SHARED), corner, atol=1e-6)
    # Area weighting depends on the diagonals: the corners in two triangles of a face differ.
    area = vertex_normals(CORNERS, SHARED, weighting="area")
    assert not np.allclose(area, corner, atol=1e-3)
    # The split 24-vertex cube keeps its creases until smooth() welds the corners.
    c = cube(2.0)
    assert np.array_equal(Mesh(c.positions, indices=c.indices).normals, c.normals)
    smooth = c.smooth()
    assert np.allclose(smooth.normals, c.positions / np.sqrt(3.0), atol=1e-6)
    assert np.array_equal(smooth.uvs, c.uvs)
    assert np.abs(np.einsum("ij,ij->i", smooth.normals, smooth.tangents[:, :3])).max() < 1e-6


def test_smooth_welds_seams_and_poles():
    s = uv_sphere(16, 8)
    smooth = s.smooth()
    assert np.allclose(smooth.normals, s.normals, atol=0.05)
    poles = np.abs(s.positions[:, 1]) == 1
    assert np.allclose(smooth.normals[poles], s.positions[poles], atol=1e-6)
    seam = np.isin(s.uvs[:, 0], (0.0, 1.0))
    first, last = smooth.normals[seam][0::2], smooth.normals[seam][1::2]
    assert np.allclose(first, last, atol=1e-6)


def test_flat_gives_face_normals():
    s = uv_sphere(8, 4)
    flat = s.flat()
    assert flat.vertex_count == 3 * s.triangle_count
    assert np.array_equal(flat.positions, s.positions[s.indices.ravel()])
    assert np.array_equal(flat.uvs, s.uvs[s.indices.ravel()])
    expected = np.repeat(face_normals(s.positions, s.indices), 3, axis=0)
    assert np.allclose(flat.normals, expected, atol=1e-6)
    centroids = s.positions[s.indices].mean(axis=1)
    outward = np.einsum("ij,ij->i", flat.normals[0::3], centroids)
    poles = (np.abs(s.positions[s.indices, 1]) == 1).sum(axis=1) == 2  # zero-area triangles
    assert np.all(outward[~poles] > 0) and np.all(flat.normals[0::3][poles] == [0, 0, 1])
    assert np.allclose(cube().flat().normals, cube().normals[cube().indices.ravel()])
    assert np.abs(np.einsum("ij,ij->i", flat.normals, flat.tangents[:, :3])).max() < 1e-5


def test_degenerate_input_never_gives_nan():
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 2, 2], [5, 5, 5]], float)
    tris = np.array([[0, 1, 2], [3, 3, 3], [0, 0, 1]])  # one good, two of zero area
    m = Mesh(p, indices=tris, uvs=np.zeros((5, 2)))      # uvs without variation
    assert np.isfinite(m.normals).all() and np.isfinite(m.tangents).all()
    assert np.allclose(m.normals[:3], [0, 0, 1])
    assert np.array_equal(m.normals[3:], [[0, 0, 1], [0, 0, 1]])  # no face: +z
    assert np.abs(np.einsum("ij,ij->i", m.normals, m.tangents[:, :3])).max() < 1e-6
    assert np.allclose(np.linalg.norm(m.tangents[:, :3], axis=1), 1)
    # A zero normal given is replaced by the computed one; others are normalised.
    given = np.array([[0, 0, 0], [0, 0, 2], [0, 0, 1], [3, 4, 0], [0, 0, 0]], float)
    m = Mesh(p, given, indices=tris)
    assert np.allclose(m.normals, [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0.6, 0.8, 0], [0, 0, 1]])
    # Opposite faces on the same vertices cancel: the fallback is one face's normal.
    both = Mesh(p[:3], indices=np.array([[0, 1, 2], [0, 2, 1]]))
    assert np.isfinite(both.normals).all()
    assert np.allclose(np.abs(both.normals[:, 2]), 1)


def test_sphere_pole_tangents_are_defined():
    s = uv_sphere(12, 6)
    assert np.isfinite(s.tangents).all()
    derived = Mesh(s.positions, s.normals, s.uvs, s.indices)
    assert np.isfinite(derived.tangents).all()
    assert np.abs(np.einsum("ij,ij->i", derived.normals, derived.tangents[:, :3])).max() < 1e-5


# ---------------------------------------------------------------------------------------------
# The Mesh API
# ---------------------------------------------------------------------------------------------

def test_attributes_by_name():
    s = uv_sphere(6, 3)
    a = s.attributes
    assert list(a) == ["position", "normal", "uv", "tangent"]
    assert a["position"] is s.positions and a["tangent"].shape == (s.vertex_count, 4)
    bare = Mesh(CORNERS, indices=SHARED)
    assert list(bare.attributes) == ["position", "normal"]
    assert bare.uvs is None and bare.tangents is None
    with pytest.raises(ShapeError, match="mesh has no texture coordinates; normal mapping"):
        bare.require_uvs("normal mapping")
    assert s.require_uvs("x") is s.uvs
    # The arrays are the mesh's: scaling uvs in place (as the demo's floor does) shows.
    f = plane()
    f.uvs *= 12.5
    assert f.attributes["uv"].max() == 12.5


def test_positional_construction_and_triangle_soup():
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    n = np.tile([0, 0, 1], (3, 1))
    uv = p[:, :2]
    m = Mesh(p, n, uv, np.array([[0, 1, 2]]))
    assert m.indices.dtype == np.int32 and m.tangents[0].tolist() == [1, 0, 0, 1]
    soup = Mesh(p)
    assert np.array_equal(soup.indices, [[0, 1, 2]]) and np.allclose(soup.normals, n)
    assert "Mesh(3 vertices, 1 triangles" in repr(soup)


def test_mirrored_uvs_give_negative_handedness():
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    m = Mesh(p, uvs=np.array([[1, 0], [0, 0], [1, 1]]))  # u runs along -x
    assert np.allclose(m.tangents, [[-1, 0, 0, -1]] * 3)


def test_transformed():
    s = uv_sphere(16, 8)
    m = T.translate(1, 2, 3) @ T.rotate(30, (1, 1, 0)) @ T.scale(2, 1, 0.5)
    moved = s.transformed(m)
    expected = T.transform_points(m, s.positions)[:, :3]
    assert np.allclose(moved.positions, expected, atol=1e-5)
    # Normals of the ellipsoid x²/4 + y² + 4z² = 1: the gradient, rotated.
    p = s.positions.astype(np.float64) * [2, 1, 0.5]
    gradient = unit(p / [4, 1, 0.25])
    rot = np.asarray(T.rotate(30, (1, 1, 0)), np.float64)[:3, :3]
    assert np.allclose(moved.normals, gradient @ rot.T, atol=1e-5)
    assert np.abs(np.einsum("ij,ij->i", moved.normals, moved.tangents[:, :3])).max() < 1e-5
    assert signed_volume(moved) == pytest.approx(signed_volume(s), rel=1e-5)  # det = 1
    # A mirror keeps the mesh counter-clockwise from outside and flips the handedness.
    mirrored = s.transformed(T.scale(-1, 1, 1))
    assert signed_volume(mirrored) == pytest.approx(signed_volume(s), rel=1e-6)
    assert np.all(mirrored.tangents[:, 3] == -s.tangents[:, 3])
    assert np.all(np.einsum("ij,ij->i", mirrored.normals, mirrored.positions) > 0)
    lower, upper = cube(2.0).transformed(T.translate(1, 0, 0)).bounds()
    assert np.allclose(lower, [0, -1, -1]) and np.allclose(upper, [2, 1, 1])


# ---------------------------------------------------------------------------------------------
# The teapot
# ---------------------------------------------------------------------------------------------

def test_teapot_patches_and_counts():
    patches = teapot_patches()
    assert patches.shape == (32, 4, 4, 3)
    assert sum(len(r) for r in TEAPOT_PARTS.values()) == 32
    # The surface of revolution: each patch is the one before it turned a quarter about y.
    for part in ("rim", "body", "lid", "bottom"):
        for ring in TEAPOT_PARTS[part][::4]:
            four = patches[ring:ring + 4]
            turned = [four @ np.asarray(T.rotate_y(a), np.float64)[:3, :3].T for a in (90, -90)]
            assert any(np.allclose(t, np.roll(four, -1, axis=0), atol=1e-6) for t in turned)
    # The handle and spout are mirror pairs across z = 0.
    for k in (*TEAPOT_PARTS["handle"][::2], *TEAPOT_PARTS["spout"][::2]):
        assert np.allclose((patches[k] * [1, 1, -1])[:, ::-1], patches[k + 1])
    for r in (1, 3, 8):
        mesh = teapot(r)
        assert mesh.vertex_count == 32 * (r + 1) ** 2
        assert mesh.triangle_count == 32 * 2 * r * r
    lower, upper = teapot(8).bounds()
    assert lower[1] == 0.0 and upper[1] == pytest.approx(3.15)  # stands on y = 0, y up
    assert upper[0] > 3.0 and lower[0] < -2.5                  # spout at +x, handle at -x
    assert np.allclose(lower[2], -upper[2], atol=1e-6)          # symmetric in z


def test_teapot_is_outward_and_finite():
    mesh = teapot(8)
    for a in (mesh.normals, mesh.tangents, mesh.uvs):
        assert np.isfinite(a).all()
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1, atol=1e-6)
    # The opening is the plane y = 2.4: seen from a point in it, the gap adds no volume.
    assert signed_volume(mesh, (0, 2.4, 0)) > 0
    body = teapot(16, parts=("rim", "body", "lid", "bottom"))
    v16 = signed_volume(body, (0, 2.4, 0))
    assert signed_volume(teapot(8, parts=("rim", "body", "lid", "bottom")), (0, 2.4, 0)) < v16
    assert np.pi * 1.5**2 * 2.4 < v16 < np.pi * 2**2 * 2.4
    # Bottom and knob poles: the exact normal is the axis.
    poles = np.isclose(np.abs(mesh.positions[:, [0, 2]]).sum(1), 0, atol=1e-9)
    poles &= np.isclose(mesh.positions[:, 1], 0) | np.isclose(mesh.positions[:, 1], 3.15)
    assert poles.sum() == 2 * 4 * 9
    assert np.allclose(mesh.normals[poles], np.sign(mesh.positions[poles, 1] - 1)[:, None]
                       * [0, 1, 0], atol=1e-6)


def test_teapot_body_is_closed_but_for_the_opening():
    body = teapot(8, parts=("rim", "body", "lid", "bottom"))
    tris = welded_triangles(body)
    undirected, most = edge_counts(tris)
    assert most == 1  # consistently oriented across all 24 patches
    edges = directed_edges(tris)
    keys, counts = np.unique(np.sort(edges, axis=1), axis=0, return_counts=True)
    assert set(np.unique(counts)) == {1, 2}
    # The open edges are the two circles around the opening: the lid's and the rim's.
    keys_p = np.round(body.positions.astype(np.float64), 5)
    _, first = np.unique(keys_p, axis=0, return_index=True)
    rims = body.positions[first[keys[counts == 1].ravel()]]
    assert np.allclose(rims[:, 1], 2.4)
    radii = np.linalg.norm(rims[:, [0, 2]], axis=1)  # Bezier circles: within 1% of round
    assert np.all(((radii > 1.3 - 1e-6) & (radii < 1.31)) | ((radii > 1.4 - 1e-6) & (radii < 1.41)))
    assert np.any(radii < 1.35) and np.any(radii > 1.35)


def test_teapot_uvs_per_patch():
    mesh = teapot(4)
    per_patch = mesh.uvs.reshape(32, 25, 2)
    assert np.array_equal(per_patch[0], per_patch[31])
    assert per_patch.min() == 0 and per_patch.max() == 1
    # Around the pot u runs counter-clockwise seen from above (+z towards +x) and v upwards.
    body = TEAPOT_PARTS["body"]
    t = mesh.tangents.reshape(32, 25, 4)[body.start:body.stop].reshape(-1, 4)
    p = mesh.positions.reshape(32, 25, 3)[body.start:body.stop].reshape(-1, 3)
    n = mesh.normals.reshape(32, 25, 3)[body.start:body.stop].reshape(-1, 3)
    ccw = unit(np.stack([p[:, 2], 0 * p[:, 0], -p[:, 0]], -1))  # d/dphi of (sin, 0, cos)
    assert np.all(np.einsum("ij,ij->i", t[:, :3], ccw) > 0.99)
    assert np.all((t[:, 3:] * np.cross(n, t[:, :3]))[:, 1] > 0)


# ---------------------------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------------------------

GOOD_P = np.zeros((3, 3))


@pytest.mark.parametrize("kwargs, match", [
    (dict(positions=np.zeros((3, 2))), r"positions must be a numeric \(N, 3\)"),
    (dict(positions=[[0, 0, np.nan]] * 3), "positions must be finite"),
    (dict(positions=np.array([["a", "b", "c"]] * 3)), "positions must be a numeric"),
    (dict(positions=np.zeros((4, 3))), "multiple of 3"),
    (dict(positions=GOOD_P, normals=np.zeros((2, 3))), r"normals must be a numeric \(3, 3\)"),
    (dict(positions=GOOD_P, uvs=np.zeros((3, 3))), r"uvs must be a numeric \(3, 2\)"),
    (dict(positions=GOOD_P, indices=np.array([[0, 1, 3]])), r"indices must lie in \[0, 2\]"),
    (dict(positions=GOOD_P, indices=np.array([[0, -1, 2]])), "must lie in"),
    (dict(positions=GOOD_P, indices=np.array([[0.0, 1.0, 2.0]])), r"\(T, 3\) integer"),
    (dict(positions=GOOD_P, indices=np.array([0, 1, 2])), r"\(T, 3\) integer"),
    (dict(positions=GOOD_P, tangents=np.zeros((3, 4))), "handedness"),
    (dict(positions=GOOD_P, tangents=np.zeros((3, 3))), r"tangents must be a numeric \(3, 4\)"),
])
def test_mesh_rejects_bad_arrays(kwargs, match):
    with pytest.raises(ShapeError, match=match):
        Mesh(**kwargs)


@pytest.mark.parametrize("call, match", [
    (lambda: uv_sphere(2, 8), "segments must be an integer >= 3"),
    (lambda: uv_sphere(8, 1), "rings must be an integer >= 2"),
    (lambda: uv_sphere(8, 4, radius=-1), "radius must be a positive"),
    (lambda: uv_sphere(8.0, 4), "segments must be an integer"),
    (lambda: plane(size=0), "size must be a positive"),
    (lambda: plane(divisions=True), "divisions must be an integer"),
    (lambda: cube(size="2"), "size must be a positive"),
    (lambda: cube(size=np.inf), "size must be a positive"),
    (lambda: cylinder(height=-2), "height must be a positive"),
    (lambda: cylinder(caps="yes"), "caps must be True or False"),
    (lambda: cylinder(stacks=0), "stacks must be an integer >= 1"),
    (lambda: torus(1.0, 1.0), "minor_radius must be less than major_radius"),
    (lambda: torus(sides=2), "sides must be an integer >= 3"),
    (lambda: teapot(0), "resolution must be an integer >= 1"),
    (lambda: teapot(4, parts=("spout", "cup")), "parts must be a non-empty selection"),
    (lambda: vertex_normals(CORNERS, SHARED, weighting="uniform"), "weighting must be one of"),
    (lambda: cube().transformed(T.perspective(45, 1, 1, 10)), "must be affine"),
    (lambda: cube().transformed(np.eye(3)), r"finite \(4, 4\)"),
    (lambda: cube().transformed(T.scale(1, 0, 1)), "invertible"),
    (lambda: Mesh(np.zeros((0, 3))).bounds(), "no bounds"),
])
def test_bad_parameters_are_rejected(call, match):
    with pytest.raises(ShapeError, match=match):
        call()


def test_old_import_paths_still_work():
    from parvo.scene.mesh import plane as old_plane
    from parvo.scene.mesh import uv_sphere as old_sphere

    assert old_plane is plane and old_sphere is uv_sphere


# ---------------------------------------------------------------------------------------------
# Loading files (through trimesh)
# ---------------------------------------------------------------------------------------------

def _trimesh_of(mesh):
    trimesh = pytest.importorskip("trimesh")
    material = trimesh.visual.material.SimpleMaterial()
    return trimesh.Trimesh(mesh.positions, mesh.indices, vertex_normals=mesh.normals,
                           visual=trimesh.visual.TextureVisuals(uv=mesh.uvs, material=material),
                           process=False)


@pytest.mark.parametrize("ext", ["obj", "ply", "glb"])
def test_load_mesh_round_trips(tmp_path, ext):
    from parvo.scene import load_mesh

    original = torus(1.0, 0.3, 12, 6)
    path = tmp_path / f"torus.{ext}"
    _trimesh_of(original).export(path)
    mesh = load_mesh(path)
    assert mesh.vertex_count == original.vertex_count
    assert np.array_equal(mesh.indices, original.indices)
    assert np.allclose(mesh.positions, original.positions, atol=1e-6)
    assert np.allclose(mesh.uvs, original.uvs, atol=1e-6)  # t = 0 at the bottom in all three
    assert signed_volume(mesh) == pytest.approx(signed_volume(original), rel=1e-5)
    assert mesh.tangents is not None


def test_load_mesh_stl_is_a_flat_triangle_soup(tmp_path):
    from parvo.scene import load_mesh

    path = tmp_path / "cube.stl"
    _trimesh_of(cube()).export(path)
    mesh = load_mesh(path)
    assert mesh.vertex_count == 36 and mesh.uvs is None and mesh.tangents is None
    assert np.allclose(mesh.normals, np.repeat(face_normals(mesh.positions, mesh.indices), 3, 0))
    assert signed_volume(mesh) == pytest.approx(8.0)


def test_load_mesh_converts_gltf_texture_coordinates(tmp_path):
    """A glTF file stores v = 0 at the top of the image; parvo's t = 0 is the bottom."""
    import base64
    import json

    from parvo.scene import load_mesh

    pytest.importorskip("trimesh")
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    texcoords = np.array([[0.0, 1.0], [1.0, 1.0], [0.0, 0.25]], np.float32)  # glTF's v
    blob = positions.tobytes() + texcoords.tobytes()
    gltf = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64,"
                     + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1]}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1},
                                    "material": 0}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }
    path = tmp_path / "triangle.gltf"
    path.write_text(json.dumps(gltf))
    mesh = load_mesh(path)
    assert np.allclose(mesh.positions, positions)
    assert np.allclose(mesh.uvs, [[0.0, 0.0], [1.0, 0.0], [0.0, 0.75]])  # t = 1 - v
    assert np.allclose(mesh.normals, [0, 0, 1]) and np.allclose(mesh.tangents, [1, 0, 0, 1])


def test_load_mesh_errors(tmp_path):
    from parvo.scene import load_mesh

    pytest.importorskip("trimesh")
    with pytest.raises(FileNotFoundError, match="no mesh file"):
        load_mesh(tmp_path / "missing.obj")
    points = tmp_path / "points.obj"
    points.write_text("v 0 0 0\nv 1 0 0\n")
    with pytest.raises(ShapeError, match="holds no triangle mesh"):
        load_mesh(points)
