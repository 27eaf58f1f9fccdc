"""GLSL ES 1.00 (WebGL 1, OpenGL ES 2) and GLSL ES 3.00 (WebGL 2, OpenGL ES 3): a vertex and
a fragment shader per variant, sharing one expression dialect and one template folder.

Validated by glslang (each file on its own) and by Mesa's own compiler and linker (every
pair, which also catches the interface mismatches `glslang -l` would).
"""

from __future__ import annotations

import re
from typing import Any

from swaygen.back.printer import Dialect
from swaygen.back.target import Limits, Output, Target

# GLSL ES 3.00's keywords and reserved words (section 3.8), the ES 1.00 ones, and the
# builtin functions (a uniform of that name would hide the function); `average`: glslang
# rejects a global of that name ("redefinition"), as three.js's common chunk does.
KEYWORDS = frozenset(
    """attribute const uniform varying break continue do for while if else in out inout float
    int void bool true false lowp mediump highp precision invariant discard return mat2 mat3 mat4
    vec2 vec3 vec4 ivec2 ivec3 ivec4 bvec2 bvec3 bvec4 sampler2D samplerCube struct asm class
    union enum typedef template this packed goto switch default inline noinline volatile public
    static extern external interface flat long short double half fixed unsigned superp input
    output hvec2 hvec3 hvec4 dvec2 dvec3 dvec4 fvec2 fvec3 fvec4 sampler1D sampler3D
    sampler1DShadow sampler2DShadow sampler2DRect sampler3DRect sampler2DRectShadow sizeof cast
    namespace using layout centroid smooth case uint sample patch subroutine common partition
    active filter image resource coherent restrict readonly writeonly noperspective precise
    buffer shared texture atomic_uint volatile iimage1D iimage2D
    radians degrees sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh pow exp log exp2
    log2 sqrt inversesqrt abs sign floor trunc round roundEven ceil fract mod modf min max clamp
    mix step smoothstep isnan isinf floatBitsToInt floatBitsToUint intBitsToFloat
    uintBitsToFloat packSnorm2x16 unpackSnorm2x16 packUnorm2x16 unpackUnorm2x16 packHalf2x16
    unpackHalf2x16 length distance dot cross normalize faceforward reflect refract
    matrixCompMult outerProduct transpose determinant inverse lessThan lessThanEqual greaterThan
    greaterThanEqual equal notEqual any all not textureSize texture textureProj textureLod
    textureOffset texelFetch texelFetchOffset textureProjOffset textureLodOffset textureProjLod
    textureProjLodOffset textureGrad textureGradOffset textureProjGrad textureProjGradOffset
    texture2D texture2DProj texture2DLod texture2DProjLod textureCube textureCubeLod dFdx dFdy
    fwidth main average""".split()
)
# Prefixes GLSL reserves, and its type families (uvec3, mat2x3, sampler2DArray, image2D, ...).
PATTERNS = (
    re.compile(r"^gl_"),
    re.compile(r"^(?:[biud]?vec[2-4]|d?mat[2-4](?:x[2-4])?|[iu]?(?:sampler|image)\w*)$"),
)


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
        "texture2d": "sampler2D",
    }

    def call(self, name: str, args: list[str]) -> str:
        if name == "saturate":  # not a GLSL builtin
            return f"clamp({args[0]}, 0.0, 1.0)"
        return super().call(name, args)


class GLSLTarget(Target):
    template_folder = "glsl"
    entry_points = {"vertex": "main", "fragment": "main"}
    keywords = KEYWORDS
    # What the templates declare at global scope (attributes, varyings, the function).
    generated_names = frozenset(
        "position normal color uv0 displaced sway_uv sway_frag_color sway_displacement".split()
    )
    reserved_patterns = PATTERNS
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
    limits = Limits(vertex_uniform_vectors=128, reason="GLSL ES 1.00")


class GLSL300ES(GLSLTarget):
    name = "glsl300es"
    description = "GLSL ES 3.00 (WebGL 2 / GLES 3) vertex + fragment"
    outputs = (
        Output("vertex", "vertex.glsl.j2", ".gles300.vert"),
        Output("fragment", "fragment.glsl.j2", ".gles300.frag"),
    )
    version = 300
    # gl_MaxVertexUniformVectors: ES 3.0 guarantees 256.
    limits = Limits(vertex_uniform_vectors=256, reason="GLSL ES 3.00")


TARGETS = (GLSL100(), GLSL300ES())
