// Hand-written reference for bench/spirv_cost.py: the thesis touch shader's vertex stage for
// PLAYERS players (compile with -DPLAYERS=N). Same interface as swaygen's emitted touch shader.
#ifndef PLAYERS
#define PLAYERS 1
#endif
float4x4 model;
float4x4 view_projection;
float stiffness;
float touch_radius;
float time;
float4 wind;
float4 player_position[PLAYERS];
float4 player_movement[PLAYERS];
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
    float3 sway = wind.xyz * inv_s * (0.5 + 0.5 * sin(time * wind.w + (p.x + p.y + p.z) * 2.0 * inv_s));
    float flutter = sin(2.372 * time * wind.w * frac(p.z)) * frac(length(p)) * inv_s * v.color.g;
    float3 touch = 0;
    [unroll] for (int i = 0; i < PLAYERS; i++) {
        float3 m = player_movement[i].xyz;
        float reach = saturate(touch_radius - distance(p.xz, player_position[i].xz));
        touch += (m - float3(0.0, 1.0, 0.0) * length(m)) * reach;
    }
    touch *= v.color.g * 0.2 * inv_s;
    p += (sway + flutter + touch) * v.color.r;
    o.clip_position = mul(view_projection, float4(p, 1.0));
    o.uv = v.uv0;
    return o;
}
