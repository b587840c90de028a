"""Compiled fragment stages of the built-in programs, for opaque draws.

A :class:`parvo.Program` may carry a ``compiled`` hook: given the uniforms and the varying
layout of a draw, it returns a function that shades a resolved visibility buffer in one
compiled pass (interpolation, the fragment shader and the colour writes fused), or None when
it does not cover the case, and the NumPy shaders run instead. The result is the same bit for
bit either way (``tests/test_compiled.py`` checks it); only the speed differs.

Covered: the ``phong`` program with either specular model, any lights, one- or two-sided
lighting, local or infinite viewer, and a base colour that is a constant or a texture
(specular and emission constant).
"""

import numpy as np

from .._kernels.shade import LANES, shade_phong
from ..textures import Texture
from .materials import as_material
from .models import light_arrays

__all__ = ["phong_visible"]

_NO_TEXTURE = (np.zeros((1, 4), np.float32), np.zeros(1, np.int64), np.ones(1, np.int64),
               np.ones(1, np.int64), np.zeros(2, np.int64), np.zeros(4, np.int32),
               np.zeros(4, np.float64), np.zeros(4, np.float32))


def _columns(layout, needs):
    """Column starts of the named smooth varyings of the given widths, or None."""
    fields = {name: (start, width) for name, start, width, _ in layout.fields}
    cols = []
    for name, width in needs:
        if name not in fields or fields[name][1] != width:
            return None
        start = fields[name][0]
        if np.any(layout.modes[start : start + width] != 0):
            return None
        cols.append(start)
    return cols


def _texture_arrays(tex):
    tex._check_complete()
    data, offs, ws, hs = tex.packed()
    st = tex.state
    return (data, offs, ws, hs, np.array([tex.base_level, tex.q], np.int64), st.codes(),
            st.params(), tex.border())


def phong_visible(u, layout):
    """The compiled visibility-path stage of :data:`parvo.shading.programs.phong`, or None."""
    from .programs import _get, _lights

    m = as_material(u.get("material"))
    lights = _lights(u)
    if isinstance(m.specular, Texture) or isinstance(m.emission, Texture):
        return None
    textured = isinstance(m.base_color, Texture)
    needs = [("eye_position", 3), ("eye_normal", 3)] + ([("uv", 2)] if textured else [])
    cols = _columns(layout, needs)
    if cols is None:
        return None
    cols = np.array(cols + [0] * (3 - len(cols)), np.int64)
    tex = _texture_arrays(m.base_color) if textured else _NO_TEXTURE
    base = np.zeros(4, np.float32) if textured else m.base_color
    args = (cols, textured, *tex, base, m.specular, m.emission, *light_arrays(lights),
            np.float32(m.shininess), m.specular_model == "phong", bool(_get(u, "local_viewer")),
            bool(_get(u, "two_sided")))

    def stage(framebuffer, vis, setup, clipped, state):
        counts = np.zeros((LANES, 2), np.int64)
        shade_phong(vis, setup.IW, setup.vid, setup.bary, setup.front, clipped.varyings,
                    *args, framebuffer.color, state.color_mask, counts)
        quads, fragments = counts.sum(axis=0)
        return int(quads), int(fragments)

    return stage
