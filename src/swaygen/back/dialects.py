"""The target languages' spellings: tables plus a few overridden methods each."""

from __future__ import annotations

from swaygen.back.printer import Dialect
from swaygen.ir.effect import Uniform
from swaygen.ir.nodes import Type


class GLSL(Dialect):
    """GLSL ES 1.00 and 3.00 share the expression language."""

    name = "glsl"
    types = {
        "float": "float",
        "vec2": "vec2",
        "vec3": "vec3",
        "vec4": "vec4",
        "int": "int",
        "mat4": "mat4",
        "texture2d": "sampler2D",
    }

    def call(self, name: str, args: list[str]) -> str:
        if name == "saturate":  # not a GLSL builtin
            return f"clamp({args[0]}, 0.0, 1.0)"
        return super().call(name, args)


class HLSL(Dialect):
    name = "hlsl"
    types = {
        "float": "float",
        "vec2": "float2",
        "vec3": "float3",
        "vec4": "float4",
        "int": "int",
        "mat4": "float4x4",
        "texture2d": "Texture2D",
    }
    functions = {"fract": "frac", "mix": "lerp"}

    def loop_open(self, var: str, count: int) -> str:
        # Loop sizes are small constants: unrolled, each player/shot is straight-line code.
        return "[unroll] " + super().loop_open(var, count)

    def splat(self, ty: Type, scalar: str) -> str:
        # A cast broadcasts a scalar in HLSL; `float3(x)` is not valid HLSL.
        return f"(({self.type_name(ty)})({scalar}))"


class Unity(HLSL):
    """Cg/HLSL inside ShaderLab: Unity supplies time and the matrices under its own names."""

    name = "unity"
    types = {**HLSL.types, "texture2d": "sampler2D"}
    builtin_uniforms = {
        "time": "_Time.y",  # _Time = (t/20, t, 2t, 3t)
        "model": "unity_ObjectToWorld",
        "view_projection": "UNITY_MATRIX_VP",
    }

    def uniform(self, u: Uniform) -> str:
        return self.builtin_uniforms.get(u.semantic, u.name)


class WGSL(Dialect):
    name = "wgsl"
    types = {
        "float": "f32",
        "vec2": "vec2<f32>",
        "vec3": "vec3<f32>",
        "vec4": "vec4<f32>",
        "int": "i32",
        "mat4": "mat4x4<f32>",
        "texture2d": "texture_2d<f32>",
    }

    def uniform(self, u: Uniform) -> str:
        return f"u.{u.name}"

    def declare(self, ty: Type, name: str, expr: str) -> str:
        return f"let {name}: {self.type_name(ty)} = {expr};"

    def declare_mutable(self, ty: Type, name: str, expr: str) -> str:
        return f"var {name}: {self.type_name(ty)} = {expr};"

    def loop_open(self, var: str, count: int) -> str:
        return f"for (var {var}: i32 = 0; {var} < {count}; {var}++) {{"
