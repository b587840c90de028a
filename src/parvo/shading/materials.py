"""Materials: what a surface does with the light that reaches it.

A :class:`Material` holds the reflectances the lighting models multiply the light by. Each
colour channel is a constant colour or a :class:`parvo.Texture`, sampled with the mesh's
texture coordinates (the ``uv`` attribute) in the fragment shader::

    Material(base_color=(0.8, 0.2, 0.2), specular=(1, 1, 1), shininess=64)
    Material(base_color=parvo.Texture(image, mipmaps=True), specular=0.3)
"""

import numpy as np

from ..errors import ShapeError, StateError
from ..textures import Texture, texture
from .models import SPECULAR_MODELS

__all__ = ["Material", "as_material"]

_COLOR_CHANNELS = ("base_color", "specular", "emission")


def _channel(name, value, widths):
    if isinstance(value, Texture):
        return value
    if isinstance(value, (bool, np.bool_)):
        raise ShapeError(f"Material: {name} must be a colour or a parvo.Texture, got {value!r}")
    a = np.asarray(value)
    if a.dtype.kind not in "iuf" or not (a.ndim == 0 or (a.ndim == 1 and len(a) in widths)):
        accepted = " or ".join(f"{k} numbers" for k in widths)
        raise ShapeError(f"Material: {name} must be a grey level, {accepted} (linear RGB"
                         f"{'A' if 4 in widths else ''}) or a parvo.Texture, got {value!r}")
    a = a.astype(np.float32)
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ShapeError(f"Material: {name} must be finite and non-negative, got {value!r}")
    if a.ndim == 0:
        a = np.full(3, a, np.float32)
    if len(a) == 3 and 4 in widths:
        a = np.r_[a, np.float32(1.0)]
    return a


class Material:
    """Surface reflectances for the built-in programs and :func:`parvo.shading.shade`.

    Parameters
    ----------
    base_color : grey, (3,) RGB, (4,) RGBA or Texture, default 0.8 grey
        Diffuse and ambient reflectance k_d; its alpha is the output alpha. From a texture,
        RGBA is sampled with ``texture(tex, uv)``.
    specular : grey, (3,) or Texture, default 0.5 grey
        Specular reflectance k_s (a texture's RGB).
    shininess : float > 0, default 32
        The specular exponent.
    emission : grey, (3,) or Texture, default black
        Light the surface gives off itself, added unlit.
    specular_model : "blinn_phong" (default) or "phong"
        The highlight of the lit programs: Blinn's halfway vector or Phong's reflection vector.

    Raises
    ------
    StateError
        For an unknown parameter (the message lists the accepted ones).
    ShapeError
        For a value of the wrong shape or range.
    """

    PARAMETERS = ("base_color", "specular", "shininess", "emission", "specular_model")

    def __init__(self, base_color=(0.8, 0.8, 0.8), specular=(0.5, 0.5, 0.5), shininess=32.0,
                 emission=(0.0, 0.0, 0.0), specular_model="blinn_phong", **unknown):
        if unknown:
            raise StateError(f"Material: unknown parameter(s) {sorted(unknown)}; accepted: "
                             f"{', '.join(self.PARAMETERS)}")
        self.base_color = _channel("base_color", base_color, (3, 4))
        self.specular = _channel("specular", specular, (3,))
        self.emission = _channel("emission", emission, (3,))
        s = np.asarray(shininess)
        if isinstance(shininess, (bool, np.bool_)) or s.ndim != 0 or s.dtype.kind not in "iuf" \
                or not np.isfinite(s) or s <= 0:
            raise ShapeError(f"Material: shininess must be a number > 0 (a constant; the "
                             f"specular exponent), got {shininess!r}")
        self.shininess = float(s)
        if specular_model not in SPECULAR_MODELS:
            raise StateError(f"Material: specular_model {specular_model!r} is not accepted; use "
                             f"one of {SPECULAR_MODELS}")
        self.specular_model = specular_model

    @property
    def textures(self):
        """The names of the channels given as textures."""
        return tuple(c for c in _COLOR_CHANNELS if isinstance(getattr(self, c), Texture))

    def check_uv(self, attributes, program="this program"):
        """Raise a clear error if a texture channel has no texture coordinates to sample with.

        ``attributes`` are the vertex shader's inputs; returns whether ``uv`` is needed.
        """
        if not self.textures:
            return False
        uv = attributes.get("uv") if hasattr(attributes, "get") else None
        if uv is None:
            raise ShapeError(
                f"{program}: material {', '.join(self.textures)} "
                f"{'is a' if len(self.textures) == 1 else 'are'} parvo.Texture, sampled at the "
                "mesh's texture coordinates, but the draw has no 'uv' attribute (attributes "
                f"given: {', '.join(sorted(attributes)) or 'none'}); give the mesh uvs or use "
                "constant colours")
        return True

    def sample(self, channel, uv=None):
        """One channel at fragments: ``(F, k)`` from a texture (``uv`` (F, 2) in quad order,
        as a fragment shader gets it), or the constant ``(k,)`` colour. ``base_color`` is RGBA,
        the others RGB."""
        value = getattr(self, channel)
        if isinstance(value, Texture):
            if uv is None:
                raise ShapeError(f"Material: {channel} is a texture and needs uv coordinates")
            rgba = texture(value, uv)
            return rgba if channel == "base_color" else rgba[:, :3]
        return value

    def __repr__(self):
        def show(v):
            return "Texture" if isinstance(v, Texture) else tuple(np.round(v, 4).tolist())
        return (f"Material(base_color={show(self.base_color)}, specular={show(self.specular)}, "
                f"shininess={self.shininess:g}, emission={show(self.emission)}, "
                f"specular_model={self.specular_model!r})")


def as_material(value):
    """A :class:`Material` from a Material, a dict of its parameters, or None (the default)."""
    if value is None:
        return Material()
    if isinstance(value, Material):
        return value
    if isinstance(value, dict):
        return Material(**value)
    raise ShapeError(f"material must be a parvo.shading.Material or a dict of its parameters "
                     f"({', '.join(Material.PARAMETERS)}), got {type(value).__name__}")
