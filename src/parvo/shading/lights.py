"""Lights: directional, point, spot and ambient, in world space; packed into eye space for shaders.

The light sources of OpenGL's fixed-function lighting (OpenGL 2.1, §2.14.1), which the lecture's
shading models are written for:

    DirectionalLight(direction, color, intensity)        the sun: parallel rays, no falloff
    PointLight(position, color, intensity, attenuation)  GL's 1 / (kc + kl d + kq d^2)
    SpotLight(position, direction, cutoff_degrees, exponent, color, intensity, attenuation)
    AmbientLight(color, intensity)                       light from everywhere, no direction

Any number of each. Positions and directions are given in world space; :func:`pack_lights`
takes them to eye space with the view matrix, where the lighting models of
:mod:`parvo.shading.models` work (the eye at the origin looking down -z), and packs them into
arrays a NumPy shader loops over (:class:`EyeLights`).

Conventions
-----------
- ``direction`` of a directional light or a spot light is the way the light *travels* (from the
  light into the scene): a sun overhead is ``direction=(0, -1, 0)``. The lighting models use the
  opposite, the unit vector ``l`` from the surface towards the light.
- ``color`` is linear RGB, ``intensity`` a non-negative multiplier; a light contributes
  ``color * intensity``.
- Spot lights follow GL's fixed-function rule (OpenGL 2.1, §2.14.1, the spotlight effect): with
  ``s`` the spot direction and ``l`` the direction to the light, the spot factor is
  ``max(-l . s, 0) ** exponent`` inside the cone ``-l . s >= cos(cutoff)`` and 0 outside it.
  ``exponent`` = 0 gives a hard-edged uniform cone, larger exponents concentrate the light
  towards the axis (and soften the edge, though the cutoff itself stays hard, as in GL). We chose
  GL's cutoff-and-exponent over a smooth inner/outer cone because it is the model the lecture
  and the GL specification define, and the one Mesa's fixed-function path computes.
- Attenuation of point and spot lights is GL's ``1 / (kc + kl d + kq d^2)`` with ``d`` the
  distance to the light; the default ``(1, 0, 0)`` is no attenuation, as in GL.
"""

from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from ..errors import ShapeError, StateError

__all__ = ["DirectionalLight", "PointLight", "SpotLight", "AmbientLight", "light", "LIGHT_KINDS",
           "EyeLights", "pack_lights", "DIRECTIONAL", "POINT", "SPOT"]

#: Codes of the light kinds in :attr:`EyeLights.kind`.
DIRECTIONAL, POINT, SPOT = 0, 1, 2


# ---------------------------------------------------------------------------------------------
# Argument checks
# ---------------------------------------------------------------------------------------------

def _vector3(owner, name, value):
    a = np.asarray(value)
    if a.shape != (3,) or a.dtype.kind not in "iuf":
        raise ShapeError(f"{owner}: {name} must be 3 real numbers, got {value!r}")
    a = a.astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise ShapeError(f"{owner}: {name} must be finite, got {value!r}")
    return a


def _direction(owner, name, value):
    a = _vector3(owner, name, value)
    length = float(np.linalg.norm(a))
    if length == 0.0:
        raise ShapeError(f"{owner}: {name} must have non-zero length (it is the direction the "
                         f"light travels), got {tuple(a.tolist())}")
    return a / length


def _color(owner, value):
    a = _vector3(owner, "color", value)
    if np.any(a < 0):
        raise ShapeError(f"{owner}: color must be non-negative linear RGB, got {value!r}")
    return a


def _scalar(owner, name, value, low=0.0, high=np.inf, low_open=False):
    if isinstance(value, (bool, np.bool_)) or np.ndim(value) != 0 or \
            np.asarray(value).dtype.kind not in "iuf":
        raise ShapeError(f"{owner}: {name} must be a real number, got {value!r}")
    x = float(value)
    ok = np.isfinite(x) and (x > low if low_open else x >= low) and x <= high
    if not ok:
        lo = "(" if low_open else "["
        raise ShapeError(f"{owner}: {name} must be in {lo}{low:g}, {high:g}], got {x!r}")
    return x


def _attenuation(owner, value):
    a = _vector3(owner, "attenuation", value)
    if np.any(a < 0) or not np.any(a > 0):
        raise ShapeError(f"{owner}: attenuation (constant, linear, quadratic) must be "
                         f"non-negative and not all zero, got {value!r}")
    return a


def _accepts(owner, unknown, accepted):
    if unknown:
        raise StateError(f"{owner}: unknown parameter(s) {sorted(unknown)}; accepted: "
                         f"{', '.join(accepted)}")


# ---------------------------------------------------------------------------------------------
# Light sources, world space
# ---------------------------------------------------------------------------------------------

class _Light:
    """Keyword checks shared by the light classes: unknown names list the accepted ones."""

    _params: tuple = ()

    def __repr__(self):
        fields = ", ".join(f"{p}={_fmt(getattr(self, p))}" for p in self._params)
        return f"{type(self).__name__}({fields})"

    def __eq__(self, other):
        return type(self) is type(other) and all(
            np.array_equal(getattr(self, p), getattr(other, p)) for p in self._params)

    __hash__ = None

    @property
    def radiance(self):
        """``color * intensity``, (3,) float64."""
        return self.color * self.intensity


def _fmt(v):
    return tuple(np.round(v, 6).tolist()) if isinstance(v, np.ndarray) else v


class DirectionalLight(_Light):
    """Parallel light travelling along ``direction`` (world space), no attenuation.

    Parameters
    ----------
    direction : (3,) float
        The way the light travels, any non-zero length: ``(0, -1, 0)`` shines straight down.
    color : (3,) float, default white
    intensity : float >= 0, default 1
    """

    _params = ("direction", "color", "intensity")

    def __init__(self, direction=(0.0, 0.0, -1.0), color=(1.0, 1.0, 1.0), intensity=1.0,
                 **unknown):
        _accepts("DirectionalLight", unknown, self._params)
        self.direction = _direction("DirectionalLight", "direction", direction)
        self.color = _color("DirectionalLight", color)
        self.intensity = _scalar("DirectionalLight", "intensity", intensity)


class PointLight(_Light):
    """Light from a point ``position`` (world space), attenuated as GL's 1 / (kc + kl d + kq d²).

    Parameters
    ----------
    position : (3,) float
    color : (3,) float, default white
    intensity : float >= 0, default 1
    attenuation : (constant, linear, quadratic), default (1, 0, 0): none
    """

    _params = ("position", "color", "intensity", "attenuation")

    def __init__(self, position=(0.0, 0.0, 0.0), color=(1.0, 1.0, 1.0), intensity=1.0,
                 attenuation=(1.0, 0.0, 0.0), **unknown):
        _accepts("PointLight", unknown, self._params)
        self.position = _vector3("PointLight", "position", position)
        self.color = _color("PointLight", color)
        self.intensity = _scalar("PointLight", "intensity", intensity)
        self.attenuation = _attenuation("PointLight", attenuation)


class SpotLight(_Light):
    """A point light restricted to a cone, GL's fixed-function spot light.

    Spot factor ``max(-l . s, 0) ** exponent`` where ``-l . s >= cos(cutoff_degrees)``, else 0
    (``s`` the unit spot direction, ``l`` the unit vector from the surface to the light).

    Parameters
    ----------
    position : (3,) float
    direction : (3,) float
        The cone's axis, the way the light travels; any non-zero length.
    cutoff_degrees : float in (0, 90], default 30
        Half the opening angle of the cone (GL_SPOT_CUTOFF; GL's special value 180, no cone,
        is a :class:`PointLight`).
    exponent : float >= 0, default 0
        GL_SPOT_EXPONENT: concentration towards the axis.
    color, intensity, attenuation
        As for :class:`PointLight`.
    """

    _params = ("position", "direction", "cutoff_degrees", "exponent", "color", "intensity",
               "attenuation")

    def __init__(self, position=(0.0, 0.0, 0.0), direction=(0.0, 0.0, -1.0), cutoff_degrees=30.0,
                 exponent=0.0, color=(1.0, 1.0, 1.0), intensity=1.0, attenuation=(1.0, 0.0, 0.0),
                 **unknown):
        _accepts("SpotLight", unknown, self._params)
        self.position = _vector3("SpotLight", "position", position)
        self.direction = _direction("SpotLight", "direction", direction)
        self.cutoff_degrees = _scalar("SpotLight", "cutoff_degrees", cutoff_degrees, 0.0, 90.0,
                                      low_open=True)
        self.exponent = _scalar("SpotLight", "exponent", exponent)
        self.color = _color("SpotLight", color)
        self.intensity = _scalar("SpotLight", "intensity", intensity)
        self.attenuation = _attenuation("SpotLight", attenuation)


class AmbientLight(_Light):
    """Light arriving equally from every direction: adds ``color * intensity`` times the
    material's base colour everywhere (GL's light model ambient and per-light ambient terms,
    folded into one)."""

    _params = ("color", "intensity")

    def __init__(self, color=(1.0, 1.0, 1.0), intensity=0.1, **unknown):
        _accepts("AmbientLight", unknown, self._params)
        self.color = _color("AmbientLight", color)
        self.intensity = _scalar("AmbientLight", "intensity", intensity)


#: Light kind name -> class, for :func:`light` (scene files name lights this way).
LIGHT_KINDS = {"directional": DirectionalLight, "point": PointLight, "spot": SpotLight,
               "ambient": AmbientLight}


def light(kind, **params):
    """A light by kind name: ``light("point", position=(0, 3, 0))``.

    Raises
    ------
    StateError
        For an unknown kind or parameter (the message lists the accepted ones).
    """
    if kind not in LIGHT_KINDS:
        raise StateError(f"unknown light kind {kind!r}; accepted: {', '.join(LIGHT_KINDS)}")
    return LIGHT_KINDS[kind](**params)


# ---------------------------------------------------------------------------------------------
# Eye space arrays for shaders
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class EyeLights:
    """Lights in eye space, one row per non-ambient light (L of them), for shaders.

    ambient : (3,) float32
        The sum of the ambient lights' ``color * intensity``.
    kind : (L,) int8
        :data:`DIRECTIONAL`, :data:`POINT` or :data:`SPOT`.
    position : (L, 3) float32
        Eye-space position (zeros for directional lights).
    to_light : (L, 3) float32
        Directional lights: the unit vector towards the light, ``l``; zeros otherwise.
    spot_direction : (L, 3) float32
        Spot lights: the unit axis of the cone in eye space; zeros otherwise.
    color : (L, 3) float32
        ``color * intensity``.
    attenuation : (L, 3) float32
        (kc, kl, kq); (1, 0, 0) for directional lights.
    cos_cutoff : (L,) float32
        cos(cutoff) of spot lights; -1 (no cone) otherwise.
    exponent : (L,) float32
        Spot exponent; 0 otherwise.
    """

    ambient: np.ndarray
    kind: np.ndarray
    position: np.ndarray
    to_light: np.ndarray
    spot_direction: np.ndarray
    color: np.ndarray
    attenuation: np.ndarray
    cos_cutoff: np.ndarray
    exponent: np.ndarray

    def __len__(self):
        return len(self.kind)

    def arrays(self):
        """The same arrays as a :data:`LightArrays` named tuple: what a shader compiled by
        Numba gets for an EyeLights uniform (see :mod:`parvo.jit`)."""
        return LightArrays(*(np.ascontiguousarray(getattr(self, f)) for f in LightArrays._fields))


#: :class:`EyeLights` as a compiled shader gets it: the same fields, as a named tuple.
LightArrays = namedtuple("LightArrays", "ambient kind position to_light spot_direction color "
                                        "attenuation cos_cutoff exponent")


def check_lights(lights, owner=""):
    """A light or a sequence of lights as a list; anything else is a clear ShapeError.

    ``owner`` prefixes the messages (``"Scene: "``, say).
    """
    if isinstance(lights, _Light):
        lights = [lights]
    if isinstance(lights, (str, bytes, dict)) or not hasattr(lights, "__iter__"):
        raise ShapeError(f"{owner}lights must be a light or a sequence of DirectionalLight, "
                         f"PointLight, SpotLight and AmbientLight, got {type(lights).__name__}")
    lights = list(lights)
    for i, lt in enumerate(lights):
        if not isinstance(lt, _Light):
            raise ShapeError(f"{owner}lights[{i}] must be a DirectionalLight, PointLight, "
                             f"SpotLight or AmbientLight, got {type(lt).__name__}")
    return lights


def pack_lights(lights, view):
    """Lights given in world space, as :class:`EyeLights` in the eye space of ``view``.

    Positions transform as points by ``view``; directions as vectors by its upper 3x3 (then
    renormalized, so a view with a scale still gives unit vectors).

    Parameters
    ----------
    lights : a light or a sequence of lights (any number, any mix of kinds), or an EyeLights
        (returned unchanged)
    view : (4, 4) array_like
        The world-to-eye (viewing) matrix, e.g. :func:`parvo.transforms.look_at`.

    Returns
    -------
    EyeLights
    """
    if isinstance(lights, EyeLights):
        return lights
    lights = check_lights(lights)
    view = np.asarray(view)
    if view.shape != (4, 4) or view.dtype.kind not in "iuf" or not np.all(np.isfinite(view)):
        raise ShapeError(f"view must be a finite (4, 4) matrix, got shape {view.shape}")
    view = view.astype(np.float64)
    rot = view[:3, :3]

    def to_eye_vector(d):
        e = rot @ d
        n = np.linalg.norm(e)
        if n == 0.0:
            raise ShapeError(f"view maps the light direction {tuple(d.tolist())} to zero: its "
                             "upper 3x3 is singular")
        return e / n

    ambient = np.zeros(3)
    rows = []
    for lt in lights:
        if isinstance(lt, AmbientLight):
            ambient += lt.radiance
            continue
        row = dict(kind=DIRECTIONAL, position=np.zeros(3), to_light=np.zeros(3),
                   spot_direction=np.zeros(3), color=lt.radiance, attenuation=np.array([1., 0, 0]),
                   cos_cutoff=-1.0, exponent=0.0)
        if isinstance(lt, DirectionalLight):
            row["to_light"] = -to_eye_vector(lt.direction)
        else:
            p = view @ np.r_[lt.position, 1.0]
            row.update(kind=POINT, position=p[:3] / p[3], attenuation=lt.attenuation)
            if isinstance(lt, SpotLight):
                row.update(kind=SPOT, spot_direction=to_eye_vector(lt.direction),
                           cos_cutoff=np.cos(np.radians(lt.cutoff_degrees)),
                           exponent=lt.exponent)
        rows.append(row)

    def col(name, shape):
        if not rows:
            return np.zeros((0,) + shape, np.float32)
        return np.array([r[name] for r in rows], np.float32).reshape((len(rows),) + shape)

    return EyeLights(ambient=ambient.astype(np.float32),
                     kind=np.array([r["kind"] for r in rows], np.int8),
                     position=col("position", (3,)), to_light=col("to_light", (3,)),
                     spot_direction=col("spot_direction", (3,)), color=col("color", (3,)),
                     attenuation=col("attenuation", (3,)), cos_cutoff=col("cos_cutoff", ()),
                     exponent=col("exponent", ()))
