"""The standard scene, rendered by parvo and by Mesa's llvmpipe in the same run.

A UV sphere of 256 x 128 quads (65k triangles) above a ground quad, 1024 x 1024, per-fragment
Blinn-Phong with one point light, depth test, back-face culling, read back to host memory.
Texture-free: the shading is a user NumPy shader (``parvo.demo.blinn_phong_fragment``) and the
same shading in GLSL for llvmpipe. Frames are timed warm; the median is reported.

    python benchmarks/bench_standard.py [--frames 7] [--size 1024] [--threads N]
"""

import argparse
import os
import statistics
import time

import numpy as np

os.environ.setdefault("EGL_PLATFORM", "surfaceless")

import parvo  # noqa: E402
from parvo import transforms as T  # noqa: E402
from parvo.demo import blinn_phong_fragment, lit_vertex  # noqa: E402
from parvo.scene import plane, uv_sphere  # noqa: E402

GLSL_VERTEX = """
#version 330
uniform mat4 model_view; uniform mat4 projection; uniform mat3 normal_matrix;
in vec3 position; in vec3 normal;
out vec3 eye_pos; out vec3 eye_normal;
void main() {
    vec4 e = model_view * vec4(position, 1.0);
    eye_pos = e.xyz; eye_normal = normal_matrix * normal;
    gl_Position = projection * e;
}
"""
GLSL_FRAGMENT = """
#version 330
uniform vec3 light_eye; uniform vec3 color; uniform float ambient; uniform float specular;
uniform float shininess;
in vec3 eye_pos; in vec3 eye_normal; out vec4 frag_color;
void main() {
    vec3 n = normalize(eye_normal); if (!gl_FrontFacing) n = -n;
    vec3 l = normalize(light_eye - eye_pos), v = normalize(-eye_pos), h = normalize(l + v);
    float d = max(dot(n, l), 0.0);
    float s = pow(max(dot(n, h), 0.0), shininess) * (d > 0.0 ? 1.0 : 0.0);
    frag_color = vec4(color * (ambient + d) + specular * s, 1.0);
}
"""


def scene(size):
    view = T.look_at((0.0, 1.6, 4.5), (0.0, 0.7, 0.0), (0.0, 1.0, 0.0))
    projection = T.perspective(45.0, 1.0, 0.1, 100.0)
    light_eye = (view @ np.array([4.0, 6.0, 5.0, 1.0], np.float32))[:3]
    common = dict(projection=projection, light_eye=light_eye, ambient=0.12, specular=0.6)
    objects = []
    for mesh, model, color, shin in (
        (plane(size=12.0), T.identity(), (0.5, 0.55, 0.5), 16.0),
        (uv_sphere(256, 128), T.translate(0.0, 1.0, 0.0), (0.85, 0.25, 0.2), 48.0),
    ):
        mv = view @ model
        u = dict(common, model_view=mv, normal_matrix=T.normal_matrix(mv),
                 color=np.array(color, np.float32), shininess=shin)
        objects.append((mesh, u))
    return objects


def render_parvo(objects, size):
    fb = parvo.Framebuffer(size, size).clear(color=(0.1, 0.1, 0.12, 1.0))
    prog = parvo.Program(lit_vertex, blinn_phong_fragment)
    for mesh, u in objects:
        parvo.draw(fb, prog, mesh.attributes, mesh.indices, u, depth_test="less",
                   cull_face="back")
    return fb.to_array()


class Llvmpipe:
    def __init__(self, objects, size):
        import moderngl

        self.ctx = moderngl.create_standalone_context(backend="egl", require=330)
        self.renderer = self.ctx.info["GL_RENDERER"]
        self.fbo = self.ctx.framebuffer(
            color_attachments=[self.ctx.renderbuffer((size, size), 4)],
            depth_attachment=self.ctx.depth_renderbuffer((size, size)),
        )
        self.prog = self.ctx.program(vertex_shader=GLSL_VERTEX, fragment_shader=GLSL_FRAGMENT)
        self.draws = []
        for mesh, u in objects:
            vbo = self.ctx.buffer(np.hstack([mesh.positions, mesh.normals]).astype("f4").tobytes())
            ibo = self.ctx.buffer(mesh.indices.astype("i4").tobytes())
            vao = self.ctx.vertex_array(self.prog, [(vbo, "3f 3f", "position", "normal")], ibo)
            self.draws.append((vao, u))
        self.size = size

    def render(self):
        import moderngl

        ctx = self.ctx
        self.fbo.use()
        ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.clear(0.1, 0.1, 0.12, 1.0, depth=1.0)
        for vao, u in self.draws:
            for name, value in u.items():
                if name in self.prog:
                    v = np.asarray(value, np.float32)
                    self.prog[name].write((v.T if v.ndim == 2 else v).astype("f4").tobytes())
            vao.render(moderngl.TRIANGLES)
        data = self.fbo.read(components=4)
        return np.frombuffer(data, np.uint8).reshape(self.size, self.size, 4)[::-1]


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
    objects = scene(args.size)
    t_parvo, img_parvo = timed(lambda: render_parvo(objects, args.size), args.frames)
    gl = Llvmpipe(objects, args.size)
    t_gl, img_gl = timed(gl.render, args.frames)
    diff = np.abs(img_parvo.astype(int) - img_gl.astype(int)).max(axis=-1)
    print(f"standard scene, {args.size}x{args.size}, 65k-triangle sphere + ground, "
          f"user NumPy Blinn-Phong, median of {args.frames} warm frames, {os.cpu_count()} cores")
    print(f"| renderer | ms / frame | ratio to llvmpipe |")
    print(f"| --- | ---: | ---: |")
    print(f"| parvo | {t_parvo * 1e3:.1f} | {t_parvo / t_gl:.2f} |")
    print(f"| {gl.renderer} | {t_gl * 1e3:.1f} | 1.00 |")
    print(f"images: {np.mean(diff <= 8) * 100:.2f}% of pixels within 8/255 of llvmpipe, "
          f"mean difference {diff.mean():.3f}/255")


if __name__ == "__main__":
    main()
