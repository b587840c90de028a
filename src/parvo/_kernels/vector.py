"""Vector kernels behind the shader-side functions of :mod:`parvo.shading.models`.

One pass over the rows instead of NumPy's several temporaries; the arithmetic is NumPy's,
operation for operation in float32, so results are the same bit for bit. They run on one
thread: a shader calls them on 32k-row chunks, where waking threads costs more than it saves.
"""

import math

import numpy as np

from . import njit

_TINY = np.float32(1e-30)


@njit(cache=True, nogil=True)
def normalize_rows(v, out):
    """out[i] = v[i] / |v[i]|, or 0 where |v[i]| <= 1e-30 (or is NaN)."""
    n, k = v.shape
    for i in range(n):
        s = np.float32(0.0)
        for j in range(k):
            s += v[i, j] * v[i, j]
        length = np.float32(math.sqrt(s))
        if length > _TINY:
            for j in range(k):
                out[i, j] = v[i, j] / length
        else:
            for j in range(k):
                out[i, j] = 0.0


@njit(cache=True, nogil=True)
def dot_rows(a, b, out):
    """out[i] = sum_j a[i, j] b[i, j], summed left to right in float32."""
    n, k = a.shape
    for i in range(n):
        s = np.float32(0.0)
        for j in range(k):
            s += a[i, j] * b[i, j]
        out[i] = s
