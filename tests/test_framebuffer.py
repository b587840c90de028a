"""Tests of parvo.Framebuffer: clearing, readback (uint8 rounding, float32, orientation), the
depth buffer's orientation, PNG round trips and size checks."""

import io

import numpy as np
import pytest
from PIL import Image

import parvo
from parvo import pipeline
from parvo.framebuffer import MAX_SIZE, pixel_buffer


def bottom_half_quad(z=0.0):
    """Two triangles over the lower half of NDC (window rows 0 .. H/2 - 1)."""
    p = np.array([[-1, -1], [1, -1], [1, 0], [-1, -1], [1, 0], [-1, 0]], np.float32)
    return np.concatenate([p, np.full((6, 1), z, np.float32), np.ones((6, 1), np.float32)], 1)


def solid(color):
    c = np.asarray(color, np.float32)
    return parvo.Program(lambda v, u: {"gl_Position": v.p},
                         lambda f, u: np.broadcast_to(c, (len(f), 4)).copy())


# --- construction ---------------------------------------------------------------------------

def test_new_framebuffer_shapes_and_defaults():
    fb = parvo.Framebuffer(5, 3)
    assert fb.size == (5, 3) and fb.width == 5 and fb.height == 3
    assert fb.color.shape == (3, 5, 4) and fb.color.dtype == np.float32
    assert fb.depth.shape == (3, 5) and fb.depth.dtype == np.float32
    assert (fb.color == 0).all() and (fb.depth == 1).all()
    assert repr(fb) == "Framebuffer(5, 3)"


@pytest.mark.parametrize("shape, dtype, fill", [((3, 5, 4), np.float32, 0.25),
                                               ((7, 9), np.int32, None), ((1, 1), np.float32, 1.0)])
def test_pixel_buffers_start_on_a_cache_line(shape, dtype, fill):
    for _ in range(4):  # whatever the allocator gives
        a = pixel_buffer(shape, dtype, fill)
        assert a.ctypes.data % 64 == 0
        assert a.shape == shape and a.dtype == dtype and a.flags.c_contiguous and a.flags.writeable
        if fill is not None:
            assert np.all(a == fill)
        a[...] = 3  # its own memory: writable to the end
        assert np.all(a == 3)


def test_a_framebuffers_buffers_start_on_cache_lines():
    # A tile's 64-pixel rows are then whole lines: threads never write one line.
    fb = parvo.Framebuffer(100, 37)
    assert fb.color.ctypes.data % 64 == 0 and fb.depth.ctypes.data % 64 == 0


@pytest.mark.parametrize("width, height", [(1, 1), (MAX_SIZE, 1), (1, MAX_SIZE),
                                           (np.int32(4), np.int64(2))])
def test_accepted_sizes(width, height):
    fb = parvo.Framebuffer(width, height)
    assert fb.size == (int(width), int(height))
    assert isinstance(fb.width, int) and isinstance(fb.height, int)


@pytest.mark.parametrize("width, height, bad", [
    (0, 4, "width"), (4, 0, "height"), (-3, 4, "width"), (4, -1, "height"),
    (10**9, 4, "width"), (4, MAX_SIZE + 1, "height"),
])
def test_sizes_out_of_range(width, height, bad):
    with pytest.raises(parvo.ShapeError) as info:
        parvo.Framebuffer(width, height)
    msg = str(info.value)
    assert bad in msg and "between 1 and 16384" in msg
    assert isinstance(info.value, ValueError) and isinstance(info.value, parvo.ParvoError)


@pytest.mark.parametrize("width, height, bad", [
    (1e9, 4, "width"), (2.5, 4, "width"), (4.0, 4, "width"), (4, "8", "height"),
    (True, 4, "width"), (4, None, "height"), (np.float32(3), 3, "width"),
])
def test_sizes_not_integers(width, height, bad):
    with pytest.raises(parvo.ShapeError, match=f"{bad} must be an integer"):
        parvo.Framebuffer(width, height)


# --- clear --------------------------------------------------------------------------------------

def test_clear_sets_colour_and_depth_and_returns_self():
    fb = parvo.Framebuffer(4, 3)
    assert fb.clear((0.1, 0.2, 0.3, 0.4), 0.25) is fb
    np.testing.assert_array_equal(fb.color, np.broadcast_to(np.float32([0.1, 0.2, 0.3, 0.4]),
                                                            (3, 4, 4)))
    assert (fb.depth == 0.25).all()


def test_clear_defaults_rgb_clamping_and_none():
    fb = parvo.Framebuffer(4, 3).clear((0.5, 0.5, 0.5, 0.5), 0.5)
    fb.clear()
    assert (fb.color == (0, 0, 0, 1)).all() and (fb.depth == 1).all()
    fb.clear((0.25, 0.5, 0.75))  # alpha defaults to 1
    assert (fb.color == (0.25, 0.5, 0.75, 1)).all()
    fb.clear((-1, 2, 0.5, 7), depth=3)  # clamped to [0, 1], as glClearColor / glClearDepth
    assert (fb.color == (0, 1, 0.5, 1)).all() and (fb.depth == 1).all()
    fb.clear(depth=-2)
    assert (fb.depth == 0).all()
    fb.clear(None, 0.5)
    assert (fb.color == (0, 0, 0, 1)).all() and (fb.depth == 0.5).all()
    fb.clear((1, 1, 1, 1), None)
    assert (fb.color == 1).all() and (fb.depth == 0.5).all()


@pytest.mark.parametrize("color", [(1, 2), (1, 2, 3, 4, 5), (np.nan, 0, 0, 1), (np.inf, 0, 0)])
def test_clear_rejects_bad_colours(color):
    fb = parvo.Framebuffer(2, 2)
    with pytest.raises(parvo.ShapeError, match="clear color must be 3 or 4 finite numbers"):
        fb.clear(color)
    assert (fb.color == 0).all()


@pytest.mark.parametrize("depth", [np.nan, np.inf])
def test_clear_rejects_bad_depth(depth):
    with pytest.raises(parvo.ShapeError, match="clear depth must be a finite number"):
        parvo.Framebuffer(2, 2).clear(depth=depth)


def test_a_clear_is_kept_until_read_and_a_later_clear_replaces_it():
    fb = parvo.Framebuffer(3, 2)
    fb.clear((1, 0, 0, 1), 0.3).clear((0, 1, 0), None)
    assert (fb.color == (0, 1, 0, 1)).all() and (fb.depth == np.float32(0.3)).all()
    fb.color[0, 0] = 0.5  # writes through what it reads
    fb.clear(None, 0.9)
    assert (fb.color[0, 0] == 0.5).all() and (fb.color[1] == (0, 1, 0, 1)).all()
    fb.depth = 0.25  # assigning writes every pixel, replacing a clear
    fb.clear((0, 0, 1, 1), None)
    fb.color = (0.5, 0.5, 0.5, 1.0)
    assert (fb.color == (0.5, 0.5, 0.5, 1)).all() and (fb.depth == 0.25).all()


def test_a_bad_depth_leaves_the_colour_clear_undone():
    fb = parvo.Framebuffer(2, 2).clear((0.5, 0.5, 0.5, 0.5))
    with pytest.raises(parvo.ShapeError, match="clear depth"):
        fb.clear((1, 1, 1, 1), np.nan)
    assert (fb.color == 0.5).all() and (fb.depth == 1).all()


def _scene_draws():
    """Draws of built-in programs (compiled stages) and a NumPy shader over part of the
    window, each with the state it is drawn with."""
    from parvo import transforms as T
    from parvo.scene import uv_sphere
    from parvo.shading import AmbientLight, Material, PointLight, programs, uniforms

    view = T.look_at((0.0, 0.5, 3.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    u = uniforms(view, T.perspective(50.0, 1.4, 0.1, 10.0), T.identity(),
                 [PointLight(position=(2.0, 3.0, 4.0)), AmbientLight(intensity=0.2)],
                 Material(base_color=(0.8, 0.3, 0.2)))
    mesh = uv_sphere(16, 8)
    plain = parvo.Program(programs.phong.vertex, programs.phong.fragment,
                          programs.phong.qualifiers)
    return [(programs.phong, mesh, u, dict(depth_test="less", cull_face="back")),
            (programs.toon, mesh, u, dict(depth_test="less", color_mask=(True, False, True,
                                                                          False))),
            (programs.unlit, mesh, u, dict(depth_test=None)),
            (plain, mesh, u, dict(depth_test="greater", cull_face="front"))]


@pytest.mark.parametrize("draw", range(4), ids=["phong", "toon, colour mask", "unlit, no depth",
                                                "numpy shader"])
def test_a_draw_after_a_clear_gives_the_same_buffers_as_after_it_was_written(draw):
    # The first draw after a clear writes the clear as it goes (depth by tiles; colour where a
    # compiled stage covers nothing): the same pixels as a clear written before it.
    program, mesh, u, state = _scene_draws()[draw]
    out = []
    for read_first in (True, False):
        fb = parvo.Framebuffer(70, 50).clear((0.1, 0.2, 0.3, 0.4), 0.2 if draw == 3 else 0.99)
        if read_first:
            fb.color, fb.depth
        stats = parvo.draw(fb, program, mesh.attributes, mesh.indices, u, **state)
        assert 0 < stats.fragments < 70 * 50
        out.append((fb.color.copy(), fb.depth.copy()))
    np.testing.assert_array_equal(out[0][0], out[1][0])
    np.testing.assert_array_equal(out[0][1], out[1][1])
    assert (out[1][0][0, 0] == np.float32([0.1, 0.2, 0.3, 0.4])).all()


def test_the_clear_is_written_by_a_compiled_stage_that_writes_every_channel():
    program, mesh, u, state = _scene_draws()[0]
    fb = parvo.Framebuffer(40, 30).clear((0.1, 0.2, 0.3, 0.4), 0.99)
    stats = parvo.draw(fb, program, mesh.attributes, mesh.indices, u, **state)
    assert fb._clear_depth is None  # written by the depth test, tile by tile
    stats.fragments  # the stage's shading, which waits, is done
    assert fb._clear_color is None  # nothing left to write
    assert (fb._color[0, 0] == np.float32([0.1, 0.2, 0.3, 0.4])).all()


def test_a_failing_shader_after_a_clear_leaves_the_clear():
    def broken(f, u):
        raise RuntimeError("shader bug")

    program = parvo.Program(lambda v, u: {"gl_Position": v.p}, broken)
    fb = parvo.Framebuffer(8, 6).clear((0.1, 0.2, 0.3, 0.4), 0.5)
    with pytest.raises(RuntimeError, match="shader bug"):
        parvo.draw(fb, program, {"p": bottom_half_quad(-0.5)}, depth_test="less")
    assert (fb.color == np.float32([0.1, 0.2, 0.3, 0.4])).all() and (fb.depth == 0.5).all()


def test_a_shader_failing_after_writing_leaves_the_clear():
    # The first chunk is written before the second raises.
    calls = []

    def fails_later(f, u):
        calls.append(len(f))
        if len(calls) == 2:
            raise RuntimeError("second chunk")
        return np.ones((len(f), 4), np.float32)

    full = np.array([[-1, -1, -0.5, 1], [3, -1, -0.5, 1], [-1, 3, -0.5, 1]], np.float32)
    program = parvo.Program(lambda v, u: {"gl_Position": v.p}, fails_later)
    rows = 8 * pipeline.CHUNK_QUADS // 256 + 8  # quads for more than two chunks
    fb = parvo.Framebuffer(256, rows).clear((0.1, 0.2, 0.3, 0.4), 0.5)
    threads = parvo.get_num_threads()
    parvo.set_num_threads(1)  # chunks in order
    try:
        with pytest.raises(RuntimeError, match="second chunk"):
            parvo.draw(fb, program, {"p": full}, depth_test="less")
    finally:
        parvo.set_num_threads(threads)
    assert len(calls) == 2
    assert (fb.color == np.float32([0.1, 0.2, 0.3, 0.4])).all() and (fb.depth == 0.5).all()


def test_a_discarding_shader_after_a_clear_gives_the_same_buffers():
    def holes(f, u):
        x = f.frag_coord[:, 0].astype(int)
        f.discard(x % 3 == 0)
        return np.broadcast_to(np.float32([0.9, 0.5, 0.1, 1.0]), (len(f), 4)).copy()

    program = parvo.Program(lambda v, u: {"gl_Position": v.p}, holes)
    out = []
    for read_first in (True, False):
        fb = parvo.Framebuffer(40, 30).clear((0.1, 0.2, 0.3, 0.4), 0.5)
        if read_first:
            fb.color, fb.depth
        stats = parvo.draw(fb, program, {"p": bottom_half_quad(-0.5)}, depth_test="less")
        assert stats.path == "ordered" and stats.discarded > 0
        out.append((fb.color.copy(), fb.depth.copy()))
    np.testing.assert_array_equal(out[0][0], out[1][0])
    np.testing.assert_array_equal(out[0][1], out[1][1])


# --- readback -----------------------------------------------------------------------------------

def test_to_array_rounds_to_nearest_uint8():
    fb = parvo.Framebuffer(256, 1)
    levels = np.arange(256) / 255.0
    fb.color[0, :, 0] = levels  # exact levels
    fb.color[0, :, 1] = np.clip(levels + 0.49 / 255, 0, 1)  # just below half a step up
    fb.color[0, :, 2] = np.clip(levels - 0.49 / 255, 0, 1)  # just below half a step down
    fb.color[0, :, 3] = np.clip(levels + 0.51 / 255, 0, 1)  # just past half a step up
    img = fb.to_array()
    assert img.dtype == np.uint8 and img.shape == (1, 256, 4)
    np.testing.assert_array_equal(img[0, :, 0], np.arange(256))
    np.testing.assert_array_equal(img[0, :, 1], np.arange(256))
    np.testing.assert_array_equal(img[0, :, 2], np.arange(256))
    np.testing.assert_array_equal(img[0, :, 3], np.minimum(np.arange(256) + 1, 255))
    assert parvo.Framebuffer(1, 1).clear((0.5, 0.2, 0.6, 1.0)).to_array()[0, 0].tolist() == \
        [128, 51, 153, 255]


def test_to_array_is_top_row_first():
    fb = parvo.Framebuffer(3, 4).clear((0, 0, 0, 1))
    fb.color[0] = (1, 0, 0, 1)  # window row 0: the bottom
    fb.color[3, 2] = (0, 1, 0, 1)  # top-right
    img = fb.to_array()
    assert (img[3] == [255, 0, 0, 255]).all()  # bottom row last
    assert (img[:3, :, 0] == 0).all()
    assert img[0, 2].tolist() == [0, 255, 0, 255]
    f = fb.to_array("float32")
    assert f.dtype == np.float32 and f.shape == (4, 3, 4)
    np.testing.assert_array_equal(f, fb.color[::-1])
    f[...] = 0.5  # a copy: the framebuffer is unchanged
    assert fb.color[0, 0, 0] == 1
    np.testing.assert_array_equal(fb.to_array(np.float32), fb.color[::-1])
    np.testing.assert_array_equal(fb.to_array(np.uint8), img)


def test_drawn_image_orientation():
    # A quad over the lower half of NDC lands in the bottom rows of the image.
    fb = parvo.Framebuffer(8, 6).clear((0, 0, 0, 1))
    parvo.draw(fb, solid((1, 1, 1, 1)), {"p": bottom_half_quad(-0.5)}, depth_test="less")
    img = fb.to_array()
    assert (img[3:] == 255).all() and (img[:3, :, :3] == 0).all()
    d = fb.depth_array()
    assert d.shape == (6, 8) and d.dtype == np.float32
    assert (d[3:] == 0.25).all() and (d[:3] == 1).all()
    np.testing.assert_array_equal(d, fb.depth[::-1])
    d[...] = 0  # a copy
    assert (fb.depth[0] == 0.25).all()


def test_to_array_rejects_other_dtypes():
    with pytest.raises(parvo.ShapeError, match="'uint8' or 'float32'"):
        parvo.Framebuffer(2, 2).to_array("float64")


def test_float32_readback_keeps_full_precision():
    fb = parvo.Framebuffer(2, 1)
    fb.color[0, 0] = (1 / 3, 1e-4, 0.999, 0.5)
    np.testing.assert_array_equal(fb.to_array("float32")[0, 0], np.float32([1 / 3, 1e-4, 0.999,
                                                                            0.5]))


# --- PNG ------------------------------------------------------------------------------------------

def test_save_png_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    fb = parvo.Framebuffer(7, 5)
    fb.color[...] = rng.integers(0, 256, (5, 7, 4)) / 255.0
    path = fb.save(tmp_path / "out.png")
    assert path == tmp_path / "out.png"
    with Image.open(path) as im:
        assert im.mode == "RGBA" and im.size == (7, 5)
        back = np.array(im)
    np.testing.assert_array_equal(back, fb.to_array())
    # The colours were exact 8-bit levels, so nothing was lost; window rows are reversed.
    np.testing.assert_array_equal(back[::-1], np.rint(fb.color * 255))


def test_save_drawn_frame_keeps_orientation(tmp_path):
    fb = parvo.Framebuffer(4, 4).clear((0, 0, 0, 1))
    parvo.draw(fb, solid((1, 0, 0, 1)), {"p": bottom_half_quad()})
    fb.save(str(tmp_path / "f.png"))
    back = np.array(Image.open(tmp_path / "f.png"))
    assert (back[2:, :, 0] == 255).all() and (back[:2, :, 0] == 0).all()


def test_repr_png_is_a_png():
    fb = parvo.Framebuffer(3, 2).clear((0.2, 0.4, 0.6, 0.8))
    data = fb._repr_png_()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    np.testing.assert_array_equal(np.array(Image.open(io.BytesIO(data))), fb.to_array())


# --- resolve (box-filter downsampling) ------------------------------------------------------------

def test_resolve_averages_blocks_and_keeps_orientation():
    fb = parvo.Framebuffer(4, 6)
    fb.color[...] = np.arange(6 * 4 * 4, dtype=np.float32).reshape(6, 4, 4) / 96
    fb.depth[...] = np.arange(24, dtype=np.float32).reshape(6, 4) / 24
    small = fb.resolve(2)
    assert small.size == (2, 3)
    # Window row 0 of the result is the mean of window rows 0 and 1, columns 0 and 1.
    np.testing.assert_allclose(small.color[0, 0], fb.color[0:2, 0:2].mean(axis=(0, 1)),
                               rtol=1e-6)
    np.testing.assert_allclose(small.color[2, 1], fb.color[4:6, 2:4].mean(axis=(0, 1)),
                               rtol=1e-6)
    np.testing.assert_allclose(small.depth[1, 0], fb.depth[2:4, 0:2].mean(), rtol=1e-6)
    np.testing.assert_array_equal(fb.resolve(1).color, fb.color)


@pytest.mark.parametrize("factor, match", [(0, "positive integer"), (2.0, "positive integer"),
                                           (True, "positive integer"), (4, "must divide")])
def test_resolve_rejects_bad_factors(factor, match):
    with pytest.raises(parvo.ShapeError, match=match):
        parvo.Framebuffer(4, 6).resolve(factor)
