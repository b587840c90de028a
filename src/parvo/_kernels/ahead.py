"""Compiling a kernel ahead of its call, in a second process.

With a cold compile cache a first frame is mostly Numba compiling, and a process compiles one
function at a time (Numba's compiler holds a lock). A kernel whose signature is known before
its arguments exist can be compiled meanwhile by a helper process, into the cache the two
share; when this process calls it, Numba loads it from the cache instead of compiling it.
The built-in programs' fragment stage is compiled so, beside the rasterizer's kernels, on the
first draw of a process (:mod:`parvo.shading.compiled`).

A helper is started only when it can help: the JIT is on, parvo may use more than one thread,
the kernel is neither compiled in this process nor in the disk cache, and
``PARVO_COMPILE_AHEAD`` is not ``0``. If it cannot start, fails or is slow, the call
compiles the kernel itself, as it would have anyway: the result is the same function.
"""

import os
import pickle
import subprocess
import sys

import numba

# A helper still compiling after this long is stopped and the caller compiles for itself.
TIMEOUT = 1800.0


def cached(dispatcher, sig):
    """Whether ``dispatcher`` has the signature ``sig`` (a tuple of Numba types) compiled in
    this process or in its disk cache (without loading it)."""
    sig = tuple(sig)
    if sig in dispatcher.overloads:
        return True
    try:
        cache = dispatcher._cache
        key = cache._index_key(sig, dispatcher.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except AttributeError:
        # No disk cache (cache=False), or a Numba that keeps it otherwise: no helper.
        return True


def compile_ahead(dispatcher, sig):
    """Start compiling ``dispatcher`` for ``sig`` in a helper process, if that can help
    (see the module's docstring). Returns the helper to :func:`wait` for, or None."""
    if numba.config.DISABLE_JIT or os.environ.get("PARVO_COMPILE_AHEAD", "1") == "0":
        return None
    if numba.get_num_threads() < 2 or cached(dispatcher, sig):
        return None
    import parvo

    root = os.path.dirname(os.path.dirname(os.path.abspath(parvo.__file__)))
    task = pickle.dumps((dispatcher.py_func.__module__, dispatcher.py_func.__name__,
                         tuple(sig)))
    code = (f"import sys; sys.path.insert(0, {root!r}); "
            f"from parvo._kernels.ahead import _helper; _helper()")
    try:
        helper = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        helper.stdin.write(task)
        helper.stdin.close()
    except OSError:
        return None
    return helper


def wait(helper):
    """Wait for a helper of :func:`compile_ahead` (None: nothing to wait for)."""
    if helper is None:
        return
    try:
        helper.wait(TIMEOUT)
    except subprocess.TimeoutExpired:
        helper.kill()
        helper.wait()


def _helper():
    """The helper process: compile the kernel named on stdin, which saves it to the cache."""
    import importlib

    module, name, sig = pickle.loads(sys.stdin.buffer.read())
    getattr(importlib.import_module(module), name).compile(sig)
