"""The texture-free standard scene, rendered by parvo and by Mesa's llvmpipe in the same run.

A UV sphere of 256 x 128 quads (65k triangles) above a ground quad, 1024 x 1024, per-fragment
Blinn-Phong with one point light written as a user NumPy shader
(``scenes.blinn_phong_fragment``) and the same shading in GLSL for llvmpipe, depth test,
back-face culling, read back to host memory. Frames are timed warm; the median is reported.

    python benchmarks/bench_standard.py [--frames 7] [--size 1024] [--threads N]
"""

import argparse
import os
import statistics
import time

import numpy as np
from scenes import Llvmpipe, render_parvo, standard_scene, user_program


def timed(fn, frames):
    fn()  # warm: compile caches, first allocations
    times, out = [], None
    for _ in range(frames):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=7)
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--threads", type=int, default=None, help="Numba threads (default: all)")
    args = ap.parse_args()
    if args.threads:
        import numba

        numba.set_num_threads(args.threads)
    objects = standard_scene(args.size)
    prog = user_program(textured=False)
    t_parvo, img_parvo = timed(lambda: render_parvo(objects, args.size, prog), args.frames)
    gl = Llvmpipe(objects, args.size)
    t_gl, img_gl = timed(gl.render, args.frames)
    diff = np.abs(img_parvo.astype(int) - img_gl.astype(int)).max(axis=-1)
    print(f"standard scene, {args.size}x{args.size}, 65k-triangle sphere + ground, "
          f"user NumPy Blinn-Phong, median of {args.frames} warm frames, {os.cpu_count()} cores")
    print("| renderer | ms / frame | ratio to llvmpipe |")
    print("| --- | ---: | ---: |")
    print(f"| parvo | {t_parvo * 1e3:.1f} | {t_parvo / t_gl:.2f} |")
    print(f"| {gl.renderer} | {t_gl * 1e3:.1f} | 1.00 |")
    print(f"images: {np.mean(diff <= 8) * 100:.2f}% of pixels within 8/255 of llvmpipe, "
          f"mean difference {diff.mean():.3f}/255")


if __name__ == "__main__":
    main()
