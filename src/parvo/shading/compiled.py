"""Compiled fragment stages of the built-in programs, for opaque draws.

A :class:`parvo.Program` may carry a ``compiled`` hook: given the uniforms and the varying
layout of a draw, it returns a function that shades a resolved visibility buffer in one
compiled pass (interpolation, the fragment shader and the colour writes fused), or None when
it does not cover the case, and the NumPy shaders run instead. The result is the same bit for
bit either way (``tests/test_compiled.py`` checks it); only the speed differs.

Covered: the ``phong``, ``faceted``, ``toon`` and ``gooch`` programs (either specular model, any lights, one- or
two-sided lighting, local or infinite viewer), ``gouraud``, ``flat`` and ``unlit``, each with a base colour that is
a constant or a texture (specular and emission constant).
"""

import numpy as np

from ..pipeline import pool_threads, thread_pool
from .._kernels.shade import (FACETED, GOOCH, GOURAUD, LANES, PHONG, TOON, UNLIT,
                              shade_visible)
from ..textures import Texture
from .materials import as_material
from .models import light_arrays

__all__ = ["phong_visible", "faceted_visible", "gouraud_visible", "toon_visible",
           "gooch_visible", "unlit_visible"]

_NO_TEXTURE = (np.zeros((1, 4), np.float32), np.zeros(1, np.int64), np.ones(1, np.int64),
               np.ones(1, np.int64), np.zeros(2, np.int64), np.zeros(4, np.int32),
               np.zeros(4, np.float64), np.zeros(4, np.float32))


def _columns(layout, needs):
    """Column starts of the named varyings (name, width, interpolation code), or None."""
    fields = {name: (start, width) for name, start, width, _ in layout.fields}
    cols = []
    for name, width, mode in needs:
        if name not in fields or fields[name][1] != width:
            return None
        start = fields[name][0]
        if np.any(layout.modes[start : start + width] != mode):
            return None
        cols.append(start)
    return cols


def _texture_arrays(tex):
    tex._check_complete()
    data, offs, ws, hs = tex.packed()
    st = tex.state
    return (data, offs, ws, hs, np.array([tex.base_level, tex.q], np.int64), st.codes(),
            st.params(), tex.border())


_LIGHT_FIELDS = ("diffuse_light", "specular_light", "back_diffuse_light",
                 "back_specular_light")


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
    uv = [("uv", 2, 0)] if textured else []
    flat = False
    if program == FACETED:
        cols = _columns(layout, [("eye_position", 3, 0)] + uv)
        cols = None if cols is None else cols[:1] + [0] + (cols[1:] or [0]) + [0] * 4
    elif lit:
        cols = _columns(layout, [("eye_position", 3, 0), ("eye_normal", 3, 0)] + uv)
        cols = None if cols is None else cols[:2] + (cols[2:] or [0]) + [0] * 4
    elif program == GOURAUD:
        light_modes = {layout.modes[start] for name, start, _, _ in layout.fields
                       if name in _LIGHT_FIELDS}
        flat = light_modes == {1}
        mode = 1 if flat else 0
        cols = _columns(layout, uv + [(name, 3, mode) for name in _LIGHT_FIELDS])
        cols = None if cols is None else [0, 0] + (cols[:1] if textured else [0]) + cols[-4:]
    else:
        cols = _columns(layout, uv)
        cols = None if cols is None else [0, 0] + (cols or [0]) + [0] * 4
    if cols is None:
        return None
    cols = np.array(cols, np.int64)
    tex = _texture_arrays(m.base_color) if textured else _NO_TEXTURE
    base = np.zeros(4, np.float32) if textured else m.base_color
    args = (cols, flat, textured, *tex, base, m.specular, m.emission, *light_arrays(lights),
            np.float32(m.shininess), m.specular_model == "phong", bool(_get(u, "local_viewer")),
            bool(_get(u, "two_sided")), int(_get(u, "toon_bands")),
            np.float32(_get(u, "toon_specular_threshold")),
            np.array([_get(u, name) for name in ("gooch_blue", "gooch_yellow", "gooch_alpha",
                                                 "gooch_beta")], np.float32))

    def stage(framebuffer, vis, setup, clipped, state):
        counts = np.zeros((LANES, 2), np.int64)

        def lanes(lane0, step):
            shade_visible(lane0, step, program, vis, setup.IW, setup.vid, setup.prov,
                          setup.bary, setup.front, clipped.varyings, *args, framebuffer.color,
                          state.color_mask, counts)

        threads = pool_threads()
        if threads == 1:
            lanes(0, 1)
        else:
            # Each lane writes only its own rows of pixels: the same image on any thread count.
            list(thread_pool(threads).map(lanes, range(threads), [threads] * threads))
        quads, fragments = counts.sum(axis=0)
        return int(quads), int(fragments)

    return stage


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
