"""Compiling a kernel ahead of its call, in a second process.

With a cold compile cache a first frame is mostly Numba compiling, and a process compiles one
function at a time (Numba's compiler holds a lock). A kernel whose signature is known before
its arguments exist can be compiled meanwhile by a helper process, into the cache the two
share; when this process calls it, Numba loads it from the cache instead of compiling it.
On a process's first opaque draw, the kernels it calls after visibility (a built-in program's
fragment stage, or a shader's quads, interpolation and writes, and the read-back) are
compiled so while the draw compiles clipping, setup and visibility (``pipeline._draw``); for
a compiled shader, whose shader and chunk loop only the draw's process can compile, those
of clipping, setup and visibility and the loop's callees are, while the draw compiles the
rest. While a draw waits for a helper, it may compile other functions than the helper's
(:func:`compiling` says which are the helper's).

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
_RUNNING = []  # helpers started and not yet waited for
_TASKS = {}  # helper -> the dispatchers it compiles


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


def compile_ahead(tasks):
    """Start compiling ``tasks``, a list of (dispatcher, signature), in one helper process, in
    order, if that can help (see the module's docstring): those neither compiled in this
    process nor in the disk cache. Returns the helper (also kept for :func:`settle`), or
    None."""
    if numba.config.DISABLE_JIT or os.environ.get("PARVO_COMPILE_AHEAD", "1") == "0":
        return None
    if numba.get_num_threads() < 2:
        return None
    pending = [(d, tuple(sig)) for d, sig in tasks if not cached(d, sig)]
    todo = [(d.py_func.__module__, d.py_func.__name__, sig) for d, sig in pending]
    if not todo:
        return None
    import parvo

    root = os.path.dirname(os.path.dirname(os.path.abspath(parvo.__file__)))
    code = (f"import sys; sys.path.insert(0, {root!r}); "
            f"from parvo._kernels.ahead import _helper; _helper()")
    # The interpreter multiprocessing starts (an application embedding Python can name it).
    from multiprocessing.spawn import get_executable

    try:
        helper = subprocess.Popen([os.fsdecode(get_executable()), "-c", code],
                                  stdin=subprocess.PIPE,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        helper.stdin.write(pickle.dumps(todo))
        helper.stdin.close()
    except OSError:
        return None
    _RUNNING.append(helper)
    _TASKS[helper] = {d for d, _ in pending}
    return helper


def compiling():
    """The dispatchers that helpers of this process may be compiling now (none once
    :func:`settle` returns)."""
    return set().union(*(_TASKS.get(h, ()) for h in _RUNNING if h.poll() is None))


def wait(helper):
    """Wait for a helper of :func:`compile_ahead` (None: nothing to wait for)."""
    if helper is None:
        return
    try:
        helper.wait(TIMEOUT)
    except subprocess.TimeoutExpired:
        helper.kill()
        helper.wait()


def settle():
    """Wait for every helper this process started: call it before calling a kernel that a
    helper may be compiling, so that two processes never compile one function at once."""
    for helper in list(_RUNNING):  # (from any thread: each waits for all)
        wait(helper)
        if helper in _RUNNING:
            _RUNNING.remove(helper)
        _TASKS.pop(helper, None)


def _helper():
    """The helper process: compile the kernels named on stdin, each saved to the cache. Exits
    with 1 if one failed (the caller then compiles it itself)."""
    import importlib

    failed = False
    for module, name, sig in pickle.loads(sys.stdin.buffer.read()):
        try:
            getattr(importlib.import_module(module), name).compile(sig)
        except Exception:
            failed = True
    sys.exit(1 if failed else 0)
