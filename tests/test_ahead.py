"""Compiling the fragment stage ahead, in a helper process (parvo._kernels.ahead)."""

import os
import subprocess
import sys
import textwrap

import numba
import numpy as np
import pytest

import parvo
from parvo._kernels import ahead


def test_no_helper_is_started_when_it_cannot_help(monkeypatch):
    from parvo._kernels.ops import fill_color

    color, value = np.zeros((2, 3, 4), np.float32), np.ones(4, np.float32)
    fill_color(0, 1, color, value)
    sig = fill_color.signatures[0]
    assert ahead.cached(fill_color, sig)
    assert ahead.compile_ahead([(fill_color, sig)]) is None  # compiled already

    other = (sig[0], sig[1], numba.typeof(np.zeros((2, 3, 4))), numba.typeof(value))
    threads = parvo.get_num_threads()
    try:
        parvo.set_num_threads(1)
        assert ahead.compile_ahead([(fill_color, other)]) is None  # one thread: no second core
    finally:
        parvo.set_num_threads(threads)
    # A kernel without a disk cache cannot be compiled elsewhere for this process.
    uncached = numba.njit(lambda x: x + 1)
    assert ahead.cached(uncached, (numba.int64,))
    assert ahead.compile_ahead([(uncached, (numba.int64,))]) is None
    assert ahead.compile_ahead([]) is None
    monkeypatch.setenv("PARVO_COMPILE_AHEAD", "0")
    assert ahead.compile_ahead([(fill_color, other)]) is None
    ahead.wait(None)  # nothing to wait for
    ahead.settle()


def test_a_helper_compiles_a_kernel_into_the_cache_this_process_loads(tmp_path):
    # In a fresh process with an empty cache: the helper's compile is loaded, not repeated; a
    # helper that fails (it cannot import a function of this script) leaves the call to
    # compile it here, with the same result.
    script = textwrap.dedent("""
        import numba, numpy as np
        from parvo._kernels import ahead
        from parvo._kernels.ops import fill_color

        color, value = np.zeros((3, 5, 4), np.float32), np.arange(4, dtype=np.float32)
        sig = (numba.int64, numba.int64, numba.typeof(color), numba.typeof(value))
        assert not ahead.cached(fill_color, sig)
        helper = ahead.compile_ahead([(fill_color, sig)])
        assert helper is not None
        assert ahead.compiling() == {fill_color}  # (its interpreter takes a while to start)
        ahead.wait(helper)
        assert helper.returncode == 0
        assert ahead.cached(fill_color, sig)
        fill_color(0, 1, color, value)
        assert (color == value).all()
        assert fill_color.stats.cache_hits[sig] == 1 and not fill_color.stats.cache_misses

        @numba.njit(cache=True)
        def local(lane0, step, a):
            a[lane0::step] += 1.0

        sig = (numba.int64, numba.int64, numba.typeof(np.zeros(4)))
        other = (numba.int64, numba.int64, numba.typeof(np.zeros((2, 2, 4))),
                 numba.typeof(np.zeros(4)))
        helper = ahead.compile_ahead([(local, sig), (fill_color, other)])
        assert helper is not None
        ahead.settle()
        assert ahead.compiling() == set()
        assert helper.returncode != 0
        assert ahead.cached(fill_color, other)  # the task after the failed one
        a = np.zeros(4)
        local(0, 1, a)
        assert (a == 1.0).all() and local.stats.cache_misses[sig] == 1
        print("checked")
    """)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), NUMBA_NUM_THREADS="2")
    env.pop("PARVO_COMPILE_AHEAD", None)
    (tmp_path / "script.py").write_text(script)
    run = subprocess.run([sys.executable, "script.py"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["checked"]


def vertex(v, u):
    return {"gl_Position": v.p, "uv": v.uv}


def numpy_fragment(f, u):
    out = np.empty((len(f.helper), 4), np.float32)
    out[:, :2] = f.uv
    out[:, 2] = f.frag_coord[:, 0] / 16 + f.primitive_id + f.front_facing
    out[:, 3] = 1.0
    return out


@numba.njit(nogil=True)
def compiled_fragment(f, u):
    out = np.empty((len(f.helper), 4), np.float32)
    for i in range(len(out)):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = f.uv[i, 0], f.uv[i, 1], 0.5, 1.0
    return out


@pytest.mark.parametrize("fragment", [numpy_fragment, compiled_fragment])
def test_a_shaders_draw_compiles_ahead_what_it_calls_after_visibility(monkeypatch, fragment):
    # The signatures are declared before the draw's arrays exist: each must be one the draw
    # and the read-back then call.
    from parvo import pipeline

    asked, early = [], []
    monkeypatch.setattr(ahead, "compile_ahead", asked.append)
    monkeypatch.setattr(pipeline, "_first_draw", lambda: True)
    # (What a compiled shader's draw compiles early is left to the draw, to be checked.)
    monkeypatch.setattr(pipeline, "_compile_chunk_loop", lambda *args: early.append(args[3]))
    p = np.array([[-0.9, -0.9, 0.2, 1.0], [2.7, -2.7, -4.0, 3.0], [0.0, 2.4, 1.0, 3.0]],
                 np.float32)  # the second vertex is past z = -w: clipped
    uv = np.array([[0, 0], [3, 0], [1, 4]], np.float32)
    fb = parvo.Framebuffer(40, 30).clear(color=(0.1, 0.2, 0.3, 1.0))
    stats = parvo.draw(fb, parvo.Program(vertex, fragment), {"p": p, "uv": uv},
                       depth_test="less")
    fb.to_array()
    assert stats.clipped == 1
    [tasks] = asked
    if fragment is compiled_fragment:
        # The helper compiles what the chunk loop calls, clipping, setup and visibility; this
        # process what the draw calls after visibility.
        assert tasks == pipeline._interpolation_kernels() + pipeline._kernels_before_visibility()
        [after] = early
        assert len(after) == 3
        tasks = tasks + after
    assert len(tasks) == (13 if fragment is compiled_fragment else 7)
    for kernel, sig in tasks:
        assert tuple(sig) in [tuple(s) for s in kernel.signatures], kernel.__name__


def test_a_compiled_shaders_first_draw_compiles_its_chunk_loop_before_clipping(monkeypatch):
    # A shader of its own (not cached: its loop is compiled in this process, once per shader
    # object), so that its loop has no signature but those this test makes.
    from parvo import pipeline
    from parvo._kernels import chunks

    @numba.njit(nogil=True)
    def fragment(f, u):
        out = np.empty((len(f.helper), 4), np.float32)
        for i in range(len(out)):
            out[i, 0], out[i, 1], out[i, 2], out[i, 3] = f.uv[i, 1], 0.25, f.uv[i, 0], 1.0
        return out

    def loops():
        key = chunks.Shader(fragment).type
        return [s for s in chunks.shade_chunks_uncached.signatures if s[0] == key]

    asked, at_clipping = [], []
    clip = pipeline.clip_triangles

    def clip_triangles(*args):
        at_clipping.append((len(fragment.signatures), len(loops())))
        return clip(*args)

    monkeypatch.setattr(ahead, "compile_ahead", asked.append)
    monkeypatch.setattr(pipeline, "_first_draw", lambda: True)
    monkeypatch.setattr(pipeline, "clip_triangles", clip_triangles)
    # (The test above checks what the draw calls after visibility.)
    monkeypatch.setattr(pipeline, "_kernels_after_visibility", lambda program, stage: [])
    p = np.array([[-0.9, -0.9, 0.2, 1.0], [2.7, -2.7, 0.0, 3.0], [0.0, 2.4, 1.0, 3.0]],
                 np.float32)
    uv = np.array([[0, 0], [3, 0], [1, 4]], np.float32)
    fb = parvo.Framebuffer(40, 30).clear(color=(0.1, 0.2, 0.3, 1.0))
    stats = parvo.draw(fb, parvo.Program(vertex, fragment), {"p": p, "uv": uv})
    assert stats.fragments > 0 and len(asked) == 1
    # The shader and its loop were compiled before clipping, for the types the draw used:
    # the draw compiled no other.
    assert at_clipping == [(1, 1)]
    assert len(fragment.signatures) == 1 and len(loops()) == 1
    colors = fb.color[fb.color[..., 1] == np.float32(0.25)]
    assert len(colors) == stats.fragments

    # A shader that does not compile is reported by the draw, as on any other draw.
    @numba.njit(nogil=True)
    def broken(f, u):
        return f.no_such_varying

    with pytest.raises(parvo.ShaderError, match="does not compile"):
        parvo.draw(fb, parvo.Program(vertex, broken), {"p": p, "uv": uv})


class _Kernel:
    def __init__(self, name):
        self.name, self.compiled = name, []

    def compile(self, sig):
        self.compiled.append(sig)


def test_what_is_expected_later_is_compiled_while_a_helper_works(monkeypatch):
    # Only kernels the helper does not compile itself, and only while it works.
    from parvo import pipeline

    mine, its = _Kernel("mine"), _Kernel("its")
    busy = {its}
    monkeypatch.setattr(ahead, "compiling", lambda: set(busy))
    with pipeline._expecting([(its, ("a",)), (mine, ("b",))]):
        pipeline._settle()
        pipeline._settle()  # (once)
    assert mine.compiled == [("b",)] and its.compiled == []
    busy.clear()
    with pipeline._expecting([(mine, ("c",))]):
        pipeline._settle()
    assert mine.compiled == [("b",)] and not pipeline._EXPECTED


def test_a_render_with_outlines_expects_what_the_outlines_call(monkeypatch):
    from parvo import rendering
    from parvo.scene import Object, Scene, Toon, uv_sphere
    from parvo.shading.outlines import outline_program

    expected = []
    expecting = rendering._expecting

    def spy(tasks):
        expected.append(list(tasks))
        return expecting(tasks)

    monkeypatch.setattr(rendering, "_expecting", spy)
    ball = Object(uv_sphere(12, 6), Toon(base_color=(0.2, 0.5, 0.8)),
                  outline=dict(width=2.0, color=(0, 0, 0)))
    plain = Object(uv_sphere(12, 6), Toon(base_color=(0.2, 0.5, 0.8)), position=(1, 0, 0))
    parvo.render(Scene([plain]), 48, 32)
    image = parvo.render(Scene([plain, ball]), 48, 32)
    image.to_array()
    assert image.outline_stats[1].draw.fragments > 0
    tasks = rendering._kernels_after_visibility(outline_program, None)
    assert expected == [[], tasks]
    for kernel, sig in tasks:  # what the outlines' draw and the read-back called
        assert tuple(sig) in [tuple(s) for s in kernel.signatures], kernel.__name__
