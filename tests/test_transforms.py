"""Analytic tests of parvo.transforms: each matrix against its closed form."""

import math

import numpy as np
import pytest

from parvo import transforms as T
from parvo.errors import ParvoError, ShapeError


def apply(matrix, point):
    """M @ (x, y, z, 1), in float64 for comparisons."""
    return np.asarray(matrix, dtype=np.float64) @ np.array([*point, 1.0])


def divide(clip):
    return clip[:3] / clip[3]


# --- every builder returns a (4, 4) float32 matrix -------------------------------------------

@pytest.mark.parametrize(
    "matrix",
    [
        T.identity(),
        T.translate(1, 2, 3),
        T.scale(2),
        T.rotate(30, (1, 2, 3)),
        T.rotate_x(10),
        T.look_at((1, 2, 3), (0, 0, 0), (0, 1, 0)),
        T.perspective(60, 1.5, 0.1, 10),
        T.frustum(-1, 1, -1, 1, 1, 10),
        T.ortho(-1, 1, -1, 1, -1, 1),
    ],
)
def test_matrices_are_4x4_float32(matrix):
    assert matrix.shape == (4, 4)
    assert matrix.dtype == np.float32


def test_identity():
    np.testing.assert_array_equal(T.identity(), np.eye(4))


# --- modelling transforms ----------------------------------------------------------------------

def test_translate_moves_a_point_and_not_a_direction():
    m = T.translate(1, -2, 3)
    np.testing.assert_allclose(apply(m, (1, 1, 1)), [2, -1, 4, 1])
    # A direction (w = 0) is unchanged by a translation.
    np.testing.assert_allclose(m @ np.array([1, 1, 1, 0], np.float32), [1, 1, 1, 0])


def test_translate_accepts_one_sequence():
    np.testing.assert_array_equal(T.translate((1, -2, 3)), T.translate(1, -2, 3))
    np.testing.assert_array_equal(T.translate(np.array([1.0, -2.0, 3.0])), T.translate(1, -2, 3))


def test_scale_uniform_and_per_axis():
    np.testing.assert_array_equal(T.scale(2), np.diag([2, 2, 2, 1]))
    np.testing.assert_array_equal(T.scale(2, 3, 4), np.diag([2, 3, 4, 1]))
    np.testing.assert_array_equal(T.scale((2, 3, 4)), np.diag([2, 3, 4, 1]))
    np.testing.assert_allclose(apply(T.scale(2, 3, 4), (1, 1, -1)), [2, 3, -4, 1])


def test_rotate_90_about_z_maps_x_to_y():
    m = T.rotate(90, (0, 0, 1))
    np.testing.assert_allclose(apply(m, (1, 0, 0)), [0, 1, 0, 1], atol=1e-7)
    np.testing.assert_allclose(apply(m, (0, 1, 0)), [-1, 0, 0, 1], atol=1e-7)
    np.testing.assert_allclose(apply(m, (0, 0, 1)), [0, 0, 1, 1], atol=1e-7)


def test_rotate_right_handed_about_each_axis():
    # x → y about z, y → z about x, z → x about y (counter-clockwise seen from the axis tip).
    np.testing.assert_allclose(apply(T.rotate_z(90), (1, 0, 0)), [0, 1, 0, 1], atol=1e-7)
    np.testing.assert_allclose(apply(T.rotate_x(90), (0, 1, 0)), [0, 0, 1, 1], atol=1e-7)
    np.testing.assert_allclose(apply(T.rotate_y(90), (0, 0, 1)), [1, 0, 0, 1], atol=1e-7)


def test_rotate_normalizes_axis():
    np.testing.assert_allclose(T.rotate(37, (0, 0, 5)), T.rotate_z(37), atol=1e-7)
    np.testing.assert_allclose(T.rotate(37, (2, 2, 2)), T.rotate(37, (1, 1, 1)), atol=1e-7)


def test_rotate_about_diagonal_cycles_axes():
    # 120° about (1, 1, 1) permutes the axes x → y → z → x.
    m = T.rotate(120, (1, 1, 1))
    np.testing.assert_allclose(apply(m, (1, 0, 0)), [0, 1, 0, 1], atol=1e-6)
    np.testing.assert_allclose(apply(m, (0, 1, 0)), [0, 0, 1, 1], atol=1e-6)


def test_rotate_matches_rodrigues_closed_form():
    angle, axis = 33.0, np.array([1.0, -2.0, 0.5])
    k = axis / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    theta = math.radians(angle)
    R = np.eye(3) + math.sin(theta) * K + (1 - math.cos(theta)) * K @ K
    m = T.rotate(angle, axis)
    np.testing.assert_allclose(m[:3, :3], R, atol=1e-6)
    np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(m[:3, 3], [0, 0, 0])
    np.testing.assert_allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3), atol=1e-6)


def test_rotate_at_quarter_turns_is_exact():
    np.testing.assert_array_equal(T.rotate_z(90)[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    np.testing.assert_array_equal(T.rotate_z(180)[:3, :3], [[-1, 0, 0], [0, -1, 0], [0, 0, 1]])
    np.testing.assert_array_equal(T.rotate_z(-90), T.rotate_z(270))


def test_composition_reads_right_to_left():
    # Rotate first, then translate: (1, 0, 0) → (0, 1, 0) → (5, 1, 0).
    m = T.translate(5, 0, 0) @ T.rotate_z(90)
    np.testing.assert_allclose(apply(m, (1, 0, 0)), [5, 1, 0, 1], atol=1e-6)


# --- look_at ------------------------------------------------------------------------------------

def test_look_at_maps_eye_to_origin_and_target_onto_minus_z():
    eye, target = np.array([3.0, 4.0, 5.0]), np.array([-1.0, 2.0, 0.5])
    m = T.look_at(eye, target, (0, 1, 0))
    np.testing.assert_allclose(apply(m, eye), [0, 0, 0, 1], atol=1e-5)
    distance = np.linalg.norm(target - eye)
    np.testing.assert_allclose(apply(m, target), [0, 0, -distance, 1], atol=1e-5)


def test_look_at_axis_aligned_is_translation():
    # Looking down −z from (0, 0, 5) with y up is the translation by (0, 0, −5).
    np.testing.assert_allclose(T.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0)), T.translate(0, 0, -5))


def test_look_at_up_maps_to_plus_y_side_and_rotation_is_orthonormal():
    m = T.look_at((1, 2, 3), (0, 0, 0), (0, 1, 0.3))  # up not perpendicular to the view
    r = m[:3, :3].astype(np.float64)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-6)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-6)
    up_eye = r @ np.array([0, 1, 0.3])
    assert up_eye[0] == pytest.approx(0.0, abs=1e-6)  # no sideways component
    assert up_eye[1] > 0


def test_look_at_matches_glu_formula():
    # gluLookAt: f = normalize(center - eye), s = normalize(f × up), u = s × f.
    eye, center, up = np.array([2.0, -1, 4]), np.array([0.5, 0.5, 0]), np.array([0.0, 0, 1])
    f = (center - eye) / np.linalg.norm(center - eye)
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    expected = np.eye(4)
    expected[0, :3], expected[1, :3], expected[2, :3] = s, u, -f
    expected = expected @ np.array(T.translate(-eye), dtype=np.float64)
    np.testing.assert_allclose(T.look_at(eye, center, up), expected, atol=1e-6)


# --- projections --------------------------------------------------------------------------------

def test_perspective_closed_form():
    fovy, aspect, n, f = 90.0, 2.0, 1.0, 3.0
    c = 1.0 / math.tan(math.radians(fovy) / 2)
    expected = [
        [c / aspect, 0, 0, 0],
        [0, c, 0, 0],
        [0, 0, (f + n) / (n - f), 2 * f * n / (n - f)],
        [0, 0, -1, 0],
    ]
    np.testing.assert_allclose(T.perspective(fovy, aspect, n, f), expected, rtol=1e-6, atol=1e-7)


def test_perspective_maps_near_to_minus_one_and_far_to_plus_one():
    near, far = 0.5, 20.0
    m = T.perspective(60, 1.25, near, far)
    top = near * math.tan(math.radians(30))
    right = top * 1.25
    # Corners of the near rectangle go to the front face corners of the NDC cube.
    np.testing.assert_allclose(divide(apply(m, (right, top, -near))), [1, 1, -1], atol=1e-5)
    np.testing.assert_allclose(divide(apply(m, (-right, -top, -near))), [-1, -1, -1], atol=1e-5)
    # The far plane goes to z_ndc = +1; the far corners to the back face corners.
    far_corner = (right * far / near, top * far / near, -far)
    np.testing.assert_allclose(divide(apply(m, far_corner)), [1, 1, 1], atol=1e-5)
    assert divide(apply(m, (0, 0, -far)))[2] == pytest.approx(1.0, abs=1e-5)
    # w_clip is the eye-space distance in front of the camera.
    assert apply(m, (0, 0, -7.0))[3] == pytest.approx(7.0)


def test_perspective_depth_is_monotonic_between_planes():
    m = T.perspective(45, 1, 1, 100)
    z = [divide(apply(m, (0, 0, -d)))[2] for d in np.linspace(1, 100, 20)]
    assert all(a < b for a, b in zip(z, z[1:]))


def test_frustum_closed_form():
    l, r, b, t, n, f = -1.0, 3.0, -2.0, 0.5, 1.5, 9.0
    expected = [
        [2 * n / (r - l), 0, (r + l) / (r - l), 0],
        [0, 2 * n / (t - b), (t + b) / (t - b), 0],
        [0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)],
        [0, 0, -1, 0],
    ]
    np.testing.assert_allclose(T.frustum(l, r, b, t, n, f), expected, rtol=1e-6)
    # The near rectangle's corners go to the NDC front face.
    m = T.frustum(l, r, b, t, n, f)
    np.testing.assert_allclose(divide(apply(m, (l, b, -n))), [-1, -1, -1], atol=1e-5)
    np.testing.assert_allclose(divide(apply(m, (r, t, -n))), [1, 1, -1], atol=1e-5)
    np.testing.assert_allclose(divide(apply(m, (r * f / n, t * f / n, -f))), [1, 1, 1], atol=1e-5)


def test_symmetric_frustum_equals_perspective():
    fovy, aspect, near, far = 50.0, 16 / 9, 0.25, 40.0
    top = near * math.tan(math.radians(fovy) / 2)
    right = top * aspect
    np.testing.assert_allclose(
        T.frustum(-right, right, -top, top, near, far),
        T.perspective(fovy, aspect, near, far),
        rtol=1e-6,
        atol=1e-7,
    )


def test_ortho_closed_form():
    l, r, b, t, n, f = -2.0, 6.0, 1.0, 3.0, -1.0, 4.0
    expected = [
        [2 / (r - l), 0, 0, -(r + l) / (r - l)],
        [0, 2 / (t - b), 0, -(t + b) / (t - b)],
        [0, 0, -2 / (f - n), -(f + n) / (f - n)],
        [0, 0, 0, 1],
    ]
    np.testing.assert_allclose(T.ortho(l, r, b, t, n, f), expected, rtol=1e-6)


def test_ortho_maps_box_to_ndc_cube():
    l, r, b, t, n, f = -2.0, 6.0, 1.0, 3.0, 0.5, 4.0
    m = T.ortho(l, r, b, t, n, f)
    # Eye space looks down −z: z = −near is the front (z_ndc = −1), z = −far the back.
    for x, xn in ((l, -1), (r, 1)):
        for y, yn in ((b, -1), (t, 1)):
            for z, zn in ((-n, -1), (-f, 1)):
                np.testing.assert_allclose(apply(m, (x, y, z)), [xn, yn, zn, 1], atol=1e-6)
    np.testing.assert_allclose(apply(m, ((l + r) / 2, (b + t) / 2, -(n + f) / 2)), [0, 0, 0, 1],
                               atol=1e-6)


def test_ortho_allows_negative_near_like_gl():
    m = T.ortho(-1, 1, -1, 1, -1, 1)
    np.testing.assert_allclose(m, np.diag([1, 1, -1, 1]))


# --- normal matrix ------------------------------------------------------------------------------

def test_normal_matrix_keeps_normals_perpendicular_under_nonuniform_scale():
    mv = T.rotate(30, (1, 1, 0)) @ T.scale(1, 4, 0.5)
    m3 = mv[:3, :3].astype(np.float64)
    n3 = T.normal_matrix(mv).astype(np.float64)
    normal = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)  # the plane x + y = 0
    tangent = np.array([1.0, -1.0, 0.0])  # lies in it
    assert normal @ tangent == 0
    # The transformed tangent stays perpendicular to the normal transformed by N ...
    n_new = n3 @ normal
    assert (n_new @ (m3 @ tangent)) / np.linalg.norm(n_new) == pytest.approx(0.0, abs=1e-6)
    # ... but not to the normal transformed by M itself.
    wrong = m3 @ normal
    assert abs((wrong @ (m3 @ tangent)) / np.linalg.norm(wrong)) > 1.0


def test_normal_matrix_closed_form_and_rotation():
    np.testing.assert_allclose(T.normal_matrix(T.scale(2, 4, 8)), np.diag([0.5, 0.25, 0.125]))
    # Translation is ignored; for a rotation the normal matrix is the rotation itself.
    mv = T.translate(4, 5, 6) @ T.rotate(40, (1, 2, 3))
    np.testing.assert_allclose(T.normal_matrix(mv), mv[:3, :3], atol=1e-6)
    n = T.normal_matrix(mv)
    assert n.shape == (3, 3) and n.dtype == np.float32
    np.testing.assert_allclose(T.normal_matrix(mv[:3, :3]), n)


def test_normal_matrix_singular_raises():
    with pytest.raises(ShapeError, match="model_view.*invertible"):
        T.normal_matrix(T.scale(1, 0, 1))
    with pytest.raises(ShapeError, match="model_view"):
        T.normal_matrix(np.eye(2))
    with pytest.raises(ShapeError, match="model_view.*finite"):
        T.normal_matrix(np.full((4, 4), np.nan))


# --- transform_points, perspective_divide, viewport ---------------------------------------------

def test_transform_points_appends_w_and_matches_matrix_product():
    m = T.perspective(60, 1, 0.1, 10) @ T.translate(1, 2, 3)
    points = np.array([[0, 0, 0], [1, -1, -5], [0.5, 0.25, -2]], dtype=np.float32)
    out = T.transform_points(m, points)
    assert out.shape == (3, 4) and out.dtype == np.float32
    for row, p in zip(out, points):
        np.testing.assert_allclose(row, apply(m, p), rtol=1e-5, atol=1e-6)
    homogeneous = np.concatenate([points, np.ones((3, 1))], axis=1)
    np.testing.assert_allclose(T.transform_points(m, homogeneous), out)
    # w = 0 rows are directions: translation does not move them.
    np.testing.assert_allclose(T.transform_points(T.translate(1, 2, 3), [[1, 0, 0, 0]]),
                               [[1, 0, 0, 0]])


def test_transform_points_empty():
    assert T.transform_points(T.identity(), np.zeros((0, 3))).shape == (0, 4)


def test_perspective_divide():
    ndc = T.perspective_divide([[2, -4, 1, 2], [1, 1, 1, 1]])
    np.testing.assert_allclose(ndc, [[1, -2, 0.5], [1, 1, 1]])
    assert ndc.dtype == np.float32
    with pytest.raises(ShapeError, match="w = 0"):
        T.perspective_divide([[1, 1, 1, 1], [1, 1, 1, 0]])
    with pytest.raises(ShapeError, match="clip"):
        T.perspective_divide([[1, 1, 1]])


def test_viewport_transform_corners():
    corners = [[-1, -1, -1], [1, -1, 0], [-1, 1, 0.5], [1, 1, 1]]
    out = T.viewport_transform(corners, 10, 20, 640, 480)
    np.testing.assert_allclose(
        out, [[10, 20, 0], [650, 20, 0.5], [10, 500, 0.75], [650, 500, 1]], atol=1e-6
    )
    assert out.dtype == np.float32 and out.shape == (4, 3)


def test_viewport_transform_depth_range():
    # §13.8: z_w = (z_ndc (f − n) + (f + n)) / 2; reversed ranges allowed.
    out = T.viewport_transform([[0, 0, -1], [0, 0, 1], [0, 0, 0]], 0, 0, 2, 2, near=0.2, far=0.6)
    np.testing.assert_allclose(out[:, 2], [0.2, 0.6, 0.4], atol=1e-6)
    out = T.viewport_transform([[0, 0, -1], [0, 0, 1]], 0, 0, 2, 2, near=1.0, far=0.0)
    np.testing.assert_allclose(out[:, 2], [1.0, 0.0])
    np.testing.assert_allclose(out[:, :2], [[1, 1], [1, 1]])  # NDC centre is the pixel corner


def test_full_chain_centre_of_view_lands_in_window_centre():
    mvp = T.perspective(60, 4 / 3, 0.1, 100) @ T.look_at((2, 3, 4), (1, 1, 1), (0, 1, 0))
    clip = T.transform_points(mvp, [[1, 1, 1]])
    window = T.viewport_transform(T.perspective_divide(clip), 0, 0, 640, 480)
    np.testing.assert_allclose(window[0, :2], [320, 240], atol=1e-3)
    assert 0 < window[0, 2] < 1


# --- bad input ----------------------------------------------------------------------------------

def test_errors_are_parvo_and_value_errors():
    assert issubclass(ShapeError, ParvoError) and issubclass(ShapeError, ValueError)


@pytest.mark.parametrize(
    "call, pattern",
    [
        # non-finite and non-numbers
        (lambda: T.translate(math.nan, 0, 0), r"x must be finite, got nan"),
        (lambda: T.translate(0, math.inf, 0), r"y must be finite"),
        (lambda: T.translate("1", 0, 0), r"x must be a real number"),
        (lambda: T.translate(1), r"translate takes three numbers"),
        (lambda: T.translate(1, 2), r"translate takes x, y and z together"),
        (lambda: T.translate((1, 2)), r"x must be a sequence of 3"),
        (lambda: T.scale(1, 2), r"scale takes x, y and z together"),
        (lambda: T.scale(math.nan), r"x must be finite"),
        (lambda: T.scale((1, 2, 3, 4)), r"x must be a sequence of 3"),
        (lambda: T.rotate(math.inf, (0, 0, 1)), r"angle_degrees must be finite"),
        (lambda: T.rotate(True, (0, 0, 1)), r"angle_degrees must be a real number"),
        (lambda: T.rotate(30, (0, 0, 0)), r"axis must have non-zero length"),
        (lambda: T.rotate(30, (0, 0)), r"axis must be a sequence of 3"),
        (lambda: T.rotate(30, (0, math.nan, 1)), r"axis must be finite"),
        (lambda: T.rotate_x(math.nan), r"angle_degrees must be finite"),
        # look_at
        (lambda: T.look_at((1, 2, 3), (1, 2, 3), (0, 1, 0)), r"eye and target must differ"),
        (lambda: T.look_at((0, 0, 0), (0, 5, 0), (0, 1, 0)), r"up must not be parallel"),
        (lambda: T.look_at((0, 0, 0), (0, 5, 0), (0, -3, 0)), r"up must not be parallel"),
        (lambda: T.look_at((0, 0, 0), (0, 0, -1), (0, 0, 0)), r"up must have non-zero length"),
        (lambda: T.look_at((0, 0, math.nan), (0, 0, -1), (0, 1, 0)), r"eye must be finite"),
        (lambda: T.look_at((0, 0, 0), (0, 0), (0, 1, 0)), r"target must be a sequence of 3"),
        # perspective
        (lambda: T.perspective(0, 1, 0.1, 10), r"fovy_degrees must be in the open interval \(0, 180\), got 0"),
        (lambda: T.perspective(180, 1, 0.1, 10), r"fovy_degrees must be in .*got 180"),
        (lambda: T.perspective(-10, 1, 0.1, 10), r"fovy_degrees"),
        (lambda: T.perspective(math.nan, 1, 0.1, 10), r"fovy_degrees must be finite"),
        (lambda: T.perspective(60, 0, 0.1, 10), r"aspect must be > 0.*got 0"),
        (lambda: T.perspective(60, -1, 0.1, 10), r"aspect must be > 0"),
        (lambda: T.perspective(60, math.inf, 0.1, 10), r"aspect must be finite"),
        (lambda: T.perspective(60, 1, 0, 10), r"near must be > 0.*got 0"),
        (lambda: T.perspective(60, 1, -1, 10), r"near must be > 0"),
        (lambda: T.perspective(60, 1, 1, 1), r"far must be > near, got near=1.0, far=1.0"),
        (lambda: T.perspective(60, 1, 2, 1), r"far must be > near"),
        (lambda: T.perspective(60, 1, 0.1, math.inf), r"far must be finite"),
        # frustum
        (lambda: T.frustum(1, 1, -1, 1, 1, 10), r"left and right must differ"),
        (lambda: T.frustum(-1, 1, 2, 2, 1, 10), r"bottom and top must differ"),
        (lambda: T.frustum(-1, 1, -1, 1, 0, 10), r"near must be > 0"),
        (lambda: T.frustum(-1, 1, -1, 1, 5, 5), r"far must be > near"),
        (lambda: T.frustum(-1, math.nan, -1, 1, 1, 10), r"right must be finite"),
        # ortho
        (lambda: T.ortho(-1, -1, -1, 1, -1, 1), r"left and right must differ"),
        (lambda: T.ortho(-1, 1, 0, 0, -1, 1), r"bottom and top must differ"),
        (lambda: T.ortho(-1, 1, -1, 1, 3, 3), r"near and far must differ"),
        (lambda: T.ortho(-1, 1, -1, 1, -1, math.inf), r"far must be finite"),
        # transform_points
        (lambda: T.transform_points(np.eye(3), [[0, 0, 0]]), r"matrix must be .*\(4, 4\)"),
        (lambda: T.transform_points(np.eye(4), [0, 0, 0]), r"points must be .*\(N, 3\) or \(N, 4\)"),
        (lambda: T.transform_points(np.eye(4), [[0, 0]]), r"points must be"),
        (lambda: T.transform_points(np.eye(4), [[0, math.nan, 0]]), r"points must be finite, row 0"),
        (lambda: T.transform_points(np.full((4, 4), np.inf), [[0, 0, 0]]), r"matrix must be finite"),
        # viewport_transform
        (lambda: T.viewport_transform([[0, 0, 0, 1]], 0, 0, 4, 4), r"ndc must be .*\(N, 3\)"),
        (lambda: T.viewport_transform([[0, 0, 0]], 0, 0, -4, 4), r"width must be >= 0, got -4"),
        (lambda: T.viewport_transform([[0, 0, 0]], 0, 0, 4, -1), r"height must be >= 0"),
        (lambda: T.viewport_transform([[0, 0, 0]], math.nan, 0, 4, 4), r"x must be finite"),
        (lambda: T.viewport_transform([[0, 0, 0]], 0, 0, 4, 4, near=-0.5), r"near must be in the depth range \[0, 1\]"),
        (lambda: T.viewport_transform([[0, 0, 0]], 0, 0, 4, 4, far=2), r"far must be in the depth range"),
    ],
)
def test_bad_input_raises_clear_error(call, pattern):
    with pytest.raises(ShapeError, match=pattern):
        call()
