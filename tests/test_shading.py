"""Analytic tests of lights, lighting models, materials and the built-in shading programs.

Expectations come from the formulas (SPEC.md, Shading; OpenGL 2.1 §2.14.1 for attenuation and
spot lights; Gooch et al. 1998), worked by hand for small cases, or from geometry computed
independently of parvo (ray-traced ellipsoids, a highlight's position on a plane).
"""

from types import SimpleNamespace

import numpy as np
import pytest

import parvo
from parvo import ShapeError, StateError
from parvo import transforms as T
from parvo.fragment import Fragments
from parvo.program import Inputs
from parvo.scene import plane, uv_sphere
from parvo import shading
from parvo.shading import (AmbientLight, DirectionalLight, Material, PointLight, SpotLight,
                           programs)

SQRT2 = np.sqrt(2.0)


def v3(*rows):
    return np.array(rows, np.float32).reshape(-1, 3)


def draw(program, mesh, u, size=96, clear=(0.0, 0.0, 0.0, 1.0), **state):
    fb = parvo.Framebuffer(size, size).clear(color=clear)
    state = {"depth_test": "less", "cull_face": "back", **state}
    parvo.draw(fb, program, mesh.attributes, mesh.indices, u, **state)
    return fb


def fragments(n, **varyings):
    """A Fragments object for calling a fragment shader directly (F = n, front-facing)."""
    return Fragments({k: np.asarray(a, np.float32) for k, a in varyings.items()},
                     frag_coord=np.zeros((n, 4), np.float32),
                     front_facing=np.ones(n, bool), helper=np.zeros(n, bool),
                     primitive_id=np.zeros(n, np.int64))


EYE = np.eye(4, dtype=np.float32)


# --- lighting models against hand-computed values -------------------------------------------


def test_lambert():
    n = v3((0, 0, 1), (0, 0, 1), (0, 0, 1))
    l = v3((1 / SQRT2, 0, 1 / SQRT2), (0, 0, 1), (0, 0, -1))
    np.testing.assert_allclose(shading.lambert(n, l), [1 / SQRT2, 1, 0], atol=1e-7)


def test_reflect_is_glsl_reflect():
    # i - 2 (n.i) n: (1, -1, 0) bounces off the floor to (1, 1, 0).
    np.testing.assert_allclose(shading.reflect(v3((1, -1, 0)), v3((0, 1, 0))), v3((1, 1, 0)))


def test_phong_specular():
    n = v3((0, 0, 1), (0, 0, 1))
    l = v3((1, 0, 1), (1, 0, 1)) / SQRT2
    # r = reflect(-l, n) = (-1, 0, 1)/sqrt2: equal to v gives 1; v = +z gives cos(45)^s.
    v = v3((-1, 0, 1), (0, 0, SQRT2)) / SQRT2
    np.testing.assert_allclose(shading.phong(n, l, v, 8.0), [1.0, (1 / SQRT2) ** 8], rtol=1e-6)


def test_blinn_phong_specular():
    # l at 45 degrees, v along n: h is halfway, 22.5 degrees from n.
    n, l, v = v3((0, 0, 1)), v3((1, 0, 1)) / SQRT2, v3((0, 0, 1))
    expect = np.cos(np.radians(22.5)) ** 16
    np.testing.assert_allclose(shading.blinn_phong(n, l, v, 16.0), [expect], rtol=1e-6)


def test_specular_power_is_float64_pow_rounded_to_float32():
    # Whole exponents take a shortcut (repeated squaring, kept only where it is certainly
    # pow's rounding); the result must be pow's bit for bit, for whole and other exponents,
    # tiny bases (float32 subnormals, underflow) and bases a little over 1.
    import math

    from parvo.shading.models import _power

    def pow_(v, e):
        try:
            return math.pow(max(float(v), 0.0), float(e))
        except OverflowError:
            return math.inf

    rng = np.random.default_rng(7)
    x = np.concatenate([rng.random(20000), 1 - rng.random(5000) * 1e-4,
                        1 + rng.random(2000) * 0.2, 10.0 ** -rng.uniform(0, 40, 5000),
                        [0.0, 1.0, 2.0, -0.5, np.nan, 1e-45, 3.0]]).astype(np.float32)
    for s in (1.0, 2.0, 3.0, 5.0, 16.0, 32.0, 48.0, 64.0, 127.0, 128.0, 1000.0, 1024.0,
              1025.0, 0.0, 0.5, 16.5, 100.25):
        got = _power(x, np.float32(s))
        with np.errstate(over="ignore"):  # powers beyond float32 are inf
            want = np.array([pow_(v, s) for v in x]).astype(np.float32)
        assert got.tobytes() == want.tobytes(), s
    # A per-fragment exponent takes the same path.
    s = rng.integers(1, 200, len(x)).astype(np.float32)
    with np.errstate(over="ignore"):
        want = np.array([pow_(v, e) for v, e in zip(x, s)]).astype(np.float32)
    assert _power(x, s).tobytes() == want.tobytes()


def test_phong_and_blinn_angles_in_the_plane():
    # With n, l, v coplanar, the angle between r and v is twice that between n and h.
    rng = np.random.default_rng(1)
    a = rng.uniform(-1.2, 1.2, (50, 2))
    l = np.c_[np.sin(a[:, 0]), np.zeros(50), np.cos(a[:, 0])]
    v = np.c_[np.sin(a[:, 1]), np.zeros(50), np.cos(a[:, 1])]
    n = np.tile([0.0, 0.0, 1.0], (50, 1))
    cos_nh = shading.blinn_phong(n, l, v, 1.0)
    cos_rv = shading.phong(n, l, v, 1.0)
    expect = np.maximum(np.cos(a[:, 0] + a[:, 1]), 0)  # r at angle -a0, v at a1, h at (a0+a1)/2
    np.testing.assert_allclose(cos_rv, expect, atol=1e-6)
    np.testing.assert_allclose(cos_nh, np.cos((a[:, 0] + a[:, 1]) / 2), atol=1e-6)


def test_normalize_is_safe():
    out = shading.normalize(v3((3, 0, 4), (0, 0, 0), (np.nan, 0, 0)))
    np.testing.assert_allclose(out[0], [0.6, 0, 0.8], rtol=1e-6)
    assert np.all(out[1:] == 0) and np.all(np.isfinite(out))


def one_light(lt, p, view=EYE):
    lights = shading.pack_lights([lt], view)
    (l, falloff, color), = shading.each_light(lights, v3(*p))
    return l, falloff, color


def test_point_light_attenuation():
    # d = 2 from the light: 1 / (kc + kl d + kq d^2) = 1 / (1 + 0.5 * 2 + 0.25 * 4) = 1/3.
    lt = PointLight((0, 0, 0), color=(1, 0.5, 0.25), intensity=2.0, attenuation=(1, 0.5, 0.25))
    l, falloff, color = one_light(lt, [(0, 0, -2), (0, 2, 0)])
    np.testing.assert_allclose(falloff, [1 / 3, 1 / 3], rtol=1e-6)
    np.testing.assert_allclose(l, v3((0, 0, 1), (0, -1, 0)), atol=1e-7)
    np.testing.assert_allclose(color, [2, 1, 0.5])
    # Shaded: base (ambient 0 + falloff * n.l * color), n facing the light.
    rgb = shading.shade(shading.pack_lights([lt], EYE), v3((0, 0, -2)), v3((0, 0, 1)),
                        base_color=(0.5, 0.5, 0.5), specular=0)
    np.testing.assert_allclose(rgb, [[1 / 3, 1 / 6, 1 / 12]], rtol=1e-6)


def test_spot_light_falloff():
    # Cone of 30 degrees, exponent 2: on the axis 1; at 20 degrees cos(20)^2; at 40 degrees 0.
    lt = SpotLight((0, 0, 0), direction=(0, 0, -1), cutoff_degrees=30, exponent=2)
    p = [(0, 0, -1)] + [(np.sin(np.radians(a)), 0, -np.cos(np.radians(a))) for a in (20, 29.9,
                                                                                    30.1, 40)]
    _, falloff, _ = one_light(lt, p)
    c = np.cos(np.radians([20, 29.9]))
    np.testing.assert_allclose(falloff, [1, c[0] ** 2, c[1] ** 2, 0, 0], rtol=1e-5)


def test_spot_exponent_zero_is_a_hard_cone():
    lt = SpotLight((0, 5, 0), direction=(0, -1, 0), cutoff_degrees=45, attenuation=(1, 0, 0))
    xs = np.array([0.0, 4.9, 5.1])  # 45 degrees at x = 5 on the floor y = 0
    _, falloff, _ = one_light(lt, [(x, 0, 0) for x in xs])
    np.testing.assert_allclose(falloff, [1, 1, 0])


def test_directional_light_has_no_falloff_and_points_back():
    _, falloff, _ = one_light(DirectionalLight((0, -2, 0)), [(0, 0, 0), (100, -50, 3)])
    l, _, _ = one_light(DirectionalLight((0, -2, 0)), [(0, 0, 0)])
    np.testing.assert_allclose(falloff, [1, 1])
    np.testing.assert_allclose(l, v3((0, 1, 0)))


def test_pack_lights_goes_to_eye_space():
    view = T.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0)) @ T.rotate_y(90)
    lights = shading.pack_lights([PointLight((1, 2, 3)), DirectionalLight((1, 0, 0)),
                                  SpotLight((0, 0, 0), (0, 0, -1)), AmbientLight(intensity=0.2),
                                  AmbientLight((1, 0, 0), 0.1)], view)
    assert len(lights) == 3
    np.testing.assert_allclose(lights.position[0], (view @ [1, 2, 3, 1])[:3], atol=1e-6)
    np.testing.assert_allclose(lights.to_light[1], -view[:3, :3] @ [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(lights.spot_direction[2], view[:3, :3] @ [0, 0, -1], atol=1e-6)
    np.testing.assert_allclose(lights.ambient, [0.3, 0.2, 0.2], atol=1e-7)


def test_multiple_lights_add():
    p, n = v3((0.3, -0.2, -3), (1, 0.5, -4)), v3((0.2, 0.1, 1), (-0.3, 0.4, 0.8))
    a = [PointLight((1, 1, 0), color=(1, 0.8, 0.6), attenuation=(1, 0.1, 0.02))]
    b = [SpotLight((0, 2, -1), (0, -1, -0.5), 50, 3), DirectionalLight((-1, -1, -1), intensity=.5)]
    kw = dict(base_color=(0.7, 0.5, 0.3), specular=(0.4, 0.4, 0.4), shininess=20.0)
    both = shading.shade(shading.pack_lights(a + b, EYE), p, n, **kw)
    one = shading.shade(shading.pack_lights(a, EYE), p, n, **kw)
    two = shading.shade(shading.pack_lights(b, EYE), p, n, **kw)
    np.testing.assert_allclose(both, one + two, rtol=1e-5)
    # Ambient lights add too, times the base colour.
    amb = shading.shade(shading.pack_lights([AmbientLight(intensity=.1)] * 3, EYE), p, n, **kw)
    np.testing.assert_allclose(amb, np.tile(0.3 * np.float32([0.7, 0.5, 0.3]), (2, 1)),
                               rtol=1e-6)


@pytest.mark.parametrize("count", [1, 255, 256, 769])
@pytest.mark.parametrize("model", ["blinn_phong", "phong"])
def test_lighting_in_blocks_is_the_kernel_over_all_points(count, model):
    # lighting() runs the compiled kernel on blocks of points: the bits of one run over all.
    from parvo._kernels.lighting import light_batch
    from parvo.shading.models import light_arrays

    rng = np.random.default_rng(count)
    p = rng.normal(size=(count, 3)).astype(np.float32) - np.float32([0, 0, 4])
    n = rng.normal(size=(count, 3)).astype(np.float32)
    n[::7] = 0.0  # zero normals stay zero
    lights = shading.pack_lights([
        PointLight((1, 1, 0), color=(1, 0.8, 0.6), attenuation=(1, 0.1, 0.02)),
        SpotLight((0, 2, -1), (0, -1, -0.5), 50, 3), DirectionalLight((-1, -1, -1)),
        AmbientLight(intensity=0.1)], EYE)
    for shininess in (20.0, rng.uniform(1, 90, count).astype(np.float32)):
        d, s = shading.lighting(lights, p, n, shininess, specular_model=model)
        D, S = np.empty((3, count), np.float32), np.empty((3, count), np.float32)
        light_batch(count, np.ascontiguousarray(p.T), np.ascontiguousarray(n.T),
                    *light_arrays(lights), np.atleast_1d(np.float32(shininess)),
                    model == "phong", True, D, S, np.empty((10, count), np.float32),
                    np.empty((2, count)))
        assert d.tobytes() == np.ascontiguousarray(D.T).tobytes()
        assert s.tobytes() == np.ascontiguousarray(S.T).tobytes()
        assert d.flags.c_contiguous and s.flags.c_contiguous


def test_shade_by_hand_blinn_and_phong():
    # Light straight above at distance 2, eye at 45 degrees: every term worked out by hand.
    p, n = v3((0, 0, -4)), v3((0, 1, 0))
    lights = shading.pack_lights([PointLight((0, 2, -4)), AmbientLight(intensity=0.25)], EYE)
    kw = dict(base_color=(0.5, 0.5, 0.5), specular=(1, 1, 1), shininess=4.0)
    # v = (0, 0, 1): n.l = 1; Blinn: h = normalize((0, 1, 1)), n.h = cos 45; Phong: r = (0, 1, 0)
    # is perpendicular to v, so no highlight.
    blinn = shading.shade(lights, p, n, local_viewer=False, **kw)
    phong = shading.shade(lights, p, n, local_viewer=False, specular_model="phong", **kw)
    np.testing.assert_allclose(blinn, [[0.5 * 1.25 + 0.25] * 3], rtol=1e-6)  # (1/sqrt2)^4
    np.testing.assert_allclose(phong, [[0.5 * 1.25] * 3], rtol=1e-6)


def test_no_specular_where_the_light_is_behind():
    # n.l < 0 but n.h > 0 (light grazing from behind, eye in front): no highlight.
    lights = shading.pack_lights([DirectionalLight((0.98, 0, 0.2))], EYE)  # l = (-.98, 0, -.2)
    n, p = v3((0, 0, 1)), v3((0, 0, -1))  # v = (0, 0, 1)
    assert shading.dot(n, lights.to_light[0])[0] < 0
    assert shading.blinn_phong(n, lights.to_light[0], shading.normalize(-p), 1.0)[0] > 0.3
    d, s = shading.lighting(lights, p, n, shininess=1.0)
    assert np.all(d == 0) and np.all(s == 0)


def test_zero_normals_give_ambient_not_nan():
    lights = shading.pack_lights([DirectionalLight((0, 0, -1)), PointLight((0, 0, 0)),
                                  AmbientLight(intensity=0.2)], EYE)
    rgb = shading.shade(lights, v3((0, 0, -1), (0, 0, 0)), v3((0, 0, 0), (0, 0, 1)),
                        base_color=(1, 1, 1))
    assert np.all(np.isfinite(rgb))
    np.testing.assert_allclose(rgb[0], [0.2, 0.2, 0.2], rtol=1e-6)  # zero normal: ambient


def test_zero_normals_in_a_draw():
    sphere = uv_sphere(12, 6)
    normals = sphere.normals.copy()
    normals[::3] = 0.0
    mesh = SimpleNamespace(attributes={"position": sphere.positions, "normal": normals},
                           indices=sphere.indices)
    u = shading.uniforms(T.translate(0, 0, -3), T.perspective(50, 1, 0.1, 10), lights=[
        DirectionalLight((0, 0, -1)), AmbientLight(intensity=0.1)])
    for prog in (programs.phong, programs.gouraud, programs.toon, programs.gooch):
        fb = draw(prog, mesh, u, size=48)
        assert np.all(np.isfinite(fb.color)), prog.name


# --- normals under non-uniform scaling: the normal matrix ------------------------------------


def test_normal_matrix_keeps_normals_perpendicular():
    rng = np.random.default_rng(3)
    M = (T.rotate(37, (1, 2, 3)) @ T.scale(3.0, 0.5, 1.5))[:3, :3].astype(np.float64)
    # Points of the unit sphere, a normal and a tangent at each.
    n = rng.normal(size=(200, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    t = np.cross(n, rng.normal(size=(200, 3)))
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    te = t @ M.T  # tangents transform with the surface
    by_m = n @ M.T
    by_normal_matrix = n @ T.normal_matrix(M).astype(np.float64).T
    cos = lambda a, b: np.abs((a * b).sum(1)) / np.linalg.norm(a, axis=1) / np.linalg.norm(b,
                                                                                          axis=1)
    assert cos(by_normal_matrix, te).max() < 1e-6  # stays perpendicular
    assert cos(by_m, te).max() > 0.5  # M itself tilts the normal off the surface


def ellipsoid_reference(model_view, projection, size, lights, base):
    """Ray-trace the image of the unit sphere under ``model_view``: an ellipsoid in eye space.

    Returns (rgb (size, size, 3), hit (size, size) bool), rows bottom first like fb.color.
    """
    j, i = np.mgrid[0:size, 0:size]
    ndc = np.stack([(i + 0.5) / size * 2 - 1, (j + 0.5) / size * 2 - 1], -1).reshape(-1, 2)
    inv_p = np.linalg.inv(projection.astype(np.float64))
    near = np.c_[ndc, -np.ones(len(ndc)), np.ones(len(ndc))] @ inv_p.T
    d_eye = near[:, :3] / near[:, 3:]
    inv_mv = np.linalg.inv(model_view.astype(np.float64))
    o = inv_mv[:3, 3]
    d = d_eye @ inv_mv[:3, :3].T
    # |o + t d|^2 = 1
    a, b, c = (d * d).sum(1), 2 * (d @ o), o @ o - 1
    disc = b * b - 4 * a * c
    hit = disc > 0
    t = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a)
    p_obj = o + t[:, None] * d
    p_eye = (np.c_[p_obj, np.ones(len(p_obj))] @ model_view.astype(np.float64).T)[:, :3]
    n_eye = p_obj @ np.linalg.inv(model_view[:3, :3].astype(np.float64))  # (M^-1)^T n
    rgb = shading.shade(lights, p_eye.astype(np.float32), n_eye.astype(np.float32),
                        base_color=base, specular=0.0)
    return rgb.reshape(size, size, 3), hit.reshape(size, size)


def test_scaled_sphere_lighting_needs_the_normal_matrix():
    # The lecture's question: transform normals by M? No: only (M^-1)^T matches the ellipsoid.
    size = 80
    model_view = T.translate(0, 0, -4) @ T.rotate(30, (0, 0, 1)) @ T.scale(1.5, 0.6, 1.0)
    projection = T.perspective(40, 1, 0.1, 10)
    light_list = [DirectionalLight((-0.6, -0.2, -1.0)), AmbientLight(intensity=0.05)]
    material = Material(base_color=(1, 1, 1), specular=0.0)
    u = shading.uniforms(np.eye(4), projection, model_view, light_list, material)
    ref, hit = ellipsoid_reference(model_view, projection, size, u["lights"], (1, 1, 1))
    mesh = uv_sphere(64, 32)
    right = draw(programs.phong, mesh, u, size).color[..., :3]
    wrong = draw(programs.phong, mesh, dict(u, normal_matrix=model_view[:3, :3]), size)
    wrong = wrong.color[..., :3]
    # Compare inside the silhouette (two pixels in, away from the polygonal outline).
    inside = hit.copy()
    for axis in (0, 1):
        for s in (-2, 2):
            inside &= np.roll(hit, s, axis)
    err_right = np.abs(right - np.clip(ref, 0, 1))[inside].mean()
    err_wrong = np.abs(wrong - np.clip(ref, 0, 1))[inside].mean()
    assert err_right < 0.01, err_right
    assert err_wrong > 5 * err_right and err_wrong > 0.04, (err_right, err_wrong)


# --- the programs ----------------------------------------------------------------------------


SPHERE_VIEW = dict(view=T.look_at((0, 0.5, 3), (0, 0, 0), (0, 1, 0)),
                   projection=T.perspective(45, 1, 0.1, 10))


def face_ids(mesh, u, size):
    """Which triangle each pixel shows (-1 for none), rows bottom first."""
    out = np.full((size, size), -1, np.int64)

    def ids(f, uu):
        covered = ~f.helper
        x = f.frag_coord[covered, 0].astype(int)
        y = f.frag_coord[covered, 1].astype(int)
        out[y, x] = f.primitive_id[covered]
        return np.zeros((len(f), 4), np.float32)

    fb = parvo.Framebuffer(size, size)
    parvo.draw(fb, parvo.Program(programs.unlit_vertex, ids), mesh.attributes, mesh.indices, u,
               depth_test="less", cull_face="back")
    return out


def test_flat_is_one_colour_per_face_from_the_provoking_vertex():
    mesh, size = uv_sphere(12, 6), 96
    u = shading.uniforms(**SPHERE_VIEW, lights=[PointLight((2, 2, 2)), AmbientLight()],
                         material=Material(base_color=(0.8, 0.5, 0.3), shininess=10))
    img = draw(programs.flat, mesh, u, size).color[..., :3]
    ids = face_ids(mesh, u, size)
    seen = np.unique(ids[ids >= 0])
    assert len(seen) > 30
    # The provoking (last) vertex's lighting, computed here from the vertex shader's inputs.
    vout = programs.vertex_lighting(Inputs(mesh.attributes), Inputs(u))
    m = u["material"]
    for tri in seen:
        px = img[ids == tri]
        assert np.ptp(px, axis=0).max() < 1e-6  # one colour
        last = mesh.indices[tri, 2]
        expect = m.base_color[:3] * vout["diffuse_light"][last] + \
            m.specular * vout["specular_light"][last]
        np.testing.assert_allclose(px[0], np.clip(expect, 0, 1), atol=1e-5)


def test_faceted_uses_the_plane_normal():
    mesh, size = uv_sphere(12, 6), 96
    lights = [DirectionalLight((-1, -0.5, -1)), AmbientLight(intensity=0.1)]
    u = shading.uniforms(**SPHERE_VIEW, lights=lights,
                         material=Material(base_color=(1, 1, 1), specular=0.0))
    img = draw(programs.faceted, mesh, u, size).color[..., :3]
    ids = face_ids(mesh, u, size)
    p = mesh.positions[mesh.indices]
    n_obj = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n_eye = shading.normalize(n_obj @ u["normal_matrix"].T)
    l = u["lights"].to_light[0]
    checked = 0
    for tri in np.unique(ids[ids >= 0]):
        px = img[ids == tri]
        expect = 0.1 + max(float(n_eye[tri] @ l), 0.0)
        if len(px) >= 4 and np.linalg.norm(n_obj[tri]) > 1e-4:
            np.testing.assert_allclose(px, np.full_like(px, min(expect, 1.0)), atol=2e-3)
            checked += 1
    assert checked > 30


def test_phong_finds_a_highlight_that_gouraud_misses():
    # One large triangle facing the eye at z = -3; a point light beside the eye. The Blinn
    # highlight is where l and v are mirror images about n: at (Lx/2, Ly/2, -3) for a light in
    # the eye's plane z = 0. No vertex is near it, so Gouraud's interpolation misses it.
    size = 128
    mesh = SimpleNamespace(attributes={"position": v3((-4, -3, -3), (4, -3, -3), (0, 5, -3)),
                                       "normal": v3(*[(0, 0, 1)] * 3)},
                           indices=np.array([[0, 1, 2]]))
    light_pos = np.array([0.6, 0.4, 0.0])
    projection = T.perspective(60, 1, 0.1, 10)
    u = shading.uniforms(np.eye(4), projection, lights=[PointLight(light_pos, intensity=0.8)],
                         material=Material(base_color=0.0, specular=1.0, shininess=200))
    ph = draw(programs.phong, mesh, u, size).color[..., 0]
    go = draw(programs.gouraud, mesh, u, size).color[..., 0]
    assert ph.max() > 0.75  # the peak, 0.8, falls between pixel centres
    assert go.max() < 0.01
    # Where: the projection of (Lx/2, Ly/2, -3).
    clip = projection @ np.r_[light_pos[:2] / 2, -3.0, 1.0]
    expect = (clip[:2] / clip[3] + 1) / 2 * size  # window x, y (row = y, bottom first)
    row, col = np.unravel_index(np.argmax(ph), ph.shape)
    assert np.hypot(col + 0.5 - expect[0], row + 0.5 - expect[1]) <= 1.5


def test_gooch_is_warm_towards_the_light_and_cool_away():
    # t = (1 + l.n)/2: l.n = 1 gives k_warm = (y, y, 0) + beta k_d, l.n = -1 gives
    # k_cool = (0, 0, b) + alpha k_d (b = y = 0.4, alpha = 0.2, beta = 0.6).
    k_d = np.float32([0.5, 0.2, 0.1])
    u = Inputs(shading.uniforms(np.eye(4), np.eye(4), lights=[DirectionalLight((0, 0, -1))],
                                material=Material(base_color=k_d, specular=0.0)))
    f = fragments(3, eye_position=v3((0, 0, -2), (0, 0, -2), (0, 0, -2)),
                  eye_normal=v3((0, 0, 1), (0, 0, -1), (1, 0, 0)))
    rgb = programs.gooch_fragment(f, u)[:, :3]
    k_warm = np.float32([0.4, 0.4, 0]) + 0.6 * k_d
    k_cool = np.float32([0, 0, 0.4]) + 0.2 * k_d
    np.testing.assert_allclose(rgb[0], k_warm, rtol=1e-6)
    np.testing.assert_allclose(rgb[1], k_cool, rtol=1e-6)
    np.testing.assert_allclose(rgb[2], (k_warm + k_cool) / 2, rtol=1e-6)


def test_gooch_sphere_image_is_warm_on_the_lit_side():
    u = shading.uniforms(np.eye(4), T.perspective(40, 1, 0.1, 10), T.translate(0, 0, -3),
                         [DirectionalLight((1, 0, 0))], Material(specular=0.0))
    img = draw(programs.gooch, uv_sphere(24, 12), u, 64).color[..., :3]
    lit, dark = img[32, 20], img[32, 44]  # the light travels along +x: it comes from the left
    assert lit[0] > lit[2] and lit[1] > lit[2]  # yellowish
    assert dark[2] > dark[0] and dark[2] > dark[1]  # bluish


def test_toon_bands():
    # 3 bands: d in [0, 1/3) -> 0, [1/3, 2/3) -> 1/2, [2/3, 1] -> 1; highlight on above 0.5.
    u = Inputs(shading.uniforms(np.eye(4), np.eye(4), lights=[DirectionalLight((0, 0, -1))],
                                material=Material(base_color=(1, 1, 1), specular=0.0),
                                local_viewer=False))
    d = np.array([0.1, 0.4, 0.6, 0.7, 1.0])
    n = np.c_[np.sqrt(1 - d * d), np.zeros(5), d]
    f = fragments(5, eye_position=np.zeros((5, 3)), eye_normal=n)
    np.testing.assert_allclose(programs.toon_fragment(f, u)[:, 0], [0, 0.5, 0.5, 1, 1])
    u4 = Inputs(dict(u, toon_bands=4))
    np.testing.assert_allclose(programs.toon_fragment(f, u4)[:, 0], [0, 1 / 3, 2 / 3, 2 / 3, 1],
                               rtol=1e-6)
    # The hard highlight: white where blinn^s > threshold, nothing elsewhere.
    us = Inputs(dict(u, material=Material(base_color=0.0, specular=1.0, shininess=10)))
    spec = programs.toon_fragment(f, us)[:, 0]
    on = d ** 10 > 0.5  # l = v = +z, so h = +z and n.h = d
    np.testing.assert_array_equal(spec, on.astype(np.float32))


def test_toon_image_has_few_colours():
    u = shading.uniforms(**SPHERE_VIEW, lights=[DirectionalLight((-1, -1, -1))],
                         material=Material(base_color=(0.9, 0.4, 0.2), specular=1.0))
    img = draw(programs.toon, uv_sphere(32, 16), u, 64).to_array()[..., :3]
    colours = np.unique(img.reshape(-1, 3), axis=0)
    assert len(colours) <= 3 + 1 + 1  # bands, highlight, background


def test_unlit_and_textured_base_colour():
    # A 2x2 texture on a plane seen from above, unlit: the four quadrants show its texels.
    tex = parvo.Texture(np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]],
                                 np.uint8), min_filter="nearest", mag_filter="nearest")
    mesh = plane(2.0)
    u = shading.uniforms(T.look_at((0, 3, 0), (0, 0, 0), (0, 0, -1)), T.ortho(-1, 1, -1, 1, 1, 5),
                         material=Material(base_color=tex))
    img = draw(programs.unlit, mesh, u, 32).to_array()[..., :3]
    # plane(): uv (0, 0) at (-x, +z); looking down with up = -z, +z is the bottom of the image
    assert img[28, 4].tolist() == [0, 0, 255]  # bottom-left: texel (s=0, t=0): image row 1
    assert img[4, 4].tolist() == [255, 0, 0]
    assert img[4, 28].tolist() == [0, 255, 0]
    assert img[28, 28].tolist() == [255, 255, 255]
    # Lit with Phong, the texture is the diffuse colour.
    lit = shading.uniforms(T.look_at((0, 3, 0), (0, 0, 0), (0, 0, -1)),
                           T.ortho(-1, 1, -1, 1, 1, 5), lights=[DirectionalLight((0, -1, 0))],
                           material=Material(base_color=tex, specular=0.0))
    img2 = draw(programs.phong, mesh, lit, 32).to_array()[..., :3]
    np.testing.assert_array_equal(img2, img)


def test_two_sided_lighting():
    # A plane seen from below, the light below too: lit on its back only if two-sided.
    mesh = plane(2.0)
    args = (T.look_at((0, -3, 0), (0, 0, 0), (0, 0, 1)), T.perspective(40, 1, 0.1, 10))
    kw = dict(lights=[DirectionalLight((0, 1, 0))], material=Material(base_color=1, specular=0))
    for prog in (programs.phong, programs.gouraud, programs.flat, programs.faceted):
        two = draw(prog, mesh, shading.uniforms(*args, **kw), 32, cull_face=None).color
        one = draw(prog, mesh, shading.uniforms(*args, **kw, two_sided=False), 32,
                   cull_face=None).color
        assert two[16, 16, 0] == pytest.approx(1.0, abs=1e-5), prog.name
        assert one[16, 16, 0] == 0.0, prog.name


def test_orthographic_uniforms_use_an_eye_at_infinity():
    u = shading.uniforms(np.eye(4), T.ortho(-1, 1, -1, 1, 0.1, 10))
    assert u["local_viewer"] is False
    assert shading.uniforms(np.eye(4), T.perspective(40, 1, 0.1, 10))["local_viewer"] is True


def test_programs_by_name_and_where_they_light():
    assert set(shading.PROGRAMS) == {"unlit", "flat", "faceted", "gouraud", "phong", "toon",
                                     "gooch"}
    assert "vertex processor" in programs.gouraud.__doc__
    assert "fragment processor" in programs.phong.__doc__
    assert programs.flat.qualifier("diffuse_light") == "flat"
    assert shading.program("toon") is programs.toon
    with pytest.raises(StateError, match="gouraud"):
        shading.program("lambertian")


# --- bad input -------------------------------------------------------------------------------


def test_unknown_light_parameters_list_the_accepted_ones():
    with pytest.raises(StateError, match="position, color, intensity, attenuation"):
        PointLight((0, 0, 0), radius=2)
    with pytest.raises(StateError, match="cutoff_degrees"):
        SpotLight(angle=30)
    with pytest.raises(StateError, match="directional, point, spot, ambient"):
        shading.light("area", position=(0, 0, 0))
    assert isinstance(shading.light("point", position=(1, 2, 3)), PointLight)


def test_bad_light_values():
    with pytest.raises(ShapeError, match="non-zero length"):
        DirectionalLight((0, 0, 0))
    with pytest.raises(ShapeError, match="non-zero length"):
        SpotLight((0, 0, 0), direction=(0, 0, 0))
    with pytest.raises(ShapeError, match="cutoff_degrees"):
        SpotLight(cutoff_degrees=120)
    with pytest.raises(ShapeError, match="attenuation"):
        PointLight(attenuation=(0, 0, 0))
    with pytest.raises(ShapeError, match="color"):
        PointLight(color=(1, -1, 0))
    with pytest.raises(ShapeError, match="lights"):
        shading.pack_lights(["sun"], np.eye(4))


def test_unknown_material_parameters_and_options():
    with pytest.raises(StateError, match="base_color, specular, shininess, emission"):
        Material(diffuse=(1, 0, 0))
    with pytest.raises(ShapeError, match="shininess"):
        Material(shininess=0)
    with pytest.raises(ShapeError, match="base_color"):
        Material(base_color=(1, 0))
    with pytest.raises(StateError, match="toon_bands"):
        shading.uniforms(np.eye(4), np.eye(4), toon_band=4)
    with pytest.raises(ShapeError, match="toon_bands"):
        shading.uniforms(np.eye(4), np.eye(4), toon_bands=1)
    with pytest.raises(StateError, match="blinn_phong"):
        Material(specular_model="cook_torrance")


def test_unpacked_lights_are_refused_with_a_hint():
    with pytest.raises(ShapeError, match="pack_lights"):
        shading.shade([PointLight()], v3((0, 0, -1)), v3((0, 0, 1)))


def test_texture_without_uvs_is_a_clear_error():
    tex = parvo.Texture(np.zeros((2, 2, 3), np.uint8))
    mesh = uv_sphere(8, 4)
    u = shading.uniforms(**SPHERE_VIEW, material=Material(base_color=tex))
    attributes = {"position": mesh.positions, "normal": mesh.normals}  # no "uv"
    for prog in (programs.phong, programs.gouraud, programs.flat, programs.faceted,
                 programs.unlit, programs.toon, programs.gooch):
        fb = parvo.Framebuffer(16, 16).clear(color=(0.5, 0.5, 0.5, 1))
        with pytest.raises(ShapeError, match="base_color is a parvo.Texture.*no 'uv'"):
            parvo.draw(fb, prog, attributes, mesh.indices, u)
        assert np.all(fb.color[..., :3] == 0.5)  # nothing drawn


def test_missing_normals_and_uniforms():
    mesh = uv_sphere(8, 4)
    u = shading.uniforms(**SPHERE_VIEW)
    fb = parvo.Framebuffer(16, 16)
    with pytest.raises(ShapeError, match="'normal' attribute"):
        parvo.draw(fb, programs.phong, {"position": mesh.positions}, mesh.indices, u)
    parvo.draw(fb, programs.faceted, {"position": mesh.positions}, mesh.indices, u)  # fine
    with pytest.raises(ShapeError, match="normal_matrix"):
        parvo.draw(fb, programs.phong, mesh.attributes, mesh.indices,
                   {k: v for k, v in u.items() if k != "normal_matrix"})
    with pytest.raises(ShapeError, match="pack_lights"):
        parvo.draw(fb, programs.phong, mesh.attributes, mesh.indices,
                   dict(u, lights=[PointLight()]))
