"""The built-in shading programs against Mesa rendering the same shading written in GLSL.

parvo draws a coarse sphere (uv_sphere(12, 6), big flat faces, so interpolation differences
show) with its own programs. Mesa gets the clip positions and varyings parvo's vertex shaders
compute (``parvo.mesa`` takes clip coordinates and has a pass-through vertex shader):

- flat and gouraud: lighting runs in the vertex processor, so the per-vertex light comes from
  parvo's vertex shader and is passed as a ``flat`` or ``smooth`` varying; GLSL multiplies it
  by the material, as parvo's fragment shader does;
- phong, faceted, toon and gooch: eye-space position (and normal) are varyings and the whole
  lighting model is written again in GLSL below, from SPEC.md's formulas; those cases check
  parvo's NumPy lighting against GL's arithmetic.

The tolerance is softpipe's distance from llvmpipe (conformance.py).
"""

import numpy as np
import pytest
from conformance import assert_as_close_as_softpipe, compare, require_mesa

import parvo
from parvo import transforms as T
from parvo import shading
from parvo.program import Inputs
from parvo.scene import uv_sphere
from parvo.shading import (AmbientLight, DirectionalLight, Material, PointLight, SpotLight,
                           programs)

SIZE = 96
MAX_LIGHTS = 4


@pytest.fixture(scope="module")
def gl():
    return require_mesa()


def scene(material=None):
    mesh = uv_sphere(12, 6)
    view = T.look_at((0.4, 0.9, 3.0), (0, 0, 0), (0, 1, 0))
    lights = [DirectionalLight((-1, -0.6, -0.8), intensity=0.6),
              PointLight((1.5, 1.2, 2.0), color=(1, 0.85, 0.7), attenuation=(1, 0.05, 0.02)),
              SpotLight((-1.5, 2.0, 1.5), direction=(1.5, -2.0, -1.5), cutoff_degrees=25,
                        exponent=8, color=(0.5, 0.6, 1.0)),
              AmbientLight(intensity=0.12)]
    material = material or Material(base_color=(0.85, 0.35, 0.2), specular=(0.7, 0.7, 0.7),
                                    shininess=24)
    u = shading.uniforms(view, T.perspective(40, 1, 0.1, 10), T.rotate_y(20), lights, material)
    return mesh, u


def light_uniforms(u, size=MAX_LIGHTS):
    """The EyeLights and material as GLSL uniform arrays (padded or cut to ``size``: the GLSL
    linker shrinks arrays a shader only reads in part)."""
    lights, m = u["lights"], u["material"]
    n = min(len(lights), size)

    def pad(a, shape):
        out = np.zeros((size,) + shape)
        out[:n] = np.asarray(a).reshape((-1,) + shape)[:n]
        return out

    return {"n_lights": n, "kind": pad(lights.kind, ()), "light_position": pad(lights.position,
            (3,)), "to_light": pad(lights.to_light, (3,)), "spot_direction":
            pad(lights.spot_direction, (3,)), "light_color": pad(lights.color, (3,)),
            "attenuation": pad(lights.attenuation, (3,)), "cos_cutoff": pad(lights.cos_cutoff,
            ()), "spot_exponent": pad(lights.exponent, ()), "ambient": lights.ambient,
            "base_color": m.base_color, "specular": m.specular, "shininess": m.shininess,
            "emission": m.emission}


GLSL_LIGHTS = """
uniform int n_lights;
uniform int kind[4];
uniform vec3 light_position[4];
uniform vec3 to_light[4];
uniform vec3 spot_direction[4];
uniform vec3 light_color[4];
uniform vec3 attenuation[4];
uniform float cos_cutoff[4];
uniform float spot_exponent[4];
uniform vec3 ambient;
uniform vec4 base_color;
uniform vec3 specular;
uniform float shininess;
uniform vec3 emission;
out vec4 frag_color;

// Direction to light i and its attenuation times spot factor (OpenGL 2.1, 2.14.1).
vec3 light_dir(int i, vec3 p, out float falloff) {
    falloff = 1.0;
    if (kind[i] == 0) return to_light[i];
    vec3 d = light_position[i] - p;
    float dist = length(d);
    vec3 l = d / dist;
    vec3 k = attenuation[i];
    falloff = 1.0 / (k.x + k.y * dist + k.z * dist * dist);
    if (kind[i] == 2) {
        float c = -dot(l, spot_direction[i]);
        falloff *= c >= cos_cutoff[i] ? pow(max(c, 0.0), spot_exponent[i]) : 0.0;
    }
    return l;
}
"""

# Blinn-Phong, SPEC.md: ka + kd max(n.l, 0) + ks max(n.h, 0)^s, specular only where n.l > 0.
GLSL_BLINN_PHONG = GLSL_LIGHTS + """
vec3 shade(vec3 p, vec3 n, vec3 k_d) {
    vec3 v = normalize(-p);
    vec3 diffuse = ambient, spec = vec3(0.0);
    for (int i = 0; i < n_lights; ++i) {
        float f;
        vec3 l = light_dir(i, p, f);
        float ndl = dot(n, l);
        diffuse += f * max(ndl, 0.0) * light_color[i];
        if (ndl > 0.0)
            spec += f * pow(max(dot(n, normalize(l + v)), 0.0), shininess) * light_color[i];
    }
    return emission + k_d * diffuse + specular * spec;
}
"""

PHONG_GLSL = GLSL_BLINN_PHONG + """
void main() {
    vec3 n = normalize(eye_normal);
    if (!gl_FrontFacing) n = -n;
    frag_color = vec4(shade(eye_position, n, base_color.rgb), base_color.a);
}
"""

TEXTURED_PHONG_GLSL = GLSL_BLINN_PHONG + """
uniform sampler2D base_texture;
void main() {
    vec3 n = normalize(eye_normal);
    if (!gl_FrontFacing) n = -n;
    vec4 k_d = texture(base_texture, uv);
    frag_color = vec4(shade(eye_position, n, k_d.rgb), k_d.a);
}
"""

FACETED_GLSL = GLSL_BLINN_PHONG + """
void main() {
    vec3 n = normalize(cross(dFdx(eye_position), dFdy(eye_position)));
    frag_color = vec4(shade(eye_position, n, base_color.rgb), base_color.a);
}
"""

VERTEX_LIT_GLSL = GLSL_LIGHTS + """
void main() {
    frag_color = vec4(emission + base_color.rgb * diffuse_light + specular * specular_light,
                      base_color.a);
}
"""

TOON_GLSL = GLSL_LIGHTS + """
uniform float bands;
uniform float threshold;
void main() {
    vec3 n = normalize(eye_normal);
    if (!gl_FrontFacing) n = -n;
    vec3 v = normalize(-eye_position);
    vec3 diffuse = ambient, highlight = vec3(0.0);
    for (int i = 0; i < n_lights; ++i) {
        float f;
        vec3 l = light_dir(i, eye_position, f);
        float ndl = dot(n, l);
        float d = f * max(ndl, 0.0);
        diffuse += min(floor(d * bands), bands - 1.0) / (bands - 1.0) * light_color[i];
        float s = f * pow(max(dot(n, normalize(l + v)), 0.0), shininess);
        if (ndl > 0.0 && s > threshold) highlight += light_color[i];
    }
    frag_color = vec4(emission + base_color.rgb * diffuse + specular * highlight, base_color.a);
}
"""

# Gooch 1998, warm towards the light: t k_warm + (1 - t) k_cool, t = (1 + l.n) / 2.
GOOCH_GLSL = GLSL_LIGHTS + """
void main() {
    vec3 n = normalize(eye_normal);
    if (!gl_FrontFacing) n = -n;
    float f;
    vec3 l = light_dir(0, eye_position, f);
    vec3 k_cool = vec3(0.0, 0.0, 0.4) + 0.2 * base_color.rgb;
    vec3 k_warm = vec3(0.4, 0.4, 0.0) + 0.6 * base_color.rgb;
    float ndl = dot(n, l);
    float t = (1.0 + ndl) / 2.0;
    vec3 rgb = t * k_warm + (1.0 - t) * k_cool;
    if (ndl > 0.0)
        rgb += specular * light_color[0] *
               pow(max(dot(n, normalize(l + normalize(-eye_position))), 0.0), shininess);
    frag_color = vec4(emission + rgb, base_color.a);
}
"""


def render_both(gl, program, glsl, varyings, qualifier="smooth", extra_uniforms=None,
                lights_read=MAX_LIGHTS, material=None, textures=None):
    mesh, u = scene(material)
    fb = parvo.Framebuffer(SIZE, SIZE).clear(color=(0, 0, 0, 1))
    parvo.draw(fb, program, mesh.attributes, mesh.indices, u, depth_test="less",
               cull_face="back")
    # The vertex shader's outputs, computed the same way for Mesa.
    vout = program.vertex(Inputs(mesh.attributes), Inputs(u))
    res = gl.render_both(
        SIZE, SIZE, vout["gl_Position"],
        varyings={name: (vout[name], qualifier) for name in varyings},
        indices=mesh.indices, fragment_glsl=glsl,
        uniforms={**{k: v for k, v in light_uniforms(u, lights_read).items()
                     if not isinstance(v, parvo.Texture)}, **(extra_uniforms or {})},
        textures=textures, depth_test="less", cull_face="back", clear_color=(0, 0, 0, 1))
    return compare(fb.to_array(), res["llvmpipe"]["color"], res["softpipe"]["color"])


def check(agreement, name):
    assert_as_close_as_softpipe(agreement, name)
    # Something was drawn, and lit: not one flat colour.
    img = agreement.llvmpipe_image[..., :3]
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20
    return agreement


def test_flat(gl):
    a = render_both(gl, programs.flat, VERTEX_LIT_GLSL, ["diffuse_light", "specular_light"],
                    qualifier="flat")
    check(a, "flat")


def test_gouraud(gl):
    a = render_both(gl, programs.gouraud, VERTEX_LIT_GLSL, ["diffuse_light", "specular_light"])
    check(a, "gouraud")


def test_phong(gl):
    a = render_both(gl, programs.phong, PHONG_GLSL, ["eye_position", "eye_normal"])
    check(a, "phong")


def test_faceted(gl):
    a = render_both(gl, programs.faceted, FACETED_GLSL, ["eye_position"])
    check(a, "faceted")


def test_toon(gl):
    a = render_both(gl, programs.toon, TOON_GLSL, ["eye_position", "eye_normal"],
                    extra_uniforms={"bands": 3.0, "threshold": 0.5})
    check(a, "toon")


def test_gooch(gl):
    a = render_both(gl, programs.gooch, GOOCH_GLSL, ["eye_position", "eye_normal"],
                    lights_read=1)
    check(a, "gooch")


def test_phong_with_a_textured_base_colour(gl):
    # 8 x 4 checks around the sphere, bilinear, no mip levels: the uv varying and texture().
    checks = (np.add.outer(np.arange(32) // 4, np.arange(64) // 8) % 2).astype(bool)
    image = np.where(checks[..., None], [230, 200, 60], [40, 90, 200]).astype(np.uint8)
    sampler = dict(min_filter="linear", mag_filter="linear", wrap_s="repeat", wrap_t="repeat")
    material = Material(base_color=parvo.Texture(image, **sampler), specular=0.5, shininess=24)
    a = render_both(gl, programs.phong, TEXTURED_PHONG_GLSL, ["eye_position", "eye_normal", "uv"],
                    material=material, textures={"base_texture": dict(levels=[image], **sampler)})
    check(a, "phong, textured base colour")
