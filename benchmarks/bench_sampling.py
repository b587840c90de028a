"""Texture sampling throughput: parvo's texture() and textureEWA on a floor's footprints.

The coordinates are those a fragment shader gets when a 1024 x 1024 frame shows a textured
floor receding to the horizon (the scene of ``docs/filtering.md``): every fragment's uv, 2 x 2
quads in order, helpers included, captured once from parvo's draw. A 1024 x 1024 RGBA8 texture
with its mip pyramid is sampled at all of them with trilinear filtering, with trilinear plus
max_anisotropy 16, and with EWA, once as one call over all the samples and once in the chunks
the fragment stage passes to a shader (``parvo.pipeline.CHUNK_QUADS`` quads), in order. Each
is timed warm and the median of ``--runs`` reported as samples per second (3 runs for anything
slower than 2 s a call). The load average is printed with the results: on a shared machine,
other work slows every column.

Beside it, where moderngl and Mesa's EGL drivers are present, llvmpipe draws the same floor
(same matrices, same texture, GLSL ``texture()``), timed warm to glFinish (no read-back), and
the same draw with a shader that does not sample: their difference is the sampling's share.
parvo's own full draw with its texture() shader is timed as well, for the like-for-like frame.

    python benchmarks/bench_sampling.py [--runs 9] [--size 1024] [--threads N] [--no-gl]
"""

import argparse
import os
import statistics
import time

import numpy as np

os.environ.setdefault("EGL_PLATFORM", "surfaceless")

import parvo  # noqa: E402
from parvo import transforms as T  # noqa: E402
from parvo.pipeline import CHUNK_QUADS  # noqa: E402
from parvo.textures import Texture, texture, textureEWA  # noqa: E402

FOV, EYE_HEIGHT, FLOOR, REPEAT = 40.0, 1.0, 4000.0, 8.0
PITCH = np.degrees(np.arctan(0.5625 * np.tan(np.radians(FOV / 2))))

GLSL_VERTEX = """
#version 330
uniform mat4 mvp;
in vec3 p; in vec2 uv; out vec2 v_uv;
void main() { v_uv = uv; gl_Position = mvp * vec4(p, 1.0); }
"""
GLSL_SAMPLE = """
#version 330
uniform sampler2D tex; in vec2 v_uv; out vec4 frag_color;
void main() { frag_color = texture(tex, v_uv); }
"""
GLSL_NO_SAMPLE = """
#version 330
in vec2 v_uv; out vec4 frag_color;
void main() { frag_color = vec4(fract(v_uv), 0.0, 1.0); }
"""

FILTERS = [
    ("trilinear (linear_mipmap_linear)", dict(min_filter="linear_mipmap_linear"), 1.0),
    ("trilinear + max_anisotropy 16", dict(min_filter="linear_mipmap_linear",
                                           max_anisotropy=16), 16.0),
    ("EWA (textureEWA)", "ewa", None),
]


def floor_scene(size):
    L = FLOOR
    P = np.array([[-L, 0, 2], [L, 0, 2], [L, 0, -L], [-L, 0, -L]], np.float32)
    uv = (np.c_[P[:, 0], -P[:, 2]] / REPEAT).astype(np.float32)
    d = np.tan(np.radians(PITCH))
    view = T.look_at((0.0, EYE_HEIGHT, 0.0), (0.0, EYE_HEIGHT - d, -1.0), (0.0, 1.0, 0.0))
    proj = T.perspective(FOV, 1.0, 0.05, 2.0 * FLOOR)
    return P, uv, np.array([[0, 1, 2], [0, 2, 3]]), (proj @ view).astype(np.float64)


def make_texture(size, seed=0):
    """A 1024 x 1024 RGBA8 texture: a checkerboard with seeded noise in every channel."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:size, 0:size]
    check = ((xx // (size // 8) + yy // (size // 8)) % 2 * 160 + 48)[..., None]
    img = np.clip(check + rng.integers(-40, 41, (size, size, 4)), 0, 255).astype(np.uint8)
    img[..., 3] = 255
    return Texture(img, mipmaps=True, min_filter="linear_mipmap_linear")


def vertex(v, u):
    p = np.c_[v.p, np.ones(len(v.p))]
    return {"gl_Position": p @ u.mvp.T, "uv": v.uv}


def capture_uv(size, P, uv, idx, mvp):
    """The uv array every fragment-shader call of the floor's draw receives, concatenated."""
    chunks = []

    def fs(f, u):
        chunks.append(np.array(f.uv))
        return np.zeros((len(f), 4), np.float32)

    fb = parvo.Framebuffer(size, size)
    parvo.draw(fb, parvo.Program(vertex, fs), {"p": P, "uv": uv}, idx, {"mvp": mvp})
    return np.concatenate(chunks)


def median_time(fn, runs, slow_s=2.0, slow_runs=3):
    """Median of ``runs`` warm calls (``slow_runs`` if the warm-up call took over ``slow_s``)."""
    t0 = time.perf_counter()
    fn()
    if time.perf_counter() - t0 > slow_s:
        runs = min(runs, slow_runs)
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


class Llvmpipe:
    def __init__(self, size, P, uv, idx, mvp, tex):
        import moderngl

        self.moderngl = moderngl
        self.ctx = moderngl.create_standalone_context(backend="egl", require=330)
        ctx = self.ctx
        self.renderer = ctx.info["GL_RENDERER"]
        self.version = ctx.info["GL_VERSION"]
        self.size = size
        self.fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer((size, size), 4)])
        base = tex.levels[0]                          # row 0 is t = 0, as GL stores it
        self.tex = ctx.texture((tex.width, tex.height), 4,
                               np.floor(base * 255 + 0.5).astype(np.uint8).tobytes())
        self.tex.build_mipmaps()
        self.tex.repeat_x = self.tex.repeat_y = True
        self.tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        vbo = ctx.buffer(np.hstack([P, uv]).astype("f4").tobytes())
        ibo = ctx.buffer(idx.astype("i4").tobytes())
        self.vaos = {}
        for name, fsrc in (("sample", GLSL_SAMPLE), ("no_sample", GLSL_NO_SAMPLE)):
            prog = ctx.program(vertex_shader=GLSL_VERTEX, fragment_shader=fsrc)
            prog["mvp"].write(mvp.T.astype("f4").tobytes())
            if "tex" in prog:
                prog["tex"] = 0
            self.vaos[name] = ctx.vertex_array(prog, [(vbo, "3f 2f", "p", "uv")], ibo)

    def draw(self, which, anisotropy=1.0):
        self.fbo.use()
        self.tex.anisotropy = anisotropy
        self.tex.use(0)
        self.ctx.clear(0.0, 0.0, 0.0, 1.0)
        self.vaos[which].render(self.moderngl.TRIANGLES)
        self.ctx.finish()

    def read(self):
        data = self.fbo.read(components=4)
        return np.frombuffer(data, np.uint8).reshape(self.size, self.size, 4)[::-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=9)
    ap.add_argument("--size", type=int, default=1024, help="frame and texture size")
    ap.add_argument("--threads", type=int, default=None, help="Numba threads (default: all)")
    ap.add_argument("--no-gl", action="store_true", help="skip llvmpipe")
    args = ap.parse_args()
    if args.threads:
        import numba

        numba.set_num_threads(args.threads)
    import numba

    load_before = os.getloadavg()[0]
    P, uv, idx, mvp = floor_scene(args.size)
    tex = make_texture(args.size)
    st = capture_uv(args.size, P, uv, idx, mvp)
    n = len(st)

    chunk = 4 * CHUNK_QUADS
    rows = []
    for label, params, aniso in FILTERS:
        sampler = tex if params == "ewa" else tex.with_params(**params)
        call = textureEWA if params == "ewa" else texture

        def fn(t=sampler, call=call):
            return call(t, st)

        def fn_chunks(t=sampler, call=call):
            for i in range(0, n, chunk):
                call(t, st[i:i + chunk])
        t = median_time(fn, args.runs)
        t_chunks = median_time(fn_chunks, args.runs)

        def frame(params=params, label=label):
            sampler = tex if params == "ewa" else tex.with_params(**params)
            fs = (lambda f, u: textureEWA(u.tex, f.uv)) if params == "ewa" else \
                (lambda f, u: texture(u.tex, f.uv))
            fb = parvo.Framebuffer(args.size, args.size)
            parvo.draw(fb, parvo.Program(vertex, fs), {"p": P, "uv": uv}, idx,
                       {"mvp": mvp, "tex": sampler})
            return fb
        t_frame = median_time(frame, args.runs)
        rows.append([label, aniso, t, t_frame, t_chunks])

    gl, gl_note = None, ""
    if not args.no_gl:
        try:
            gl = Llvmpipe(args.size, P, uv, idx, mvp, tex)
        except Exception as e:  # moderngl or the Mesa EGL drivers missing
            gl_note = f"llvmpipe not measured: {type(e).__name__}: {e}"
    gl_base = None
    if gl:
        gl_base = median_time(lambda: gl.draw("no_sample"), args.runs)
        for r in rows:
            if r[1] is None:
                r += [None, None]
                continue
            t_gl = median_time(lambda a=r[1]: gl.draw("sample", a), args.runs)
            r += [t_gl, t_gl - gl_base]

    load_after = os.getloadavg()[0]
    print(f"texture sampling, {n} samples (a {args.size}x{args.size} floor to the horizon, "
          f"2x2 quads with helpers), {args.size}x{args.size} RGBA8 texture with "
          f"{len(tex.levels)} mip levels; median of {args.runs} warm runs; "
          f"{os.cpu_count()} cores, {numba.get_num_threads()} Numba threads; parvo "
          f"{parvo.__version__}; load average {load_before:.2f} before, "
          f"{load_after:.2f} after")
    print()
    if gl:
        print(f"llvmpipe: {gl.renderer}, {gl.version}")
    print(f"| filter | parvo, one call, ms | parvo, one call, Msamples/s | parvo, "
          f"{chunk // 1024}k-sample calls, Msamples/s | parvo frame, ms |"
          + (" llvmpipe frame, ms | llvmpipe sampling only, ms | llvmpipe sampling, "
             "Msamples/s | parvo (one call) against llvmpipe, sampling |" if gl else ""))
    print("| --- | ---: | ---: | ---: | ---: |" + (" ---: | ---: | ---: | ---: |" if gl else ""))
    for r in rows:
        label, _, t, t_frame, t_chunks = r[:5]
        line = (f"| {label} | {t * 1e3:.1f} | {n / t / 1e6:.2f} | {n / t_chunks / 1e6:.2f} | "
                f"{t_frame * 1e3:.1f} |")
        if gl:
            if r[5] is None:
                line += " — | — | — | — |"
            else:
                t_gl, t_s = r[5], r[6]
                rate = f"{n / t_s / 1e6:.3g}" if t_s > 0 else "—"
                ratio = "—" if t_s <= 0 else (f"{t / t_s:.1f}x slower" if t >= t_s
                                             else f"{t_s / t:.1f}x faster")
                line += f" {t_gl * 1e3:.2f} | {t_s * 1e3:.2f} | {rate} | {ratio} |"
        print(line)
    if gl:
        print(f"\nllvmpipe frame without sampling (same draw, a shader that writes fract(uv)): "
              f"{gl_base * 1e3:.2f} ms; 'sampling only' = frame - that.")
        # Sanity check: the two renderers filter the same footprints.
        for label, params, aniso in FILTERS[:2]:
            gl.draw("sample", aniso)
            img_gl = gl.read().astype(int)
            fb = parvo.Framebuffer(args.size, args.size)
            parvo.draw(fb, parvo.Program(vertex, lambda f, u: texture(u.tex, f.uv)),
                       {"p": P, "uv": uv}, idx, {"mvp": mvp, "tex": tex.with_params(**params)})
            d = np.abs(fb.to_array().astype(int) - img_gl)[..., :3].max(-1)
            print(f"images, {label}: mean difference parvo vs llvmpipe {d.mean():.2f}/255, "
                  f"{np.mean(d <= 8) * 100:.1f}% of pixels within 8/255")
    elif gl_note:
        print(gl_note)


if __name__ == "__main__":
    main()
