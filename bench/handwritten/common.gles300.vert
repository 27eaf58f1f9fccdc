// Hand-written reference for bench/draw_time.py: the thesis shaders' vertex stage in GLSL ES
// 3.00, the same function as swaygen's emitted code (the same time wrap and phase reduction,
// std.sway's `angle` and `space_angle`) written as one would by hand. The bench prepends
// `#version 300 es` and `#define EFFECT_TOUCH`/`EFFECT_SHOT` with N (players or shots), and ELEMENTS is either
// a loop `for (int k = 0; k < N; k++) BODY(k)` or the loop written out, BODY(0) ... BODY(N-1).
precision highp float;
uniform highp mat4 model;
uniform highp mat4 view_projection;
uniform highp float stiffness;
uniform highp float time;
uniform highp vec4 wind;
#ifdef EFFECT_TOUCH
uniform highp float touch_radius;
uniform highp vec4 player_position[N];
uniform highp vec4 player_movement[N];
#endif
#ifdef EFFECT_SHOT
uniform highp float shot_radius;
uniform highp vec4 shot_position[N];
uniform highp vec4 shot_vector[N];
#endif
layout(location = 0) in vec3 position;
layout(location = 2) in vec4 color;
layout(location = 3) in vec2 uv0;
out vec2 sway_uv;
out vec4 sway_color;

void main() {
    vec3 p = (model * vec4(position, 1.0)).xyz;
    float inv_s = 1.0 / stiffness;
    float c = 2.0 * inv_s * 0.15915494;
    float phase = 6.2831853 * fract(floor(wind.w * 572.9578 + 0.5) * (time / 3600.0))
        + 6.2831853 * (fract(p.x * c) + fract(p.y * c) + fract(p.z * c));
    vec3 d = wind.xyz * (inv_s * (0.5 + 0.5 * sin(phase)));
    d += vec3(sin(2.372 * time * wind.w * fract(p.z)) * fract(length(p)) * inv_s * color.y);
#ifdef EFFECT_TOUCH
    vec3 touch = vec3(0.0);
#define BODY(i) { \
        vec3 m = player_movement[i].xyz; \
        float reach = clamp(touch_radius - distance(p.xz, player_position[i].xz), 0.0, 1.0); \
        touch += (m - vec3(0.0, 1.0, 0.0) * length(m)) * reach; }
    ELEMENTS
    d += touch * (color.y * 0.2 * inv_s);
#endif
#ifdef EFFECT_SHOT
    vec3 hits = vec3(0.0);
#define BODY(j) { \
        float reach = clamp(shot_radius - distance(p.xz, shot_position[j].xz), 0.0, 1.0); \
        hits += shot_vector[j].xyz * (shot_vector[j].w * reach); }
    ELEMENTS
    d += hits * inv_s;
#endif
    gl_Position = view_projection * vec4(p + d * color.x, 1.0);
    sway_uv = uv0;
    sway_color = color;
}
