"""Compiled fragment stages of the built-in programs, for opaque draws.

A :class:`parvo.Program` may carry a ``compiled`` hook: given the uniforms and the varying
layout of a draw, it returns a function that shades a resolved visibility buffer in one
compiled pass (interpolation, the fragment shader and the colour writes fused), or None when
it does not cover the case, and the NumPy shaders run instead. The result is the same bit for
bit either way (``tests/test_compiled.py`` checks it); only the speed differs.

Covered: every built-in program (``phong``, ``faceted``, ``toon`` and ``gooch`` with either
specular model, any lights, one- or two-sided lighting, local or infinite viewer; ``gouraud``,
``flat`` and ``unlit``), each with a base colour that is a constant or a texture (specular and
emission constant).

A stage's signature is known from the uniforms and the varying layout, before the arrays it
shades exist (:meth:`_Stage.kernels`): on a process's first draw, a stage not in Numba's cache
is compiled by a helper process (:mod:`parvo._kernels.ahead`) while the draw compiles the
stages before it.
"""

import numba
import numpy as np
from numba import types

from ..pipeline import in_lanes, pool_threads
from .._kernels.shade import (FACETED, GOOCH, GOURAUD, LANES, PHONG, TOON, UNLIT, kernel_tag,
                              sampler_tag, shade_visible, stage_scratch)
from ..textures import Texture
from .materials import as_material
from .models import light_arrays

__all__ = ["phong_visible", "faceted_visible", "gouraud_visible", "toon_visible",
           "gooch_visible", "unlit_visible"]

# The sampler arrays of a draw without a texture: of the dtypes Texture.sampler_arrays gives,
# so that with the same tags the stage compiled for a textured draw serves it too.
_NO_TEXTURE = (np.zeros((1, 4), np.float32), np.zeros(1, np.int64), np.ones(1, np.int64),
               np.ones(1, np.int64), np.zeros(2, np.int64), np.zeros(4, np.int64),
               np.zeros(4, np.float64), np.zeros(4, np.float64))
_NO_CLEAR = np.zeros(0, np.float32)  # shade_visible's clear colour when there is none
_COPIED = 1 << 20  # bytes: the largest array of a stage that _Stage.frozen copies
# The sampler tags (shade.sampler_tag) of the stages this process has shaded with. A draw
# without a texture reads no texel, so either tag gives it the same pixels: it takes the
# general filters' tag where a textured draw has needed it and no draw the vector-lane tag,
# so that the stage (and its row gathering) compiled for the textured draw serves it too.
_SHADED_TAGS = set()


#: The light the vertex processor passes to gouraud's and flat's fragment shader.
LIGHT_VARYINGS = ("diffuse_light", "specular_light", "back_diffuse_light",
                  "back_specular_light")
# The varyings the kernel reads, in the order of its ``cols`` (uv 2 wide, the others 3).
_SLOTS = ("eye_position", "eye_normal", "uv") + LIGHT_VARYINGS


def _columns(layout, needs):
    """``cols`` for the kernel: the column start of each slot in ``needs`` (a dict name ->
    interpolation code), 0 for the others; None if a needed varying is missing, of another
    width or interpolated otherwise."""
    fields = {name: (start, width) for name, start, width, _ in layout.fields}
    cols = []
    for name in _SLOTS:
        if name not in needs:
            cols.append(0)
            continue
        start, width = fields.get(name, (0, 0))
        if width != (2 if name == "uv" else 3) or \
                np.any(layout.modes[start : start + width] != needs[name]):
            return None
        cols.append(start)
    return np.array(cols, np.int64)


def _stage(program, u, layout):
    """The compiled stage of a built-in fragment shader for these uniforms, or None."""
    from .lights import pack_lights
    from .programs import _get, _lights

    m = as_material(u.get("material"))
    # Only phong, faceted, toon and gooch read the lights in the fragment shader.
    lit = program in (PHONG, FACETED, TOON, GOOCH)
    lights = _lights(u) if lit else pack_lights([], np.eye(4))
    if isinstance(m.specular, Texture) or isinstance(m.emission, Texture):
        return None
    textured = isinstance(m.base_color, Texture)
    needs = {"uv": 0} if textured else {}
    flat = False
    if program == FACETED:
        needs.update(eye_position=0)
    elif lit:
        needs.update(eye_position=0, eye_normal=0)
    elif program == GOURAUD:
        # gouraud's light varyings are smooth, flat's are flat (the provoking vertex's).
        modes = {layout.modes[start] for name, start, _, _ in layout.fields
                 if name in LIGHT_VARYINGS}
        flat = modes == {1}
        needs.update({name: 1 if flat else 0 for name in LIGHT_VARYINGS})
    cols = _columns(layout, needs)
    if cols is None:
        return None
    tex = m.base_color.sampler_arrays() if textured else _NO_TEXTURE
    base = np.zeros(4, np.float32) if textured else m.base_color
    args = (cols, flat, textured, *tex, base, m.specular, m.emission, *light_arrays(lights),
            np.array([m.shininess], np.float32), m.specular_model == "phong",
            bool(_get(u, "local_viewer")), bool(_get(u, "two_sided")), int(_get(u, "toon_bands")),
            np.float32(_get(u, "toon_specular_threshold")),
            np.array([_get(u, name) for name in ("gooch_blue", "gooch_yellow", "gooch_alpha",
                                                 "gooch_beta")], np.float32))

    return _Stage(program, args, sampler_tag(tex) if textured else _untextured_tag())


def _untextured_tag():
    lanes, general = sampler_tag(None), ()
    return general if general in _SHADED_TAGS and lanes not in _SHADED_TAGS else lanes


# The types of what a draw gives the stage besides the uniforms' arrays, for compiling it
# before they exist: the visibility buffer and the draw's first id in it; TriangleSetup's
# start, ntx, IW, vid, prov, bary and front; the clipped varyings; then the colour buffer, the
# colour mask, the clear colour, the counts, the lanes' claim counter, the 8-bit image and the
# threads' scratch (a test checks them against a draw's).
_DRAW_TYPES = (types.Array(types.int32, 2, "C"), types.int64, types.Array(types.int64, 1, "C"),
               types.int64, types.Array(types.float64, 2, "C"), types.Array(types.int64, 2, "C"),
               types.Array(types.int64, 1, "C"), types.Array(types.float64, 2, "C"),
               types.Array(types.bool_, 1, "C"), types.Array(types.float32, 2, "C"))
_OUT_TYPES = (types.Array(types.float32, 3, "C"), types.Array(types.bool_, 1, "C"),
              types.Array(types.float32, 1, "C"), types.Array(types.int64, 2, "C"),
              types.Array(types.int64, 1, "C"), types.Array(types.uint8, 3, "C"))
_NO_IMAGE = np.zeros((0, 0, 4), np.uint8)  # shade_visible's 8-bit image when there is none
_SCRATCH_TYPE = numba.typeof(stage_scratch(1, 1))  # and the type of its scratch


class _Stage:
    """The compiled stage of one draw: call it with (framebuffer, vis, setup, clipped,
    state[, base[, image]]): ``base`` + t is the draw's triangle t in ``vis``; ``image``, (H,
    W, 4) uint8, gets the colour buffer's 8-bit image (``Framebuffer.to_array``) as the
    stage shades it, when no draw writes the colours after this one."""

    def __init__(self, program, args, sampler):
        self.program, self.args = program, args
        self.kernel, self.sampler = kernel_tag(program), sampler

    def signature(self):
        """The Numba signature of the stage's :func:`shade_visible` call."""
        head = (self.program, self.kernel, self.sampler)
        return ((types.int64, types.int64) + tuple(numba.typeof(a) for a in head) + _DRAW_TYPES
                + tuple(numba.typeof(a) for a in self.args) + _OUT_TYPES + (_SCRATCH_TYPE,))

    def frozen(self):
        """This stage with copies of the arrays it got from the uniforms (a texture's texels
        only when small: a texture keeps its own), for a draw whose shading waits: an array
        changed after the draw does not change what it draws, as a GL draw keeps the
        uniforms it was given."""
        args = tuple(a.copy() if isinstance(a, np.ndarray) and a.nbytes <= _COPIED else a
                     for a in self.args)
        return _Stage(self.program, args, self.sampler)

    def kernels(self):
        """[(kernel, signature)] that the stage calls: for compiling them ahead
        (:mod:`parvo._kernels.ahead`) before the draw's arrays exist."""
        return [(shade_visible, self.signature())]

    def __call__(self, framebuffer, vis, setup, clipped, state, base=0, image=None):
        counts = np.zeros((LANES, 2), np.int64)
        # A clear not yet written is written by the stage, over each row just before the
        # row's fragments, when every channel is written (else before the draw).
        if all(state.color_mask):
            color, clear = framebuffer.take_color_clear()
        else:
            color, clear = framebuffer.color, None
        if clear is None:
            clear = _NO_CLEAR

        _SHADED_TAGS.add(self.sampler)
        # Each lane writes only its own rows of pixels: the same image on any thread count.
        step = pool_threads()
        in_lanes(shade_visible, self.program, self.kernel, self.sampler, vis, base,
                 setup.start, setup.ntx, setup.IW, setup.vid, setup.prov, setup.bary, setup.front,
                 clipped.varyings, *self.args, color, state.color_mask, clear, counts,
                 np.zeros(1, np.int64), _NO_IMAGE if image is None else image,
                 stage_scratch(step, vis.shape[1]), threads=step)
        quads, fragments = counts.sum(axis=0)
        return int(quads), int(fragments)


def _hook(program, name):
    def hook(u, layout):
        return _stage(program, u, layout)

    hook.__name__ = hook.__qualname__ = f"{name}_visible"
    hook.__doc__ = f"The compiled stage of :data:`parvo.shading.programs.{name}`, or None."
    return hook


phong_visible = _hook(PHONG, "phong")
faceted_visible = _hook(FACETED, "faceted")
gouraud_visible = _hook(GOURAUD, "gouraud")  # and flat: the same shader, flat light
toon_visible = _hook(TOON, "toon")
gooch_visible = _hook(GOOCH, "gooch")
unlit_visible = _hook(UNLIT, "unlit")
