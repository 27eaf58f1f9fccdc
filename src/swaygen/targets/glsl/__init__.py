"""GLSL ES 1.00 (WebGL 1, OpenGL ES 2) and GLSL ES 3.00 (WebGL 2, OpenGL ES 3): a vertex and
a fragment shader per variant, sharing one expression dialect and one template folder.

Validated by glslang (each file on its own) and by Mesa's own compiler and linker (every
pair, which also catches the interface mismatches `glslang -l` would).
"""

from __future__ import annotations

from typing import Any

from swaygen.back.keywords import glsl as glsl_words
from swaygen.back.printer import Dialect
from swaygen.back.target import Limits, Output, Target


class GLSLDialect(Dialect):
    """GLSL ES 1.00 and 3.00 share the expression language."""

    name = "glsl"
    types = {
        "float": "float",
        "vec2": "vec2",
        "vec3": "vec3",
        "vec4": "vec4",
        "int": "int",
        "bool": "bool",
        "mat4": "mat4",
        "mat3": "mat3",
        "texture2d": "sampler2D",
    }

    def call(self, name: str, args: list[str]) -> str:
        if name == "saturate":  # not a GLSL builtin
            return f"clamp({args[0]}, 0.0, 1.0)"
        return super().call(name, args)


class GLSLTarget(Target):
    comments = "c"  # which comments are blind to its validators (validate/texts.py)
    template_folder = "glsl"
    entry_points = {"vertex": "main", "fragment": "main"}
    keywords = glsl_words.WORDS
    # What the templates declare at global scope (attributes, varyings, the function).
    generated_names = frozenset(
        "position normal color uv0 displaced sway_uv sway_frag_color sway_displacement".split()
    )
    reserved_patterns = glsl_words.PATTERNS
    fragment_stage = True
    version: int

    @property
    def dialect(self) -> Dialect:
        return GLSLDialect()

    def context(self, effect, iface) -> dict[str, Any]:
        return {"version": self.version}

    def verify_runner(self):
        from swaygen.targets.glsl.verify import RUNNER

        return RUNNER

    def validators(self, options: dict[str, str]) -> list:
        from swaygen.validate.plugin import GLSLANG_GLSL, MESA

        return [GLSLANG_GLSL, MESA]


class GLSL100(GLSLTarget):
    name = "glsl100"
    description = "GLSL ES 1.00 (WebGL 1 / GLES 2) vertex + fragment, Appendix A loops"
    outputs = (
        Output("vertex", "vertex.glsl.j2", ".gles100.vert"),
        Output("fragment", "fragment.glsl.j2", ".gles100.frag"),
    )
    version = 100
    # gl_MaxVertexUniformVectors: the minimum every ES 2.0 / WebGL 1 device provides.
    # gl_MaxVertexTextureImageUnits: ES 2.0 / WebGL 1 guarantee 0 (GLSL ES 1.00 section 7.4),
    # so a variant that samples a texture in the vertex stage is not built for it.
    # gl_MaxFragmentUniformVectors: 16 (GLSL ES 1.00 section 7.4; the fragment outputs').
    limits = Limits(
        vertex_uniform_vectors=128,
        fragment_uniform_vectors=16,
        reason="GLSL ES 1.00",
        vertex_textures=0,
        textures_reason="GLSL ES 1.00 / WebGL 1",
    )


class GLSL300ES(GLSLTarget):
    name = "glsl300es"
    description = "GLSL ES 3.00 (WebGL 2 / GLES 3) vertex + fragment"
    outputs = (
        Output("vertex", "vertex.glsl.j2", ".gles300.vert"),
        Output("fragment", "fragment.glsl.j2", ".gles300.frag"),
    )
    version = 300
    field_pass_outputs = {"vertex": ".update.gles300.vert", "fragment": ".update.gles300.frag"}
    field_pass_entry_points = {"vertex": "main", "fragment": "main"}

    def field_pass(self, field, node, uniforms, variant: str) -> dict[str, str]:
        from swaygen.targets.field_pass import glsl300es

        return glsl300es(field, node, uniforms, variant, self.dialect)

    # gl_MaxVertexUniformVectors: ES 3.0 guarantees 256.
    # gl_MaxVertexTextureImageUnits: ES 3.0 guarantees 16.
    # gl_MaxFragmentUniformVectors: ES 3.0 guarantees 224.
    limits = Limits(
        vertex_uniform_vectors=256,
        fragment_uniform_vectors=224,
        reason="GLSL ES 3.00",
        vertex_textures=16,
        textures_reason="GLSL ES 3.00",
    )


TARGETS = (GLSL100(), GLSL300ES())
