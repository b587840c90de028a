"""Bad input to ``parvo.draw`` and its objects: every error is a ``parvo.ParvoError`` (and a
``ValueError`` where it fits) whose message names the argument and what is accepted, and a
draw that raises leaves the framebuffer exactly as it was.

Non-finite positions are not errors: GL leaves such primitives undefined; parvo drops them
and counts them in ``stats.nonfinite``.
"""

import numpy as np
import pytest

import parvo
from parvo.errors import ShaderError, ShapeError, StateError

# A full-screen triangle pair in front of the cleared depth: any draw that got through would
# change both colour and depth.
P = np.array([[-1, -1, -0.5, 1], [3, -1, -0.5, 1], [-1, 3, -0.5, 1]], np.float32)
C = np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]], np.float32)


def vs(v, u):
    return {"gl_Position": v.p, "c": v.c}


def fs(f, u):
    return f.c


GOOD = parvo.Program(vs, fs)


def fresh():
    return parvo.Framebuffer(8, 8).clear((0.1, 0.2, 0.3, 0.4), 0.7)


def expect_error(error, fragments, program=GOOD, attributes=None, indices=None, fb=None,
                 **state):
    """Draw with one bad piece; check the class, the message and the untouched framebuffer."""
    fb = fresh() if fb is None else fb
    before = fb.color.copy(), fb.depth.copy()
    attributes = {"p": P, "c": C} if attributes is None else attributes
    state.setdefault("depth_test", "less")
    with pytest.raises(error) as info:
        parvo.draw(fb, program, attributes, indices, **state)
    assert isinstance(info.value, parvo.ParvoError)
    msg = str(info.value)
    for frag in fragments:
        assert frag in msg, (frag, msg)
    np.testing.assert_array_equal(fb.color, before[0])
    np.testing.assert_array_equal(fb.depth, before[1])
    return msg


def test_the_good_draw_draws():
    # The baseline every error case below is a variation of.
    fb = fresh()
    stats = parvo.draw(fb, GOOD, {"p": P, "c": C}, depth_test="less")
    assert stats.fragments == 64 and (fb.depth == 0.25).all()


def test_error_classes():
    for cls in (ShapeError, StateError, ShaderError):
        assert issubclass(cls, parvo.ParvoError) and issubclass(cls, ValueError)
    assert parvo.ShapeError is ShapeError and parvo.StateError is StateError


# --- attributes -------------------------------------------------------------------------------

@pytest.mark.parametrize("attributes, fragments", [
    ({}, ["attributes must be a non-empty dict", "(N,) or (N, k)"]),
    ([P], ["attributes must be a non-empty dict", "list"]),
    ({"p": P[:, :, None], "c": C}, ["attribute 'p'", "(N,) or (N, k)", "(3, 4, 1)"]),
    ({"p": np.float32(1), "c": C}, ["attribute 'p'", "(N,) or (N, k)", "shape ()"]),
    ({"p": P.astype(str), "c": C}, ["attribute 'p'", "numeric", "dtype <U"]),
    ({"p": P.astype(complex), "c": C}, ["attribute 'p'", "numeric", "complex128"]),
    ({"p": P, "c": np.array([None] * 3)}, ["attribute 'c'", "numeric", "object"]),
    ({"p": [[0, 0, 0, 1], [1, 0, 0]], "c": C}, ["attribute 'p'", "(N,) or (N, k)", "ragged"]),
    ({"p": P, "c": np.concatenate([C, C[:1]])},
     ["attribute 'c' has 4 rows", "earlier attribute has 3", "one row per vertex"]),
])
def test_bad_attributes(attributes, fragments):
    expect_error(ShapeError, fragments, attributes=attributes)


# --- indices --------------------------------------------------------------------------------------

@pytest.mark.parametrize("indices, fragments", [
    ([[0, 1, 3]], ["indices must lie in [0, 2]", "3 vertices", "found 3"]),
    ([0, 1, -1], ["indices must lie in [0, 2]", "found -1"]),
    (np.array([[0, 1], [1, 2]]), ["indices must have shape (T, 3) or (3T,)", "(2, 2)"]),
    ([0, 1, 2, 0], ["indices must have shape (T, 3) or (3T,)", "(4,)"]),
    (np.zeros((1, 3, 1), int), ["indices must have shape (T, 3) or (3T,)", "(1, 3, 1)"]),
    (np.array([[0.0, 1.0, 2.0]]), ["indices must be integers", "float64"]),
    (np.array([True, False, True]), ["indices must be integers", "bool"]),
    (np.array(["0", "1", "2"]), ["indices must be integers"]),
])
def test_bad_indices(indices, fragments):
    expect_error(ShapeError, fragments, indices=indices)


def test_unindexed_vertex_count_must_be_a_multiple_of_three():
    attrs = {"p": np.concatenate([P, P[:1]]), "c": np.concatenate([C, C[:1]])}
    expect_error(ShapeError, ["multiple of 3 vertices", "got 4", "indices"], attributes=attrs)


def test_unsigned_and_flat_indices_are_accepted():
    for idx in (np.array([0, 1, 2], np.uint8), np.array([[2, 0, 1]], np.int16)):
        fb = fresh()
        assert parvo.draw(fb, GOOD, {"p": P, "c": C}, idx).fragments == 64
    # An empty index array draws nothing, whatever its dtype.
    stats = parvo.draw(fresh(), GOOD, {"p": P, "c": C}, np.zeros((0, 3)))
    assert stats.triangles == 0 and stats.fragments == 0


# --- the vertex shader ------------------------------------------------------------------------

def _vs(**out):
    def vertex(v, u):
        return {k: (val(v) if callable(val) else val) for k, val in out.items()}
    return vertex


@pytest.mark.parametrize("vertex, fragments", [
    (_vs(c=C), ["'gl_Position'", "(N, 4)", "keys ['c']"]),
    (lambda v, u: P, ["must return a dict", "'gl_Position'", "ndarray"]),
    (lambda v, u: None, ["must return a dict", "NoneType"]),
    (_vs(gl_Position=P[:, :3]), ["gl_Position must be a numeric (3, 4) array", "shape (3, 3)"]),
    (_vs(gl_Position=P[:2]), ["gl_Position must be a numeric (3, 4) array", "shape (2, 4)"]),
    (_vs(gl_Position=P.astype(str)), ["gl_Position must be a numeric (3, 4)", "dtype <U"]),
    (_vs(gl_Position=P, c=C[:2]), ["varying 'c'", "(3,) or (3, k)", "shape (2, 4)"]),
    (_vs(gl_Position=P, c=C[:, :, None]), ["varying 'c'", "(3,) or (3, k)", "(3, 4, 1)"]),
    (_vs(gl_Position=P, c=C.astype(str)), ["varying 'c'", "numeric"]),
    (_vs(gl_Position=P, frag_coord=C), ["reserved", "'frag_coord'"]),
    (_vs(gl_Position=P, helper=C[:, 0]), ["reserved", "'helper'"]),
])
def test_bad_vertex_shader_results(vertex, fragments):
    expect_error(ShaderError, fragments, program=parvo.Program(vertex, fs))


def test_qualifier_for_a_varying_the_shader_does_not_return():
    prog = parvo.Program(vs, fs, qualifiers={"c": "flat", "uv": "noperspective"})
    expect_error(ShaderError, ["qualifiers for ['uv']", "returns ['c']"], program=prog)


@pytest.mark.parametrize("qualifier", ["linear", "Flat", None, 1])
def test_unknown_qualifier(qualifier):
    with pytest.raises(StateError) as info:
        parvo.Program(vs, fs, qualifiers={"c": qualifier})
    msg = str(info.value)
    assert "qualifiers['c']" in msg and "'smooth', 'flat', 'noperspective'" in msg


@pytest.mark.parametrize("which", ["vertex", "fragment"])
def test_program_needs_callables(which):
    args = {"vertex": vs, "fragment": fs, which: "not a function"}
    with pytest.raises(ShaderError, match=f"{which} must be a callable"):
        parvo.Program(**args)


# --- the fragment shader ----------------------------------------------------------------------

@pytest.mark.parametrize("fragment, got", [
    (lambda f, u: None, "got None"),
    (lambda f, u: f.c[:, :2], "shape (64, 2)"),
    (lambda f, u: f.c[:1], "shape (1, 4)"),
    (lambda f, u: f.c[:, 0], "shape (64,)"),
    (lambda f, u: f.c[:, :, None], "shape (64, 4, 1)"),
    (lambda f, u: f.c.astype(str), "dtype <U"),
    (lambda f, u: np.float32(1), "shape ()"),
])
@pytest.mark.parametrize("blend", [None, "alpha"], ids=["visibility", "ordered"])
def test_bad_fragment_shader_results(fragment, got, blend):
    expect_error(ShaderError, ["fragment shader must return a numeric", "(64, 4) RGBA",
                               "(64, 3) RGB", got],
                 program=parvo.Program(vs, fragment), blend=blend)


def test_bad_discard_mask():
    def fragment(f, u):
        f.discard(np.ones(3, bool))
        return f.c

    expect_error(ShaderError, ["discard mask must be a bool or a (64,) array", "(3,)"],
                 program=parvo.Program(vs, fragment))


@pytest.mark.parametrize("stage", ["vertex", "fragment"])
@pytest.mark.parametrize("blend", [None, "alpha"], ids=["visibility", "ordered"])
def test_exceptions_from_shaders_propagate_and_draw_nothing(stage, blend):
    def broken(*args):
        raise ZeroDivisionError("in the shader")

    prog = parvo.Program(broken if stage == "vertex" else vs, broken if stage == "fragment" else fs)
    fb = fresh()
    before = fb.color.copy(), fb.depth.copy()
    with pytest.raises(ZeroDivisionError, match="in the shader"):
        parvo.draw(fb, prog, {"p": P, "c": C}, depth_test="less", blend=blend)
    np.testing.assert_array_equal(fb.color, before[0])
    np.testing.assert_array_equal(fb.depth, before[1])


# --- state --------------------------------------------------------------------------------------

@pytest.mark.parametrize("state, fragments", [
    ({"depth_test": "lesser"}, ["depth_test='lesser'", "accepted", "'never', 'less', 'equal', "
                                "'lequal', 'greater', 'notequal', 'gequal', 'always'"]),
    ({"depth_test": True}, ["depth_test=True", "'less'"]),
    ({"cull_face": "none"}, ["cull_face='none'", "'back', 'front', 'front_and_back'"]),
    ({"cull_face": "back_and_front"}, ["cull_face='back_and_front'", "'front_and_back'"]),
    ({"front_face": "clockwise"}, ["front_face='clockwise'", "'ccw', 'cw'"]),
    ({"front_face": None}, ["front_face=None", "'ccw', 'cw'"]),
    ({"blend": "over"}, ["blend='over' is not a preset", "'alpha'", "'premultiplied'",
                         "'additive'", "'multiply'", "parvo.Blend"]),
    ({"blend": 5}, ["blend=5 is not accepted", "preset", "parvo.Blend"]),
    ({"blend": parvo.Blend("one_minus_src")}, ["blend.src='one_minus_src'", "'zero', 'one'",
                                               "'src_alpha_saturate'"]),
    ({"blend": parvo.Blend("one", "bogus")}, ["blend.dst='bogus'", "'one_minus_dst_alpha'"]),
    ({"blend": parvo.Blend(src_alpha="alpha")}, ["blend.src_alpha='alpha'", "'src_alpha'"]),
    ({"blend": parvo.Blend(dst_alpha="1")}, ["blend.dst_alpha='1'", "'one'"]),
    ({"blend": parvo.Blend(equation="add")}, ["blend.equation='add'", "'func_add'",
                                              "'func_reverse_subtract'", "'min', 'max'"]),
    ({"blend": parvo.Blend(equation_alpha="avg")}, ["blend.equation_alpha='avg'", "'max'"]),
    ({"blend": {"source": "one"}}, ["unknown keys ['source']", "'src'", "'equation_alpha'"]),
    ({"blend": parvo.Blend(color=(1, 2, 3))}, ["blend color must be 4 finite numbers"]),
    ({"blend": parvo.Blend(color=(0, 0, np.nan, 0))}, ["blend color must be 4 finite numbers"]),
    ({"blend": parvo.Blend(color="red")}, ["blend color must be 4 finite numbers", "'red'"]),
    ({"color_mask": (True, False)}, ["color_mask must be 4 booleans", "(True, False)"]),
    ({"color_mask": 5}, ["color_mask must be 4 booleans", "got 5"]),
    ({"color_mask": (1, 1, 1, 1)}, ["color_mask must be 4 booleans"]),
    ({"depth_mask": "yes"}, ["depth_mask must be True or False", "'yes'"]),
    ({"viewport": (0, 0, 0, 8)}, ["viewport must be 4 integers", "0 < width, height <= 16384"]),
    ({"viewport": (0, 0, 8.5, 8)}, ["viewport must be 4 integers", "8.5"]),
    ({"viewport": (0, 0, 8)}, ["viewport must be 4 integers"]),
    ({"viewport": "full"}, ["viewport must be 4 integers", "'full'"]),
    ({"depth_range": ("near", 1)}, ["depth_range must be two numbers", "'near'"]),
    ({"depth_range": (0, np.inf)}, ["depth_range must be finite"]),
])
def test_bad_state(state, fragments):
    expect_error(StateError, fragments, **state)


@pytest.mark.parametrize("name, value", [("depth_test", "LESS"), ("cull_face", "Back"),
                                         ("front_face", "CW"), ("blend", "Alpha")])
def test_state_names_are_case_insensitive(name, value):
    assert parvo.draw(fresh(), GOOD, {"p": P, "c": C}, **{name: value}).rasterized == 1


# --- other arguments ----------------------------------------------------------------------------

def test_bad_framebuffer_program_and_uniforms():
    with pytest.raises(parvo.ParvoError, match="framebuffer must be a parvo.Framebuffer, got "
                                               "ndarray"):
        parvo.draw(np.zeros((8, 8, 4)), GOOD, {"p": P, "c": C})
    with pytest.raises(parvo.ParvoError, match="program must be a parvo.Program, got function"):
        parvo.draw(fresh(), vs, {"p": P, "c": C})
    expect_error(ShapeError, ["uniforms must be a dict", "list"], uniforms=[1, 2])


@pytest.mark.parametrize("size", [(0, 8), (8, -2), (10**9, 8), (8, 1e9), (2.5, 8), (8, "8")])
def test_bad_framebuffer_sizes(size):
    with pytest.raises(ShapeError) as info:
        parvo.Framebuffer(*size)
    name = "width" if not (isinstance(size[0], int) and 1 <= size[0] <= 16384) else "height"
    msg = str(info.value)
    assert name in msg and ("integer" in msg or "between 1 and 16384" in msg)


# --- non-finite positions are not errors ----------------------------------------------------------

@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite_positions_are_dropped_and_counted(bad):
    p = np.concatenate([P, P])
    p[4, 3] = bad  # the second triangle's w
    c = np.concatenate([C, C])
    fb = fresh()
    stats = parvo.draw(fb, GOOD, {"p": p, "c": c}, depth_test="less")
    assert stats.nonfinite == 1 and stats.triangles == 2 and stats.rasterized == 1
    assert stats.fragments == 64 and (fb.depth == 0.25).all()
    # Only non-finite triangles: nothing drawn, no error.
    fb = fresh()
    stats = parvo.draw(fb, GOOD, {"p": p[3:], "c": c[3:]}, depth_test="less")
    assert stats.nonfinite == 1 and stats.rasterized == 0 and stats.path == "none"
    assert (fb.depth == 0.7).all() and np.allclose(fb.color, (0.1, 0.2, 0.3, 0.4))


# --- a shader that fails, or discards, after some chunks are written ----------------------------

@pytest.fixture(params=[1, 2], ids=["1 thread", "2 threads"])
def small_chunks(request, monkeypatch):
    """Chunks of 4 quads, so an 8 x 8 draw is shaded (and written) in 4 chunks."""
    from parvo import pipeline

    monkeypatch.setattr(pipeline, "CHUNK_QUADS", 4)
    threads = parvo.get_num_threads()
    parvo.set_num_threads(min(request.param, __import__("numba").config.NUMBA_NUM_THREADS))
    yield
    parvo.set_num_threads(threads)


def _late(action):
    """A fragment shader that does ``action`` in the chunk holding pixel (7, 7) only."""
    def fragment(f, u):
        x, y = f.frag_coord[:, 0], f.frag_coord[:, 1]
        if ((x == 7.5) & (y == 7.5)).any():
            action(f, (x > 6) & (y > 6))  # the quad of pixels (6..7, 6..7)
        return f.c
    return parvo.Program(vs, fragment)


def _raise(f, where):
    raise ZeroDivisionError("in a late chunk")


def test_a_late_shader_error_leaves_the_pixels_of_earlier_chunks_as_they_were(small_chunks):
    fb = fresh()
    before = fb.color.copy(), fb.depth.copy()
    with pytest.raises(ZeroDivisionError, match="in a late chunk"):
        parvo.draw(fb, _late(_raise), {"p": P, "c": C}, depth_test="less")
    np.testing.assert_array_equal(fb.color, before[0])
    np.testing.assert_array_equal(fb.depth, before[1])


def test_a_late_discard_gives_the_image_of_the_ordered_path(small_chunks):
    # Visibility first, then a discard in the last chunk: the draw starts again in primitive
    # order, from the framebuffer as it was (blending with "one, zero" takes that path alone).
    prog = _late(lambda f, where: f.discard(where))
    fb, ref = fresh(), fresh()
    stats = parvo.draw(fb, prog, {"p": P, "c": C}, depth_test="less")
    parvo.draw(ref, prog, {"p": P, "c": C}, depth_test="less", blend=parvo.Blend("one", "zero"))
    assert stats.path == "ordered" and stats.discarded == 4
    np.testing.assert_array_equal(fb.color, ref.color)
    np.testing.assert_array_equal(fb.depth, ref.depth)
    # The discarded pixels kept the clear colour and depth.
    np.testing.assert_array_equal(fb.color[6:, 6:], fresh().color[6:, 6:])
    assert (fb.depth[6:, 6:] == 0.7).all() and (fb.depth[:6] == 0.25).all()
