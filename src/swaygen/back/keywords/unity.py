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
# The built-in pipeline's names, read in its shader includes of Unity 6000.0.81f1 (Unity 6 LTS;
# the chsxf/unity-built-in-shaders mirror, tag v6000.0.81f1, Shaders/CGIncludes/). A Surface
# Shader with `Standard` lighting (the unity target) sees HLSLSupport, UnityShaderVariables,
# UnityShaderUtilities, UnityCG, UnityInstancing, Lighting, UnityPBSLighting, AutoLight and
# UnityMetaPass and what they include (UnityLightingCommon, UnityShadowLibrary,
# UnityGlobalIllumination, UnityImageBasedLighting, UnityStandardBRDF, UnityStandardUtils,
# UnityStandardConfig, UnityGBuffer, UnityDeprecated): their globals, macros, structures and
# functions that the patterns below do not cover. Locals and parameters are left out.
#
# The underscore globals (a parameter `light_texture0` would be `_LightTexture0`):
# UnityShaderVariables, UnityLightingCommon, AutoLight, UnityShadowLibrary, HLSLSupport,
# UnityMetaPass (its albedo checks).
BUILTIN_VARIABLES = words(
    """_Time _SinTime _CosTime _WorldSpaceCameraPos _ProjectionParams _ScreenParams
    _ZBufferParams _WorldSpaceLightPos0 _LightPositionRange _LightProjectionParams
    _LightShadowData _LightSplitsNear _LightSplitsFar _LightColor0 _SpecColor _LightTexture0
    _LightTextureB0 _ShadowMapTexture _ShadowMapTexture_TexelSize _ShadowOffsets _UnityFBInput
    _CheckAlbedo _AlbedoCompareColor _AlbedoMinLuminance _AlbedoMaxLuminance
    _AlbedoHueTolerance _AlbedoSaturationTolerance _CheckPureMetal"""
)
# The conventional material properties: what the Standard shader's includes declare
# (UnityStandardInput, UnityStandardShadow, UnityStandardParticles), the render-state properties
# of Standard.shader (_SrcBlend, _DstBlend, _ZWrite; the unity target declares them too), and URP
# Lit's.
MATERIAL_PROPERTIES = words(
    """_MainTex _MainTex_ST _Color _Cutoff _Glossiness _Metallic _BumpMap _BumpScale _DetailMask
    _DetailAlbedoMap _DetailAlbedoMap_ST _DetailNormalMap _DetailNormalMapScale _SpecGlossMap
    _MetallicGlossMap _GlossMapScale _OcclusionMap _OcclusionStrength _ParallaxMap _Parallax
    _UVSec _EmissionColor _EmissionMap _DitherMaskLOD _CameraDepthTexture _GrabTexture
    _SoftParticleFadeParams _CameraFadeParams _ColorAddSubDiff _DistortionBlend
    _DistortionStrengthScaled _SrcBlend _DstBlend _ZWrite _BaseMap _BaseMap_ST _BaseColor
    _Surface _Blend _Cull _AlphaClip _QueueOffset _Smoothness"""
)
# Macros that are not ALL_CAPS: HLSLSupport's (the semantics it redefines per platform, `fixed`,
# Cg's texRECT family), UnityCG's TransformStereoScreenSpaceTex, UnityShadowLibrary's
# unityShadowCoord types.
BUILTIN_MACROS = words(
    """SV_Target SV_Target0 SV_Target1 SV_Target2 SV_Target3 SV_Target4 SV_Target5 SV_Target6
    SV_Target7 SV_Depth fixed texRECT texRECTbias texRECTlod texRECTproj SampleCubeReflection
    TransformStereoScreenSpaceTex unityShadowCoord unityShadowCoord2 unityShadowCoord3
    unityShadowCoord4 unityShadowCoord4x4"""
)
# Structures (Lighting, UnityPBSLighting, UnityCG) and functions, by the file that defines them.
BUILTIN_FUNCTIONS = words(
    """SurfaceOutput SurfaceOutputStandard SurfaceOutputStandardSpecular v2f_vertex_lit
    unitySampleShadow
    DirLightmapDiffuse LightingBlinnPhong LightingBlinnPhong_Deferred LightingLambert
    LightingLambert_Deferred
    ComputeNonStereoScreenPos DecodeDirectionalLightmap DecodeFloatRG DecodeHDR DecodeLightmap
    DecodeLightmapDoubleLDR DecodeLightmapRGBM DecodeRealtimeLightmap EncodeFloatRG
    GammaToLinearSpaceExact IsGammaSpace LinearRgbToLuminance LinearToGammaSpaceExact MultiplyUV
    PackHeightmap ParallaxOffset SHEvalLinearL0L1 SHEvalLinearL0L1_SampleProbeVolume
    SHEvalLinearL2 Shade4PointLights ShadeSH12Order ShadeSH3Order ShadeVertexLightsFull
    TransformViewToProjection UnpackHeightmap UnpackNormal UnpackNormalDXT5nm
    UnpackNormalWithScale UnpackNormalmapRGorAG VertexLight
    BlinnTerm CookTorranceVisibilityTerm DecodeHDR_NoLinearSupportInSM2 DotClamped
    ImplicitVisibilityTerm KelemenVisibilityTerm LambertTerm LazarovFresnelTerm
    ModifiedKelemenVisibilityTerm RDFBlinnPhongNormalizedTerm RoughnessToSpecPower
    SebLagardeFresnelTerm SmithGGXVisibilityTerm
    DecodeDirectionalSpecularLightmap SubtractMainLightWithRealtimeAttenuationFromLightmap
    Hammersley2d Hash InitRandom IntegrateDFG IntegrateLD RadicalInverse_VdC ReverseBits32
    mipmapLevelToPerceptualRoughness perceptualRoughnessToMipmapLevel
    BRDF_Unity_Indirect LightingStandard LightingStandardSpecular
    LightingStandardSpecular_Deferred LightingStandard_Deferred
    ODSOffset
    LPPV_SampleProbeOcclusion SampleCubeDistance
    _UnityInternalGetAreaAboveFirstTexelUnderAIsocelesRectangleTriangle
    BRDF1_Unity_PBS BRDF2_Unity_PBS BRDF3_Direct BRDF3_Indirect BRDF3_Unity_PBS DisneyDiffuse
    FresnelLerp FresnelLerpFast FresnelTerm GGXTerm NDFBlinnPhongNormalizedTerm
    PerceptualRoughnessToRoughness PerceptualRoughnessToSpecPower Pow4 Pow5
    RoughnessToPerceptualRoughness SmithBeckmannVisibilityTerm SmithJointGGXVisibilityTerm
    SmithVisibilityTerm SmoothnessToPerceptualRoughness SmoothnessToRoughness
    BlendNormals BoxProjectedCubemapDirection CalculateSurfaceGradient CalculateSurfaceNormal
    CreateTangentToWorldPerVertex DiffuseAndSpecularFromMetallic
    EnergyConservationBetweenDiffuseAndSpecular LerpOneTo OneMinusReflectivityFromMetallic
    ParallaxOffset1Step PerturbNormal PreMultiplyAlpha ShadeSHPerPixel ShadeSHPerVertex
    SpecularStrength UnpackScaleNormal UnpackScaleNormalDXT5nm UnpackScaleNormalRGorAG"""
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
WORDS = (
    SHADERLAB
    | UNITYCG
    | BUILTIN_VARIABLES
    | MATERIAL_PROPERTIES
    | BUILTIN_MACROS
    | BUILTIN_FUNCTIONS
    | URP_VARIABLES
    | URP_FUNCTIONS
)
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
