"""The framebuffer: an RGBA colour buffer and a depth buffer.

Colour is float32 RGBA holding values in [0, 1], like GL's normalized colour buffers; depth is
float32 in [0, 1]. Inside, rows are window y (row 0 is the bottom, as in GL); everything that
reads or writes images (``to_array``, ``save``, ``depth_array``) is top row first, as Pillow,
imageio and matplotlib expect.
"""

import numpy as np

from .errors import ShapeError

__all__ = ["Framebuffer", "MAX_SIZE"]

# The largest width or height accepted (GL_MAX_FRAMEBUFFER_WIDTH is at least 16384).
MAX_SIZE = 16384
# At most this many draws wait to be shaded (Framebuffer.defer), with at most this many
# triangles in all (about 250 bytes each while they wait): the next one shades them first.
WAITING_DRAWS = 64
WAITING_IDS = 1 << 21


def pixel_buffer(shape, dtype, fill=None):
    """An array for a buffer of pixels (C order) that starts on a 64-byte cache line, filled
    with ``fill`` unless None. Threads then write neighbouring tiles without sharing a line: a
    64-pixel row of a tile is whole lines (NumPy's large arrays start 16 bytes into one)."""
    dtype = np.dtype(dtype)
    n = int(np.prod(shape)) * dtype.itemsize
    raw = np.empty(n + 64, np.uint8)
    skip = -raw.ctypes.data % 64
    out = raw[skip:skip + n].view(dtype).reshape(shape)
    if fill is not None:
        out.fill(fill)
    return out


def _check_size(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ShapeError(f"{name} must be an integer number of pixels, got {value!r}")
    if not 1 <= value <= MAX_SIZE:
        raise ShapeError(f"{name} must be between 1 and {MAX_SIZE} pixels, got {value}")
    return int(value)


class Framebuffer:
    """A colour and depth buffer to draw into.

    Parameters
    ----------
    width, height : int
        Size in pixels, 1 to 16384.

    Attributes
    ----------
    color : (height, width, 4) float32
        Window-oriented (row 0 is the bottom row), values in [0, 1].
    depth : (height, width) float32
        Window-oriented depth, cleared to 1.0.

    A clear is written when a buffer is next read or drawn into, and the opaque draw that
    follows it can write it as it goes, as a tiled GPU clears each tile in its own memory: a
    draw's visibility pass sets each tile's depth first; a built-in program's compiled stage
    writes the clear colour over each row of pixels just before the row's fragments, and a
    user shader's draw writes it afterwards where it drew nothing. Reading ``color`` or
    ``depth`` always gives the cleared values; assigning to them writes every pixel.

    The shading of opaque draws by the built-in programs waits, as a tiled GPU's hidden
    surface removal lets it: each draw's depth test is done at once, into the depth buffer
    and a visibility buffer the waiting draws share, and its fragments are shaded when the
    colours are next needed (reading ``color``, ``to_array``, a clear, a draw that cannot
    wait), each draw's only where it is still the one seen. A fragment that a later draw
    covers is never shaded; the image is the same. An array kept from an earlier read of
    ``color`` shows a waiting draw, or a kept clear, once ``color`` is read again.
    """

    def __init__(self, width, height):
        self.width = _check_size("width", width)
        self.height = _check_size("height", height)
        self._color = pixel_buffer((self.height, self.width, 4), np.float32, 0.0)
        self._depth = pixel_buffer((self.height, self.width), np.float32, 1.0)
        self._clear_color = None  # (4,) float32: a clear not yet written
        self._clear_depth = None  # float: likewise
        self._waiting = []  # the shading of draws that wait (defer), in draw order
        self._vis = None  # (H, W) int32 the waiting draws share
        self._fresh = None  # (tiles,) uint8: whether a tile of _vis is set for them
        self._next_id = 0  # the next draw's first id in _vis

    @property
    def color(self):
        self.flush()
        self.write_clear()
        return self._color

    @color.setter
    def color(self, value):
        self.flush()
        self._clear_color = None
        self._color[...] = value

    @property
    def depth(self):
        if self._clear_depth is not None:
            self._depth.fill(self._clear_depth)
            self._clear_depth = None
        return self._depth

    @depth.setter
    def depth(self, value):
        self._clear_depth = None
        self._depth[...] = value

    def write_clear(self):
        """Write the clear colour, if a clear has not yet been written to the colour buffer
        (reading ``color`` does it too)."""
        if self._clear_color is not None:
            from ._kernels.ops import fill_color
            from .pipeline import in_lanes

            in_lanes(fill_color, self._color, self._clear_color)
            self._clear_color = None

    def take_color_clear(self):
        """The colour buffer and the clear colour (4,) float32 not yet written to it (None if
        there is none), which the caller then writes to every pixel it does not draw."""
        self.flush()
        value, self._clear_color = self._clear_color, None
        return self._color, value

    def defer_batch(self, tiles, ids):
        """(vis, base, fresh) for a draw whose shading is to wait (:meth:`defer`), with
        ``ids`` triangles: the visibility buffer (H, W) int32 of the waiting draws, where the
        draw's triangle t is base + t, and which of its ``tiles`` tiles are set for them
        (uint8; ``raster.resolve_visibility`` sets the others)."""
        if self._next_id + ids > WAITING_IDS or len(self._waiting) >= WAITING_DRAWS:
            self.flush()  # the waiting draws keep their arrays until they are shaded
        if not self._waiting:
            if self._vis is None:
                self._vis = pixel_buffer((self.height, self.width), np.int32)
            if self._fresh is None or len(self._fresh) != tiles:
                self._fresh = np.zeros(tiles, np.uint8)
            self._fresh.fill(0)
            self._next_id = 0
        base = self._next_id
        self._next_id += ids
        return self._vis, base, self._fresh

    def defer(self, shade):
        """Call ``shade()`` (a draw's fragment shading, after its visibility went into the
        buffer :meth:`defer_batch` gave) when the colours are next needed, after the shading of
        the draws that wait before it. ``shade(image=out)`` must also write the 8-bit image
        of the whole colour buffer into ``out`` as :meth:`to_array` would, once the draw's
        fragments are written (see :meth:`flush`)."""
        self._waiting.append(shade)

    def flush(self, image=None):
        """Shade the draws that wait, in draw order (reading ``color`` does it too). With
        ``image`` (H, W, 4) uint8 and a draw waiting, the last one writes the colour buffer's
        8-bit image into it as it shades, row by row while the row is in the cache; returns
        whether it did."""
        wrote = False
        while self._waiting:
            waiting, self._waiting = self._waiting, []
            for i, shade in enumerate(waiting):
                wrote = image is not None and i == len(waiting) - 1
                if wrote:
                    shade(image=image)
                else:
                    shade()
        return wrote

    def return_color_clear(self, value):
        """Keep the clear colour that :meth:`take_color_clear` gave, unwritten again: reading
        the colour buffer then writes it over every pixel."""
        self._clear_color = value

    def take_depth_clear(self):
        """The depth buffer and the clear depth not yet written to it (NaN if there is none),
        which the caller then writes to every pixel before its depth test."""
        value, self._clear_depth = self._clear_depth, None
        return self._depth, np.nan if value is None else value

    def depth_state(self):
        """What :meth:`restore_depth` needs to put the depth buffer back as it is now."""
        if self._clear_depth is not None:
            return self._clear_depth
        return self._depth.copy()

    def restore_depth(self, saved):
        """Put back the depth buffer that :meth:`depth_state` saved."""
        if isinstance(saved, float):
            self._clear_depth = saved
        else:
            self.depth = saved

    @property
    def size(self):
        """(width, height)."""
        return self.width, self.height

    def clear(self, color=(0.0, 0.0, 0.0, 1.0), depth=1.0):
        """glClear: set every pixel's colour and depth (either may be None to keep it).

        Colour is 3 or 4 numbers (alpha 1 if 3), clamped to [0, 1]; depth is clamped to [0, 1].
        """
        # Both checked before either changes: a bad value leaves the buffers as they were.
        c = None if color is None else self._check_color(color)
        d = None if depth is None else self._check_depth(depth)
        self.flush()
        if c is not None:
            self._clear_color = c
        if d is not None:
            self._clear_depth = d
        return self

    @staticmethod
    def _check_color(color):
        c = np.asarray(color, np.float64).ravel()
        if c.size == 3:
            c = np.append(c, 1.0)
        if c.size != 4 or not np.all(np.isfinite(c)):
            raise ShapeError(f"clear color must be 3 or 4 finite numbers, got {color!r}")
        return np.clip(c, 0.0, 1.0).astype(np.float32)

    @staticmethod
    def _check_depth(depth):
        d = float(depth)
        if not np.isfinite(d):
            raise ShapeError(f"clear depth must be a finite number, got {depth!r}")
        return min(max(d, 0.0), 1.0)

    def to_array(self, dtype="uint8"):
        """The colour buffer as an image, top row first.

        ``"uint8"``: (H, W, 4) uint8, each value round(c * 255) as GL converts to RGBA8;
        ``"float32"``: (H, W, 4) float32 in [0, 1].
        """
        if dtype in ("uint8", np.uint8):
            from ._kernels.ops import to_unorm8
            from .pipeline import in_lanes

            # round(c * 255) in float64: 0.7f * 255 = 178.4999... rounds to 178, as in GL.
            out = np.empty(self._color.shape, np.uint8)
            # The last waiting draw writes it as it shades (a clear before the draws is written
            # by the first of them, so all is written); else a pass over the colour buffer.
            if not (self.flush(out) and self._clear_color is None):
                in_lanes(to_unorm8, self.color, out)
            return out
        if dtype in ("float32", np.float32):
            return self.color[::-1].copy()
        raise ShapeError(f"dtype must be 'uint8' or 'float32', got {dtype!r}")

    def resolve(self, factor):
        """A framebuffer ``factor`` times smaller, each pixel the mean of a factor x factor block.

        Rendering ``factor`` times larger and resolving integrates each pixel's colour over
        its square (a box filter): the supersampled ground truth for filtering comparisons.
        """
        if isinstance(factor, bool) or not isinstance(factor, (int, np.integer)) or factor < 1:
            raise ShapeError(f"factor must be a positive integer, got {factor!r}")
        if self.width % factor or self.height % factor:
            raise ShapeError(f"factor {factor} must divide the framebuffer size "
                             f"{self.width}x{self.height}")
        out = Framebuffer(self.width // factor, self.height // factor)
        h, w = out.height, out.width
        out.color[...] = self.color.reshape(h, factor, w, factor, 4).mean(axis=(1, 3))
        out.depth[...] = self.depth.reshape(h, factor, w, factor).mean(axis=(1, 3))
        return out

    def depth_array(self):
        """The depth buffer, (H, W) float32, top row first."""
        return self.depth[::-1].copy()

    def save(self, path):
        """Write the colour buffer as an 8-bit RGBA PNG (or any format Pillow knows by suffix)."""
        from PIL import Image

        Image.fromarray(self.to_array("uint8"), "RGBA").save(path)
        return path

    def _repr_png_(self):
        import io

        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(self.to_array("uint8"), "RGBA").save(buf, format="PNG")
        return buf.getvalue()

    def __repr__(self):
        return f"Framebuffer({self.width}, {self.height})"
