"""Numba kernels: the hot loops of the pipeline, each small and named after what it does.

Public modules check their input and then call these. With ``NUMBA_DISABLE_JIT=1`` they run
as plain Python (slowly), which makes them easy to step through.
"""

import numba


def njit(*args, **options):
    """``numba.njit`` for parvo's kernels, without the C-callable wrapper Numba compiles with
    every function by default: that wrapper serves to pass a function as a first-class value
    to another compiled function, which parvo never does, and making it costs compile time
    in each function (``no_cfunc_wrapper``)."""
    options.setdefault("no_cfunc_wrapper", True)
    return numba.njit(*args, **options)
