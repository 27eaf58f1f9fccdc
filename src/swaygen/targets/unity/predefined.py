"""What Unity's shader compiler gives a program before its first line, for the Slang check
(slang.py): the macros it predefines per graphics API, the types Slang lacks (min16float), and
the warnings of URP's library that say nothing about generated code."""

from __future__ import annotations

# What Unity's shader compiler defines before a program, per graphics API (Unity 6.2,
# URP 17.2): the API and platform class (Manual: "Built-in shader macros"), the Unity version,
# the compiler, the default graphics-tier defines of a desktop (or mobile) player
# (BuiltinShaderDefine), and, per stage and program, SHADER_STAGE_* and SHADER_TARGET (see
# `defines_for`).
UNITY_VERSION = "600020"  # 6000.2.0: major * 100 + minor * 10 + patch, as 202120 is 2021.2
_TIER_DESKTOP = {
    "UNITY_ENABLE_REFLECTION_BUFFERS": "1",
    "UNITY_PBS_USE_BRDF1": "1",
    "UNITY_SPECCUBE_BOX_PROJECTION": "1",
    "UNITY_SPECCUBE_BLENDING": "1",
    "UNITY_ENABLE_DETAIL_NORMALMAP": "1",
    "UNITY_LIGHT_PROBE_PROXY_VOLUME": "1",
    "UNITY_LIGHTMAP_FULL_HDR": "1",
    "UNITY_ENABLE_NATIVE_SHADOW_LOOKUPS": "1",
}
PREDEFINED: dict[str, dict[str, str]] = {
    "vulkan": {
        "SHADER_API_VULKAN": "1",
        "SHADER_API_DESKTOP": "1",
        "UNITY_VERSION": UNITY_VERSION,
        "UNITY_COMPILER_HLSL": "1",
        "UNITY_COMPILER_HLSLCC": "1",
        **_TIER_DESKTOP,
    },
    "d3d11": {
        "SHADER_API_D3D11": "1",
        "SHADER_API_DESKTOP": "1",
        "UNITY_VERSION": UNITY_VERSION,
        "UNITY_COMPILER_HLSL": "1",
        **_TIER_DESKTOP,
    },
    # Android Vulkan: SHADER_API_MOBILE makes Core's `half` a `min16float` (Common.hlsl)
    "vulkan-mobile": {
        "SHADER_API_VULKAN": "1",
        "SHADER_API_MOBILE": "1",
        "UNITY_PLATFORM_ANDROID": "1",
        "UNITY_VERSION": UNITY_VERSION,
        "UNITY_COMPILER_HLSL": "1",
        "UNITY_COMPILER_HLSLCC": "1",
        "UNITY_FRAMEBUFFER_FETCH_AVAILABLE": "1",
        "UNITY_NO_SCREENSPACE_SHADOWS": "1",
    },
}
_STAGE_MACRO = {"vertex": "SHADER_STAGE_VERTEX", "fragment": "SHADER_STAGE_FRAGMENT"}
# Slang has `half` (16-bit) but no `min16float` family: HLSL's minimum-precision types, which
# Unity's compilers know, become Slang's half, still apart from float.
PRELUDE = (
    "".join(
        f"typedef half{n} min16float{n};\n"
        for n in ("", "2", "3", "4", "2x2", "2x3", "2x4", "3x2", "3x3", "3x4", "4x2", "4x3", "4x4")
    )
    + "".join(
        f"typedef {t}{n} min16{t}{n};\n" for t in ("int", "uint") for n in ("", "2", "3", "4")
    )
    # FXC's DX9-style sampler2D / tex2D, which Core's MetaPass.hlsl uses under
    # EDITOR_VISUALIZATION (Core emulates them the same way for DXC: Common.hlsl)
    + "struct sampler2D { Texture2D<float4> t; SamplerState s; };\n"
    + "float4 tex2D(sampler2D x, float2 v) { return x.t.Sample(x.s, v); }\n"
)
# Warnings that URP's library raises by the hundred and that say nothing about generated code:
# an undefined macro in #if (15205), implicit float/half conversions (30081), `?:` on
# vectors (30056), unknown pragmas such as `multi_compile` (15400, 15401, 15601), globals
# outside a cbuffer (39019: Unity's own convention).
QUIET = "15205,15400,15401,15601,30081,30056,39019"
