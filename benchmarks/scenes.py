"""The benchmark scenes, built once for parvo and once for Mesa's llvmpipe (moderngl, EGL).

The standard scene: a UV sphere (256 x 128 quads by default) above a ground quad, per-fragment
Blinn-Phong with one point light, depth test and back-face culling, optionally a 1024 x 1024
RGBA texture sampled linear_mipmap_linear (once around the sphere, repeated 8 times on the
ground). Each renderer draws a frame and reads it back to host memory.
"""

import os

import numba
import numpy as np

os.environ.setdefault("EGL_PLATFORM", "surfaceless")

import parvo  # noqa: E402
from parvo import transforms as T  # noqa: E402
from parvo.scene import plane, uv_sphere  # noqa: E402
from parvo.shading import AmbientLight, PointLight, lighting, pack_lights  # noqa: E402

GLSL_VERTEX = """
#version 330
uniform mat4 model_view; uniform mat4 projection; uniform mat3 normal_matrix;
in vec3 position; in vec3 normal; in vec2 uv;
out vec3 eye_pos; out vec3 eye_normal; out vec2 v_uv;
void main() {
    vec4 e = model_view * vec4(position, 1.0);
    eye_pos = e.xyz; eye_normal = normal_matrix * normal; v_uv = uv;
    gl_Position = projection * e;
}
"""
GLSL_FRAGMENT = """
#version 330
uniform vec3 light_eye; uniform vec3 color; uniform float ambient; uniform float specular;
uniform float shininess; uniform bool textured; uniform sampler2D tex;
in vec3 eye_pos; in vec3 eye_normal; in vec2 v_uv; out vec4 frag_color;
void main() {
    vec3 base = textured ? texture(tex, v_uv).rgb : color;
    vec3 n = normalize(eye_normal); if (!gl_FrontFacing) n = -n;
    vec3 l = normalize(light_eye - eye_pos), v = normalize(-eye_pos), h = normalize(l + v);
    float d = max(dot(n, l), 0.0);
    float s = pow(max(dot(n, h), 0.0), shininess) * (d > 0.0 ? 1.0 : 0.0);
    frag_color = vec4(base * (ambient + d) + specular * s, 1.0);
}
"""


def texture_image(size=1024):
    """A 1024 x 1024 RGBA test pattern: checks with colour ramps, so every level differs.

    Red is 0.3 or 0.9 on 64-texel checks (float32), green ramps with x and blue with y
    (float64), alpha is 1; each rounded to 8 bits. Built from one row and one column, so
    building it costs little of a fresh process's first frame.
    """
    i = np.arange(size)
    check = (i[None, :] // 64 + i[:, None] // 64) % 2
    red = (0.3 + 0.6 * np.array([0.0, 1.0], np.float32)).astype(np.float64)
    ramp = ((0.2 + 0.6 * i / size) * 255 + 0.5).astype(np.uint8)
    img = np.empty((size, size, 4), np.uint8)
    img[..., 0] = (red * 255 + 0.5).astype(np.uint8)[check]
    img[..., 1] = ramp[None, :]
    img[..., 2] = ramp[:, None]
    img[..., 3] = 255
    return img


# The user shaders: what a user writes with NumPy, the GLSL above line for line.

def lit_vertex(v, u):
    """Object space to clip space; eye-space position and normal for lighting."""
    p = np.c_[v.position, np.ones(len(v.position), np.float32)]
    eye = p @ u.model_view.T
    return {"gl_Position": p @ (u.projection @ u.model_view).T, "eye_pos": eye[:, :3],
            "eye_normal": v.normal @ u.normal_matrix.T, "uv": v.uv}


def _normalize(a):
    return a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-12)


def _blinn_phong(base, f, u):
    n = _normalize(f.eye_normal)
    n = np.where(f.front_facing[:, None], n, -n)
    l = _normalize(u.light_eye[None, :] - f.eye_pos)
    h = _normalize(l + _normalize(-f.eye_pos))
    d = np.maximum((n * l).sum(-1), 0.0)[:, None]
    s = np.maximum((n * h).sum(-1), 0.0)[:, None] ** u.shininess * (d > 0)
    return np.c_[base * (u.ambient + d) + u.specular * s, np.ones(len(d), np.float32)]


def blinn_phong_fragment(f, u):
    return _blinn_phong(u.color[None, :], f, u)


def textured_fragment(f, u):
    return _blinn_phong(parvo.texture(u.tex, f.uv)[:, :3], f, u)


# The same shading written with parvo's compiled shader-side functions, as a user would call
# them from NumPy: parvo.texture, and parvo.shading.lighting with the light as EyeLights
# (u.lights: the point light and the ambient term). Its arithmetic is parvo's own (pow in
# float64, the light's colour and attenuation), so float colours may differ from the shaders
# above in the last bits.

def _library_shading(base, f, u):
    n = np.where(f.front_facing[:, None], f.eye_normal, -f.eye_normal)
    d, s = lighting(u.lights, f.eye_pos, n, u.shininess)
    return np.c_[base * d + u.specular * s, np.ones(len(d), np.float32)]


def library_fragment(f, u):
    return _library_shading(u.color[None, :], f, u)


def textured_library_fragment(f, u):
    return _library_shading(parvo.texture(u.tex, f.uv)[:, :3], f, u)


# The same shaders compiled by Numba (parvo.jit): a loop over the fragments, in float32.

@numba.njit(nogil=True, cache=True, error_model="numpy")
def _unit(x, y, z):
    r = max(np.sqrt(x * x + y * y + z * z), np.float32(1e-12))
    return x / r, y / r, z / r


@numba.njit(nogil=True, cache=True, error_model="numpy")
def _blinn_phong_jit(base, f, u):
    out = np.empty((len(f.helper), 4), np.float32)
    zero, one = np.float32(0.0), np.float32(1.0)
    ambient, specular = np.float32(u.ambient), np.float32(u.specular)
    shininess = np.float32(u.shininess)
    for i in range(len(out)):
        nx, ny, nz = _unit(f.eye_normal[i, 0], f.eye_normal[i, 1], f.eye_normal[i, 2])
        if not f.front_facing[i]:
            nx, ny, nz = -nx, -ny, -nz
        px, py, pz = f.eye_pos[i, 0], f.eye_pos[i, 1], f.eye_pos[i, 2]
        lx, ly, lz = _unit(u.light_eye[0] - px, u.light_eye[1] - py, u.light_eye[2] - pz)
        vx, vy, vz = _unit(-px, -py, -pz)
        hx, hy, hz = _unit(lx + vx, ly + vy, lz + vz)
        d = max(nx * lx + ny * ly + nz * lz, zero)
        s = max(nx * hx + ny * hy + nz * hz, zero) ** shininess if d > zero else zero
        for c in range(3):
            out[i, c] = base[i, c] * (ambient + d) + specular * s
        out[i, 3] = one
    return out


@numba.njit(nogil=True, cache=True, error_model="numpy")
def _color_base(f, u):
    base = np.empty((len(f.helper), 3), np.float32)
    base[:] = u.color
    return base


@numba.njit(nogil=True, cache=True, error_model="numpy")
def blinn_phong_jit(f, u):
    return _blinn_phong_jit(_color_base(f, u), f, u)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def textured_jit(f, u):
    return _blinn_phong_jit(parvo.texture(u.tex, f.uv), f, u)


# The library-function shader compiled by Numba: parvo.shading's functions work inside a
# compiled shader too, with the same results (the same image as textured_library_fragment).

@numba.njit(nogil=True, cache=True, error_model="numpy")
def _library_shading_jit(base, f, u):
    n = f.eye_normal.copy()
    for i in range(len(n)):
        if not f.front_facing[i]:
            n[i] = -n[i]
    d, s = lighting(u.lights, f.eye_pos, n, u.shininess)
    specular = np.float32(u.specular)
    out = np.empty((len(d), 4), np.float32)
    for i in range(len(d)):
        for c in range(3):
            out[i, c] = base[i, c] * d[i, c] + specular * s[i, c]
        out[i, 3] = 1.0
    return out


@numba.njit(nogil=True, cache=True, error_model="numpy")
def library_jit(f, u):
    return _library_shading_jit(_color_base(f, u), f, u)


@numba.njit(nogil=True, cache=True, error_model="numpy")
def textured_library_jit(f, u):
    return _library_shading_jit(parvo.texture(u.tex, f.uv), f, u)


def standard_scene(size, segments=256, rings=128, textured=False):
    """[(mesh, uniforms)] for parvo, sharing everything llvmpipe needs too."""
    view = T.look_at((0.0, 1.6, 4.5), (0.0, 0.7, 0.0), (0.0, 1.0, 0.0))
    projection = T.perspective(45.0, 1.0, 0.1, 100.0)
    light_world = np.array([4.0, 6.0, 5.0, 1.0], np.float32)
    light_eye = (view @ light_world)[:3]
    common = dict(projection=projection, light_eye=light_eye, ambient=0.12, specular=0.6,
                  light_world=light_world[:3], view=view,
                  lights=pack_lights([PointLight(position=light_world[:3]),
                                      AmbientLight(intensity=0.12)], view))
    tex = None
    if textured:
        tex = parvo.Texture(texture_image(), mipmaps=True, min_filter="linear_mipmap_linear")
        common["tex"] = tex
    ground = plane(size=12.0)
    if textured:
        ground.uvs = ground.uvs * 8.0
    objects = []
    for mesh, model, color, shin in (
        (ground, T.identity(), (0.5, 0.55, 0.5), 16.0),
        (uv_sphere(segments, rings), T.translate(0.0, 1.0, 0.0), (0.85, 0.25, 0.2), 48.0),
    ):
        mv = view @ model
        u = dict(common, model=model, model_view=mv, normal_matrix=T.normal_matrix(mv),
                 color=np.array(color, np.float32), shininess=shin)
        objects.append((mesh, u))
    return objects


def user_program(textured, order="C"):
    return parvo.Program(lit_vertex, textured_fragment if textured else blinn_phong_fragment,
                         order=order)


def library_program(textured, order="C"):
    return parvo.Program(lit_vertex, textured_library_fragment if textured else library_fragment,
                         order=order)


def jit_program(textured):
    return parvo.Program(lit_vertex, textured_jit if textured else blinn_phong_jit)


def library_jit_program(textured):
    return parvo.Program(lit_vertex, textured_library_jit if textured else library_jit)


_FRAMEBUFFERS = {}


def render_parvo(objects, size, program):
    # One framebuffer per size, reused from frame to frame as llvmpipe reuses its FBO.
    if size not in _FRAMEBUFFERS:
        _FRAMEBUFFERS[size] = parvo.Framebuffer(size, size)
    fb = _FRAMEBUFFERS[size].clear(color=(0.1, 0.1, 0.12, 1.0))
    for mesh, u in objects:
        parvo.draw(fb, program, mesh.attributes, mesh.indices, u, depth_test="less",
                   cull_face="back")
    return fb.to_array()


def builtin_uniforms(objects):
    """The same scene for parvo's built-in Phong program (Blinn-Phong highlight)."""
    from parvo.shading import Material, uniforms

    out = []
    for mesh, u in objects:
        base = u.get("tex", u["color"])
        material = Material(base_color=base, specular=u["specular"], shininess=u["shininess"])
        lights = [PointLight(position=u["light_world"]), AmbientLight(intensity=u["ambient"])]
        out.append((mesh, uniforms(u["view"], u["projection"], u["model"], lights, material)))
    return out


class Llvmpipe:
    """The same scene in OpenGL on Mesa's llvmpipe (in this process, EGL surfaceless)."""

    def __init__(self, objects, size):
        import moderngl

        self.ctx = moderngl.create_standalone_context(backend="egl", require=330)
        self.renderer = self.ctx.info["GL_RENDERER"]
        self.fbo = self.ctx.framebuffer(
            color_attachments=[self.ctx.renderbuffer((size, size), 4)],
            depth_attachment=self.ctx.depth_renderbuffer((size, size)),
        )
        self.prog = self.ctx.program(vertex_shader=GLSL_VERTEX, fragment_shader=GLSL_FRAGMENT)
        self.draws, self.size, self.texture = [], size, None
        if "tex" in objects[0][1]:
            img = texture_image()[::-1]  # GL's rows start at the bottom
            self.texture = self.ctx.texture((img.shape[1], img.shape[0]), 4, img.tobytes())
            self.texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            self.texture.build_mipmaps()
        for mesh, u in objects:
            data = np.hstack([mesh.positions, mesh.normals, mesh.uvs]).astype("f4")
            vbo = self.ctx.buffer(data.tobytes())
            ibo = self.ctx.buffer(mesh.indices.astype("i4").tobytes())
            vao = self.ctx.vertex_array(self.prog, [(vbo, "3f 3f 2f", "position", "normal",
                                                     "uv")], ibo)
            self.draws.append((vao, u))

    def render(self):
        import moderngl

        ctx = self.ctx
        self.fbo.use()
        ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.clear(0.1, 0.1, 0.12, 1.0, depth=1.0)
        if self.texture is not None:
            self.texture.use(0)
        for vao, u in self.draws:
            for name in ("model_view", "projection", "normal_matrix", "light_eye", "color",
                         "ambient", "specular", "shininess"):
                if name in self.prog:
                    v = np.asarray(u[name], np.float32)
                    self.prog[name].write((v.T if v.ndim == 2 else v).astype("f4").tobytes())
            if "textured" in self.prog:
                self.prog["textured"].value = self.texture is not None
            vao.render(moderngl.TRIANGLES)
        data = self.fbo.read(components=4)
        return np.frombuffer(data, np.uint8).reshape(self.size, self.size, 4)[::-1]
