"""HLSL (Shader Model 5/6, and the Cg-style texture functions Unity's Cg still uses): the hlsl,
unity and urp targets.

A uniform may not take a keyword or reserved word, and a global of an intrinsic's name hides
the intrinsic for the code after it.
"""

from __future__ import annotations

import re

from swaygen.back.keywords import Family, words

# Microsoft's "Keywords" page (learn.microsoft.com/windows/win32/direct3dhlsl/
# dx-graphics-hlsl-appendix-keywords); types of the numeric and resource families are patterns.
# The last line is not on that page: `globallycoherent` (a storage class of "Variable Syntax"),
# the sampler types sampler1D ... samplerCUBE ("Sampler Type") and Shader Model 5.1's
# `ConstantBuffer`.
KEYWORDS = words(
    """AppendStructuredBuffer asm asm_fragment BlendState bool break Buffer ByteAddressBuffer case
    cbuffer centroid class column_major compile compile_fragment CompileShader const continue
    ComputeShader ConsumeStructuredBuffer default DepthStencilState DepthStencilView discard do
    double DomainShader dword else export extern false float for fxgroup GeometryShader
    groupshared half Hullshader HullShader if in inline inout InputPatch int interface line
    lineadj linear LineStream matrix min16float min10float min16int min12int min16uint
    namespace nointerpolation noperspective NULL out OutputPatch packoffset pass pixelfragment
    PixelShader pixelshader point PointStream precise RasterizerState RenderTargetView return
    register row_major RWBuffer RWByteAddressBuffer RWStructuredBuffer RWTexture1D
    RWTexture1DArray RWTexture2D RWTexture2DArray RWTexture3D sample sampler SamplerState
    SamplerComparisonState sampler_state shared snorm stateblock stateblock_state static string
    struct switch StructuredBuffer tbuffer technique technique10 technique11 texture Texture
    Texture1D Texture1DArray Texture2D Texture2DArray Texture2DMS Texture2DMSArray Texture3D
    TextureCube TextureCubeArray true typedef triangle triangleadj TriangleStream uint uniform
    unorm unsigned vector vertexfragment VertexShader vertexshader void volatile while
    globallycoherent sampler1D sampler2D sampler3D samplerCUBE ConstantBuffer"""
)
# Microsoft's "Reserved Words" page (dx-graphics-hlsl-appendix-reserved-words).
RESERVED = words(
    """auto case catch char class const_cast default delete dynamic_cast enum explicit friend
    goto long mutable new operator private protected public reinterpret_cast short signed
    sizeof static_cast template this throw try typename union unsigned using virtual"""
)
# "Intrinsic Functions" (dx-graphics-hlsl-intrinsic-functions), Shader Model 1 to 5.
INTRINSICS = words(
    """abort abs acos all AllMemoryBarrier AllMemoryBarrierWithGroupSync any asdouble asfloat
    asin asint asuint atan atan2 ceil CheckAccessFullyMapped clamp clip cos cosh countbits cross
    D3DCOLORtoUBYTE4 ddx ddx_coarse ddx_fine ddy ddy_coarse ddy_fine degrees determinant
    DeviceMemoryBarrier DeviceMemoryBarrierWithGroupSync distance dot dst errorf
    EvaluateAttributeCentroid EvaluateAttributeAtSample EvaluateAttributeSnapped exp exp2
    f16tof32 f32tof16 faceforward firstbithigh firstbitlow floor fma fmod frac frexp fwidth
    GetRenderTargetSampleCount GetRenderTargetSamplePosition GroupMemoryBarrier
    GroupMemoryBarrierWithGroupSync InterlockedAdd InterlockedAnd InterlockedCompareExchange
    InterlockedCompareStore InterlockedExchange InterlockedMax InterlockedMin InterlockedOr
    InterlockedXor isfinite isinf isnan ldexp length lerp lit log log10 log2 mad max min modf
    msad4 mul noise normalize pow printf Process2DQuadTessFactorsAvg
    Process2DQuadTessFactorsMax Process2DQuadTessFactorsMin ProcessIsolineTessFactors
    ProcessQuadTessFactorsAvg ProcessQuadTessFactorsMax ProcessQuadTessFactorsMin
    ProcessTriTessFactorsAvg ProcessTriTessFactorsMax ProcessTriTessFactorsMin radians rcp
    reflect refract reversebits round rsqrt saturate sign sin sincos sinh smoothstep sqrt step
    tan tanh tex1D tex1Dbias tex1Dgrad tex1Dlod tex1Dproj tex2D tex2Dbias tex2Dgrad tex2Dlod
    tex2Dproj tex3D tex3Dbias tex3Dgrad tex3Dlod tex3Dproj texCUBE texCUBEbias texCUBEgrad
    texCUBElod texCUBEproj transpose trunc"""
)
# The texture and buffer methods ("Texture2D" object page: Sample, SampleLevel, Load, ...):
# members, so they cannot clash with a global, but a reader of the HLSL sees them as the API.
METHODS = words(
    """Sample SampleBias SampleCmp SampleCmpLevelZero SampleGrad SampleLevel Load GetDimensions
    CalculateLevelOfDetail CalculateLevelOfDetailUnclamped Gather GatherRed GatherGreen
    GatherBlue GatherAlpha GatherCmp GatherCmpRed GetSamplePosition Append Consume
    IncrementCounter DecrementCounter Store Store2 Store3 Store4 Load2 Load3 Load4"""
)
WORDS = KEYWORDS | RESERVED | INTRINSICS | METHODS
PATTERNS = (
    # The numeric type families (float3x4, min16float2, int64_t3, ...) and the resource types
    # (RWTexture2DArray, RasterizerOrderedBuffer, StructuredBuffer, ...).
    re.compile(
        r"^(?:(?:bool|int|uint|dword|half|float|double|fixed|min16float|min10float|min16int"
        r"|min12int|min16uint|int16_t|uint16_t|int64_t|uint64_t|float16_t|float32_t|float64_t)"
        r"[1-4](?:x[1-4])?"
        r"|(?:RW|RasterizerOrdered)?(?:Texture|Buffer|StructuredBuffer)\w*)$"
    ),
    # Shader Model 6 wave and quad intrinsics (WaveActiveSum, QuadReadAcrossX, ...).
    re.compile(r"^(?:Wave|Quad)[A-Z]\w*$"),
)
FAMILY = Family(
    "hlsl",
    WORDS,
    PATTERNS,
    ("float3x3", "min16float2", "RWTexture2DArray", "int64_t2", "WaveActiveSum", "QuadReadAcrossX"),
)
