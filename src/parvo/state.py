"""GL state for a draw: depth test, face culling, blending, masks, viewport.

Names are GL's enums in lower case (``"less"``, ``"one_minus_src_alpha"``, ``"func_add"``).
Each parser checks a user value and turns it into the small integer code the kernels use;
an unknown name raises :class:`~parvo.errors.StateError` listing the accepted ones.
"""

from dataclasses import dataclass

import numpy as np

from .errors import StateError

__all__ = [
    "DEPTH_FUNCS",
    "CULL_FACES",
    "FRONT_FACES",
    "BLEND_FACTORS",
    "BLEND_EQUATIONS",
    "BLEND_PRESETS",
    "Blend",
    "RenderState",
    "make_state",
]

# glDepthFunc (§17.3.4); None disables the test (GL's default).
DEPTH_FUNCS = ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always")
# glCullFace (§14.6.1); None disables culling (GL's default).
CULL_FACES = ("back", "front", "front_and_back")
# glFrontFace (§14.6.1).
FRONT_FACES = ("ccw", "cw")
# glBlendFunc factors (§17.3.6, table 17.2).
BLEND_FACTORS = (
    "zero", "one",
    "src_color", "one_minus_src_color", "dst_color", "one_minus_dst_color",
    "src_alpha", "one_minus_src_alpha", "dst_alpha", "one_minus_dst_alpha",
    "constant_color", "one_minus_constant_color", "constant_alpha", "one_minus_constant_alpha",
    "src_alpha_saturate",
)
# glBlendEquation (§17.3.6, table 17.1).
BLEND_EQUATIONS = ("func_add", "func_subtract", "func_reverse_subtract", "min", "max")


def _choose(name, value, accepted):
    if not isinstance(value, str) or value.lower() not in accepted:
        raise StateError(
            f"{name}={value!r} is not a valid value; accepted: {', '.join(map(repr, accepted))}"
        )
    return accepted.index(value.lower())


@dataclass(frozen=True)
class Blend:
    """glBlendFuncSeparate + glBlendEquationSeparate + glBlendColor.

    Parameters
    ----------
    src, dst : str
        Colour factors (``BLEND_FACTORS``); ``src_alpha``/``dst_alpha`` default to them.
    equation : str
        ``BLEND_EQUATIONS``; ``equation_alpha`` defaults to it.
    color : 4 floats
        The constant blend colour, clamped to [0, 1].
    """

    src: str = "one"
    dst: str = "zero"
    equation: str = "func_add"
    src_alpha: str | None = None
    dst_alpha: str | None = None
    equation_alpha: str | None = None
    color: tuple = (0.0, 0.0, 0.0, 0.0)

    def codes(self):
        """(6,) int32 codes: src_rgb, dst_rgb, src_a, dst_a, eq_rgb, eq_a."""
        f = lambda n, v: _choose(n, v, BLEND_FACTORS)  # noqa: E731
        e = lambda n, v: _choose(n, v, BLEND_EQUATIONS)  # noqa: E731
        return np.array(
            [
                f("blend.src", self.src),
                f("blend.dst", self.dst),
                f("blend.src_alpha", self.src_alpha or self.src),
                f("blend.dst_alpha", self.dst_alpha or self.dst),
                e("blend.equation", self.equation),
                e("blend.equation_alpha", self.equation_alpha or self.equation),
            ],
            dtype=np.int32,
        )


BLEND_PRESETS = {
    "alpha": Blend("src_alpha", "one_minus_src_alpha"),
    "premultiplied": Blend("one", "one_minus_src_alpha"),
    "additive": Blend("one", "one"),
    "multiply": Blend("dst_color", "zero"),
}


@dataclass(frozen=True)
class RenderState:
    """Checked draw state as kernel codes. Build it with :func:`make_state`."""

    depth_func: int  # -1: depth test disabled
    depth_mask: bool
    cull: int  # 0 none, 1 back, 2 front, 3 front_and_back
    front_ccw: bool
    blend: np.ndarray | None  # (6,) int32 codes or None
    blend_color: np.ndarray  # (4,) float32
    color_mask: np.ndarray  # (4,) bool
    viewport: tuple  # (x, y, width, height) ints
    depth_range: tuple  # (near, far) floats


def _as_blend(blend):
    if blend is None or isinstance(blend, Blend):
        return blend
    if isinstance(blend, str):
        if blend.lower() not in BLEND_PRESETS:
            raise StateError(
                f"blend={blend!r} is not a preset; accepted: None, a parvo.Blend, a dict of its "
                f"fields, or one of {', '.join(map(repr, BLEND_PRESETS))}"
            )
        return BLEND_PRESETS[blend.lower()]
    if isinstance(blend, dict):
        fields = set(Blend.__dataclass_fields__)
        unknown = set(blend) - fields
        if unknown:
            raise StateError(
                f"blend has unknown keys {sorted(unknown)}; accepted keys: {sorted(fields)}"
            )
        return Blend(**blend)
    raise StateError(
        f"blend={blend!r} is not accepted; use None, a preset name "
        f"({', '.join(BLEND_PRESETS)}), a parvo.Blend or a dict of its fields"
    )


def make_state(
    fb_size,
    depth_test=None,
    depth_mask=True,
    cull_face=None,
    front_face="ccw",
    blend=None,
    color_mask=(True, True, True, True),
    viewport=None,
    depth_range=(0.0, 1.0),
):
    """Check draw state given by name and return a :class:`RenderState`."""
    width, height = fb_size
    depth_func = -1 if depth_test is None else _choose("depth_test", depth_test, DEPTH_FUNCS)
    cull = 0 if cull_face is None else 1 + _choose("cull_face", cull_face, CULL_FACES)
    front_ccw = _choose("front_face", front_face, FRONT_FACES) == 0
    b = _as_blend(blend)
    codes = None if b is None else b.codes()
    try:
        bcolor = np.zeros(4, np.float32) if b is None else np.asarray(b.color, np.float64)
    except (TypeError, ValueError):  # not numbers at all ("red", ragged lists)
        bcolor = np.zeros(0)
    if bcolor.shape != (4,) or not np.all(np.isfinite(bcolor)):
        raise StateError(f"blend color must be 4 finite numbers, got {b.color!r}")
    try:
        cm = tuple(color_mask) if not isinstance(color_mask, (bool, np.bool_)) else (color_mask,) * 4
    except TypeError:  # not iterable
        cm = ()
    if len(cm) != 4 or not all(isinstance(c, (bool, np.bool_)) for c in cm):
        raise StateError(f"color_mask must be 4 booleans (r, g, b, a), got {color_mask!r}")
    if not isinstance(depth_mask, (bool, np.bool_)):
        raise StateError(f"depth_mask must be True or False, got {depth_mask!r}")
    if viewport is None:
        viewport = (0, 0, width, height)
    try:
        vp = tuple(int(v) for v in viewport)
        ok = len(vp) == 4 and all(v == float(o) for v, o in zip(vp, viewport))
    except (TypeError, ValueError):
        ok = False
    if not ok or vp[2] <= 0 or vp[3] <= 0 or vp[2] > 16384 or vp[3] > 16384:
        raise StateError(
            f"viewport must be 4 integers (x, y, width, height) with 0 < width, height <= 16384, "
            f"got {viewport!r}"
        )
    try:
        n, f = (float(v) for v in depth_range)
    except (TypeError, ValueError):
        raise StateError(f"depth_range must be two numbers (near, far), got {depth_range!r}")
    if not (np.isfinite(n) and np.isfinite(f)):
        raise StateError(f"depth_range must be finite, got {depth_range!r}")
    # glDepthRange clamps both values to [0, 1] (§13.8.1).
    n, f = min(max(n, 0.0), 1.0), min(max(f, 0.0), 1.0)
    return RenderState(
        depth_func=depth_func,
        depth_mask=bool(depth_mask),
        cull=cull,
        front_ccw=front_ccw,
        blend=codes,
        blend_color=np.clip(bcolor, 0.0, 1.0).astype(np.float32),
        color_mask=np.array(cm, dtype=np.bool_),
        viewport=vp,
        depth_range=(n, f),
    )
