"""Standalone Cg/HLSL: one file per variant, entry points `vert` and `frag`.

Validated by glslang's HLSL front end to SPIR-V, then spirv-val.
"""

from __future__ import annotations

from swaygen.back.keywords import hlsl as hlsl_words
from swaygen.back.printer import PREC_ATOM, Dialect
from swaygen.back.target import D3D_CLIP, Limits, Output, Target
from swaygen.ir.types import Type


class HLSLDialect(Dialect):
    name = "hlsl"
    types = {
        "float": "float",
        "vec2": "float2",
        "vec3": "float3",
        "vec4": "float4",
        "int": "int",
        "bool": "bool",
        "mat4": "float4x4",
        "mat3": "float3x3",
        "texture2d": "Texture2D",
    }
    functions = {"fract": "frac", "mix": "lerp"}
    matrix_vectors = "rows"  # sway_model[i] is a row: mul(M, v) treats v as a column

    def translation(self, matrix: str) -> str:
        return f"float3({matrix}[0].w, {matrix}[1].w, {matrix}[2].w)"

    def loop_open(self, var: str, count: int) -> str:
        # Loop sizes are small constants: unrolled, each player/shot is straight-line code.
        return "[unroll] " + super().loop_open(var, count)

    def matvec(self, matrix: str, vector: str) -> tuple[str, int]:
        # `*` is componentwise in HLSL; mul(M, v) treats v as a column vector (as the model
        # matrix is used everywhere here: mul(unity_ObjectToWorld, v)).
        return f"mul({matrix}, {vector})", PREC_ATOM

    def sample(self, texture: str, uv: str, level: str) -> str:
        # SM4+ objects: a Texture2D and its own SamplerState (register tK / sK)
        return f"{texture}.SampleLevel({self.sampler_name(texture)}, {uv}, {level})"

    def splat(self, ty: Type, scalar: str) -> str:
        # A cast broadcasts a scalar in HLSL; `float3(x)` is not valid HLSL.
        return f"(({self.type_name(ty)})({scalar}))"


class HLSLTarget(Target):
    comments = "c"  # which comments are blind to its validators (validate/texts.py)
    clip_space = D3D_CLIP
    name = "hlsl"
    description = "standalone Cg/HLSL, entry points vert and frag"
    template_folder = "hlsl"
    outputs = (Output("module", "shader.hlsl.j2", ".hlsl"),)
    entry_points = {"vertex": "vert", "fragment": "frag"}
    keywords = hlsl_words.WORDS
    generated_names = frozenset(
        "vert frag VertexInput VertexOutput albedo_sampler sway_displacement".split()
    )
    reserved_patterns = hlsl_words.PATTERNS
    # D3D11: a constant buffer holds 4096 vec4s.
    limits = Limits(uniform_buffer_bytes=65536, reason="a D3D11 constant buffer")
    field_pass_outputs = {"module": ".update.hlsl"}
    fragment_stage = True
    field_pass_entry_points = {"vertex": "sway_field_vs", "fragment": "sway_field_fs"}

    def field_pass(self, field, node, uniforms, variant: str) -> dict[str, str]:
        from swaygen.targets.hlsl.field_pass import hlsl

        return hlsl(field, node, uniforms, variant, self.dialect)

    @property
    def dialect(self) -> Dialect:
        return HLSLDialect()

    def texture_binding(self, k: int, declared: str) -> dict:
        sampler = self.dialect.sampler_name(declared)
        return {
            "texture": declared,
            "register": f"t{k}",
            "sampler": sampler,
            "sampler_register": f"s{k}",
        }

    def job_problem(self, files: dict, entries: dict[str, str]) -> str | None:
        if not entries or not set(entries) <= {"vertex", "fragment"}:
            return f"hlsl needs entries for vertex and fragment, got {entries}"
        return super().job_problem(files, entries)

    def verify_runner(self):
        from swaygen.targets.hlsl.verify import RUNNER

        return RUNNER

    def validators(self, options: dict[str, str]) -> list:
        from swaygen.validate.plugin import GLSLANG_HLSL

        return [GLSLANG_HLSL]


TARGETS = (HLSLTarget(),)
