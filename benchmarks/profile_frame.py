"""Where a frame's time goes: the standard scene (textured), step by step.

    python benchmarks/profile_frame.py [--size 1024] [--frames 7]

The user shader's frame runs under cProfile with parvo.set_num_threads(1) (cProfile sees only
the calling thread; its chunks and the kernels then run in that thread), grouped by part of
parvo. The built-in program's frame runs on all threads, its work inside kernels that release
the GIL, so each step of the pipeline is timed by the wall clock instead, the median of
--frames frames.
"""

import argparse
import cProfile
import pstats
import statistics
import time

from scenes import builtin_uniforms, render_parvo, standard_scene, user_program

import parvo
from parvo import framebuffer, pipeline
from parvo.shading import compiled

GROUPS = (
    ("_kernels/shade", "compiled fragment stage (quads, interpolation, texture, light, writes)"),
    ("_kernels/lighting", "lighting kernels"),
    ("_kernels/sampling", "texture sampling (kernel)"),
    ("_kernels/interp", "interpolation (kernel)"),
    ("_kernels/raster", "clipping, setup, visibility, quads (kernels)"),
    ("_kernels/clip", "clipping, setup, visibility, quads (kernels)"),
    ("_kernels/ops", "writes and read-back (kernels)"),
    ("_kernels/vector", "shader-side normalize/dot (kernels)"),
)

# The steps of a built-in program's frame: (label, module, function).
STEPS = (
    ("clear", framebuffer.Framebuffer, "clear"),
    ("vertex shader", pipeline, "run_vertex_shader"),
    ("clipping", pipeline, "clip_triangles"),
    ("triangle setup and binning", pipeline, "setup_triangles"),
    ("visibility", pipeline, "resolve_visibility"),
    ("8-bit read-back", framebuffer.Framebuffer, "to_array"),
    ("compiled fragment stage", compiled._Stage, "__call__"),
)


def profile_user(objects, size):
    """The user shader's frame under cProfile, on one thread: {group: seconds}, total."""
    program = user_program(True)
    threads = parvo.get_num_threads()
    parvo.set_num_threads(1)
    try:
        render_parvo(objects, size, program)
        render_parvo(objects, size, program)
        profile = cProfile.Profile()
        profile.enable()
        render_parvo(objects, size, program)
        profile.disable()
    finally:
        parvo.set_num_threads(threads)
    stats = pstats.Stats(profile)
    groups = {}
    for (path, _, _), (_, _, own, _, _) in stats.stats.items():
        group = next((g for key, g in GROUPS if key in path), "Python and NumPy (shaders, checks)")
        groups[group] = groups.get(group, 0.0) + own
    return groups, stats.total_tt


def time_builtin(objects, size, frames):
    """The built-in program's frame step by step: {step: median seconds}, median frame."""
    from parvo.shading import programs

    program = programs.phong
    spent = {}
    inner = [0.0]  # time in timed steps called from inside the step being timed

    def timed(label, f):
        # A step's own time: the shading that waits for the read-back runs inside it.
        def g(*args, **kwargs):
            t, outer = time.perf_counter(), inner[0]
            inner[0] = 0.0
            try:
                return f(*args, **kwargs)
            finally:
                took = time.perf_counter() - t
                spent[label] = spent.get(label, 0.0) + took - inner[0]
                inner[0] = outer + took
        return g

    saved = [(owner, name, getattr(owner, name)) for _, owner, name in STEPS]
    for (label, owner, name), (_, _, f) in zip(STEPS, saved):
        setattr(owner, name, timed(label, f))
    steps, totals = {}, []
    try:
        for k in range(frames + 2):
            spent.clear()
            t = time.perf_counter()
            render_parvo(objects, size, program)
            total = time.perf_counter() - t
            if k >= 2:  # warm
                totals.append(total)
                for label, s in spent.items():
                    steps.setdefault(label, []).append(s)
    finally:
        for owner, name, f in saved:
            setattr(owner, name, f)
    return {label: statistics.median(s) for label, s in steps.items()}, \
        statistics.median(totals)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--frames", type=int, default=7)
    ap.add_argument("--sphere", type=int, nargs=2, default=(256, 128))
    args = ap.parse_args()
    objects = standard_scene(args.size, *args.sphere, textured=True)

    groups, total = profile_user(objects, args.size)
    print(f"user NumPy shader (1 thread): {total * 1e3:.0f} ms under the profiler")
    for group, t in sorted(groups.items(), key=lambda kv: -kv[1]):
        print(f"  {group:72s} {t * 1e3:6.0f} ms  {t / total * 100:3.0f}%")

    steps, total = time_builtin(builtin_uniforms(objects), args.size, args.frames)
    threads = parvo.get_num_threads()
    print(f"built-in Phong program ({threads} thread{'s' if threads > 1 else ''}): "
          f"{total * 1e3:.0f} ms a frame (median of {args.frames})")
    rest = total - sum(steps.values())
    for label, t in sorted(steps.items(), key=lambda kv: -kv[1]) + [("the rest (Python: "
                                                                       "checks, uniforms)",
                                                                       rest)]:
        print(f"  {label:72s} {t * 1e3:6.1f} ms  {t / total * 100:3.0f}%")


if __name__ == "__main__":
    main()
