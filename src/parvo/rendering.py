"""``render``: a :class:`~parvo.scene.Scene` to an :class:`Image`, one draw call per object.

    image = parvo.render(scene, 640, 480)
    image.save("scene.png")          # in Jupyter, the image shows itself
    np.asarray(image)                # (480, 640, 4) uint8, top row first

What a render does, in GL's terms:

1. Clear the colour buffer to the scene's background and the depth buffer to 1.
2. For each object, in order: ``parvo.draw`` with its material's built-in program
   (:mod:`parvo.shading.programs`), the uniforms of :func:`parvo.shading.uniforms` (the camera's
   view and projection, the object's transform, the lights packed into eye space once), depth
   test ``less``, back-face culling unless the material is two-sided, and ``front_face="cw"``
   for an object whose transform mirrors it.
3. Then the outlines of every object that has them (:func:`parvo.shading.draw_outlines`, depth
   test ``lequal`` over the finished depth buffer, so whatever is in front hides them).
   Draws are opaque: a material's alpha is written to the image, not blended.
4. With ``supersample=k``, all of it at k times the size, then each k x k block averaged
   (:meth:`Framebuffer.resolve`): antialiased edges, outlines k times wider to match.

(The module is ``parvo.rendering`` rather than ``parvo.render`` so that importing it never
replaces the function ``parvo.render`` with a module of the same name.)
"""

import io

import numpy as np

from .errors import ShapeError
from .framebuffer import Framebuffer, _check_size
from .pipeline import _expecting, _kernels_after_visibility, draw
from .scene.camera import Camera
from .scene.scene import Scene
from .shading.lights import pack_lights
from .shading.outlines import draw_outlines, outline_program
from .shading.programs import uniforms

__all__ = ["render", "Image"]

#: The largest supersampling factor :func:`render` accepts.
MAX_SUPERSAMPLE = 8


class Image:
    """A rendered image: an (H, W, 4) uint8 RGBA array, top row first, that saves and shows itself.

    Works wherever an array does (``np.asarray(image)``, ``image[y, x]``, ``image.shape``);
    ``image.array`` is the array itself. In Jupyter it displays as a PNG (``_repr_png_``).

    Parameters
    ----------
    framebuffer : Framebuffer
        What was rendered; the image is its colour buffer converted to 8 bits, as GL reads back
        RGBA8.
    stats : list of DrawStats, optional
        One per object, in scene order.
    outline_stats : list of OutlineStats or None, optional

    Attributes
    ----------
    array : (H, W, 4) uint8
    framebuffer : Framebuffer
        Float colour (``framebuffer.color``, window-oriented) and depth.
    stats, outline_stats : lists
    """

    def __init__(self, framebuffer, stats=None, outline_stats=None):
        if not isinstance(framebuffer, Framebuffer):
            raise ShapeError(f"Image: framebuffer must be a parvo.Framebuffer, got "
                             f"{type(framebuffer).__name__}")
        self.framebuffer = framebuffer
        self.array = framebuffer.to_array("uint8")
        self.stats = list(stats or [])
        self.outline_stats = list(outline_stats or [])

    # -- The array -------------------------------------------------------------------------------

    @property
    def width(self):
        return self.array.shape[1]

    @property
    def height(self):
        return self.array.shape[0]

    @property
    def shape(self):
        """(H, W, 4)."""
        return self.array.shape

    @property
    def dtype(self):
        return self.array.dtype

    def __array__(self, dtype=None, copy=None):
        a = self.array
        if dtype is not None and np.dtype(dtype) != a.dtype:
            if copy is False:
                raise ValueError(f"Image: converting uint8 to {np.dtype(dtype)} needs a copy")
            return a.astype(dtype)
        return a.copy() if copy else a

    def __getitem__(self, key):
        return self.array[key]

    def __len__(self):
        return self.height

    def to_array(self, dtype="uint8"):
        """A copy of the image, top row first: ``"uint8"`` (H, W, 4), or ``"float32"`` in [0, 1]
        from the float colour buffer (as :meth:`Framebuffer.to_array`)."""
        if dtype in ("uint8", np.uint8):
            return self.array.copy()
        return self.framebuffer.to_array(dtype)

    def depth(self):
        """The depth buffer, (H, W) float32 in [0, 1], top row first (1 where nothing was drawn)."""
        return self.framebuffer.depth_array()

    # -- Files and notebooks ---------------------------------------------------------------------

    def save(self, path):
        """Write the image as an 8-bit PNG (or any format Pillow knows by the suffix; formats
        without alpha, such as JPEG, get RGB). Returns ``path``."""
        from PIL import Image as PILImage

        image = PILImage.fromarray(self.array, "RGBA")
        if str(path).lower().endswith((".jpg", ".jpeg", ".bmp", ".ppm")):
            image = image.convert("RGB")
        image.save(path)
        return path

    def _repr_png_(self):
        from PIL import Image as PILImage

        buf = io.BytesIO()
        PILImage.fromarray(self.array, "RGBA").save(buf, format="PNG")
        return buf.getvalue()

    def __repr__(self):
        return f"Image({self.width}x{self.height}, RGBA uint8)"


def render(scene, width=640, height=480, *, camera=None, supersample=1):
    """Render ``scene`` into a new ``width`` x ``height`` image.

    Parameters
    ----------
    scene : Scene
    width, height : int
        Image size in pixels, 1 to 16384.
    camera : Camera, optional
        Instead of the scene's camera. With neither, the camera frames the objects' bounding
        box (:meth:`Camera.framing`); an empty scene without a camera gets ``Camera()``.
    supersample : int, default 1
        Render ``supersample`` times larger in each direction and average down: antialiasing,
        at ``supersample**2`` times the cost. At most 8.

    Returns
    -------
    Image
        (height, width, 4) uint8, top row first; ``image.framebuffer`` holds the float colour
        and the depth, ``image.stats`` each object's :class:`DrawStats`.

    Raises
    ------
    ShapeError, StateError
        For a bad size or a scene that cannot be drawn (the message names the object), before
        anything is drawn.
    """
    # Check everything before drawing anything
    if not isinstance(scene, Scene):
        raise ShapeError(f"render: scene must be a parvo.Scene, got {type(scene).__name__}")
    width, height = _check_size("width", width), _check_size("height", height)
    if isinstance(supersample, bool) or not isinstance(supersample, (int, np.integer)) or \
            not 1 <= supersample <= MAX_SUPERSAMPLE:
        raise ShapeError(f"render: supersample must be an integer from 1 to {MAX_SUPERSAMPLE}, "
                         f"got {supersample!r}")
    k = int(supersample)
    _check_size("width * supersample", width * k)
    _check_size("height * supersample", height * k)
    if camera is not None and not isinstance(camera, Camera):
        raise ShapeError(f"render: camera must be a parvo.Camera, got {type(camera).__name__}")
    draws = scene.check()
    camera = camera or scene.camera
    if camera is None:
        camera = Camera.framing(*scene.bounds()) if scene.objects else Camera()

    # The view, shared by every object
    fb = Framebuffer(width * k, height * k).clear(color=scene.background, depth=1.0)
    view = camera.view
    projection = camera.projection(width / height)
    lights = pack_lights(scene.lights, view)

    # The objects, one draw call each (with a cold compile cache, what the outlines' draws
    # call is compiled while a helper compiles the first object's fragment stage)
    stats = []
    outlined = any(obj.outline for obj in scene.objects)
    with _expecting(_kernels_after_visibility(outline_program, None) if outlined else []):
        for obj, (program, options, two_sided) in zip(scene.objects, draws):
            u = uniforms(view, projection, obj.transform, lights, obj.material, **options)
            stats.append(draw(fb, program, obj.mesh.attributes, obj.mesh.indices, u,
                              depth_test="less", cull_face=None if two_sided else "back",
                              front_face="cw" if obj.mirrored else "ccw"))

    # The outlines, over the finished depth buffer
    outline_stats = []
    view_projection = projection.astype(np.float64) @ view
    for obj, (_, _, two_sided) in zip(scene.objects, draws):
        if not obj.outline:
            outline_stats.append(None)
            continue
        o = obj.outline
        outline_stats.append(draw_outlines(
            fb, obj.edges(), (view_projection @ obj.transform).astype(np.float32),
            width=o["width"] * k, color=o["color"], silhouettes=o["silhouettes"],
            creases=o["creases"], boundaries=o["boundaries"],
            front_face="cw" if obj.mirrored else "ccw",
            cull_face=None if two_sided else "back"))

    if k > 1:
        fb = fb.resolve(k)
    return Image(fb, stats, outline_stats)
