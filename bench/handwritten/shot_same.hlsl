// Hand-written same-math reference for bench/spirv_cost.py: shot.hlsl with the time
// convention of the emitted code (std.sway's `angle` and `space_angle`), written as a
// graphics programmer would: the emitted vertex stage does exactly this math, in this
// order (checked by bench/spirv_cost.py --check: the same displacement on sample inputs).
#ifndef SHOTS
#define SHOTS 1
#endif
float4x4 model;
float4x4 view_projection;
float stiffness;
float shot_radius;
float time;
float4 wind;
float4 shot_position[SHOTS];
float4 shot_vector[SHOTS];
float4 tint;          // fragment-stage uniforms share the $Global block
float alpha_cutoff;

struct VertexInput {
    float3 position : POSITION;
    float4 color : COLOR0;
    float2 uv0 : TEXCOORD0;
};

struct VertexOutput {
    float4 clip_position : SV_Position;
    float2 uv : TEXCOORD0;
};

VertexOutput vert(VertexInput v) {
    VertexOutput o;
    float3 p = mul(model, float4(v.position, 1.0)).xyz;
    float inv_s = 1.0 / stiffness;
    // the time convention (std `angle`): the speed rounded to whole cycles per 3600 s, the
    // angle reduced to one turn; the spatial phase (p.x + p.y + p.z) 2 / s reduced per
    // component (std `space_angle`), as one vector fract
    float time_angle = 6.2831853 * frac(floor(wind.w * 572.9578 + 0.5) * (time / 3600.0));
    float space_angle = 6.2831853 * dot(frac(p * (inv_s * 0.31830988)), 1.0.xxx);
    float3 sway = wind.xyz * inv_s * (0.5 + 0.5 * sin(time_angle + space_angle));
    float flutter = sin(2.372 * time * wind.w * frac(p.z)) * frac(length(p)) * inv_s * v.color.g;
    float3 hits = 0;
    [unroll] for (int j = 0; j < SHOTS; j++) {
        float4 shot = shot_vector[j];  // one load of the element, both parts read from it
        float reach = saturate(shot_radius - distance(p.xz, shot_position[j].xz));
        hits += shot.xyz * (shot.w * reach);
    }
    p += (sway + flutter + hits * inv_s) * v.color.r;
    o.clip_position = mul(view_projection, float4(p, 1.0));
    o.uv = v.uv0;
    return o;
}
