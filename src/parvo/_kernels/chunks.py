"""The chunk loop of an opaque draw for a fragment shader compiled by Numba (:mod:`parvo.jit`).

``pipeline._shade_visible`` shades chunks of visible quads from Python: interpolate, call the
shader, write. For a compiled shader the same loop runs here, in one compiled call per
thread: chunk by chunk, the varyings and gl_FragCoord are interpolated into the thread's own
arrays (:func:`interp.interpolate_quads`), the built-in inputs filled in
(:func:`raster.quad_primitives`, helper from the coverage, discarded all False), the shader
called, and its covered fragments written (the arithmetic of :func:`ops.write_visible` after
``fragment.run_fragment_shader``'s conversion to float32). With no Python between chunks,
chunks can be small enough for their arrays to stay in the cache.

The loop is compiled for each shader (and kept in Numba's cache when the shader is): it gets
the shader as a :class:`Shader`, whose Numba type names the shader's module, name and source
file stamp. A dispatcher's own type would not do: it differs from process to process, so a
cached loop would never be found again.
"""

import importlib
import itertools
import os
import weakref

import numpy as np
from numba import types
from numba.extending import (NativeValue, models, overload, register_model, typeof_impl,
                             unbox)

from . import claim, njit
from .interp import interpolate_quads
from .ops import _clamp01
from .raster import quad_primitives
from .simd import store_rgba

# status[0] after shade_chunks: every chunk was written, or why the chunks stopped.
DONE = 0
DISCARDED = 1  # the shader discarded a covered fragment (status[3]: the chunk)
BAD_SHAPE = 2  # the shader returned status[1] x status[2] colours (status[3]: the chunk)


class ShaderType(types.Opaque):
    """The Numba type of a :class:`Shader`: its name says which shader it calls."""

    def __init__(self, shader_key):
        self.shader_key = shader_key
        super().__init__(name=f"Shader({shader_key})")


register_model(ShaderType)(models.OpaqueModel)
_SHADERS = weakref.WeakValueDictionary()  # shader key -> dispatcher, for typing the call
_KEYS = weakref.WeakKeyDictionary()  # dispatcher -> key, for shaders compiled each process
_COUNT = itertools.count()


class Shader:
    """A fragment shader compiled by Numba, as :func:`shade_chunks` takes it.

    ``cached``: the shader is kept in Numba's cache (``cache=True``, defined at the top level
    of a module): the loop compiled for it can be too, under a name made of its module, name
    and source file's stamp, so that an edited shader gets a loop of its own. Otherwise the
    loop is compiled once per shader object, in each process.
    """

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self.cached = _cacheable(dispatcher)
        if self.cached:
            f = dispatcher.py_func
            st = os.stat(f.__code__.co_filename)
            key = f"{f.__module__}.{f.__qualname__}@{f.__code__.co_filename}:{st.st_mtime_ns}" \
                  f":{st.st_size}"
        else:
            if dispatcher not in _KEYS:
                _KEYS[dispatcher] = f"{dispatcher.py_func.__qualname__}#{next(_COUNT)}"
            key = _KEYS[dispatcher]
        _SHADERS[key] = dispatcher
        self.type = ShaderType(key)


def _cacheable(dispatcher):
    from numba.core.caching import NullCache

    f = dispatcher.py_func
    if isinstance(getattr(dispatcher, "_cache", None), NullCache) or \
            not os.path.isfile(f.__code__.co_filename):
        return False
    try:  # found again by its name
        obj = importlib.import_module(f.__module__)
        for name in f.__qualname__.split("."):
            obj = getattr(obj, name)
    except (ImportError, AttributeError):
        return False
    return obj is dispatcher


@typeof_impl.register(Shader)
def _typeof_shader(val, c):
    return val.type


@unbox(ShaderType)
def _unbox_shader(typ, obj, c):
    return NativeValue(c.context.get_dummy_value())


def call_shader(shader, f, u):
    """shader(f, u), in compiled code."""
    return shader.dispatcher(f, u)


@overload(call_shader)
def _call_shader_typer(shader, f, u):
    if isinstance(shader, ShaderType):
        fragment = _SHADERS[shader.shader_key]

        def impl(shader, f, u):
            return fragment(f, u)
        return impl


def _shade_chunks(shader, full, tail, flat_full, flat_tail, base_full, base_tail, step, u,
                 claims, chunk, qtri, qx, qy, qmask, Z, IW, vid, bary, prov, var, modes,
                 front, src, source, color, old, cmask, written, status):
    """Shade chunks of ``chunk`` quads each with the :class:`Shader` ``shader`` and write
    their covered fragments into ``color``: the next chunk not yet taken, until none is left
    (:func:`claim` on ``claims``, (1,) int64 zero, shared by the threads that call it, so
    that none waits on another's costlier chunks).

    ``full`` is the shader's input tuple for a whole chunk, ``tail`` for the last one when
    it is shorter: their varyings are views of ``flat_full`` / ``flat_tail``, laid out by
    ``base_*`` and ``step`` (``VaryingLayout.planes``). The quads are (qtri, qx, qy, qmask)
    of ``raster.visible_quads``; ``front``, ``src`` and ``source`` give the built-in inputs
    as ``raster.quad_primitives`` does, the rest is ``interp.interpolate_quads``' input.

    Writes only the channels of ``cmask``; with ``old`` rows (4 Q, 4), the colours replaced
    go to old[4 q + k] first. ``written[c]`` is set once chunk c is written. ``status`` (4,)
    int64, shared by the threads: a chunk starts only while status[0] is DONE; a chunk whose
    shader returned the wrong shape or discarded a covered fragment is not written and sets
    it (see DISCARDED, BAD_SHAPE).
    """
    nq = qtri.shape[0]
    H, W = color.shape[0], color.shape[1]
    keep = old.shape[0] > 0
    every = cmask[0] and cmask[1] and cmask[2] and cmask[3]
    one = np.float32(1.0)
    nchunks = (nq + chunk - 1) // chunk
    while True:
        ci = claim(claims)
        if ci >= nchunks or status[0] != DONE:
            return
        q0 = ci * chunk
        q1 = min(q0 + chunk, nq)
        if q1 - q0 == chunk:
            f, flat, base = full, flat_full, base_full
        else:
            f, flat, base = tail, flat_tail, base_tail
        n = 4 * (q1 - q0)
        interpolate_quads(np.int64(0), np.int64(1), qtri, qx, qy, q0, q1, Z, IW, vid, bary,
                          prov, var, modes, base, step, flat, f.frag_coord)
        quad_primitives(qtri, q0, q1, front, src, source, f.front_facing, f.primitive_id)
        helper, discarded = f.helper, f.discarded
        for i in range(q1 - q0):
            bits = qmask[q0 + i]
            for k in range(4):
                helper[4 * i + k] = bits >> k & 1 == 0
                discarded[4 * i + k] = False
        out = call_shader(shader, f, u)
        if out.shape[0] != n or (out.shape[1] != 3 and out.shape[1] != 4):
            status[1], status[2], status[3] = out.shape[0], out.shape[1], ci
            status[0] = BAD_SHAPE
            return
        for j in range(n):
            if discarded[j] and not helper[j]:
                status[3] = ci
                status[0] = DISCARDED
                return
        rgb = out.shape[1] == 3  # alpha 1
        if every and not keep:
            # The usual draw: each covered pixel's four channels in one store.
            for i in range(q1 - q0):
                q = q0 + i
                bits = qmask[q]
                for k in range(4):
                    x, y = qx[q] + (k & 1), qy[q] + (k >> 1)
                    if bits >> k & 1 and x < W and y < H:
                        j = 4 * i + k
                        a = one if rgb else _clamp01(np.float32(out[j, 3]))
                        store_rgba(color, y, x, _clamp01(np.float32(out[j, 0])),
                                   _clamp01(np.float32(out[j, 1])),
                                   _clamp01(np.float32(out[j, 2])), a)
            written[ci] = True
            continue
        for i in range(q1 - q0):
            q = q0 + i
            bits = qmask[q]
            for k in range(4):
                if not bits >> k & 1:
                    continue
                x, y = qx[q] + (k & 1), qy[q] + (k >> 1)
                if x >= W or y >= H:
                    continue
                j = 4 * i + k
                for c in range(4):
                    if cmask[c]:
                        if keep:
                            old[4 * q0 + j, c] = color[y, x, c]
                        v = np.float32(1.0) if c == 3 and rgb else np.float32(out[j, c])
                        color[y, x, c] = _clamp01(v)
        written[ci] = True


_OPTIONS = dict(nogil=True, error_model="numpy")
shade_chunks = njit(cache=True, **_OPTIONS)(_shade_chunks)  # for a Shader that is cached
shade_chunks_uncached = njit(**_OPTIONS)(_shade_chunks)  # for one that is not
