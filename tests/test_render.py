"""parvo.render: a Scene to an Image, checked against the camera's geometry and the shading
formulas.

Where an object lands is computed from the camera's matrices (the projected centre of a sphere,
its size under an orthographic camera); colours from the lighting formulas for a flat surface
facing the light (k_d times the sum of the lights); the Image against Pillow's reading of its
PNG.
"""

import io

import numpy as np
import pytest
from PIL import Image as PILImage

import parvo
from parvo import ShapeError, StateError
from parvo import transforms as T
from parvo.scene import (BlinnPhong, Camera, Gooch, Mesh, Object, Phong, Scene, Toon, Unlit,
                         cube, plane, uv_sphere)
from parvo.shading import AmbientLight, DirectionalLight, PointLight

SKY = (0.2, 0.3, 0.4)
W, H = 96, 64


def covered(image, background=SKY):
    """Pixels that are not the background, (H, W) bool."""
    bg = np.round(np.float64(background) * 255)
    return np.any(np.abs(image.array[..., :3].astype(int) - bg) > 1, axis=-1)


def centroid(mask):
    rows, cols = np.nonzero(mask)
    return cols.mean() + 0.5, rows.mean() + 0.5   # pixel centres, x right and y down


def window(camera, point, width=W, height=H):
    """Where a world point lands in the image: (x right, y down) in pixels."""
    clip = T.transform_points(camera.view_projection(width / height), np.array([point]))
    x, y = T.viewport_transform(T.perspective_divide(clip), 0, 0, width, height)[0, :2]
    return x, height - y


def ball(position=(0, 0, 0), material=None, **kw):
    return Object(uv_sphere(24, 12, radius=0.5), material or Unlit(base_color=(1, 1, 1)),
                  position=position, **kw)


CAM = Camera(eye=(0, 0, 6), target=(0, 0, 0), fov=40)


# --- The image ------------------------------------------------------------------------------


def test_render_returns_an_image_of_the_size_asked():
    image = parvo.render(Scene([ball()], camera=CAM, background=SKY), W, H)
    assert isinstance(image, parvo.Image)
    assert image.shape == (H, W, 4) and image.dtype == np.uint8
    assert (image.width, image.height) == (W, H)
    a = np.asarray(image)
    assert a is image.array and a.shape == (H, W, 4)
    np.testing.assert_array_equal(a[0, 0], [51, 77, 102, 255])       # the background
    np.testing.assert_array_equal(image[H // 2, W // 2], [255, 255, 255, 255])
    assert image.to_array("float32").dtype == np.float32
    assert image.depth().shape == (H, W) and image.depth()[0, 0] == 1.0
    assert image.depth()[H // 2, W // 2] < 1.0
    assert len(image.stats) == 1 and image.stats[0].fragments == covered(image).sum()
    assert np.array(image, dtype=np.float32).dtype == np.float32
    assert np.array(image) is not image.array
    with pytest.raises(ValueError):
        image.__array__(np.float32, copy=False)


def test_top_row_first_and_x_to_the_right():
    # A ball up and to the right lands in the image's upper right, where the camera puts it.
    image = parvo.render(Scene([ball((1.2, 0.8, 0))], camera=CAM, background=SKY), W, H)
    x, y = centroid(covered(image))
    ex, ey = window(CAM, (1.2, 0.8, 0))
    assert x > W / 2 and y < H / 2
    assert abs(x - ex) < 0.75 and abs(y - ey) < 0.75


def test_an_object_transform_moves_it_in_the_image():
    results = []
    for position in ((-1.0, 0.0, 0.0), (0.5, -0.6, 0.0), (1.0, 0.3, -2.0)):
        image = parvo.render(Scene([ball(position)], camera=CAM, background=SKY), W, H)
        results.append(centroid(covered(image)))
        ex, ey = window(CAM, position)
        # A sphere's projection is an ellipse whose centre is near the projected centre
        assert abs(results[-1][0] - ex) < 0.75 and abs(results[-1][1] - ey) < 0.75
    # Reassigning the transform moves the same object.
    obj = ball()
    scene = Scene([obj], camera=CAM, background=SKY)
    before = centroid(covered(parvo.render(scene, W, H)))
    obj.transform = T.translate(1, 0, 0)
    after = centroid(covered(parvo.render(scene, W, H)))
    assert after[0] - before[0] == pytest.approx(window(CAM, (1, 0, 0))[0] - W / 2, abs=0.75)


def test_orthographic_camera_keeps_sizes_with_distance():
    ortho = Camera(eye=(0, 0, 6), projection="orthographic", ortho_height=4, far=20)
    persp = Camera(eye=(0, 0, 6), fov=40, far=20)
    sizes = {}
    for name, cam in (("ortho", ortho), ("persp", persp)):
        for z in (0.0, -4.0):
            image = parvo.render(Scene([ball((0, 0, z))], camera=cam, background=SKY), 64, 64)
            sizes[name, z] = covered(image, SKY).sum()
    # Orthographic: a disc of diameter 1 / 4 of the image height, at any distance.
    expect = np.pi * (0.5 / 4 * 64) ** 2
    assert sizes["ortho", 0.0] == pytest.approx(expect, rel=0.05)
    assert sizes["ortho", -4.0] == pytest.approx(sizes["ortho", 0.0], rel=0.02)
    assert sizes["persp", -4.0] < 0.5 * sizes["persp", 0.0]


def test_render_without_a_camera_frames_the_scene():
    image = parvo.render(Scene([ball((3, 1, -2)), ball((-2, 0, 1))], background=SKY), W, H)
    mask = covered(image)
    assert mask.sum() > 50
    assert not (mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())
    assert covered(parvo.render(Scene(background=SKY), 8, 8)).sum() == 0   # empty: background


# --- Lights and materials -------------------------------------------------------------------


def facing_quad(material):
    """A square facing the camera (+z), filling the image centre."""
    quad = Object(plane(2.0), material, rotation=(90, 0, 0))
    return quad, Camera(eye=(0, 0, 4), target=(0, 0, 0))


def centre_colour(scene, size=32):
    return parvo.render(scene, size, size).array[size // 2, size // 2, :3].astype(int)


def test_lights_add_up():
    # A diffuse-only surface facing directional lights along -z: colour = k_d * sum of lights.
    quad, cam = facing_quad(BlinnPhong(base_color=0.3, specular=0.0))
    along = DirectionalLight(direction=(0, 0, -1))
    values = [centre_colour(Scene([quad], lights, cam))[0]
              for lights in ([], [along], [along, along], [along, AmbientLight(intensity=0.5)],
                             [along, DirectionalLight(direction=(0, 0, 1))])]
    # No light: black; one: 0.3; two: 0.6; with ambient 0.5: 0.45; a light from behind adds 0.
    assert values == pytest.approx([0, 76.5, 153, 114.75, 76.5], abs=1)
    # lights=None is the default rig, not darkness.
    assert centre_colour(Scene([quad], None, cam))[0] > 0


def test_each_material_kind_renders_distinctly():
    base = dict(base_color=(0.8, 0.4, 0.2))
    kinds = {"blinn_phong": BlinnPhong(shininess=20, **base), "phong": Phong(shininess=20, **base),
             "toon": Toon(**base), "gooch": Gooch(**base), "unlit": Unlit(**base)}
    lights = [PointLight(position=(2, 3, 4)), AmbientLight(intensity=0.1)]
    images = {}
    for name, mat in kinds.items():
        scene = Scene([Object(uv_sphere(32, 16), mat)], lights,
                      Camera(eye=(0, 0, 4), target=(0, 0, 0)), background=SKY)
        images[name] = parvo.render(scene, 48, 48).array[..., :3].astype(float)
    names = list(images)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            assert np.abs(images[a] - images[b]).mean() > 1.0, (a, b)
    # Unlit is the base colour everywhere on the sphere; toon has a few flat bands.
    unlit = images["unlit"][24, 24]
    np.testing.assert_allclose(unlit, np.round(np.array(base["base_color"]) * 255), atol=1)
    sphere = np.any(np.abs(images["toon"] - np.round(np.float64(SKY) * 255)) > 1, axis=-1)
    assert 3 <= len({tuple(c) for c in images["toon"][sphere]}) <= 6   # bands and highlight


def test_gouraud_and_phong_shading_differ_on_a_coarse_sphere():
    mat = BlinnPhong(base_color=(0.7, 0.2, 0.2), specular=1.0, shininess=120)
    out = {}
    for shading in ("gouraud", "phong", "flat"):
        scene = Scene([Object(uv_sphere(12, 6), mat, shading=shading)],
                      [PointLight(position=(1, 2, 5))], Camera(eye=(0, 0, 4)), background=SKY)
        out[shading] = parvo.render(scene, 64, 64).array[..., :3].astype(int)
    # The tight highlight falls between the vertices: Phong shading finds it, Gouraud
    # (lighting at the vertices only) and flat miss it.
    highlight = {k: (a[..., 1] > 150).sum() for k, a in out.items()}
    assert highlight["phong"] > 5 and highlight["gouraud"] == 0 and highlight["flat"] == 0
    assert np.abs(out["flat"] - out["gouraud"]).mean() > 0.5


def test_textured_material_renders_and_without_uvs_errors_clearly():
    image = np.zeros((2, 2, 3), np.uint8)
    image[1, 0] = image[0, 1] = 255      # white at the bottom left and the top right
    tex = parvo.Texture(image, min_filter="nearest", mag_filter="nearest")
    quad, cam = facing_quad(Unlit(base_color=tex))
    rendered = parvo.render(Scene([quad], [], cam, background=SKY), 32, 32).array
    # The quad spans pixels 7..25; uv (0, 0) at its bottom left, t up, images top row first:
    # the texture appears upright.
    assert rendered[11, 11, :3].tolist() == [0, 0, 0]
    assert rendered[20, 11, :3].tolist() == [255, 255, 255]
    assert rendered[11, 20, :3].tolist() == [255, 255, 255]
    assert rendered[20, 20, :3].tolist() == [0, 0, 0]

    s = uv_sphere(8, 4)
    bare = Mesh(s.positions, s.normals, None, s.indices)
    with pytest.raises(ShapeError, match="mesh has none"):
        Object(bare, BlinnPhong(base_color=tex))
    obj = Object(bare)
    scene = Scene([Object(cube()), obj])
    obj.material = Toon(base_color=tex)
    with pytest.raises(ShapeError, match=r"scene.objects\[1\].*mesh has none"):
        parvo.render(scene, 16, 16)


def test_two_sided_materials_are_not_culled():
    # A plane seen from below: its back face.
    cam = Camera(eye=(0, -3, 0.01), target=(0, 0, 0))
    one = parvo.render(Scene([Object(plane(2), Unlit(base_color=1.0))], [], cam,
                             background=SKY), 32, 32)
    two = parvo.render(Scene([Object(plane(2), Unlit(base_color=1.0, two_sided=True))], [],
                             cam, background=SKY), 32, 32)
    assert covered(one).sum() == 0 and covered(two).sum() > 200


def test_mirrored_objects_still_show_their_outside():
    # A cube mirrored in the world's x = 0 plane, seen from the z axis under a light along -z,
    # is the image mirrored left to right: its front faces, now clockwise, are still front.
    lights = [DirectionalLight((0, 0, -1)), AmbientLight(intensity=0.1)]
    turn = T.rotate(35, (1, 2, 0.5))
    plain = parvo.render(Scene([Object(cube(1), transform=turn)], lights, CAM, SKY), W, H)
    mirrored = parvo.render(Scene([Object(cube(1), transform=T.scale(-1, 1, 1) @ turn)],
                                  lights, CAM, SKY), W, H)
    assert covered(plain).sum() > 100
    assert (covered(mirrored) != covered(plain)[:, ::-1]).sum() <= 2
    diff = np.abs(mirrored.array.astype(int) - plain.array[:, ::-1].astype(int))
    assert np.median(diff[covered(plain)[:, ::-1]]) <= 1


def test_outlines_are_drawn_over_the_objects():
    def render(outline):
        return parvo.render(Scene([ball(material=Toon(base_color=(1, 1, 1)), outline=outline)],
                                  camera=CAM, background=SKY), W, H)
    red = render(dict(width=2, color=(1, 0, 0)))
    plain = render(None)
    is_red = np.all(red.array[..., :3] == [255, 0, 0], axis=-1)
    assert is_red.sum() > 50 and not np.all(plain.array[..., :3] == [255, 0, 0], axis=-1).any()
    assert red.outline_stats[0].silhouettes > 0 and plain.outline_stats == [None]
    # A ring around the ball: the outline surrounds the unoutlined ball's pixels.
    x, y = centroid(is_red)
    assert abs(x - W / 2) < 1 and abs(y - H / 2) < 1


def test_supersampling_antialiases():
    scene = Scene([ball()], camera=CAM, background=SKY)
    sharp = parvo.render(scene, W, H)
    smooth = parvo.render(scene, W, H, supersample=3)
    assert smooth.shape == sharp.shape
    grey = lambda img: img.array[..., 0].astype(int)  # noqa: E731
    # Edge pixels between the background (51) and white (255) appear only when supersampled.
    between = lambda img: ((grey(img) > 60) & (grey(img) < 245)).sum()  # noqa: E731
    assert between(sharp) == 0 and between(smooth) > 20
    with pytest.raises(ShapeError, match="supersample"):
        parvo.render(scene, W, H, supersample=0)


def test_render_rejects_bad_arguments_before_drawing():
    with pytest.raises(ShapeError, match="scene must be a parvo.Scene"):
        parvo.render([ball()], W, H)
    with pytest.raises(ShapeError, match="width"):
        parvo.render(Scene(), 0, H)
    with pytest.raises(ShapeError, match="camera must be a parvo.Camera"):
        parvo.render(Scene(), W, H, camera="front")


# --- PNG, files, notebooks ------------------------------------------------------------------


def test_repr_png_is_a_valid_png_of_the_image():
    image = parvo.render(Scene([ball((0.5, 0.2, 0))], camera=CAM, background=SKY), W, H)
    data = image._repr_png_()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    decoded = np.asarray(PILImage.open(io.BytesIO(data)))
    np.testing.assert_array_equal(decoded, image.array)
    assert repr(image) == f"Image({W}x{H}, RGBA uint8)"


def test_image_saves(tmp_path):
    image = parvo.render(Scene([ball()], camera=CAM, background=SKY), W, H)
    png = image.save(tmp_path / "out.png")
    np.testing.assert_array_equal(np.asarray(PILImage.open(png)), image.array)
    jpg = image.save(tmp_path / "out.jpg")   # no alpha in JPEG: saved as RGB
    assert PILImage.open(jpg).mode == "RGB"


def test_demo_is_an_image_the_cli_can_save():
    from parvo.demo import demo_scene, render_demo

    image = render_demo(80, 60)
    assert isinstance(image, parvo.Image) and image.to_array().shape == (60, 80, 4)
    assert (image.width, image.height) == (80, 60)
    names = [obj.name for obj in demo_scene().objects]
    assert names == ["floor", "gouraud sphere", "phong sphere", "toon teapot"]
    shading = {obj.name: obj.shading for obj in demo_scene().objects}
    assert shading["gouraud sphere"] == "gouraud" and shading["phong sphere"] == "phong"
    with pytest.raises(StateError):
        Object(cube(), Toon(), shading="gouraud")
