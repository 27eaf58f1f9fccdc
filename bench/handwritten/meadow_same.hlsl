// Hand-written same-math reference for bench/spirv_cost.py: spec/meadow.sway's vertex stage
// (std's wind_mode, blade_length_at, field_at and bend_trodden / bend_blade, with the spec's
// scrolling noise), written as a graphics programmer would from the spec and std.sway: the
// emitted vertex stage does exactly this math (checked by bench/spirv_cost.py --check: the
// same clip positions on verify's sampled cases, up to float32 rounding). The `players` axis
// sizes only the field-update pass, so this one vertex stage serves p1, p16 and p64.
float4x4 model;
float4x4 view_projection;
float blade_length;
float stiffness;
float gust_speed;
float noise_scale;
float noise_amount;
float noise_texels;
float time;
float4 wind;
float2 trample_origin;
float4 tint;          // fragment-stage uniforms share the $Global block
float alpha_cutoff;
Texture2D albedo : register(t0);
SamplerState albedo_sampler : register(s0);
Texture2D wind_noise : register(t1);                 // gray by default
SamplerState sway_sampler_wind_noise : register(s1); // filter linear, wrap repeat
Texture2D trample : register(t2);                    // black by default
SamplerState sway_sampler_trample : register(s2);    // filter nearest, wrap repeat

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
    float4x4 m = model; // one load: the translation is read from it too
    float3 p = mul(m, float4(v.position, 1.0)).xyz;
    float3 origin = float3(m[0].w, m[1].w, m[2].w); // object_origin: the blade's root
    float phase = v.color.g;
    float xi = v.color.b;                                       // bend_stiffness: 0 root .. 1 tip

    // blade_length_at: this blade's length from its vertex (the nominal one at the root),
    // floored at 1e-4 as wind_mode and bend_blade both floor it
    float rise = p.y - origin.y;
    float len = max(min(xi - 0.02, rise) > 0.0 ? rise / max(xi, 0.02) : blade_length, 0.0001);

    // the wind's direction along the ground (the spec's `dir`, wind_mode's too)
    float2 dir = wind.xz / max(length(wind.xz), 0.000001);

    // wind_mode (gust 0.5): the damped first mode in its steady state
    float s = max(stiffness, 0.0001);
    float strength = length(wind.xyz);
    float u = strength / (s * len);
    float u2 = u * u;
    float wn2 = 88.117 * s * (1.0 + 2.859 * u2);
    float sigma = 1.0 + 6.908 * sqrt(strength / len);
    float q = 1.0 - wind.w * wind.w / wn2;
    float c = 2.0 * sigma * wind.w / wn2;
    // phase: angle(time + phase * 3, wind.w) - space_angle(world, (dir.x, 0, dir.y) k); the y
    // component of space_angle is fract(world.y * 0) = 0, so only x and z are summed
    float2 k = dir * (wind.w / max(gust_speed, 0.01) * 0.15915494);
    float ph = 6.2831853 * (frac(floor(wind.w * 572.9578 + 0.5) * ((time + phase * 3.0) / 3600.0))
                            - dot(frac(p.xz * k), 1.0.xx));
    float sin_ph = sin(ph);
    float h = (q * sin_ph - c * cos(ph)) / (q * q + c * c + 0.000001);
    float gain = 1.0 / (1.0 + 1.298 * u2) + 0.5 * (1.015 * h - 0.015 * sin_ph) / (1.0 + 3.874 * u2);

    // the noise, scrolled along the wind a texel a step; two fixed samples mixed in float32
    float kn = 6.2831853 * gust_speed * noise_scale;
    float2 reps = floor(kn * dir * 572.9578 + 0.5);
    float steps = max(floor(length(reps) * noise_texels + 0.5), 1.0);
    float t = steps * (time / 3600.0);
    float step_ = floor(t);
    float per_step = 1.0 / steps;
    float2 at = origin.xz * noise_scale;
    float before = wind_noise.SampleLevel(sway_sampler_wind_noise, at - frac(reps * (step_ * per_step)), 0.0).r;
    float after = wind_noise.SampleLevel(sway_sampler_wind_noise, at - frac(reps * ((step_ + 1.0) * per_step)), 0.0).r;
    float local = 1.0 + noise_amount * ((before + (after - before) * frac(t)) * 2.0 - 1.0);

    // field_at(trample, origin): the root's 5 cm cell, one nearest fetch where the window
    // (trample_origin .. + 255) holds it, else init = 0; the texel is the cell mod 256
    float2 cell = floor(origin.xz * 20.0);
    float2 rel = cell - trample_origin;
    float2 trodden = all(rel >= 0.0) && all(rel <= 255.0)
        ? trample.SampleLevel(sway_sampler_trample, frac((cell + 0.5) * 0.00390625), 0.0).xy
        : 0.0.xx;

    // bend_trodden: the tip offset (x, z) is the wind's plus the trodden one, bent by bend_blade
    float2 side = wind.xz * (gain / s * local) + trodden;
    float a = length(side);
    float z = min(a / (1.5225 * len), 1000000.0);
    float z2 = z * z;
    float theta = 2.03 * z / sqrt(sqrt(1.0 + z2 * z2));
    float lo = min(xi, 0.5);            // the arc's share of xi
    float arc = theta * lo;
    bool bent = arc > 0.0001;
    float c1 = bent ? sin(arc) / max(arc, 0.0001) : 1.0;            // sin(u) / u
    float c2 = bent ? sin(2.0 * arc) / max(2.0 * arc, 0.0002) : 1.0; // sin(2 u) / (2 u)
    float along = max(xi - 0.5, 0.0) * len;
    float st = sin(theta * 0.5);
    float mc = lo * c1;
    float x = len * theta * mc * mc + along * sin(theta);
    float dy = len * lo * (c2 - 1.0) - 2.0 * along * st * st;
    float2 reach = clamp(side / max(a, 0.000001), -1.0, 1.0) * x;

    p += float3(reach.x, dy, reach.y);
    o.clip_position = mul(view_projection, float4(p, 1.0));
    o.uv = v.uv0;
    return o;
}
