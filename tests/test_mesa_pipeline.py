"""Conformance of the core pipeline with Mesa: parvo against llvmpipe, with softpipe's distance
from llvmpipe as the tolerance (see ``conformance.py``).

Each case is a list of draws given in clip coordinates, so parvo and Mesa get the same
numbers: parvo through ``parvo.draw`` with a pass-through vertex shader and a NumPy fragment
shader, Mesa through ``parvo.mesa.render_both`` with the same fragment shader in GLSL. Cases
whose image is fully determined by GL's rules (constant colours: the fill rule, flat shading,
culling, depth functions) must also equal llvmpipe's image exactly.

Things to know when adding cases:

- Not here: ``noperspective`` varyings on clipped triangles. Mesa 22's draw module clips them
  wrongly, so parvo's clipped noperspective interpolation is tested analytically instead.
- llvmpipe (Mesa 22) has no guard band: it clips triangles that cross the viewport's sides and
  snaps the new vertices to 1/256 pixel, which moves those edges by up to 1/512 pixel. parvo
  rasterizes the unclipped edge, so pixel centres within ~0.002 pixel of such an edge may
  differ. Exact cases keep their triangles inside the viewport (or exactly on its border).
- Clear colours and the colours of draws under a blend are 8-bit exact (k / 255): parvo keeps
  floats and rounds once at readback, Mesa stores RGBA8, and values near a tie (0.3 * 255 =
  76.50000304) round differently.
- Softpipe draws nothing with a fragment shader that reads gl_PrimitiveID, so the one case
  using it only has llvmpipe as a reference.
"""

from dataclasses import dataclass, field

import numpy as np
import pytest
from conformance import (assert_as_close_as_softpipe, assert_equal_to_llvmpipe, compare,
                         require_mesa)

import parvo
from parvo import transforms as T
from parvo.scene import plane, uv_sphere


@pytest.fixture(scope="module")
def gl():
    return require_mesa()


# --- running a case with parvo and with Mesa ------------------------------------------------


@dataclass
class Draw:
    """One draw call: clip positions (N, 4), the fragment shader twice, varyings and state."""

    positions: np.ndarray
    shader: "Shader"
    varyings: dict = field(default_factory=dict)  # name -> (array (N, k), qualifier)
    indices: np.ndarray | None = None
    uniforms: dict = field(default_factory=dict)
    # depth_test, depth_mask, cull_face, front_face, color_mask and blend (a dict of
    # parvo.Blend's fields, which parvo.mesa accepts too), as keyword arguments of both.
    state: dict = field(default_factory=dict)


@dataclass
class Case:
    width: int
    height: int
    draws: list
    clear_color: tuple = (0.0, 0.0, 0.0, 0.0)
    clear_depth: float = 1.0
    exact: bool = False  # the image is determined exactly: parvo must equal llvmpipe


@dataclass(frozen=True)
class Shader:
    """A fragment shader as GLSL (after the varyings' declarations) and as NumPy."""

    glsl: str
    numpy: object  # (fragments, uniforms) -> (F, 4)


def _f32(a):
    return np.ascontiguousarray(a, np.float32)


def render_parvo(case):
    fb = parvo.Framebuffer(case.width, case.height)
    fb.clear(color=case.clear_color, depth=case.clear_depth)
    for d in case.draws:
        names = list(d.varyings)

        def vertex(v, u, names=names):
            return {"gl_Position": v.position, **{n: v[n] for n in names}}

        program = parvo.Program(vertex, d.shader.numpy,
                                qualifiers={n: q for n, (_, q) in d.varyings.items()})
        attributes = {"position": _f32(d.positions),
                      **{n: _f32(a) for n, (a, _) in d.varyings.items()}}
        parvo.draw(fb, program, attributes, d.indices, d.uniforms, **d.state)
    return fb.to_array()


def render_mesa(gl, case):
    draws = [dict(positions=_f32(d.positions), fragment_glsl=d.shader.glsl,
                  varyings={n: (_f32(a), q) for n, (a, q) in d.varyings.items()},
                  indices=d.indices, uniforms=d.uniforms, **d.state) for d in case.draws]
    res = gl.render_both(case.width, case.height, fragment_glsl=draws[0]["fragment_glsl"],
                         clear_color=case.clear_color, clear_depth=case.clear_depth, draws=draws)
    return res["llvmpipe"]["color"], res["softpipe"]["color"]


def check(gl, case, name):
    agreement = compare(render_parvo(case), *render_mesa(gl, case))
    assert_as_close_as_softpipe(agreement, name)
    if case.exact:
        assert_equal_to_llvmpipe(agreement, name)
    return agreement


# --- geometry helpers ------------------------------------------------------------------------


def to_clip(xy, size, w=None, z=0.0):
    """Clip coordinates (N, 4) whose window position (full viewport of ``size``) is ``xy``."""
    xy = np.asarray(xy, np.float64).reshape(-1, 2)
    w = np.ones(len(xy)) if w is None else np.broadcast_to(np.asarray(w, np.float64), len(xy))
    z = np.broadcast_to(np.asarray(z, np.float64), len(xy))
    ndc = xy / np.asarray(size, np.float64) * 2.0 - 1.0
    return _f32(np.stack([ndc[:, 0] * w, ndc[:, 1] * w, z * w, w], axis=1))


def quad_clip(x0, x1, y0, y1, z0=0.0, z1=None):
    """Two counter-clockwise triangles over the NDC rectangle; depth z0 at x0 and z1 at x1."""
    z1 = z0 if z1 is None else z1
    return np.array([[x0, y0, z0, 1], [x1, y0, z1, 1], [x1, y1, z1, 1],
                     [x0, y0, z0, 1], [x1, y1, z1, 1], [x0, y1, z0, 1]], np.float32)


def flat_colours(n, rng):
    """n RGBA colours with 8-bit-exact channels (k / 255), alpha 1."""
    c = rng.integers(0, 256, (n, 4)) / 255.0
    c[:, 3] = 1.0
    return _f32(c)


def mesh_clip(mesh, mvp, model=None):
    """A mesh's clip positions under ``mvp`` (its positions moved by ``model`` first)."""
    p = mesh.positions if model is None else T.transform_points(model, mesh.positions)[:, :3]
    return T.transform_points(mvp, p)


# --- shaders ---------------------------------------------------------------------------------


def _ones(f):
    return np.ones(len(f), np.float32)


VARYING = Shader(
    "out vec4 frag_color;\nvoid main() { frag_color = color; }\n",
    lambda f, u: f.color,
)

CONSTANT = Shader(
    "out vec4 frag_color;\nuniform vec4 c;\nvoid main() { frag_color = c; }\n",
    lambda f, u: np.broadcast_to(np.asarray(u.c, np.float32), (len(f), 4)),
)

# Smooth, noperspective and flat side by side: red from the first, green the second, blue the
# third.
MIXED = Shader(
    "out vec4 frag_color;\n"
    "void main() { frag_color = vec4(cs.r, cn.g, cf.b, 1.0); }\n",
    lambda f, u: np.stack([f.cs[:, 0], f.cn[:, 1], f.cf[:, 2], _ones(f)], axis=1),
)


def _checker_numpy(f, u):
    s = f.uv * np.float32(u.n)
    fl = np.floor(s)
    c = np.mod(fl[:, 0] + fl[:, 1], np.float32(2.0))
    return np.stack([np.float32(0.15) + np.float32(0.7) * c, s[:, 0] - fl[:, 0],
                     s[:, 1] - fl[:, 1], _ones(f)], axis=1)


# A checkerboard computed from a smooth uv: edges and the fract ramps show where each
# implementation puts (u, v), so this checks perspective-correct interpolation.
CHECKER = Shader(
    "out vec4 frag_color;\nuniform float n;\n"
    "void main() {\n"
    "    vec2 s = uv * n;\n"
    "    vec2 fl = floor(s);\n"
    "    float c = mod(fl.x + fl.y, 2.0);\n"
    "    frag_color = vec4(0.15 + 0.7 * c, s.x - fl.x, s.y - fl.y, 1.0);\n"
    "}\n",
    _checker_numpy,
)


def _depth_checker_numpy(f, u):
    rgba = _checker_numpy(f, u)
    rgba[:, 0] = f.frag_coord[:, 2]
    return rgba


# Window depth (gl_FragCoord.z) in red, the checker's ramps in green and blue.
DEPTH_CHECKER = Shader(
    CHECKER.glsl.replace("0.15 + 0.7 * c", "gl_FragCoord.z + 0.0 * c"),
    _depth_checker_numpy,
)

NORMAL = Shader(
    "out vec4 frag_color;\nvoid main() { frag_color = vec4(normal * 0.5 + 0.5, 1.0); }\n",
    lambda f, u: np.concatenate([f.normal * np.float32(0.5) + np.float32(0.5),
                                 _ones(f)[:, None]], axis=1),
)


def _primitive_numpy(f, u):
    pid = f.primitive_id.astype(np.int64)
    r = ((pid * 37 + 11) % 256) / np.float32(255.0)
    g = ((pid * 91 + 50) % 256) / np.float32(255.0)
    return np.stack([r, g, _ones(f), _ones(f)], axis=1).astype(np.float32)


# A colour per triangle from gl_PrimitiveID (8-bit exact). Softpipe (Mesa 22) draws nothing
# with this shader, so its distance is no tolerance here; the case is exact against llvmpipe.
PRIMITIVE = Shader(
    "out vec4 frag_color;\n"
    "void main() {\n"
    "    float r = float((gl_PrimitiveID * 37 + 11) % 256) / 255.0;\n"
    "    float g = float((gl_PrimitiveID * 91 + 50) % 256) / 255.0;\n"
    "    frag_color = vec4(r, g, 1.0, 1.0);\n"
    "}\n",
    _primitive_numpy,
)


def _facing_numpy(f, u):
    rgba = f.color.copy()
    rgba[:, 2] = np.where(f.front_facing, np.float32(1.0), np.float32(64.0 / 255.0))
    return rgba


# A (flat) colour per triangle with gl_FrontFacing in blue.
FACING = Shader(
    "out vec4 frag_color;\n"
    "void main() { frag_color = vec4(color.rg, gl_FrontFacing ? 1.0 : 64.0 / 255.0, color.a); }\n",
    _facing_numpy,
)


def per_triangle(xy_or_pos, tris, rng):
    """Unshared vertices for each triangle, with one 8-bit-exact flat colour per triangle."""
    v = np.asarray(xy_or_pos)[np.asarray(tris).reshape(-1)]
    col = np.repeat(flat_colours(len(tris), rng), 3, axis=0)
    return v, {"color": (col, "flat")}


# For additive coverage counts: each fragment adds 85/255, so 0, 1, 2, 3 layers read as
# 0, 85, 170, 255 exactly.
COUNT = 85.0 / 255.0
ADDITIVE = dict(src="one", dst="one")


# --- interpolation ---------------------------------------------------------------------------


TRI_XY = np.array([[7.3, 5.1], [89.6, 21.7], [30.2, 90.4]])  # window coordinates, 96x96
TRI_RGBA = np.array([[1.0, 0.1, 0.0, 1.0], [0.0, 0.9, 0.2, 0.6], [0.1, 0.0, 1.0, 0.3]])
TRI_W = np.array([0.6, 1.7, 3.1])


def interpolation_case(qualifier, w):
    pos = to_clip(TRI_XY, (96, 96), w=w, z=np.array([-0.3, 0.2, 0.5]))
    return Case(96, 96, [Draw(pos, VARYING, {"color": (TRI_RGBA, qualifier)})])


def flat_case():
    # A strip of triangles sharing vertices: each takes the colour of its last vertex.
    rng = np.random.default_rng(3)
    n = 10
    xs = np.linspace(2.3, 61.7, n)
    xy = np.stack([xs, np.where(np.arange(n) % 2 == 0, 6.2, 57.9)], axis=1)
    xy += rng.uniform(-1.5, 1.5, xy.shape)
    idx = np.array([[i, i + 1, i + 2] if i % 2 == 0 else [i + 1, i, i + 2]
                    for i in range(n - 2)], np.int32)
    col = flat_colours(n, rng)
    pos = to_clip(xy, (64, 64), w=rng.uniform(0.5, 2.0, n))
    return Case(64, 64, [Draw(pos, VARYING, {"color": (col, "flat")}, indices=idx)], exact=True)


def mixed_case():
    pos = to_clip(TRI_XY, (96, 96), w=TRI_W)
    rng = np.random.default_rng(4)
    col = {"cs": (TRI_RGBA, "smooth"), "cn": (TRI_RGBA[::-1].copy(), "noperspective"),
           "cf": (flat_colours(3, rng), "flat")}
    return Case(96, 96, [Draw(pos, MIXED, col)])


# --- perspective: a checkerboard floor ---------------------------------------------------------


def floor_case(divisions):
    # A floor 8 x 8 at y = -1, 1.5 to 9.5 units in front of the eye: wholly inside the view
    # volume in depth (its sides stick out of the view, inside the guard band), so nothing is
    # clipped and the checker's edges and ramps show perspective-correct interpolation.
    mesh = plane(size=8.0, divisions=divisions)
    model = T.translate(0.0, -1.0, -5.0)
    mvp = T.perspective(60.0, 1.0, 0.5, 50.0) @ T.look_at((0, 0.6, 0.5), (0, -1, -6), (0, 1, 0))
    pos = mesh_clip(mesh, mvp, model)
    assert (pos[:, 3] > 0.5).all() and (np.abs(pos[:, 2]) < pos[:, 3]).all()
    draw = Draw(pos, CHECKER, {"uv": (mesh.uvs, "smooth")}, indices=mesh.indices,
                uniforms={"n": 8.0})
    return Case(96, 96, [draw], clear_color=(0.0, 0.0, 0.2, 1.0))


# --- a sphere mesh: depth test and culling -------------------------------------------------


def spheres_case(depth_test, cull_face, clear_depth=1.0):
    # Two interpenetrating spheres in one draw, shaded by their (interpolated) normals.
    mesh = uv_sphere(24, 12)
    mvp = T.perspective(45.0, 1.0, 1.0, 10.0) @ T.look_at((0.3, 0.8, 4.0), (0, 0, 0), (0, 1, 0))
    a = T.translate(-0.45, 0.0, 0.0) @ T.rotate(30.0, (1, 0, 0))
    b = T.translate(0.6, 0.2, -0.4) @ T.rotate(-50.0, (0, 0, 1)) @ T.scale(0.8)
    pos = np.concatenate([mesh_clip(mesh, mvp, a), mesh_clip(mesh, mvp, b)])
    normals = np.concatenate([mesh.normals, mesh.normals])
    idx = np.concatenate([mesh.indices, mesh.indices + len(mesh.positions)])
    draw = Draw(pos, NORMAL, {"normal": (normals, "smooth")}, indices=idx,
                state=dict(depth_test=depth_test, cull_face=cull_face))
    return Case(96, 96, [draw], clear_color=(0.0, 0.0, 0.0, 1.0), clear_depth=clear_depth)


# --- clipping ------------------------------------------------------------------------------


def ground_case():
    # A 200 x 200 ground plane 1 below the eye, reaching far behind it: vertices with w < 0,
    # triangles through the near plane and w = 0.
    mesh = plane(size=200.0, divisions=4)
    model = T.translate(0.0, -1.0, 0.0)
    mvp = T.perspective(70.0, 1.0, 0.1, 1000.0) @ T.look_at((0, 0, 0), (0, -0.4, -1), (0, 1, 0))
    pos = mesh_clip(mesh, mvp, model)
    assert (pos[:, 3] < 0).any() and (pos[:, 3] > 0).any()
    draw = Draw(pos, CHECKER, {"uv": (mesh.uvs, "smooth")}, indices=mesh.indices,
                uniforms={"n": 50.0}, state=dict(depth_test="less"))
    return Case(96, 96, [draw], clear_color=(77 / 255, 128 / 255, 179 / 255, 1.0))


def far_plane_case():
    # A floor reaching 200 units away under a far plane at 30, coloured by window depth.
    mesh = plane(size=40.0, divisions=3)
    model = T.translate(0.0, -1.0, -100.0) @ T.scale(1.0, 1.0, 5.0)
    mvp = T.perspective(60.0, 1.0, 1.0, 30.0) @ T.look_at((0, 1, 0), (0, -1, -8), (0, 1, 0))
    pos = mesh_clip(mesh, mvp, model)
    assert (pos[:, 2] > pos[:, 3]).any()
    draw = Draw(pos, DEPTH_CHECKER, {"uv": (mesh.uvs, "smooth")}, indices=mesh.indices,
                uniforms={"n": 20.0}, state=dict(depth_test="lequal"))
    return Case(96, 96, [draw], clear_color=(0.0, 0.0, 0.0, 1.0))


def near_wall_case():
    # Triangles in eye space with a vertex behind the eye, through a perspective matrix: they
    # cross the near plane and w = 0; smooth and flat colours.
    eye = np.array([[-1.0, -1.0, -3.0], [1.2, -0.6, -2.5], [0.2, 0.9, 1.5],
                    [-2.0, 0.8, 0.5], [1.5, 1.2, -4.0], [0.5, -1.5, 2.0]])
    pos = T.transform_points(T.perspective(60.0, 1.0, 0.5, 20.0), eye)
    col = np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1],
                    [1, 1, 0, 1], [0, 1, 1, 1], [1, 0, 1, 1]], np.float32)
    return Case(64, 64, [Draw(pos, VARYING, {"color": (col, "smooth")},
                              indices=np.array([[0, 1, 2], [3, 4, 5]]),
                              state=dict(depth_test="less"))])


def giant_case():
    # Triangles thousands of viewport widths across (beyond parvo's guard band, so they are
    # clipped), drawn in order without depth test: one covering the screen, one with a vertex
    # on screen and two far outside it, one over the top half with w != 1 at its vertices.
    # uv grows by 2 per NDC unit, so the checker and its ramps show the interpolated values
    # across the screen. (Far larger triangles with such a gradient lose float32 precision in
    # every implementation: uv at the vertices is then too large for the values on screen.)
    ndc = [np.array([[-3000.0, -2000.0], [4000.0, -1500.0], [100.0, 5000.0]]),
           np.array([[0.3, -0.4], [5000.0, -800.0], [4000.0, 3000.0]]),
           np.array([[-4000.0, 0.0], [4000.0, 0.0], [0.0, 4000.0]])]
    ws = [np.ones(3), np.ones(3), np.array([0.7, 2.5, 1.6])]
    draws = []
    for i, (xy, w) in enumerate(zip(ndc, ws)):
        pos = _f32(np.c_[xy * w[:, None], np.full(3, 0.1 * i) * w, w])
        uv = xy * 2.0 + [0.37 * i, 0.21 * i]
        draws.append(Draw(pos, CHECKER, {"uv": (uv, "smooth")}, uniforms={"n": 1.0}))
    return Case(64, 64, draws, clear_color=(0.0, 0.0, 0.0, 1.0))


# --- fill rule -----------------------------------------------------------------------------


def grid_mesh():
    # Quads with corners on pixel centres (uneven sizes), each split along a diagonal that
    # alternates in direction: edges through pixel centres horizontally, vertically and at
    # several slopes.
    xs = np.array([0.5, 6.5, 15.5, 18.5, 30.5, 37.5, 49.5, 52.5, 63.5])
    ys = np.array([0.5, 4.5, 12.5, 21.5, 24.5, 36.5, 45.5, 55.5, 63.5])
    gx, gy = np.meshgrid(xs, ys)
    xy = np.stack([gx, gy], -1).reshape(-1, 2)
    k = len(xs)
    tris = []
    for j in range(len(ys) - 1):
        for i in range(k - 1):
            a, b, c, d = j * k + i, j * k + i + 1, (j + 1) * k + i + 1, (j + 1) * k + i
            tris += [[a, b, c], [a, c, d]] if (i + j) % 2 == 0 else [[a, b, d], [b, c, d]]
    return xy, np.array(tris, np.int32)


def fan_mesh(spokes=72, radius=30.0):
    # Thin triangles around the pixel centre (32.5, 32.5), outer vertices on pixel centres.
    a = np.arange(spokes) * 2 * np.pi / spokes
    outer = np.round(np.stack([np.cos(a), np.sin(a)], 1) * radius) + 32.5
    xy = np.concatenate([[[32.5, 32.5]], outer])
    tris = np.array([[0, 1 + i, 1 + (i + 1) % spokes] for i in range(spokes)], np.int32)
    return xy, tris


def fill_case(mesh, mode):
    xy, tris = mesh()
    if mode == "colour":  # a flat colour per triangle: which triangle owns each centre
        v, vary = per_triangle(xy, tris, np.random.default_rng(5))
        draw = Draw(to_clip(v, (64, 64)), FACING, vary)
    elif mode == "primitive-id":
        draw = Draw(to_clip(xy, (64, 64)), PRIMITIVE, indices=tris)
    else:  # coverage count: gaps stay 0, overlaps show 170
        draw = Draw(to_clip(xy, (64, 64)), CONSTANT, indices=tris,
                    uniforms={"c": (COUNT, COUNT, COUNT, COUNT)}, state=dict(blend=ADDITIVE))
    return Case(64, 64, [draw], exact=True)


# --- depth functions -------------------------------------------------------------------------


def depth_case(func, depth_mask):
    # 1 ("always"): a slope A over the screen, z from -0.6 on the left to 0.6 on the right, red.
    # 2 (func, depth_mask), in this order: A's lower-right triangle again (blue: equal depths),
    #    z = 0 over the left three quarters (green: nearer than A on the right, farther on the
    #    left) and z = 0.8 over the top left quarter (grey: behind everything).
    # 3 ("less"): z = 0.1 over the top half (white): shows where draw 2 wrote depth.
    # No two surfaces are within depth precision at a pixel centre unless they are the same
    # triangle, so the image is exact.
    a = quad_clip(-1, 1, -1, 1, -0.6, 0.6)
    second = np.concatenate([a[:3], quad_clip(-1, 0.5, -1, 1, 0.0), quad_clip(-1, 0, 0, 1, 0.8)])
    colour = np.repeat(_f32([[0, 0, 1, 1], [0, 1, 0, 1], [0, 1, 0, 1],
                             [0.4, 0.4, 0.4, 1], [0.4, 0.4, 0.4, 1]]), 3, axis=0)
    white = np.ones((6, 4), np.float32)
    draws = [
        Draw(a, CONSTANT, uniforms={"c": (1.0, 0.0, 0.0, 1.0)}, state=dict(depth_test="always")),
        Draw(second, VARYING, {"color": (colour, "flat")},
             state=dict(depth_test=func, depth_mask=depth_mask)),
        Draw(quad_clip(-1, 1, 0, 1, 0.1), VARYING, {"color": (white, "flat")},
             state=dict(depth_test="less")),
    ]
    return Case(64, 64, draws, clear_color=(0.0, 0.0, 0.0, 1.0), exact=True)


# --- culling -------------------------------------------------------------------------------


def cull_case(cull_face, front_face):
    # A 4 x 4 grid of triangles at arbitrary sub-pixel positions (one per 16 x 16 cell),
    # alternately counter-clockwise and clockwise, with w != 1; a flat colour per triangle and
    # gl_FrontFacing in blue.
    rng = np.random.default_rng(7)
    corner = np.array([[0.5, 0.5], [12.5, 1.0], [3.0, 12.5]])
    tris = []
    for j in range(4):
        for i in range(4):
            p = corner + rng.uniform(0.0, 3.0, (3, 2)) + [16 * i, 16 * j]
            e1, e2 = p[1] - p[0], p[2] - p[0]
            if (e1[0] * e2[1] - e1[1] * e2[0] > 0) != ((i + j) % 2 == 0):
                p = p[[0, 2, 1]]
            tris.append(p)
    xy, vary = per_triangle(np.concatenate(tris), np.arange(48).reshape(16, 3), rng)
    pos = to_clip(xy, (64, 64), w=rng.uniform(0.5, 2.0, 48))
    state = dict(cull_face=cull_face, front_face=front_face)
    return Case(64, 64, [Draw(pos, FACING, vary, state=state)], clear_color=(0.0, 0.0, 0.0, 1.0),
                exact=True)


# --- blending ------------------------------------------------------------------------------


def _background():
    # An opaque first draw with 8-bit-exact colours and alphas, so that Mesa's RGBA8 buffer and
    # parvo's float buffer hold the same destination values for the blended draw.
    col = _f32([[51, 102, 153, 204], [230, 30, 90, 64], [0, 0, 0, 0], [255, 255, 255, 255]])
    col = np.repeat(col / 255.0, 3, axis=0)
    pos = np.concatenate([quad_clip(-1, 0, -1, 1), quad_clip(0, 1, -1, 1)])
    return Draw(pos, VARYING, {"color": (col, "flat")})


def _overlapping(seed, n=5, smooth=True):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-8.0, 72.0, (3 * n, 2))
    col = rng.uniform(0.0, 1.0, (3 * n, 4))
    col[:, 3] = rng.uniform(0.15, 0.9, 3 * n)
    if not smooth:
        col = np.repeat(np.round(col[2::3] * 255) / 255, 3, axis=0)
    return to_clip(xy, (64, 64)), {"color": (_f32(col), "smooth" if smooth else "flat")}


def blend_case(blend, smooth=True, color_mask=(True, True, True, True), seed=11,
               background=True, reverse=False):
    pos, vary = _overlapping(seed, smooth=smooth)
    if reverse:  # the same triangles in the opposite order
        pos = pos.reshape(-1, 3, 4)[::-1].reshape(-1, 4)
        vary = {k: (a.reshape(-1, 3, 4)[::-1].reshape(-1, 4), q) for k, (a, q) in vary.items()}
    draw = Draw(pos, VARYING, vary, state=dict(blend=blend, color_mask=color_mask))
    draws = [_background(), draw] if background else [draw]
    return Case(64, 64, draws, clear_color=(0.2, 0.4, 0.6, 0.8))


OVER = dict(src="src_alpha", dst="one_minus_src_alpha")
BLENDS = {
    "alpha-flat-order": dict(blend=OVER, smooth=False, background=False),
    "alpha-flat-order-reversed": dict(blend=OVER, smooth=False, background=False, reverse=True),
    "alpha-smooth": dict(blend=OVER),
    "alpha-separate": dict(blend=dict(src="src_alpha", dst="one_minus_src_alpha",
                                      src_alpha="one", dst_alpha="one_minus_src_alpha")),
    "premultiplied": dict(blend=dict(src="one", dst="one_minus_src_alpha")),
    "additive": dict(blend=ADDITIVE),
    "additive-flat": dict(blend=ADDITIVE, smooth=False, background=False),
    "constant-color": dict(blend=dict(src="constant_color", dst="one_minus_constant_color",
                                      color=(0.2, 0.5, 0.8, 0.4))),
    "constant-alpha": dict(blend=dict(src="constant_alpha", dst="one_minus_constant_alpha",
                                      color=(0.9, 0.1, 0.3, 0.35))),
    "dst-color-multiply": dict(blend=dict(src="dst_color", dst="zero")),
    "dst-alpha": dict(blend=dict(src="dst_alpha", dst="one_minus_dst_alpha")),
    "one-minus-dst-src-color": dict(blend=dict(src="one_minus_dst_color",
                                               dst="one_minus_src_color")),
    "src-alpha-saturate": dict(blend=dict(src="src_alpha_saturate", dst="one")),
    "subtract": dict(blend=dict(src="one", dst="src_alpha", equation="func_subtract")),
    "reverse-subtract": dict(blend=dict(src="src_alpha", dst="one",
                                        equation="func_reverse_subtract")),
    "min": dict(blend=dict(src="one", dst="one", equation="min")),
    "max": dict(blend=dict(src="one", dst="one", equation="max")),
    "min-rgb-add-alpha": dict(blend=dict(src="one", dst="one", equation="min",
                                         equation_alpha="func_add")),
    "colour-mask-rb": dict(blend=None, color_mask=(True, False, True, False)),
    "colour-mask-alpha-blend": dict(blend=OVER, color_mask=(False, True, True, True)),
}


# --- the cases -------------------------------------------------------------------------------


CASES = {
    "smooth-w1": lambda: interpolation_case("smooth", None),
    "smooth-perspective": lambda: interpolation_case("smooth", TRI_W),
    "noperspective": lambda: interpolation_case("noperspective", TRI_W),
    "flat-last-vertex": flat_case,
    "mixed-qualifiers": mixed_case,
    "checker-floor-2-triangles": lambda: floor_case(1),
    "checker-floor-6x6": lambda: floor_case(6),
    "spheres-less-cull-back": lambda: spheres_case("less", "back"),
    "spheres-less-no-cull": lambda: spheres_case("less", None),
    "spheres-greater-cull-front": lambda: spheres_case("greater", "front", clear_depth=0.0),
    "clip-ground-behind-eye": ground_case,
    "clip-far-plane": far_plane_case,
    "clip-near-and-w0": near_wall_case,
    "clip-giant-triangles": giant_case,
    "fill-grid-colour": lambda: fill_case(grid_mesh, "colour"),
    "fill-grid-coverage": lambda: fill_case(grid_mesh, "count"),
    "fill-grid-primitive-id": lambda: fill_case(grid_mesh, "primitive-id"),
    "fill-fan-colour": lambda: fill_case(fan_mesh, "colour"),
    "fill-fan-coverage": lambda: fill_case(fan_mesh, "count"),
    **{f"depth-{func}{'' if mask else '-nomask'}": (lambda func=func, mask=mask:
                                                  depth_case(func, mask))
       for mask in (True, False) for func in ("never", "less", "equal", "lequal", "greater",
                                              "notequal", "gequal", "always")},
    **{f"cull-{cull or 'none'}-{front}": (lambda cull=cull, front=front: cull_case(cull, front))
       for front in ("ccw", "cw") for cull in (None, "back", "front", "front_and_back")},
    **{f"blend-{name}": (lambda kw=kw: blend_case(**kw)) for name, kw in BLENDS.items()},
}


@pytest.mark.parametrize("name", list(CASES))
def test_as_close_to_llvmpipe_as_softpipe(gl, name):
    check(gl, CASES[name](), name)


def test_fill_rule_cases_cover_each_pixel_once():
    # The coverage cases mean what they say: parvo's own count is 0 or 1 layer everywhere
    # (no Mesa needed), and the fill rule cases do put edges on pixel centres.
    for mesh in (grid_mesh, fan_mesh):
        img = render_parvo(fill_case(mesh, "count"))
        assert set(np.unique(img[..., 0])) <= {0, 85}, mesh.__name__
        xy, _ = mesh()
        assert np.all(np.mod(xy, 1.0) == 0.5)
    img = render_parvo(fill_case(grid_mesh, "count"))
    assert (img[1:-1, 1:-1, 0] == 85).all()  # the grid covers [0.5, 63.5]^2 without gaps
