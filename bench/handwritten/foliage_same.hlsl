// Hand-written same-math reference for bench/spirv_cost.py: spec/foliage.sway written from its
// terms in std.sway (blade_length_at, gust, wind_mode, flutter_smooth, touch_spring, bend_blade,
// with the time convention of `angle` and `space_angle`) as a graphics programmer would: the
// same formulas, constants and guards as the emitted vertex stage, the work shared and the
// players loop's invariants hoisted (checked by bench/spirv_cost.py --check --only foliage: the
// same clip position on verify's sampled cases, to float32 rounding).
#ifndef PLAYERS
#define PLAYERS 1
#endif
float4x4 model;
float4x4 view_projection;
float stiffness;
float touch_radius;
float gust_spread;
float gust_speed;
float blade_length;
float time;
float4 wind;
float4 player_position[PLAYERS];
float4 player_movement[PLAYERS];
float4 tint;          // fragment-stage uniforms share the $Global block
float alpha_cutoff;
Texture2D albedo : register(t0);
SamplerState albedo_sampler : register(s0);

struct VertexInput {
    float3 position : POSITION;
    float4 color : COLOR0;
    float2 uv0 : TEXCOORD0;
};

struct VertexOutput {
    float4 clip_position : SV_Position;
    float2 uv : TEXCOORD0;
};

static const float TAU = 6.2831853;
static const float INV_TAU = 0.15915494;

// std `angle`: f * t with f rounded to whole cycles per 3600 s, in [0, 2 pi); `cycles` is
// floor(f * 572.9578 + 0.5), `period` is t / 3600
float angle(float cycles, float period) { return TAU * frac(cycles * period); }

VertexOutput vert(VertexInput v) {
    VertexOutput o;
    float3 p = mul(model, float4(v.position, 1.0)).xyz;
    float origin_y = model[1].w;          // the pivot's height
    float edge = v.color.r;               // crysis layout: edge_flutter, phase, bend_stiffness
    float phase = v.color.g;
    float xi = v.color.b;

    // blade_length_at, with the terms' guard max(len, 1e-4)
    float rise = p.y - origin_y;
    float l = max(min(xi - 0.02, rise) > 0.0 ? rise / max(xi, 0.02) : blade_length, 0.0001);

    float sm = max(stiffness, 0.0001);
    float wlen = length(wind.xyz);
    float2 dir = wind.xz / max(length(wind.xz), 1e-6);   // the wind's ground direction
    float period = (time + phase * 3.0) / 3600.0;         // the blade's phased time
    float cycles_w = floor(wind.w * 572.9578 + 0.5);

    // gust(time, gust_spread): k = (0.13, 0, 0.07) spread; angle(t, 0.61) and angle(t, 1.73)
    // are 350 and 991 cycles per period (k.y = 0: only x and z carry a phase)
    float gperiod = time / 3600.0;
    float2 gk = float2(0.13, 0.07) * gust_spread;
    float g1 = angle(350.0, gperiod) - TAU * dot(frac(p.xz * (gk * INV_TAU)), 1.0.xx);
    float g2 = angle(991.0, gperiod) - TAU * dot(frac(p.xz * (gk * (1.7 * INV_TAU))), 1.0.xx);
    float gusts = 0.35 + 0.65 * saturate(0.5 + 0.3 * sin(g1) + 0.2 * sin(g2));

    // wind_mode(wind, stiffness, t, 0.5, len, gust_speed): the first mode's steady state
    float u = wlen / (sm * l);
    float u2 = u * u;
    float wn2 = 88.117 * sm * (1.0 + 2.859 * u2);
    float sigma = 1.0 + 6.908 * sqrt(wlen / l);
    float q = 1.0 - wind.w * wind.w / wn2;
    float c = 2.0 * sigma * wind.w / wn2;
    float ph = angle(cycles_w, period)
             - TAU * dot(frac(p.xz * (dir * (wind.w / max(gust_speed, 0.01) * INV_TAU))), 1.0.xx);
    float sph = sin(ph);
    float h = (q * sph - c * cos(ph)) / (q * q + c * c + 1e-6);
    float sway = (1.0 / (1.0 + 1.298 * u2) + 0.5 * (1.015 * h - 0.015 * sph) / (1.0 + 3.874 * u2)) / sm;

    // flutter_smooth(wind, 2 stiffness, t, edge_flutter): sideways to the wind
    float a1 = angle(floor(wind.w * (2.372 * 572.9578) + 0.5), period)
             + TAU * dot(frac(p * (float3(4.7, 3.1, 5.9) * INV_TAU)), 1.0.xxx);
    float a2 = angle(floor(wind.w * (3.871 * 572.9578) + 0.5), period)
             + TAU * dot(frac(p * (float3(-6.3, 3.7, 2.9) * INV_TAU)), 1.0.xxx);
    float size = 0.4 * wlen / max(stiffness * 2.0, 0.0001) * edge;
    float flutter = (0.45 * sin(a1) + 0.3 * sin(a2)) * size;

    // the tip's ground offset (bend_blade ignores its y): sway and flutter under the gusts
    float2 tip = (wind.xz * sway + float2(-dir.y, dir.x) * flutter) * gusts;

    // touch_spring per player, its per-material factors hoisted
    float r = touch_radius;
    float inv_r = 1.0 / max(r, 0.0001);
    float rel_k = pow(sm, 0.096);
    float wd = sqrt(max(88.117 * sm - 1.0, 0.01));   // the ring's damped frequency
    float inv_wd = 1.0 / wd;
    float ring_k = 0.283 * pow(sm, -0.22);
    float lean_k = 3.136 * pow(sm, -0.0049);
    float top = origin_y + l + r;                     // a body's reach over the tips
    float fade = 4.0 / l;                             // faded out over the top quarter
    float2 trample = 0;
    [unroll] for (int i = 0; i < PLAYERS; i++) {
        float2 m = player_movement[i].xz;
        float2 d = p.xz - player_position[i].xz;
        float speed = length(m);
        float sp = max(speed, 0.0001);
        float2 heading = m / sp;
        float along = -dot(d, heading);               // how far the player is past the vertex
        float2 side = d + heading * along;
        float b = length(side);                       // distance from the walk's line
        float half_chord = sqrt(max(r * r - b * b, 0.0));
        float sq = saturate(1.0 - b * inv_r);
        float rel = (2.015 * sq * sq - 0.082) * half_chord * rel_k;   // the release
        float span = max(rel + half_chord, 0.0001);
        float entered = along + half_chord;
        float q1 = saturate(entered / max((1.0 - 0.425 * sq) * span, 0.0001));
        float lean = q1 * q1 * (3.0 - 2.0 * q1);
        float tau = clamp((along - rel) / sp, 0.0, 100.0);
        float ring = ring_k * (1.0 + 1.344 * speed) * exp(-tau)
                   * (cos(wd * tau) + sin(wd * tau) * inv_wd);
        float below = saturate((top - player_position[i].y) * fade);
        bool touching = along < rel;
        float amount = lean_k * max(r - b, 0.0) * below * (touching ? lean : ring);
        float ang = touching ? 0.497 + 0.151 * saturate(entered / span) : 0.482;
        trample += (heading * cos(ang) + clamp(side / (b + 0.01), -1.0, 1.0) * sin(ang)) * amount;
    }
    tip += trample;

    // bend_blade(tip, xi, len): an arc over the lower half, straight above, the length kept
    float a = length(tip);
    float z = min(a / (1.5225 * l), 1000000.0);
    float z2 = z * z;
    float theta = 2.03 * z / sqrt(sqrt(1.0 + z2 * z2));
    float mx = min(xi, 0.5);
    float ut = theta * mx;
    bool bent = ut > 0.0001;
    float c1 = bent ? sin(ut) / max(ut, 0.0001) : 1.0;             // sin(u) / u
    float c2 = bent ? sin(2.0 * ut) / max(2.0 * ut, 0.0002) : 1.0; // sin(2u) / (2u)
    float straight = max(xi - 0.5, 0.0) * l;
    float st = sin(theta * 0.5);
    float x = l * ut * mx * c1 * c1 + straight * sin(theta);
    float dy = l * mx * (c2 - 1.0) - 2.0 * straight * st * st;
    float2 way = clamp(tip / max(a, 1e-6), -1.0, 1.0) * x;
    p += float3(way.x, dy, way.y);

    o.clip_position = mul(view_projection, float4(p, 1.0));
    o.uv = v.uv0;
    return o;
}
