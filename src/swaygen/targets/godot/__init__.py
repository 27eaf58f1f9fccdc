"""Godot 4 spatial shaders (.gdshader): the displacement in `vertex()`, lit by Godot.

Time and the model matrix are Godot's own (`TIME`, `MODEL_MATRIX`); the displacement is
computed in world space and added in model space. Validated by the real Godot 4.6 compiler
(its web export in headless Chromium, `engine.py`) when Chromium is found, else by glslang on a
translated copy (`validators.py`), with one line saying that the real check did not run.
"""

from __future__ import annotations

from swaygen.back.keywords import glsl as glsl_words
from swaygen.back.keywords import godot as godot_words
from swaygen.back.printer import Dialect
from swaygen.back.target import ENGINE_CLIP, Limits, Output, Target, ValidatorOption
from swaygen.targets.glsl import GLSLDialect, GLSLTarget


class GodotDialect(GLSLDialect):
    """Godot's shading language is GLSL ES 3.00's expression language."""

    name = "godot"


class GodotTarget(Target):
    clip_space = ENGINE_CLIP
    name = "godot"
    description = "Godot 4 spatial shader (.gdshader), lit by Godot, TIME and MODEL_MATRIX"
    template_folder = "godot"
    template_imports = (GLSLTarget,)
    outputs = (Output("module", "shader.gdshader.j2", ".gdshader"),)
    entry_points = {"vertex": "vertex", "fragment": "fragment"}
    # Godot's own words, and GLSL ES's (Godot's language is GLSL ES 3.00's expressions).
    keywords = glsl_words.WORDS | godot_words.WORDS
    generated_names = frozenset({"sway_displacement"})
    reserved_patterns = (*glsl_words.PATTERNS, *godot_words.PATTERNS)
    # TIME wraps at the project setting rendering/limits/time/time_rollover_secs, 3600 s by
    # default: the time convention's period (ir/uniforms.py TIME_PERIOD), so the standard
    # terms are seamless at Godot's wrap. A project that changes it must keep a multiple of 3600.
    engine_names = {
        "time": "TIME",
        "model": "MODEL_MATRIX",
        "view_projection": "PROJECTION_MATRIX * VIEW_MATRIX",
    }
    # Material uniforms are one uniform block: GL_MAX_UNIFORM_BLOCK_SIZE in the Compatibility
    # renderer (65536 on the WebGL 2 / ANGLE build Godot was checked with).
    limits = Limits(uniform_buffer_bytes=65536, reason="Godot's material uniform block")
    options = (
        ValidatorOption(
            "--godot-engine",
            "godot_engine",
            ("auto", "on", "off"),
            "auto",
            "Check .gdshader files with the real Godot 4.6 compiler (headless Chromium): auto = "
            "when Chromium and the Godot web export are found (else glslang checks a "
            "translation, and one line says so).",
        ),
    )

    @property
    def dialect(self) -> Dialect:
        return GodotDialect()

    def verify_runner(self):
        from swaygen.targets.godot.verify import RUNNER

        return RUNNER

    def validators(self, options: dict[str, str]) -> list:
        from . import validators

        return validators.chosen(options)

    def all_validators(self) -> list:
        from . import validators

        return [validators.ENGINE, validators.FALLBACK]

    def notices(self, options: dict[str, str]) -> list[str]:
        from . import validators

        return validators.notices(options)


TARGETS = (GodotTarget(),)
