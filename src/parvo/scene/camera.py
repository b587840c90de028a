"""Cameras: where the eye is, where it looks, and how it projects (the view and projection).

A :class:`Camera` is ``gluLookAt`` plus ``gluPerspective`` or ``glOrtho``, held together::

    camera = Camera(eye=(0, 2, 6), target=(0, 0.8, 0), fov=45)
    camera.view                      # (4, 4) world -> eye, parvo.transforms.look_at
    camera.projection(640 / 480)     # (4, 4) eye -> clip, for an image of that aspect ratio

The image's aspect ratio is not part of the camera: the same camera renders any image size,
with ``fov`` (perspective) or ``ortho_height`` (orthographic) the vertical extent and the
horizontal one following from the aspect ratio, as ``gluPerspective`` has it.

Cameras are checked when made: an eye equal to its target (no view direction), an ``up``
parallel to the view direction (no roll), a field of view outside (0, 180), or depth planes
out of order raise a :class:`~parvo.ShapeError` saying which.
"""

import numpy as np

from .. import transforms as T
from ..errors import ShapeError, StateError

__all__ = ["Camera", "PROJECTIONS"]

#: The projections a :class:`Camera` accepts.
PROJECTIONS = ("perspective", "orthographic")


class Camera:
    """A camera at ``eye`` looking at ``target``, with a perspective or orthographic projection.

    Parameters
    ----------
    eye : (3,) float, default (0, 0, 5)
        The camera's position, world space.
    target : (3,) float, default the origin
        The point it looks at (must differ from ``eye``).
    up : (3,) float, default (0, 1, 0)
        Which way is up in the image; any length, not parallel to ``target - eye`` (for a camera
        looking straight down, give e.g. ``up=(0, 0, -1)``).
    fov : float in (0, 180), default 45
        Perspective: the vertical field of view in degrees (``gluPerspective``'s fovy).
    near, far : float, default 0.1 and 100
        Distances of the depth planes from the eye along the view direction; ``0 < near < far``
        for a perspective camera, ``near < far`` for an orthographic one.
    projection : "perspective" (default) or "orthographic"
    ortho_height : float > 0, default 2
        Orthographic: the height of the view volume in world units (its width is
        ``ortho_height * aspect``), centred on the view direction.

    Attributes
    ----------
    eye, target, up : (3,) float64
    fov, near, far, ortho_height : float
    projection_type : str
        ``"perspective"`` or ``"orthographic"`` (:meth:`projection` is the matrix).

    Raises
    ------
    StateError
        For an unknown parameter or projection (the message lists the accepted ones).
    ShapeError
        For a value out of range, ``eye == target``, or ``up`` parallel to the view direction.

    Examples
    --------
    >>> cam = Camera(eye=(0, 0, 5), target=(0, 0, 0))
    >>> cam.view[2, 3]          # the target is 5 units down -z
    np.float32(-5.0)
    >>> cam.projection(2.0).shape
    (4, 4)
    """

    PARAMETERS = ("eye", "target", "up", "fov", "near", "far", "projection", "ortho_height")

    def __init__(self, eye=(0.0, 0.0, 5.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0),
                 fov=45.0, near=0.1, far=100.0, projection="perspective", ortho_height=2.0,
                 **unknown):
        if unknown:
            raise StateError(f"Camera: unknown parameter(s) {sorted(unknown)}; accepted: "
                             f"{', '.join(self.PARAMETERS)}")
        if projection not in PROJECTIONS:
            raise StateError(f"Camera: projection {projection!r} is not accepted; use one of "
                             f"{PROJECTIONS}")
        self.projection_type = projection
        self.eye = _vector("eye", eye)
        self.target = _vector("target", target)
        self.up = _vector("up", up)
        self.fov = _number("fov", fov)
        self.near = _number("near", near)
        self.far = _number("far", far)
        self.ortho_height = _number("ortho_height", ortho_height)

        # Check the view: a direction to look in, and a roll
        if np.array_equal(self.eye, self.target):
            raise ShapeError(f"Camera: eye and target are the same point "
                             f"{tuple(self.eye.tolist())}, so there is no direction to look "
                             "in; move the eye or the target")
        try:
            T.look_at(self.eye, self.target, self.up)
        except ShapeError as error:
            hint = ""
            if "parallel" in str(error):
                hint = ("; give an up across the view direction (a camera looking straight "
                        "down could take up=(0, 0, -1))")
            raise ShapeError(f"Camera: {error}{hint}") from None

        # Check the projection
        if not 0.0 < self.fov < 180.0:
            raise ShapeError(f"Camera: fov is the vertical field of view in degrees and must "
                             f"be in (0, 180), got {self.fov!r}")
        if self.projection_type == "perspective" and not self.near > 0.0:
            raise ShapeError(f"Camera: near must be > 0 for a perspective camera (the eye "
                             f"cannot see at distance 0), got {self.near!r}")
        if not self.far > self.near:
            raise ShapeError(f"Camera: far must be greater than near, got near={self.near!r}, "
                             f"far={self.far!r}")
        if not self.ortho_height > 0.0:
            raise ShapeError(f"Camera: ortho_height must be > 0, got {self.ortho_height!r}")

    # -- Matrices --------------------------------------------------------------------------------

    @property
    def view(self):
        """The world-to-eye matrix, (4, 4) float32 (:func:`parvo.transforms.look_at`)."""
        return T.look_at(self.eye, self.target, self.up)

    @property
    def orthographic(self):
        """Whether the projection is orthographic."""
        return self.projection_type == "orthographic"

    def projection(self, aspect):
        """The eye-to-clip matrix for an image of ``aspect`` = width / height, (4, 4) float32.

        ``gluPerspective(fov, aspect, near, far)``, or ``glOrtho`` with the view volume
        ``ortho_height`` high and ``ortho_height * aspect`` wide, centred on the view axis.
        """
        aspect = _number("aspect", aspect)
        if not aspect > 0.0:
            raise ShapeError(f"Camera: aspect (width / height) must be > 0, got {aspect!r}")
        if self.orthographic:
            half_h = self.ortho_height / 2.0
            half_w = half_h * aspect
            return T.ortho(-half_w, half_w, -half_h, half_h, self.near, self.far)
        return T.perspective(self.fov, aspect, self.near, self.far)

    def view_projection(self, aspect):
        """``projection(aspect) @ view``: world to clip, (4, 4) float32."""
        return (self.projection(aspect).astype(np.float64) @ self.view).astype(np.float32)

    # -- New cameras from this one ---------------------------------------------------------------

    def with_params(self, **changes):
        """A camera like this one with some parameters changed: ``cam.with_params(eye=...)``."""
        params = {name: getattr(self, name) for name in self.PARAMETERS if name != "projection"}
        params["projection"] = self.projection_type
        params.update(changes)
        return Camera(**params)

    @classmethod
    def framing(cls, lower, upper, direction=(0.0, 0.35, 1.0), fov=45.0, margin=1.1, **params):
        """A perspective camera that sees the whole box ``lower``..``upper``.

        The camera looks at the box's centre from ``direction`` (the way from the centre to the
        eye), far enough that the box's bounding sphere, enlarged by ``margin``, fits the
        vertical field of view ``fov``. Other ``params`` are passed to :class:`Camera`; the
        depth planes default to just around the sphere.
        """
        lower, upper = _vector("lower", lower), _vector("upper", upper)
        direction = _vector("direction", direction)
        length = float(np.linalg.norm(direction))
        if length == 0.0:
            raise ShapeError("Camera.framing: direction must be non-zero")
        centre = (lower + upper) / 2.0
        radius = max(float(np.linalg.norm(upper - lower)) / 2.0, 1e-3) * float(margin)
        distance = radius / np.sin(np.radians(_number("fov", fov)) / 2.0)
        params.setdefault("near", max(distance - radius, distance * 1e-3))
        params.setdefault("far", distance + radius)
        up = params.pop("up", (0.0, 1.0, 0.0))
        if np.linalg.norm(np.cross(direction / length, _vector("up", up))) < 1e-6:
            up = (0.0, 0.0, -1.0)  # looking straight down or up: image up along -z
        return cls(eye=centre + direction / length * distance, target=centre, up=up, fov=fov,
                   **params)

    def __repr__(self):
        def v(a):
            return tuple(float(x) for x in np.round(a, 6))
        extent = (f"fov={self.fov:g}" if not self.orthographic
                  else f"ortho_height={self.ortho_height:g}")
        return (f"Camera(eye={v(self.eye)}, target={v(self.target)}, up={v(self.up)}, "
                f"{extent}, near={self.near:g}, far={self.far:g}, "
                f"projection={self.projection_type!r})")


def _vector(name, value):
    try:
        return T._vector3(name, value)
    except ShapeError as error:
        raise ShapeError(f"Camera: {error}") from None


def _number(name, value):
    try:
        return T._number(name, value)
    except ShapeError as error:
        raise ShapeError(f"Camera: {error}") from None
