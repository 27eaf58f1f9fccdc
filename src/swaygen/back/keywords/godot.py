"""Godot 4's shading language (Godot 4.6): the godot target, with the GLSL family.

Godot's language is GLSL ES 3.00's expressions with its own declarations; its compiler rejects
these words as uniform names ("Expected an identifier" / "Redefinition of"), checked with the
engine's own compiler (tests/test_godot_engine.py).
"""

from __future__ import annotations

import re

from swaygen.back.keywords import Family, words

# Godot docs, "Shading language": the declaration keywords and qualifiers, the processor
# functions of each shader type, the shader types, the samplers GLSL ES 3.00 lacks.
KEYWORDS = words(
    """shader_type render_mode stencil_mode group_uniforms global instance varying uniform
    const in out inout flat smooth lowp mediump highp struct discard return if else for while
    do switch case default break continue void bool int uint float
    vertex fragment light start process sky fog spatial canvas_item particles
    isampler2D usampler2D sampler2DArray isampler2DArray usampler2DArray isampler3D usampler3D
    samplerCubeArray samplerExternalOES"""
)
# "Uniform hints" (the hint_ / filter_ / repeat_ families are patterns).
HINTS = words("source_color instance_index")
# "Spatial shaders": render modes.
RENDER_MODES = words(
    """blend_mix blend_add blend_sub blend_mul blend_premul_alpha depth_draw_opaque
    depth_draw_always depth_draw_never depth_prepass_alpha depth_test_disabled sss_mode_skin
    cull_back cull_front cull_disabled unshaded wireframe debug_shadow_splits diffuse_burley
    diffuse_lambert diffuse_lambert_wrap diffuse_toon specular_schlick_ggx specular_toon
    specular_disabled skip_vertex_transform world_vertex_coords ensure_correct_normals
    shadows_disabled ambient_light_disabled shadow_to_opacity vertex_lighting particle_trails
    alpha_to_coverage alpha_to_coverage_and_one fog_disabled"""
)
WORDS = KEYWORDS | HINTS | RENDER_MODES
PATTERNS = (
    # The built-ins are ALL_CAPS (TIME, VERTEX, MODEL_MATRIX, PI, E, ...).
    re.compile(r"^[A-Z][A-Z0-9_]*$"),
    # Uniform hints share prefixes (hint_range, filter_linear_mipmap, repeat_enable).
    re.compile(r"^(?:hint_|filter_|repeat_)"),
)
FAMILY = Family(
    "godot",
    WORDS,
    PATTERNS,
    ("TIME", "VERTEX", "MODEL_MATRIX", "hint_range", "filter_linear", "repeat_enable"),
)
