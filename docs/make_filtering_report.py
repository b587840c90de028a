"""Write docs/filtering.md and docs/images/filtering/: texture filters against the ground truth.

Two scenes, a checkerboard and an fBm noise texture on a floor that recedes to the horizon,
rendered with each of GL's minification filters, with anisotropic filtering, with EWA
(``parvo.textureEWA``) and, as the ground truth, supersampled (a regular grid of K x K or more
samples per pixel of ``textureLod(tex, uv, 0)`` with a linear mag filter, box-filtered by
``Framebuffer.resolve``: the average of the bilinearly reconstructed texture over each pixel's
exact inverse-mapped square). PSNR against the ground truth over the floor and over the band
just below the horizon; pictures, zooms and the debug views of the level of detail.

    python docs/make_filtering_report.py [--ss 16] [--check-ss 8] [--out docs]

Every number in the report comes from this run (about two minutes on 2 cores). ``--check-ss``
is the factor of a second, coarser reference that measures how far the ground truth has
converged (0 skips it).
"""

import argparse
import datetime
import os
import platform
import time
from pathlib import Path

import numpy as np
from PIL import Image

import parvo
from parvo import transforms as T
from parvo.textures import (Texture, anisotropy_view, level_view, lod_view, texture,
                            textureEWA, textureLod, textureQueryLod)
from parvo.textures.filters import LEVEL_COLORS

W, H = 384, 256                 # output image
FOV = 40.0                      # vertical field of view, degrees
EYE_HEIGHT = 1.0
PITCH = np.degrees(np.arctan(0.5625 * np.tan(np.radians(FOV / 2))))  # horizon at row 56
FLOOR = 4000.0                  # the floor runs to z = -FLOOR: within 0.1 pixel of the horizon
REPEAT = 8.0                    # world units per texture repeat
SKY = (0.55, 0.68, 0.85)
TILE = 64                       # ground truth rendered in TILE x TILE output-pixel tiles
FAR_ROWS = 32                   # the "far" band: this many rows of floor below the horizon
ZOOM = dict(x0=W // 2 - 48, width=96, above=4, height=32, scale=4)

FILTERS = [
    # (key, label, sampler parameters or "ewa")
    ("nearest", "nearest", dict(min_filter="nearest")),
    ("linear", "linear", dict(min_filter="linear")),
    ("nmn", "nearest_mipmap_nearest", dict(min_filter="nearest_mipmap_nearest")),
    ("lmn", "linear_mipmap_nearest", dict(min_filter="linear_mipmap_nearest")),
    ("nml", "nearest_mipmap_linear", dict(min_filter="nearest_mipmap_linear")),
    ("trilinear", "linear_mipmap_linear (trilinear)", dict(min_filter="linear_mipmap_linear")),
    ("aniso4", "trilinear, max_anisotropy 4",
     dict(min_filter="linear_mipmap_linear", max_anisotropy=4)),
    ("aniso16", "trilinear, max_anisotropy 16",
     dict(min_filter="linear_mipmap_linear", max_anisotropy=16)),
    ("ewa", "EWA (textureEWA)", "ewa"),
]


# Scene ---------------------------------------------------------------------------------

def floor_mesh():
    L = FLOOR
    P = np.array([[-L, 0, 2], [L, 0, 2], [L, 0, -L], [-L, 0, -L]], np.float32)
    uv = np.c_[P[:, 0], -P[:, 2]] / REPEAT
    return {"p": P, "uv": uv.astype(np.float32)}, np.array([[0, 1, 2], [0, 2, 3]])


def view_projection():
    d = np.tan(np.radians(PITCH))
    view = T.look_at((0.0, EYE_HEIGHT, 0.0), (0.0, EYE_HEIGHT - d, -1.0), (0.0, 1.0, 0.0))
    proj = T.perspective(FOV, W / H, 0.05, 2.0 * FLOOR)
    return proj, view


def horizon_row():
    """The image row (top first) of the horizon line: where the direction (0, 0, -1) lands."""
    proj, view = view_projection()
    c = proj @ view @ np.array([0.0, 0.0, -1.0, 0.0])
    y_win = (c[1] / c[3] + 1) * H / 2
    return H - y_win


def vertex(v, u):
    p = np.c_[v.p, np.ones(len(v.p))]
    return {"gl_Position": p @ u.mvp.T, "uv": v.uv}


def render(fs, uniforms, width=W, height=H, mvp=None):
    attrs, idx = floor_mesh()
    proj, view = view_projection()
    fb = parvo.Framebuffer(width, height).clear((*SKY, 0.0))
    u = dict(uniforms, mvp=(proj @ view if mvp is None else mvp).astype(np.float64))
    parvo.draw(fb, parvo.Program(vertex, fs), attrs, idx, u)
    return fb


def tile_matrix(x0, y0, tw, th):
    """Clip-space transform that maps window pixels [x0, x0+tw] x [y0, y0+th] to the viewport."""
    sx, sy = W / tw, H / th
    cx, cy = (2 * x0 + tw) / W - 1, (2 * y0 + th) / H - 1
    M = np.eye(4)
    M[0, 0], M[0, 3] = sx, -sx * cx
    M[1, 1], M[1, 3] = sy, -sy * cy
    return M


# Rows of floor below the horizon -> vertical samples per pixel, as a multiple of the
# horizontal ones: the footprint's length in depth grows as 1 / (rows below the horizon)^2,
# so the regular sample grid is made taller there (up to 32 x 16 = 512 samples down a pixel).
TALL = ((4, 32), (8, 16), (16, 8), (32, 4), (64, 2))


def row_bands(k):
    """(first image row, number of rows, vertical factor ky) covering the image."""
    h0 = int(np.floor(horizon_row() + 1e-3))
    edges = [(0, h0, k)]
    start = h0
    for below, m in TALL:
        edges.append((start, h0 + below - start, k * m))
        start = h0 + below
    edges.append((start, H - start, k))
    return [e for e in edges if e[1] > 0]


def ground_truth(tex, k):
    """Supersampled reference: textureLod(tex, uv, 0) on a regular grid in each pixel, averaged.

    k x (k m) samples per pixel: k across, k m down, with m from ``TALL`` (1 far below the
    horizon). Each band of rows is rendered tile by tile (a sub-frustum per tile, so memory
    stays small) at k times the width and k m times the height, box-filtered by
    ``Framebuffer.resolve(k)``, and each group of m rows left is averaged.
    Returns (H, W, 4) float32, top row first, and the samples per pixel of each row.
    """
    proj, view = view_projection()
    base = tex.with_params(min_filter="linear", mag_filter="linear", max_anisotropy=1)
    img = np.zeros((H, W, 4), np.float32)
    spp = np.zeros(H, np.int64)

    def fs(f, u):
        return textureLod(u.tex, f.uv, 0.0)

    for r0, n, ky in row_bands(k):
        m = ky // k
        th_max = max(1, TILE * k // ky)       # tiles of at most (TILE k) x (TILE k) samples
        for r in range(r0, r0 + n, th_max):
            th = min(th_max, r0 + n - r)
            y0 = H - (r + th)                               # window row of the tile's bottom
            for x0 in range(0, W, TILE):
                tw = min(TILE, W - x0)
                mvp = tile_matrix(x0, y0, tw, th) @ proj @ view
                fb = render(fs, {"tex": base}, tw * k, th * ky, mvp).resolve(k)
                c = fb.color.reshape(th, m, tw, 4).mean(axis=1)  # window orientation
                img[r:r + th, x0:x0 + tw] = c[::-1]
            spp[r:r + th] = k * ky
    return img, spp


# Textures ------------------------------------------------------------------------------

def checker_image(size=256, checks=8):
    cell = size // checks
    yy, xx = np.mgrid[0:size, 0:size]
    v = ((xx // cell + yy // cell) % 2 * 255).astype(np.uint8)
    return np.stack([v] * 3, -1)


def gradient_noise(n, period, rng):
    """Periodic 2D gradient (Perlin-style) noise on an n x n grid with period x period cells."""
    ang = rng.uniform(0.0, 2.0 * np.pi, (period, period))
    g = np.stack([np.cos(ang), np.sin(ang)], -1)
    x = (np.arange(n) + 0.5) / n * period
    i = np.floor(x).astype(int)
    f = x - i
    fy, fx = np.meshgrid(f, f, indexing="ij")
    iy, ix = np.meshgrid(i, i, indexing="ij")

    def corner(dx, dy):
        gg = g[(iy + dy) % period, (ix + dx) % period]
        return gg[..., 0] * (fx - dx) + gg[..., 1] * (fy - dy)

    def fade(t):
        return t * t * t * (t * (t * 6 - 15) + 10)

    a, b = fade(fx), fade(fy)
    top = corner(0, 0) * (1 - a) + corner(1, 0) * a
    bot = corner(0, 1) * (1 - a) + corner(1, 1) * a
    return top * (1 - b) + bot * b


def noise_image(size=512, seed=1):
    """fBm of periodic gradient noise (periods 4 .. 128 cells, gain 0.6), colour-mapped."""
    rng = np.random.default_rng(seed)
    v = sum(0.6 ** k * gradient_noise(size, 4 * 2 ** k, rng) for k in range(6))
    lo, hi = np.percentile(v, [1, 99])
    x = np.clip((v - lo) / (hi - lo), 0, 1)
    stops = np.array([[0.08, 0.10, 0.30], [0.15, 0.45, 0.55], [0.85, 0.80, 0.55],
                      [0.55, 0.30, 0.15], [0.98, 0.96, 0.92]])
    pos = np.linspace(0, 1, len(stops))
    rgb = np.stack([np.interp(x, pos, stops[:, c]) for c in range(3)], -1)
    return (rgb * 255 + 0.5).astype(np.uint8)


def level_colors_texture(size=256):
    """The classic picture's texture: every mip level one solid colour (LEVEL_COLORS, cycled)."""
    n = parvo.textures.mip_level_count(size, size)
    levels = []
    for i in range(n):
        w, h = parvo.textures.mip_level_size(size, size, i)
        c = LEVEL_COLORS[i % len(LEVEL_COLORS)]
        levels.append(np.broadcast_to(c, (h, w, 3)).astype(np.float32).copy())
    return Texture.from_levels(levels, min_filter="linear_mipmap_linear")


# Measures and pictures -------------------------------------------------------------------

def psnr(img, ref, mask):
    d = img[..., :3][mask] - ref[..., :3][mask]
    mse = float(np.mean(d.astype(np.float64) ** 2))
    return float("inf") if mse == 0 else 10 * np.log10(1.0 / mse)


def contrast(img, mask):
    """Standard deviation of the pixels in ``mask`` (mean over R, G, B)."""
    return float(img[..., :3][mask].std(axis=0).mean())


def to8(img):
    return np.floor(np.clip(img[..., :3], 0, 1) * 255 + 0.5).astype(np.uint8)


def zoom(img, hz):
    z = ZOOM
    y0 = int(np.floor(hz + 1e-3)) - z["above"]
    crop = img[y0:y0 + z["height"], z["x0"]:z["x0"] + z["width"]]
    return np.repeat(np.repeat(crop, z["scale"], 0), z["scale"], 1)


def save(path, img):
    Image.fromarray(to8(img)).save(path, optimize=True)


def lambda_map(sampler):
    """textureQueryLod's lambda' per pixel for this sampler (NaN off the floor)."""
    out = np.full((H, W), np.nan)

    def fs(f, u):
        lam = textureQueryLod(u.tex, f.uv)[:, 1]
        keep = ~f.helper
        x = f.frag_coord[keep, 0].astype(int)
        y = f.frag_coord[keep, 1].astype(int)
        out[H - 1 - y, x] = lam[keep]
        return np.zeros((len(f), 4), np.float32)

    render(fs, {"tex": sampler})
    return out


def filter_shader(params):
    if params == "ewa":
        return lambda f, u: textureEWA(u.tex, f.uv)
    return lambda f, u: texture(u.tex, f.uv)


def stripes_footprint():
    """texture() over a footprint 0.5 texel across and 8 texels along 1-texel stripes.

    The stripes alternate 0 and 1, so the average over the footprint is 0.5; the quad is
    centred on a white row. Returns {max_anisotropy: (lambda', value)}.
    """
    img = np.zeros((256, 256, 3), np.uint8)
    img[::2] = 255
    tex = Texture(img, mipmaps=True, min_filter="linear_mipmap_linear")
    du, dv = 0.5 / 256, 8 / 256
    s0, t0 = 0.3, (77 + 0.5) / 256          # texel row 77 (from the bottom) is white
    uv = np.array([[s0, t0], [s0 + du, t0], [s0, t0 + dv], [s0 + du, t0 + dv]])
    out = {}
    for n in (1, 4, 8, 16):
        t = tex.with_params(max_anisotropy=n)
        out[n] = (float(textureQueryLod(t, uv)[0, 1]), float(texture(t, uv)[0, 0]))
    return out


# The report ------------------------------------------------------------------------------

def machine():
    model = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()} cores ({model}), {platform.system()} {platform.release()}"


def fmt(x):
    return "∞" if np.isinf(x) else f"{x:.2f}"


SCENES = {
    "checker": ("Checkerboard", lambda: Texture(checker_image(), mipmaps=True),
                "256 x 256, 8 x 8 black and white squares of 32 texels, box-filtered mipmaps "
                "(9 levels)"),
    "noise": ("fBm noise", lambda: Texture(noise_image(), mipmaps=True),
              "512 x 512 fBm of periodic gradient noise (seed 1, 6 octaves of periods 4 to 128 "
              "cells, gain 0.6), colour-mapped, box-filtered mipmaps (10 levels)"),
}

NOUN = {"checker": "checkerboard", "noise": "fBm noise"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ss", type=int, default=16,
                    help="ground truth: samples across each pixel (and at least as many down)")
    ap.add_argument("--check-ss", type=int, default=8,
                    help="factor of the coarser reference for the convergence check (0: skip)")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent))
    args = ap.parse_args()
    t_start = time.perf_counter()
    out = Path(args.out)
    imgdir = out / "images" / "filtering"
    imgdir.mkdir(parents=True, exist_ok=True)
    for old in imgdir.glob("*.png"):
        old.unlink()
    rel = "images/filtering"

    hz = horizon_row()
    rows = np.arange(H)[:, None]
    results, timings, check = {}, {}, {}
    for key, (title, make, _) in SCENES.items():
        tex = make()
        t0 = time.perf_counter()
        ref, spp = ground_truth(tex, args.ss)
        timings[f"{key}: ground truth, {args.ss} x {args.ss} to {args.ss} x "
                f"{spp.max() // args.ss} samples per pixel"] = time.perf_counter() - t0
        floor = ref[..., 3] >= 1.0          # covered by the floor entirely (alpha = coverage)
        far = floor & (rows < np.floor(hz + 1e-3) + FAR_ROWS)
        lam = lambda_map(tex.with_params(min_filter="linear_mipmap_linear", max_anisotropy=1))
        res = {"tex": tex, "ref": ref, "ref_contrast": contrast(ref, far), "spp": spp,
               "floor": floor, "far": far,
               "lam_far": (np.nanmin(lam[far]), np.nanmax(lam[far])),
               "lam_floor": (np.nanmin(lam[floor]), np.nanmax(lam[floor])), "lam": lam,
               "rows": [], "imgs": {}}
        if args.check_ss:
            t0 = time.perf_counter()
            ref2, _ = ground_truth(tex, args.check_ss)
            timings[f"{key}: convergence check, the same at {args.check_ss} across"] = \
                time.perf_counter() - t0
            check[key] = (psnr(ref2, ref, floor), psnr(ref2, ref, far))
        save(imgdir / f"{key}_ground_truth.png", ref)
        save(imgdir / f"{key}_ground_truth_zoom.png", zoom(ref, hz))
        for fkey, label, params in FILTERS:
            sampler = tex if params == "ewa" else tex.with_params(**params)
            fs = filter_shader(params)
            render(fs, {"tex": sampler})                  # warm (compilation)
            t0 = time.perf_counter()
            img = render(fs, {"tex": sampler}).to_array("float32")
            dt = time.perf_counter() - t0
            save(imgdir / f"{key}_{fkey}.png", img)
            save(imgdir / f"{key}_{fkey}_zoom.png", zoom(img, hz))
            res["imgs"][fkey] = img
            res["rows"].append((fkey, label, psnr(img, ref, floor), psnr(img, ref, far), dt,
                                contrast(img, far)))
        results[key] = res
        print(f"{key}: done after {time.perf_counter() - t_start:.0f} s", flush=True)

    # Debug views, on the checkerboard's geometry and texture.
    tex = results["checker"]["tex"]
    tri = tex.with_params(min_filter="linear_mipmap_linear")
    an16 = tri.with_params(max_anisotropy=16)
    colored = level_colors_texture(tex.width)
    debug = {
        "lod_view": render(lambda f, u: lod_view(u.tex, f.uv), {"tex": tri}),
        "level_view": render(lambda f, u: level_view(u.tex, f.uv), {"tex": tri}),
        "level_view_aniso16": render(lambda f, u: level_view(u.tex, f.uv), {"tex": an16}),
        "anisotropy_view": render(lambda f, u: anisotropy_view(u.tex, f.uv), {"tex": tri}),
        "levels_trilinear": render(lambda f, u: texture(u.tex, f.uv), {"tex": colored}),
        "levels_aniso16": render(lambda f, u: texture(u.tex, f.uv),
                                 {"tex": colored.with_params(max_anisotropy=16)}),
    }
    dimgs = {k: fb.to_array("float32") for k, fb in debug.items()}
    for k, img in dimgs.items():
        save(imgdir / f"{k}.png", img)
    fl = results["checker"]["floor"]
    agree = {a: int(np.abs(to8(dimgs[a]).astype(int) - to8(dimgs[b]).astype(int))[fl].max())
             for a, b in (("levels_trilinear", "level_view"),
                          ("levels_aniso16", "level_view_aniso16"))}
    sw = np.repeat(np.repeat(LEVEL_COLORS[None, :, :], 24, 0), 48, 1)
    save(imgdir / "level_colors.png", sw)

    # Anisotropic filtering where lambda = log2(rho_max / N) <= 0 but the footprint is
    # minified (isotropic lambda > 0): a check of the sampler, reported if it fails.
    stripes = stripes_footprint()
    aniso = {}
    for key, res in results.items():
        lam16 = lambda_map(res["tex"].with_params(min_filter="linear_mipmap_linear",
                                                   max_anisotropy=16))
        sel = res["floor"] & (lam16 <= 0) & (res["lam"] > 0)
        aniso[key] = (sel.mean() / res["floor"].mean(),
                      {f: psnr(res["imgs"][f], res["ref"], sel) if sel.any() else float("nan")
                       for f in ("trilinear", "aniso4", "aniso16", "ewa")})

    total = time.perf_counter() - t_start
    sizes = sum(p.stat().st_size for p in imgdir.glob("*.png"))
    write_report(out / "filtering.md", rel, args, hz, results, check, timings, agree, stripes,
                 aniso, total, sizes)
    print(f"wrote {out / 'filtering.md'} and {len(list(imgdir.glob('*.png')))} images "
          f"({sizes / 1e6:.2f} MB) in {total:.1f} s")
    for key, res in results.items():
        print(f"\n{key}: PSNR (dB) against the ground truth")
        for fkey, label, p_all, p_far, dt, _ in res["rows"]:
            print(f"  {label:34s} floor {fmt(p_all):>6s}   far {fmt(p_far):>6s}")
        if key in check:
            print(f"  {'coarser reference (--check-ss)':34s} floor {fmt(check[key][0]):>6s}   "
                  f"far {fmt(check[key][1]):>6s}")
    print("\nstripes footprint (mean 0.5):",
          ", ".join(f"N={n}: {v:.3f}" for n, (_, v) in stripes.items()))


def write_report(path, rel, args, hz, results, check, timings, agree, stripes, aniso, total,
                 sizes):
    k, k2 = args.ss, args.check_ss
    today = datetime.date.today().isoformat()
    rc, rn = results["checker"], results["noise"]
    spp = rc["spp"]
    L = []
    add = L.append
    add("# Texture filtering against the ground truth\n")
    add(f"*Generated by `python docs/make_filtering_report.py` on {today}: parvo "
        f"{parvo.__version__}, NumPy {np.__version__}, Numba "
        f"{__import__('numba').__version__}, Python {platform.python_version()}, on "
        f"{machine()}. The run took {total:.0f} s; every number and picture below comes from "
        f"it.*\n")
    add("The lecture's question: *why not average the texels inside the pixel's footprint?* "
        "A pixel is a small square on the screen; through the perspective projection it covers "
        "a region of the texture, its footprint, which far away on a floor is a long thin "
        "quadrilateral over many texels. The right colour for the pixel is the average of the "
        "texture over that footprint. Computing it for every pixel is expensive (it is this "
        "report's ground truth); the filters approximate it:\n")
    add("- **nearest**, **linear** (no mipmaps): one texel (or a 2 x 2 bilinear patch) of the "
        "base level, whatever the footprint. Far away the texels between two pixels' samples "
        "are skipped and the image aliases: moiré and sparkle.")
    add("- **MIP mapping** (`*_mipmap_*`): the footprint is approximated by a **square** with "
        "the side of its longest extent, ρ texels; level λ = log2 ρ of the pyramid holds the "
        "texture pre-averaged over squares of that size, so one lookup (nearest or bilinear, in "
        "one level or blended between two) gives the average over the square. Around a long "
        "thin footprint the square is far too wide, so the far floor is blurred to grey.")
    add("- **Anisotropic** (`max_anisotropy` N): the footprint becomes a **line of squares**: "
        "up to N trilinear lookups spread along its major axis, each at the level of the "
        "footprint's width, ρ_max / N, so the average runs along the footprint without "
        "blurring across it.")
    add("- **EWA** (`textureEWA`, Heckbert 1989, as pbrt): the footprint is the **ellipse** "
        "spanned by the two screen derivatives of (s, t); the texels inside it are averaged "
        "with Gaussian weights (eccentricity clamped to 16). Its ellipse reaches one pixel "
        "spacing from the centre, so it covers more than the pixel's own square.")
    add("- **Ground truth**: the **exact footprint**. The pixel's square is sampled on a "
        "regular grid with `textureLod(tex, uv, 0)` (bilinear on the base level, no "
        "mipmaps), rendered that many times larger and box-filtered with "
        "`Framebuffer.resolve`: the average of the (bilinearly reconstructed) texture over "
        "the pixel's inverse-mapped square.\n")

    add("## Setup\n")
    add(f"- Image {W} x {H}; a floor (y = 0) from z = 2 to z = −{FLOOR:.0f}, wide enough to "
        f"fill the view, seen from height {EYE_HEIGHT} with a {FOV:.0f}° vertical field of "
        f"view pitched down {PITCH:.1f}°; the horizon is at image row {hz:.2f} (top row 0). "
        f"The texture repeats every {REPEAT:.0f} world units (`repeat` wrap).")
    for key, (title, _, desc) in SCENES.items():
        add(f"- {title}: {desc}.")
    add("- `mag_filter` is `linear` in every render, as in the ground truth, so only the "
        "minification filters differ. The fragment shader is `texture(tex, uv)` with the "
        "sampler's parameters as the row says, or `textureEWA(tex, uv)`.")
    bands = row_bands(k)
    band_txt = ", ".join(f"rows {r0}–{r0 + n - 1}: {k} x {ky}" for r0, n, ky in bands if n)
    add(f"- Ground truth: a regular grid of {k} samples across each pixel and {k} or more "
        f"down it: the footprint's length in depth grows as 1 / (rows below the horizon)², so "
        f"the rows nearest the horizon get a taller grid ({band_txt}; {spp.min()} to "
        f"{spp.max()} samples per pixel). Each band is rendered in tiles (a sub-frustum each) "
        f"{k} times wider and {k}·m times taller, resolved with `Framebuffer.resolve({k})`, "
        f"and each m rows left averaged.")
    if check:
        add(f"- Its convergence: the same reference with half the samples each way "
            f"(`--check-ss {k2}`, a quarter of the samples) differs from it by a PSNR of "
            + "; ".join(f"{fmt(c[0])} dB over the floor and {fmt(c[1])} dB in the far band "
                        f"({NOUN[s]})" for s, c in check.items())
            + ". The ground truth's own error is below that, so differences between filters "
            "at PSNRs well under these figures are measured faithfully.")
    add(f"- PSNR = 10 log10(1 / MSE) on RGB in [0, 1] (float, before 8-bit rounding), over "
        f"**floor**: the {int(rc['floor'].sum())} pixels the floor covers entirely, and "
        f"**far**: the {int(rc['far'].sum())} of them in the {FAR_ROWS} rows below the "
        f"horizon (rows < {np.floor(hz + 1e-3) + FAR_ROWS:.0f}), where the footprint is "
        f"longest and filtering matters most. Higher is closer to the ground truth.")
    add(f"- The level of detail λ_base (isotropic, from `textureQueryLod`) on the "
        f"checkerboard's floor runs from {rc['lam_floor'][0]:.1f} (magnified, at the bottom) "
        f"to {rc['lam_floor'][1]:.1f}; in the far band from {rc['lam_far'][0]:.1f} to "
        f"{rc['lam_far'][1]:.1f} (the noise texture is twice as large: λ one more).\n")

    add("## PSNR against the ground truth (dB)\n")
    add("| filter | checkerboard, floor | checkerboard, far | noise, floor | noise, far |")
    add("| --- | ---: | ---: | ---: | ---: |")
    for (fkey, label, a, b, *_), (_, _, c, d, *_) in zip(rc["rows"], rn["rows"]):
        add(f"| {label} | {fmt(a)} | {fmt(b)} | {fmt(c)} | {fmt(d)} |")
    if check:
        add(f"| *ground truth at {k2} across (convergence)* | *{fmt(check['checker'][0])}* | "
            f"*{fmt(check['checker'][1])}* | *{fmt(check['noise'][0])}* | "
            f"*{fmt(check['noise'][1])}* |")
    add("")
    for key, res in results.items():
        best_far = max(res["rows"], key=lambda r: r[3])
        best_all = max(res["rows"], key=lambda r: r[2])
        add(f"{SCENES[key][0]}: closest over the floor: {best_all[1]} "
            f"({fmt(best_all[2])} dB); in the far band: {best_far[1]} ({fmt(best_far[3])} dB).")
    add("")
    add("How much contrast each filter keeps in the far band: the standard deviation of its "
        "pixels there (RGB in [0, 1]). Below the ground truth's is blur, above it aliasing.\n")
    add("| filter | checkerboard, far | noise, far |")
    add("| --- | ---: | ---: |")
    for rowc, rown in zip(rc["rows"], rn["rows"]):
        add(f"| {rowc[1]} | {rowc[5]:.3f} | {rown[5]:.3f} |")
    add(f"| **ground truth** | **{rc['ref_contrast']:.3f}** | **{rn['ref_contrast']:.3f}** |")
    add("")

    for key, (title, _, desc) in SCENES.items():
        add(f"## {title}\n")
        add(f"Each render beside a {ZOOM['scale']}x nearest-neighbour enlargement of "
            f"{ZOOM['width']} x {ZOOM['height']} pixels at the centre of the horizon (columns "
            f"{ZOOM['x0']}–{ZOOM['x0'] + ZOOM['width'] - 1}, from {ZOOM['above']} rows above "
            f"it).\n")
        add("| filter | PSNR floor / far | image | horizon, zoomed |")
        add("| --- | --- | --- | --- |")
        for fkey, label, a, b, *_ in results[key]["rows"]:
            add(f"| {label} | {fmt(a)} / {fmt(b)} | ![{label}]({rel}/{key}_{fkey}.png) | "
                f"![{label}, zoom]({rel}/{key}_{fkey}_zoom.png) |")
        add(f"| **ground truth** | | ![ground truth]({rel}/{key}_ground_truth.png) | "
            f"![ground truth, zoom]({rel}/{key}_ground_truth_zoom.png) |")
        add("")

    add("## What the pictures show\n")
    add("- Without mipmaps (`nearest`, `linear`) the far floor is moiré: one sample per pixel "
        "of a texture that varies many times inside the pixel. Bilinear filtering does not "
        "help there: it smooths between four texels, not over the footprint.")
    add("- `*_mipmap_nearest` picks one level per pixel, and where the level changes the "
        "contrast jumps: bands across the floor. `*_mipmap_linear` blends the two nearest "
        "levels and the bands go. The first word (`nearest` or `linear` inside a level) "
        "matters most where the chosen level is coarse and its texels large.")
    add("- Trilinear does not alias but greys the far floor out: the square it reads is as wide "
        "as the footprint is long, and averages over parts of the texture the pixel does not "
        "see. Anisotropic filtering keeps the contrast further towards the horizon; EWA "
        "averages over the ellipse itself.")
    ewa = {key: dict((r[0], r) for r in res["rows"])["ewa"] for key, res in results.items()}
    if all(ewa[key][5] < res["ref_contrast"] for key, res in results.items()):
        add("- EWA keeps less contrast in the far band than the ground truth (the table above): "
            "its Gaussian reaches one pixel spacing from the centre, beyond the pixel's own "
            "square, so it is softer than the box-filtered reference, most visibly on the "
            "checkerboard's sharp edges.")
    add("- At the horizon itself every filter and the ground truth tend to the texture's mean: "
        "the footprint there covers many repeats of the texture.\n")

    bad = {n: v for n, (_, v) in stripes.items() if abs(v - 0.5) > 0.05}
    if bad:
        add("## A problem in parvo's anisotropic filtering\n")
        add("A footprint 0.5 texel wide and 8 texels long across 1-texel stripes of 0 and 1 "
            "(its average is 0.5), with the quad centred on a white stripe; `texture` "
            "returns:\n")
        add("| max_anisotropy | λ' (textureQueryLod) | texture() |")
        add("| ---: | ---: | ---: |")
        for n, (lam_, v) in stripes.items():
            add(f"| {n} | {lam_:+.2f} | {v:.3f} |")
        add("")
        add("When N is large enough that λ = log2(ρ_max / N) ≤ 0, `texture` takes a single "
            "magnified (bilinear) sample at the pixel centre instead of N samples along the "
            "footprint, so the footprint's length is ignored and the pixel point-samples "
            "along it. On the floor, those are the pixels with λ ≤ 0 for max_anisotropy 16 but "
            "λ_base > 0 (minified):\n")
        for key, (frac, ps) in aniso.items():
            add(f"- {frac * 100:.1f}% of the {NOUN[key]}'s floor pixels, where the "
                f"PSNR is {fmt(ps['aniso16'])} dB for max_anisotropy 16 against "
                f"{fmt(ps['aniso4'])} for 4, {fmt(ps['trilinear'])} for trilinear and "
                f"{fmt(ps['ewa'])} for EWA.")
        add("\nThe anisotropic rows above include this behaviour as parvo has it today "
            "(`sample_fragment` in `parvo/_kernels/sampling.py`).\n")

    add("## Debug views\n")
    add("Computed from the same 2 x 2 quads the sampler uses (`parvo.textures.filters`), on the "
        "checkerboard's floor.\n")
    add("| view | picture |")
    add("| --- | --- |")
    add(f"| `lod_view`: λ_base = log2 ρ per pixel, blue (−2) → green → yellow → red (8); "
        f"magnified pixels (λ ≤ 0) darkened. The level of detail grows towards the horizon; "
        f"the darkened region at the bottom is magnified. | ![lod_view]({rel}/lod_view.png) |")
    add(f"| `anisotropy_view`: ρ_max / ρ_min, blue (1) → red (16, log scale). The footprint is "
        f"longer in depth than across everywhere on the floor, and becomes a long sliver "
        f"towards the horizon. | ![anisotropy_view]({rel}/anisotropy_view.png) |")
    add(f"| `level_view`, trilinear: the mip level `texture` reads, one colour per level, "
        f"blended as `*_mipmap_linear` blends them. | ![level_view]({rel}/level_view.png) |")
    add(f"| The classic picture: a `Texture.from_levels` whose levels are solid colours (level "
        f"i in colour i of the legend below), drawn with trilinear `texture`. It is "
        f"`level_view` again (largest difference over the floor: {agree['levels_trilinear']}/"
        f"255), as it must be. | ![coloured levels, trilinear]({rel}/levels_trilinear.png) |")
    add(f"| `level_view` with `max_anisotropy` 16: N lookups at λ = log2(ρ_max / N), so each "
        f"level is used much further away. | "
        f"![level_view, aniso 16]({rel}/level_view_aniso16.png) |")
    add(f"| The coloured levels with `max_anisotropy` 16 (largest difference to the view "
        f"above: {agree['levels_aniso16']}/255). | "
        f"![coloured levels, aniso 16]({rel}/levels_aniso16.png) |")
    add(f"| Legend: the level colours, level 0 first (they repeat after {len(LEVEL_COLORS)}). | "
        f"![levels]({rel}/level_colors.png) |")
    add("")
    add("## Timings of this run\n")
    add("| step | seconds |")
    add("| --- | ---: |")
    for name, t in timings.items():
        add(f"| {name} | {t:.1f} |")
    for key, res in results.items():
        for fkey, label, _, _, dt, _ in res["rows"]:
            add(f"| {key}: {label}, one {W} x {H} frame (warm) | {dt:.3f} |")
    add("")
    add(f"Images: {sizes / 1e6:.2f} MB of PNG in `docs/{rel}/`. The sampling functions' "
        f"throughput on their own is measured by `benchmarks/bench_sampling.py`.")
    path.write_text("\n".join(L) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
