// urp_stub.hlsl: a VALIDATION STAND-IN for the Universal Render Pipeline's ShaderLibrary, used
// only by swaygen's validator (glslang cannot see URP's own headers). It is NOT URP's code and
// is never shipped with generated shaders. It declares, with URP's documented names and
// signatures (com.unity.render-pipelines.universal, ShaderLibrary/*.hlsl, URP 14-17), just what
// swaygen's generated code uses, so that a real HLSL compiler type-checks the calls. Bodies are
// simplified: they type-check like URP's, they do not light like it. Add a declaration here
// (same signature as URP's) when generated code needs more.

// Section Core: ShaderLibrary/Core.hlsl (with Input.hlsl, UnityInstancing.hlsl,
// ShaderVariablesFunctions.hlsl and the Core RP library's macros it includes).
#if defined(SWAYGEN_STUB_URP_CORE) && !defined(SWAYGEN_STUB_URP_CORE_DONE)
#define SWAYGEN_STUB_URP_CORE_DONE
#define real half
#define real2 half2
#define real3 half3
#define real4 half4
#define UNITY_REVERSED_Z 1  // D3D11, Metal, Vulkan: depth 1 at the near plane
#define UNITY_NEAR_CLIP_VALUE (1.0)
float4 _Time;  // (t/20, t, t*2, t*3)
float3 _WorldSpaceCameraPos;
float4 unity_FogParams;
float4x4 unity_ObjectToWorld;
float4x4 unity_WorldToObject;
float4x4 unity_MatrixVP;
#define UNITY_MATRIX_M unity_ObjectToWorld
#define UNITY_MATRIX_I_M unity_WorldToObject
#define UNITY_MATRIX_VP unity_MatrixVP
#define CBUFFER_START(name) cbuffer name {
#define CBUFFER_END };
#define TEXTURE2D(textureName) Texture2D textureName
#define SAMPLER(samplerName) SamplerState samplerName
#define SAMPLE_TEXTURE2D(textureName, samplerName, coord2) textureName.Sample(samplerName, coord2)
#define TRANSFORM_TEX(tex, name) ((tex.xy) * name##_ST.xy + name##_ST.zw)
// Instancing off (the validator compiles multi_compile_instancing in its default state).
#define UNITY_VERTEX_INPUT_INSTANCE_ID
#define UNITY_VERTEX_OUTPUT_STEREO
#define UNITY_SETUP_INSTANCE_ID(input)
#define UNITY_TRANSFER_INSTANCE_ID(input, output)
#define UNITY_INITIALIZE_VERTEX_OUTPUT_STEREO(output)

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
float3 TransformObjectToWorldNormal(float3 normalOS, bool doNormalize = true)
{
    float3 normalWS = mul(normalOS, (float3x3)UNITY_MATRIX_I_M);
    return doNormalize ? normalize(normalWS) : normalWS;
}
half3 GetWorldSpaceNormalizeViewDir(float3 positionWS)
{
    return half3(normalize(_WorldSpaceCameraPos - positionWS));
}
real ComputeFogFactor(float zPositionCS)
{
    return real(saturate(zPositionCS * unity_FogParams.z + unity_FogParams.w));
}
half3 MixFog(half3 fragColor, half fogFactor)
{
    return fragColor * fogFactor;
}
half3 NormalizeNormalPerPixel(half3 normalWS)
{
    return normalize(normalWS);
}
#endif

// Section Shadows: ShaderLibrary/Shadows.hlsl (Lighting.hlsl includes it).
#if (defined(SWAYGEN_STUB_URP_SHADOWS) || defined(SWAYGEN_STUB_URP_LIGHTING)) && !defined(SWAYGEN_STUB_URP_SHADOWS_DONE)
#define SWAYGEN_STUB_URP_SHADOWS_DONE
float4 _ShadowBias;  // x: depth bias, y: normal bias
float4x4 _MainLightWorldToShadow[5];
float4 TransformWorldToShadowCoord(float3 positionWS)
{
    return mul(_MainLightWorldToShadow[0], float4(positionWS, 1.0));
}
float3 ApplyShadowBias(float3 positionWS, float3 normalWS, float3 lightDirection)
{
    float scale = (1.0 - saturate(dot(lightDirection, normalWS))) * _ShadowBias.y;
    return lightDirection * _ShadowBias.xxx + positionWS + normalWS * scale.xxx;
}
#endif

// Section Lighting: ShaderLibrary/Lighting.hlsl (with Input.hlsl's InputData, SurfaceData.hlsl
// and the PBR entry point of its lighting model).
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
half4 _MainLightPosition;
half4 _MainLightColor;
half3 SampleSH(half3 normalWS)
{
    return half3(0.2, 0.2, 0.2) * (normalWS.y * 0.5 + 0.5);
}
half4 UniversalFragmentPBR(InputData inputData, SurfaceData surfaceData)
{
    half ndotl = saturate(dot(inputData.normalWS, _MainLightPosition.xyz));
    half3 color = surfaceData.albedo * (_MainLightColor.rgb * ndotl + inputData.bakedGI);
    return half4(color * surfaceData.occlusion + surfaceData.emission, surfaceData.alpha);
}
#endif
