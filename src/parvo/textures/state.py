"""Sampler state: filters, wrap modes, LOD parameters and anisotropy (glTexParameter, §8.10).

Names are GL's enums in lower case. :class:`SamplerState` checks them once and keeps the
integer codes the sampling kernels switch on.
"""

from dataclasses import dataclass, replace

import numpy as np

from ..errors import StateError

__all__ = ["MAG_FILTERS", "MIN_FILTERS", "WRAP_MODES", "SamplerState", "MAX_TEXTURE_LOD_BIAS"]

MAG_FILTERS = ("nearest", "linear")
# Code = 2 * (mip filter: 0 none, 1 nearest, 2 linear) + (filter inside a level: 0 nearest,
# 1 linear); the first word of a *_mipmap_* enum filters inside a level, the second between.
MIN_FILTERS = {
    "nearest": 0,
    "linear": 1,
    "nearest_mipmap_nearest": 2,
    "linear_mipmap_nearest": 3,
    "nearest_mipmap_linear": 4,
    "linear_mipmap_linear": 5,
}
# Table 8.20.
WRAP_MODES = ("repeat", "clamp_to_edge", "clamp_to_border", "mirrored_repeat",
              "mirror_clamp_to_edge")
# GL_MAX_TEXTURE_LOD_BIAS (at least 2; Mesa reports 16).
MAX_TEXTURE_LOD_BIAS = 16.0
MAX_ANISOTROPY = 16.0


def _pick(name, value, accepted):
    if not isinstance(value, str) or value.lower() not in accepted:
        raise StateError(
            f"{name}={value!r} is not accepted; accepted: {', '.join(map(repr, accepted))}"
        )
    return value.lower()


def _number(name, value, lo=-np.inf, hi=np.inf):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise StateError(f"{name} must be a number, got {value!r}") from None
    if not (lo <= v <= hi) or np.isnan(v):
        raise StateError(f"{name} must be a number in [{lo}, {hi}], got {value!r}")
    return v


@dataclass(frozen=True)
class SamplerState:
    """GL sampler parameters, checked.

    min_filter : one of MIN_FILTERS (GL's default "nearest_mipmap_linear")
    mag_filter : "nearest" or "linear" (default "linear")
    wrap_s, wrap_t : WRAP_MODES (default "repeat")
    border_color : 4 floats (default transparent black)
    lod_bias, min_lod, max_lod : floats (defaults 0, -1000, 1000)
    max_anisotropy : 1 to 16 (default 1: isotropic)
    """

    min_filter: str = "nearest_mipmap_linear"
    mag_filter: str = "linear"
    wrap_s: str = "repeat"
    wrap_t: str = "repeat"
    border_color: tuple = (0.0, 0.0, 0.0, 0.0)
    lod_bias: float = 0.0
    min_lod: float = -1000.0
    max_lod: float = 1000.0
    max_anisotropy: float = 1.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "min_filter", _pick("min_filter", self.min_filter, tuple(MIN_FILTERS)))
        set_(self, "mag_filter", _pick("mag_filter", self.mag_filter, MAG_FILTERS))
        set_(self, "wrap_s", _pick("wrap_s", self.wrap_s, WRAP_MODES))
        set_(self, "wrap_t", _pick("wrap_t", self.wrap_t, WRAP_MODES))
        bc = np.asarray(self.border_color, np.float64).ravel()
        if bc.size != 4 or not np.all(np.isfinite(bc)):
            raise StateError(f"border_color must be 4 finite numbers, got {self.border_color!r}")
        set_(self, "border_color", tuple(float(c) for c in bc))
        set_(self, "lod_bias", _number("lod_bias", self.lod_bias, -1e6, 1e6))
        set_(self, "min_lod", _number("min_lod", self.min_lod, -1e6, 1e6))
        set_(self, "max_lod", _number("max_lod", self.max_lod, -1e6, 1e6))
        set_(self, "max_anisotropy", _number("max_anisotropy", self.max_anisotropy, 1.0,
                                             MAX_ANISOTROPY))

    @property
    def uses_mipmaps(self):
        return MIN_FILTERS[self.min_filter] >= 2

    def with_(self, **changes):
        """A copy with some parameters changed (checked again)."""
        unknown = set(changes) - set(self.__dataclass_fields__)
        if unknown:
            raise StateError(
                f"unknown sampler parameters {sorted(unknown)}; accepted: "
                f"{sorted(self.__dataclass_fields__)}"
            )
        return replace(self, **changes)

    def codes(self):
        """(min_filter, mag_filter, wrap_s, wrap_t) as int64 kernel codes."""
        return np.array([MIN_FILTERS[self.min_filter], MAG_FILTERS.index(self.mag_filter),
                         WRAP_MODES.index(self.wrap_s), WRAP_MODES.index(self.wrap_t)],
                        np.int64)

    def params(self):
        """(lod_bias, min_lod, max_lod, max_anisotropy) as float64."""
        return np.array([self.lod_bias, self.min_lod, self.max_lod, self.max_anisotropy])
