"""The fragment processor: runs the fragment shader over arrays of fragments.

The shader gets a :class:`Fragments`: every varying by name (``f.color``, ``(F,)`` or
``(F, k)`` as the vertex shader returned it, float32, C-contiguous, or Fortran-ordered for a
program of order "F") and GL's built-in inputs

    frag_coord    (F, 4) float32  gl_FragCoord: (x + 1/2, y + 1/2, window z, 1 / w_clip)
    front_facing  (F,) bool       gl_FrontFacing
    helper        (F,) bool       gl_HelperInvocation: not covered, only there for derivatives
    primitive_id  (F,) int64      gl_PrimitiveID: the index of the triangle in the draw

F is a multiple of 4 (2x2 quads, see :mod:`parvo.interpolation`). The shader returns RGBA
``(F, 4)`` or RGB ``(F, 3)`` (alpha 1), and may call ``f.discard(mask)`` (GLSL ``discard``).
"""

import numpy as np

from .errors import ShaderError
from .program import Inputs

__all__ = ["Fragments", "BUILTINS", "run_fragment_shader"]

BUILTINS = ("frag_coord", "front_facing", "helper", "primitive_id", "discard", "discarded")


class Fragments(Inputs):
    """Inputs of a fragment shader call: varyings and built-ins, by attribute or key."""

    def __init__(self, varyings, frag_coord, front_facing, helper, primitive_id):
        super().__init__(varyings)
        # frag_coord: the (F, 4) array, or a function that computes it when first read.
        self._frag_coord = frag_coord
        self.front_facing = front_facing
        self.helper = helper
        self.primitive_id = primitive_id
        self.discarded = np.zeros(len(helper), np.bool_)

    @property
    def frag_coord(self):
        if callable(self._frag_coord):
            self._frag_coord = self._frag_coord()
        return self._frag_coord

    def __len__(self):
        return len(self.helper)

    def discard(self, mask=True):
        """Discard the fragments where ``mask`` is true (all of them if True)."""
        m = np.asarray(mask, dtype=np.bool_)
        if m.shape not in ((), (len(self),)):
            raise ShaderError(
                f"discard mask must be a bool or a ({len(self)},) array, got shape {m.shape}"
            )
        self.discarded |= m


def colour_error(n, got):
    """The error for a fragment shader that returned ``got`` for n fragments."""
    return ShaderError(f"the fragment shader must return a numeric ({n}, 4) RGBA or ({n}, 3) "
                       f"RGB array (one colour per fragment), got {got}")


def run_fragment_shader(program, fragments, uniforms):
    """Call the fragment shader; return ``(F, 4)`` float32 RGBA and the discard mask.

    A compiled shader (:mod:`parvo.jit`) gets its inputs as named tuples: ``fragments`` from
    :func:`parvo.jit.fragment_inputs`, ``uniforms`` from :func:`parvo.jit.uniform_inputs`.
    """
    if program.jit:
        from .jit import run_compiled_fragment_shader

        out, discarded = run_compiled_fragment_shader(program, fragments, uniforms)
        n = len(fragments.frag_coord)
    else:
        out = program.fragment(fragments, uniforms)
        discarded, n = fragments.discarded, len(fragments)
    rgba = np.asarray(out) if out is not None else None
    if rgba is None or rgba.ndim != 2 or rgba.shape[0] != n or rgba.shape[1] not in (3, 4) \
            or rgba.dtype.kind not in "fiub":
        got = "None" if rgba is None else f"dtype {rgba.dtype} and shape {rgba.shape}"
        raise colour_error(n, got)
    if rgba.shape[1] == 3:
        rgba = np.concatenate([rgba, np.ones((n, 1), rgba.dtype)], axis=1)
    if rgba.dtype == np.float32 and rgba.flags.f_contiguous and not rgba.flags.c_contiguous:
        return rgba, discarded  # (a shader of order "F": the kernels read it as it is)
    return np.ascontiguousarray(rgba, dtype=np.float32), discarded
