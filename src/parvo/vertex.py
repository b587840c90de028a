"""The vertex processor: runs the vertex shader over all vertices at once.

Input: the draw's attribute arrays (each ``(N,)`` or ``(N, k)``, one row per vertex) and uniforms.
Output: clip coordinates ``(N, 4)`` and varyings packed into one ``(N, K)`` float32 array,
with a layout saying which columns belong to which varying and how each is interpolated.
"""

from dataclasses import dataclass

import numpy as np

from ._kernels.assembly import pack_columns
from .errors import ShaderError, ShapeError
from .program import Inputs

__all__ = ["VaryingLayout", "VertexOutput", "check_attributes", "run_vertex_shader"]

# Kernel codes for the interpolation qualifiers.
SMOOTH, FLAT, NOPERSPECTIVE = 0, 1, 2
_QCODE = {"smooth": SMOOTH, "flat": FLAT, "noperspective": NOPERSPECTIVE}


@dataclass(frozen=True)
class VaryingLayout:
    """Where each varying lives in the packed ``(N, K)`` array.

    ``fields`` is a tuple of ``(name, start, width, scalar)``; ``modes`` is ``(K,)`` int8, the
    interpolation code of each column (0 smooth, 1 flat, 2 noperspective).
    """

    fields: tuple
    modes: np.ndarray

    @property
    def width(self):
        return len(self.modes)

    def planes(self, F, planar=False):
        """Where column c of ``F`` fragments' varyings goes in one flat buffer of F K floats
        (see :meth:`split`): fragment f's value at ``base[c] + f * step[c]``. Two (K,) int64
        arrays. Each varying is a C-contiguous ``(F, width)`` block, or with ``planar`` each
        column is a plane of F values, so that a varying is a Fortran-ordered block."""
        if planar:
            return F * np.arange(self.width, dtype=np.int64), np.ones(self.width, np.int64)
        base = np.empty(self.width, np.int64)
        step = np.empty(self.width, np.int64)
        for _, s, w, _ in self.fields:
            base[s : s + w] = F * s + np.arange(w)
            step[s : s + w] = w
        return base, step

    def split(self, flat, F, planar=False):
        """The varyings of a flat buffer laid out by :meth:`planes`: a dict of ``(F,)`` /
        ``(F, k)`` arrays (views of ``flat``), C-contiguous, or Fortran-ordered if
        ``planar``."""
        out = {}
        for name, s, w, scalar in self.fields:
            block = flat[F * s : F * (s + w)]
            if scalar:
                out[name] = block
            else:
                out[name] = block.reshape(w, F).T if planar else block.reshape(F, w)
        return out


@dataclass(frozen=True)
class VertexOutput:
    """What the vertex processor hands to primitive assembly."""

    position: np.ndarray  # (N, 4) float32 clip coordinates
    varyings: np.ndarray  # (N, K) float32 packed varyings
    layout: VaryingLayout


def check_attributes(attributes):
    """Check the attribute arrays of a draw; return ``(Inputs, N)``.

    Every attribute must be a numeric array with one row per vertex, all with the same count.
    """
    if not isinstance(attributes, dict) or not attributes:
        raise ShapeError(
            "attributes must be a non-empty dict of name -> array (N,) or (N, k), "
            f"got {type(attributes).__name__}"
        )
    out, n = Inputs(), None
    for name, value in attributes.items():
        try:
            a = np.asarray(value)
        except ValueError:  # ragged nested lists
            raise ShapeError(
                f"attribute {name!r} must be a numeric array of shape (N,) or (N, k), got "
                "ragged nested sequences"
            ) from None
        if a.dtype.kind not in "fiub" or a.ndim not in (1, 2):
            raise ShapeError(
                f"attribute {name!r} must be a numeric array of shape (N,) or (N, k), "
                f"got dtype {a.dtype} and shape {a.shape}"
            )
        if n is None:
            n = a.shape[0]
        elif a.shape[0] != n:
            raise ShapeError(
                f"attribute {name!r} has {a.shape[0]} rows but an earlier attribute has {n}; "
                "every attribute needs one row per vertex"
            )
        out[name] = a
    return out, n


def _shader_array(value, what):
    try:
        return np.asarray(value)
    except ValueError:
        raise ShaderError(f"the vertex shader's {what} is not a rectangular numeric array "
                          "(ragged nested lists?)") from None


def run_vertex_shader(program, attributes, n, uniforms):
    """Call the program's vertex shader and check and pack what it returns.

    Returns
    -------
    VertexOutput
    """
    result = program.vertex(attributes, uniforms)
    if not isinstance(result, dict) or "gl_Position" not in result:
        raise ShaderError(
            "the vertex shader must return a dict with 'gl_Position' (N, 4) and named varyings, "
            f"got {type(result).__name__}"
            + (f" with keys {sorted(result)}" if isinstance(result, dict) else "")
        )
    pos = _shader_array(result["gl_Position"], "gl_Position")
    if pos.shape != (n, 4) or pos.dtype.kind not in "fiu":
        raise ShaderError(
            f"the vertex shader's gl_Position must be a numeric ({n}, 4) array (one clip "
            f"position per vertex), got dtype {pos.dtype} and shape {pos.shape}"
        )
    fields, columns, modes, start = [], [], [], 0
    for name, value in result.items():
        if name == "gl_Position":
            continue
        a = _shader_array(value, f"varying {name!r}")
        if a.dtype.kind not in "fiub" or a.ndim not in (1, 2) or a.shape[0] != n:
            raise ShaderError(
                f"the vertex shader's varying {name!r} must be a numeric array ({n},) or "
                f"({n}, k), got dtype {a.dtype} and shape {a.shape}"
            )
        scalar = a.ndim == 1
        col = a.reshape(n, -1).astype(np.float32, copy=False)  # packed below
        fields.append((name, start, col.shape[1], scalar))
        columns.append(col)
        modes += [_QCODE[program.qualifier(name)]] * col.shape[1]
        start += col.shape[1]
    unknown = set(program.qualifiers) - {f[0] for f in fields}
    if unknown:
        raise ShaderError(
            f"the program declares qualifiers for {sorted(unknown)}, which the vertex shader "
            f"does not return; it returns {[f[0] for f in fields]}"
        )
    packed = np.empty((n, start), np.float32)
    for (_, first, _, _), col in zip(fields, columns):
        pack_columns(packed, col, first)
    layout = VaryingLayout(tuple(fields), np.array(modes, dtype=np.int8))
    return VertexOutput(np.ascontiguousarray(pos, dtype=np.float32), packed, layout)
