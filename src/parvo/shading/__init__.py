"""Shading: lights, lighting models, materials, built-in programs and toon outlines.

    lights      DirectionalLight, PointLight, SpotLight, AmbientLight (world space);
                pack_lights(lights, view) -> EyeLights (eye space, for shaders)
    models      normalize, reflect, lambert, phong, blinn_phong, each_light, lighting, shade:
                the functions a NumPy shader calls, on eye-space arrays
    materials   Material: base colour, specular, shininess, emission (colours or Textures)
    programs    unlit, flat, faceted, gouraud, phong, toon, gooch: parvo.Programs written
                with the public shader API; uniforms(view, projection, model, lights, material)
    outlines    draw_outlines: silhouette, crease and boundary edges of any mesh, in pixels

The lighting models and their formulas are in SPEC.md, Shading. The programs are reached as
``parvo.shading.programs.phong`` (or ``parvo.shading.program("phong")``), since
``parvo.shading.phong`` is Phong's specular term, the function a shader calls.
"""

from . import programs
from .lights import (LIGHT_KINDS, AmbientLight, DirectionalLight, EyeLights, PointLight,
                     SpotLight, light, pack_lights)
from .materials import Material
from .models import (SPECULAR_MODELS, blinn_phong, dot, each_light, lambert, lighting,
                     normalize, phong, reflect, shade)
from .outlines import MeshEdges, draw_outlines, mesh_edges, outline_quads, select_edges
from .programs import PROGRAMS, program, uniforms

__all__ = ["DirectionalLight", "PointLight", "SpotLight", "AmbientLight", "light",
           "LIGHT_KINDS", "EyeLights", "pack_lights", "Material", "normalize", "dot", "reflect",
           "lambert", "phong", "blinn_phong", "each_light", "lighting", "shade",
           "SPECULAR_MODELS", "programs", "PROGRAMS", "program", "uniforms", "draw_outlines",
           "mesh_edges", "select_edges", "outline_quads", "MeshEdges"]
