// urp_stub.hlsl: a VALIDATION STAND-IN for the Universal Render Pipeline's ShaderLibrary, used
// only by swaygen's validators (glslang and Slang cannot see URP's own headers here). It is NOT
// URP's code and is never shipped with generated shaders. It declares, with the names and
// signatures of URP 17.2 (com.unity.render-pipelines.universal and .core, ShaderLibrary/*.hlsl),
// what swaygen's generated code uses, so that a real HLSL compiler type-checks the calls:
// structs with their fields, functions with their parameter types (`inout` where URP's are),
// the macros whose expansion depends on URP's keywords (lightmaps, probe volumes, shadows,
// instancing, XR) expanded the way URP's are. Bodies are simplified: they type-check like URP's,
// they do not light like it. Add a declaration here (same signature as URP's) when generated
// code needs more. bench/urp_real_library.py compiles the same shaders against URP itself.
//
// SWAYGEN_STUB_DISTINCT_HALF (the Slang check defines it; Slang, like Unity's compilers, keeps
// `half` and `min16float` apart from `float` in overload resolution): the library's overload
// sets of one function for float and for half / min16float are declared as URP declares them,
// so a call that would be ambiguous against URP is ambiguous here too. glslang folds `half` and
// `min16float` into `float` ("function already has a body"), so without it each set is
// declared once, for float.

// Section Core: ShaderLibrary/Core.hlsl (with Input.hlsl, UnityInput.hlsl, UnityInstancing.hlsl,
// ShaderVariablesFunctions.hlsl, Core RP's Common.hlsl, Macros.hlsl and API/*.hlsl).
#if defined(SWAYGEN_STUB_URP_CORE) && !defined(SWAYGEN_STUB_URP_CORE_DONE)
#define SWAYGEN_STUB_URP_CORE_DONE
// Common.hlsl: `real` is half on mobile (SHADER_API_MOBILE), float on desktop.
#if defined(SHADER_API_MOBILE)
#define real half
#define real2 half2
#define real3 half3
#define real4 half4
#define real3x3 half3x3
#else
#define real float
#define real2 float2
#define real3 float3
#define real4 float4
#define real3x3 float3x3
#endif
// Core.hlsl: Forward+ and Deferred+ (the cluster light loop) light every pixel light per pixel.
#if defined(_CLUSTER_LIGHT_LOOP)
#define USE_CLUSTER_LIGHT_LOOP 1
#else
#define USE_CLUSTER_LIGHT_LOOP 0
#endif
#if USE_CLUSTER_LIGHT_LOOP
#define _ADDITIONAL_LIGHTS 1
#undef _ADDITIONAL_LIGHTS_VERTEX
#endif
#define UNITY_REVERSED_Z 1  // D3D11, Metal, Vulkan: depth 1 at the near plane
#define UNITY_NEAR_CLIP_VALUE (1.0)
#define FRONT_FACE_SEMANTIC SV_IsFrontFace
#define FRONT_FACE_TYPE bool
#define IS_FRONT_VFACE(VAL, FRONT, BACK) ((VAL) ? (FRONT) : (BACK))
float4 _Time;  // (t/20, t, t*2, t*3)
float4 _TimeParameters;  // (t, sin t, cos t, 0)
float4 _LastTimeParameters;  // the previous frame's (t, sin t, cos t)
float3 _WorldSpaceCameraPos;
float4 _ScreenParams;
float4 _ScaledScreenParams;
float4 unity_FogParams;
float4x4 unity_ObjectToWorld;
float4x4 unity_WorldToObject;
float4x4 unity_MatrixPreviousM;
float4x4 unity_MatrixVP;
float4x4 _NonJitteredViewProjMatrix;
float4x4 _PrevViewProjMatrix;
float4 unity_MotionVectorsParams;  // x: 1 where the mesh has previous positions (skinning)
float4 unity_LightmapST;
float4 unity_DynamicLightmapST;
float4 unity_ProbesOcclusion;
real4 unity_WorldTransformParams;  // w: -1 for an odd-negative scale (UnityInput.hlsl)
// Input.hlsl: the additional lights and the cluster loop's parameters.
#if defined(SHADER_API_MOBILE)
#define MAX_VISIBLE_LIGHTS 32
#else
#define MAX_VISIBLE_LIGHTS 256
#endif
float4 _FPParams0;
#define URP_FP_DIRECTIONAL_LIGHTS_COUNT ((uint)_FPParams0.w)
float4 _AdditionalLightsPosition[MAX_VISIBLE_LIGHTS];
half4 _AdditionalLightsColor[MAX_VISIBLE_LIGHTS];  // .a: subtractive mixing under Forward+
half4 _AdditionalLightsCount;
#define UNITY_MATRIX_M unity_ObjectToWorld
#define UNITY_MATRIX_I_M unity_WorldToObject
#define UNITY_PREV_MATRIX_M unity_MatrixPreviousM
#define UNITY_MATRIX_VP unity_MatrixVP
#define CBUFFER_START(name) cbuffer name {
#define CBUFFER_END };
#define TEXTURE2D(textureName) Texture2D textureName
#define SAMPLER(samplerName) SamplerState samplerName
#define SAMPLE_TEXTURE2D(textureName, samplerName, coord2) textureName.Sample(samplerName, coord2)
#define SAMPLE_TEXTURE2D_LOD(textureName, samplerName, coord2, lod) textureName.SampleLevel(samplerName, coord2, lod)
#define TEXTURE2D_PARAM(textureName, samplerName) TEXTURE2D(textureName), SAMPLER(samplerName)
#define TEXTURE2D_ARGS(textureName, samplerName) textureName, samplerName
// Core's Texture.hlsl: what a Shader Graph Texture2D port is
struct UnityTexture2D { Texture2D tex; SamplerState samplerstate; float4 texelSize; float4 scaleTranslate; };
#define TRANSFORM_TEX(tex, name) ((tex.xy) * name##_ST.xy + name##_ST.zw)
// UnityInstancing.hlsl: GPU instancing (INSTANCING_ON, DOTS_INSTANCING_ON) carries an instance
// id through the stages; XR single-pass instancing (STEREO_INSTANCING_ON) and multiview
// (STEREO_MULTIVIEW_ON) add the eye's index to the vertex output.
#if defined(INSTANCING_ON) || defined(DOTS_INSTANCING_ON) || defined(STEREO_INSTANCING_ON)
#define UNITY_VERTEX_INPUT_INSTANCE_ID uint instanceID : SV_InstanceID;
#define UNITY_SETUP_INSTANCE_ID(input) unity_InstanceID = input.instanceID;
#define UNITY_TRANSFER_INSTANCE_ID(input, output) output.instanceID = input.instanceID;
static uint unity_InstanceID;
#else
#define UNITY_VERTEX_INPUT_INSTANCE_ID
#define UNITY_SETUP_INSTANCE_ID(input)
#define UNITY_TRANSFER_INSTANCE_ID(input, output)
#endif
#if defined(STEREO_INSTANCING_ON)
#define UNITY_VERTEX_OUTPUT_STEREO uint stereoTargetEyeIndexAsRTArrayIdx : SV_RenderTargetArrayIndex;
#define UNITY_INITIALIZE_VERTEX_OUTPUT_STEREO(output) output.stereoTargetEyeIndexAsRTArrayIdx = unity_InstanceID & 1;
#define UNITY_SETUP_STEREO_EYE_INDEX_POST_VERTEX(input) unity_StereoEyeIndex = input.stereoTargetEyeIndexAsRTArrayIdx;
static uint unity_StereoEyeIndex;
#elif defined(STEREO_MULTIVIEW_ON)
#define UNITY_VERTEX_OUTPUT_STEREO float stereoTargetEyeIndexAsBlendIdx0 : BLENDWEIGHT0;
#define UNITY_INITIALIZE_VERTEX_OUTPUT_STEREO(output) output.stereoTargetEyeIndexAsBlendIdx0 = 0;
#define UNITY_SETUP_STEREO_EYE_INDEX_POST_VERTEX(input)
#else
#define UNITY_VERTEX_OUTPUT_STEREO
#define UNITY_INITIALIZE_VERTEX_OUTPUT_STEREO(output)
#define UNITY_SETUP_STEREO_EYE_INDEX_POST_VERTEX(input)
#endif

// Core.hlsl
struct VertexPositionInputs
{
    float3 positionWS;
    float3 positionVS;
    float4 positionCS;
    float4 positionNDC;
};

// Common.hlsl's and ShaderVariablesFunctions.hlsl's overload sets: float and min16float
// (TEMPLATE_*_FLT_HALF in Macros.hlsl), float and half (declared one by one).
#if defined(SWAYGEN_STUB_DISTINCT_HALF)
#define SWAYGEN_STUB_OVERLOAD_3(name, body) \
    min16float name(min16float a, min16float b, min16float c) { return body; } \
    min16float2 name(min16float2 a, min16float2 b, min16float2 c) { return body; } \
    min16float3 name(min16float3 a, min16float3 b, min16float3 c) { return body; } \
    min16float4 name(min16float4 a, min16float4 b, min16float4 c) { return body; } \
    float name(float a, float b, float c) { return body; } \
    float2 name(float2 a, float2 b, float2 c) { return body; } \
    float3 name(float3 a, float3 b, float3 c) { return body; } \
    float4 name(float4 a, float4 b, float4 c) { return body; }
#define SWAYGEN_STUB_OVERLOAD_2(name, body) \
    min16float name(min16float a, min16float b) { return body; } \
    min16float2 name(min16float2 a, min16float2 b) { return body; } \
    min16float3 name(min16float3 a, min16float3 b) { return body; } \
    min16float4 name(min16float4 a, min16float4 b) { return body; } \
    float name(float a, float b) { return body; } \
    float2 name(float2 a, float2 b) { return body; } \
    float3 name(float3 a, float3 b) { return body; } \
    float4 name(float4 a, float4 b) { return body; }
SWAYGEN_STUB_OVERLOAD_3(Min3, min(min(a, b), c))
SWAYGEN_STUB_OVERLOAD_3(Max3, max(max(a, b), c))
SWAYGEN_STUB_OVERLOAD_3(Avg3, (a + b + c) * 0.33333333)
SWAYGEN_STUB_OVERLOAD_2(PositivePow, pow(abs(a), b))
half3 SafeNormalize(half3 inVec)
{
    half dp3 = max(half(6.103515625e-5), dot(inVec, inVec));
    return inVec * rsqrt(dp3);
}
half3 NormalizeNormalPerPixel(half3 normalWS)
{
    return normalize(normalWS);
}
half3 MixFog(half3 fragColor, half fogFactor)
{
    return fragColor * fogFactor;
}
#else
float Min3(float a, float b, float c) { return min(min(a, b), c); }
float3 Min3(float3 a, float3 b, float3 c) { return min(min(a, b), c); }
float Max3(float a, float b, float c) { return max(max(a, b), c); }
float3 Max3(float3 a, float3 b, float3 c) { return max(max(a, b), c); }
float PositivePow(float a, float b) { return pow(abs(a), b); }
float3 PositivePow(float3 a, float3 b) { return pow(abs(a), b); }
#endif
float3 SafeNormalize(float3 inVec)
{
    float dp3 = max(1.175494351e-38, dot(inVec, inVec));
    return inVec * rsqrt(dp3);
}
float3 NormalizeNormalPerPixel(float3 normalWS)
{
    return normalize(normalWS);
}
float3 MixFog(float3 fragColor, float fogFactor)
{
    return fragColor * fogFactor;
}

float3 TransformObjectToWorld(float3 positionOS)
{
    return mul(UNITY_MATRIX_M, float4(positionOS, 1.0)).xyz;
}
float3 TransformWorldToObject(float3 positionWS)
{
    return mul(UNITY_MATRIX_I_M, float4(positionWS, 1.0)).xyz;
}
float4 TransformWorldToHClip(float3 positionWS)
{
    return mul(UNITY_MATRIX_VP, float4(positionWS, 1.0));
}
float4 TransformObjectToHClip(float3 positionOS)
{
    return TransformWorldToHClip(TransformObjectToWorld(positionOS));
}
// SpaceTransforms.hlsl: the tangent frame of a normal map.
real GetOddNegativeScale()
{
    return unity_WorldTransformParams.w >= 0.0 ? 1.0 : -1.0;
}
float3 TransformObjectToWorldDir(float3 dirOS, bool doNormalize = true)
{
    float3 dirWS = mul((float3x3)UNITY_MATRIX_M, dirOS);
    return doNormalize ? SafeNormalize(dirWS) : dirWS;
}
real3 TransformTangentToWorld(float3 normalTS, real3x3 tangentToWorld, bool doNormalize = false)
{
    real3 result = mul(normalTS, tangentToWorld);
    return doNormalize ? SafeNormalize(result) : result;
}
// Packing.hlsl (Core.hlsl includes it): a normal map's texel, DXT5nm / BC5 (x in a or r, y in g)
real3 UnpackNormalScale(real4 packedNormal, real bumpScale)
{
    packedNormal.a *= packedNormal.r;
    real3 normal;
    normal.xy = (packedNormal.ag * 2.0 - 1.0) * bumpScale;
    normal.z = max(1.0e-16, sqrt(1.0 - saturate(dot(normal.xy, normal.xy))));
    return normal;
}
float3 TransformObjectToWorldNormal(float3 normalOS, bool doNormalize = true)
{
    float3 normalWS = mul(normalOS, (float3x3)UNITY_MATRIX_I_M);
    return doNormalize ? SafeNormalize(normalWS) : normalWS;
}
float3 GetAbsolutePositionWS(float3 positionRWS)
{
    return positionRWS;
}
half3 GetWorldSpaceNormalizeViewDir(float3 positionWS)
{
    return half3(normalize(_WorldSpaceCameraPos - positionWS));
}
float2 GetNormalizedScreenSpaceUV(float2 positionCS)
{
    return positionCS * rcp(_ScaledScreenParams.xy);
}
float2 GetNormalizedScreenSpaceUV(float4 positionCS)
{
    return GetNormalizedScreenSpaceUV(positionCS.xy);
}
float4 ComputeScreenPos(float4 positionCS)
{
    return float4(positionCS.xy * 0.5 + positionCS.w * 0.5, positionCS.zw);
}
real ComputeFogFactor(float zPositionCS)
{
    return real(saturate(zPositionCS * unity_FogParams.z + unity_FogParams.w));
}
real InitializeInputDataFog(float4 positionWS, real vertFogFactor)
{
    return vertFogFactor;
}
half OutputAlpha(half alpha, bool isTransparent)
{
    return isTransparent ? alpha : half(1.0);
}
uint GetMeshRenderingLayer()
{
    return 1u;
}
float EncodeMeshRenderingLayer(uint renderingLayer)
{
    return float(renderingLayer) / 255.0;
}
#endif

// Section Shadows: ShaderLibrary/Shadows.hlsl (Lighting.hlsl includes it).
#if (defined(SWAYGEN_STUB_URP_SHADOWS) || defined(SWAYGEN_STUB_URP_LIGHTING)) && !defined(SWAYGEN_STUB_URP_SHADOWS_DONE)
#define SWAYGEN_STUB_URP_SHADOWS_DONE
#if !defined(_RECEIVE_SHADOWS_OFF)
    #if defined(_MAIN_LIGHT_SHADOWS) || defined(_MAIN_LIGHT_SHADOWS_CASCADE) || defined(_MAIN_LIGHT_SHADOWS_SCREEN)
        #define MAIN_LIGHT_CALCULATE_SHADOWS
        #if defined(_MAIN_LIGHT_SHADOWS) || (defined(_MAIN_LIGHT_SHADOWS_SCREEN) && !defined(_SURFACE_TYPE_TRANSPARENT))
            #define REQUIRES_VERTEX_SHADOW_COORD_INTERPOLATOR
        #endif
    #endif
#endif
#if defined(LIGHTMAP_ON) && defined(SHADOWS_SHADOWMASK)
    #define SAMPLE_SHADOWMASK(uv) unity_ShadowMask.Sample(samplerunity_ShadowMask, uv);
Texture2D unity_ShadowMask;
SamplerState samplerunity_ShadowMask;
#elif !defined(LIGHTMAP_ON)
    #define SAMPLE_SHADOWMASK(uv) unity_ProbesOcclusion;
#else
    #define SAMPLE_SHADOWMASK(uv) half4(1, 1, 1, 1);
#endif
float4 _ShadowBias;  // x: depth bias, y: normal bias
float4 _MainLightWorldToShadow[5];
float4 _ShadowParams;  // w: 1 for a directional light
float4 TransformWorldToShadowCoord(float3 positionWS)
{
    return float4(positionWS, 0.0);
}
float4 GetShadowCoord(VertexPositionInputs vertexInput)
{
#if defined(_MAIN_LIGHT_SHADOWS_SCREEN) && !defined(_SURFACE_TYPE_TRANSPARENT)
    return ComputeScreenPos(vertexInput.positionCS);
#else
    return TransformWorldToShadowCoord(vertexInput.positionWS);
#endif
}
float3 ApplyShadowBias(float3 positionWS, float3 normalWS, float3 lightDirection)
{
    float scale = (1.0 - saturate(dot(lightDirection, normalWS))) * _ShadowBias.y;
    return lightDirection * _ShadowBias.xxx + positionWS + normalWS * scale.xxx;
}
// URP 17: onto the near plane for directional lights only.
float4 ApplyShadowClamping(float4 positionCS)
{
    float clamped = min(positionCS.z, positionCS.w * UNITY_NEAR_CLIP_VALUE);
    positionCS.z = lerp(positionCS.z, clamped, _ShadowParams.w);
    return positionCS;
}
#endif

// Section Lighting: ShaderLibrary/Lighting.hlsl (with Input.hlsl's InputData, SurfaceData.hlsl,
// BRDF.hlsl, RealtimeLights.hlsl, GlobalIllumination.hlsl and the PBR entry point).
#if defined(SWAYGEN_STUB_URP_LIGHTING) && !defined(SWAYGEN_STUB_URP_LIGHTING_DONE)
#define SWAYGEN_STUB_URP_LIGHTING_DONE
struct InputData
{
    float3 positionWS;
    float4 positionCS;
    float3 normalWS;
    half3 viewDirectionWS;
    float4 shadowCoord;
    half fogCoord;
    half3 vertexLighting;
    half3 bakedGI;
    float2 normalizedScreenSpaceUV;
    half4 shadowMask;
    half3x3 tangentToWorld;
};
struct SurfaceData
{
    half3 albedo;
    half3 specular;
    half metallic;
    half smoothness;
    half3 normalTS;
    half3 emission;
    half occlusion;
    half alpha;
    half clearCoatMask;
    half clearCoatSmoothness;
};
struct BRDFData
{
    half3 albedo;
    half3 diffuse;
    half3 specular;
    half reflectivity;
    half perceptualRoughness;
    half roughness;
    half roughness2;
    half grazingTerm;
    half normalizationTerm;
    half roughness2MinusOne;
};
struct Light
{
    half3 direction;
    half3 color;
    float distanceAttenuation;
    half shadowAttenuation;
    uint layerMask;
};
half4 _MainLightPosition;
half4 _MainLightColor;
// AmbientOcclusion.hlsl: SSAO's factors (1 without _SCREEN_SPACE_OCCLUSION).
struct AmbientOcclusionFactor
{
    half indirectAmbientOcclusion;
    half directAmbientOcclusion;
};
AmbientOcclusionFactor CreateAmbientOcclusionFactor(float2 normalizedScreenSpaceUV, half occlusion)
{
    AmbientOcclusionFactor aoFactor;
    aoFactor.directAmbientOcclusion = half(1.0);
    aoFactor.indirectAmbientOcclusion = occlusion;
    return aoFactor;
}
AmbientOcclusionFactor CreateAmbientOcclusionFactor(InputData inputData, SurfaceData surfaceData)
{
    return CreateAmbientOcclusionFactor(inputData.normalizedScreenSpaceUV, surfaceData.occlusion);
}
// Core RP's CommonLighting.hlsl
bool IsMatchingLightLayer(uint lightLayers, uint renderingLayers)
{
    return (lightLayers & renderingLayers) != 0;
}
// Clustering.hlsl and RealtimeLights.hlsl: the light loops. Under the cluster loop the light
// index comes from the screen tile (LIGHT_LOOP_BEGIN reads a local named `inputData`, as URP's
// does), the directional lights first.
#if USE_CLUSTER_LIGHT_LOOP
struct ClusterIterator
{
    uint tileOffset;
    uint zBinOffset;
    uint tileMask;
    uint entityIndexNextMax;
};
ClusterIterator ClusterInit(float2 normalizedScreenSpaceUV, float3 positionWS, int headerIndex)
{
    ClusterIterator state = (ClusterIterator)0;
    state.tileMask = uint(normalizedScreenSpaceUV.x * 32.0) + uint(positionWS.z) + uint(headerIndex);
    return state;
}
bool ClusterNext(inout ClusterIterator it, out uint entityIndex)
{
    entityIndex = firstbitlow(it.tileMask);
    it.tileMask &= it.tileMask - 1u;
    return entityIndex != 0xFFFFFFFFu;
}
#endif
#if USE_CLUSTER_LIGHT_LOOP && defined(LIGHTMAP_ON) && defined(LIGHTMAP_SHADOW_MIXING)
#define CLUSTER_LIGHT_LOOP_SUBTRACTIVE_LIGHT_CHECK if (_AdditionalLightsColor[lightIndex].a > 0.0h) continue;
#else
#define CLUSTER_LIGHT_LOOP_SUBTRACTIVE_LIGHT_CHECK
#endif
#if USE_CLUSTER_LIGHT_LOOP
    #define LIGHT_LOOP_BEGIN(lightCount) { \
    uint lightIndex; \
    ClusterIterator _urp_internal_clusterIterator = ClusterInit(inputData.normalizedScreenSpaceUV, inputData.positionWS, 0); \
    [loop] while (ClusterNext(_urp_internal_clusterIterator, lightIndex)) { \
        lightIndex += URP_FP_DIRECTIONAL_LIGHTS_COUNT; \
        CLUSTER_LIGHT_LOOP_SUBTRACTIVE_LIGHT_CHECK
    #define LIGHT_LOOP_END } }
#else
    #define LIGHT_LOOP_BEGIN(lightCount) \
    for (uint lightIndex = 0u; lightIndex < lightCount; ++lightIndex) {
    #define LIGHT_LOOP_END }
#endif

// Core RP's ProbeVolume.hlsl: a probe-lit renderer under APV with shadowmask or subtractive
// mixing samples its occlusion from the probe volume.
#ifndef USE_APV_PROBE_OCCLUSION
#if !defined(LIGHTMAP_ON) && (defined(PROBE_VOLUMES_L1) || defined(PROBE_VOLUMES_L2)) && (defined(LIGHTMAP_SHADOW_MIXING) || defined(SHADOWS_SHADOWMASK))
#define USE_APV_PROBE_OCCLUSION 1
#endif
#endif
// Lighting.hlsl: the per-vertex SH or the lightmap UVs, as LIGHTMAP_ON decides;
// GlobalIllumination.hlsl: SAMPLE_GI, whose arguments change with the lightmap and probe
// volume keywords.
#if defined(LIGHTMAP_ON)
    #define DECLARE_LIGHTMAP_OR_SH(lmName, shName, index) float2 lmName : TEXCOORD##index
    #define OUTPUT_LIGHTMAP_UV(lightmapUV, lightmapScaleOffset, OUT) OUT.xy = lightmapUV.xy * lightmapScaleOffset.xy + lightmapScaleOffset.zw;
    #define OUTPUT_SH4(absolutePositionWS, normalWS, viewDir, OUT, OUT_OCCLUSION)
#else
    #define DECLARE_LIGHTMAP_OR_SH(lmName, shName, index) half3 shName : TEXCOORD##index
    #define OUTPUT_LIGHTMAP_UV(lightmapUV, lightmapScaleOffset, OUT)
    #ifdef USE_APV_PROBE_OCCLUSION
        #define OUTPUT_SH4(absolutePositionWS, normalWS, viewDir, OUT, OUT_OCCLUSION) OUT.xyz = SampleProbeSHVertex(absolutePositionWS, normalWS, viewDir, OUT_OCCLUSION)
    #else
        #define OUTPUT_SH4(absolutePositionWS, normalWS, viewDir, OUT, OUT_OCCLUSION) OUT.xyz = SampleProbeSHVertex(absolutePositionWS, normalWS, viewDir)
    #endif
#endif
#if defined(LIGHTMAP_ON) && defined(DYNAMICLIGHTMAP_ON)
#define SAMPLE_GI(staticLmName, dynamicLmName, shName, normalWSName) SampleLightmap(staticLmName, dynamicLmName, normalWSName)
#elif defined(DYNAMICLIGHTMAP_ON)
#define SAMPLE_GI(staticLmName, dynamicLmName, shName, normalWSName) SampleLightmap(0, dynamicLmName, normalWSName)
#elif defined(LIGHTMAP_ON)
#define SAMPLE_GI(staticLmName, shName, normalWSName) SampleLightmap(staticLmName, 0, normalWSName)
#elif defined(PROBE_VOLUMES_L1) || defined(PROBE_VOLUMES_L2)
#ifdef USE_APV_PROBE_OCCLUSION
    #define SAMPLE_GI(shName, absolutePositionWS, normalWS, viewDir, positionSS, vertexProbeOcclusion, probeOcclusion) SampleProbeVolumePixel(shName, absolutePositionWS, normalWS, viewDir, positionSS, vertexProbeOcclusion, probeOcclusion)
#else
    #define SAMPLE_GI(shName, absolutePositionWS, normalWS, viewDir, positionSS, vertexProbeOcclusion, probeOcclusion) SampleProbeVolumePixel(shName, absolutePositionWS, normalWS, viewDir, positionSS)
#endif
#else
#define SAMPLE_GI(staticLmName, shName, normalWSName) SampleSHPixel(shName, normalWSName)
#endif
half3 SampleSH(half3 normalWS)
{
    return half3(0.2, 0.2, 0.2) * (normalWS.y * 0.5 + 0.5);
}
half3 SampleProbeSHVertex(in float3 absolutePositionWS, in float3 normalWS, in float3 viewDir)
{
    return SampleSH(half3(normalWS));
}
half3 SampleSHPixel(half3 L2Term, half3 normalWS)
{
    return L2Term + SampleSH(normalWS);
}
half3 SampleProbeSHVertex(in float3 absolutePositionWS, in float3 normalWS, in float3 viewDir, out float4 probeOcclusion)
{
    probeOcclusion = float4(1.0, 1.0, 1.0, 1.0);
    return SampleSH(half3(normalWS));
}
half3 SampleProbeVolumePixel(in half3 vertexValue, in float3 absolutePositionWS, in float3 normalWS, in float3 viewDir, in float2 positionSS, in float4 vertexProbeOcclusion, out float4 probeOcclusion)
{
    probeOcclusion = vertexProbeOcclusion;
    return vertexValue;
}
half3 SampleProbeVolumePixel(in half3 vertexValue, in float3 absolutePositionWS, in float3 normalWS, in float3 viewDir, in float2 positionSS)
{
    return vertexValue;
}
half3 SampleLightmap(float2 staticLightmapUV, float2 dynamicLightmapUV, half3 normalWS)
{
    return half3(staticLightmapUV + dynamicLightmapUV, 0.0);
}
half3 VertexLighting(float3 positionWS, half3 normalWS)
{
#if defined(_ADDITIONAL_LIGHTS_VERTEX)
    return half3(saturate(normalWS.yyy));
#else
    return half3(0.0, 0.0, 0.0);
#endif
}
inline void InitializeBRDFData(half3 albedo, half metallic, half3 specular, half smoothness, inout half alpha, out BRDFData outBRDFData)
{
    outBRDFData = (BRDFData)0;
    outBRDFData.albedo = albedo;
    outBRDFData.diffuse = albedo * (half(1.0) - metallic);
    outBRDFData.specular = specular;
    outBRDFData.perceptualRoughness = half(1.0) - smoothness;
}
Light GetMainLight(float4 shadowCoord, float3 positionWS, half4 shadowMask)
{
    Light light = (Light)0;
    light.direction = _MainLightPosition.xyz;
    light.color = _MainLightColor.rgb;
    light.distanceAttenuation = 1.0;
    light.shadowAttenuation = shadowMask.r;
    return light;
}
Light GetMainLight(InputData inputData, half4 shadowMask, AmbientOcclusionFactor aoFactor)
{
    Light light = GetMainLight(inputData.shadowCoord, inputData.positionWS, shadowMask);
    light.color *= aoFactor.directAmbientOcclusion;
    return light;
}
Light GetAdditionalLight(uint i, float3 positionWS, half4 shadowMask)
{
    Light light = (Light)0;
    float3 toLight = _AdditionalLightsPosition[i].xyz - positionWS;
    light.direction = half3(normalize(toLight));
    light.color = _AdditionalLightsColor[i].rgb;
    light.distanceAttenuation = rcp(max(dot(toLight, toLight), 1.0e-4));
    light.shadowAttenuation = shadowMask.g;
    return light;
}
Light GetAdditionalLight(uint i, InputData inputData, half4 shadowMask, AmbientOcclusionFactor aoFactor)
{
    Light light = GetAdditionalLight(i, inputData.positionWS, shadowMask);
    light.color *= aoFactor.directAmbientOcclusion;
    return light;
}
int GetAdditionalLightsCount()
{
#if USE_CLUSTER_LIGHT_LOOP
    return 0;  // the cluster loop counts as it goes
#else
    return int(_AdditionalLightsCount.x);
#endif
}
half4 CalculateShadowMask(InputData inputData)
{
#if defined(SHADOWS_SHADOWMASK) && defined(LIGHTMAP_ON)
    half4 shadowMask = inputData.shadowMask;
#elif !defined(LIGHTMAP_ON) && (defined(PROBE_VOLUMES_L1) || defined(PROBE_VOLUMES_L2))
    half4 shadowMask = inputData.shadowMask;
#elif !defined(LIGHTMAP_ON)
    half4 shadowMask = unity_ProbesOcclusion;
#else
    half4 shadowMask = half4(1, 1, 1, 1);
#endif
    return shadowMask;
}
void MixRealtimeAndBakedGI(inout Light light, half3 normalWS, inout half3 bakedGI, half4 shadowMask)
{
    bakedGI *= shadowMask.rgb;
}
half3 GlobalIllumination(BRDFData brdfData, BRDFData brdfDataClearCoat, float clearCoatMask,
    half3 bakedGI, half occlusion, float3 positionWS,
    half3 normalWS, half3 viewDirectionWS, float2 normalizedScreenSpaceUV)
{
    return bakedGI * occlusion * brdfData.diffuse;
}
half4 UniversalFragmentPBR(InputData inputData, SurfaceData surfaceData)
{
    half ndotl = saturate(dot(inputData.normalWS, _MainLightPosition.xyz));
    half3 color = surfaceData.albedo * (_MainLightColor.rgb * ndotl + inputData.bakedGI + inputData.vertexLighting);
    return half4(color * surfaceData.occlusion + surfaceData.emission, surfaceData.alpha);
}
#endif

// Section LODCrossFade: ShaderLibrary/LODCrossFade.hlsl.
#if defined(SWAYGEN_STUB_URP_LODCROSSFADE) && !defined(SWAYGEN_STUB_URP_LODCROSSFADE_DONE)
#define SWAYGEN_STUB_URP_LODCROSSFADE_DONE
float4 unity_LODFade;
void LODFadeCrossFade(float4 positionCS)
{
    clip(unity_LODFade.x - frac(positionCS.x * 0.25 + positionCS.y * 0.5));
}
#endif

// Section GBuffer: ShaderLibrary/GBufferOutput.hlsl (Deferred: the render targets the
// GBuffer pass writes and the packing of a BRDF surface into them).
#if defined(SWAYGEN_STUB_URP_GBUFFER) && !defined(SWAYGEN_STUB_URP_GBUFFER_DONE)
#define SWAYGEN_STUB_URP_GBUFFER_DONE
struct GBufferFragOutput
{
    half4 gBuffer0 : SV_Target0;
    half4 gBuffer1 : SV_Target1;
    half4 gBuffer2 : SV_Target2;
    half4 color : SV_Target3;
};
GBufferFragOutput PackGBuffersBRDFData(BRDFData brdfData, InputData inputData, half smoothness, half3 globalIllumination, half occlusion = 1.0)
{
    GBufferFragOutput output = (GBufferFragOutput)0;
    output.gBuffer0 = half4(brdfData.albedo, occlusion);
    output.gBuffer1 = half4(brdfData.specular, brdfData.reflectivity);
    output.gBuffer2 = half4(half3(inputData.normalWS), smoothness);
    output.color = half4(globalIllumination, 1.0);
    return output;
}
#endif

// Section MotionVectors: ShaderLibrary/MotionVectorsCommon.hlsl.
#if defined(SWAYGEN_STUB_URP_MOTION) && !defined(SWAYGEN_STUB_URP_MOTION_DONE)
#define SWAYGEN_STUB_URP_MOTION_DONE
float2 CalcNdcMotionVectorFromCsPositions(float4 posCS, float4 prevPosCS)
{
    return posCS.xy / posCS.w - prevPosCS.xy / prevPosCS.w;
}
#endif

// Section Meta: ShaderLibrary/MetaInput.hlsl (with Core RP's MetaPass.hlsl): lightmap baking.
#if defined(SWAYGEN_STUB_URP_META) && !defined(SWAYGEN_STUB_URP_META_DONE)
#define SWAYGEN_STUB_URP_META_DONE
struct UnityMetaInput
{
    half3 Albedo;
    half3 Emission;
#ifdef EDITOR_VISUALIZATION
    float2 VizUV;
    float4 LightCoord;
#endif
};
#define MetaInput UnityMetaInput
float4 UnityMetaVertexPosition(float3 vertex, float2 uv1, float2 uv2)
{
    return float4(uv1 * unity_LightmapST.xy + unity_LightmapST.zw + uv2 * 0.0, vertex.z > 0 ? 1.0e-4 : 0.0, 1.0);
}
void UnityEditorVizData(float3 positionOS, float2 uv0, float2 uv1, float2 uv2, out float2 VizUV, out float4 LightCoord)
{
    VizUV = uv0;
    LightCoord = float4(positionOS, 1.0);
}
half4 UnityMetaFragment(UnityMetaInput IN)
{
    return half4(IN.Albedo + IN.Emission, 1.0);
}
#endif
