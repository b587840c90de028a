"""parvo: the OpenGL graphics pipeline in Python, on any CPU.

    scene = parvo.Scene([parvo.Object(parvo.scene.teapot(), parvo.Toon(base_color=(1, .5, 0)),
                                      outline=True)], camera=parvo.Camera(eye=(0, 3, 6)))
    parvo.render(scene, 640, 480).save("teapot.png")

or one draw call at a time, with your own shaders::

    prog = parvo.Program(vertex=my_vertex, fragment=my_fragment)
    fb = parvo.Framebuffer(256, 256).clear(color=(0, 0, 0, 1))
    parvo.draw(fb, prog, attributes={"position": P}, indices=tris, uniforms={"mvp": M},
               depth_test="less")
    fb.save("out.png")

One module per stage of the pipeline: :mod:`parvo.vertex`, :mod:`parvo.assembly`,
:mod:`parvo.clipping`, :mod:`parvo.rasterization`, :mod:`parvo.interpolation`,
:mod:`parvo.fragment`, :mod:`parvo.per_fragment`; around them :mod:`parvo.transforms`,
:mod:`parvo.framebuffer`, :mod:`parvo.state` and :mod:`parvo.program`; the shading models in
:mod:`parvo.shading`, meshes, cameras and scenes in :mod:`parvo.scene`, and :func:`render`
(:mod:`parvo.rendering`) to draw a scene.
"""

import os
from importlib import import_module

# OpenMP threads (Numba's parallel kernels) that sleep as soon as a kernel ends, unless the
# user chose otherwise: by default they spin for a while, taking a core from the threads that
# run parvo's next stage, and once they have gone to sleep, waking them took milliseconds.
# Read when the OpenMP runtime loads, with the first parallel kernel.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from .errors import ParvoError, ShaderError, ShapeError, StateError
from .framebuffer import Framebuffer
from .program import Program
from .state import Blend

__version__ = "0.1.0"

# Names that need Numba load on first use, so ``import parvo`` stays fast.
_LAZY = {
    "draw": "pipeline",
    "DrawStats": "pipeline",
    "set_num_threads": "pipeline",
    "get_num_threads": "pipeline",
    "dFdx": "interpolation",
    "dFdy": "interpolation",
    "dFdxFine": "interpolation",
    "dFdyFine": "interpolation",
    "dFdxCoarse": "interpolation",
    "dFdyCoarse": "interpolation",
    "fwidth": "interpolation",
    "fwidthCoarse": "interpolation",
    "Texture": "textures",
    "texture": "textures",
    "textureLod": "textures",
    "textureGrad": "textures",
    "texelFetch": "textures",
    "textureSize": "textures",
    "textureQueryLod": "textures",
    "textureEWA": "textures",
    # The scene API: parvo.render(Scene([...], lights, Camera(...)), width, height)
    "render": "rendering",
    "Image": "rendering",
    "Scene": "scene",
    "Object": "scene",
    "Camera": "scene",
    "Mesh": "scene",
    "BlinnPhong": "scene",
    "Phong": "scene",
    "Toon": "scene",
    "Gooch": "scene",
    "Unlit": "scene",
    "Material": "shading",
    "DirectionalLight": "shading",
    "PointLight": "shading",
    "SpotLight": "shading",
    "AmbientLight": "shading",
}

__all__ = ["ParvoError", "ShapeError", "StateError", "ShaderError", "Framebuffer", "Program",
           "Blend", "transforms", "scene", "textures", "shading", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    if name in ("transforms", "scene", "textures", "shading", "mesa"):
        return import_module(f".{name}", __name__)
    raise AttributeError(f"module 'parvo' has no attribute {name!r}")
