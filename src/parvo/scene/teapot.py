"""The Utah teapot: Martin Newell's 32 bicubic Bézier patches, tessellated.

Newell measured the teapot in 1975 and described it with 32 bicubic Bézier patches over 306
control points (Crow, "The Origins of the Teapot", IEEE CG&A 7(1), 1987). The data is in the
public domain; the tables below are the well-known data set, as distributed in the "teaset"
files, in Newell's z-up coordinates. It has the bottom (4 patches) that GLUT's teapot leaves
out, and the body is a closed surface except for the thin ring between the lid (radius 1.3)
and the inside of the rim (radius 1.4), both at the height 2.4 of the pot's opening: there
one can look into the pot, as into a real one. The handle and spout are open tubes whose ends
lie inside the body.

:func:`teapot` turns the data y up (Newell's z becomes y, his y becomes -z, so the spout points
to +x and the handle to -x), keeps his units (the pot stands on y = 0 and is 3.15 high, 6.525
wide from handle to spout) and evaluates each patch on a grid, with exact normals from the
patch's derivatives, ``n = dP/du x dP/dv``.

With u along each patch's rows and v along its columns, that normal points out of the pot for
all 32 patches as published. The parameters of the patches of the body, rim and lid are turned
half a turn (u -> 1 - u, v -> 1 - v, which keeps the normal), so that on every patch of the
pot's surface of revolution u runs counter-clockwise seen from above and v up along the profile
(bottom: from the centre out), as on parvo's other primitives; the handle's and spout's run
around the tube and along it, from where it leaves the body.

Two patches meet the y axis in a point: the bottom and the top of the knob on the lid, where a
row of control points coincides and dP/du vanishes. The normal there is the limit of the cross
product towards the pole: with ``dP/du ≈ (v - v0) d²P/dudv`` near the pole row ``v0``, it is
``±(d²P/dudv × dP/dv)``, the sign that of ``v - v0``.
"""

import numpy as np

from ..errors import ShapeError
from .mesh import Mesh

__all__ = ["teapot", "teapot_patches", "TEAPOT_PARTS"]

# ---------------------------------------------------------------------------------------------
# The data
# ---------------------------------------------------------------------------------------------

# Control point k: "k: x y z   x y z ..." lists four points per line from point k, z up.
_POINTS = """
  0: 1.4 0.0 2.4   1.4 -0.784 2.4   0.784 -1.4 2.4   0.0 -1.4 2.4
  4: 1.3375 0.0 2.53125   1.3375 -0.749 2.53125   0.749 -1.3375 2.53125   0.0 -1.3375 2.53125
  8: 1.4375 0.0 2.53125   1.4375 -0.805 2.53125   0.805 -1.4375 2.53125   0.0 -1.4375 2.53125
 12: 1.5 0.0 2.4   1.5 -0.84 2.4   0.84 -1.5 2.4   0.0 -1.5 2.4
 16: -0.784 -1.4 2.4   -1.4 -0.784 2.4   -1.4 0.0 2.4   -0.749 -1.3375 2.53125
 20: -1.3375 -0.749 2.53125   -1.3375 0.0 2.53125   -0.805 -1.4375 2.53125   -1.4375 -0.805 2.53125
 24: -1.4375 0.0 2.53125   -0.84 -1.5 2.4   -1.5 -0.84 2.4   -1.5 0.0 2.4
 28: -1.4 0.784 2.4   -0.784 1.4 2.4   0.0 1.4 2.4   -1.3375 0.749 2.53125
 32: -0.749 1.3375 2.53125   0.0 1.3375 2.53125   -1.4375 0.805 2.53125   -0.805 1.4375 2.53125
 36: 0.0 1.4375 2.53125   -1.5 0.84 2.4   -0.84 1.5 2.4   0.0 1.5 2.4
 40: 0.784 1.4 2.4   1.4 0.784 2.4   0.749 1.3375 2.53125   1.3375 0.749 2.53125
 44: 0.805 1.4375 2.53125   1.4375 0.805 2.53125   0.84 1.5 2.4   1.5 0.84 2.4
 48: 1.75 0.0 1.875   1.75 -0.98 1.875   0.98 -1.75 1.875   0.0 -1.75 1.875
 52: 2.0 0.0 1.35   2.0 -1.12 1.35   1.12 -2.0 1.35   0.0 -2.0 1.35
 56: 2.0 0.0 0.9   2.0 -1.12 0.9   1.12 -2.0 0.9   0.0 -2.0 0.9
 60: -0.98 -1.75 1.875   -1.75 -0.98 1.875   -1.75 0.0 1.875   -1.12 -2.0 1.35
 64: -2.0 -1.12 1.35   -2.0 0.0 1.35   -1.12 -2.0 0.9   -2.0 -1.12 0.9
 68: -2.0 0.0 0.9   -1.75 0.98 1.875   -0.98 1.75 1.875   0.0 1.75 1.875
 72: -2.0 1.12 1.35   -1.12 2.0 1.35   0.0 2.0 1.35   -2.0 1.12 0.9
 76: -1.12 2.0 0.9   0.0 2.0 0.9   0.98 1.75 1.875   1.75 0.98 1.875
 80: 1.12 2.0 1.35   2.0 1.12 1.35   1.12 2.0 0.9   2.0 1.12 0.9
 84: 2.0 0.0 0.45   2.0 -1.12 0.45   1.12 -2.0 0.45   0.0 -2.0 0.45
 88: 1.5 0.0 0.225   1.5 -0.84 0.225   0.84 -1.5 0.225   0.0 -1.5 0.225
 92: 1.5 0.0 0.15   1.5 -0.84 0.15   0.84 -1.5 0.15   0.0 -1.5 0.15
 96: -1.12 -2.0 0.45   -2.0 -1.12 0.45   -2.0 0.0 0.45   -0.84 -1.5 0.225
100: -1.5 -0.84 0.225   -1.5 0.0 0.225   -0.84 -1.5 0.15   -1.5 -0.84 0.15
104: -1.5 0.0 0.15   -2.0 1.12 0.45   -1.12 2.0 0.45   0.0 2.0 0.45
108: -1.5 0.84 0.225   -0.84 1.5 0.225   0.0 1.5 0.225   -1.5 0.84 0.15
112: -0.84 1.5 0.15   0.0 1.5 0.15   1.12 2.0 0.45   2.0 1.12 0.45
116: 0.84 1.5 0.225   1.5 0.84 0.225   0.84 1.5 0.15   1.5 0.84 0.15
120: -1.6 0.0 2.025   -1.6 -0.3 2.025   -1.5 -0.3 2.25   -1.5 0.0 2.25
124: -2.3 0.0 2.025   -2.3 -0.3 2.025   -2.5 -0.3 2.25   -2.5 0.0 2.25
128: -2.7 0.0 2.025   -2.7 -0.3 2.025   -3.0 -0.3 2.25   -3.0 0.0 2.25
132: -2.7 0.0 1.8   -2.7 -0.3 1.8   -3.0 -0.3 1.8   -3.0 0.0 1.8
136: -1.5 0.3 2.25   -1.6 0.3 2.025   -2.5 0.3 2.25   -2.3 0.3 2.025
140: -3.0 0.3 2.25   -2.7 0.3 2.025   -3.0 0.3 1.8   -2.7 0.3 1.8
144: -2.7 0.0 1.575   -2.7 -0.3 1.575   -3.0 -0.3 1.35   -3.0 0.0 1.35
148: -2.5 0.0 1.125   -2.5 -0.3 1.125   -2.65 -0.3 0.9375   -2.65 0.0 0.9375
152: -2.0 -0.3 0.9   -1.9 -0.3 0.6   -1.9 0.0 0.6   -3.0 0.3 1.35
156: -2.7 0.3 1.575   -2.65 0.3 0.9375   -2.5 0.3 1.125   -1.9 0.3 0.6
160: -2.0 0.3 0.9   1.7 0.0 1.425   1.7 -0.66 1.425   1.7 -0.66 0.6
164: 1.7 0.0 0.6   2.6 0.0 1.425   2.6 -0.66 1.425   3.1 -0.66 0.825
168: 3.1 0.0 0.825   2.3 0.0 2.1   2.3 -0.25 2.1   2.4 -0.25 2.025
172: 2.4 0.0 2.025   2.7 0.0 2.4   2.7 -0.25 2.4   3.3 -0.25 2.4
176: 3.3 0.0 2.4   1.7 0.66 0.6   1.7 0.66 1.425   3.1 0.66 0.825
180: 2.6 0.66 1.425   2.4 0.25 2.025   2.3 0.25 2.1   3.3 0.25 2.4
184: 2.7 0.25 2.4   2.8 0.0 2.475   2.8 -0.25 2.475   3.525 -0.25 2.49375
188: 3.525 0.0 2.49375   2.9 0.0 2.475   2.9 -0.15 2.475   3.45 -0.15 2.5125
192: 3.45 0.0 2.5125   2.8 0.0 2.4   2.8 -0.15 2.4   3.2 -0.15 2.4
196: 3.2 0.0 2.4   3.525 0.25 2.49375   2.8 0.25 2.475   3.45 0.15 2.5125
200: 2.9 0.15 2.475   3.2 0.15 2.4   2.8 0.15 2.4   0.0 0.0 3.15
204: 0.0 -0.002 3.15   0.002 0.0 3.15   0.8 0.0 3.15   0.8 -0.45 3.15
208: 0.45 -0.8 3.15   0.0 -0.8 3.15   0.0 0.0 2.85   0.2 0.0 2.7
212: 0.2 -0.112 2.7   0.112 -0.2 2.7   0.0 -0.2 2.7   -0.002 0.0 3.15
216: -0.45 -0.8 3.15   -0.8 -0.45 3.15   -0.8 0.0 3.15   -0.112 -0.2 2.7
220: -0.2 -0.112 2.7   -0.2 0.0 2.7   0.0 0.002 3.15   -0.8 0.45 3.15
224: -0.45 0.8 3.15   0.0 0.8 3.15   -0.2 0.112 2.7   -0.112 0.2 2.7
228: 0.0 0.2 2.7   0.45 0.8 3.15   0.8 0.45 3.15   0.112 0.2 2.7
232: 0.2 0.112 2.7   0.4 0.0 2.55   0.4 -0.224 2.55   0.224 -0.4 2.55
236: 0.0 -0.4 2.55   1.3 0.0 2.55   1.3 -0.728 2.55   0.728 -1.3 2.55
240: 0.0 -1.3 2.55   1.3 0.0 2.4   1.3 -0.728 2.4   0.728 -1.3 2.4
244: 0.0 -1.3 2.4   -0.224 -0.4 2.55   -0.4 -0.224 2.55   -0.4 0.0 2.55
248: -0.728 -1.3 2.55   -1.3 -0.728 2.55   -1.3 0.0 2.55   -0.728 -1.3 2.4
252: -1.3 -0.728 2.4   -1.3 0.0 2.4   -0.4 0.224 2.55   -0.224 0.4 2.55
256: 0.0 0.4 2.55   -1.3 0.728 2.55   -0.728 1.3 2.55   0.0 1.3 2.55
260: -1.3 0.728 2.4   -0.728 1.3 2.4   0.0 1.3 2.4   0.224 0.4 2.55
264: 0.4 0.224 2.55   0.728 1.3 2.55   1.3 0.728 2.55   0.728 1.3 2.4
268: 1.3 0.728 2.4   0.0 0.0 0.0   1.5 0.0 0.15   1.5 0.84 0.15
272: 0.84 1.5 0.15   0.0 1.5 0.15   1.5 0.0 0.075   1.5 0.84 0.075
276: 0.84 1.5 0.075   0.0 1.5 0.075   1.425 0.0 0.0   1.425 0.798 0.0
280: 0.798 1.425 0.0   0.0 1.425 0.0   -0.84 1.5 0.15   -1.5 0.84 0.15
284: -1.5 0.0 0.15   -0.84 1.5 0.075   -1.5 0.84 0.075   -1.5 0.0 0.075
288: -0.798 1.425 0.0   -1.425 0.798 0.0   -1.425 0.0 0.0   -1.5 -0.84 0.15
292: -0.84 -1.5 0.15   0.0 -1.5 0.15   -1.5 -0.84 0.075   -0.84 -1.5 0.075
296: 0.0 -1.5 0.075   -1.425 -0.798 0.0   -0.798 -1.425 0.0   0.0 -1.425 0.0
300: 0.84 -1.5 0.15   1.5 -0.84 0.15   0.84 -1.5 0.075   1.5 -0.84 0.075
304: 0.798 -1.425 0.0   1.425 -0.798 0.0
"""

# Patch k: the indices of its 16 control points, four rows of four.
_PATCHES = """
 0:   0   1   2   3   4   5   6   7   8   9  10  11  12  13  14  15
 1:   3  16  17  18   7  19  20  21  11  22  23  24  15  25  26  27
 2:  18  28  29  30  21  31  32  33  24  34  35  36  27  37  38  39
 3:  30  40  41   0  33  42  43   4  36  44  45   8  39  46  47  12
 4:  12  13  14  15  48  49  50  51  52  53  54  55  56  57  58  59
 5:  15  25  26  27  51  60  61  62  55  63  64  65  59  66  67  68
 6:  27  37  38  39  62  69  70  71  65  72  73  74  68  75  76  77
 7:  39  46  47  12  71  78  79  48  74  80  81  52  77  82  83  56
 8:  56  57  58  59  84  85  86  87  88  89  90  91  92  93  94  95
 9:  59  66  67  68  87  96  97  98  91  99 100 101  95 102 103 104
10:  68  75  76  77  98 105 106 107 101 108 109 110 104 111 112 113
11:  77  82  83  56 107 114 115  84 110 116 117  88 113 118 119  92
12: 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135
13: 123 136 137 120 127 138 139 124 131 140 141 128 135 142 143 132
14: 132 133 134 135 144 145 146 147 148 149 150 151  68 152 153 154
15: 135 142 143 132 147 155 156 144 151 157 158 148 154 159 160  68
16: 161 162 163 164 165 166 167 168 169 170 171 172 173 174 175 176
17: 164 177 178 161 168 179 180 165 172 181 182 169 176 183 184 173
18: 173 174 175 176 185 186 187 188 189 190 191 192 193 194 195 196
19: 176 183 184 173 188 197 198 185 192 199 200 189 196 201 202 193
20: 203 203 203 203 206 207 208 209 210 210 210 210 211 212 213 214
21: 203 203 203 203 209 216 217 218 210 210 210 210 214 219 220 221
22: 203 203 203 203 218 223 224 225 210 210 210 210 221 226 227 228
23: 203 203 203 203 225 229 230 206 210 210 210 210 228 231 232 211
24: 211 212 213 214 233 234 235 236 237 238 239 240 241 242 243 244
25: 214 219 220 221 236 245 246 247 240 248 249 250 244 251 252 253
26: 221 226 227 228 247 254 255 256 250 257 258 259 253 260 261 262
27: 228 231 232 211 256 263 264 233 259 265 266 237 262 267 268 241
28: 269 269 269 269 278 279 280 281 274 275 276 277 270 271 272 273
29: 269 269 269 269 281 288 289 290 277 285 286 287 273 282 283 284
30: 269 269 269 269 290 297 298 299 287 294 295 296 284 291 292 293
31: 269 269 269 269 299 304 305 278 296 302 303 274 293 300 301 270
"""

#: The parts of the teapot and their patches, in the order of the data.
TEAPOT_PARTS = {
    "rim": range(0, 4),
    "body": range(4, 12),
    "handle": range(12, 16),
    "spout": range(16, 20),
    "lid": range(20, 28),   # the knob (20-23) and the lid around it (24-27)
    "bottom": range(28, 32),
}

# Patches whose parameters turn half a turn to run as on the other primitives (module docstring).
_TURNED = (*TEAPOT_PARTS["rim"], *TEAPOT_PARTS["body"], *TEAPOT_PARTS["lid"])


def _table(text, width):
    """The numbers of a ``k: ...`` table as an array of rows of ``width``."""
    numbers = [word for line in text.strip().splitlines() for word in line.split(":")[1].split()]
    return np.array(numbers, dtype=float).reshape(-1, width)


def teapot_patches():
    """The 32 patches' control points, y up, oriented as :func:`teapot` tessellates them.

    Returns
    -------
    (32, 4, 4, 3) float64
        ``[k, i, j]`` is control point ``(i, j)`` of patch ``k``: ``i`` along v, ``j`` along u.
        The patch is ``P(u, v) = sum_ij B_i(v) B_j(u) C[k, i, j]`` with the cubic Bernstein
        polynomials ``B``; ``dP/du x dP/dv`` points out of the pot.
    """
    points = _table(_POINTS, 3)
    points = np.stack([points[:, 0], points[:, 2], -points[:, 1]], axis=1)  # z up -> y up
    control = points[_table(_PATCHES, 16).astype(int)].reshape(32, 4, 4, 3)
    turned = list(_TURNED)
    control[turned] = control[turned, ::-1, ::-1]
    return control


# ---------------------------------------------------------------------------------------------
# Evaluating the patches
# ---------------------------------------------------------------------------------------------

def _bernstein(t):
    """The cubic Bernstein polynomials at ``t`` and their derivatives, each ``(len(t), 4)``."""
    s = 1.0 - t
    basis = np.stack([s**3, 3 * t * s**2, 3 * t**2 * s, t**3], axis=-1)
    slope = 3 * np.stack([-s**2, s**2 - 2 * t * s, 2 * t * s - t**2, t**2], axis=-1)
    return basis, slope


def _patch_frames(control, t):
    """Positions, normals and tangents of patches on the grid ``t x t``.

    ``control`` is ``(K, 4, 4, 3)``; results are ``(K, len(t), len(t), 3)`` with ``[k, a, b]`` at
    ``(u, v) = (t[b], t[a])``.
    """
    b, db = _bernstein(t)
    p = np.einsum("ai,bj,kijx->kabx", b, b, control)
    pu = np.einsum("ai,bj,kijx->kabx", b, db, control)
    pv = np.einsum("ai,bj,kijx->kabx", db, b, control)
    puv = np.einsum("ai,bj,kijx->kabx", db, db, control)
    normal = np.cross(pu, pv)
    tangent = pu.copy()

    # At a pole a row of control points coincides and dP/du vanishes: take the limit.
    size = np.ptp(control.reshape(len(control), -1, 3), axis=1).max(axis=1)[:, None, None]
    degenerate = np.linalg.norm(normal, axis=-1) <= 1e-9 * size**2
    side = np.sign(0.5 - t)[None, :, None, None]  # the sign of (v - v0) near the pole row v0
    limit = side * np.cross(puv, pv)
    normal = np.where(degenerate[..., None], limit, normal)
    tangent = np.where(degenerate[..., None], side * puv, tangent)
    return p, normal, tangent


def teapot(resolution=8, parts=None):
    """The Utah teapot, tessellated from Newell's Bézier patches (y up, bottom on y = 0).

    Parameters
    ----------
    resolution : int
        Quads along each side of each patch (2 triangles each), >= 1.
    parts : sequence of str, optional
        The parts to include, from :data:`TEAPOT_PARTS` (``"rim"``, ``"body"``, ``"handle"``,
        ``"spout"``, ``"lid"``, ``"bottom"``); all by default.

    Returns
    -------
    Mesh
        ``(resolution + 1)²`` vertices and ``2 resolution²`` triangles per patch,
        counter-clockwise from outside. The patches are not welded: each has its own vertices, with its own
        texture coordinates, the patch parameters (u, v) in [0, 1]² (as GLUT's teapot has them),
        exact normals and tangents along u. At the bottom's and the knob's pole, a row of
        coincident vertices makes zero-area triangles, as at a sphere's poles.

    Examples
    --------
    >>> mesh = teapot(4)
    >>> mesh.vertex_count, mesh.triangle_count
    (800, 1024)
    """
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or \
            resolution < 1:
        raise ShapeError(f"resolution must be an integer >= 1, got {resolution!r}")
    resolution = int(resolution)
    if parts is None:
        chosen = list(range(32))
    else:
        if isinstance(parts, str):
            parts = (parts,)
        unknown = [p for p in parts if p not in TEAPOT_PARTS]
        if unknown or not len(parts):
            raise ShapeError(f"parts must be a non-empty selection of {list(TEAPOT_PARTS)}, "
                             f"got {parts!r}")
        chosen = sorted({k for p in parts for k in TEAPOT_PARTS[p]})

    # Evaluate every patch on the same grid
    t = np.linspace(0.0, 1.0, resolution + 1)
    p, normal, tangent = _patch_frames(teapot_patches()[chosen], t)
    k = len(chosen)
    per_patch = (resolution + 1) ** 2
    uu, vv = np.meshgrid(t, t)
    uvs = np.tile(np.stack([uu, vv], -1).reshape(-1, 2), (k, 1))

    # Triangles: the grid of each patch, ccw since dP/du x dP/dv points out
    i = np.arange(resolution)[:, None] * (resolution + 1) + np.arange(resolution)[None, :]
    a, b, c, d = i, i + 1, i + resolution + 2, i + resolution + 1
    cells = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], -1)
    tris = (cells.reshape(1, -1, 3) + per_patch * np.arange(k)[:, None, None]).reshape(-1, 3)

    n = normal.reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    tu = tangent.reshape(-1, 3)
    tu = tu - n * np.einsum("ij,ij->i", n, tu)[:, None]
    tu = tu / np.linalg.norm(tu, axis=1, keepdims=True)
    tangents = np.concatenate([tu, np.ones((len(tu), 1))], axis=1)
    return Mesh(p.reshape(-1, 3), n, uvs, tris, tangents)
