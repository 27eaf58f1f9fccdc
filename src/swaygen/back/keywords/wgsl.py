"""WGSL (W3C WebGPU Shading Language): the wgsl target.

The wgsl target reads every uniform as a member of its bind group's struct (`frame.wind`), and
a member name only has to be an identifier: not a keyword or reserved word (the target also
keeps the predeclared type names free). Predeclared functions and enumerants cannot collide
with a member; they are listed for the cross-target test and for code that names them.
"""

from __future__ import annotations

import re

from swaygen.back.keywords import Family, words

# WGSL (gpuweb/gpuweb wgsl/index.bs), section "Keyword Summary" (#keyword-summary): 16.1 in the
# editor's draft of 2026-08 (da251f9), 15.1 in the 2024 drafts the Candidate Recommendation
# came from (before 10 "Assertions" was added).
KEYWORDS = words(
    """alias break case const const_assert continue continuing default diagnostic discard else
    enable false fn for if let loop override requires return struct switch true var while"""
)
# Section "Reserved Words" (#reserved-words, wgsl.reserved.bs.include): 16.2 in the draft, 15.2
# in 2024. `noncoherent` and `non_coherent` were reserved in September 2024.
RESERVED = words(
    """NULL Self abstract active alignas alignof as asm asm_fragment async attribute auto await
    become cast catch class co_await co_return co_yield coherent column_major common compile
    compile_fragment concept const_cast consteval constexpr constinit crate debugger decltype
    delete demote demote_to_helper do dynamic_cast enum explicit export extends extern external
    fallthrough filter final finally friend from fxgroup get goto groupshared highp impl
    implements import inline instanceof interface layout lowp macro macro_rules match mediump
    meta mod module move mut mutable namespace new nil noexcept noinline nointerpolation
    non_coherent noncoherent noperspective null nullptr of operator package packoffset partition
    pass patch
    pixelfragment precise precision premerge priv protected pub public readonly ref regardless
    register reinterpret_cast require resource restrict self set shared sizeof smooth snorm
    static static_assert static_cast std subroutine super target template this thread_local
    throw trait try type typedef typeid typename typeof union unless unorm unsafe unsized use
    using varying virtual volatile wgsl where with writeonly yield"""
)
# Section "Predeclared Types and Type-Generators Summary" (6.10 in the draft, 6.9 in 2024; the
# vector, matrix and texture families are the patterns below).
TYPES = words("bool f16 f32 i32 u32 array atomic ptr sampler sampler_comparison")
# Section "Predeclared enumerants" (6.4.1 in the draft, 6.3.1 in 2024): access modes, address
# spaces, texel formats (not the texture_formats_tier1 extension's); and the interpolation type
# and sampling names, which 3.8.6 / 3.8.7 "Context-Dependent Names" list.
ENUMERANTS = words(
    """read write read_write function private workgroup uniform storage handle perspective
    linear flat center centroid sample first either rgba8unorm rgba8snorm rgba8uint rgba8sint
    rgba16uint rgba16sint rgba16float r32uint r32sint r32float rg32uint rg32sint rg32float
    rgba32uint rgba32sint rgba32float bgra8unorm"""
)
# Chapter "Built-in Functions" (17 in the draft, 16 in 2024), less the subgroup and quad
# functions (the `subgroups` extension) and the buffer-view ones (the `buffer_view` language
# extension, 2026): none can collide with a member.
FUNCTIONS = words(
    """bitcast all any select arrayLength abs acos acosh asin asinh atan atanh atan2 ceil clamp
    cos cosh countLeadingZeros countOneBits countTrailingZeros cross degrees determinant
    distance dot dot4U8Packed dot4I8Packed exp exp2 extractBits faceForward firstLeadingBit
    firstTrailingBit floor fma fract frexp insertBits inverseSqrt ldexp length log log2 max min
    mix modf normalize pow quantizeToF16 radians reflect refract reverseBits round saturate sign
    sin sinh smoothstep sqrt step tan tanh transpose trunc dpdx dpdxCoarse dpdxFine dpdy
    dpdyCoarse dpdyFine fwidth fwidthCoarse fwidthFine textureDimensions textureGather
    textureGatherCompare textureLoad textureNumLayers textureNumLevels textureNumSamples
    textureSample textureSampleBias textureSampleCompare textureSampleCompareLevel
    textureSampleGrad textureSampleLevel textureSampleBaseClampToEdge textureStore atomicLoad
    atomicStore atomicAdd atomicSub atomicMax atomicMin atomicAnd atomicOr atomicXor
    atomicExchange atomicCompareExchangeWeak pack4x8snorm pack4x8unorm pack4xI8 pack4xU8
    pack4xI8Clamp pack4xU8Clamp pack2x16snorm pack2x16unorm pack2x16float unpack4x8snorm
    unpack4x8unorm unpack4xI8 unpack4xU8 unpack2x16snorm unpack2x16unorm unpack2x16float
    storageBarrier textureBarrier workgroupBarrier workgroupUniformLoad"""
)
# What the wgsl target keeps free in a struct (see above).
MEMBER_RESERVED = KEYWORDS | RESERVED | TYPES
WORDS = MEMBER_RESERVED | ENUMERANTS | FUNCTIONS
PATTERNS = (
    # vec3f, vec4<f32>'s generator, mat4x4h, texture_2d, texture_depth_2d, texture_storage_2d
    re.compile(r"^(?:vec[2-4][fhiu]?|mat[2-4]x[2-4][fh]?|texture_\w+)$"),
)
FAMILY = Family("wgsl", WORDS, PATTERNS, ("vec3f", "mat4x4h", "texture_2d", "texture_depth_2d"))
