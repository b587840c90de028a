"""parvo against Mesa's llvmpipe on the standard scenes, and parvo's scaling and start-up.

    python benchmarks/bench_pipeline.py [--frames 5] [--quick] [--write docs/performance.md]

Scenes (each rendered by parvo and by llvmpipe in this run, warm, median of --frames frames,
read back to host memory; ratio = parvo / llvmpipe, llvmpipe's frames and the parvo path's
taken in turn):

1. standard: UV sphere 256 x 128 quads (65k triangles) above a ground quad, a 1024^2 RGBA
   texture sampled linear_mipmap_linear (repeated 8x on the ground), per-fragment Blinn-Phong,
   one point light, depth test, 1024 x 1024; once as a user NumPy shader, once as a NumPy
   shader that calls parvo.shading's compiled functions (parvo.texture, lighting), each of
   the two again with its arrays in Fortran order (Program(..., order="F")), once as each of
   the two compiled by Numba (parvo.jit), once with the built-in Phong
   program (parvo.shading.programs.phong, Blinn-Phong highlight).
2. dense: the same with a 1024 x 512-quad sphere (1M triangles).
3. fill: a 64 x 32-quad sphere at 2048 x 2048.
4. scaling: frame time against triangle count and against pixel count (both paths).
5. start-up: import parvo; first frame (each path) in a fresh process with a warm compile
   cache (Numba's and Python's bytecode cache) and with a cold one; peak memory of a 4096^2
   frame. The first frame includes building the scene (its texture's mip levels).

With --write, the report replaces the top of the file; a section starting "## Where the time
goes" (written by hand from benchmarks/profile_frame.py) is kept.
"""

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np
from scenes import (Llvmpipe, builtin_uniforms, jit_program, library_jit_program,
                    library_program, render_parvo, standard_scene, user_program)

import parvo
import parvo.lanes

HERE = Path(__file__).resolve().parent


def timed(fn, frames):
    fn()
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


# The user shaders' rows: (path, program for textured or not).
USER_PATHS = (("user NumPy shader", user_program),
              ("user NumPy shader, parvo.shading functions", library_program),
              ("user NumPy shader, order F", lambda textured: user_program(textured, "F")),
              ("user NumPy shader, parvo.shading functions, order F",
               lambda textured: library_program(textured, "F")),
              ("user Numba shader", jit_program),
              ("user Numba shader, parvo.shading functions", library_jit_program))


# Before each frame of either renderer: long enough for parvo's threads to stop waiting
# for work (parvo.lanes), so that they take no core from the frame after theirs.
REST = parvo.lanes.SPIN_SECONDS + 0.003


def timed_in_turn(a, b, frames):
    """Median frames of ``a`` and ``b``, their frames taken in turn (after one warm frame
    each), so that the machine's drift over the frames moves both medians alike."""
    a()
    b()
    ta, tb = [], []
    for _ in range(frames):
        for fn, times in ((a, ta), (b, tb)):
            time.sleep(REST)
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
    return statistics.median(ta), statistics.median(tb)


def compare(name, objects, size, frames, rows, builtin=True):
    """A row per parvo path: its median frame, and llvmpipe's, the two taken in turn."""
    textured = "tex" in objects[0][1]
    gl = Llvmpipe(objects, size)
    paths = [(path, lambda prog=make(textured): render_parvo(objects, size, prog))
             for path, make in USER_PATHS]
    if builtin:
        from parvo.shading import programs

        b = builtin_uniforms(objects)
        paths.append(("built-in Phong program", lambda: render_parvo(b, size, programs.phong)))
    for path, frame in paths:
        t_parvo, t_gl = timed_in_turn(frame, gl.render, frames)
        rows.append((name, path, t_parvo, t_gl))
    print(f"  {name}: done", file=sys.stderr)
    return gl.renderer


def in_fresh_process(code, env=None):
    # A warm start reads Python's bytecode cache as well as Numba's, even where this
    # process's environment turns the former off (PYTHONDONTWRITEBYTECODE).
    e = dict(os.environ, **(env or {}))
    e.pop("PYTHONDONTWRITEBYTECODE", None)
    r = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                       text=True, env=e, cwd=HERE, timeout=600)
    if r.returncode:
        raise RuntimeError(r.stderr)
    return r.stdout.strip().splitlines()[-1]


FIRST_FRAME = """
    import time; t0 = time.perf_counter()
    from scenes import builtin_uniforms, jit_program, render_parvo, standard_scene, user_program
    objects = standard_scene(1024, textured=True)
    if {path!r} == "builtin":
        from parvo.shading import programs
        render_parvo(builtin_uniforms(objects), 1024, programs.phong)
    else:
        render_parvo(objects, 1024, (jit_program if {path!r} == "jit" else user_program)(True))
    print(time.perf_counter() - t0)
"""
# The child's own high-water mark: VmHWM where Linux gives it. ru_maxrss is kept across
# exec, so it would be at least the parent's resident size when it forked.
PEAK_MEMORY = """
    import resource
    from scenes import render_parvo, standard_scene, user_program
    objects = standard_scene(4096, textured=True)
    render_parvo(objects, 4096, user_program(True))
    try:
        with open("/proc/self/status") as f:
            kib = next(int(l.split()[1]) for l in f if l.startswith("VmHWM:"))
    except (OSError, StopIteration):
        kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(kib / 1024)
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="fewer points on the curves")
    ap.add_argument("--write", type=Path, default=None, help="write the report (Markdown)")
    args = ap.parse_args()

    rows = []
    renderer = compare("standard", standard_scene(1024, textured=True), 1024, args.frames,
                       rows)
    compare("dense", standard_scene(1024, 1024, 512, textured=True), 1024, args.frames, rows)
    compare("fill", standard_scene(2048, 64, 32, textured=True), 2048, args.frames, rows)

    tri_counts = [(16, 32), (64, 32), (128, 64), (256, 128), (512, 256), (1024, 512)]
    if not args.quick:
        tri_counts.append((2048, 1024))
    tri_rows = []
    prog = user_program(True)
    from parvo.shading import programs

    for seg, ring in tri_counts:
        objects = standard_scene(1024, seg, ring, textured=True)
        b = builtin_uniforms(objects)
        n = sum(len(m.indices) for m, _ in objects)
        tri_rows.append((n, timed(lambda: render_parvo(objects, 1024, prog), 3),
                         timed(lambda: render_parvo(b, 1024, programs.phong), 3)))
    pix_rows = []
    sizes = [256, 512, 1024, 2048] + ([] if args.quick else [4096])
    for size in sizes:
        objects = standard_scene(size, 64, 32, textured=True)
        b = builtin_uniforms(objects)
        pix_rows.append((size, timed(lambda: render_parvo(objects, size, prog), 3),
                         timed(lambda: render_parvo(b, size, programs.phong), 3)))

    import_code = ("import time; t0 = time.perf_counter(); import parvo; "
                   "print(time.perf_counter() - t0)")
    in_fresh_process(import_code)  # writes the bytecode cache where it was missing
    t_import = float(in_fresh_process(import_code))
    first = {}
    for path in ("user", "jit", "builtin"):
        code = FIRST_FRAME.format(path=path)
        first[path, "warm"] = float(in_fresh_process(code))
        with tempfile.TemporaryDirectory() as cache:
            first[path, "cold"] = float(in_fresh_process(code, {"NUMBA_CACHE_DIR": cache}))
    peak = float(in_fresh_process(PEAK_MEMORY))

    import numba

    lines = [
        "# Performance",
        "",
        f"*Made by `python benchmarks/bench_pipeline.py{' --quick' if args.quick else ''}` on "
        f"{time.strftime('%Y-%m-%d')}: parvo {parvo.__version__}, Numba {numba.__version__}, "
        f"NumPy {np.__version__}, Python {platform.python_version()}, {os.cpu_count()} cores "
        f"({platform.processor() or platform.machine()}), {numba.get_num_threads()} Numba "
        f"threads; the reference is {renderer}. Median of {args.frames} warm frames, read back "
        "to host memory; llvmpipe's frames and each parvo path's taken in turn.*",
        "",
        "| scene | parvo path | parvo ms | llvmpipe ms | ratio |",
        "| --- | --- | ---: | ---: | ---: |",
    ]
    for name, path, tp, tg in rows:
        lines.append(f"| {name} | {path} | {tp * 1e3:.1f} | {tg * 1e3:.1f} | {tp / tg:.2f} |")
    lines += ["", "Frame time against triangle count (1024 x 1024, textured):", "",
              "| triangles | user NumPy shader ms | built-in Phong ms |", "| ---: | ---: | ---: |"]
    for n, tu, tb in tri_rows:
        lines.append(f"| {n} | {tu * 1e3:.1f} | {tb * 1e3:.1f} |")
    lines += ["", "Frame time against pixel count (4k-triangle sphere, textured):", "",
              "| size | user NumPy shader ms | ns per pixel | built-in Phong ms | ns per pixel |",
              "| ---: | ---: | ---: | ---: | ---: |"]
    for s, tu, tb in pix_rows:
        lines.append(f"| {s} x {s} | {tu * 1e3:.1f} | {tu * 1e9 / s / s:.1f} | "
                     f"{tb * 1e3:.1f} | {tb * 1e9 / s / s:.1f} |")
    paths = ("user", "jit", "builtin")
    lines += ["", "| start-up | user NumPy shader | user Numba shader | built-in Phong |",
              "| --- | ---: | ---: | ---: |",
              f"| `import parvo` | {t_import:.2f} s | | |",
              "| first frame, fresh process, warm compile cache | "
              + " | ".join(f"{first[p, 'warm']:.2f} s" for p in paths) + " |",
              "| first frame ever (cold compile cache) | "
              + " | ".join(f"{first[p, 'cold']:.1f} s" for p in paths) + " |",
              f"| peak memory of a 4096 x 4096 frame | {peak:.0f} MiB | | |", ""]
    text = "\n".join(lines)
    print(text)
    if args.write:
        kept = ""
        if args.write.exists():
            old = args.write.read_text()
            if "## Where the time goes" in old:
                kept = old[old.index("## Where the time goes"):]
        args.write.write_text(text + ("\n" + kept if kept else ""))


if __name__ == "__main__":
    main()
