"""Programs: a vertex shader and a fragment shader, written as Python functions over arrays.

A vertex shader is called once per draw::

    def vertex(v, u):               # v: attributes, u: uniforms (attribute access: v.position)
        return {"gl_Position": v.position @ u.mvp.T, "color": v.color}

It returns ``gl_Position`` as an ``(N, 4)`` array of clip coordinates and any number of named
varyings, each ``(N,)`` or ``(N, k)``. A fragment shader is called on arrays of fragments
(in 2x2 quads, see :mod:`parvo.fragment`) and returns ``(F, 4)`` RGBA or ``(F, 3)`` RGB::

    def fragment(f, u):
        return f.color

Varyings are interpolated perspective-correctly unless the program declares them ``"flat"``
(the provoking vertex's value, the last vertex of a triangle) or ``"noperspective"`` (linear
in window space), like GLSL's interpolation qualifiers.
"""

import numpy as np

from .errors import ShaderError, StateError

__all__ = ["Program", "Inputs", "QUALIFIERS", "is_compiled"]

QUALIFIERS = ("smooth", "flat", "noperspective")
ORDERS = ("C", "F")


def is_compiled(fn):
    """Whether ``fn`` is a function compiled by Numba (a ``numba.njit`` dispatcher)."""
    if not type(fn).__module__.startswith("numba."):
        return False
    from numba.core.dispatcher import Dispatcher

    return isinstance(fn, Dispatcher)


def is_planar(a):
    """Whether ``a`` is a 2-D array in Fortran order and not also in C order: each column's
    values together, as a program of order "F" hands them to its fragment shader."""
    flags = getattr(a, "flags", None)
    return (flags is not None and a.ndim == 2 and flags.f_contiguous
            and not flags.c_contiguous)


def in_order_of(out, a):
    """``out`` (a new array), in Fortran order if ``a`` is planar (:func:`is_planar`): the
    order of a shader-side function's result follows its input's."""
    if is_planar(a) and out.ndim == 2:
        return np.asfortranarray(out)
    return out


class Inputs(dict):
    """A dict whose entries are also attributes: ``v.position`` is ``v["position"]``."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(
                f"no input named {name!r}; available: {', '.join(sorted(self)) or 'none'}"
            ) from None


class Program:
    """A vertex shader and a fragment shader, linked.

    Parameters
    ----------
    vertex : callable ``(attributes, uniforms) -> dict``
        Returns ``"gl_Position"`` ``(N, 4)`` and named varyings ``(N,)`` or ``(N, k)``.
    fragment : callable ``(fragments, uniforms) -> (F, 4) or (F, 3)``
        Gets a :class:`parvo.fragment.Fragments`; may call ``fragments.discard(mask)``. A
        function compiled with ``numba.njit`` runs compiled and gets named tuples instead
        (see :mod:`parvo.jit`).
    qualifiers : dict, optional
        Varying name -> ``"smooth"`` (default), ``"flat"`` or ``"noperspective"``.
    compiled : callable ``(uniforms, varying_layout) -> stage or None``, optional
        A compiled fragment stage for opaque draws, giving the same bits as ``fragment``
        (see :mod:`parvo.shading.compiled`); the built-in programs have one. A stage may have a
        ``kernels()`` method: the [(Numba dispatcher, signature)] it calls, which a process's
        first draw then compiles in a helper process while it runs the stages before. A stage
        with a ``frozen()`` method (the stage with its own copies of the uniforms' arrays)
        and a ``base`` argument (the draw's first id in a visibility buffer shared with other
        draws) can wait to be shaded (:meth:`parvo.Framebuffer.defer`); other stages are
        called during the draw.
    order : ``"C"`` (default) or ``"F"``
        The memory order of the ``(F, k)`` arrays a NumPy fragment shader gets, NumPy's
        names: ``"C"``, each fragment's components together; ``"F"``, each component's
        values together (planar). The values are the same. With ``"F"``, NumPy's
        broadcasting of ``(F, 1)`` against ``(F, k)`` arrays, ``np.where`` and
        ``np.c_`` run several times faster (the inner loop runs over fragments, not over
        k components), and parvo's shader-side functions (``texture``, the lighting models,
        ``normalize``, the derivatives) return Fortran-ordered arrays for Fortran-ordered
        inputs. An expression mixing the two orders is slow (``c * f`` takes 12 times as
        long as ``f * f`` for 64k rows of 3), and an array the shader builds itself with
        ``np.stack(..., -1)`` is C-ordered. NumPy rounds a few operations differently by
        order (matrix-vector products ``a @ v``, ``np.vecdot``, sums over 8 or more
        components), so a shader using them may differ in the last bits. A compiled
        (Numba) fragment shader's arrays are C-ordered.
    """

    def __init__(self, vertex, fragment, qualifiers=None, compiled=None, order="C"):
        if not callable(vertex):
            raise ShaderError(f"vertex must be a callable (attributes, uniforms), got {vertex!r}")
        if not callable(fragment):
            raise ShaderError(
                f"fragment must be a callable (fragments, uniforms), got {fragment!r}"
            )
        if is_compiled(vertex):
            raise ShaderError(
                "the vertex shader must be a Python function over NumPy arrays (it runs once "
                "per draw); only the fragment shader may be compiled with numba.njit"
            )
        qualifiers = dict(qualifiers or {})
        for name, q in qualifiers.items():
            if q not in QUALIFIERS:
                raise StateError(
                    f"qualifiers[{name!r}]={q!r} is not accepted; use one of {QUALIFIERS}"
                )
        if order not in ORDERS:
            raise StateError(f"order={order!r} is not accepted; use one of {ORDERS}")
        if order == "F" and is_compiled(fragment):
            raise ShaderError(
                "order='F' is for NumPy fragment shaders; a compiled fragment shader's arrays "
                "are C-ordered (leave order as 'C')"
            )
        self.vertex = vertex
        self.fragment = fragment
        self.order = order
        self.qualifiers = qualifiers
        self.compiled = compiled
        self.jit = is_compiled(fragment)  # a Numba fragment shader (parvo.jit)

    def qualifier(self, name):
        """The interpolation qualifier of varying ``name``."""
        return self.qualifiers.get(name, "smooth")

    def __repr__(self):
        v = getattr(self.vertex, "__name__", repr(self.vertex))
        f = getattr(self.fragment, "__name__", repr(self.fragment))
        order = f", order={self.order!r}" if self.order != "C" else ""
        return f"Program(vertex={v}, fragment={f}, qualifiers={self.qualifiers}{order})"
