"""Draws whose shading waits (Framebuffer.defer): the same images as draws shaded at once,
and no fragment shaded that a later draw covers."""

import gc
import numpy as np
import pytest

import parvo
from parvo import rasterization
from parvo import transforms as T
from parvo.scene import plane, torus, uv_sphere
from parvo.shading import AmbientLight, Material, PointLight, programs, uniforms

LIGHTS = [PointLight(position=(3.0, 5.0, 4.0)), AmbientLight(intensity=0.15)]


def _texture():
    rng = np.random.default_rng(5)
    return parvo.Texture(rng.integers(0, 256, (32, 64, 4), dtype=np.uint8), mipmaps=True,
                         min_filter="linear_mipmap_linear")


def _scene(material):
    """A floor, then a sphere and a torus in front of it: each later draw covers part of the
    ones before it."""
    floor = plane(size=14.0)
    floor.uvs = floor.uvs * 6
    other = Material(base_color=(0.2, 0.6, 0.3), specular=0.8, shininess=12.0)
    return [(floor, T.identity(), material),
            (uv_sphere(20, 10), T.translate(-0.6, 0.8, 0.0), material),
            (torus(0.5, 0.2, 24, 12), T.translate(0.9, 0.6, 0.3) @ T.rotate_x(60.0), other)]


def _render(programs_, material, at_once=False, size=(80, 60), options=()):
    """The scene drawn with programs_[i] for draw i; ``at_once``: each draw's counts read as
    soon as it returns, which shades it then. Returns (framebuffer, stats)."""
    view = T.look_at((0.3, 1.4, 3.5), (0.0, 0.5, 0.0), (0.0, 1.0, 0.0))
    proj = T.perspective(55.0, size[0] / size[1], 0.1, 30.0)
    fb = parvo.Framebuffer(*size).clear(color=(0.1, 0.2, 0.3, 0.5))
    stats = []
    for (mesh, model, mat), program, opts in zip(_scene(material), programs_,
                                                 options or [{}] * 3):
        u = uniforms(view, proj, model, LIGHTS, mat)
        stats.append(parvo.draw(fb, program, mesh.attributes, mesh.indices, u,
                                depth_test="less", cull_face="back", **opts))
        if at_once:
            stats[-1].fragments
    return fb, stats


def _plain(program):
    """The program without its compiled stage: its NumPy shaders, which do not wait."""
    return parvo.Program(program.vertex, program.fragment, program.qualifiers)


@pytest.mark.parametrize("program", [programs.phong, programs.gouraud, programs.faceted,
                                     programs.toon, programs.gooch, programs.unlit])
@pytest.mark.parametrize("textured", [False, True])
def test_waiting_draws_give_the_image_of_draws_shaded_at_once(program, textured):
    material = Material(base_color=_texture() if textured else (0.8, 0.5, 0.3, 0.9))
    waited, _ = _render([program] * 3, material)
    at_once, _ = _render([program] * 3, material, at_once=True)
    assert waited.color.tobytes() == at_once.color.tobytes()
    assert waited.depth.tobytes() == at_once.depth.tobytes()


def test_a_fragment_that_a_later_draw_covers_is_not_shaded():
    material = Material(base_color=_texture())
    waited, w = _render([programs.phong] * 3, material)
    at_once, a = _render([programs.phong] * 3, material, at_once=True)
    # Each pixel drawn (depth below the clear's 1.0) was shaded once, by the draw seen there;
    # shaded at once, the floor's pixels behind the sphere and the torus were shaded too.
    drawn = int((waited.depth < 1.0).sum())
    assert sum(s.fragments for s in w) == drawn
    assert sum(s.fragments for s in a) > drawn
    assert w[0].fragments < a[0].fragments and w[1].fragments <= a[1].fragments
    assert w[2].fragments == a[2].fragments  # no draw after it
    assert all(s.path == "visibility" for s in w)


@pytest.mark.parametrize("case", ["numpy shader", "blending", "colour mask"])
def test_a_draw_that_cannot_wait_shades_the_waiting_draws_first(case):
    # The middle draw cannot wait: its NumPy shaders run at once, a blend reads the colours,
    # a colour mask keeps the channels of the pixels under it.
    material = Material(base_color=_texture())
    middle = {"numpy shader": (_plain(programs.phong), {}),
              "blending": (programs.phong, {"blend": "alpha"}),
              "colour mask": (programs.phong, {"color_mask": (True, False, True, True)})}[case]
    progs = [programs.phong, middle[0], programs.phong]
    options = [{}, middle[1], {}]
    waited, _ = _render(progs, material, options=options)
    at_once, _ = _render(progs, material, options=options, at_once=True)
    assert waited.color.tobytes() == at_once.color.tobytes()


def test_reading_or_clearing_the_colours_shades_the_waiting_draws():
    material = Material(base_color=(0.8, 0.5, 0.3, 1.0))
    fb, stats = _render([programs.phong] * 3, material)
    assert fb._waiting  # the three wait
    image = fb.to_array()
    assert not fb._waiting
    assert (image != image[0, 0]).any()
    # A clear after a draw that waits: the draw is shaded first (its count is what it shaded),
    # then cleared over.
    fb, stats = _render([programs.phong] * 3, material)
    fb.clear(color=(1.0, 0.0, 0.0, 1.0))
    assert not fb._waiting and stats[0].fragments > 0
    assert (fb.to_array() == [255, 0, 0, 255]).all()


@pytest.mark.parametrize("size", [(80, 60), (81, 61), (37, 130)])
@pytest.mark.parametrize("threads", [1, 2])
def test_the_last_waiting_draw_writes_the_8_bit_image_as_it_shades(size, threads, monkeypatch):
    # to_array with draws waiting: the last one writes the 8-bit image row by row as it
    # shades, and no pass over the colour buffer is made. The same image as that pass gives
    # (odd sizes: a last row of 2x2 blocks with one row of pixels), on any thread count.
    from parvo._kernels import ops

    passes = []
    convert = ops.to_unorm8
    monkeypatch.setattr(ops, "to_unorm8", lambda *a: passes.append(a) or convert(*a))
    material = Material(base_color=_texture())
    before = parvo.get_num_threads()
    parvo.set_num_threads(threads)
    try:
        fb, _ = _render([programs.phong, programs.toon, programs.phong], material, size=size)
        assert len(fb._waiting) == 3
        image = fb.to_array()
    finally:
        parvo.set_num_threads(before)
    assert not passes and not fb._waiting
    expected = np.empty_like(image)
    convert(0, 1, fb.color, expected)
    assert image.shape == (size[1], size[0], 4)
    assert image.tobytes() == expected.tobytes()
    # Nothing waiting: the pass over the colour buffer, the same image.
    assert fb.to_array().tobytes() == expected.tobytes() and passes


def test_each_frame_reuses_the_setup_arrays_of_the_draws_that_waited():
    # The waiting draws keep their setup until they are shaded; the next frame's draws take
    # the same sets, rather than fresh memory.
    # (Sets still held by earlier tests' draws, whose framebuffers live on, stay busy.)
    material = Material(base_color=(0.8, 0.5, 0.3, 1.0))
    gc.collect()
    held = {id(s) for s in rasterization._Spare._local.__dict__.get("kept", []) if s.busy}
    _render([programs.phong] * 3, material)[0].to_array()
    gc.collect()
    kept = list(rasterization._Spare._local.kept)
    _render([programs.phong] * 3, material)[0].to_array()
    gc.collect()
    assert rasterization._Spare._local.kept == kept
    assert len(kept) <= rasterization._Spare.KEPT
    assert not any(s.busy for s in kept if id(s) not in held)
    assert len(held) < len(kept)  # this test's frames used sets of their own


def test_a_uniform_array_changed_after_a_draw_does_not_change_it():
    # As in GL, a draw keeps the uniforms it was given, though its shading waits.
    view = T.look_at((0.3, 1.4, 3.5), (0.0, 0.5, 0.0), (0.0, 1.0, 0.0))
    proj = T.perspective(55.0, 4 / 3, 0.1, 30.0)
    mesh = uv_sphere(20, 10)
    material = Material(base_color=_texture(), specular=(0.5, 0.4, 0.3))
    images = []
    for at_once in (True, False):
        fb = parvo.Framebuffer(80, 60).clear(color=(0.1, 0.2, 0.3, 1.0))
        u = uniforms(view, proj, T.identity(), LIGHTS, material)
        stats = parvo.draw(fb, programs.phong, mesh.attributes, mesh.indices, u,
                           depth_test="less")
        if at_once:
            stats.fragments
        u["lights"].position[...] = -7.0  # the same EyeLights, changed in place
        u["lights"].color[...] = 0.0
        images.append(fb.to_array())
    assert (images[0] == images[1]).all()
    assert len(np.unique(images[0].reshape(-1, 4), axis=0)) > 100


def test_a_stage_that_cannot_wait_is_called_during_its_draw():
    # A program's own compiled stage, a plain function (no frozen()): called as the draw runs,
    # after the draws that wait are shaded.
    calls = []

    def hook(u, layout):
        stage = programs.phong.compiled(u, layout)

        def shade(framebuffer, vis, setup, clipped, state):
            calls.append(len(framebuffer._waiting))
            return stage(framebuffer, vis, setup, clipped, state)

        return shade

    own = parvo.Program(programs.phong.vertex, programs.phong.fragment,
                        programs.phong.qualifiers, compiled=hook)
    material = Material(base_color=_texture())
    progs = [programs.phong, own, programs.phong]
    waited, stats = _render(progs, material)
    assert calls == [0]  # during the second draw, with the first already shaded
    assert stats[1].fragments > 0
    at_once, _ = _render(progs, material, at_once=True)
    assert waited.color.tobytes() == at_once.color.tobytes()


def test_at_most_waiting_draws_wait():
    # Past WAITING_DRAWS, a draw shades those that wait first: their arrays are not kept
    # without bound. The image is still the same.
    from parvo import framebuffer

    view = T.look_at((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    proj = T.perspective(50.0, 1.0, 0.1, 30.0)
    mesh = uv_sphere(8, 4)
    material = Material(base_color=(0.8, 0.5, 0.3, 1.0))
    images, most = [], 0
    for at_once in (True, False):
        fb = parvo.Framebuffer(48, 48).clear(color=(0.1, 0.2, 0.3, 1.0))
        for k in range(framebuffer.WAITING_DRAWS + 6):
            u = uniforms(view, proj, T.translate(0.02 * k - 0.7, 0.0, -0.01 * k), LIGHTS,
                         material)
            stats = parvo.draw(fb, programs.phong, mesh.attributes, mesh.indices, u,
                               depth_test="less")
            most = max(most, len(fb._waiting))
            if at_once:
                stats.fragments
        images.append(fb.to_array())
    assert most == framebuffer.WAITING_DRAWS
    assert (images[0] == images[1]).all()


@pytest.mark.parametrize("state", [dict(depth_test=None), dict(depth_test="lequal"),
                                   dict(depth_test="greater"), dict(depth_mask=False),
                                   dict(viewport=(10, 5, 50, 40)), dict(cull_face=None)])
def test_waiting_draws_under_other_states_give_the_same_image(state):
    material = Material(base_color=_texture())
    options = [dict(state, cull_face=state.get("cull_face", "back"))] * 3
    progs = [programs.phong, programs.gouraud, programs.phong]
    view = T.look_at((0.3, 1.4, 3.5), (0.0, 0.5, 0.0), (0.0, 1.0, 0.0))
    proj = T.perspective(55.0, 80 / 60, 0.1, 30.0)
    images = []
    for at_once in (True, False):
        fb = parvo.Framebuffer(80, 60).clear(color=(0.1, 0.2, 0.3, 0.5), depth=0.0
                                             if state.get("depth_test") == "greater" else 1.0)
        for (mesh, model, mat), program, opts in zip(_scene(material), progs, options):
            u = uniforms(view, proj, model, LIGHTS, mat)
            opts = dict(opts)
            opts.setdefault("depth_test", "less")
            stats = parvo.draw(fb, program, mesh.attributes, mesh.indices, u, **opts)
            if at_once:
                stats.fragments
        images.append((fb.color.copy(), fb.depth.copy()))
    assert images[0][0].tobytes() == images[1][0].tobytes()
    assert images[0][1].tobytes() == images[1][1].tobytes()
    assert len(np.unique(images[0][0].reshape(-1, 4), axis=0)) > 50


def test_draws_into_two_framebuffers_wait_apart():
    material = Material(base_color=_texture())
    a, stats_a = _render([programs.phong] * 3, material)
    b, stats_b = _render([programs.toon] * 3, material)
    assert a._waiting and b._waiting
    first = b.to_array()
    assert a._waiting and not b._waiting  # reading one shades only its own draws
    at_once_a, _ = _render([programs.phong] * 3, material, at_once=True)
    at_once_b, _ = _render([programs.toon] * 3, material, at_once=True)
    assert (a.to_array() == at_once_a.to_array()).all()
    assert (first == at_once_b.to_array()).all()


def test_waiting_draws_give_the_same_image_on_any_thread_count():
    material = Material(base_color=_texture())
    threads = parvo.get_num_threads()
    images = []
    try:
        for n in (1, 2):
            parvo.set_num_threads(min(n, threads))
            images.append(_render([programs.phong] * 3, material)[0].to_array())
    finally:
        parvo.set_num_threads(threads)
    assert (images[0] == images[1]).all()
