"""Scenes: objects (a mesh, a material, a transform) under lights, seen by a camera.

    scene = Scene([Object(plane(20), BlinnPhong(base_color=0.6)),
                   Object(uv_sphere(), Phong(base_color=(0.8, 0.2, 0.2)), position=(0, 1, 0)),
                   Object(teapot(), Toon(base_color=(0.2, 0.6, 0.9)), position=(2, 0, 0),
                          outline=dict(width=2))],
                  lights=[PointLight((4, 6, 5)), AmbientLight(intensity=0.1)],
                  camera=Camera(eye=(0, 2, 6), target=(0, 0.8, 0)))
    image = parvo.render(scene, 640, 480)

An :class:`Object` is one draw call of a built-in program (:mod:`parvo.shading.programs`): its
mesh's arrays as attributes, its transform as the model matrix, its material's channels and
options as uniforms. It is called ``Object`` as in Blender and three.js (``Object3D``); it has
no children (a scene is a flat list, not a graph: give each object its world transform).
:func:`parvo.render` draws a :class:`Scene` and returns a :class:`parvo.Image`.

Everything is checked when made, and everything a render needs is checked again before it
draws anything, naming the object (``scene.objects[2]``) that is wrong.
"""

import numpy as np

from .. import transforms as T
from ..errors import ShapeError, StateError
from ..shading.lights import AmbientLight, DirectionalLight, check_lights
from ..shading.materials import Material, as_material
from ..shading.outlines import mesh_edges
from .camera import Camera
from .materials import SHADING_MODES, BlinnPhong, shading_program
from .mesh import Mesh

__all__ = ["Object", "Scene", "default_lights", "OUTLINE_DEFAULTS"]

#: The outline settings an object accepts, with their defaults (see parvo.shading.draw_outlines).
OUTLINE_DEFAULTS = {
    "width": 2.0,
    "color": (0.0, 0.0, 0.0, 1.0),
    "silhouettes": True,
    "creases": True,
    "boundaries": True,
    "crease_degrees": 45.0,
}


def default_lights():
    """The lights of a scene made with ``lights=None``: a white key light from the upper right
    front (a :class:`DirectionalLight` travelling along (-1, -2, -1)) and an ambient 0.1."""
    return [DirectionalLight(direction=(-1.0, -2.0, -1.0)), AmbientLight(intensity=0.1)]


# ---------------------------------------------------------------------------------------------
# Argument checks
# ---------------------------------------------------------------------------------------------

def _rgba(owner, name, value):
    c = np.asarray(value)
    if isinstance(value, (bool, np.bool_)) or c.dtype.kind not in "iuf" or \
            c.shape not in ((3,), (4,)):
        raise ShapeError(f"{owner}: {name} must be 3 or 4 numbers (RGB or RGBA in [0, 1]), "
                         f"got {value!r}")
    c = c.astype(np.float32)
    if not np.all(np.isfinite(c)) or np.any(c < 0) or np.any(c > 1):
        raise ShapeError(f"{owner}: {name} must be finite and in [0, 1], got {value!r}")
    return np.r_[c, np.float32(1.0)] if len(c) == 3 else c


def _model_matrix(owner, value):
    """A finite affine (4, 4) float32 with an invertible upper 3x3, or a ShapeError."""
    m = np.asarray(value)
    if m.shape != (4, 4) or m.dtype.kind not in "iuf" or not np.all(np.isfinite(m)):
        raise ShapeError(f"{owner}: transform must be a finite (4, 4) matrix, got "
                         f"{'shape ' + str(m.shape) if m.ndim else repr(value)}")
    m = m.astype(np.float64)
    if not np.allclose(m[3], (0.0, 0.0, 0.0, 1.0)):
        raise ShapeError(f"{owner}: transform must be affine (last row 0 0 0 1), got last row "
                         f"{m[3].tolist()}")
    if abs(np.linalg.det(m[:3, :3])) < 1e-12:
        raise ShapeError(f"{owner}: transform's upper 3x3 is singular (a zero scale?), so the "
                         "object would be flat and its normals undefined")
    return m.astype(np.float32)


def _rotation(owner, value):
    """Euler angles (x, y, z) in degrees, or a (3, 3) rotation matrix, as a (4, 4) matrix."""
    r = np.asarray(value)
    if r.dtype.kind in "iuf" and r.shape == (3,):
        if not np.all(np.isfinite(r)):
            raise ShapeError(f"{owner}: rotation angles must be finite, got {value!r}")
        # X first, then Y, then Z (Blender's default "XYZ" order): R = Rz Ry Rx.
        return T.rotate_z(r[2]).astype(np.float64) @ T.rotate_y(r[1]) @ T.rotate_x(r[0])
    if r.dtype.kind in "iuf" and r.shape == (3, 3) and np.all(np.isfinite(r)):
        r = r.astype(np.float64)
        if not np.allclose(r @ r.T, np.eye(3), atol=1e-5) or np.linalg.det(r) < 0:
            raise ShapeError(f"{owner}: a rotation matrix must be orthonormal with determinant "
                             "+1 (use scale for mirroring)")
        m = np.eye(4)
        m[:3, :3] = r
        return m
    raise ShapeError(f"{owner}: rotation must be 3 angles in degrees (about x, then y, then z) "
                     f"or a (3, 3) rotation matrix, got {value!r}")


def _scale(owner, value):
    s = np.asarray(value)
    if isinstance(value, (bool, np.bool_)) or s.dtype.kind not in "iuf" or \
            s.shape not in ((), (3,)) or not np.all(np.isfinite(s)):
        raise ShapeError(f"{owner}: scale must be a number or 3 numbers (x, y, z), got "
                         f"{value!r}")
    s = np.broadcast_to(s.astype(np.float64), (3,))
    if np.any(s == 0):
        raise ShapeError(f"{owner}: scale factors must be non-zero (a zero scale flattens the "
                         f"object), got {value!r}")
    return np.diag([*s, 1.0])


def _outline(owner, value):
    if value is None or value is False:
        return None
    if value is True:
        value = {}
    if not isinstance(value, dict):
        raise ShapeError(f"{owner}: outline must be None, True or a dict of "
                         f"{', '.join(OUTLINE_DEFAULTS)}, got {type(value).__name__}")
    unknown = set(value) - set(OUTLINE_DEFAULTS)
    if unknown:
        raise StateError(f"{owner}: unknown outline parameter(s) {sorted(unknown)}; accepted: "
                         f"{', '.join(OUTLINE_DEFAULTS)}")
    out = dict(OUTLINE_DEFAULTS, **value)
    try:
        width = T._number("width", out["width"])
        degrees = T._number("crease_degrees", out["crease_degrees"])
    except ShapeError as error:
        raise ShapeError(f"{owner}: outline {error}") from None
    if width < 1.0:
        raise ShapeError(f"{owner}: outline width must be >= 1 pixel, got {width!r}")
    if not 0.0 <= degrees <= 180.0:
        raise ShapeError(f"{owner}: outline crease_degrees must be in [0, 180], got {degrees!r}")
    out["width"], out["crease_degrees"] = width, degrees
    out["color"] = _rgba(owner, "outline color", out["color"])
    for name in ("silhouettes", "creases", "boundaries"):
        if not isinstance(out[name], (bool, np.bool_)):
            raise ShapeError(f"{owner}: outline {name} must be True or False, got "
                             f"{out[name]!r}")
        out[name] = bool(out[name])
    return out


def _check_uvs(owner, mesh, material):
    """A textured material needs the mesh's texture coordinates: say so before drawing."""
    if material.textures and mesh.uvs is None:
        channels = ", ".join(material.textures)
        raise ShapeError(f"{owner}: the material's {channels} "
                         f"{'is a' if len(material.textures) == 1 else 'are'} parvo.Texture, "
                         "sampled at the mesh's texture coordinates, but the mesh has none "
                         "(mesh.uvs is None); give the mesh uvs (the primitives have them, "
                         "Mesh(..., uvs=...), a file with texture coordinates) or use constant "
                         "colours")


# ---------------------------------------------------------------------------------------------
# Objects
# ---------------------------------------------------------------------------------------------

class Object:
    """A mesh drawn with a material, placed in the world by a transform.

    Parameters
    ----------
    mesh : Mesh
    material : Material, a material kind (BlinnPhong, Phong, Toon, Gooch, Unlit), a dict of
        :class:`~parvo.shading.Material` parameters, or None (a grey ``BlinnPhong()``)
    transform : (4, 4) array_like, optional
        The model matrix, object to world (affine, invertible). Or give ``position``,
        ``rotation`` and ``scale`` instead, which make ``translate @ rotate @ scale``:
    position : (3,) float, default the origin
    rotation : 3 angles in degrees (about x, then y, then z: ``Rz @ Ry @ Rx``), or a (3, 3)
        rotation matrix; default none
    scale : float or (3,) float, default 1
        Negative factors mirror the object; its triangles are then drawn clockwise-front, as
        ``glFrontFace(GL_CW)`` would, so culling and outlines still see its outside.
    shading : "phong" (default), "gouraud", "flat" or "faceted"
        Where the lighting of a lit material (BlinnPhong, Phong, a plain Material) runs: the
        built-in program of that name. Toon and Gooch always light per fragment and take only
        ``"phong"``; Unlit ignores it.
    outline : None, True or dict, optional
        Toon outlines drawn over the rendered scene (:func:`parvo.shading.draw_outlines`):
        ``width`` (pixels, default 2), ``color`` (default black), ``silhouettes``,
        ``creases``, ``boundaries`` (default all True), ``crease_degrees`` (default 45).
    name : str, optional
        Shown in messages and ``repr``.

    Attributes
    ----------
    mesh, material, shading, outline, name
    transform : (4, 4) float32
        The model matrix; assign a new one to move the object.

    Raises
    ------
    StateError
        For an unknown parameter, shading mode or outline setting (the message lists the
        accepted ones), or ``transform`` given together with position, rotation or scale.
    ShapeError
        For a value of the wrong shape or range, or a textured material on a mesh without
        texture coordinates.
    """

    PARAMETERS = ("mesh", "material", "transform", "position", "rotation", "scale", "shading",
                  "outline", "name")

    def __init__(self, mesh, material=None, transform=None, *, position=None, rotation=None,
                 scale=None, shading="phong", outline=None, name=None, **unknown):
        owner = "Object" if name is None else f"Object {name!r}"
        if unknown:
            raise StateError(f"{owner}: unknown parameter(s) {sorted(unknown)}; accepted: "
                             f"{', '.join(self.PARAMETERS)}")
        if name is not None and not isinstance(name, str):
            raise ShapeError(f"Object: name must be a string, got {name!r}")
        self.name = name
        if not isinstance(mesh, Mesh):
            raise ShapeError(f"{owner}: mesh must be a parvo.scene.Mesh, got "
                             f"{type(mesh).__name__}")
        self.mesh = mesh
        if material is None:
            material = BlinnPhong()
        elif not isinstance(material, (Material, dict)):
            raise ShapeError(f"{owner}: material must be a Material (BlinnPhong, Phong, Toon, "
                             f"Gooch, Unlit, parvo.shading.Material) or a dict of Material "
                             f"parameters, got {type(material).__name__}")
        self.material = as_material(material)
        if shading not in SHADING_MODES:
            raise StateError(f"{owner}: shading {shading!r} is not accepted; use one of "
                             f"{SHADING_MODES}")
        self.shading = shading
        shading_program(self.material, shading, owner)  # the material takes this mode
        _check_uvs(owner, self.mesh, self.material)
        self.outline = _outline(owner, outline)

        # The model matrix: given, or made of position, rotation and scale
        parts = {"position": position, "rotation": rotation, "scale": scale}
        if transform is not None:
            given = sorted(k for k, v in parts.items() if v is not None)
            if given:
                raise StateError(f"{owner}: give either transform or position/rotation/scale, "
                                 f"not both (got transform and {', '.join(given)})")
            self.transform = transform
        else:
            m = np.eye(4)
            if position is not None:
                try:
                    m = T.translate(T._vector3("position", position)).astype(np.float64)
                except ShapeError as error:
                    raise ShapeError(f"{owner}: {error}") from None
            if rotation is not None:
                m = m @ _rotation(owner, rotation)
            if scale is not None:
                m = m @ _scale(owner, scale)
            self.transform = m
        self._edges = None

    # -- Placement -------------------------------------------------------------------------------

    @property
    def transform(self):
        """The model matrix, object to world, (4, 4) float32."""
        return self._transform

    @transform.setter
    def transform(self, value):
        self._transform = _model_matrix(self._owner(), value)

    @property
    def mirrored(self):
        """Whether the transform mirrors (negative determinant): the front faces turn clockwise."""
        return bool(np.linalg.det(self._transform[:3, :3].astype(np.float64)) < 0.0)

    def bounds(self):
        """The world-space axis-aligned box around the transformed mesh, ``(lower, upper)``."""
        lo, hi = self.mesh.bounds()
        corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        world = corners @ self._transform.astype(np.float64).T
        return world[:, :3].min(axis=0), world[:, :3].max(axis=0)

    # -- What a render needs ---------------------------------------------------------------------

    def check(self, owner=None):
        """Check the object as it is now (its attributes may have been reassigned), naming it
        ``owner`` in messages; returns ``(program, options, two_sided)`` for the draw."""
        owner = owner or self._owner()
        if not isinstance(self.mesh, Mesh):
            raise ShapeError(f"{owner}: mesh must be a parvo.scene.Mesh, got "
                             f"{type(self.mesh).__name__}")
        if not isinstance(self.material, Material):
            raise ShapeError(f"{owner}: material must be a Material, got "
                             f"{type(self.material).__name__}")
        result = shading_program(self.material, self.shading, owner)
        _check_uvs(owner, self.mesh, self.material)
        return result

    def edges(self):
        """The mesh's edges for outlines (:func:`parvo.shading.mesh_edges`), computed once per
        mesh and crease angle and kept (a mesh changed in place needs ``obj.mesh = mesh.copy()``
        for its outlines to follow)."""
        degrees = self.outline["crease_degrees"] if self.outline else OUTLINE_DEFAULTS[
            "crease_degrees"]
        if self._edges is None or self._edges[0] is not self.mesh or self._edges[1] != degrees:
            self._edges = (self.mesh, degrees, mesh_edges(self.mesh, degrees))
        return self._edges[2]

    def _owner(self):
        return "Object" if self.name is None else f"Object {self.name!r}"

    def __repr__(self):
        name = "" if self.name is None else f"{self.name!r}, "
        outline = ", outline" if self.outline else ""
        return (f"Object({name}{self.mesh!r}, {type(self.material).__name__}, "
                f"shading={self.shading!r}{outline})")


# ---------------------------------------------------------------------------------------------
# Scenes
# ---------------------------------------------------------------------------------------------

class Scene:
    """Objects, lights, a camera and a background colour: what :func:`parvo.render` draws.

    Parameters
    ----------
    objects : sequence of Object (or Mesh, drawn with the default material), optional
    lights : sequence of lights, or None
        :class:`~parvo.shading.DirectionalLight`, ``PointLight``, ``SpotLight`` and
        ``AmbientLight``, world space, any number. ``None`` gives :func:`default_lights` (a
        white key light and a little ambient); ``[]`` is darkness, where only emission and
        Unlit materials show.
    camera : Camera, optional
        Without one, :func:`parvo.render` frames the objects' bounding box
        (:meth:`Camera.framing`).
    background : RGB or RGBA in [0, 1], default a pale sky blue
        The clear colour.

    Attributes
    ----------
    objects : list of Object
    lights : list of lights
    camera : Camera or None
    background : (4,) float32

    Raises
    ------
    StateError
        For an unknown parameter (the message lists the accepted ones).
    ShapeError
        For an object, light, camera or colour of the wrong kind.
    """

    PARAMETERS = ("objects", "lights", "camera", "background")

    def __init__(self, objects=(), lights=None, camera=None, background=(0.62, 0.74, 0.88),
                 **unknown):
        if unknown:
            raise StateError(f"Scene: unknown parameter(s) {sorted(unknown)}; accepted: "
                             f"{', '.join(self.PARAMETERS)}")
        if isinstance(objects, (Object, Mesh)):
            objects = [objects]
        if isinstance(objects, (str, bytes, dict)) or not hasattr(objects, "__iter__"):
            raise ShapeError(f"Scene: objects must be a sequence of Objects, got "
                             f"{type(objects).__name__}")
        self.objects = []
        for obj in objects:
            self.add(obj)
        self.lights = _lights(default_lights() if lights is None else lights)
        if camera is not None and not isinstance(camera, Camera):
            raise ShapeError(f"Scene: camera must be a parvo.Camera, got {type(camera).__name__}")
        self.camera = camera
        self.background = _rgba("Scene", "background", background)

    def add(self, obj, *args, **kwargs):
        """Add an object and return it; a Mesh is wrapped as ``Object(mesh, *args, **kwargs)``."""
        if isinstance(obj, Mesh):
            obj = Object(obj, *args, **kwargs)
        elif args or kwargs:
            raise ShapeError("Scene.add: extra arguments are for wrapping a Mesh in an Object")
        if not isinstance(obj, Object):
            raise ShapeError(f"Scene: objects[{len(self.objects)}] must be a parvo.Object (or a "
                             f"Mesh), got {type(obj).__name__}")
        self.objects.append(obj)
        return obj

    def bounds(self):
        """The world-space box around every object, ``(lower, upper)`` (3,) float64."""
        if not self.objects:
            raise ShapeError("Scene: an empty scene has no bounds")
        boxes = [obj.bounds() for obj in self.objects]
        return (np.min([lo for lo, _ in boxes], axis=0), np.max([hi for _, hi in boxes], axis=0))

    def check(self):
        """Check everything :func:`parvo.render` needs, naming what is wrong; returns the
        ``(program, options, two_sided)`` of each object."""
        self.lights = _lights(self.lights)
        if self.camera is not None and not isinstance(self.camera, Camera):
            raise ShapeError(f"Scene: camera must be a parvo.Camera, got "
                             f"{type(self.camera).__name__}")
        self.background = _rgba("Scene", "background", self.background)
        out = []
        for i, obj in enumerate(self.objects):
            if not isinstance(obj, Object):
                raise ShapeError(f"scene.objects[{i}] must be a parvo.Object, got "
                                 f"{type(obj).__name__}")
            label = f"scene.objects[{i}]" + ("" if obj.name is None else f" ({obj.name!r})")
            out.append(obj.check(label))
        return out

    def __len__(self):
        return len(self.objects)

    def __iter__(self):
        return iter(self.objects)

    def __repr__(self):
        return (f"Scene({len(self.objects)} objects, {len(self.lights)} lights, "
                f"camera={self.camera!r})")


def _lights(lights):
    return check_lights(lights, "Scene: ")
