"""Compiling the fragment stage ahead, in a helper process (parvo._kernels.ahead)."""

import os
import subprocess
import sys
import textwrap

import numpy as np

import parvo
from parvo._kernels import ahead


def test_no_helper_is_started_when_it_cannot_help(monkeypatch):
    from parvo._kernels.ops import fill_color

    color, value = np.zeros((2, 3, 4), np.float32), np.ones(4, np.float32)
    fill_color(0, 1, color, value)
    sig = fill_color.signatures[0]
    assert ahead.cached(fill_color, sig)
    assert ahead.compile_ahead(fill_color, sig) is None  # compiled already

    import numba

    other = (sig[0], sig[1], numba.typeof(np.zeros((2, 3, 4))), numba.typeof(value))
    threads = parvo.get_num_threads()
    try:
        parvo.set_num_threads(1)
        assert ahead.compile_ahead(fill_color, other) is None  # one thread: no second core
    finally:
        parvo.set_num_threads(threads)
    monkeypatch.setenv("PARVO_COMPILE_AHEAD", "0")
    assert ahead.compile_ahead(fill_color, other) is None
    # A kernel without a disk cache cannot be compiled elsewhere for this process.
    uncached = numba.njit(lambda x: x + 1)
    assert ahead.cached(uncached, (numba.int64,))
    ahead.wait(None)  # nothing to wait for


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
        helper = ahead.compile_ahead(fill_color, sig)
        assert helper is not None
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
        helper = ahead.compile_ahead(local, sig)
        assert helper is not None
        ahead.wait(helper)
        assert helper.returncode != 0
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
