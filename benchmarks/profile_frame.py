"""Where a frame's time goes: the standard scene under cProfile, grouped by part of parvo.

    python benchmarks/profile_frame.py [--size 1024]

cProfile sees only the calling thread, so the user shader's frame is profiled with
parvo.set_num_threads(1) (its chunks then run in this thread, and so do the kernels); the
built-in program's frame runs on all threads (its work is inside one kernel call).
"""

import argparse
import cProfile
import pstats

from scenes import builtin_uniforms, render_parvo, standard_scene, user_program

import parvo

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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    args = ap.parse_args()
    from parvo.shading import programs

    objects = standard_scene(args.size, textured=True)
    builtin = builtin_uniforms(objects)
    user = user_program(True)
    threads = parvo.get_num_threads()
    for name, frame, n in (
            ("user NumPy shader", lambda: render_parvo(objects, args.size, user), 1),
            ("built-in Phong program", lambda: render_parvo(builtin, args.size, programs.phong),
             threads)):
        parvo.set_num_threads(n)
        frame()
        frame()
        profile = cProfile.Profile()
        profile.enable()
        frame()
        profile.disable()
        stats = pstats.Stats(profile)
        groups = {}
        for (path, _, _), (_, _, own, _, _) in stats.stats.items():
            group = next((g for key, g in GROUPS if key in path),
                         "Python and NumPy (shaders, checks)")
            groups[group] = groups.get(group, 0.0) + own
        print(f"{name} ({n} thread{'s' if n > 1 else ''}): {stats.total_tt * 1e3:.0f} ms "
              "under the profiler")
        for group, t in sorted(groups.items(), key=lambda kv: -kv[1]):
            print(f"  {group:72s} {t * 1e3:6.0f} ms  {t / stats.total_tt * 100:3.0f}%")
    parvo.set_num_threads(threads)


if __name__ == "__main__":
    main()
