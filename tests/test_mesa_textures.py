"""Conformance of texture sampling with Mesa: parvo against llvmpipe, with softpipe's distance
from llvmpipe as the tolerance (``conformance.py``).

Each case draws one textured quad -- (a) a magnified screen-aligned quad, (b) a minified one,
(c) a tilted floor under perspective -- with ``texture(tex, uv)`` (or textureLod/textureGrad)
in parvo and in Mesa. The sampling cases upload parvo's own mip levels (rounded to uint8) to
Mesa and build parvo's texture from the same uint8 levels, so they test sampling, not mipmap
generation. Generation is compared separately on power-of-two sizes, where the 2x2 box
filter is exactly defined: each level of parvo's ``mipmaps=True`` against Mesa's
``glGenerateMipmap``, shown through ``textureLod(tex, uv, k)`` with NEAREST filters, on images
built so that every level's means are whole bytes (no rounding anywhere), and level 1 of
ordinary images.

To keep this fast, the cases of one geometry are drawn side by side into one framebuffer, a
128 x 128 (or 64 x 64) tile each (the clip coordinates scaled and shifted into the tile, the
same numbers for parvo and Mesa), one Mesa call per batch; each tile is compared on its own.

Not compared: ``max_anisotropy``. Mesa 22 filters anisotropically with an EWA-style filter,
parvo with the ARB extension's N samples along the major axis; only the effect is checked
(anisotropy keeps contrast near the horizon, in both).
"""

from dataclasses import dataclass, field

import numpy as np
import pytest
from conformance import assert_as_close_as_softpipe, compare, require_mesa

import parvo
from parvo import transforms as T
from parvo.textures import mip_level_count


@pytest.fixture(scope="module")
def gl():
    return require_mesa()


# --- textures ------------------------------------------------------------------------------------


def _pattern(w, h, channels):
    """A uint8 test image (h, w, channels), top row first: a checker in red, a ramp in green,
    a sine in blue, a ramp in alpha; sharp edges and smooth regions for every filter."""
    y, x = np.mgrid[0:h, 0:w]
    r = ((x // 4 + y // 4) % 2) * 200 + 30
    g = (x * 251 // max(w - 1, 1)) % 256
    b = np.rint(127.5 + 127.5 * np.sin(2 * np.pi * (x / 9.0 + y / 13.0)))
    a = 255 - (y * 200 // max(h - 1, 1))
    return np.stack([r, g, b, a][:channels], axis=-1).astype(np.uint8)


TEXTURES = {
    "64x64 rgb": _pattern(64, 64, 3),
    "45x27 rgba": _pattern(45, 27, 4),
    "64x64 rgba": _pattern(64, 64, 4),
    "45x27 rgb": _pattern(45, 27, 3),
}


def uint8_levels(image):
    """parvo's generated pyramid of ``image``, every level rounded to uint8, top row first."""
    tex = parvo.Texture(image, mipmaps=True)
    c = image.shape[2]
    return [np.clip(np.floor(tex.level_image(k)[..., :c] * 255 + 0.5), 0, 255).astype(np.uint8)
            for k in range(len(tex.levels))]


LEVELS = {name: uint8_levels(img) for name, img in TEXTURES.items()}


# --- geometry ------------------------------------------------------------------------------------

IDX = np.array([[0, 1, 2], [0, 2, 3]])
SCREEN = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], np.float64)


def _floor_clip():
    # A floor y = 0 from just below the eye (z = 0.7) to z = -40, inside the tile.
    p = np.array([[-0.8, 0, 0.7], [0.8, 0, 0.7], [0.8, 0, -40], [-0.8, 0, -40]], np.float64)
    mvp = T.perspective(60, 1, 0.1, 100) @ T.look_at((0, 1, 2), (0, 0, -5), (0, 1, 0))
    return np.c_[p, np.ones(4)] @ mvp.T


# name -> (tile size, clip positions, uv at the corners). On the screen-aligned quads no
# pixel centre falls within 1/1000 of a texel edge of any level (NEAREST's floor would then
# depend on float rounding: test_screen_aligned_quads_avoid_texel_edges checks it).
GEOMETRY = {
    # (a) 128 pixels over 1.52 x 1.47 texture widths: magnified (64 texels: 1.3 px per texel).
    "magnified": (128, SCREEN, np.array([[-0.2598, -0.2321], [1.2573, -0.2321],
                                         [1.2573, 1.241], [-0.2598, 1.241]])),
    # (b) 64 pixels over 3.84 x 2.91 texture widths: lambda about 1.9 (64 x 64).
    "minified": (64, SCREEN, np.array([[-1.1385, -0.7762], [2.7015, -0.7762],
                                       [2.7015, 2.1331], [-1.1385, 2.1331]])),
    # (c) from magnified at the bottom to lambda > 6 and anisotropy 16+ at the horizon.
    "tilted": (128, _floor_clip(), np.array([[-0.53, -0.47], [1.49, -0.47], [1.49, 7.93],
                                             [-0.53, 7.93]])),
}


# --- cases ---------------------------------------------------------------------------------------


@dataclass
class Case:
    geometry: str
    params: dict  # parvo.Texture parameters, also parvo.mesa's texture keys
    texture: str | None = None  # TEXTURES key: its uint8 levels, uploaded to both
    image: np.ndarray | None = None  # or level 0 only, with params generate_mipmaps=True
    glsl: str = "texture(tex, uv)"
    shader: object = None  # (fragments, uniforms) -> rgba; default parvo.texture(u.tex, f.uv)
    uniforms: dict = field(default_factory=dict)


CASES = {}


def case(name, geometry, params, **kw):
    assert name not in CASES, name
    CASES[name] = Case(geometry, params, **kw)
    return name


def _parvo_texture(c):
    params = dict(c.params)
    if params.pop("generate_mipmaps", False):
        return parvo.Texture(c.image, mipmaps=True, **params)
    return parvo.Texture.from_levels(LEVELS[c.texture], **params)


def _mesa_texture(c):
    if c.params.get("generate_mipmaps"):
        return dict(c.params, levels=[c.image])
    return dict(c.params, levels=LEVELS[c.texture])


def _default_shader(f, u):
    return parvo.texture(u.tex, f.uv)


def _in_tile(clip, col, row, cols, rows):
    """Clip coordinates moved into tile (col, row) of a cols x rows grid (row 0 at the
    bottom): x' = x / cols + w (2 col + 1 - cols) / cols, likewise y."""
    p = np.array(clip, np.float64)
    w = p[:, 3]
    p[:, 0] = p[:, 0] / cols + w * (2 * col + 1 - cols) / cols
    p[:, 1] = p[:, 1] / rows + w * (2 * row + 1 - rows) / rows
    return p.astype(np.float32)


BATCH_COLUMNS = 8
BATCH_SIZE = 32
_RESULTS = {}  # case name -> Agreement


def _render_batch(gl, names):
    size, clip, uv = GEOMETRY[CASES[names[0]].geometry]
    cols = BATCH_COLUMNS
    rows = -(-len(names) // cols)
    fb = parvo.Framebuffer(cols * size, rows * size).clear((0, 0, 0, 0))
    uv32 = uv.astype(np.float32)
    draws, tiles = [], []
    for k, name in enumerate(names):
        c = CASES[name]
        col, row = k % cols, k // cols
        pos = _in_tile(clip, col, row, cols, rows)
        prog = parvo.Program(lambda v, u: {"gl_Position": v.p, "uv": v.uv},
                             c.shader or _default_shader)
        parvo.draw(fb, prog, {"p": pos, "uv": uv32}, IDX,
                   {"tex": _parvo_texture(c), **c.uniforms})
        draws.append(dict(
            positions=pos, varyings={"uv": (uv32, "smooth")}, indices=IDX,
            fragment_glsl=("uniform sampler2D tex;\nuniform float lod;\n"
                           f"out vec4 frag_color;\nvoid main() {{ frag_color = {c.glsl}; }}\n"),
            uniforms=c.uniforms, textures={"tex": _mesa_texture(c)}))
        top = (rows - 1 - row) * size  # images are top row first
        tiles.append((slice(top, top + size), slice(col * size, (col + 1) * size)))
    res = gl.render_both(cols * size, rows * size, fragment_glsl=draws[0]["fragment_glsl"],
                         draws=draws)
    ours, ll, sp = fb.to_array(), res["llvmpipe"]["color"], res["softpipe"]["color"]
    for name, (ys, xs) in zip(names, tiles):
        _RESULTS[name] = compare(ours[ys, xs], ll[ys, xs], sp[ys, xs])


def agreement(gl, name):
    """The Agreement of case ``name``, rendering its batch (the cases of its geometry, in
    groups of BATCH_SIZE) the first time."""
    if name not in _RESULTS:
        geometry = CASES[name].geometry
        same = [n for n, c in CASES.items() if c.geometry == geometry]
        k = same.index(name) // BATCH_SIZE
        _render_batch(gl, same[k * BATCH_SIZE:(k + 1) * BATCH_SIZE])
    return _RESULTS[name]


def check(gl, name):
    a = agreement(gl, name)
    print(f"\n{name:72s} parvo {a.parvo} | softpipe {a.softpipe}")
    assert_as_close_as_softpipe(a, name)
    return a


# Border colours of 8-bit values, so the 8-bit framebuffer does not round ties (0.3 * 255 =
# 76.5 goes to 77 in parvo, to 76 in Mesa, whose float -> unorm8 rounds ties to even).
BORDER = tuple(np.array([230, 77, 26, 140]) / 255)
BORDER2 = tuple(np.array([51, 204, 153, 230]) / 255)
MIN_FILTERS = ["nearest", "linear", "nearest_mipmap_nearest", "linear_mipmap_nearest",
               "nearest_mipmap_linear", "linear_mipmap_linear"]
WRAPS = ["repeat", "clamp_to_edge", "clamp_to_border", "mirrored_repeat",
         "mirror_clamp_to_edge"]
TEX2 = ["64x64 rgb", "45x27 rgba"]


def _wrap_params(wrap):
    p = dict(wrap_s=wrap, wrap_t=wrap)
    if wrap == "clamp_to_border":
        p["border_color"] = BORDER
    return p


# (a) magnified: both mag filters, every wrap mode.
MAGNIFIED = [case(f"magnified {t} mag={mag} wrap={wrap}", "magnified",
                  dict(min_filter="linear_mipmap_linear", mag_filter=mag, **_wrap_params(wrap)),
                  texture=t)
             for mag in ("nearest", "linear") for wrap in WRAPS for t in TEX2]

# (b) minified and (c) tilted: every min filter (wrap repeat), then every other wrap mode.
MIN_FILTER_CASES = [case(f"{g} {t} min={m}", g, dict(min_filter=m, mag_filter="linear"),
                         texture=t)
                    for g in ("minified", "tilted") for m in MIN_FILTERS for t in TEX2]
WRAP_CASES = [case(f"{g} {t} wrap={wrap}", g,
                   dict(min_filter="linear_mipmap_linear", mag_filter="nearest",
                        **_wrap_params(wrap)), texture=t)
              for g in ("minified", "tilted") for wrap in WRAPS[1:] for t in TEX2]


def _border_case(g, t, **params):
    border = np.rint(np.array(params.get("border_color", (0, 0, 0, 0))) * 255).astype(int)
    return case(f"{g} {t} wrap={params['wrap_s']}/{params['wrap_t']} "
                f"border={border.tolist()}/255 {params['min_filter']}", g, params, texture=t)


BORDER_CASES = [
    # The border colour follows the format: an RGB texture reads the border's alpha as 1.
    _border_case("magnified", "45x27 rgb", min_filter="linear", mag_filter="linear",
                 wrap_s="clamp_to_border", wrap_t="clamp_to_border", border_color=BORDER),
    _border_case("minified", "64x64 rgba", min_filter="nearest_mipmap_linear",
                 mag_filter="nearest", wrap_s="clamp_to_border", wrap_t="clamp_to_border",
                 border_color=BORDER2),
    # GL's default border colour (0, 0, 0, 0).
    _border_case("tilted", "64x64 rgba", min_filter="linear_mipmap_linear",
                 mag_filter="linear", wrap_s="clamp_to_border", wrap_t="clamp_to_border"),
    # Different modes along s and t.
    _border_case("magnified", "64x64 rgba", min_filter="linear", mag_filter="linear",
                 wrap_s="mirrored_repeat", wrap_t="clamp_to_border", border_color=BORDER),
    _border_case("tilted", "45x27 rgb", min_filter="linear_mipmap_nearest",
                 mag_filter="linear", wrap_s="clamp_to_edge", wrap_t="mirror_clamp_to_edge"),
]

# LOD parameters on the tilted floor (every level of detail appears there). None clamps lambda
# to exactly k + 1/2, where *_MIPMAP_NEAREST may pick either level: GL prefers
# ceil(lambda + 1/2) - 1 (parvo), Mesa rounds up (both allowed, §8.14.3).
LOD_PARAMS = {
    "lod_bias=+1.5": dict(lod_bias=1.5),
    "lod_bias=-1.0": dict(lod_bias=-1.0),
    "min_lod=1.3": dict(min_lod=1.3),
    "max_lod=1.25": dict(max_lod=1.25),
    "min_lod=max_lod=2": dict(min_lod=2.0, max_lod=2.0),
    "base_level=1": dict(base_level=1),
    "base_level=1 max_level=3": dict(base_level=1, max_level=3),
    "max_level=2": dict(max_level=2),
}
LOD_CASES = [case(f"tilted {t} {m} {lod}", "tilted",
                  dict(min_filter=m, mag_filter="linear", **LOD_PARAMS[lod]), texture=t)
             for lod in LOD_PARAMS for m in ("nearest_mipmap_nearest", "linear_mipmap_linear")
             for t in TEX2]


# The shader side: textureLod (the texture's lod_bias still applies, eq. 8.7), textureGrad and
# texture with a shader bias.
def _lod(f, u):
    return parvo.textureLod(u.tex, f.uv, u.lod)


SHADERS = {  # name -> (geometry, GLSL, NumPy, extra texture parameters)
    "textureLod(1.3)": ("minified", "textureLod(tex, uv, lod)", _lod, {}),
    "textureLod(1.3) lod_bias=+1": ("minified", "textureLod(tex, uv, lod)", _lod,
                                    dict(lod_bias=1.0)),
    "textureLod(1.3) min_lod=2.7": ("minified", "textureLod(tex, uv, lod)", _lod,
                                    dict(min_lod=2.7)),
    "textureLod(1.3) max_level=1": ("minified", "textureLod(tex, uv, lod)", _lod,
                                    dict(max_level=1)),
    "texture(uv, 1.25) lod_bias=-0.5": ("tilted", "texture(tex, uv, 1.25)",
                                        lambda f, u: parvo.texture(u.tex, f.uv, 1.25),
                                        dict(lod_bias=-0.5)),
    "textureGrad(dFdx, dFdy)": ("tilted", "textureGrad(tex, uv, dFdx(uv), dFdy(uv))",
                                lambda f, u: parvo.textureGrad(u.tex, f.uv, parvo.dFdx(f.uv),
                                                               parvo.dFdy(f.uv)), {}),
    "textureGrad(2 dFdx, dFdy / 2) lod_bias=+0.7": (
        "tilted", "textureGrad(tex, uv, 2.0 * dFdx(uv), 0.5 * dFdy(uv))",
        lambda f, u: parvo.textureGrad(u.tex, f.uv, 2 * parvo.dFdx(f.uv), 0.5 * parvo.dFdy(f.uv)),
        dict(lod_bias=0.7)),
}
SHADER_CASES = [case(f"{SHADERS[s][0]} 64x64 rgb {m} {s}", SHADERS[s][0],
                     dict(min_filter=m, mag_filter="linear", **SHADERS[s][3]),
                     texture="64x64 rgb", glsl=SHADERS[s][1], shader=SHADERS[s][2],
                     uniforms={"lod": 1.3})
                for s in SHADERS for m in ("nearest_mipmap_nearest", "linear_mipmap_linear")]


# --- mipmap generation (power-of-two sizes: the 2x2 box filter is exact) -------------------


def exact_pyramid_image(w, h, channels, seed):
    """A uint8 image (top row first) whose every box-filtered level is made of integers: built
    from the 1 x 1 level down, each texel split into a 2 x 2 (or 2 x 1) block of integers with
    that texel as their exact mean. Its glGenerateMipmap pyramid is defined exactly, whatever
    the rounding between levels."""
    rng = np.random.default_rng(seed)
    sizes = [(max(1, w >> k), max(1, h >> k))
             for k in range(parvo.textures.mip_level_count(w, h))]
    img = rng.integers(60, 196, (1, 1, channels))
    for (lw, lh) in sizes[-2::-1]:
        fy, fx = lh // img.shape[0], lw // img.shape[1]
        n = fy * fx
        r = np.minimum(img, 255 - img) // (n - 1)  # n - 1 free offsets, the last balances
        off = np.zeros((n,) + img.shape, np.int64)  # offsets per coarse texel
        off[:-1] = rng.integers(-r, r + 1, (n - 1,) + img.shape)
        off[-1] = -off[:-1].sum(axis=0)
        up = np.repeat(np.repeat(off, fy, axis=1), fx, axis=2)  # (n, lh, lw, c)
        # Texel (fy*Y + a, fx*X + b) takes offset number a*fx + b of its block.
        pos = (np.arange(lh)[:, None] % fy) * fx + np.arange(lw)[None, :] % fx
        v = np.repeat(np.repeat(img, fy, axis=0), fx, axis=1)
        img = v + np.take_along_axis(up, pos[None, :, :, None].repeat(channels, -1),
                                     axis=0)[0]
    assert img.min() >= 0 and img.max() <= 255
    return img.astype(np.uint8)


GENERATION_IMAGES = {
    "64x64 exact rgb": exact_pyramid_image(64, 64, 3, 1),
    "128x32 exact rgba": exact_pyramid_image(128, 32, 4, 2),
    "64x64 rgb": TEXTURES["64x64 rgb"],
    "64x64 noise rgb": np.random.default_rng(11).integers(0, 256, (64, 64, 3), dtype=np.uint8),
}
_GENERATE = dict(min_filter="nearest_mipmap_nearest", mag_filter="nearest",
                 wrap_s="clamp_to_edge", wrap_t="clamp_to_edge", generate_mipmaps=True)
# Every level of the exact pyramids; level 1 of the others (their deeper levels differ by a
# unit or two: Mesa filters each level from the 8-bit level above it, parvo from the float one).
GENERATION_CASES = [
    case(f"generated {image} level {k}", "magnified", _GENERATE,
         image=GENERATION_IMAGES[image], glsl="textureLod(tex, uv, lod)", shader=_lod,
         uniforms={"lod": float(k)})
    for image in GENERATION_IMAGES
    for k in (range(mip_level_count(*GENERATION_IMAGES[image].shape[1::-1]))
              if "exact" in image else [1])
]

# Anisotropy: the floor with vertical stripes (4 texels white, 4 black), trilinear, isotropic
# and max_anisotropy 16.
_x = np.arange(64)
TEXTURES["64x64 stripes"] = np.repeat(np.where((_x // 4) % 2 == 1, 255, 0).astype(np.uint8)
                                      [None, :, None], 64, axis=0).repeat(3, axis=2)
LEVELS["64x64 stripes"] = uint8_levels(TEXTURES["64x64 stripes"])
ANISO_CASES = [case(f"tilted 64x64 stripes trilinear max_anisotropy={a:g}", "tilted",
                    dict(min_filter="linear_mipmap_linear", max_anisotropy=a),
                    texture="64x64 stripes") for a in (1.0, 16.0)]


# --- the tests -----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", MAGNIFIED)
def test_magnified(gl, name):
    check(gl, name)


@pytest.mark.parametrize("name", MIN_FILTER_CASES)
def test_min_filters(gl, name):
    check(gl, name)


@pytest.mark.parametrize("name", WRAP_CASES)
def test_wrap_modes(gl, name):
    check(gl, name)


@pytest.mark.parametrize("name", BORDER_CASES)
def test_border_colour_and_mixed_wraps(gl, name):
    check(gl, name)


@pytest.mark.parametrize("name", LOD_CASES)
def test_lod_parameters(gl, name):
    check(gl, name)


@pytest.mark.parametrize("name", SHADER_CASES)
def test_shader_lod_functions(gl, name):
    check(gl, name)


@pytest.mark.parametrize("name", GENERATION_CASES)
def test_generated_levels_match_glgeneratemipmap(gl, name):
    if "exact" in name:
        a = check(gl, name)
        # On the exact pyramids parvo's levels equal softpipe's glGenerateMipmap exactly;
        # llvmpipe's drift from the exact means by up to a few units (2.25 on average at the
        # 1 x 1 level), which the softpipe criterion above allows for.
        diff = int(np.abs(a.parvo_image - a.softpipe_image).max())
        assert diff == 0, f"{name}: parvo differs from softpipe by up to {diff}"
        return
    # Level 1 of an ordinary image: the mean of 2 x 2 bytes is a multiple of 1/4, and how a
    # mean of k + 1/2 is rounded to the 8-bit level is not defined (parvo keeps it in float;
    # llvmpipe and softpipe round differently from each other), so about a quarter of the
    # texels may go either way: within one unit of both drivers, everywhere.
    a = agreement(gl, name)
    print(f"\n{name:72s} parvo {a.parvo} | softpipe {a.softpipe}")
    diff = int(np.abs(a.parvo_image - a.softpipe_image).max())
    assert a.parvo.max_error <= 1 and diff <= 1, \
        f"{name}: parvo differs from llvmpipe by up to {a.parvo.max_error}, softpipe by {diff}"


def test_exact_pyramid_images_are_exact():
    for name, img in GENERATION_IMAGES.items():
        if "exact" not in name:
            continue
        for lv in parvo.Texture(img, mipmaps=True).levels:
            np.testing.assert_allclose(lv * 255, np.rint(lv * 255), atol=1e-3, err_msg=name)


def test_screen_aligned_quads_avoid_texel_edges():
    sizes = {n for img in list(TEXTURES.values()) + list(GENERATION_IMAGES.values())
             for k in range(mip_level_count(img.shape[1], img.shape[0]))
             for n in (max(1, img.shape[1] >> k), max(1, img.shape[0] >> k))}
    for g in ("magnified", "minified"):
        size, _, uv = GEOMETRY[g]
        centres = (np.arange(size) + 0.5) / size
        for axis in (0, 1):
            s = uv[0, axis] + (uv[2, axis] - uv[0, axis]) * centres
            gap = min(np.abs(s * n - np.rint(s * n)).min() for n in sizes)
            assert gap > 1e-3, (g, axis, gap)


def test_anisotropy_keeps_contrast_near_the_horizon(gl):
    """Not compared with Mesa (different filters). On vertical stripes (detail along s, across
    the screen) seen at a grazing angle, anisotropy 16 must keep more contrast than trilinear
    filtering, whose level follows the footprint's long axis. llvmpipe's figures are printed
    only: its EWA filter (Mesa 22) comes out blurrier than its own trilinear here."""
    iso, aniso = (agreement(gl, name) for name in ANISO_CASES)
    size, clip, _ = GEOMETRY["tilted"]
    ndc_y = clip[:, 1] / clip[:, 3]
    far, near = (1 - ndc_y.max()) / 2 * size, (1 - ndc_y.min()) / 2 * size  # rows, top first
    # From 5% to 55% of the floor's height below its far end: anisotropic footprints.
    rows = range(int(far + 0.05 * (near - far)), int(far + 0.55 * (near - far)))

    def contrast(img):
        img = img.astype(float)
        covered = img[..., 3] > 0
        return np.mean([img[r, covered[r], 0].std() for r in rows if covered[r].sum() > 8])

    figures = {who: (contrast(getattr(iso, f"{who}_image")),
                     contrast(getattr(aniso, f"{who}_image"))) for who in ("parvo", "llvmpipe")}
    for who, (a, b) in figures.items():
        print(f"\n{who}: contrast of the far stripes: trilinear {a:.1f}, max_anisotropy 16 {b:.1f}")
    a, b = figures["parvo"]
    assert b > 1.15 * a, f"parvo: anisotropic {b:.1f} vs trilinear {a:.1f}"
    # parvo's trilinear image itself is as close to llvmpipe's as softpipe's is.
    assert_as_close_as_softpipe(iso, ANISO_CASES[0])
