"""Threads: the kernels and the fragment shader's chunks run on parvo.set_num_threads(n)
threads, and the image does not depend on n."""

import numba
import numpy as np
import pytest

import parvo
from parvo.pipeline import CHUNK_QUADS


def _scene(fragment, fb=None):
    """A full-screen pair of triangles at 512 x 512: 65536 quads, several shader chunks."""
    p = np.array([[-1, -1, 0.5, 1], [1, -1, 0.2, 1], [1, 1, 0.5, 1], [-1, 1, 0.8, 1]],
                 np.float32)
    uv = np.array([[0, 0], [3, 0], [3, 3], [0, 3]], np.float32)
    tex = parvo.Texture(np.random.default_rng(5).integers(0, 256, (32, 32, 4), np.uint8),
                        mipmaps=True, min_filter="linear_mipmap_linear")
    prog = parvo.Program(lambda v, u: {"gl_Position": v.p, "uv": v.uv}, fragment)
    fb = parvo.Framebuffer(512, 512).clear() if fb is None else fb
    stats = parvo.draw(fb, prog, {"p": p, "uv": uv}, np.array([[0, 1, 2], [0, 2, 3]]),
                       {"tex": tex}, depth_test="less")
    return fb, stats


def _textured(f, u):
    c = parvo.texture(u.tex, f.uv)
    return c * (0.5 + 0.5 * np.sin(f.frag_coord[:, :1] * 0.1))


@pytest.fixture
def threads():
    before = parvo.get_num_threads()
    yield
    parvo.set_num_threads(before)


def test_shading_in_chunks_on_several_threads_gives_the_one_thread_image(threads):
    parvo.set_num_threads(1)
    one, stats = _scene(_textured)
    assert stats.quads > 4 * CHUNK_QUADS  # several chunks to share out
    parvo.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    many, _ = _scene(_textured)
    assert np.array_equal(one.color, many.color)
    assert np.array_equal(one.depth, many.depth)


def test_a_shader_error_in_one_chunk_propagates_and_draws_nothing(threads):
    calls = []

    def fails_late(f, u):
        calls.append(len(f))
        if len(calls) == 3:
            raise RuntimeError("boom in chunk 3")
        return np.ones((len(f), 4), np.float32)

    fb = parvo.Framebuffer(512, 512).clear(color=(0.2, 0.4, 0.6, 1.0))
    color, depth = fb.color.copy(), fb.depth.copy()
    with pytest.raises(RuntimeError, match="boom in chunk 3"):
        _scene(fails_late, fb)
    assert len(calls) >= 3
    assert np.array_equal(fb.color, color) and np.array_equal(fb.depth, depth)


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2", 10**6])
def test_bad_thread_counts_are_refused(bad):
    with pytest.raises(parvo.ParvoError, match="number of threads"):
        parvo.set_num_threads(bad)


def test_a_shader_may_draw_while_parvo_runs_it_on_its_threads(threads):
    """A draw made from inside a shader chunk runs on that thread: no waiting on the pool."""
    from parvo.shading import Material, programs, uniforms
    from parvo.scene import uv_sphere
    from parvo import transforms as T

    parvo.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    sphere = uv_sphere(8, 4)
    u = uniforms(T.look_at((0, 0, 3), (0, 0, 0), (0, 1, 0)), T.perspective(50, 1, 0.1, 10),
                 material=Material())
    inner = []

    def draws_too(f, u_):
        fb = parvo.Framebuffer(16, 16).clear()
        parvo.draw(fb, programs.phong, sphere.attributes, sphere.indices, u, depth_test="less")
        inner.append(fb.color.sum())
        return np.ones((len(f), 4), np.float32)

    _scene(draws_too)
    assert len(inner) > 1 and all(s > 0 for s in inner)


def test_blas_runs_on_the_calling_thread_during_a_draw_only():
    from threadpoolctl import threadpool_info

    def blas_threads():
        return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]

    before = blas_threads()
    seen = []

    def vertex(v, u):
        seen.append(blas_threads())
        return {"gl_Position": v.p @ np.eye(4, dtype=np.float32)}

    prog = parvo.Program(vertex, lambda f, u: np.ones((len(f.frag_coord), 4), np.float32))
    p = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [0, 1, 0, 1]], np.float32)
    parvo.draw(parvo.Framebuffer(8, 8), prog, {"p": p})
    assert seen and seen[0] and all(n == 1 for n in seen[0])
    assert blas_threads() == before


def test_openmp_threads_sleep_unless_the_environment_says_otherwise():
    import os
    import subprocess
    import sys

    code = "import os, parvo; print(os.environ['OMP_WAIT_POLICY'])"
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == "PASSIVE"
    env["OMP_WAIT_POLICY"] = "ACTIVE"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.strip() == "ACTIVE"


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_texture_on_one_thread_is_the_parallel_kernel(threads, dtype):
    # In a shader's chunk (or with one thread) texture() samples quad by quad on the calling
    # thread; elsewhere sample_2d shares the quads out. Anisotropic quads of all sizes.
    rng = np.random.default_rng(3)
    tex = parvo.Texture(rng.integers(0, 256, (64, 64, 4), np.uint8), mipmaps=True,
                        min_filter="linear_mipmap_linear", max_anisotropy=8)
    uv = rng.uniform(-2, 3, (4096, 2)).astype(dtype)
    uv[1::4] = uv[::4] + rng.normal(scale=0.03, size=(1024, 2))
    uv[2::4] = uv[::4] + rng.normal(scale=0.01, size=(1024, 2))
    parvo.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    shared = parvo.texture(tex, uv, 0.25)
    parvo.set_num_threads(1)
    alone = parvo.texture(tex, uv, 0.25)
    assert np.array_equal(shared, alone)


def test_threads_claim_each_lane_once():
    # Kernels' threads share lanes through an atomic counter: every value is taken by
    # exactly one thread, however their calls interleave.
    from parvo._kernels import claim
    from parvo.pipeline import in_lanes

    @numba.njit(nogil=True)
    def take(lane0, step, counter, owner, n):
        while True:
            k = claim(counter)
            if k >= n:
                break
            owner[k] = owner[k] + 1 + lane0 * 1000
            for _ in range(200):  # some work, so that the threads overlap
                owner[k] = owner[k] ^ 0

    n = 20000
    counter, owner = np.zeros(1, np.int64), np.zeros(n, np.int64)
    in_lanes(take, counter, owner, n, threads=2)
    assert np.all(owner % 1000 == 1)  # each value once
    assert counter[0] == n + 2  # and one past the end for each thread
    plain = np.zeros(1, np.int64)
    assert [claim(plain) for _ in range(3)] == [0, 1, 2]  # the Python definition


def _lanes_seen(lane0, step, seen, name):
    import threading
    import time

    time.sleep(0.001)  # long enough for the other lanes to be taken by other threads
    seen.append((lane0, step, threading.current_thread().name if name else None))


def test_each_lane_runs_once_on_its_own_thread_of_the_pool(threads):
    from parvo.pipeline import in_lanes

    n = numba.config.NUMBA_NUM_THREADS
    if n < 2:
        pytest.skip("one core")
    parvo.set_num_threads(n)
    for _ in range(3):  # while the pool's threads wait for work, and after they sleep
        seen = []
        in_lanes(_lanes_seen, seen, True)
        assert sorted(s[:2] for s in seen) == [(lane, n) for lane in range(n)]
        assert len({s[2] for s in seen}) == n
        assert [s[2] for s in seen if s[0] > 0] == \
            [f"parvo-lane-{s[0]}" for s in seen if s[0] > 0]
        import time

        time.sleep(0.02)


def _fails_in_lane(lane0, step, which, done):
    done.append(lane0)
    if lane0 == which:
        raise ValueError(f"lane {lane0}")


@pytest.mark.parametrize("which", [0, 1])
def test_an_error_in_a_lane_is_raised_after_every_lane_ended(threads, which):
    from parvo.pipeline import in_lanes

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one core")
    parvo.set_num_threads(2)
    done = []
    with pytest.raises(ValueError, match=f"lane {which}"):
        in_lanes(_fails_in_lane, which, done)
    assert sorted(done) == [0, 1]
    seen = []  # and the pool goes on serving
    in_lanes(_lanes_seen, seen, False)
    assert sorted(s[:2] for s in seen) == [(0, 2), (1, 2)]


def _nested(lane0, step, out):
    from parvo.pipeline import in_lanes

    seen = []
    in_lanes(_lanes_seen, seen, False, threads=2)  # the pool is busy: this thread, 1 lane
    out.append((lane0, sorted(s[:2] for s in seen)))


def test_lanes_that_start_lanes_run_them_on_their_own_thread(threads):
    from parvo.pipeline import in_lanes

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one core")
    parvo.set_num_threads(2)
    out = []
    in_lanes(_nested, out)
    assert sorted(out) == [(0, [(0, 1)]), (1, [(0, 1)])]


def test_draws_from_several_threads_at_once_give_the_one_thread_image(threads):
    from concurrent.futures import ThreadPoolExecutor

    parvo.set_num_threads(1)
    one, _ = _scene(_textured)
    parvo.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    with ThreadPoolExecutor(3) as pool:
        images = list(pool.map(lambda _: _scene(_textured)[0].color, range(6)))
    assert all(np.array_equal(one.color, im) for im in images)


def test_a_pool_whose_threads_sleep_at_once_runs_every_lane(threads):
    from parvo import lanes

    pool = lanes.LanePool(3)
    pool.spins = 0  # (as with lanes.SPIN_SECONDS = 0): no waiting, each kernel wakes them
    for _ in range(20):
        seen = []
        assert pool.run(_lanes_seen, (seen, True))
        assert sorted(s[:2] for s in seen) == [(0, 3), (1, 3), (2, 3)]
    done = []
    with pytest.raises(ValueError, match="lane 2"):
        pool.run(_fails_in_lane, (2, done))
    assert sorted(done) == [0, 1, 2]
