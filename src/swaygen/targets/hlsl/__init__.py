"""Standalone Cg/HLSL: one file per variant, entry points `vert` and `frag`.

Validated by glslang's HLSL front end to SPIR-V, then spirv-val.
"""

from __future__ import annotations

import re

from swaygen.back.printer import PREC_ATOM, Dialect
from swaygen.back.target import D3D_CLIP, Limits, Output, Target
from swaygen.ir.types import Type

# HLSL's reserved words (the DirectX HLSL keyword list) and the intrinsics a uniform would hide.
KEYWORDS = frozenset(
    """AppendStructuredBuffer asm asm_fragment BlendState bool break Buffer ByteAddressBuffer case
    cbuffer centroid class column_major compile compile_fragment CompileShader const continue
    ComputeShader ConsumeStructuredBuffer default DepthStencilState DepthStencilView discard do
    double DomainShader dword else export extern false float for fxgroup GeometryShader
    globallycoherent groupshared half Hullshader HullShader if in inline inout InputPatch int
    interface line lineadj linear LineStream matrix min16float min10float min16int min12int
    min16uint namespace nointerpolation noperspective NULL out OutputPatch packoffset pass
    pixelfragment PixelShader point PointStream precise RasterizerState RenderTargetView return
    register row_major RWBuffer RWByteAddressBuffer RWStructuredBuffer RWTexture1D RWTexture2D
    RWTexture3D sample sampler SamplerState SamplerComparisonState shared snorm stateblock
    stateblock_state static string struct switch StructuredBuffer tbuffer technique technique10
    technique11 texture Texture1D Texture2D Texture3D TextureCube triangle triangleadj
    TriangleStream true typedef uniform unorm uint unsigned vector vertexfragment VertexShader
    void volatile while sampler1D sampler2D sampler3D samplerCUBE auto catch char const_cast
    delete dynamic_cast enum explicit friend goto long mutable new operator private protected
    public reinterpret_cast short signed sizeof static_cast template this throw try typename
    union using virtual
    abs acos all any asfloat asin asint asuint atan atan2 ceil clamp clip cos cosh countbits
    cross ddx ddx_coarse ddx_fine ddy ddy_coarse ddy_fine degrees determinant distance dot dst
    errorf exp exp2 f16tof32 f32tof16 faceforward firstbithigh firstbitlow floor fma fmod frac
    frexp fwidth isfinite isinf isnan ldexp length lerp lit log log10 log2 mad max min modf
    msad4 mul noise normalize pow printf radians rcp reflect refract reversebits round rsqrt
    saturate sign sin sincos sinh smoothstep sqrt step tan tanh tex1D tex1Dlod tex2D tex2Dbias
    tex2Dgrad tex2Dlod tex2Dproj tex3D texCUBE texCUBElod transpose trunc abort""".split()
)

# Type families (float3x4, min16float2, RWTexture2DArray, ...).
TYPE_NAMES = re.compile(
    r"^(?:(?:bool|int|uint|dword|half|float|double|fixed|min16float|min10float|min16int"
    r"|min12int|min16uint|int64_t|uint64_t|float16_t)[1-4](?:x[1-4])?"
    r"|(?:RW|RasterizerOrdered)?(?:Texture|Buffer|StructuredBuffer)\w*)$"
)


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
        "texture2d": "Texture2D",
    }
    functions = {"fract": "frac", "mix": "lerp"}

    def loop_open(self, var: str, count: int) -> str:
        # Loop sizes are small constants: unrolled, each player/shot is straight-line code.
        return "[unroll] " + super().loop_open(var, count)

    def matvec(self, matrix: str, vector: str) -> tuple[str, int]:
        # `*` is componentwise in HLSL; mul(M, v) treats v as a column vector (as the model
        # matrix is used everywhere here: mul(unity_ObjectToWorld, v)).
        return f"mul({matrix}, {vector})", PREC_ATOM

    def splat(self, ty: Type, scalar: str) -> str:
        # A cast broadcasts a scalar in HLSL; `float3(x)` is not valid HLSL.
        return f"(({self.type_name(ty)})({scalar}))"


class HLSLTarget(Target):
    clip_space = D3D_CLIP
    name = "hlsl"
    description = "standalone Cg/HLSL, entry points vert and frag"
    template_folder = "hlsl"
    outputs = (Output("module", "shader.hlsl.j2", ".hlsl"),)
    entry_points = {"vertex": "vert", "fragment": "frag"}
    keywords = KEYWORDS
    generated_names = frozenset(
        "vert frag VertexInput VertexOutput albedo_sampler sway_displacement".split()
    )
    reserved_patterns = (TYPE_NAMES,)
    # D3D11: a constant buffer holds 4096 vec4s.
    limits = Limits(uniform_buffer_bytes=65536, reason="a D3D11 constant buffer")

    @property
    def dialect(self) -> Dialect:
        return HLSLDialect()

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
