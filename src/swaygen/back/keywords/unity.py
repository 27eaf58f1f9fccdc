"""Unity's names: ShaderLab, UnityCG (built-in pipeline) and URP's ShaderLibrary over Core's:
the unity and urp targets (with the HLSL family).

The Unity targets name a material property `_<Pascal>` and a per-frame input `_Sway<Semantic>`
(targets/unity), so the names that can collide are Unity's own underscore globals: a
`time_parameters` parameter would be `_TimeParameters`, which URP declares. The rest (ShaderLab
words, helpers, macros) is listed for the cross-target test and for names as written.
"""

from __future__ import annotations

import re

from swaygen.back.keywords import Family, words

# ShaderLab's block keywords and property types (Unity manual, "ShaderLab: defining a Shader
# object", "Properties", "Pass" and the render-state commands).
SHADERLAB = words(
    """Shader Properties SubShader Pass Tags Cull ZWrite ZTest ZClip Blend BlendOp Offset
    Fallback CustomEditor Range Float Int Integer Color Vector Cube LOD Name UsePass GrabPass
    Stencil ColorMask AlphaToMask Conservative Lighting SeparateSpecular Material PackageRequirements
    CGPROGRAM ENDCG CGINCLUDE HLSLPROGRAM ENDHLSL HLSLINCLUDE GLSLPROGRAM ENDGLSL On Off Back
    Front"""
)
# UnityCG.cginc's structures and helpers that do not follow the `unity_` / `Unity` / ALL_CAPS
# conventions (the patterns below).
UNITYCG = words(
    """appdata_base appdata_tan appdata_full appdata_img v2f_img vert_img LinearEyeDepth
    Linear01Depth ObjSpaceViewDir ObjSpaceLightDir WorldSpaceViewDir WorldSpaceLightDir
    ShadeVertexLights ShadeSH9 EncodeFloatRGBA DecodeFloatRGBA EncodeViewNormalStereo
    DecodeViewNormalStereo EncodeDepthNormal DecodeDepthNormal GammaToLinearSpace
    LinearToGammaSpace ComputeScreenPos ComputeGrabScreenPos"""
)
# The built-in pipeline's shader variables (UnityShaderVariables.cginc, UnityLightingCommon)
# and the conventional material properties of Standard and URP Lit.
BUILTIN_VARIABLES = words(
    """_Time _SinTime _CosTime _DeltaTime _WorldSpaceCameraPos _ProjectionParams _ScreenParams
    _ZBufferParams _LightColor0 _WorldSpaceLightPos0 _LightPositionRange _LightProjectionParams
    _LightDirection _LightPosition _MainTex _MainTex_ST _Color _Cutoff _Glossiness _Metallic
    _BumpMap _BaseMap _BaseMap_ST _BaseColor _Surface _Blend _Cull _AlphaClip _QueueOffset
    _SrcBlend _DstBlend _ZWrite _Smoothness"""
)
# URP's ShaderLibrary (Unity-Technologies/Graphics, com.unity.render-pipelines.universal, URP
# 17 / Unity 6): the underscore globals of UnityInput.hlsl, Input.hlsl and Shadows.hlsl, which
# the urp target's passes include through Core.hlsl, Lighting.hlsl and Shadows.hlsl.
URP_VARIABLES = words(
    """_Time _SinTime _CosTime _TimeParameters _LastTimeParameters _WorldSpaceCameraPos
    _ProjectionParams _ScreenParams _ZBufferParams _ScaleBias _ScaleBiasRt _RTHandleScale
    _PrevViewProjMatrix _NonJitteredViewProjMatrix _ViewProjMatrix _PrevViewProjMatrixStereo
    _NonJitteredViewProjMatrixStereo _ViewProjMatrixStereo _ViewMatrix _ProjMatrix
    _InvViewProjMatrix _InvViewMatrix _InvProjMatrix _InvProjParam _ScreenSize _FrustumPlanes
    _GlossyEnvironmentColor _SubtractiveShadowColor _GlossyEnvironmentCubeMap
    _GlossyEnvironmentCubeMap_HDR _InvCameraViewProj _ScaledScreenParams _GlobalMipBias
    _AlphaToMaskAvailable _MainLightPosition _MainLightColor _MainLightOcclusionProbes
    _MainLightLayerMask _AmbientOcclusionParam _AdditionalLightsCount _RenderingLayerMaxInt
    _RenderingLayerRcpMaxInt _ScreenCoordScaleBias _ScreenSizeOverride _FPParams0 _FPParams1
    _AdditionalLightsBuffer _AdditionalLightsIndices _AdditionalLightsPosition
    _AdditionalLightsColor _AdditionalLightsAttenuation _AdditionalLightsSpotDir
    _AdditionalLightsOcclusionProbes _AdditionalLightsLayerMasks _ScreenSpaceShadowmapTexture
    _MainLightShadowmapTexture _AdditionalLightsShadowmapTexture _MainLightWorldToShadow
    _CascadeShadowSplitSpheres0 _CascadeShadowSplitSpheres1 _CascadeShadowSplitSpheres2
    _CascadeShadowSplitSpheres3 _CascadeShadowSplitSphereRadii _MainLightShadowOffset0
    _MainLightShadowOffset1 _MainLightShadowParams _MainLightShadowmapSize
    _AdditionalShadowOffset0 _AdditionalShadowOffset1 _AdditionalShadowFadeParams
    _AdditionalShadowmapSize _AdditionalShadowParams _AdditionalLightsWorldToShadow
    _AdditionalShadowParams_SSBO _AdditionalLightsWorldToShadow_SSBO _ShadowBias
    _LightDirection _LightPosition"""
)
# Core's and URP's functions and types the urp target's code calls or sits beside
# (SpaceTransforms.hlsl, Common.hlsl, ShaderVariablesFunctions.hlsl, Lighting.hlsl).
URP_FUNCTIONS = words(
    """TransformObjectToWorld TransformWorldToObject TransformObjectToWorldDir
    TransformWorldToObjectDir TransformObjectToWorldNormal TransformWorldToObjectNormal
    TransformWorldToView TransformWorldToHClip TransformObjectToHClip TransformWViewToHClip
    TransformWorldToViewDir TransformWorldToHClipDir GetObjectToWorldMatrix
    GetWorldToObjectMatrix GetWorldToViewMatrix GetWorldToHClipMatrix GetViewToHClipMatrix
    GetVertexPositionInputs GetVertexNormalInputs VertexPositionInputs VertexNormalInputs
    GetMainLight GetAdditionalLight GetAdditionalLightsCount Light InputData SurfaceData
    BRDFData UniversalFragmentPBR UniversalFragmentBlinnPhong SampleSH SampleSHVertex
    ComputeFogFactor MixFog ApplyShadowBias GetShadowCoord TransformWorldToShadowCoord
    OptimizeProjectionMatrix SafeNormalize PositivePow Max3 Min3 FastSign LerpWhiteTo
    Luminance GetNormalizedScreenSpaceUV GetCameraPositionWS GetWorldSpaceViewDir
    GetWorldSpaceNormalizeViewDir real real2 real3 real4 real2x2 real3x3 real4x4"""
)
WORDS = SHADERLAB | UNITYCG | BUILTIN_VARIABLES | URP_VARIABLES | URP_FUNCTIONS
PATTERNS = (
    # Unity's own prefixes (unity_ObjectToWorld, UnityObjectToClipPos, UNITY_MATRIX_VP,
    # URP's urp_ZBins, the fixed-function glstate_ matrices) ...
    re.compile(r"^(?:unity_|Unity|UNITY_|urp_|glstate_)"),
    # ... ALL_CAPS names: UnityCG and URP are full of macros (SHADOWS_DEPTH, V2F_SHADOW_CASTER,
    # TEXTURE2D, SAMPLER, ...) that would replace a uniform of that name ...
    re.compile(r"^[A-Z][A-Z0-9_]*$"),
    # ... and Cg's sampler functions and types (tex2Dlod, texCUBEbias, sampler2D_float).
    re.compile(r"^(?:tex2D|texCUBE|sampler)\w*$"),
)
FAMILY = Family(
    "unity",
    WORDS,
    PATTERNS,
    (
        "UNITY_MATRIX_VP",
        "SHADOWS_DEPTH",
        "V2F_SHADOW_CASTER",
        "unity_ObjectToWorld",
        "UnityObjectToClipPos",
        "urp_Tiles",
        "glstate_matrix_projection",
        "tex2Dlod",
        "sampler2D_float",
    ),
)
