"""Identifiers that user names may not take because a target language reserves them.

Uniform names reach the emitted code (and the manifest) unchanged, so they must be legal in
every target. Local names (lets, term parameters, channels) are renamed by the printers and
need no such care.
"""

from __future__ import annotations

import re

GLSL = set(
    """attribute const uniform varying break continue do for while if else in out inout float
    int void bool true false lowp mediump highp precision invariant discard return mat2 mat3 mat4
    vec2 vec3 vec4 ivec2 ivec3 ivec4 bvec2 bvec3 bvec4 sampler2D samplerCube struct asm class
    union enum typedef template this packed goto switch default inline noinline volatile public
    static extern external interface flat long short double half fixed unsigned superp input
    output hvec2 hvec3 hvec4 dvec2 dvec3 dvec4 fvec2 fvec3 fvec4 sampler1D sampler3D
    sampler1DShadow sampler2DShadow sampler2DRect sampler3DRect sampler2DRectShadow sizeof cast
    namespace using layout centroid smooth case uint sample patch subroutine common partition
    active filter image resource coherent restrict readonly writeonly noperspective precise
    buffer shared texture""".split()
)

HLSL = set(
    """AppendStructuredBuffer asm asm_fragment BlendState bool break Buffer ByteAddressBuffer case
    cbuffer centroid class column_major compile compile_fragment CompileShader const continue
    ComputeShader ConsumeStructuredBuffer default DepthStencilState DepthStencilView discard do
    double DomainShader dword else export extern false float for fxgroup GeometryShader
    groupshared half Hullshader if in inline inout InputPatch int interface line lineadj linear
    LineStream matrix min16float min10float min16int min12int min16uint namespace nointerpolation
    noperspective NULL out OutputPatch packoffset pass pixelfragment PixelShader point
    PointStream precise RasterizerState RenderTargetView return register row_major RWBuffer
    RWByteAddressBuffer RWStructuredBuffer RWTexture1D RWTexture2D RWTexture3D sample sampler
    SamplerState SamplerComparisonState shared snorm stateblock stateblock_state static string
    struct switch StructuredBuffer tbuffer technique technique10 technique11 texture Texture1D
    Texture2D Texture3D TextureCube triangle triangleadj TriangleStream true typedef uniform
    unorm uint unsigned vector vertexfragment VertexShader void volatile while float2 float3
    float4 float4x4 half4 fixed4 sampler2D tex2D""".split()
)

WGSL = set(
    """alias break case const const_assert continue continuing default diagnostic discard else
    enable false fn for if let loop override requires return struct switch true var while
    NULL Self abstract active alignas alignof as asm asm_fragment async attribute auto await
    become cast catch class co_await co_return co_yield coherent column_major common compile
    compile_fragment concept const_cast consteval constexpr constinit crate debugger decltype
    delete demote demote_to_helper do dynamic_cast enum explicit export extends extern external
    fallthrough filter final finally friend from fxgroup get goto groupshared highp impl implements
    import inline instanceof interface layout lowp macro macro_rules match mediump meta mod
    module move mut mutable namespace new nil noexcept noinline nointerpolation noperspective
    null nullptr of operator package packoffset partition pass patch pixelfragment precise
    precision premerge priv protected pub public readonly ref regardless register
    reinterpret_cast require resource restrict self set shared sizeof smooth snorm static
    static_assert static_cast std subroutine super target template this thread_local throw
    trait try type typedef typeid typename typeof union unless unorm unsafe unsized use using
    varying virtual volatile wgsl where with writeonly yield f32 f16 i32 u32 bool vec2 vec3
    vec4 mat4x4 array atomic sampler texture_2d""".split()
)

RESERVED_ANYWHERE = GLSL | HLSL | WGSL

# Builtin functions of the targets: a uniform of that name would hide the function.
FUNCTIONS = set(
    """sin cos tan asin acos atan atan2 sinh cosh tanh asinh acosh atanh pow exp exp2 log log2
    log10 sqrt inversesqrt rsqrt abs sign floor ceil fract frac mod fmod modf frexp ldexp min max
    clamp saturate mix lerp step smoothstep length distance dot cross normalize reflect refract
    faceforward mul texture2D texture2DProj texture2DLod textureCube texture textureLod
    textureProj textureSize texelFetch textureGrad textureSample textureSampleLevel
    textureLoad textureDimensions tex2D tex2Dlod tex2Dproj texCUBE clip select all any not
    lessThan lessThanEqual greaterThan greaterThanEqual equal notEqual isnan isinf radians
    degrees transpose determinant inverse outerProduct matrixCompMult round roundEven trunc
    ddx ddy dFdx dFdy fwidth dpdx dpdy fma mad rcp sincos noise asfloat asint asuint
    floatBitsToInt intBitsToFloat packHalf2x16 unpackHalf2x16 bitcast arrayLength
    countOneBits reverseBits firstbithigh firstbitlow extractBits insertBits pack4x8snorm
    unpack4x8snorm storageBarrier workgroupBarrier discard abort errorf printf""".split()
)

# Names the generated skeleton declares (attributes, structs, entry points, module variables).
GENERATED = set(
    """model view_projection albedo albedo_sampler main vert frag vert_shadow frag_shadow vs_main
    fs_main position normal color uv0 u VertexInput VertexOutput SwayUniforms appdata v2f
    v2f_shadow""".split()
)

# Type-name families of the targets (float3x4, min16float2, uvec3, mat2x3, vec3f, sampler2DArray...).
TYPE_PATTERN = re.compile(
    r"^(?:(?:bool|int|uint|dword|half|float|double|fixed|min16float|min10float|min16int"
    r"|min12int|min16uint|int64_t|uint64_t|float16_t)[1-4](?:x[1-4])?"
    r"|[biud]?vec[2-4][fhiu]?|d?mat[2-4](?:x[2-4])?[fh]?"
    r"|[iu]?(?:sampler|image|texture)\w*|(?:RW)?(?:Texture|Buffer|StructuredBuffer)\w*)$"
)


def reserved_reason(name: str) -> str | None:
    """Why `name` cannot be a uniform name, or None if it can."""
    if name.startswith(("sway_", "gl_", "_", "unity_")):
        return "names starting with `sway_`, `gl_`, `unity_` or `_` are reserved for generated code"
    if "__" in name:
        return "names containing `__` are reserved in GLSL"
    if name in GENERATED:
        return f"`{name}` is declared by the generated shader"
    if name in FUNCTIONS:
        return f"`{name}` is a builtin function in the target languages"
    langs = [
        lang for lang, words in (("GLSL", GLSL), ("HLSL", HLSL), ("WGSL", WGSL)) if name in words
    ]
    if langs:
        listed = langs[0] if len(langs) == 1 else ", ".join(langs[:-1]) + " and " + langs[-1]
        return f"`{name}` is a reserved word in {listed}"
    if TYPE_PATTERN.match(name):
        return f"`{name}` is a type name in a target language"
    return None
