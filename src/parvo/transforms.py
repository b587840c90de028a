"""The coordinate systems of the pipeline: object → world → eye → clip → NDC → window.

The modelling matrices (:func:`translate`, :func:`scale`, :func:`rotate`, ...) take object
coordinates to world coordinates, :func:`look_at` takes world to eye coordinates (the camera at
the origin looking down −z), :func:`perspective`, :func:`frustum` and :func:`ortho` take eye to clip
coordinates, :func:`perspective_divide` takes clip to normalized device coordinates (NDC, the cube
[−1, 1]³), and :func:`viewport_transform` takes NDC to window coordinates (OpenGL 4.6 core, §13.8).
:func:`normal_matrix` is the matrix that takes normals along with a model-view matrix.

Every matrix is a ``(4, 4) float32`` array acting on column vectors, ``p' = M @ p``, built exactly
as the classic GL and GLU functions of the same name build it (the formulas are those of the
``glTranslate``, ``glScale``, ``glRotate``, ``gluLookAt``, ``glFrustum``, ``glOrtho`` and
``gluPerspective`` reference pages). Composition therefore reads right to left, as in GL:
``projection @ view @ model`` applies ``model`` first. Matrices are built in float64 and rounded to
float32 once at the end.

Examples
--------
>>> import numpy as np
>>> mvp = perspective(60.0, 4 / 3, 0.1, 100.0) @ look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
>>> clip = transform_points(mvp, np.array([[0.0, 0.0, 0.0]]))
>>> viewport_transform(perspective_divide(clip), 0, 0, 640, 480)[0, :2]
array([320., 240.], dtype=float32)
"""

import math

import numpy as np

from parvo.errors import ShapeError

__all__ = [
    "identity",
    "translate",
    "scale",
    "rotate",
    "rotate_x",
    "rotate_y",
    "rotate_z",
    "look_at",
    "perspective",
    "frustum",
    "ortho",
    "normal_matrix",
    "transform_points",
    "perspective_divide",
    "viewport_transform",
]


# ---------------------------------------------------------------------------------------------
# Argument checks
# ---------------------------------------------------------------------------------------------

def _number(name, value):
    """Return ``value`` as a finite Python float, or raise a :class:`ShapeError` naming ``name``."""
    # bool is an int to Python, but rotate(True, ...) is always a mistake.
    if isinstance(value, (bool, np.bool_)) or np.ndim(value) != 0:
        raise ShapeError(f"{name} must be a real number, got {value!r}")
    kind = np.asarray(value).dtype.kind
    if kind not in "iuf":
        raise ShapeError(f"{name} must be a real number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ShapeError(f"{name} must be finite, got {number!r}")
    return number


def _vector3(name, value):
    """Return ``value`` as a finite ``(3,) float64`` array, or raise a :class:`ShapeError`."""
    array = np.asarray(value)
    if array.shape != (3,) or array.dtype.kind not in "iuf":
        raise ShapeError(
            f"{name} must be a sequence of 3 real numbers, got {value!r} "
            f"(shape {array.shape}, dtype {array.dtype})"
        )
    array = array.astype(np.float64)
    if not np.all(np.isfinite(array)):
        raise ShapeError(f"{name} must be finite, got {value!r}")
    return array


def _matrix(name, value, shapes=((4, 4),)):
    """Return ``value`` as a finite float64 matrix of one of ``shapes``."""
    array = np.asarray(value)
    if array.shape not in shapes or array.dtype.kind not in "iuf":
        accepted = " or ".join(f"{shape}" for shape in shapes)
        raise ShapeError(
            f"{name} must be a real matrix of shape {accepted}, "
            f"got shape {array.shape}, dtype {array.dtype}"
        )
    array = array.astype(np.float64)
    if not np.all(np.isfinite(array)):
        raise ShapeError(f"{name} must be finite, got {value!r}")
    return array


def _points(name, value, widths):
    """Return ``value`` as a finite ``(N, k)`` float64 array with ``k`` in ``widths``."""
    array = np.asarray(value)
    if array.ndim != 2 or array.shape[1] not in widths or array.dtype.kind not in "iuf":
        accepted = " or ".join(f"(N, {k})" for k in widths)
        raise ShapeError(
            f"{name} must be a real array of shape {accepted}, "
            f"got shape {array.shape}, dtype {array.dtype}"
        )
    array = array.astype(np.float64)
    if not np.all(np.isfinite(array)):
        bad = int(np.argwhere(~np.isfinite(array))[0, 0])
        raise ShapeError(f"{name} must be finite, row {bad} is {array[bad]}")
    return array


def _depth_planes(near, far):
    """Check the near and far planes of a perspective projection: 0 < near < far."""
    near = _number("near", near)
    far = _number("far", far)
    if near <= 0.0:
        raise ShapeError(f"near must be > 0 for a perspective projection, got {near!r}")
    if far <= near:
        raise ShapeError(f"far must be > near, got near={near!r}, far={far!r}")
    return near, far


def _extent(name_low, low, name_high, high):
    """Check that a projection's extent along one axis is not empty."""
    low = _number(name_low, low)
    high = _number(name_high, high)
    if low == high:
        raise ShapeError(
            f"{name_low} and {name_high} must differ (the view volume would have zero size), "
            f"got {name_low}={low!r}, {name_high}={high!r}"
        )
    return low, high


def _finish(matrix):
    return np.ascontiguousarray(matrix, dtype=np.float32)


# ---------------------------------------------------------------------------------------------
# Modelling transforms: object → world
# ---------------------------------------------------------------------------------------------

def identity():
    """The 4×4 identity matrix.

    Returns
    -------
    (4, 4) float32
        The identity, the matrix ``glLoadIdentity`` loads.
    """
    return np.eye(4, dtype=np.float32)


def translate(x, y=None, z=None):
    """Translation by (x, y, z), as ``glTranslate`` builds it.

    Parameters
    ----------
    x : float or (3,) sequence of float
        The offset along x, or the whole offset ``(x, y, z)`` when ``y`` and ``z`` are left out.
    y, z : float, optional
        The offsets along y and z.

    Returns
    -------
    (4, 4) float32
        ``[[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]]``.

    Raises
    ------
    ShapeError
        If the offset is not three finite numbers.

    Examples
    --------
    >>> translate(1, 2, 3) @ np.array([0, 0, 0, 1], dtype=np.float32)
    array([1., 2., 3., 1.], dtype=float32)
    """
    offset = _three("translate", x, y, z, uniform=False)
    matrix = np.eye(4)
    matrix[:3, 3] = offset
    return _finish(matrix)


def scale(x, y=None, z=None):
    """Scaling by (x, y, z) about the origin, as ``glScale`` builds it.

    Parameters
    ----------
    x : float or (3,) sequence of float
        The factor along x; alone, the factor along all three axes (uniform scaling). A
        3-sequence gives the three factors at once.
    y, z : float, optional
        The factors along y and z.

    Returns
    -------
    (4, 4) float32
        ``diag(x, y, z, 1)``. Zero factors are allowed (as in GL); the matrix is then singular.

    Raises
    ------
    ShapeError
        If the factors are not one or three finite numbers.
    """
    factors = _three("scale", x, y, z, uniform=True)
    return _finish(np.diag([*factors, 1.0]))


def _three(function, x, y, z, uniform):
    """The three numbers of ``translate(x, y, z)`` / ``scale(x, y, z)`` in any accepted form."""
    if y is None and z is None:
        if np.ndim(x) == 1:
            return _vector3("x", x)
        if uniform:
            factor = _number("x", x)
            return np.array([factor, factor, factor])
        raise ShapeError(
            f"{function} takes three numbers x, y, z or one 3-sequence, got only x={x!r}"
        )
    if y is None or z is None:
        raise ShapeError(
            f"{function} takes x, y and z together, got x={x!r}, y={y!r}, z={z!r}"
        )
    return np.array([_number("x", x), _number("y", y), _number("z", z)])


def rotate(angle_degrees, axis):
    """Rotation by an angle about an axis through the origin, as ``glRotate`` builds it.

    The rotation is counter-clockwise when looking from the tip of ``axis`` towards the origin
    (right-handed). The matrix is Rodrigues' formula with the axis normalized, exactly the one on
    the ``glRotate`` reference page: with ``(x, y, z)`` the unit axis, ``c = cos θ``,
    ``s = sin θ``,

    ``R = [[x²(1−c)+c, xy(1−c)−zs, xz(1−c)+ys], [yx(1−c)+zs, y²(1−c)+c, yz(1−c)−xs],
    [xz(1−c)−ys, yz(1−c)+xs, z²(1−c)+c]]``.

    Parameters
    ----------
    angle_degrees : float
        The angle θ, in degrees.
    axis : (3,) sequence of float
        The axis, any non-zero length.

    Returns
    -------
    (4, 4) float32
        ``R`` in the upper-left 3×3, ``(0, 0, 0, 1)`` as the last row and column.

    Raises
    ------
    ShapeError
        If the angle is not finite, or the axis is not three finite numbers or has zero length.

    Examples
    --------
    >>> np.round(rotate(90, (0, 0, 1)) @ np.array([1, 0, 0, 1], dtype=np.float32), 6)
    array([0., 1., 0., 1.], dtype=float32)
    """
    degrees = _number("angle_degrees", angle_degrees)
    axis = _vector3("axis", axis)
    length = float(np.linalg.norm(axis))
    if length == 0.0:
        raise ShapeError(f"axis must have non-zero length, got {tuple(axis.tolist())}")
    x, y, z = axis / length

    # Exact values at multiples of 90°: cos(radians(90)) is 6e-17, not 0, which would leave
    # -0.0 / tiny terms in matrices that users compare against integers.
    c, s = _cos_sin(degrees)
    t = 1.0 - c
    matrix = np.eye(4)
    matrix[:3, :3] = [
        [x * x * t + c, x * y * t - z * s, x * z * t + y * s],
        [y * x * t + z * s, y * y * t + c, y * z * t - x * s],
        [x * z * t - y * s, y * z * t + x * s, z * z * t + c],
    ]
    return _finish(matrix)


def _cos_sin(degrees):
    """cos and sin of an angle in degrees, exact where it is a multiple of 90°."""
    if degrees % 90.0 == 0.0:
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][int(degrees // 90.0) % 4]
    theta = math.radians(degrees)
    return math.cos(theta), math.sin(theta)


def rotate_x(angle_degrees):
    """Rotation about the x axis, ``rotate(angle_degrees, (1, 0, 0))``.

    Parameters
    ----------
    angle_degrees : float
        The angle in degrees; positive turns y towards z.

    Returns
    -------
    (4, 4) float32
    """
    return rotate(angle_degrees, (1.0, 0.0, 0.0))


def rotate_y(angle_degrees):
    """Rotation about the y axis, ``rotate(angle_degrees, (0, 1, 0))``.

    Parameters
    ----------
    angle_degrees : float
        The angle in degrees; positive turns z towards x.

    Returns
    -------
    (4, 4) float32
    """
    return rotate(angle_degrees, (0.0, 1.0, 0.0))


def rotate_z(angle_degrees):
    """Rotation about the z axis, ``rotate(angle_degrees, (0, 0, 1))``.

    Parameters
    ----------
    angle_degrees : float
        The angle in degrees; positive turns x towards y.

    Returns
    -------
    (4, 4) float32
    """
    return rotate(angle_degrees, (0.0, 0.0, 1.0))


# ---------------------------------------------------------------------------------------------
# Viewing transform: world → eye
# ---------------------------------------------------------------------------------------------

def look_at(eye, target, up):
    """The viewing matrix of a camera at ``eye`` looking at ``target``, as ``gluLookAt`` builds it.

    With ``f = normalize(target − eye)``, ``s = normalize(f × up)`` and ``u = s × f``, the
    matrix is ``[[s, 0], [u, 0], [−f, 0], [0, 0, 0, 1]] @ translate(−eye)`` (rows shown). It maps
    ``eye`` to the origin, the view direction to −z and ``up`` into the upper half of the y-z
    plane. The ``gluLookAt`` reference page leaves ``s`` unnormalized, which skews the result
    when ``up`` is not perpendicular to ``f``; GLU's own source and glm normalize it, and so does
    parvo, so the rotation part is always orthonormal.

    Parameters
    ----------
    eye : (3,) sequence of float
        The camera position in world coordinates.
    target : (3,) sequence of float
        The point looked at, the ``center`` of ``gluLookAt``.
    up : (3,) sequence of float
        The up direction; any length, not parallel to ``target − eye``.

    Returns
    -------
    (4, 4) float32
        The world-to-eye matrix.

    Raises
    ------
    ShapeError
        If an argument is not three finite numbers, ``eye`` equals ``target``, ``up`` is zero, or
        ``up`` is parallel to the view direction (the camera's roll is then undefined).
    """
    eye = _vector3("eye", eye)
    target = _vector3("target", target)
    up = _vector3("up", up)

    # Forward direction
    forward = target - eye
    distance = float(np.linalg.norm(forward))
    if distance == 0.0:
        raise ShapeError(
            f"eye and target must differ (no view direction), both are {tuple(eye.tolist())}"
        )
    forward /= distance
    up_length = float(np.linalg.norm(up))
    if up_length == 0.0:
        raise ShapeError("up must have non-zero length, got (0, 0, 0)")

    # Side direction; |f × û| = sin of the angle between them
    side = np.cross(forward, up / up_length)
    sine = float(np.linalg.norm(side))
    if sine < 1e-6:
        raise ShapeError(
            f"up must not be parallel to the view direction target - eye, got "
            f"up={tuple(up.tolist())}, target - eye={tuple((target - eye).tolist())}"
        )
    side /= sine
    true_up = np.cross(side, forward)

    # Rotate the frame onto the axes, after moving the eye to the origin
    rotation = np.eye(4)
    rotation[0, :3] = side
    rotation[1, :3] = true_up
    rotation[2, :3] = -forward
    rotation[:3, 3] = -(rotation[:3, :3] @ eye)
    return _finish(rotation)


# ---------------------------------------------------------------------------------------------
# Projections: eye → clip
# ---------------------------------------------------------------------------------------------

def perspective(fovy_degrees, aspect, near, far):
    """A symmetric perspective projection, as ``gluPerspective`` builds it.

    With ``f = cot(fovy / 2)``, the matrix is
    ``[[f/aspect, 0, 0, 0], [0, f, 0, 0], [0, 0, (far+near)/(near−far), 2·far·near/(near−far)],
    [0, 0, −1, 0]]``. It equals ``frustum(−r, r, −t, t, near, far)`` with ``t = near·tan(fovy/2)``
    and ``r = t·aspect``. After the perspective divide, eye-space depth ``z = −near`` goes to
    ``z_ndc = −1`` and ``z = −far`` to ``+1``.

    Parameters
    ----------
    fovy_degrees : float
        The vertical field of view in degrees, in the open interval (0, 180).
    aspect : float
        Width over height of the view, > 0.
    near, far : float
        The distances to the near and far planes, ``0 < near < far``.

    Returns
    -------
    (4, 4) float32
        The eye-to-clip matrix.

    Raises
    ------
    ShapeError
        If an argument is not finite or out of its range.
    """
    fovy = _number("fovy_degrees", fovy_degrees)
    if not 0.0 < fovy < 180.0:
        raise ShapeError(f"fovy_degrees must be in the open interval (0, 180), got {fovy!r}")
    aspect = _number("aspect", aspect)
    if aspect <= 0.0:
        raise ShapeError(f"aspect must be > 0 (width / height), got {aspect!r}")
    near, far = _depth_planes(near, far)

    f = 1.0 / math.tan(math.radians(fovy) / 2.0)
    matrix = np.zeros((4, 4))
    matrix[0, 0] = f / aspect
    matrix[1, 1] = f
    matrix[2, 2] = (far + near) / (near - far)
    matrix[2, 3] = 2.0 * far * near / (near - far)
    matrix[3, 2] = -1.0
    return _finish(matrix)


def frustum(left, right, bottom, top, near, far):
    """A perspective projection of a general view frustum, as ``glFrustum`` builds it.

    The matrix is ``[[2n/(r−l), 0, (r+l)/(r−l), 0], [0, 2n/(t−b), (t+b)/(t−b), 0],
    [0, 0, −(f+n)/(f−n), −2fn/(f−n)], [0, 0, −1, 0]]``: the near-plane rectangle
    ``[l, r] × [b, t]`` at ``z = −n`` maps to the front face of the NDC cube, and ``z = −f`` to
    its back face.

    Parameters
    ----------
    left, right : float
        The x extent of the near-plane rectangle, ``left != right``.
    bottom, top : float
        Its y extent, ``bottom != top``.
    near, far : float
        The distances to the near and far planes, ``0 < near < far``.

    Returns
    -------
    (4, 4) float32
        The eye-to-clip matrix.

    Raises
    ------
    ShapeError
        If an argument is not finite, an extent is empty, ``near <= 0`` or ``far <= near``
        (``glFrustum`` reports ``GL_INVALID_VALUE`` for all but the last; a reversed depth range
        is refused here because it turns the depth test inside out).
    """
    left, right = _extent("left", left, "right", right)
    bottom, top = _extent("bottom", bottom, "top", top)
    near, far = _depth_planes(near, far)

    matrix = np.zeros((4, 4))
    matrix[0, 0] = 2.0 * near / (right - left)
    matrix[0, 2] = (right + left) / (right - left)
    matrix[1, 1] = 2.0 * near / (top - bottom)
    matrix[1, 2] = (top + bottom) / (top - bottom)
    matrix[2, 2] = -(far + near) / (far - near)
    matrix[2, 3] = -2.0 * far * near / (far - near)
    matrix[3, 2] = -1.0
    return _finish(matrix)


def ortho(left, right, bottom, top, near, far):
    """An orthographic (parallel) projection, as ``glOrtho`` builds it.

    The matrix is ``[[2/(r−l), 0, 0, −(r+l)/(r−l)], [0, 2/(t−b), 0, −(t+b)/(t−b)],
    [0, 0, −2/(f−n), −(f+n)/(f−n)], [0, 0, 0, 1]]``: the box ``[l, r] × [b, t] × [−f, −n]`` in eye
    coordinates maps onto the NDC cube ``[−1, 1]³``, ``z = −near`` to ``−1``. As in GL, ``near``
    and ``far`` may be negative (planes behind the viewer) and any extent may be reversed.

    Parameters
    ----------
    left, right : float
        The x extent, ``left != right``.
    bottom, top : float
        The y extent, ``bottom != top``.
    near, far : float
        The signed distances to the near and far planes, ``near != far``.

    Returns
    -------
    (4, 4) float32
        The eye-to-clip matrix (w stays 1).

    Raises
    ------
    ShapeError
        If an argument is not finite or an extent is empty (``GL_INVALID_VALUE`` in GL).
    """
    left, right = _extent("left", left, "right", right)
    bottom, top = _extent("bottom", bottom, "top", top)
    near, far = _extent("near", near, "far", far)

    matrix = np.eye(4)
    matrix[0, 0] = 2.0 / (right - left)
    matrix[0, 3] = -(right + left) / (right - left)
    matrix[1, 1] = 2.0 / (top - bottom)
    matrix[1, 3] = -(top + bottom) / (top - bottom)
    matrix[2, 2] = -2.0 / (far - near)
    matrix[2, 3] = -(far + near) / (far - near)
    return _finish(matrix)


# ---------------------------------------------------------------------------------------------
# Normals
# ---------------------------------------------------------------------------------------------

def normal_matrix(model_view):
    """The matrix that transforms normals: the inverse transpose of the upper-left 3×3.

    A tangent ``e`` of a surface transforms by ``M`` (the upper 3×3 of the model-view matrix);
    a normal ``n`` must stay perpendicular to it, ``(N n)·(M e) = 0`` for all ``n·e = 0``, which
    holds for ``N = (M⁻¹)ᵀ``. For rotations (and uniform scales, up to length) ``N`` is ``M``
    itself; under non-uniform scaling it is not. This is GLSL's ``gl_NormalMatrix`` of the
    compatibility profile. The result is not normalized: shaders normalize the normals it gives.

    Parameters
    ----------
    model_view : (4, 4) or (3, 3) array_like of float
        The model-view matrix; only its upper-left 3×3 is used.

    Returns
    -------
    (3, 3) float32
        ``inv(model_view[:3, :3]).T``.

    Raises
    ------
    ShapeError
        If ``model_view`` has another shape, is not finite, or its upper 3×3 is singular (or so
        ill-conditioned that float32 normals would be meaningless).
    """
    upper = _matrix("model_view", model_view, shapes=((4, 4), (3, 3)))[:3, :3]
    # A zero scale axis flattens the surface: its normals are undefined, not just large.
    condition = np.linalg.cond(upper)
    if not np.isfinite(condition) or condition > 1.0 / np.finfo(np.float32).eps:
        raise ShapeError(
            "model_view's upper 3x3 must be invertible to give a normal matrix, got "
            f"{upper.tolist()} (condition number {condition:.3g})"
        )
    return _finish(np.linalg.inv(upper).T)


# ---------------------------------------------------------------------------------------------
# Applying matrices, clip → NDC → window
# ---------------------------------------------------------------------------------------------

def transform_points(matrix, points):
    """Apply a 4×4 matrix to points, ``p' = M @ p`` for each row ``p``.

    Parameters
    ----------
    matrix : (4, 4) array_like of float
        The transform, acting on column vectors.
    points : (N, 3) or (N, 4) array_like of float
        The points, one per row. Rows of three are points in 3-space, given ``w = 1``.

    Returns
    -------
    (N, 4) float32
        The transformed points in homogeneous coordinates, not divided by w (clip coordinates
        when ``matrix`` ends with a projection).

    Raises
    ------
    ShapeError
        If a shape is wrong or a value is not finite.
    """
    matrix = _matrix("matrix", matrix)
    points = _points("points", points, widths=(3, 4))
    if points.shape[1] == 3:
        points = np.concatenate([points, np.ones((points.shape[0], 1))], axis=1)
    # Rows times Mᵀ is M times each column.
    return _finish(points @ matrix.T)


def perspective_divide(clip):
    """Clip coordinates to normalized device coordinates, ``(x, y, z) / w`` (§13.6).

    Parameters
    ----------
    clip : (N, 4) array_like of float
        Clip coordinates ``(x_c, y_c, z_c, w_c)``. Points with ``w_c = 0`` have no NDC; clip
        primitives against the view volume (−w ≤ x, y, z ≤ w, §13.7) before dividing.

    Returns
    -------
    (N, 3) float32
        ``(x_c / w_c, y_c / w_c, z_c / w_c)``; inside the view volume each lies in [−1, 1].

    Raises
    ------
    ShapeError
        If ``clip`` is not ``(N, 4)``, is not finite, or has a row with ``w = 0``.
    """
    clip = _points("clip", clip, widths=(4,))
    w = clip[:, 3:]
    if np.any(w == 0.0):
        bad = int(np.argwhere(w[:, 0] == 0.0)[0, 0])
        raise ShapeError(
            f"clip row {bad} has w = 0 and no normalized device coordinates; "
            "clip against the view volume before the perspective divide"
        )
    return _finish(clip[:, :3] / w)


def viewport_transform(ndc, x, y, width, height, near=0.0, far=1.0):
    """Normalized device coordinates to window coordinates (OpenGL 4.6 core, §13.8).

    ``x_w = (x_ndc + 1)·width/2 + x``, ``y_w = (y_ndc + 1)·height/2 + y`` and
    ``z_w = (z_ndc·(far − near) + (far + near))/2``, the state of ``glViewport(x, y, width,
    height)`` and ``glDepthRange(near, far)``. Window coordinates have their origin at the
    bottom-left corner of the window and pixel centres at half-integers.

    Parameters
    ----------
    ndc : (N, 3) array_like of float
        Normalized device coordinates.
    x, y : float
        The window position of the viewport's lower-left corner.
    width, height : float
        The viewport size in pixels, >= 0 (GL: negative is ``GL_INVALID_VALUE``).
    near, far : float, optional
        The depth range, each in [0, 1]; ``near > far`` (reversed depth) is allowed, as in GL.
        GL silently clamps values outside [0, 1]; parvo refuses them, as they are always a
        mistake.

    Returns
    -------
    (N, 3) float32
        Window coordinates ``(x_w, y_w, z_w)``.

    Raises
    ------
    ShapeError
        If ``ndc`` is not ``(N, 3)``, a value is not finite, a size is negative or the depth
        range leaves [0, 1].

    Examples
    --------
    >>> viewport_transform([[-1, -1, -1], [1, 1, 1]], 0, 0, 640, 480)
    array([[  0.,   0.,   0.],
           [640., 480.,   1.]], dtype=float32)
    """
    ndc = _points("ndc", ndc, widths=(3,))
    x = _number("x", x)
    y = _number("y", y)
    width = _number("width", width)
    height = _number("height", height)
    for name, size in (("width", width), ("height", height)):
        if size < 0.0:
            raise ShapeError(f"{name} must be >= 0, got {size!r}")
    near = _number("near", near)
    far = _number("far", far)
    for name, depth in (("near", near), ("far", far)):
        if not 0.0 <= depth <= 1.0:
            raise ShapeError(f"{name} must be in the depth range [0, 1], got {depth!r}")

    window = np.empty_like(ndc)
    window[:, 0] = (ndc[:, 0] + 1.0) * (width / 2.0) + x
    window[:, 1] = (ndc[:, 1] + 1.0) * (height / 2.0) + y
    window[:, 2] = (ndc[:, 2] * (far - near) + (far + near)) / 2.0
    return _finish(window)
