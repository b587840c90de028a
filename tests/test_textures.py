"""Analytic tests of texture sampling (§8.14, §8.15, /work/shared/SPEC.md "Texture sampling").

Every expectation is a small table written from the GL 4.6 formulas, not from parvo's code:
wrap modes (table 8.20) texel by texel, NEAREST = wrap(floor(u)), LINEAR = bilinear with
alpha = frac(u - 1/2), the level of detail (eq. 8.7-8.11) and the level it selects
(nearest(lambda) = ceil(lambda + 1/2) - 1, or a blend of floor(lambda) and floor(lambda) + 1),
the floor rule for mip sizes and a box filter for generated levels, GL's format expansion
(R -> (R, 0, 0, 1), ...), and perspective-correct texture coordinates against a ray-plane
intersection. Plus the errors bad input gets.

Texture coordinates: t = 0 is the image's bottom row; images are given top row first.
"""

import numpy as np
import pytest

import parvo
from parvo import ShapeError, StateError
from parvo import transforms as T
from parvo._kernels.sampling import wrap as kernel_wrap
from parvo.textures import MIN_FILTERS, WRAP_MODES, mip_level_count, mip_level_size
from parvo.textures.texture import _box_weights, box_downsample

WRAP_CODES = {name: i for i, name in enumerate(WRAP_MODES)}

# --- wrap modes, table 8.20 ---------------------------------------------------------------------
# WRAP_TABLE[n][mode] lists the texel index for c = -2n, ..., 2n - 1; -1 reads the border.
# Written out from the formulas: repeat c mod n; clamp_to_edge clamp(c, 0, n-1);
# clamp_to_border clamp(c, -1, n) with -1 and n the border; mirrored_repeat
# (n-1) - mirror((c mod 2n) - n); mirror_clamp_to_edge clamp(mirror(c), 0, n-1),
# mirror(a) = a if a >= 0 else -(1 + a).
B = -1
WRAP_TABLE = {
    4: {  # c = -8 .. 7
        "repeat":               [0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3],
        "clamp_to_edge":        [0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 3, 3, 3, 3],
        "clamp_to_border":      [B, B, B, B, B, B, B, B, 0, 1, 2, 3, B, B, B, B],
        "mirrored_repeat":      [0, 1, 2, 3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0],
        "mirror_clamp_to_edge": [3, 3, 3, 3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 3, 3, 3],
    },
    5: {  # c = -10 .. 9
        "repeat":               [0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 0, 1, 2, 3, 4],
        "clamp_to_edge":        [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 4, 4, 4, 4, 4, 4],
        "clamp_to_border":      [B, B, B, B, B, B, B, B, B, B, 0, 1, 2, 3, 4, B, B, B, B, B],
        "mirrored_repeat":      [0, 1, 2, 3, 4, 4, 3, 2, 1, 0, 0, 1, 2, 3, 4, 4, 3, 2, 1, 0],
        "mirror_clamp_to_edge": [4, 4, 4, 4, 4, 4, 3, 2, 1, 0, 0, 1, 2, 3, 4, 4, 4, 4, 4, 4],
    },
}


def wrap_ref(c, n, mode):
    """The table above as a function (for c in [-2n, 2n))."""
    return WRAP_TABLE[n][mode][c + 2 * n]


@pytest.mark.parametrize("n", [4, 5])
@pytest.mark.parametrize("mode", WRAP_MODES)
def test_wrap_kernel_cell_by_cell(n, mode):
    got = [int(kernel_wrap(np.int64(c), np.int64(n), np.int64(WRAP_CODES[mode])))
           for c in range(-2 * n, 2 * n)]
    assert got == WRAP_TABLE[n][mode]


def _index_texture(n, mode, **kw):
    """An n x 1 one-channel texture whose texel i holds (i + 1) * 10 / 255 (border: 0)."""
    img = ((np.arange(n) + 1) * 10).astype(np.uint8)[None, :]
    return parvo.Texture(img, min_filter="nearest", mag_filter="nearest", wrap_s=mode,
                         wrap_t="repeat", **kw)


def _decode_index(rgba):
    return np.rint(rgba[:, 0] * 255 / 10).astype(int) - 1


@pytest.mark.parametrize("n", [4, 5])
@pytest.mark.parametrize("mode", WRAP_MODES)
def test_wrap_through_nearest_sampling_at_texel_centres(n, mode):
    tex = _index_texture(n, mode)
    c = np.arange(-2 * n, 2 * n)
    st = np.stack([(c + 0.5) / n, np.full(len(c), 0.5)], axis=1)
    got = _decode_index(parvo.textureLod(tex, st, 0.0))
    assert got.tolist() == WRAP_TABLE[n][mode]
    # The same along t, on a 1 x n texture.
    img = ((np.arange(n) + 1) * 10).astype(np.uint8)[::-1, None]  # top row first: texel n-1
    tex_t = parvo.Texture(img, min_filter="nearest", mag_filter="nearest", wrap_t=mode)
    got_t = _decode_index(parvo.textureLod(tex_t, st[:, ::-1].copy(), 0.0))
    assert got_t.tolist() == WRAP_TABLE[n][mode]


def test_nearest_picks_floor_not_truncation():
    n = 4
    tex = _index_texture(n, "repeat")
    u = np.array([0.001, 0.999, 1.001, 2.5, 3.999, -0.001, -0.3, -0.999, -1.001, -4.2, 5.7])
    expect = [wrap_ref(int(np.floor(x)), n, "repeat") for x in u]
    assert expect == [0, 0, 1, 2, 3, 3, 3, 3, 2, 3, 1]
    st = np.stack([u / n, np.full(len(u), 0.5)], axis=1)
    assert _decode_index(parvo.textureLod(tex, st, 0.0)).tolist() == expect


# --- LINEAR ------------------------------------------------------------------------------------


def test_linear_two_texels_by_hand():
    img = np.array([[0.0, 1.0]], np.float32)  # 2 x 1, texel 0 = 0, texel 1 = 1
    cases = {  # wrap mode -> [(u in texels, expected)]
        # u - 1/2 = 0.75: i0 = 0, i1 = 1, alpha = 0.75.
        "clamp_to_edge": [(1.25, 0.75), (0.25, 0.0), (1.75, 1.0), (1.0, 0.5)],
        # u = 0.25: i0 = wrap(-1) = 1, i1 = 0, alpha = 0.75 -> 0.25 * 1 + 0.75 * 0.
        "repeat": [(1.25, 0.75), (0.25, 0.25), (1.75, 0.75), (2.25, 0.25)],
        # i0 = -1 reads the border (0.5): 0.25 * 0.5 + 0.75 * 0 = 0.125.
        "clamp_to_border": [(1.25, 0.75), (0.25, 0.125), (1.75, 0.75 * 1 + 0.25 * 0.5)],
        "mirrored_repeat": [(0.25, 0.0), (2.25, 1.0), (2.75, 0.75)],
    }
    for mode, pts in cases.items():
        tex = parvo.Texture(img, min_filter="linear", mag_filter="linear", wrap_s=mode,
                            wrap_t="clamp_to_edge", border_color=(0.5, 0.5, 0.5, 0.5))
        u = np.array([p[0] for p in pts])
        st = np.stack([u / 2, np.full(len(u), 0.5)], axis=1)
        got = parvo.textureLod(tex, st, 0.0)[:, 0]
        np.testing.assert_allclose(got, [p[1] for p in pts], atol=1e-6, err_msg=mode)


@pytest.mark.parametrize("wrap_s,wrap_t", [("repeat", "repeat"),
                                           ("clamp_to_edge", "mirrored_repeat"),
                                           ("clamp_to_border", "mirror_clamp_to_edge"),
                                           ("mirrored_repeat", "clamp_to_border")])
def test_linear_matches_bilinear_formula(wrap_s, wrap_t):
    n = 4
    rng = np.random.default_rng(7)
    img = rng.random((n, n, 4)).astype(np.float32)  # top row first
    border = np.array([0.9, 0.1, 0.4, 0.7])
    tex = parvo.Texture(img, min_filter="linear", mag_filter="linear", wrap_s=wrap_s,
                        wrap_t=wrap_t, border_color=tuple(border))
    texel = img[::-1].astype(np.float64)  # texel[j, i], j = 0 the bottom row
    uv = rng.uniform(-7.0, 7.0, (200, 2))  # in texels; floor(u - 1/2) + 1 stays in the table

    def read(i, j):
        return border if i < 0 or j < 0 else texel[j, i]

    expect = []
    for u, v in uv:
        i0, j0 = int(np.floor(u - 0.5)), int(np.floor(v - 0.5))
        a, b = (u - 0.5) - i0, (v - 0.5) - j0
        i = (wrap_ref(i0, n, wrap_s), wrap_ref(i0 + 1, n, wrap_s))
        j = (wrap_ref(j0, n, wrap_t), wrap_ref(j0 + 1, n, wrap_t))
        expect.append((1 - a) * (1 - b) * read(i[0], j[0]) + a * (1 - b) * read(i[1], j[0])
                      + (1 - a) * b * read(i[0], j[1]) + a * b * read(i[1], j[1]))
    got = parvo.textureLod(tex, uv / n, 0.0)
    np.testing.assert_allclose(got, np.array(expect), atol=2e-6)


@pytest.mark.parametrize("channels,expect", [
    (1, (0.2, 0.0, 0.0, 1.0)),
    (2, (0.2, 0.4, 0.0, 1.0)),
    (3, (0.2, 0.4, 0.6, 1.0)),  # RGB: no alpha in the format, the border's alpha reads 1
    (4, (0.2, 0.4, 0.6, 0.8)),
])
@pytest.mark.parametrize("filt", ["nearest", "linear"])
def test_border_colour_follows_the_format(channels, expect, filt):
    img = np.full((4, 4, channels), 0.5, np.float32)
    tex = parvo.Texture(img, min_filter=filt, mag_filter=filt, wrap_s="clamp_to_border",
                        wrap_t="clamp_to_border", border_color=(0.2, 0.4, 0.6, 0.8))
    st = np.array([[-0.5, 0.5], [1.5, 0.5], [0.5, -3.0], [2.0, 2.0]])
    np.testing.assert_allclose(parvo.textureLod(tex, st, 0.0), np.tile(expect, (4, 1)),
                               atol=1e-6)
    # Half-way onto the border along s with LINEAR (u = 0: i0 = -1, alpha = 1/2).
    if filt == "linear":
        inside = np.array([0.5, 0.5, 0.5, 1.0 if channels < 4 else 0.5])[:channels].tolist()
        inside = np.array(inside + [0.0, 0.0, 0.0, 1.0][channels:])
        got = parvo.textureLod(tex, np.array([[0.0, 0.5]]), 0.0)[0]
        np.testing.assert_allclose(got, 0.5 * inside + 0.5 * np.array(expect), atol=1e-6)


# --- level of detail and level selection -----------------------------------------------------

COLOURS = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 0], [0, 255, 255],
                    [255, 0, 255], [255, 255, 255]], np.uint8)  # level k of a 64 x 64 texture


def coloured(**kw):
    """64 x 64, 7 levels, level k constant COLOURS[k]."""
    levels = [np.tile(COLOURS[k], (64 >> k, 64 >> k, 1)) for k in range(7)]
    return parvo.Texture.from_levels(levels, **kw)


def colour(k):
    return np.append(COLOURS[k] / 255.0, 1.0)


def blend(k1, k2, f):
    return (1 - f) * colour(k1) + f * colour(k2)


ONE = np.array([[0.3, 0.6]])

# lambda -> level chosen by *_mipmap_nearest: 0 if lambda <= 1/2, else ceil(lambda + 1/2) - 1,
# at most q = 6. At lambda = 1.5, ceil(2.0) - 1 = 1 (ties go down).
NEAREST_LEVEL = [(0.25, 0), (0.5, 0), (0.75, 1), (1.0, 1), (1.25, 1), (1.5, 1), (1.51, 2),
                 (2.5, 2), (2.75, 3), (5.5, 5), (5.75, 6), (6.0, 6), (9.0, 6), (40.0, 6)]
# lambda -> (d1, d2, frac) for *_mipmap_linear: floor(lambda), floor(lambda) + 1, frac(lambda);
# lambda >= q gives the last level.
LINEAR_LEVELS = [(0.25, (0, 1, 0.25)), (1.5, (1, 2, 0.5)), (2.0, (2, 3, 0.0)),
                 (3.75, (3, 4, 0.75)), (5.5, (5, 6, 0.5)), (6.0, (6, 6, 0.0)),
                 (7.3, (6, 6, 0.0)), (100.0, (6, 6, 0.0))]


@pytest.mark.parametrize("min_filter", ["nearest_mipmap_nearest", "linear_mipmap_nearest"])
def test_mipmap_nearest_level_choice(min_filter):
    tex = coloured(min_filter=min_filter)
    for lam, level in NEAREST_LEVEL:
        np.testing.assert_allclose(parvo.textureLod(tex, ONE, lam)[0], colour(level),
                                   atol=1e-6, err_msg=f"lambda {lam}")


@pytest.mark.parametrize("min_filter", ["nearest_mipmap_linear", "linear_mipmap_linear"])
def test_mipmap_linear_blends_two_levels(min_filter):
    tex = coloured(min_filter=min_filter)
    for lam, (d1, d2, f) in LINEAR_LEVELS:
        np.testing.assert_allclose(parvo.textureLod(tex, ONE, lam)[0], blend(d1, d2, f),
                                   atol=1e-6, err_msg=f"lambda {lam}")
    # lambda = 1.5 blends levels 1 and 2 half and half.
    np.testing.assert_allclose(parvo.textureLod(tex, ONE, 1.5)[0],
                               [0.0, 0.5, 0.5, 1.0], atol=1e-6)


@pytest.mark.parametrize("min_filter", ["nearest", "linear"])
def test_non_mipmap_filters_stay_on_the_base_level(min_filter):
    tex = coloured(min_filter=min_filter)
    for lam in (0.5, 1.5, 3.0, 20.0):
        np.testing.assert_allclose(parvo.textureLod(tex, ONE, lam)[0], colour(0), atol=1e-6)


def test_magnification_uses_the_mag_filter():
    # Two texels 0 and 1; at u = 1.25 texels NEAREST gives texel 1, LINEAR 0.75.
    img = np.array([[0.0, 1.0]], np.float32)
    st = np.array([[1.25 / 2, 0.5]])
    for mag, minf, lam, expect in [
        ("nearest", "linear", 0.0, 1.0),     # lambda <= 0: magnified, mag filter
        ("nearest", "linear", -3.0, 1.0),
        ("nearest", "linear", 0.01, 0.75),   # lambda > 0: minified, min filter
        ("linear", "nearest", 0.0, 0.75),
        ("linear", "nearest", -1.0, 0.75),
        ("linear", "nearest", 0.5, 1.0),
    ]:
        tex = parvo.Texture(img, min_filter=minf, mag_filter=mag, wrap_s="clamp_to_edge")
        got = parvo.textureLod(tex, st, lam)[0, 0]
        assert got == pytest.approx(expect, abs=1e-6), (mag, minf, lam)


def test_lod_bias_min_lod_max_lod():
    # textureLod: lambda_base = lod, lambda' = lod + lod_bias (eq. 8.7), then clamped to
    # [min_lod, max_lod] (eq. 8.8), as llvmpipe and softpipe do.
    nn, ll = "nearest_mipmap_nearest", "linear_mipmap_linear"
    cases = [  # (params, lod, min_filter, expected colour)
        (dict(lod_bias=1.0), 0.5, nn, colour(1)),         # 1.5 -> level 1
        (dict(lod_bias=1.0), 0.5, ll, blend(1, 2, 0.5)),
        (dict(lod_bias=-2.0), 3.25, ll, blend(1, 2, 0.25)),
        (dict(lod_bias=-2.0), 1.0, nn, colour(0)),         # -1: magnified
        (dict(lod_bias=100.0), 0.0, ll, colour(6)),        # bias clamps at 16, lambda > q
        (dict(min_lod=2.0), 0.5, nn, colour(2)),
        (dict(min_lod=2.5), 0.0, ll, blend(2, 3, 0.5)),    # min_lod > 0 minifies
        (dict(max_lod=1.25), 4.0, nn, colour(1)),          # ceil(1.75) - 1
        (dict(max_lod=1.25), 4.0, ll, blend(1, 2, 0.25)),
        (dict(max_lod=-1.0), 4.0, ll, colour(0)),          # magnified
        (dict(lod_bias=1.0, max_lod=1.5), 3.0, ll, blend(1, 2, 0.5)),
    ]
    for params, lod, minf, expect in cases:
        tex = coloured(min_filter=minf, **params)
        np.testing.assert_allclose(parvo.textureLod(tex, ONE, lod)[0], expect, atol=1e-6,
                                   err_msg=f"{params} lod {lod} {minf}")


def test_base_level_and_max_level():
    nn, ll = "nearest_mipmap_nearest", "linear_mipmap_linear"
    cases = [  # (base, max, lod, min filter, level sampled or blend)
        (2, 6, 0.0, nn, colour(2)),            # magnified: the base level
        (2, 6, -5.0, ll, colour(2)),
        (2, 6, 1.5, nn, colour(3)),            # lambda relative to the base
        (2, 6, 1.5, ll, blend(3, 4, 0.5)),
        (2, 6, 10.0, ll, colour(6)),
        (0, 3, 10.0, nn, colour(3)),           # q = max_level
        (0, 3, 2.5, ll, blend(2, 3, 0.5)),
        (0, 3, 3.0, ll, colour(3)),
        (2, 3, 0.75, nn, colour(3)),
        (2, 3, 1.75, nn, colour(3)),
        (6, 6, 3.0, ll, colour(6)),
    ]
    for base, top, lod, minf, expect in cases:
        tex = coloured(min_filter=minf).with_params(base_level=base, max_level=top)
        np.testing.assert_allclose(parvo.textureLod(tex, ONE, lod)[0], expect, atol=1e-6,
                                   err_msg=f"base {base} max {top} lod {lod} {minf}")
        # from_levels takes base_level directly, too.
        tex2 = coloured(min_filter=minf, base_level=base, max_level=top)
        np.testing.assert_array_equal(parvo.textureLod(tex2, ONE, lod),
                                      parvo.textureLod(tex, ONE, lod))
    tex = coloured().with_params(base_level=2)
    assert parvo.textureSize(tex, 0) == (16, 16)
    assert parvo.textureSize(tex, 1) == (8, 8)
    assert tex.q == 6
    assert coloured(max_level=3).q == 3
    with pytest.raises(StateError, match="base_level"):
        coloured(base_level=4, max_level=3)


# --- implicit level of detail from the quads -------------------------------------------------


def quads(s0, t0, dx, dy):
    """(4Q, 2) coordinates in quad order (LL, LR, UL, UR) with d/dx = dx, d/dy = dy (Q, 2)."""
    s0 = np.stack([s0, t0], axis=-1).reshape(-1, 2)
    dx = np.broadcast_to(np.asarray(dx, np.float64), s0.shape)
    dy = np.broadcast_to(np.asarray(dy, np.float64), s0.shape)
    return np.stack([s0, s0 + dx, s0 + dy, s0 + dx + dy], axis=1).reshape(-1, 2)


@pytest.mark.parametrize("k", range(9))
def test_texture_level_from_quad_spacing(k):
    tex = coloured(min_filter="nearest_mipmap_nearest", mag_filter="nearest")
    d = 2.0 ** k / 64  # 2^k texels of level 0 per pixel
    rng = np.random.default_rng(k)
    s0, t0 = rng.random(8), rng.random(8)
    expect = colour(min(k, 6))
    for dx, dy in [((d, 0), (0, d)),            # isotropic
                   ((d, 0), (0, d / 8)),        # rho = the larger of the two
                   ((0, d / 3), (0, d)),
                   ((-d, 0), (0, -d))]:         # direction does not matter
        got = parvo.texture(tex, quads(s0, t0, dx, dy))
        np.testing.assert_allclose(got, np.tile(expect, (32, 1)), atol=1e-6,
                                   err_msg=f"k={k} dx={dx} dy={dy}")
    # A shader bias of +1 picks the next level.
    got = parvo.texture(tex, quads(s0, t0, (d, 0), (0, d)), bias=1.0)
    np.testing.assert_allclose(got, np.tile(colour(min(k + 1, 6)), (32, 1)), atol=1e-6)


def test_texture_query_lod():
    lam = 2.3
    d = 2.0 ** lam / 64
    uv = quads(np.array([0.1, 0.7]), np.array([0.2, 0.4]), (d, 0), (0, d))
    cases = [  # (params, expected x, expected y)
        (dict(min_filter="linear_mipmap_linear"), lam, lam),
        (dict(min_filter="nearest_mipmap_linear"), lam, lam),
        (dict(min_filter="nearest_mipmap_nearest"), 2.0, lam),   # ceil(2.8) - 1
        (dict(min_filter="linear_mipmap_nearest", lod_bias=0.3), 3.0, lam + 0.3),
        (dict(min_filter="linear"), 0.0, lam),
        (dict(min_filter="nearest"), 0.0, lam),
        (dict(min_filter="linear_mipmap_linear", lod_bias=0.5), lam + 0.5, lam + 0.5),
        (dict(min_filter="linear_mipmap_linear", max_lod=1.0), 1.0, lam),
        (dict(min_filter="linear_mipmap_linear", min_lod=3.5), 3.5, lam),
        (dict(min_filter="linear_mipmap_linear", max_level=2), 2.0, lam),
        (dict(min_filter="linear_mipmap_linear", lod_bias=-3.0), 0.0, lam - 3.0),
    ]
    for params, x, y in cases:
        q = parvo.textureQueryLod(coloured(**params), uv)
        assert q.shape == (8, 2) and q.dtype == np.float32
        np.testing.assert_allclose(q, np.tile([x, y], (8, 1)), atol=1e-5, err_msg=str(params))


@pytest.mark.parametrize("min_filter", list(MIN_FILTERS))
@pytest.mark.parametrize("aniso", [1.0, 4.0])
def test_texture_grad_equals_texture_with_the_same_derivatives(min_filter, aniso):
    rng = np.random.default_rng(3)
    img = (rng.random((32, 24, 3)) * 255).astype(np.uint8)
    tex = parvo.Texture(img, mipmaps=True, min_filter=min_filter, max_anisotropy=aniso)
    n = 64
    dx = rng.normal(0, 0.05, (n, 2)) * rng.choice([0.01, 1.0, 4.0], (n, 1))
    dy = rng.normal(0, 0.05, (n, 2)) * rng.choice([0.01, 1.0, 4.0], (n, 1))
    uv = quads(rng.uniform(-1, 2, n), rng.uniform(-1, 2, n), dx, dy)
    a = parvo.texture(tex, uv)
    b = parvo.textureGrad(tex, uv, np.repeat(dx, 4, axis=0), np.repeat(dy, 4, axis=0))
    np.testing.assert_array_equal(a, b)


# --- texelFetch and textureSize --------------------------------------------------------------


def test_texel_fetch_uint8_exact():
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (3, 5, 4), dtype=np.uint8)
    img[0, 0] = [0, 1, 254, 255]
    tex = parvo.Texture(img, mipmaps=True)
    j, i = np.mgrid[0:3, 0:5]
    ij = np.stack([i.ravel(), j.ravel()], axis=1)
    got = parvo.texelFetch(tex, ij)
    expect = img[::-1][j.ravel(), i.ravel()]  # j = 0 is the image's bottom row
    np.testing.assert_array_equal(got, (expect / 255.0).astype(np.float32))
    np.testing.assert_array_equal(np.rint(got * 255), expect)
    # The bottom-left texel is the image's last row, first column.
    np.testing.assert_array_equal(parvo.texelFetch(tex, np.array([[0, 0]]))[0],
                                  (img[2, 0] / 255.0).astype(np.float32))
    # Outside the level: zeros.
    out = np.array([[-1, 0], [5, 0], [0, 3], [0, -1], [2**40, 0]])
    np.testing.assert_array_equal(parvo.texelFetch(tex, out), np.zeros((5, 4), np.float32))
    # lod 1 is the 2 x 1 level; (2, 0) is outside it.
    assert parvo.texelFetch(tex, np.array([[0, 0], [1, 0], [2, 0]]), lod=1).shape == (3, 4)
    assert np.all(parvo.texelFetch(tex, np.array([[2, 0]]), lod=1) == 0)
    with pytest.raises(ShapeError, match="lod"):
        parvo.texelFetch(tex, ij, lod=3)
    with pytest.raises(ShapeError, match="integer"):
        parvo.texelFetch(tex, ij.astype(np.float64))


def test_texel_fetch_float32_exact():
    rng = np.random.default_rng(1)
    img = rng.normal(0, 10, (4, 3, 4)).astype(np.float32)
    img[0, 0] = [np.float32(1e-30), -0.0, 3.4e38, np.float32(1 / 3)]
    tex = parvo.Texture(img)
    j, i = np.mgrid[0:4, 0:3]
    got = parvo.texelFetch(tex, np.stack([i.ravel(), j.ravel()], axis=1))
    np.testing.assert_array_equal(got, img[::-1][j.ravel(), i.ravel()])


@pytest.mark.parametrize("w,h,sizes", [
    (5, 3, [(5, 3), (2, 1), (1, 1)]),
    (7, 1, [(7, 1), (3, 1), (1, 1)]),
    (1, 9, [(1, 9), (1, 4), (1, 2), (1, 1)]),
    (100, 37, [(100, 37), (50, 18), (25, 9), (12, 4), (6, 2), (3, 1), (1, 1)]),
    (64, 64, [(64 >> k, 64 >> k) for k in range(7)]),
    (1, 1, [(1, 1)]),
    (16384, 1, [(16384 >> k, 1) for k in range(15)]),
])
def test_mip_level_sizes_floor_rule(w, h, sizes):
    assert mip_level_count(w, h) == len(sizes) == int(np.floor(np.log2(max(w, h)))) + 1
    assert [mip_level_size(w, h, k) for k in range(len(sizes))] == sizes
    if w * h > 10000:
        return
    tex = parvo.Texture(np.zeros((h, w), np.uint8), mipmaps=True)
    assert [(lv.shape[1], lv.shape[0]) for lv in tex.levels] == sizes
    assert [parvo.textureSize(tex, k) for k in range(len(sizes))] == sizes
    assert tex.q == len(sizes) - 1
    if len(sizes) > 1:
        assert parvo.textureSize(tex.with_params(base_level=1), 0) == sizes[1]


# --- generated mip levels ---------------------------------------------------------------------


def test_generate_mipmaps_constant_stays_constant():
    tex = parvo.Texture(np.full((37, 100, 3), 77, np.uint8), mipmaps=True)
    for lv in tex.levels:
        np.testing.assert_allclose(lv[..., :3], 77 / 255, atol=1e-6)
        np.testing.assert_array_equal(lv[..., 3], 1.0)


def test_box_filter_4x4_exact_averages():
    img = np.arange(16, dtype=np.float32).reshape(4, 4) * 4  # top row first
    tex = parvo.Texture(img, mipmaps=True)
    l1 = tex.level_image(1)[..., 0]
    # Each texel of level 1 averages a 2 x 2 block: (0+4+16+20)/4 = 10, ...
    np.testing.assert_array_equal(l1, [[10, 18], [42, 50]])
    np.testing.assert_array_equal(tex.level_image(2)[..., 0], [[30]])


def test_odd_sizes_integrate_the_right_source_texels():
    # 5 -> 2: each texel integrates 2.5 source texels:
    # (x0 + x1 + x2/2) / 2.5 and (x2/2 + x3 + x4) / 2.5.
    tex = parvo.Texture(np.array([[1, 2, 4, 8, 16]], np.float32), mipmaps=True)
    np.testing.assert_allclose(tex.level_image(1)[0, :, 0], [2.0, 10.4], rtol=1e-6)
    np.testing.assert_allclose(tex.level_image(2)[0, :, 0], [6.2], rtol=1e-6)
    # 3 -> 1 along t: the mean of the three.
    tex = parvo.Texture(np.array([[3], [5], [13]], np.float32), mipmaps=True)
    np.testing.assert_allclose(tex.level_image(1)[:, 0, 0], [7.0], rtol=1e-6)
    # 7 x 6 -> 3 x 3: rows 2 -> 1 exactly, columns 7/3 each.
    img = np.random.default_rng(2).random((6, 7)).astype(np.float32)
    tex = parvo.Texture(img, mipmaps=True)
    rows = (img[0::2] + img[1::2]) / 2  # (3, 7), top first
    w = 7 / 3
    cols = [(rows[:, 0] + rows[:, 1] + rows[:, 2] / 3) / w,
            (rows[:, 2] * 2 / 3 + rows[:, 3] + rows[:, 4] * 2 / 3) / w,
            (rows[:, 4] / 3 + rows[:, 5] + rows[:, 6]) / w]
    np.testing.assert_allclose(tex.level_image(1)[..., 0], np.stack(cols, axis=1), atol=1e-6)


@pytest.mark.parametrize("h, w", [(2, 2), (1, 8), (8, 1), (4, 16), (16, 4), (64, 64),
                                  (6, 10), (128, 32), (32, 128)])
def test_halving_is_the_weight_contraction_bit_for_bit(h, w):
    # Even sizes take two-term sums; they must give the bits of the full weight contraction,
    # negative zeros included (which the contraction's sums turn into +0).
    img = np.random.default_rng(h * w).random((h, w, 4)) * 10 - 3
    img[: h // 2, :, 1] = -0.0
    height, width = max(1, h // 2), max(1, w // 2)
    wy, wx = _box_weights(h, height), _box_weights(w, width)
    ref = np.einsum("yi,ijc,xj->yxc", wy, img, wx, optimize=True)
    out = box_downsample(img, width, height)
    assert out.shape == ref.shape
    assert out.tobytes() == ref.tobytes(), np.count_nonzero(out != ref)
    # A float32 level (as level 0 comes) is read as float64 as it is summed.
    img32 = img.astype(np.float32)
    ref32 = np.einsum("yi,ijc,xj->yxc", wy, img32.astype(np.float64), wx, optimize=True)
    out32 = box_downsample(img32, width, height)
    assert out32.dtype == np.float64
    assert out32.tobytes() == ref32.tobytes(), np.count_nonzero(out32 != ref32)


@pytest.mark.parametrize("shape", [(3, 5), (37, 100), (9, 1), (27, 45, 4)])
def test_box_filter_preserves_the_mean(shape):
    img = np.random.default_rng(4).random(shape).astype(np.float32)
    tex = parvo.Texture(img, mipmaps=True)
    m0 = tex.levels[0].mean(axis=(0, 1))
    for lv in tex.levels[1:]:
        np.testing.assert_allclose(lv.mean(axis=(0, 1)), m0, atol=2e-6)


def test_srgb_mipmaps_filter_in_linear_light():
    checker = ((np.indices((4, 4)).sum(axis=0) % 2) * 255).astype(np.uint8)
    img = np.stack([checker] * 3 + [checker], axis=-1)  # RGBA, alpha a checker too
    srgb_half = 1.055 * 0.5 ** (1 / 2.4) - 0.055
    assert srgb_half == pytest.approx(0.7354, abs=1e-4)
    tex = parvo.Texture(img, mipmaps="srgb")
    lin = parvo.Texture(img, mipmaps=True)
    for k in (1, 2):
        np.testing.assert_allclose(tex.levels[k][..., :3], srgb_half, atol=1e-5)
        np.testing.assert_allclose(tex.levels[k][..., 3], 0.5, atol=1e-6)  # alpha is linear
        np.testing.assert_allclose(lin.levels[k], 0.5, atol=1e-6)
    np.testing.assert_array_equal(tex.levels[0], lin.levels[0])  # level 0 untouched


# --- channels and image files -------------------------------------------------------------------


@pytest.mark.parametrize("shape,expect", [
    ((2, 2), (0.2, 0.0, 0.0, 1.0)),
    ((2, 2, 1), (0.2, 0.0, 0.0, 1.0)),
    ((2, 2, 2), (0.2, 0.4, 0.0, 1.0)),
    ((2, 2, 3), (0.2, 0.4, 0.6, 1.0)),
    ((2, 2, 4), (0.2, 0.4, 0.6, 0.8)),
])
def test_channel_expansion(shape, expect):
    vals = np.array([0.2, 0.4, 0.6, 0.8], np.float32)
    img = np.broadcast_to(vals[: shape[2]] if len(shape) == 3 else vals[0], shape).copy()
    tex = parvo.Texture(img)
    got = parvo.texelFetch(tex, np.array([[0, 0], [1, 1]]))
    np.testing.assert_allclose(got, np.tile(expect, (2, 1)), atol=1e-7)
    got = parvo.textureLod(tex, np.array([[0.3, 0.8]]), 0.0)
    np.testing.assert_allclose(got[0], expect, atol=1e-6)


@pytest.mark.parametrize("mode", ["L", "RGB", "RGBA"])
def test_from_file_round_trip(tmp_path, mode):
    from PIL import Image

    rng = np.random.default_rng(5)
    chans = {"L": 1, "RGB": 3, "RGBA": 4}[mode]
    arr = rng.integers(0, 256, (3, 4, chans), dtype=np.uint8)  # top row first
    path = tmp_path / f"img_{mode}.png"
    Image.fromarray(arr[..., 0] if chans == 1 else arr, mode).save(path)
    tex = parvo.Texture.from_file(path)
    rgba = np.concatenate([np.repeat(arr, 3, axis=-1) if chans == 1 else arr[..., :3],
                           arr[..., 3:] if chans == 4 else np.full((3, 4, 1), 255, np.uint8)],
                          axis=-1)
    np.testing.assert_array_equal(np.rint(tex.level_image(0) * 255), rgba)
    # texel (i, 0) is the image's bottom row, (i, 2) its top row.
    got = parvo.texelFetch(tex, np.array([[1, 0], [1, 2], [3, 1]]))
    np.testing.assert_array_equal(np.rint(got * 255), rgba[[2, 0, 1], [1, 1, 3]])
    # t near 0 samples the bottom row, t near 1 the top one.
    tex_n = parvo.Texture.from_file(path, min_filter="nearest", mag_filter="nearest")
    got = parvo.textureLod(tex_n, np.array([[0.1, 0.01], [0.1, 0.99]]), 0.0)
    np.testing.assert_array_equal(np.rint(got * 255), rgba[[2, 0], [0, 0]])


def test_from_file_bad_path(tmp_path):
    with pytest.raises(ShapeError, match="cannot read image"):
        parvo.Texture.from_file(tmp_path / "missing.png")
    (tmp_path / "junk.png").write_bytes(b"not a png")
    with pytest.raises(ShapeError, match="cannot read image"):
        parvo.Texture.from_file(tmp_path / "junk.png")


# --- perspective-correct texture coordinates ---------------------------------------------------

W = H = 96
EYE = (0.0, 1.0, 2.0)
# A floor quad y = 0 from z = 1 (t = 0) to z = -5 (t = 1), x in [-1, 1] (s from 0 to 1).
FLOOR = np.array([[-1, 0, 1], [1, 0, 1], [1, 0, -5], [-1, 0, -5]], np.float64)
FLOOR_UV = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float64)


def _mvp():
    return T.perspective(60, W / H, 0.1, 100) @ T.look_at(EYE, (0, 0, -3), (0, 1, 0))


def _checker_texture():
    k = 8
    j, i = np.mgrid[0:k, 0:k]  # row j of the image is texel row k - 1 - j
    img = (((i + (k - 1 - j)) % 2) * 255).astype(np.uint8)
    return parvo.Texture(img, min_filter="nearest", mag_filter="nearest"), k


def _draw_floor(qualifier):
    tex, _ = _checker_texture()
    clip = (np.c_[FLOOR, np.ones(4)] @ _mvp().T).astype(np.float32)
    prog = parvo.Program(lambda v, u: {"gl_Position": v.p, "uv": v.uv},
                         lambda f, u: parvo.texture(u.tex, f.uv),
                         qualifiers={"uv": qualifier})
    fb = parvo.Framebuffer(W, H).clear((0, 0, 0, 0))
    parvo.draw(fb, prog, {"p": clip, "uv": FLOOR_UV.astype(np.float32)},
               np.array([[0, 1, 2], [0, 2, 3]]), {"tex": tex})
    return fb.to_array()  # top row first


def _analytic_floor():
    """Checker value (0/1) and coverage at each pixel centre, by intersecting the eye ray
    with the plane y = 0 (image top row first)."""
    _, k = _checker_texture()
    inv = np.linalg.inv(_mvp())
    row, col = np.mgrid[0:H, 0:W]
    x = 2 * (col + 0.5) / W - 1
    y = 2 * ((H - 1 - row) + 0.5) / H - 1

    def unproject(z):
        p = np.stack([x, y, np.full_like(x, z), np.ones_like(x)], axis=-1) @ inv.T
        return p[..., :3] / p[..., 3:]

    near, far = unproject(-1.0), unproject(1.0)
    d = far - near
    lam = -near[..., 1] / d[..., 1]
    hit = near + lam[..., None] * d
    s = (hit[..., 0] + 1) / 2
    t = (1 - hit[..., 2]) / 6
    inside = (lam > 0) & (s >= 0) & (s < 1) & (t >= 0) & (t < 1)
    value = (np.floor(k * s) + np.floor(k * t)) % 2
    return value, inside


def test_perspective_correct_texture_coordinates():
    value, inside = _analytic_floor()
    smooth, flat = _draw_floor("smooth"), _draw_floor("noperspective")
    drawn = smooth[..., 3] > 0
    both = drawn & inside
    assert both.sum() > 0.3 * W * H
    assert (drawn != inside).sum() <= 0.01 * both.sum()  # coverage agrees but for edge pixels
    smooth_v = smooth[..., 0] > 127
    agree = (smooth_v == (value == 1))[both].mean()
    assert agree >= 0.995, f"smooth uv agrees with the ray-plane checker on {agree:.2%}"
    flat_v = flat[..., 0] > 127
    agree_np = (flat_v == (value == 1))[both].mean()
    assert agree_np < 0.8, f"noperspective uv should not match; agrees on {agree_np:.2%}"


# --- bad input ----------------------------------------------------------------------------------


IMG = np.zeros((4, 4, 3), np.uint8)


@pytest.mark.parametrize("param,value,listed", [
    ("min_filter", "trilinear", "linear_mipmap_linear"),
    ("mag_filter", "linear_mipmap_linear", "'nearest', 'linear'"),
    ("mag_filter", 3, "'linear'"),
    ("wrap_s", "clamp", "mirror_clamp_to_edge"),
    ("wrap_t", "GL_REPEAT", "clamp_to_border"),
])
def test_unknown_names_list_the_accepted_ones(param, value, listed):
    with pytest.raises(StateError, match="accepted") as e:
        parvo.Texture(IMG, **{param: value})
    assert listed in str(e.value) and param in str(e.value)


def test_names_are_case_insensitive():
    tex = parvo.Texture(IMG, mipmaps=True, min_filter="LINEAR_MIPMAP_NEAREST", wrap_s="Repeat")
    assert tex.state.min_filter == "linear_mipmap_nearest" and tex.state.wrap_s == "repeat"


@pytest.mark.parametrize("min_filter", [m for m in MIN_FILTERS if "mipmap" in m])
def test_mipmap_filter_without_levels_says_how_to_build_them(min_filter):
    with pytest.raises(StateError) as e:
        parvo.Texture(IMG, min_filter=min_filter)
    msg = str(e.value)
    assert "mipmaps=True" in msg and "generate_mipmaps" in msg and "missing" in msg
    # Without a min_filter, a texture without levels samples LINEAR (not GL's black).
    assert parvo.Texture(IMG).state.min_filter == "linear"
    # A partial pyramid: level 2 missing.
    tex = parvo.Texture(np.zeros((8, 8), np.uint8))
    tex.set_level(1, np.zeros((4, 4), np.uint8))
    with pytest.raises(StateError, match=r"\[2, 3\]"):
        tex.with_params(min_filter=min_filter)
    tex.generate_mipmaps()
    assert tex.with_params(min_filter=min_filter).q == 3


@pytest.mark.parametrize("image,match", [
    (np.zeros((0, 4, 3), np.uint8), "1 to 16384"),
    (np.zeros((4, 0), np.uint8), "1 to 16384"),
    (np.zeros((1, 16385), np.uint8), "1 to 16384"),
    (np.zeros((4, 4, 3), np.int32), "uint8 or float32"),
    (np.zeros((4, 4, 3), bool), "uint8 or float32"),
    (np.zeros((4, 4, 5), np.uint8), "1 to 4 channels"),
    (np.zeros((4, 4, 0), np.uint8), "1 to 4 channels"),
    (np.zeros(4, np.uint8), "1 to 4 channels"),
    (np.full((4, 4), np.nan, np.float32), "non-finite"),
    (np.array([[0.0, np.inf]]), "non-finite"),
])
def test_bad_images(image, match):
    with pytest.raises(ShapeError, match=match):
        parvo.Texture(image)


def test_bad_levels_and_parameters():
    tex = parvo.Texture(np.zeros((8, 4), np.uint8))
    with pytest.raises(ShapeError, match="must be 2x4"):
        tex.set_level(1, np.zeros((3, 2), np.uint8))
    with pytest.raises(ShapeError, match=r"\[1, 3\]"):
        tex.set_level(4, np.zeros((1, 1), np.uint8))
    with pytest.raises(ShapeError, match="non-empty list"):
        parvo.Texture.from_levels([])
    for kw, match in [(dict(max_anisotropy=0.5), "max_anisotropy"),
                      (dict(max_anisotropy=17), "max_anisotropy"),
                      (dict(lod_bias=float("nan")), "lod_bias"),
                      (dict(min_lod="low"), "min_lod"),
                      (dict(border_color=(1, 2, 3)), "border_color"),
                      (dict(border_color=(0, 0, 0, np.nan)), "border_color"),
                      (dict(base_level=-1), "base_level"),
                      (dict(base_level=3, max_level=2), "base_level"),
                      (dict(base_level=1.0), "base_level"),
                      (dict(mipmaps="yes"), "mipmaps"),
                      (dict(wrap="repeat"), "unknown texture parameters")]:
        with pytest.raises(StateError, match=match):
            parvo.Texture(IMG, **kw)
    with pytest.raises(StateError, match="base_level 1 has no image"):
        parvo.Texture(IMG).with_params(base_level=1)


@pytest.mark.parametrize("coords", [np.zeros((4, 3)), np.zeros(8), np.zeros((4, 2, 1)),
                                    np.array([["a", "b"]] * 4), np.zeros((4, 2), complex)])
def test_bad_coordinates(coords):
    tex = parvo.Texture(IMG, mipmaps=True)
    for fn in (lambda c: parvo.texture(tex, c), lambda c: parvo.textureLod(tex, c, 0.0),
               lambda c: parvo.textureQueryLod(tex, c),
               lambda c: parvo.textureGrad(tex, c, c, c)):
        with pytest.raises(ShapeError, match=r"\(F, 2\)"):
            fn(coords)


def test_bad_sampler_and_arguments():
    tex = parvo.Texture(IMG, mipmaps=True)
    uv = np.zeros((8, 2))
    with pytest.raises(ShapeError, match="parvo.Texture"):
        parvo.texture(IMG, uv)
    with pytest.raises(ShapeError, match="parvo.Texture"):
        parvo.texelFetch("tex", np.zeros((1, 2), int))
    with pytest.raises(ShapeError, match="parvo.Texture"):
        parvo.textureSize(None)
    with pytest.raises(ShapeError, match="multiple of 4"):
        parvo.texture(tex, np.zeros((6, 2)))
    with pytest.raises(ShapeError, match="2x2 quads"):
        parvo.textureQueryLod(tex, np.zeros((3, 2)))
    with pytest.raises(ShapeError, match="lod"):
        parvo.textureLod(tex, uv, np.zeros(5))
    with pytest.raises(ShapeError, match="bias"):
        parvo.texture(tex, uv, bias=np.zeros((8, 2)))
    with pytest.raises(ShapeError, match="shape of uv"):
        parvo.textureGrad(tex, uv, np.zeros((8, 2)), np.zeros((4, 2)))
    # Per-fragment lod and bias arrays work.
    assert parvo.textureLod(tex, uv, np.arange(8.0)).shape == (8, 4)
    assert parvo.texture(tex, uv, bias=np.ones((8, 1))).shape == (8, 4)


@pytest.mark.parametrize("min_filter", list(MIN_FILTERS))
@pytest.mark.parametrize("wrap", WRAP_MODES)
def test_non_finite_and_huge_coordinates(min_filter, wrap):
    img = np.random.default_rng(6).integers(1, 256, (8, 8, 4), dtype=np.uint8)
    tex = parvo.Texture(img, mipmaps=True, min_filter=min_filter, wrap_s=wrap, wrap_t=wrap,
                        border_color=(0.5, 0.5, 0.5, 0.5), max_anisotropy=8.0)
    nan, inf = np.nan, np.inf
    uv = np.array([[nan, 0.5], [0.5, nan], [inf, 0.5], [0.5, -inf],     # quad 0: all bad
                   [0.3, 0.3], [nan, 0.3], [0.3, 0.7], [0.7, 0.7],      # quad 1: one bad
                   [1e30, 0.2], [-1e30, 0.2], [0.2, 1e30], [1e30, -1e30],  # quad 2: huge
                   [0.1, 0.1], [1e30, 0.1], [0.1, 0.2], [0.2, 0.2]])    # quad 3: huge gradient
    for out in (parvo.texture(tex, uv), parvo.textureLod(tex, uv, 0.5),
                parvo.textureGrad(tex, uv, np.full_like(uv, nan), np.full_like(uv, inf)),
                parvo.textureGrad(tex, uv, np.full_like(uv, 1e30), np.zeros_like(uv))):
        assert out.shape == (16, 4) and np.all(np.isfinite(out))
        np.testing.assert_array_equal(out[[0, 1, 2, 3, 5]], 0.0)  # documented: (0, 0, 0, 0)
        assert np.all((out >= 0) & (out <= 1))
        assert np.all(out[[4, 6, 7]] > 0)
    q = parvo.textureQueryLod(tex, uv)
    assert q.shape == (16, 2)
    # Non-finite lod and bias do not crash either.
    assert np.all(np.isfinite(parvo.textureLod(tex, uv[4:8], np.array([nan, inf, -inf, 1e30]))))
    assert np.all(np.isfinite(parvo.texture(tex, uv[4:8], bias=nan)))


def test_texture_in_a_fragment_shader_draw():
    """parvo.texture inside parvo.draw: a screen-aligned quad showing a 4 x 4 texture 1:1 with
    NEAREST reproduces the image, top row first."""
    img = np.random.default_rng(8).integers(0, 256, (4, 4, 4), dtype=np.uint8)
    tex = parvo.Texture(img, min_filter="nearest", mag_filter="nearest")
    clip = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], np.float32)
    prog = parvo.Program(lambda v, u: {"gl_Position": v.p, "uv": v.uv},
                         lambda f, u: parvo.texture(u.tex, f.uv))
    fb = parvo.Framebuffer(4, 4)
    parvo.draw(fb, prog, {"p": clip, "uv": FLOOR_UV.astype(np.float32)},
               np.array([[0, 1, 2], [0, 2, 3]]), {"tex": tex})
    np.testing.assert_array_equal(fb.to_array(), img)


@pytest.mark.parametrize("max_anisotropy", [1, 4, 8, 16])
def test_anisotropic_samples_cover_the_footprint_even_when_lambda_is_magnification(max_anisotropy):
    # 1-texel black/white stripes; a footprint 8 texels long across them and half a texel
    # wide: the average is 1/2 whatever N is, also when log2(rho_max / N) <= 0.
    n = 64
    img = np.zeros((n, n), np.float32)
    img[:, 1::2] = 1.0
    tex = parvo.Texture(img, mipmaps=True, min_filter="linear_mipmap_linear",
                        max_anisotropy=max_anisotropy)
    s0, t0, ds, dt = 33.5 / n, 0.5, 8.0 / n, 0.5 / n
    uv = np.array([[s0, t0], [s0 + ds, t0], [s0, t0 + dt], [s0 + ds, t0 + dt]])
    assert parvo.texture(tex, uv)[0, 0] == pytest.approx(0.5, abs=1e-6)


@pytest.mark.parametrize("min_filter", ["linear_mipmap_linear", "linear_mipmap_nearest",
                                        "linear"])
def test_texture_by_the_vector_lane_filters_is_the_general_kernel(min_filter):
    # texture() from a shader's chunk samples a texture that the vector-lane filters take
    # (power-of-two levels, LINEAR, repeating, isotropic) with a kernel of those filters
    # alone; it must give the general kernel's bits: coordinates near and far, footprints
    # of every size, non-finite ones, float32 and float64, with and without a bias.
    from parvo._kernels import sampling

    rng = np.random.default_rng(5)
    img = rng.integers(0, 256, (64, 32, 4), dtype=np.uint8)
    tex = parvo.Texture(img, mipmaps=min_filter != "linear", min_filter=min_filter,
                        lod_bias=0.25)
    arrays = tex.sampler_arrays()
    assert sampling.filters_in_lanes(arrays)
    quads = 3 * sampling.QUAD_BLOCK + 5  # blocks of footprints, and a last part-block
    centre = rng.uniform(-3.0, 3.0, (quads, 1, 2))
    size = 10.0 ** rng.uniform(-4.0, 0.5, (quads, 1, 1))
    uv = (centre + size * rng.standard_normal((quads, 4, 2))).reshape(-1, 2)
    uv[::37] = np.nan
    uv[5::41, 0] = np.inf
    uv[7::43, 1] = 1e30
    for coords in (uv.astype(np.float32), uv):
        for bias in (0.0, -1.5, 2.25):
            general, lanes = (np.empty((len(uv), 4), np.float32) for _ in range(2))
            sampling.sample_quads_serial(*arrays, coords, bias, general)
            sampling.sample_quads_serial_in_lanes(*arrays, coords, bias, lanes)
            assert lanes.tobytes() == general.tobytes()
            if coords.dtype == np.float32:
                # The register paths, samples as rows and as planes.
                rows, planes = np.empty((len(uv), 4), np.float32), np.empty((4, len(uv)),
                                                                           np.float32)
                sampling.sample_quads_rows_in_lanes(*arrays, coords, bias, rows)
                sampling.sample_quads_planes_in_lanes(*arrays, np.ascontiguousarray(coords.T),
                                                      bias, planes)
                assert rows.tobytes() == general.tobytes()
                assert planes.T.tobytes() == general.tobytes()
    # What a compiled shader gets: a LaneSampler for this texture, a Sampler otherwise.
    assert type(tex.shader_sampler()).__name__ == "LaneSampler"
    clamped = parvo.Texture(img, mipmaps=True, min_filter=min_filter, wrap_s="clamp_to_edge")
    assert type(clamped.shader_sampler()).__name__ == "Sampler"


def test_a_texture_samples_its_new_levels_and_parameters_after_a_change():
    # sampler_arrays() is kept from call to call; a change of levels or parameters must show.
    rng = np.random.default_rng(21)
    img = rng.integers(0, 256, (16, 16, 4), dtype=np.uint8)
    uv = np.array([[0.3, 0.3], [0.39, 0.3], [0.3, 0.39], [0.39, 0.39]], np.float32)  # levels 0, 1

    def fresh(**kw):
        t = parvo.Texture(img, mipmaps=True, min_filter="linear_mipmap_linear")
        for level, image in kw.pop("levels", {}).items():
            t.set_level(level, image)
        return parvo.texture(t.with_params(**kw), uv) if kw else parvo.texture(t, uv)

    tex = parvo.Texture(img, mipmaps=True, min_filter="linear_mipmap_linear")
    before = parvo.texture(tex, uv)
    assert tex.sampler_arrays() is tex.sampler_arrays()
    level1 = np.full((8, 8, 4), 255, np.uint8)
    tex.set_level(1, level1)
    after = parvo.texture(tex, uv)
    assert not np.array_equal(before, after)
    assert np.array_equal(after, fresh(levels={1: level1}))
    biased = tex.with_params(lod_bias=1.5)
    assert np.array_equal(parvo.texture(biased, uv), fresh(levels={1: level1}, lod_bias=1.5))
    tex.base_level = 1
    assert tex.sampler_arrays().levels[0] == 1
    tex.generate_mipmaps()
    assert np.array_equal(parvo.texture(tex.with_params(base_level=0), uv), before)
