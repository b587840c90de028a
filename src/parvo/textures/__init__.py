"""Texture mapping: textures, mip pyramids, sampler state and GLSL's lookup functions."""

from .functions import (texelFetch, texture, textureGrad, textureLod, textureQueryLod,
                        textureSize)
from .filters import LEVEL_COLORS, anisotropy_view, level_view, lod_view, textureEWA
from .state import MAG_FILTERS, MIN_FILTERS, WRAP_MODES, SamplerState
from .texture import Sampler, Texture, mip_level_count, mip_level_size

__all__ = ["Texture", "Sampler", "SamplerState", "MAG_FILTERS", "MIN_FILTERS", "WRAP_MODES",
           "mip_level_count", "mip_level_size", "texture", "textureLod", "textureGrad",
           "texelFetch", "textureSize", "textureQueryLod", "textureEWA", "lod_view",
           "level_view", "anisotropy_view", "LEVEL_COLORS"]
