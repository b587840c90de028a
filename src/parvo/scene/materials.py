"""Material kinds: a :class:`parvo.shading.Material` that also says how it is shaded.

The lecture's shading models, each a small subclass of :class:`~parvo.shading.Material` (so every
colour channel is a constant colour or a :class:`parvo.Texture`, as there), carrying the
built-in program it is drawn with and the parameters only that model has:

    kind          class         program (parvo.shading.programs)       own parameters
    blinn_phong   BlinnPhong    flat, faceted, gouraud or phong         -
    phong         Phong         flat, faceted, gouraud or phong         -
    toon          Toon          toon                                    bands, specular_threshold
    gooch         Gooch         gooch                                   blue, yellow, alpha, beta
    unlit         Unlit         unlit                                   (no specular, shininess)

BlinnPhong and Phong differ in the highlight (Blinn's halfway vector or Phong's reflection
vector); an object's ``shading`` mode picks where their lighting runs (``"gouraud"`` at the
vertices, ``"phong"`` at the fragments, ...). Toon and Gooch always light per fragment with the
interpolated normal, Unlit does not light at all. A plain :class:`~parvo.shading.Material` works
as a BlinnPhong (or Phong, by its ``specular_model``).

Every kind takes ``two_sided`` (default False): a two-sided surface is drawn without back-face
culling and its back is lit with the flipped normal (GL's LIGHT_MODEL_TWO_SIDE), for open
surfaces seen from both sides (a leaf, a sheet of paper, a teapot without its lid).

Unknown parameters raise a :class:`~parvo.StateError` that lists the accepted ones::

    Toon(base_color=(0.9, 0.5, 0.1), bands=4)
    material("gooch", base_color=0.7)          # by kind name, as scene files name them
"""

import numpy as np

from ..errors import ShapeError, StateError
from ..shading import programs
from ..shading.materials import Material
from ..textures import Texture

__all__ = ["BlinnPhong", "Phong", "Toon", "Gooch", "Unlit", "material", "MATERIAL_KINDS",
           "SHADING_MODES", "shading_program"]

#: Where the lighting of the lit kinds runs: the built-in programs of the same names.
SHADING_MODES = ("flat", "faceted", "gouraud", "phong")

_COLOR_PARAMETERS = ("base_color", "specular", "shininess", "emission")


def _flag(owner, name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise ShapeError(f"{owner}: {name} must be True or False, got {value!r}")
    return bool(value)


def _fraction(owner, name, value):
    if isinstance(value, (bool, np.bool_)) or np.ndim(value) != 0 or \
            np.asarray(value).dtype.kind not in "iuf" or not 0.0 <= float(value) <= 1.0:
        raise ShapeError(f"{owner}: {name} must be a number in [0, 1], got {value!r}")
    return float(value)


def _accepts(owner, unknown, accepted):
    if unknown:
        raise StateError(f"{owner}: unknown parameter(s) {sorted(unknown)}; accepted: "
                         f"{', '.join(accepted)}")


class _Kind(Material):
    """What the kinds share: the program choice, the uniform options, ``two_sided``."""

    kind = ""
    #: Whether an object's shading mode chooses the program (the lit kinds).
    lit = False

    def _setup(self, two_sided):
        self.two_sided = _flag(type(self).__name__, "two_sided", two_sided)

    def program(self, shading="phong"):
        """The built-in program that draws this material with the object's ``shading`` mode."""
        return programs.PROGRAMS[self.kind]

    def options(self):
        """The uniform options of :func:`parvo.shading.uniforms` this material sets."""
        return {"two_sided": self.two_sided}

    def _extra(self):
        return {}

    def __repr__(self):
        def show(v):
            if isinstance(v, np.ndarray):
                return tuple(float(x) for x in np.round(v.astype(np.float64), 4))
            return "Texture" if isinstance(v, Texture) else repr(v)
        shown = {name: getattr(self, name) for name in self.PARAMETERS}
        return f"{type(self).__name__}({', '.join(f'{k}={show(v)}' for k, v in shown.items())})"


class _Lit(_Kind):
    lit = True
    _specular_model = "blinn_phong"
    PARAMETERS = (*_COLOR_PARAMETERS, "two_sided")

    def __init__(self, base_color=(0.8, 0.8, 0.8), specular=(0.5, 0.5, 0.5), shininess=32.0,
                 emission=(0.0, 0.0, 0.0), two_sided=False, **unknown):
        _accepts(type(self).__name__, unknown, self.PARAMETERS)
        super().__init__(base_color, specular, shininess, emission, self._specular_model)
        self._setup(two_sided)

    def program(self, shading="phong"):
        if shading not in SHADING_MODES:
            raise StateError(f"{type(self).__name__}: shading {shading!r} is not accepted; use "
                             f"one of {SHADING_MODES}")
        return programs.PROGRAMS[shading]


class BlinnPhong(_Lit):
    """Blinn-Phong reflection (Blinn 1977): diffuse plus a highlight ``max(n . h, 0)^shininess``.

    Parameters
    ----------
    base_color : grey, RGB, RGBA or Texture, default 0.8 grey
    specular : grey, RGB or Texture, default 0.5 grey
    shininess : float > 0, default 32
    emission : grey, RGB or Texture, default black
    two_sided : bool, default False
    """

    kind = "blinn_phong"
    _specular_model = "blinn_phong"


class Phong(_Lit):
    """Phong reflection (Phong 1975): the highlight ``max(r . v, 0)^shininess``, with ``r`` the
    light reflected about the normal. For the same exponent its highlight is about four times
    smaller in solid angle than Blinn-Phong's. Parameters as :class:`BlinnPhong`."""

    kind = "phong"
    _specular_model = "phong"


class Toon(_Kind):
    """Cel shading: the diffuse light quantised into ``bands`` flat bands and a hard-edged
    highlight (:data:`parvo.shading.programs.toon`). Give the object an ``outline`` for the
    cartoon look.

    Parameters
    ----------
    base_color, specular, shininess, emission
        As :class:`BlinnPhong`; ``specular`` colours the highlight (0 for none).
    bands : int >= 2, default 3
        Diffuse levels from unlit (ambient only) to fully lit.
    specular_threshold : float in [0, 1], default 0.5
        The highlight is on where the specular term exceeds this.
    specular_model : "blinn_phong" (default) or "phong"
    two_sided : bool, default False
    """

    kind = "toon"
    PARAMETERS = (*_COLOR_PARAMETERS, "bands", "specular_threshold", "specular_model",
                  "two_sided")

    def __init__(self, base_color=(0.8, 0.8, 0.8), specular=(1.0, 1.0, 1.0), shininess=32.0,
                 emission=(0.0, 0.0, 0.0), bands=3, specular_threshold=0.5,
                 specular_model="blinn_phong", two_sided=False, **unknown):
        _accepts("Toon", unknown, self.PARAMETERS)
        super().__init__(base_color, specular, shininess, emission, specular_model)
        if isinstance(bands, (bool, np.bool_)) or not isinstance(bands, (int, np.integer)) or \
                bands < 2:
            raise ShapeError(f"Toon: bands must be an integer >= 2, got {bands!r}")
        self.bands = int(bands)
        self.specular_threshold = _fraction("Toon", "specular_threshold", specular_threshold)
        self._setup(two_sided)

    def options(self):
        return dict(super().options(), toon_bands=self.bands,
                    toon_specular_threshold=self.specular_threshold)


class Gooch(_Kind):
    """Gooch warm-to-cool shading (Gooch, Gooch, Shirley and Cohen 1998): the side facing the key
    light warm, the side away from it cool, so shape reads without black shadows
    (:data:`parvo.shading.programs.gooch`).

    Parameters
    ----------
    base_color, specular, shininess, emission
        As :class:`BlinnPhong`; ``base_color`` is the paper's k_d.
    blue, yellow : float in [0, 1], default 0.4
        b and y: the cool tone (0, 0, b) and the warm tone (y, y, 0).
    alpha, beta : float in [0, 1], default 0.2 and 0.6
        How much of k_d the cool and the warm tone take.
    specular_model : "blinn_phong" (default) or "phong"
    two_sided : bool, default False
    """

    kind = "gooch"
    PARAMETERS = (*_COLOR_PARAMETERS, "blue", "yellow", "alpha", "beta", "specular_model",
                  "two_sided")

    def __init__(self, base_color=(0.8, 0.8, 0.8), specular=(0.5, 0.5, 0.5), shininess=32.0,
                 emission=(0.0, 0.0, 0.0), blue=0.4, yellow=0.4, alpha=0.2, beta=0.6,
                 specular_model="blinn_phong", two_sided=False, **unknown):
        _accepts("Gooch", unknown, self.PARAMETERS)
        super().__init__(base_color, specular, shininess, emission, specular_model)
        self.blue = _fraction("Gooch", "blue", blue)
        self.yellow = _fraction("Gooch", "yellow", yellow)
        self.alpha = _fraction("Gooch", "alpha", alpha)
        self.beta = _fraction("Gooch", "beta", beta)
        self._setup(two_sided)

    def options(self):
        return dict(super().options(), gooch_blue=self.blue, gooch_yellow=self.yellow,
                    gooch_alpha=self.alpha, gooch_beta=self.beta)


class Unlit(_Kind):
    """No lighting: the base colour plus emission, as it is (:data:`parvo.shading.programs.unlit`).

    Parameters
    ----------
    base_color : grey, RGB, RGBA or Texture, default 0.8 grey
    emission : grey, RGB or Texture, default black
    two_sided : bool, default False
    """

    kind = "unlit"
    PARAMETERS = ("base_color", "emission", "two_sided")

    def __init__(self, base_color=(0.8, 0.8, 0.8), emission=(0.0, 0.0, 0.0), two_sided=False,
                 **unknown):
        _accepts("Unlit", unknown, self.PARAMETERS)
        super().__init__(base_color, specular=0.0, emission=emission)
        self._setup(two_sided)


#: Material kind name -> class, for :func:`material`.
MATERIAL_KINDS = {k.kind: k for k in (BlinnPhong, Phong, Toon, Gooch, Unlit)}


def material(kind, **params):
    """A material by kind name: ``material("toon", base_color=(1, 0.5, 0), bands=4)``.

    Raises
    ------
    StateError
        For an unknown kind or parameter (the message lists the accepted ones).
    """
    if kind not in MATERIAL_KINDS:
        raise StateError(f"unknown material kind {kind!r}; accepted: "
                         f"{', '.join(MATERIAL_KINDS)}")
    return MATERIAL_KINDS[kind](**params)


def shading_program(mat, shading="phong", owner="Object"):
    """The built-in program and uniform options that draw ``mat`` with ``shading``.

    ``mat`` is a material kind, or a plain :class:`~parvo.shading.Material` (lit like a
    BlinnPhong or Phong by its ``specular_model``, one-sided). Toon and Gooch light per
    fragment with interpolated normals, so they take only ``shading="phong"``; Unlit takes any
    mode (there is no lighting to place).

    Returns
    -------
    program : ShadingProgram
    options : dict of uniform options (``two_sided``, ``toon_bands``, ...)
    two_sided : bool
        Whether to draw without back-face culling.

    Raises
    ------
    StateError
        For a shading mode the material does not take.
    """
    if shading not in SHADING_MODES:
        raise StateError(f"{owner}: shading {shading!r} is not accepted; use one of "
                         f"{SHADING_MODES}")
    if not isinstance(mat, _Kind):  # a plain Material: lit, one-sided
        return programs.PROGRAMS[shading], {"two_sided": False}, False
    if mat.lit or isinstance(mat, Unlit):
        return mat.program(shading), mat.options(), mat.two_sided
    if shading != "phong":
        raise StateError(f"{owner}: shading {shading!r} does not apply to a "
                         f"{type(mat).__name__} material, which is always lit per fragment "
                         "with the interpolated normal; leave shading at 'phong'")
    return mat.program(shading), mat.options(), mat.two_sided
