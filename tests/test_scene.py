"""The scene API without rendering: cameras, material kinds, objects, scenes and their errors.

Matrices are compared with the transforms they are documented to be (gluLookAt,
gluPerspective, glOrtho, translate @ rotate @ scale); every bad input must raise a ParvoError
whose message names what was wrong and, for names, lists what is accepted.
"""

import subprocess
import sys

import numpy as np
import pytest

import parvo
from parvo import ShapeError, StateError
from parvo import transforms as T
from parvo.scene import (Camera, Mesh, Object, Scene, BlinnPhong, Gooch, Phong, Toon, Unlit,
                         cube, material, uv_sphere)
from parvo.shading import (AmbientLight, DirectionalLight, Material, PointLight, SpotLight,
                           programs)


def checker():
    return parvo.Texture(np.zeros((4, 4, 3), np.uint8))


def no_uv_sphere():
    s = uv_sphere(8, 4)
    return Mesh(s.positions, s.normals, None, s.indices)


# --- Camera ---------------------------------------------------------------------------------


def test_camera_matrices_are_look_at_and_perspective():
    cam = Camera(eye=(1, 2, 5), target=(0, 0.5, 0), up=(0, 1, 0), fov=50, near=0.5, far=40)
    np.testing.assert_array_equal(cam.view, T.look_at((1, 2, 5), (0, 0.5, 0), (0, 1, 0)))
    np.testing.assert_array_equal(cam.projection(1.5), T.perspective(50, 1.5, 0.5, 40))
    np.testing.assert_allclose(cam.view_projection(1.5), cam.projection(1.5) @ cam.view,
                               rtol=1e-6, atol=1e-6)
    assert not cam.orthographic


def test_orthographic_camera_is_glortho_of_its_height():
    cam = Camera(projection="orthographic", ortho_height=4, near=-1, far=10)
    np.testing.assert_array_equal(cam.projection(2.0), T.ortho(-4, 4, -2, 2, -1, 10))
    assert cam.orthographic and cam.projection_type == "orthographic"


def test_eye_equal_to_target_is_a_clear_error():
    with pytest.raises(ShapeError, match="eye and target are the same point"):
        Camera(eye=(1, 1, 1), target=(1, 1, 1))


def test_up_parallel_to_the_view_says_what_to_do():
    with pytest.raises(ShapeError, match=r"parallel.*up=\(0, 0, -1\)"):
        Camera(eye=(0, 5, 0), target=(0, 0, 0))
    Camera(eye=(0, 5, 0), target=(0, 0, 0), up=(0, 0, -1))  # looking straight down works


@pytest.mark.parametrize("params, message", [
    (dict(fov=0), "fov"), (dict(fov=180), "fov"), (dict(near=0), "near must be > 0"),
    (dict(near=5, far=5), "far must be greater than near"), (dict(ortho_height=0), "ortho_height"),
    (dict(eye=(0, 0)), "eye"), (dict(target=(0, np.nan, 0)), "target"),
])
def test_camera_values_out_of_range(params, message):
    with pytest.raises(ShapeError, match=message):
        Camera(**params)


def test_camera_names_list_what_is_accepted():
    with pytest.raises(StateError, match="fovy.*accepted: eye, target, up, fov"):
        Camera(fovy=30)
    with pytest.raises(StateError, match="perspective.*orthographic"):
        Camera(projection="fisheye")
    with pytest.raises(ShapeError, match="aspect"):
        Camera().projection(0)


def test_with_params_and_framing():
    cam = Camera(eye=(0, 1, 4), fov=30)
    moved = cam.with_params(eye=(0, 2, 4))
    assert moved.fov == 30 and tuple(moved.eye) == (0, 2, 4) and tuple(cam.eye) == (0, 1, 4)
    # Framing a box: all its corners project inside the view volume.
    lo, hi = np.array([-1.0, 0.0, -2.0]), np.array([3.0, 1.0, 0.5])
    framed = Camera.framing(lo, hi)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    ndc = T.perspective_divide(T.transform_points(framed.view_projection(1.0), corners))
    assert np.all(np.abs(ndc) <= 1.0)
    # From straight above, framing picks an up that works.
    Camera.framing(lo, hi, direction=(0, 1, 0))


# --- Material kinds -------------------------------------------------------------------------


@pytest.mark.parametrize("kind, shading, program", [
    (BlinnPhong(), "phong", programs.phong), (BlinnPhong(), "gouraud", programs.gouraud),
    (Phong(), "flat", programs.flat), (Phong(), "faceted", programs.faceted),
    (Toon(), "phong", programs.toon), (Gooch(), "phong", programs.gooch),
    (Unlit(), "gouraud", programs.unlit),
])
def test_each_kind_draws_with_its_program(kind, shading, program):
    assert Object(cube(), kind, shading=shading).check()[0] is program


def test_kinds_are_materials_with_their_own_settings():
    assert BlinnPhong().specular_model == "blinn_phong" and Phong().specular_model == "phong"
    assert isinstance(Toon(), Material)
    opts = Toon(bands=5, specular_threshold=0.8).options()
    assert opts["toon_bands"] == 5 and opts["toon_specular_threshold"] == 0.8
    opts = Gooch(blue=0.1, yellow=0.2, alpha=0.3, beta=0.4).options()
    assert (opts["gooch_blue"], opts["gooch_yellow"], opts["gooch_alpha"],
            opts["gooch_beta"]) == (0.1, 0.2, 0.3, 0.4)
    assert np.all(Unlit().specular == 0)
    assert isinstance(material("gooch", base_color=0.5), Gooch)
    assert "bands=4" in repr(Toon(bands=4))


@pytest.mark.parametrize("make, accepted", [
    (lambda: BlinnPhong(shine=3), "base_color, specular, shininess, emission, two_sided"),
    (lambda: Toon(band=3), "bands, specular_threshold"),
    (lambda: Gooch(warm=1), "blue, yellow, alpha, beta"),
    (lambda: Unlit(specular=1), "base_color, emission, two_sided"),
    (lambda: material("lambert"), "blinn_phong, phong, toon, gooch, unlit"),
])
def test_unknown_material_parameters_list_the_accepted_ones(make, accepted):
    with pytest.raises(StateError, match=accepted):
        make()


@pytest.mark.parametrize("make, message", [
    (lambda: Toon(bands=1), "bands must be an integer >= 2"),
    (lambda: Gooch(alpha=2), r"alpha must be a number in \[0, 1\]"),
    (lambda: BlinnPhong(two_sided="yes"), "two_sided must be True or False"),
    (lambda: Phong(shininess=0), "shininess"),
    (lambda: BlinnPhong(base_color=(1, 2)), "base_color"),
])
def test_material_values_out_of_range(make, message):
    with pytest.raises(ShapeError, match=message):
        make()


# --- Objects --------------------------------------------------------------------------------


def test_object_defaults():
    obj = Object(cube())
    assert isinstance(obj.material, BlinnPhong) and obj.shading == "phong"
    assert obj.outline is None and not obj.mirrored
    np.testing.assert_array_equal(obj.transform, np.eye(4))
    assert isinstance(Object(cube(), {"base_color": 0.5}).material, Material)


def test_position_rotation_scale_make_translate_rotate_scale():
    obj = Object(cube(), position=(1, 2, 3), rotation=(10, 20, 30), scale=(1, 2, 3))
    expect = (T.translate(1, 2, 3) @ T.rotate_z(30) @ T.rotate_y(20) @ T.rotate_x(10)
              @ T.scale(1, 2, 3))
    np.testing.assert_allclose(obj.transform, expect, atol=1e-6)
    # rotation (0, 90, 0) turns +x to -z, as glRotate about y does
    turned = Object(cube(), rotation=(0, 90, 0)).transform @ np.array([1, 0, 0, 1])
    np.testing.assert_allclose(turned, [0, 0, -1, 1], atol=1e-6)
    r = T.rotate(40, (1, 1, 0))[:3, :3]
    np.testing.assert_allclose(Object(cube(), rotation=r).transform[:3, :3], r, atol=1e-6)
    lo, hi = Object(cube(2), position=(5, 0, 0), scale=0.5).bounds()
    np.testing.assert_allclose([lo, hi], [[4.5, -0.5, -0.5], [5.5, 0.5, 0.5]])


def test_transform_can_be_reassigned_and_is_checked():
    obj = Object(cube(), transform=T.translate(1, 0, 0))
    obj.transform = T.translate(0, 2, 0)
    assert obj.transform[1, 3] == 2
    with pytest.raises(ShapeError, match="affine"):
        obj.transform = T.perspective(45, 1, 1, 10)
    with pytest.raises(ShapeError, match="singular"):
        obj.transform = T.scale(1, 0, 1)
    with pytest.raises(ShapeError, match=r"\(4, 4\)"):
        Object(cube(), transform=np.eye(3))


def test_mirroring_scale_is_flagged():
    assert Object(cube(), scale=(-1, 1, 1)).mirrored
    assert not Object(cube(), scale=(-1, -1, 1)).mirrored


@pytest.mark.parametrize("params, error, message", [
    (dict(transform=np.eye(4), position=(1, 0, 0)), StateError, "either transform or"),
    (dict(shading="smooth"), StateError, "flat.*faceted.*gouraud.*phong"),
    (dict(material=Toon(), shading="gouraud"), StateError, "always lit per fragment"),
    (dict(material=Gooch(), shading="flat"), StateError, "Gooch"),
    (dict(colour=1), StateError, "accepted: mesh, material, transform"),
    (dict(outline=dict(thickness=3)), StateError, "accepted: width, color, silhouettes"),
    (dict(outline=dict(width=0.5)), ShapeError, "width must be >= 1"),
    (dict(outline=dict(color=(1, 0))), ShapeError, "outline color"),
    (dict(outline="thick"), ShapeError, "outline must be None, True or a dict"),
    (dict(rotation=(1, 2)), ShapeError, "rotation must be 3 angles"),
    (dict(rotation=np.diag([1, 1, -1])), ShapeError, "determinant"),
    (dict(scale=0), ShapeError, "non-zero"),
    (dict(position=(0, 0)), ShapeError, "position"),
    (dict(material="red"), ShapeError, "material must be a Material"),
])
def test_object_errors(params, error, message):
    with pytest.raises(error, match=message):
        Object(cube(), **params)


def test_object_needs_a_mesh():
    with pytest.raises(ShapeError, match="mesh must be a parvo.scene.Mesh"):
        Object(np.zeros((3, 3)))


def test_textured_material_on_a_mesh_without_uvs_is_a_clear_error():
    with pytest.raises(ShapeError, match=r"base_color is a parvo.Texture.*mesh has none"):
        Object(no_uv_sphere(), BlinnPhong(base_color=checker()))
    with pytest.raises(ShapeError, match="emission"):
        Object(no_uv_sphere(), Unlit(emission=checker()))
    Object(no_uv_sphere(), BlinnPhong(base_color=0.5))   # constant colours need no uvs
    Object(uv_sphere(8, 4), BlinnPhong(base_color=checker()))


def test_outline_settings():
    obj = Object(cube(), outline=True)
    assert obj.outline["width"] == 2.0 and obj.outline["creases"]
    np.testing.assert_array_equal(obj.outline["color"], [0, 0, 0, 1])
    obj = Object(cube(), outline=dict(width=3, color=(1, 0, 0), creases=False))
    assert obj.outline["width"] == 3 and not obj.outline["creases"]
    np.testing.assert_array_equal(obj.outline["color"], [1, 0, 0, 1])
    assert obj.edges() is obj.edges()   # computed once


# --- Scenes ---------------------------------------------------------------------------------


def test_scene_defaults_and_add():
    scene = Scene()
    assert scene.objects == [] and scene.camera is None
    kinds = [type(lt) for lt in scene.lights]
    assert kinds == [DirectionalLight, AmbientLight]
    assert Scene(lights=[]).lights == []
    obj = scene.add(cube(), Toon(), position=(0, 1, 0))
    assert isinstance(obj, Object) and scene.objects == [obj] and len(scene) == 1
    assert isinstance(Scene([uv_sphere(8, 4)]).objects[0], Object)
    np.testing.assert_allclose(Scene(background=(0.1, 0.2, 0.3)).background,
                               [0.1, 0.2, 0.3, 1.0])


def test_scene_accepts_every_light_kind():
    lights = [DirectionalLight((0, -1, 0)), PointLight((0, 3, 0)),
              SpotLight((0, 3, 0), (0, -1, 0)), AmbientLight()]
    assert Scene(lights=lights).lights == lights
    assert Scene(lights=PointLight()).lights == [PointLight()]


@pytest.mark.parametrize("params, error, message", [
    (dict(objects=[cube(), "teapot"]), ShapeError, r"objects\[1\] must be a parvo.Object"),
    (dict(lights=[PointLight(), 3]), ShapeError, r"lights\[1\] must be a DirectionalLight"),
    (dict(camera=np.eye(4)), ShapeError, "camera must be a parvo.Camera"),
    (dict(background=(2, 0, 0)), ShapeError, r"background must be finite and in \[0, 1\]"),
    (dict(background="blue"), ShapeError, "background must be 3 or 4 numbers"),
    (dict(fog=1), StateError, "accepted: objects, lights, camera, background"),
])
def test_scene_errors(params, error, message):
    with pytest.raises(error, match=message):
        Scene(**params)


def test_scene_check_names_the_object_that_went_wrong():
    scene = Scene([Object(cube()), Object(no_uv_sphere(), name="ball")])
    scene.objects[1].material = BlinnPhong(base_color=checker())
    with pytest.raises(ShapeError, match=r"scene.objects\[1\] \('ball'\).*mesh has none"):
        scene.check()
    scene.objects[1].material = Toon()
    scene.objects[1].shading = "gouraud"
    with pytest.raises(StateError, match=r"scene.objects\[1\]"):
        scene.check()


def test_scene_bounds():
    scene = Scene([Object(cube(2)), Object(cube(2), position=(4, 0, 0))])
    lo, hi = scene.bounds()
    np.testing.assert_allclose([lo, hi], [[-1, -1, -1], [5, 1, 1]])
    with pytest.raises(ShapeError, match="empty scene"):
        Scene().bounds()


def test_the_scene_api_at_the_top_level_stays_light():
    # The names are reachable from parvo, and importing parvo and parvo.scene loads no Numba.
    assert parvo.Scene is Scene and parvo.Object is Object and parvo.Camera is Camera
    assert parvo.Toon is Toon and parvo.PointLight is PointLight and parvo.Material is Material
    code = ("import sys, parvo, parvo.scene; parvo.scene.Camera; parvo.scene.plane(); "
            "print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.stdout.strip() == "False", out.stderr
