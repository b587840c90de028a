"""Textures: images, their mip pyramids, and the GL texture parameters that go with them.

A :class:`Texture` holds levels 0, 1, ... as (h, w, 4) float32 arrays stored as GL stores them,
row 0 at t = 0 (the image's bottom row). Images come in top row first, as from Pillow, and are
flipped once here. Fewer than 4 channels expand as GL's formats do: R -> (R, 0, 0, 1),
RG -> (R, G, 0, 1), RGB -> (R, G, B, 1). uint8 texels become c / 255 (normalized, §2.3.5).
"""

from collections import namedtuple

import numpy as np

from ..errors import ShapeError, StateError
from .state import SamplerState

__all__ = ["Texture", "Sampler", "mip_level_count", "mip_level_size", "box_downsample",
           "srgb_to_linear", "linear_to_srgb"]

MAX_TEXTURE_SIZE = 16384

#: A texture as the sampling kernels and compiled shaders take it (:meth:`Texture.sampler_arrays`).
Sampler = namedtuple("Sampler", "data offs ws hs levels codes params border")
#: A :data:`Sampler` as a compiled shader gets it for a texture whose every sample takes the
#: vector-lane filters (``_kernels.sampling.filters_in_lanes``): the same fields, as a type of
#: its own, so that the shader's ``texture`` is compiled with those filters alone.
LaneSampler = namedtuple("LaneSampler", Sampler._fields)


def mip_level_count(width, height):
    """floor(log2(max(w, h))) + 1 (§8.14.3)."""
    return int(np.floor(np.log2(max(width, height)))) + 1


def mip_level_size(width, height, level):
    """max(1, floor(w / 2^i)) x max(1, floor(h / 2^i)): the floor rule (§8.14.3)."""
    return max(1, width >> level), max(1, height >> level)


def srgb_to_linear(c):
    """The sRGB decoding of §8.24 (eq. 8.17), elementwise on [0, 1] values."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    """The sRGB encoding (eq. 17.1), elementwise on [0, 1] values."""
    c = np.clip(np.asarray(c, np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)


def _box_weights(n_src, n_dst):
    """(n_dst, n_src) weights: dst texel i averages the source interval it covers.

    For even sizes this is the 2-to-1 box filter; for odd ones (the floor rule leaves a
    texel over) each destination texel integrates 2 + 1/n_dst source texels.
    """
    edges = np.arange(n_dst + 1) * (n_src / n_dst)
    lo, hi = edges[:-1, None], edges[1:, None]
    j = np.arange(n_src)[None, :]
    return (np.clip(np.minimum(hi, j + 1) - np.maximum(lo, j), 0, None) / (hi - lo))


def box_downsample(image, width, height):
    """Box-filter ``image`` (h, w, C) down to (height, width, C): the next mip level.

    The weights of :func:`_box_weights` along each axis, contracted with the image. Where
    each axis halves an even size (or stays 1 texel), each sum has two terms, 0.5 a + 0.5 b,
    formed directly in O(hw), over the rows first when h >= w, else over the columns first:
    the contraction's order, so the same bits (a test compares them). They are formed as
    (a + b) 0.5, the same number: halving is exact for the float64 of any float32 texel,
    which is never subnormal in float64, however many levels down. Returns float64; a
    float32 ``image`` is read as float64 as it is summed.
    """
    img = np.asarray(image)
    if img.dtype != np.float32:
        img = img.astype(np.float64, copy=False)
    h, w = img.shape[:2]
    if all(n == 2 * m or n == m == 1 for n, m in ((h, height), (w, width))):
        out = img
        for axis in ((0, 1) if h >= w else (1, 0)):
            if out.shape[axis] != (height, width)[axis]:
                a, b = (out[0::2], out[1::2]) if axis == 0 else (out[:, 0::2], out[:, 1::2])
                out = np.add(a, b, dtype=np.float64)
                out *= 0.5
        if out is img:
            return np.add(img, 0.0, dtype=np.float64)
        out += 0.0  # -0 as +0, as the contraction's sums from +0 give it
        return out
    img = img.astype(np.float64, copy=False)
    wy = _box_weights(h, height)
    wx = _box_weights(w, width)
    return np.einsum("yi,ijc,xj->yxc", wy, img, wx, optimize=True)


def _as_level(image, name):
    """Check one image, return (h, w, 4) float32 bottom row first and its channel count."""
    a = np.asarray(image)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or not 1 <= a.shape[2] <= 4:
        raise ShapeError(
            f"{name} must be an (H, W) or (H, W, C) image with 1 to 4 channels, got shape "
            f"{np.shape(image)}"
        )
    h, w, c = a.shape
    if not (1 <= h <= MAX_TEXTURE_SIZE and 1 <= w <= MAX_TEXTURE_SIZE):
        raise ShapeError(
            f"{name} must be 1 to {MAX_TEXTURE_SIZE} texels on each side, got {w}x{h}"
        )
    if a.dtype == np.uint8:
        f = a.astype(np.float32) / np.float32(255)
    elif a.dtype in (np.float32, np.float64, np.float16):
        f = a.astype(np.float32)
        if not np.all(np.isfinite(f)):
            raise ShapeError(f"{name} has non-finite texels (NaN or infinity)")
    else:
        raise ShapeError(f"{name} must be uint8 or float32 (float64 is converted), got dtype "
                         f"{a.dtype}")
    out = np.zeros((h, w, 4), np.float32)
    out[..., 3] = 1.0
    out[..., :c] = f
    return np.ascontiguousarray(out[::-1]), c


class Texture:
    """A 2D texture: mip levels and texture parameters, usable as a sampler in shaders.

    Parameters
    ----------
    image : (H, W) or (H, W, C) array, C in 1..4, uint8 or float32; top row first
        Level 0. See :meth:`from_file` for image files and :meth:`from_levels` for a pyramid
        given level by level.
    mipmaps : bool or "srgb"
        Build the pyramid as glGenerateMipmap would (box filter, floor rule); "srgb" decodes
        sRGB, filters in linear light and encodes again.
    base_level, max_level : int
        GL_TEXTURE_BASE_LEVEL / GL_TEXTURE_MAX_LEVEL (defaults 0 and 1000).
    **sampler : SamplerState fields
        min_filter, mag_filter, wrap_s, wrap_t, border_color, lod_bias, min_lod, max_lod,
        max_anisotropy. GL's default min_filter, "nearest_mipmap_linear", needs mipmaps; a
        texture without them defaults to "linear" instead of GL's silent black.
    """

    def __init__(self, image, *, mipmaps=False, base_level=0, max_level=1000, **sampler):
        level0, self.channels = _as_level(image, "image")
        self._levels = [level0]
        self._packed = None
        self._sampler = None  # (key, packed, sampler_arrays(), takes_lane_filters() or None)
        if mipmaps not in (False, True, "srgb"):
            raise StateError(f"mipmaps must be False, True or 'srgb', got {mipmaps!r}")
        if mipmaps:
            self.generate_mipmaps(srgb=mipmaps == "srgb")
        if "min_filter" not in sampler and not mipmaps:
            sampler["min_filter"] = "linear"
        self._set_state(base_level, max_level, sampler)
        self._check_complete()

    # Construction ------------------------------------------------------------------------

    @classmethod
    def from_file(cls, path, **kwargs):
        """Load an image file with Pillow (8-bit; grey images become grey RGB(A))."""
        from PIL import Image

        try:
            img = Image.open(path)
            img.load()
        except (OSError, ValueError) as e:
            raise ShapeError(f"cannot read image {str(path)!r}: {e}") from None
        mode = {"L": "RGB", "LA": "RGBA", "P": "RGBA", "1": "RGB", "I;16": "RGB",
                "CMYK": "RGB", "YCbCr": "RGB"}.get(img.mode, img.mode)
        if mode not in ("RGB", "RGBA"):
            mode = "RGBA"
        return cls(np.asarray(img.convert(mode)), **kwargs)

    @classmethod
    def from_levels(cls, levels, **kwargs):
        """A texture whose levels are given one by one (glTexImage2D per level).

        ``levels[i]`` is level i, each of the size the floor rule gives (the classic
        coloured-levels texture). ``max_level`` defaults to the last level given.
        """
        if not isinstance(levels, (list, tuple)) or not levels:
            raise ShapeError("levels must be a non-empty list of images, level 0 first")
        kwargs.setdefault("max_level", len(levels) - 1)
        min_filter = kwargs.pop("min_filter", "nearest_mipmap_linear")
        # base_level is set once every level is there (it may name a level above 0).
        base_level = kwargs.pop("base_level", 0)
        tex = cls(levels[0], min_filter="linear", **kwargs)
        for i, image in enumerate(levels[1:], start=1):
            tex.set_level(i, image)
        return tex.with_params(min_filter=min_filter, base_level=base_level)

    def set_level(self, level, image):
        """glTexImage2D: set mip level ``level`` (its size must follow the floor rule)."""
        n = mip_level_count(self.width, self.height)
        if not isinstance(level, (int, np.integer)) or not 1 <= level < n:
            raise ShapeError(f"level must be an integer in [1, {n - 1}] for a "
                             f"{self.width}x{self.height} texture, got {level!r}")
        data, _ = _as_level(image, f"level {level}")
        want = mip_level_size(self.width, self.height, level)
        if (data.shape[1], data.shape[0]) != want:
            raise ShapeError(f"level {level} of a {self.width}x{self.height} texture must be "
                             f"{want[0]}x{want[1]}, got {data.shape[1]}x{data.shape[0]}")
        while len(self._levels) <= level:
            self._levels.append(None)
        self._levels[level] = data
        self._packed = None

    def generate_mipmaps(self, srgb=False):
        """glGenerateMipmap: levels 1 .. n - 1 by box filtering (sRGB-correct if asked)."""
        n = mip_level_count(self.width, self.height)
        prev = self._levels[0]  # float32: box_downsample reads it as float64
        if srgb:
            prev = prev.astype(np.float64)
            prev = np.concatenate([srgb_to_linear(prev[..., :3]), prev[..., 3:]], axis=-1)
        levels = [self._levels[0]]
        for i in range(1, n):
            w, h = mip_level_size(self.width, self.height, i)
            prev = box_downsample(prev, w, h)
            out = prev
            if srgb:
                out = np.concatenate([linear_to_srgb(prev[..., :3]), prev[..., 3:]], axis=-1)
            levels.append(np.ascontiguousarray(out, dtype=np.float32))
        self._levels = levels
        self._packed = None
        return self

    def _set_state(self, base_level, max_level, sampler):
        for name, v in (("base_level", base_level), ("max_level", max_level)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise StateError(f"{name} must be a non-negative integer, got {v!r}")
        if base_level > max_level:
            raise StateError(f"base_level ({base_level}) must not exceed max_level "
                             f"({max_level})")
        unknown = set(sampler) - set(SamplerState.__dataclass_fields__)
        if unknown:
            raise StateError(f"unknown texture parameters {sorted(unknown)}; accepted: "
                             f"mipmaps, base_level, max_level, "
                             f"{', '.join(sorted(SamplerState.__dataclass_fields__))}")
        self.base_level = int(base_level)
        self.max_level = int(max_level)
        self.state = SamplerState(**sampler)

    def with_params(self, **params):
        """A texture sharing these levels with some parameters changed (a sampler object)."""
        t = object.__new__(Texture)
        t.__dict__.update(self.__dict__)
        t._levels = list(self._levels)
        base = params.pop("base_level", self.base_level)
        top = params.pop("max_level", self.max_level)
        fields = {k: getattr(self.state, k) for k in SamplerState.__dataclass_fields__}
        fields.update(params)
        t._set_state(base, top, fields)
        t._check_complete()
        return t

    # Queries ---------------------------------------------------------------------------

    @property
    def width(self):
        return self._levels[0].shape[1]

    @property
    def height(self):
        return self._levels[0].shape[0]

    @property
    def levels(self):
        """The levels present, as (h, w, 4) float32 arrays, row 0 at t = 0."""
        return [lv for lv in self._levels if lv is not None]

    def level_image(self, level=0):
        """Level ``level`` as an image, top row first, (h, w, 4) float32."""
        return self._levels[level][::-1].copy()

    @property
    def q(self):
        """The last level sampled: min(p, max_level), p = base + floor(log2 of its size)."""
        w, h = mip_level_size(self.width, self.height, self.base_level)
        p = self.base_level + mip_level_count(w, h) - 1
        return min(p, self.max_level)

    def border(self):
        """The border colour as sampled: channels the texture lacks read as GL's formats
        define them (G, B = 0, A = 1), like its texels (§8.14.2)."""
        c = np.array(self.state.border_color, np.float64)
        c[self.channels:3] = 0.0
        if self.channels < 4:
            c[3] = 1.0
        return c

    def size(self, lod=0):
        """textureSize: (w, h) of level base_level + lod."""
        return mip_level_size(self.width, self.height, self.base_level + lod)

    def _check_complete(self):
        """Raise a clear error where GL would silently sample black (§8.17)."""
        n = mip_level_count(self.width, self.height)
        if self.base_level >= n or self.base_level >= len(self._levels) \
                or self._levels[self.base_level] is None:
            raise StateError(f"base_level {self.base_level} has no image; this texture has "
                             f"levels {[i for i, lv in enumerate(self._levels) if lv is not None]}")
        if not self.state.uses_mipmaps:
            return
        missing = [i for i in range(self.base_level, self.q + 1)
                   if i >= len(self._levels) or self._levels[i] is None]
        if missing:
            raise StateError(
                f"min_filter={self.state.min_filter!r} samples mip levels {self.base_level} to "
                f"{self.q}, but levels {missing} are missing; build them with "
                "Texture(image, mipmaps=True), tex.generate_mipmaps(), or set_level(), or use "
                "min_filter='linear' or 'nearest'"
            )

    def packed(self):
        """(data (total, 4) float32, offs, ws, hs (L,) int64) for the sampling kernels."""
        if self._packed is None:
            self._check_complete()
            present = [lv if lv is not None else np.zeros((1, 1, 4), np.float32)
                       for lv in self._levels]
            offs = np.cumsum([0] + [lv.shape[0] * lv.shape[1] for lv in present[:-1]])
            data = np.concatenate([lv.reshape(-1, 4) for lv in present])
            ws = np.array([lv.shape[1] for lv in present], np.int64)
            hs = np.array([lv.shape[0] for lv in present], np.int64)
            self._packed = (data, offs.astype(np.int64), ws, hs)
        return self._packed

    def sampler_arrays(self):
        """What the filtering kernels take, a :data:`Sampler`: data, offs, ws, hs
        (:meth:`packed`), levels (base_level, q), the sampler's codes and params, and the
        border colour. Kept until the levels or the parameters change (a shader calls it
        once a chunk)."""
        key = (self.base_level, self.max_level, self.state, self.channels)
        kept = self._sampler
        if kept is not None and kept[0] == key and kept[1] is self._packed:
            return kept[2]
        self._check_complete()
        data, offs, ws, hs = packed = self.packed()
        arrays = Sampler(data, offs, ws, hs, np.array([self.base_level, self.q], np.int64),
                         self.state.codes(), self.state.params(), self.border())
        self._sampler = (key, packed, arrays, None)
        return arrays

    def takes_lane_filters(self):
        """Whether every sample takes the vector-lane filters
        (:func:`parvo._kernels.sampling.filters_in_lanes` of :meth:`sampler_arrays`), kept
        with them."""
        from .._kernels.sampling import filters_in_lanes  # (the kernels import this package)

        arrays = self.sampler_arrays()
        key, packed, _, lanes = self._sampler
        if lanes is None:
            lanes = filters_in_lanes(arrays)
            self._sampler = (key, packed, arrays, lanes)
        return lanes

    def shader_sampler(self):
        """:meth:`sampler_arrays` for a compiled shader: a :data:`LaneSampler` where every
        sample takes the vector-lane filters, else the :data:`Sampler`."""
        arrays = self.sampler_arrays()
        return LaneSampler(*arrays) if self.takes_lane_filters() else arrays

    def __repr__(self):
        return (f"Texture({self.width}x{self.height}, {self.channels} channels, "
                f"{len(self.levels)} levels, min_filter={self.state.min_filter!r}, "
                f"mag_filter={self.state.mag_filter!r}, wrap=({self.state.wrap_s!r}, "
                f"{self.state.wrap_t!r}))")
