"""Per-fragment operations: depth test, blending and writes into the framebuffer (§17.3).

Two ways through, with the same result as GL's fragment-by-fragment order:

- ``write_visible``: an opaque draw's visibility is already resolved (each pixel has one
  winning fragment, depth written), so each covered fragment's colour is simply stored.
- ``apply_fragment_ops``: fragments in primitive order through the depth test, discard,
  blending (factors of table 17.2, equations of table 17.1) and the colour mask.
"""

import numpy as np

from ._kernels import ops as _k

__all__ = ["write_visible", "clear_uncovered", "apply_fragment_ops"]


def write_visible(framebuffer, quads, q0, q1, rgba, state, old=None, clamp=True):
    """Store the colours ``rgba`` (4 (q1 - q0), 4) of the covered fragments of quads [q0, q1),
    clamped to [0, 1]. With ``old`` (the shape of ``rgba``), the colours they replace are
    kept there: ``write_visible(..., old, state, clamp=False)`` puts them back.

    Pixels have one writer each, so chunks of quads may be written from several threads.
    """
    keep = old if old is not None else np.empty((0, 4), np.float32)
    _k.write_visible(framebuffer.color, quads.qx, quads.qy, quads.mask, q0, q1, rgba, keep,
                     state.color_mask, clamp)


def clear_uncovered(framebuffer, vis, value):
    """The clear colour ``value`` (4,) float32 at the pixels where ``vis`` (H, W) shows no
    triangle: a clear not yet written, after an opaque draw that wrote every channel."""
    from .pipeline import in_lanes  # (pipeline imports this module)

    in_lanes(_k.fill_uncovered, framebuffer.color, vis, value)


def apply_fragment_ops(framebuffer, quads, q0, q1, rgba, discarded, frag_z, state):
    """GL's per-fragment operations for the fragments of quads [q0, q1), in order."""
    blend = state.blend if state.blend is not None else np.zeros(0, np.int32)
    _k.fragment_ops(framebuffer.color, framebuffer.depth, quads.qx, quads.qy, quads.mask, q0, q1,
                    rgba, discarded, frag_z, state.depth_func, state.depth_mask, blend,
                    state.blend_color, state.color_mask)
