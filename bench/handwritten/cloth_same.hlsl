// Hand-written same-math reference for bench/spirv_cost.py: spec/cloth.sway (std.sway's
// `wind`, `flutter_smooth`, `cloth_mode`, `flag_mode` and `shot_spring`, under the time
// convention: `angle` and `space_angle`), with `normals finite_difference`, written as a
// graphics programmer would from the spec: the same formulas, constants, guards and clamps as
// the emitted vertex stage, with what is the same for every vertex or every shot grouped so it
// is computed once (checked by bench/spirv_cost.py --check: the same clip position and
// displaced normal on verify's sampled inputs, up to float32 rounding).
// `displacement` is evaluated at the vertex and at two neighbours (the finite-difference
// normal); everything in it that does not depend on the point is shared by the three calls
// (straight-line code: the compiler computes it once). `select(hanging > 0.5, ...)` stays a
// select of both models, as in the emitted code.
#ifndef SHOTS
#define SHOTS 1
#endif
float4x4 model;
float4x4 view_projection;
float stiffness;
float hanging;
float hang;
float width;
float hit_size;
float stretch;
float damping;
float shot_radius;
float shot_damping;
float time;
float4 wind;
float4 shot_position[SHOTS];
float4 shot_vector[SHOTS];
float4 tint;          // fragment-stage uniforms share the $Global block
float alpha_cutoff;
Texture2D albedo : register(t0);
SamplerState albedo_sampler : register(s0);

struct VertexInput {
    float3 position : POSITION;
    float3 normal : NORMAL;
    float4 color : COLOR0;
    float2 uv0 : TEXCOORD0;
};

struct VertexOutput {
    float4 clip_position : SV_Position;
    float2 uv : TEXCOORD0;
    float3 normal : TEXCOORD2; // the displaced normal, world space
};

static const float TAU = 6.2831853;

// std `angle`: f t with f rounded to whole cycles per 3600 s, in [0, 2 pi);
// `cycles` = f * 572.9578 (3600 / 2 pi), before the rounding
float angle(float cycles) {
    return TAU * frac(floor(cycles + 0.5) * (time / 3600.0));
}

// std `space_angle`: dot(v, k) reduced per component; `c` = k / (2 pi)
float space_angle(float3 v, float3 c) {
    return TAU * dot(frac(v * c), 1.0.xxx);
}

// The displacement at world point w. loose = color.r, mask = color.g (thesis layout),
// n = world_normal, pivot = object_origin.
float3 displacement(float3 w, float loose, float mask, float uv_x, float3 n, float3 pivot) {
    float inv_s = 1.0 / stiffness;
    float inv_sm = 1.0 / max(stiffness, 1e-4);
    float wind_xz = length(wind.xz);
    float inv_wind_xz = 1.0 / max(wind_xz, 1e-6);
    float a17 = angle(wind.w * 974.02826);  // angle(t, 1.7 w.w)

    // wind, billowing with the ripple travelling down from the rail
    float ripple = 0.3 * sin(a17 - uv_x * 9.0) * mask;
    float3 billow = wind.xyz * (inv_s * (0.5 + 0.5 * sin(angle(wind.w * 572.9578)
                    + space_angle(w, inv_s * 0.31830988))) * (1.0 + ripple));

    // flutter_smooth: two sines across the wind, horizontal
    float fa = angle(wind.w * 1359.0559016)  // 2.372 w.w
             + space_angle(w, float3(0.748028218, 0.493380314, 0.939014146));
    float fb = angle(wind.w * 2217.9196438)  // 3.871 w.w
             + space_angle(w, float3(-1.002676122, 0.588873278, 0.461549326));
    float2 dir = wind.xz * inv_wind_xz;
    float size = 0.4 * length(wind.xyz) * inv_sm * mask;
    float3 edge = float3(-dir.y, 0.0, dir.x) * ((0.45 * sin(fa) + 0.3 * sin(fb)) * size);

    // cloth_mode's per-vertex part (xi = loose)
    float l = max(hang, 0.01);
    float inv_l = 1.0 / l;
    float r0 = max(hit_size, 1e-4);
    float a2 = r0 * r0;
    float ss = sqrt(max(stretch, 1.0));
    float wd = sqrt(max(14.183 * inv_l - damping * damping, 0.01));
    float swing_scale = 1.0 / (0.25589 * l * max(width, 0.01) * wd);
    float ux = loose * (loose + 1.4426);
    float dent_mask = saturate(loose * l / r0);
    // shot_spring's
    float inv_radius = 1.0 / max(shot_radius, 1e-4);
    float spring_w = 8.16816 * sqrt(stiffness);  // 6.2832 * 1.3 sqrt(s)

    float along = 0.0;       // cloth_mode, summed: the push along n
    float3 flag_hits = 0.0;  // shot_spring, summed (times 2 loose / s after the loop)
    [unroll] for (int j = 0; j < SHOTS; j++) {
        float4 p = shot_position[j];
        float4 v = shot_vector[j];
        float since = time - p.w;
        float3 d = w - p.xyz;
        float dd = dot(d, d);

        // cloth_mode: uu (q2 swing + dent saturate(xi l / r0)) + ring, pushed along n, damped
        float dt = clamp(since, 0.0, 100.0);
        float q2 = max(v.w * 0.15915494, 0.0);
        float vs = q2 * ss / a2;
        float w2 = sqrt((74.73 + 0.312 * vs * inv_l) * inv_l);
        float swing = ux * q2 * swing_scale * sin(wd * dt);
        float ring = ux * (ux - 1.77192) * 0.628 * sqrt(q2 / ss) * sin(w2 * dt);
        float at = saturate(loose + (w.y - p.y) * inv_l);  // the hit's xi
        float ua = at * (at + 1.4426);
        float dent = q2 * dt * dent_mask / (0.163 * vs * dt * dt + a2 + dd);
        along += dot(v.xyz, n) * exp(-damping * dt) * (ua * (swing + (ua - 1.77192) * ring) + dent);

        // shot_spring: v.xyz v.w reach^2 exp(-damping dt) step(p.w, t) sin(...)
        float st = max(since, 0.0);
        float reach = saturate((shot_radius - sqrt(dd)) * inv_radius);
        float kick = v.w * exp(-shot_damping * st) * step(p.w, time) * sin(spring_w * st);
        flag_hits += v.xyz * kick * (reach * reach);
    }
    float3 hung = (billow + edge) * loose + n * along;

    // flag_mode: turn about the pole toward the wind, wave across the turned flag
    float3 rest = float3(w.x - pivot.x, 0.0, w.z - pivot.z);
    float r = length(rest);
    float3 e = clamp(rest / max(r, 1e-6), -1.0, 1.0);
    float3 downwind = clamp(float3(wind.x, 0.0, wind.z) * inv_wind_xz, -1.0, 1.0);
    float c = loose > 0.0 ? wind_xz / (wind_xz + 0.02 * max(stiffness, 1e-4)) : 0.0;
    float3 m = e * (1.0 - c) + downwind * c + float3(-e.z, 0.0, e.x) * (0.001 * c);
    float3 turned = clamp(m / max(length(m), 1e-6), -1.0, 1.0);
    float3 across = float3(-turned.z, 0.0, turned.x);
    float wave = 0.3 * wind_xz * inv_sm * loose * sin(a17 - loose * 9.0) + dot(edge, across);
    float3 flag = turned * r - rest + across * wave + flag_hits * (2.0 * inv_s * loose);

    return hanging > 0.5 ? hung : flag;
}

VertexOutput vert(VertexInput v) {
    VertexOutput o;
    float3 world = mul(model, float4(v.position, 1.0)).xyz;
    float3 pivot = float3(model[0].w, model[1].w, model[2].w);
    // world_normal: the cofactor matrix (rows: crosses of the rows) times the mesh normal,
    // normalised, with the sign of det(model)
    float3x3 m3 = (float3x3)model;
    float3 c0 = cross(m3[1], m3[2]);
    float handed = dot(m3[0], c0) < 0.0 ? -1.0 : 1.0;
    float3 raw = mul(float3x3(c0, cross(m3[2], m3[0]), cross(m3[0], m3[1])), v.normal);
    float3 n = raw / max(length(raw), 1e-15) * handed;

    float3 offset = displacement(world, v.color.r, v.color.g, v.uv0.x, n, pivot);
    o.clip_position = mul(view_projection, float4(world + offset, 1.0));
    o.uv = v.uv0;

    // finite_difference: the displacement again 0.01 object units away along two tangents
    float3 mn = length(v.normal) > 1e-6 ? normalize(v.normal) : float3(0.0, 1.0, 0.0);
    float3 helper = abs(mn.y) < 0.9 ? float3(0.0, 1.0, 0.0) : float3(1.0, 0.0, 0.0);
    float3 t = normalize(cross(helper, mn)) * 0.01;
    float3 wt = mul(m3, t);
    float3 wb = mul(m3, cross(mn, t));
    float3 dt = wt + displacement(world + wt, v.color.r, v.color.g, v.uv0.x, n, pivot) - offset;
    float3 db = wb + displacement(world + wb, v.color.r, v.color.g, v.uv0.x, n, pivot) - offset;
    // a mirroring model keeps it outwards: cross(M t, M b) turns with sign(det M), `handed`
    o.normal = normalize(cross(dt, db)) * handed;
    return o;
}
