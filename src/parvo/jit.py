"""Fragment shaders compiled by Numba.

A fragment shader decorated with ``numba.njit`` runs compiled. parvo calls it as it calls a
NumPy shader, on chunks of fragments in 2x2 quads, and it returns ``(F, 4)`` RGBA or
``(F, 3)`` RGB; it can loop over the fragments, so it pays for no temporaries::

    @numba.njit(nogil=True, cache=True)
    def fragment(f, u):
        base = parvo.texture(u.tex, f.uv)            # level of detail from the quads
        out = np.empty((len(f.helper), 4), np.float32)
        for i in range(len(out)):
            d = max(f.normal[i, 0] * u.light[0] + f.normal[i, 1] * u.light[1]
                    + f.normal[i, 2] * u.light[2], 0.0)
            out[i, :3] = base[i, :3] * d
            out[i, 3] = 1.0
        return out

    prog = parvo.Program(vertex, fragment)

What it gets are named tuples, which Numba compiles:

``f`` (:func:`fragment_inputs`)
    every varying by name, ``(F,)`` or ``(F, k)`` float32 (C-contiguous); ``frag_coord``
    ``(F, 4)`` float32, ``front_facing`` and ``helper`` ``(F,)`` bool, ``primitive_id``
    ``(F,)`` int64, as a NumPy shader gets them; ``discarded`` ``(F,)`` bool, all False,
    which the shader sets where it discards (GLSL ``discard``; a NumPy shader calls
    ``f.discard(mask)``).
``u`` (:func:`uniform_inputs`)
    every uniform by name: numbers and bools as they are, arrays as arrays (lists and tuples
    of numbers become arrays), a :class:`parvo.Texture` as its :data:`~parvo.textures.Sampler`
    (a :data:`~parvo.textures.texture.LaneSampler`, with the same fields, for the usual
    mipmapped texture that the vector-lane filters take),
    a :class:`parvo.shading.EyeLights` as its :data:`~parvo.shading.lights.LightArrays`.

Inside the shader, ``parvo.texture``, ``textureLod``, ``textureGrad``, ``textureSize``,
``dFdx``, ``dFdy`` (with their ``Fine`` and ``Coarse`` forms), ``fwidth`` and
``fwidthCoarse``, and :mod:`parvo.shading`'s ``normalize``, ``dot``, ``reflect``,
``lambert``, ``phong``, ``blinn_phong``, ``lighting`` and ``shade`` work on arrays as in a
NumPy shader, with the same results. Numba's default
error model raises ``ZeroDivisionError`` on a float division by zero (a helper fragment's
normal may be zero); ``error_model="numpy"`` gives inf or NaN, as NumPy does. With
``nogil=True`` chunks are shaded on all of parvo's threads at once (see
:func:`parvo.set_num_threads`); without it, one after another. In an opaque draw the loop
over the chunks is compiled as well (:mod:`parvo._kernels.chunks`), once per shader, and
cached with it when the shader is. Under ``NUMBA_DISABLE_JIT=1``
the shader is a plain Python function and gets a NumPy shader's inputs, which it can read the
same way.
"""

import keyword
from collections import namedtuple

import numpy as np

from .errors import ShaderError
from .textures import Texture

__all__ = ["uniform_inputs", "fragment_inputs", "compile_fragment_shader",
           "run_compiled_fragment_shader"]

FRAGMENT_BUILTINS = ("frag_coord", "front_facing", "helper", "primitive_id", "discarded")

# One named-tuple class per set of names, so Numba sees the same type, and compiles the
# shader once, from chunk to chunk and draw to draw. Each is named after its fields
# ("Uniforms_3tex_5scale") and found by that name as an attribute of this module, so it
# pickles, and Numba's cache of a shader (``cache=True``) works in the next process too.
_TUPLES = {}


def _tuple_class(kind, names):
    key = (kind, names)
    if key not in _TUPLES:
        cls = namedtuple(kind, names)
        cls.__name__ = cls.__qualname__ = kind + "_" + "_".join(f"{len(n)}{n}" for n in names)
        cls.__module__ = __name__
        _TUPLES[key] = cls
    return _TUPLES[key]


def __getattr__(name):
    kind, _, rest = name.partition("_")
    if kind in ("Uniforms", "Fragments") and name.startswith(kind + "_"):
        names = []
        while rest:
            digits = len(rest) - len(rest.lstrip("0123456789"))
            if not digits:
                break
            n = int(rest[:digits])
            names.append(rest[digits : digits + n])
            rest = rest[digits + n :].removeprefix("_")
        if _tuple_class(kind, tuple(names)).__name__ == name:
            return _tuple_class(kind, tuple(names))
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _check_name(name, what):
    if not (isinstance(name, str) and name.isidentifier() and not keyword.iskeyword(name)
            and not name.startswith("_")):
        raise ShaderError(f"{what} {name!r} cannot be a field of a compiled shader's inputs: "
                          f"names must be Python identifiers not starting with '_'")


def uniform_inputs(uniforms):
    """The uniforms as a compiled shader gets them: a named tuple (see the module's doc)."""
    from .shading.lights import EyeLights  # here: parvo.shading draws through this module

    values = []
    for name, value in uniforms.items():
        _check_name(name, "uniform")
        if isinstance(value, Texture):
            value = value.shader_sampler()
        elif isinstance(value, EyeLights):
            value = value.arrays()
        elif isinstance(value, (bool, int, float, np.bool_, np.number)):
            pass
        elif isinstance(value, (np.ndarray, list, tuple)) and \
                np.asarray(value).dtype.kind in "biuf":
            value = np.ascontiguousarray(value)
        else:
            raise ShaderError(
                f"uniform {name!r} ({type(value).__name__}) cannot go into a compiled shader; "
                f"accepted: numbers, bools, numeric arrays (or lists and tuples of numbers) "
                f", parvo.Texture and parvo.shading.EyeLights")
        values.append(value)
    return _tuple_class("Uniforms", tuple(uniforms))(*values)


def fragment_inputs(varyings, frag_coord, front_facing, helper, primitive_id):
    """A chunk of fragments as a compiled shader gets it: a named tuple of the varyings (a
    dict name -> array) and the built-in inputs, with ``discarded`` all False."""
    for name in varyings:
        _check_name(name, "varying")
    cls = _tuple_class("Fragments", tuple(varyings) + FRAGMENT_BUILTINS)
    return cls(*varyings.values(), frag_coord, front_facing, helper, primitive_id,
               np.zeros(len(frag_coord), np.bool_))


def _does_not_compile(program, fragments, uniforms, err):
    name = getattr(program.fragment, "__name__", "fragment")
    return ShaderError(f"the compiled fragment shader {name!r} does not compile for its "
                       f"inputs (f: {', '.join(fragments._fields)}; u: "
                       f"{', '.join(uniforms._fields) or 'none'}):\n{err}")


def compile_fragment_shader(program, fragments, uniforms):
    """Compile the shader for inputs of the types of ``fragments`` and ``uniforms`` (before
    compiled code calls it): a :class:`parvo.ShaderError` if it does not compile, or if what
    it returns cannot be an (F, 4) or (F, 3) array of numbers."""
    from numba import typeof, types
    from numba.core.errors import NumbaError, UnsupportedBytecodeError

    sig = (typeof(fragments), typeof(uniforms))
    try:
        program.fragment.compile(sig)
    except (NumbaError, UnsupportedBytecodeError) as err:
        raise _does_not_compile(program, fragments, uniforms, err) from None
    ret = program.fragment.overloads[sig].signature.return_type
    if not (isinstance(ret, types.Array) and ret.ndim == 2
            and isinstance(ret.dtype, (types.Number, types.Boolean))):
        from .fragment import colour_error

        raise colour_error(len(fragments.helper), ret)


def run_compiled_fragment_shader(program, fragments, uniforms):
    """Call the compiled fragment shader; return what it returned and the discard mask.

    A shader Numba cannot compile for these inputs is a :class:`parvo.ShaderError` that says
    why, as Numba does.
    """
    from numba.core.errors import NumbaError, UnsupportedBytecodeError

    try:
        out = program.fragment(fragments, uniforms)
    except (NumbaError, UnsupportedBytecodeError) as err:  # the shader's code: typing,
        # Python that Numba does not compile, lowering
        raise _does_not_compile(program, fragments, uniforms, err) from None
    return out, fragments.discarded
