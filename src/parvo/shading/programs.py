"""Built-in shading programs, written with the public shader API (read them as examples).

Each is a :class:`parvo.Program` whose vertex and fragment shaders are the NumPy functions
below; draw with them like any other program::

    from parvo import shading, transforms as T
    u = shading.uniforms(view=T.look_at(eye, target, up), projection=T.perspective(...),
                         model=T.rotate_y(30), lights=[shading.DirectionalLight((-1, -1, -1)),
                         shading.AmbientLight(intensity=0.1)],
                         material=shading.Material(base_color=(0.8, 0.3, 0.2)))
    parvo.draw(fb, shading.programs.phong, mesh.attributes, mesh.indices, u,
               depth_test="less", cull_face="back")

Where the lighting runs is the difference between them (the lecture's pipeline diagram):

    program   lighting computed in            what is interpolated
    unlit     nowhere                         uv
    flat      the vertex processor            nothing: the provoking vertex's light (flat)
    faceted   the fragment processor          eye position; normal = dFdx(p) x dFdy(p)
    gouraud   the vertex processor            the light at the vertices (smooth)
    phong     the fragment processor          eye position and normal (smooth)
    toon      the fragment processor          eye position and normal; light quantised
    gooch     the fragment processor          eye position and normal; warm/cool tones

Attributes: ``position`` (N, 3) and ``normal`` (N, 3) object space (``unlit`` and ``faceted``
need no normals), ``uv`` (N, 2) when a material channel is a texture.

Uniforms (:func:`uniforms` makes them): ``model_view`` (4, 4), ``projection`` (4, 4),
``normal_matrix`` (3, 3) = (M⁻¹)ᵀ of the model-view's upper 3x3 (SPEC.md, Shading: tangents
transform by M, so normals must transform by (M⁻¹)ᵀ to stay perpendicular), ``lights``
(:class:`EyeLights`, eye space), ``material`` (:class:`Material`), and optional settings:
``two_sided`` (default True: back faces are lit with the flipped normal, GL's
LIGHT_MODEL_TWO_SIDE), ``local_viewer`` (default True; :func:`uniforms` sets it False for
orthographic projections), ``toon_bands``, ``toon_specular_threshold``, ``gooch_blue``,
``gooch_yellow``, ``gooch_alpha``, ``gooch_beta``.

The model-view matrix is assumed affine (last row 0, 0, 0, 1), as modelling and viewing
transforms are; eye-space positions are its first three rows applied to the points.
"""

import numpy as np

from .. import transforms as T
from .._kernels.assembly import homogeneous
from ..errors import ShapeError, StateError
from ..interpolation import dFdx, dFdy
from ..program import Program
from .lights import EyeLights, pack_lights
from .compiled import (LIGHT_VARYINGS, faceted_visible, gooch_visible, gouraud_visible,
                       phong_visible, toon_visible, unlit_visible)
from .materials import as_material
from .models import each_light, lighting, normalize, dot, blinn_phong, phong as phong_term

__all__ = ["flat", "faceted", "gouraud", "phong", "toon", "gooch", "unlit", "PROGRAMS",
           "program", "uniforms", "OPTIONS", "ShadingProgram",
           "eye_vertex", "vertex_lighting", "unlit_vertex", "unlit_fragment",
           "gouraud_fragment", "faceted_vertex", "faceted_fragment", "phong_fragment",
           "toon_fragment", "gooch_fragment"]

#: Optional uniforms of the built-in programs, with their defaults.
OPTIONS = {
    "two_sided": True,
    "local_viewer": True,
    "toon_bands": 3,
    "toon_specular_threshold": 0.5,
    "gooch_blue": 0.4,
    "gooch_yellow": 0.4,
    "gooch_alpha": 0.2,
    "gooch_beta": 0.6,
}


class ShadingProgram(Program):
    """A built-in :class:`parvo.Program`, with a name and its own docstring."""

    def __init__(self, name, vertex, fragment, doc, qualifiers=None, compiled=None):
        super().__init__(vertex, fragment, qualifiers, compiled)
        self.name = name
        self.__doc__ = doc

    def __repr__(self):
        return f"<parvo.shading.programs.{self.name}: {self.vertex.__name__} -> " \
               f"{self.fragment.__name__}>"


# ---------------------------------------------------------------------------------------------
# Uniforms
# ---------------------------------------------------------------------------------------------

def _is_orthographic(projection):
    # glOrtho's last row is (0, 0, 0, 1): w does not depend on z, the eye is at infinity.
    return bool(np.allclose(projection[3], (0.0, 0.0, 0.0, 1.0)))


def uniforms(view, projection, model=None, lights=(), material=None, **options):
    """The uniforms of the built-in programs for one mesh.

    Parameters
    ----------
    view : (4, 4)
        World to eye (:func:`parvo.transforms.look_at`).
    projection : (4, 4)
        Eye to clip (:func:`parvo.transforms.perspective`, ``ortho``, ``frustum``).
    model : (4, 4), optional
        Object to world; identity by default.
    lights : sequence of lights (world space), or EyeLights
    material : Material, dict of its parameters, or None (the default material)
    **options
        The optional settings of :data:`OPTIONS` (``local_viewer`` defaults to False for an
        orthographic projection, True otherwise).

    Returns
    -------
    dict: ``model_view``, ``projection``, ``normal_matrix``, ``lights``, ``material`` and the
    options; add your own entries for your own shaders.

    Raises
    ------
    StateError
        For an unknown option (the message lists the accepted ones).
    """
    unknown = set(options) - set(OPTIONS)
    if unknown:
        raise StateError(f"uniforms: unknown option(s) {sorted(unknown)}; accepted: "
                         f"{', '.join(OPTIONS)}")
    view = T._matrix("view", view)
    projection = T._matrix("projection", projection)
    model = T.identity() if model is None else T._matrix("model", model)
    model_view = (view @ model).astype(np.float32)
    out = dict(OPTIONS, local_viewer=not _is_orthographic(projection))
    out.update(model_view=model_view, projection=projection.astype(np.float32),
               normal_matrix=T.normal_matrix(model_view), lights=pack_lights(lights, view),
               material=as_material(material))
    for name, value in options.items():
        out[name] = _option(name, value)
    return out


def _option(name, value):
    if name in ("two_sided", "local_viewer"):
        if not isinstance(value, (bool, np.bool_)):
            raise ShapeError(f"uniforms: {name} must be True or False, got {value!r}")
        return bool(value)
    if name == "toon_bands":
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 2:
            raise ShapeError(f"uniforms: toon_bands must be an integer >= 2, got {value!r}")
        return int(value)
    x = T._number(name, value)
    if not 0.0 <= x <= 1.0:
        raise ShapeError(f"uniforms: {name} must be in [0, 1], got {x!r}")
    return x


def _get(u, name):
    return u.get(name, OPTIONS[name])


def _lights(u):
    if "lights" not in u:
        return pack_lights([], np.eye(4))
    lights = u["lights"]
    if not isinstance(lights, EyeLights):
        raise ShapeError("uniform 'lights' must be eye-space EyeLights: pack world-space lights "
                         "with parvo.shading.pack_lights(lights, view) or use "
                         "parvo.shading.uniforms(...)")
    return lights


def _uniform_matrix(u, name, shape, program):
    if name not in u:
        raise ShapeError(f"{program}: missing uniform {name!r}; the built-in programs need "
                         "model_view (4, 4), projection (4, 4) and normal_matrix (3, 3) (make "
                         "them with parvo.shading.uniforms)")
    m = np.asarray(u[name], np.float32)
    if m.shape != shape:
        raise ShapeError(f"{program}: uniform {name!r} must be {shape}, got {m.shape}")
    return m


def _attribute(v, name, program):
    a = v.get(name)
    if a is None:
        raise ShapeError(f"{program} needs a {name!r} attribute (N, 3) in object space; "
                         f"attributes given: {', '.join(sorted(v)) or 'none'}")
    a = np.asarray(a, np.float32)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ShapeError(f"{program}: attribute {name!r} must be (N, 3), got {a.shape}")
    return a


# ---------------------------------------------------------------------------------------------
# Vertex shaders
# ---------------------------------------------------------------------------------------------

def _transform(v, u, program):
    """Object -> eye -> clip; returns (gl_Position, eye position)."""
    mv = _uniform_matrix(u, "model_view", (4, 4), program)
    proj = _uniform_matrix(u, "projection", (4, 4), program)
    p = _attribute(v, "position", program)
    p = homogeneous(p)
    return p @ (proj @ mv).T, (p @ mv.T)[:, :3]


def _uv(v, u, out, program):
    if as_material(u.get("material")).check_uv(v, program):
        out["uv"] = np.asarray(v["uv"], np.float32)
    return out


def unlit_vertex(v, u):
    """Object space to clip space; passes uv on when the material has a texture."""
    clip, _ = _transform(v, u, "unlit")
    return _uv(v, u, {"gl_Position": clip}, "unlit")


def eye_vertex(v, u):
    """Eye-space position and normal for lighting in the fragment shader (phong, toon, gooch).

    The normal goes through the normal matrix, (M⁻¹)ᵀ, not the model-view M: under a
    non-uniform scale M would tilt it off the surface (SPEC.md, Shading).
    """
    clip, eye = _transform(v, u, "this shading program")
    n = _attribute(v, "normal", "this shading program")
    normal_matrix = _uniform_matrix(u, "normal_matrix", (3, 3), "this shading program")
    out = {"gl_Position": clip, "eye_position": eye, "eye_normal": n @ normal_matrix.T}
    return _uv(v, u, out, "this shading program")


def vertex_lighting(v, u):
    """Lighting in the vertex processor (flat, gouraud): the light reflected at each vertex.

    Returns the diffuse light (ambient included) and the specular light for the front side,
    and with the flipped normal for the back side (two-sided lighting, as GL computes both
    and the rasterizer picks by facing). The material's colours multiply them per fragment,
    so a textured base colour still varies across a face (GL's MODULATE with a separate
    specular colour).
    """
    eye = eye_vertex(v, u)
    m = as_material(u.get("material"))
    lights = _lights(u)
    p, n = eye.pop("eye_position"), eye.pop("eye_normal")
    local = _get(u, "local_viewer")
    d, s = lighting(lights, p, n, m.shininess, m.specular_model, local)
    out = {"gl_Position": eye["gl_Position"], "diffuse_light": d, "specular_light": s}
    if _get(u, "two_sided"):
        d, s = lighting(lights, p, -n, m.shininess, m.specular_model, local)
    out["back_diffuse_light"], out["back_specular_light"] = d, s  # one-sided: the front's
    if "uv" in eye:
        out["uv"] = eye["uv"]
    return out


def faceted_vertex(v, u):
    """Eye-space position only: the fragment shader derives the face normal from it."""
    clip, eye = _transform(v, u, "faceted")
    return _uv(v, u, {"gl_Position": clip, "eye_position": eye}, "faceted")


# ---------------------------------------------------------------------------------------------
# Fragment shaders
# ---------------------------------------------------------------------------------------------

def _surface(f, u):
    """Material channels at the fragments: base RGBA, specular RGB, emission RGB."""
    m = as_material(u.get("material"))
    uv = f.get("uv")
    return m, m.sample("base_color", uv), m.sample("specular", uv), m.sample("emission", uv)


def _rgba(rgb, base, n):
    rgba = np.empty((n, 4), np.float32)
    rgba[:, :3] = rgb
    rgba[:, 3] = base[..., 3]
    return rgba


def _facing_normal(f, u, n):
    """Two-sided lighting: a back face is lit on its own side, with the normal flipped."""
    n = normalize(n)
    if _get(u, "two_sided"):
        n = np.where(f.front_facing[:, None], n, -n)
    return n


def unlit_fragment(f, u):
    """The base colour (and emission), no lighting."""
    _, base, _, emission = _surface(f, u)
    rgb = np.broadcast_to(base[..., :3] + emission, (len(f), 3))
    return _rgba(rgb, base, len(f))


def gouraud_fragment(f, u):
    """Interpolated (or, for flat, provoking-vertex) light times the material's colours."""
    _, base, specular, emission = _surface(f, u)
    front = f.front_facing[:, None]
    d = np.where(front, f.diffuse_light, f.back_diffuse_light)
    s = np.where(front, f.specular_light, f.back_specular_light)
    return _rgba(emission + base[..., :3] * d + specular * s, base, len(f))


def faceted_fragment(f, u):
    """Per-fragment lighting with the true face normal, ``normalize(dFdx(p) x dFdy(p))``.

    The eye-space position is interpolated across the triangle, so its screen derivatives lie
    in the triangle's plane and their cross product is the plane's normal, pointing at the
    viewer (window x and y are right-handed with the eye's +z towards the viewer).
    """
    m, base, specular, emission = _surface(f, u)
    p = f.eye_position
    n = normalize(np.cross(dFdx(p), dFdy(p)))
    if not _get(u, "two_sided"):  # one-sided: back faces keep their outward normal
        n = np.where(f.front_facing[:, None], n, -n)
    d, s = lighting(_lights(u), p, n, m.shininess, m.specular_model, _get(u, "local_viewer"))
    return _rgba(emission + base[..., :3] * d + specular * s, base, len(f))


def phong_fragment(f, u):
    """Per-fragment lighting with the interpolated normal, renormalized (Phong shading)."""
    m, base, specular, emission = _surface(f, u)
    n = _facing_normal(f, u, f.eye_normal)
    d, s = lighting(_lights(u), f.eye_position, n, m.shininess, m.specular_model,
                    _get(u, "local_viewer"))
    return _rgba(emission + base[..., :3] * d + specular * s, base, len(f))


def _view(p, u):
    if _get(u, "local_viewer"):
        return normalize(-p)
    return np.broadcast_to(np.array([0.0, 0.0, 1.0], np.float32), p.shape)


def _specular_term(m):
    return blinn_phong if m.specular_model == "blinn_phong" else phong_term


def toon_fragment(f, u):
    """Cel shading: each light's diffuse term quantised into bands, a hard-edged highlight.

    With B = ``toon_bands`` and d = falloff * max(n . l, 0) for a light, the band is
    ``min(floor(d B), B - 1) / (B - 1)``: B levels from 0 (ambient only) to 1 (fully lit). The
    highlight is on (1) where the specular term exceeds ``toon_specular_threshold`` and the
    light is in front of the surface, else off.
    """
    m, base, specular, emission = _surface(f, u)
    p = f.eye_position
    n = _facing_normal(f, u, f.eye_normal)
    v = _view(p, u)
    lights = _lights(u)
    bands = _get(u, "toon_bands")
    threshold = _get(u, "toon_specular_threshold")
    spec_term = _specular_term(m)
    diffuse = np.empty(p.shape, np.float32)
    diffuse[:] = lights.ambient
    highlight = np.zeros(p.shape, np.float32)
    for l, falloff, color in each_light(lights, p):
        n_dot_l = dot(n, l)
        d = falloff * np.maximum(n_dot_l, 0.0)
        band = np.minimum(np.floor(d * bands), bands - 1) / (bands - 1)
        diffuse += band[:, None].astype(np.float32) * color
        on = (n_dot_l > 0) & (falloff * spec_term(n, l, v, m.shininess) > threshold)
        highlight += on[:, None] * color
    return _rgba(emission + base[..., :3] * diffuse + specular * highlight, base, len(f))


def gooch_fragment(f, u):
    """Gooch et al. 1998 warm-to-cool shading, warm towards the light.

    k_cool = k_blue + alpha k_d, k_warm = k_yellow + beta k_d with k_blue = (0, 0, b),
    k_yellow = (y, y, 0), k_d the base colour, and t = (1 + l . n) / 2::

        colour = t k_warm + (1 - t) k_cool  (+ the specular highlight, + emission)

    The paper's printed equation weights k_cool by (1 + l . n) / 2, which would make the lit
    side cool; the paper's figures and most implementations (e.g. Real-Time Rendering, 4th
    ed., §5.1) put the warm tone where l . n = 1, facing the light, and so does parvo.

    Tone shading uses one light, the first non-ambient light (its colour and attenuation are
    ignored, as in the paper); without one, a headlight l = (0, 0, 1). The highlight is the
    material's specular model with that light.
    """
    m, base, specular, emission = _surface(f, u)
    p = f.eye_position
    n = _facing_normal(f, u, f.eye_normal)
    lights = _lights(u)
    key = next(each_light(lights, p), None)
    if key is None:
        l, color = np.broadcast_to(np.float32([0, 0, 1]), p.shape), np.ones(3, np.float32)
    else:
        l, _, color = key
    k_d = base[..., :3]
    b, y = _get(u, "gooch_blue"), _get(u, "gooch_yellow")
    k_cool = np.float32([0.0, 0.0, b]) + _get(u, "gooch_alpha") * k_d
    k_warm = np.float32([y, y, 0.0]) + _get(u, "gooch_beta") * k_d
    n_dot_l = dot(n, l)
    t = ((1.0 + n_dot_l) / 2.0)[:, None]
    rgb = t * k_warm + (1.0 - t) * k_cool
    s = np.where(n_dot_l > 0, _specular_term(m)(n, l, _view(p, u), m.shininess), 0.0)
    return _rgba(emission + rgb + specular * color * s[:, None], base, len(f))


# ---------------------------------------------------------------------------------------------
# The programs
# ---------------------------------------------------------------------------------------------

unlit = ShadingProgram("unlit", unlit_vertex, unlit_fragment, """Unlit: the material's base
colour (plus emission), textured or not. No lighting anywhere in the pipeline.""",
                       compiled=unlit_visible)

flat = ShadingProgram("flat", vertex_lighting, gouraud_fragment, """Flat shading, GL's way:
lighting runs in the vertex processor, at every vertex with its own normal, and the ``flat``
qualifier gives the whole triangle the light of its provoking vertex (the last one, GL's
default): one colour per face. The face's colour is therefore that of its last vertex, not of
its plane; :data:`faceted` lights each face with its true plane normal instead. Textured
material channels still vary across the face (they multiply the flat light per fragment).""",
                      qualifiers={name: "flat" for name in LIGHT_VARYINGS},
                      compiled=gouraud_visible)

faceted = ShadingProgram("faceted", faceted_vertex, faceted_fragment, """Faceted shading:
lighting runs in the fragment processor with the geometric face normal,
``normalize(dFdx(p) x dFdy(p))`` of the interpolated eye position, so every face is lit as the
flat polygon it is, whatever the mesh's vertex normals (it needs none). With directional
lights and no highlight that is one colour per face; point lights and highlights still vary
across it, since l and v do.""", compiled=faceted_visible)

gouraud = ShadingProgram("gouraud", vertex_lighting, gouraud_fragment, """Gouraud shading:
lighting runs in the vertex processor (the lecture's Gouraud), and the light reflected at the
vertices is interpolated across the triangle. Cheap, smooth, but a highlight that falls
between vertices is missed or smeared.""", compiled=gouraud_visible)

phong = ShadingProgram("phong", eye_vertex, phong_fragment, """Phong shading: the vertex
processor only transforms (position to eye space, normal by the normal matrix); the normal is
interpolated and renormalized, and lighting runs in the fragment processor (the lecture's
Phong), so highlights inside large triangles appear where they should.""",
                      compiled=phong_visible)

toon = ShadingProgram("toon", eye_vertex, toon_fragment, """Toon (cel) shading: lighting in
the fragment processor, each light's diffuse term quantised into ``toon_bands`` flat bands and
a hard-edged highlight above ``toon_specular_threshold``. Add outlines with
:func:`parvo.shading.draw_outlines`.""", compiled=toon_visible)

gooch = ShadingProgram("gooch", eye_vertex, gooch_fragment, """Gooch warm/cool shading (Gooch,
Gooch, Shirley and Cohen 1998): lighting in the fragment processor; surfaces facing the key
light take a warm (yellow) tone, those facing away a cool (blue) one, so shape reads without
black shadows. See :func:`gooch_fragment` for the formula and its convention.""",
                      compiled=gooch_visible)

#: The built-in programs by name.
PROGRAMS = {p.name: p for p in (unlit, flat, faceted, gouraud, phong, toon, gooch)}


def program(name):
    """A built-in program by name ("unlit", "flat", "faceted", "gouraud", "phong", "toon",
    "gooch")."""
    if name not in PROGRAMS:
        raise StateError(f"unknown shading program {name!r}; accepted: {', '.join(PROGRAMS)}")
    return PROGRAMS[name]
