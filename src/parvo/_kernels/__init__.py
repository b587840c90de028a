"""Numba kernels: the hot loops of the pipeline, each small and named after what it does.

Public modules check their input and then call these. With ``NUMBA_DISABLE_JIT=1`` they run
as plain Python (slowly), which makes them easy to step through.
"""

import platform
import threading

import numba
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic, overload

# Below this many elements work stays on the calling thread: waking the pool's threads costs
# more than the work (on some machines milliseconds, when they have gone to sleep).
SERIAL_BELOW = 1 << 17


def njit(*args, **options):
    """``numba.njit`` for parvo's kernels, without the C-callable wrapper Numba compiles with
    every function by default: that wrapper serves to pass a function as a first-class value
    to another compiled function, which parvo never does, and making it costs compile time
    in each function (``no_cfunc_wrapper``)."""
    options.setdefault("no_cfunc_wrapper", True)
    return numba.njit(*args, **options)


@njit(cache=True, inline="always")
def lane_span(lane0, step, n):
    """(start, stop): the part of 0 .. n - 1 that lane ``lane0`` of ``step`` does, one
    contiguous run each, in order (for the kernels that :func:`parvo.pipeline.in_lanes`
    runs on element after element)."""
    return n * lane0 // step, n * (lane0 + 1) // step


def lanes_for(n):
    """How many threads :func:`parvo.pipeline.in_lanes` uses for n elements: one (the
    calling thread) below ``SERIAL_BELOW``, else its default (None)."""
    return 1 if n < SERIAL_BELOW else None


_CLAIM_LOCK = threading.Lock()


def claim(counter):
    """counter[0], incremented at once (atomically) for the next call, from any thread: how
    the threads that :func:`parvo.pipeline.in_lanes` runs share a kernel's lanes, each taking
    the next one when it is free, so that none waits on another's costlier lanes. counter:
    (1,) int64, 0 before the kernel runs."""
    with _CLAIM_LOCK:
        value = counter[0]
        counter[0] = value + 1
    return value


@intrinsic
def _claim(typingctx, counter):
    if not (isinstance(counter, types.Array) and counter.dtype == types.int64
            and counter.ndim == 1):
        return None

    def codegen(context, builder, sig, args):
        a = context.make_array(sig.args[0])(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, sig.args[0], a,
                                       [ir.Constant(ir.IntType(64), 0)])
        return builder.atomic_rmw("add", ptr, ir.Constant(ir.IntType(64), 1), "monotonic")

    return types.int64(counter), codegen


@overload(claim, inline="always")
def _claim_overload(counter):
    def impl(counter):
        return _claim(counter)
    return impl


@njit(cache=True, inline="always")
def claim_block(claims, blocks, n):
    """(k, start, stop): the next block k of the ``blocks`` equal blocks of 0 .. n - 1 that
    no thread has taken (:func:`claim` on ``claims``), its elements start .. stop - 1; k = -1
    when none is left."""
    k = claim(claims)
    if k >= blocks:
        return -1, 0, 0
    size = (n + blocks - 1) // blocks
    return k, k * size, min(n, (k + 1) * size)


def _word_rmw(op):
    # An intrinsic (counter, value) -> counter[0] before ``op`` (an LLVM atomicrmw operation:
    # "add", "xchg") with value, sequentially consistent; counter (1,) int64.
    @intrinsic
    def rmw(typingctx, counter, value):
        if not (isinstance(counter, types.Array) and counter.dtype == types.int64
                and counter.ndim == 1 and isinstance(value, types.Integer)):
            return None

        def codegen(context, builder, sig, args):
            a = context.make_array(sig.args[0])(context, builder, args[0])
            ptr = cgutils.get_item_pointer(context, builder, sig.args[0], a,
                                           [ir.Constant(ir.IntType(64), 0)])
            v = context.cast(builder, args[1], sig.args[1], types.int64)
            return builder.atomic_rmw(op, ptr, v, "seq_cst")

        return types.int64(counter, value), codegen

    return rmw


_atomic_add, _exchange = _word_rmw("add"), _word_rmw("xchg")
_X86 = platform.machine().lower() in ("x86_64", "amd64", "i386", "i686", "x86")


@intrinsic
def _pause_hint(typingctx):
    # The x86 spin-wait hint (PAUSE): a waiting loop leaves the core's resources to the
    # thread beside it, and uses less power. Nothing elsewhere.
    def codegen(context, builder, sig, args):
        if _X86:
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.VoidType(), []),
                                                "llvm.x86.sse2.pause")
            builder.call(fn, [])
        return context.get_dummy_value()

    return types.none(), codegen


# The word operations of wait_for_change and publish, as plain Python (NUMBA_DISABLE_JIT=1,
# where the GIL orders them) and, in compiled code, as atomic instructions.

def _read_word(word):
    return word[0]


def _set_word(word, value):
    word[0] = value


def _pause():
    pass


@overload(_read_word, inline="always")
def _read_word_overload(word):
    return lambda word: _atomic_add(word, 0)


@overload(_set_word, inline="always")
def _set_word_overload(word, value):
    def impl(word, value):
        _exchange(word, value)
    return impl


@overload(_pause, inline="always")
def _pause_overload():
    def impl():
        _pause_hint()
    return impl


@njit(cache=True, nogil=True, _nrt=False)
def wait_for_change(word, value, spins):
    """Whether word[0] ((1,) int64, written by another thread) differs from ``value`` within
    ``spins`` reads of it: the waiting loop of :mod:`parvo.lanes`, without the GIL."""
    for _ in range(spins):
        if _read_word(word) != value:
            return True
        _pause()
    return False


@njit(cache=True, nogil=True, _nrt=False)
def publish(word, value):
    """word[0] = value, atomically, after every write this thread made before (for the
    thread that waits on it in :func:`wait_for_change`)."""
    _set_word(word, value)
