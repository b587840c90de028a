"""Beyond GL's filters: EWA, and the debug views of the level of detail.

``textureEWA`` answers the lecture's question "why not average the texels inside the pixel's
footprint?": it does, with Gaussian weights over the ellipse the pixel maps to (Heckbert
1989). The ground truth, the plain average over the pixel's exact inverse-mapped square, is
:meth:`parvo.Framebuffer.resolve` of a supersampled render (see ``docs/filtering.md``).
"""

import numpy as np

from .._kernels import sampling as _k
from ..errors import ShapeError
from .functions import _check

__all__ = ["textureEWA", "lod_view", "level_view", "anisotropy_view", "LEVEL_COLORS"]

# One colour per mip level for level_view (level 0 first), repeating.
LEVEL_COLORS = np.array([
    [0.90, 0.10, 0.10], [0.95, 0.55, 0.05], [0.95, 0.90, 0.10], [0.20, 0.80, 0.20],
    [0.10, 0.75, 0.85], [0.15, 0.30, 0.95], [0.60, 0.20, 0.90], [0.90, 0.30, 0.70],
], np.float32)


def _quads(sampler, uv, name):
    st = _check(sampler, uv, name)
    if len(st) % 4:
        raise ShapeError(f"{name}: coordinates must come in 2x2 quads (a multiple of 4 rows), "
                         f"got {len(st)}")
    return st


def textureEWA(sampler, uv, max_anisotropy=16.0):
    """Elliptical weighted average over each pixel's footprint (needs mip levels).

    The footprint comes from the 2x2 quads of ``uv``, like ``texture``; the sampler's wrap
    modes and border colour apply; its filters do not. ``max_anisotropy`` caps the ellipse's
    eccentricity (longer footprints are widened, i.e. blurred).
    """
    st = _quads(sampler, uv, "textureEWA")
    if not np.isfinite(max_anisotropy) or max_anisotropy < 1:
        raise ShapeError(f"textureEWA: max_anisotropy must be >= 1, got {max_anisotropy!r}")
    from ..pipeline import in_lanes  # (pipeline imports this module)

    data, offs, ws, hs = sampler.packed()
    out = np.empty((len(st), 4), np.float32)
    top = len(sampler._levels) - 1
    q = min(sampler.q, top)
    in_lanes(_k.sample_ewa, data, offs, ws, hs, np.array([sampler.base_level, q], np.int64),
             sampler.state.codes(), sampler.border(), st, float(max_anisotropy), out)
    return out


def _stats(sampler, uv, name):
    from ..pipeline import in_lanes  # (pipeline imports this module)

    st = _quads(sampler, uv, name)
    w, h = sampler.size(0)
    out = np.empty((len(st), 2))
    in_lanes(_k.footprint_stats, st, float(w), float(h), out)
    return out


def _ramp(x):
    """A blue -> green -> yellow -> red ramp for x in [0, 1]."""
    x = np.clip(x, 0.0, 1.0)[:, None]
    stops = np.array([[0.1, 0.2, 0.8], [0.1, 0.8, 0.3], [0.95, 0.9, 0.1], [0.9, 0.1, 0.1]])
    pos = x * 3
    i = np.minimum(pos.astype(int), 2)[:, 0]
    f = pos[:, 0] - i
    return (stops[i] * (1 - f)[:, None] + stops[i + 1] * f[:, None]).astype(np.float32)


def lod_view(sampler, uv, lo=-2.0, hi=8.0):
    """False colour of lambda_base per pixel: blue at ``lo`` ... red at ``hi``.

    Magnified pixels (lambda <= 0) are darkened, so the mag/min boundary shows.
    """
    lam = _stats(sampler, uv, "lod_view")[:, 0]
    rgb = _ramp((lam - lo) / (hi - lo))
    rgb[lam <= 0] *= 0.5
    return np.c_[rgb, np.ones(len(rgb), np.float32)]


def level_view(sampler, uv):
    """The mip level GL's ``texture`` reads at each pixel, one colour per level
    (``LEVEL_COLORS``), blended as *_mipmap_linear blends them."""
    from .functions import textureQueryLod

    x = textureQueryLod(sampler, uv)[:, 0]
    i = np.floor(x).astype(int)
    f = (x - i)[:, None]
    n = len(LEVEL_COLORS)
    rgb = LEVEL_COLORS[i % n] * (1 - f) + LEVEL_COLORS[(i + 1) % n] * f
    return np.c_[rgb, np.ones(len(rgb), np.float32)]


def anisotropy_view(sampler, uv, hi=16.0):
    """False colour of the footprint's anisotropy rho_max / rho_min: blue 1 ... red ``hi``
    (log scale)."""
    ratio = _stats(sampler, uv, "anisotropy_view")[:, 1]
    with np.errstate(divide="ignore"):
        x = np.log2(np.maximum(ratio, 1.0)) / np.log2(hi)
    rgb = _ramp(np.nan_to_num(x, nan=1.0, posinf=1.0))
    return np.c_[rgb, np.ones(len(rgb), np.float32)]
