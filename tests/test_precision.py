"""Precision of the emitted math after a day of play and far from the origin, and the
continuous flutter (issue 8, "The emitted math").

The time convention (docs/precision.md, "Time and large worlds"): the engine passes `@time` as seconds
into the current period, t mod TIME_PERIOD, and time stamps (a shot's hit time) on the same
clock. The GPU below gets exactly that, in float32; the IR evaluator (float64) gets the
unwrapped time, so the checks also show that the wrap is seamless.

The measure is the one an eye sees: per-frame steps (dt = 1/60 s) of each vertex's offset.
For each moving vertex, the largest difference between the GPU's steps and the IR's over the
frames, divided by the largest IR step of that vertex; the worst vertex must be within 10 %.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from swaygen.compiler import compile_file
from swaygen.execute.gpu import (
    OFFSET_PROBE,
    BoundTexture,
    ir_offset,
    random_case,
    run_glsl,
    run_wgsl,
    texture_pattern,
)
from swaygen.ir.uniforms import TIME_PERIOD

ROOT = Path(__file__).resolve().parent.parent
DT = 1 / 60
FRAMES = 24
BOUND = 0.10  # per-frame steps within 10 % of the IR's
# Straddling a wrap, spec/cloth.sway's random case (seed 5) draws hanging = 0.41: its flag branch
# (flag_mode), whose flag, turned to stream downwind, moves only by its wave. Just before the
# wrap (t = 3599.8 s) float32 rounds t / 3600 to 3e-8, a phase error of 2 pi n 3e-8 for a sine of
# n cycles an hour (the ripple's 1948, the flutter's 2718 and 4436: 4e-4 to 8e-4 rad), 2.5e-4
# m on its waves of 0.1-0.23 m; one vertex's wave stands near its turning point over the 0.4 s
# window (its largest step 2.2 mm), so that is 16.9 % of its step (1.5 % with its flutter
# mask 0; the old flag branch, pushed along the wind by `wind`, stepped 5-10x more per frame).
# spec/foliage.sway's seed-5 case has a vertex at its slowest (its largest step 0.126 mm a
# frame) whose lean holds wind_mode's gust (w.w = 2 rad/s): just before the wrap float32 time
# moves in 2.4e-4 s steps, and the gust's phase with it, 1.2e-5 m of jitter on its steps there:
# 12.4-12.7 % of its step, measured (the same on glsl100, glsl300es and wgsl; 0 after the wrap).
WRAP_BOUND = {"spec/cloth.sway": 0.18, "spec/foliage.sway": 0.15}
THESIS = {"wind", "touch", "shot"}
SPECS = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "spec").rglob("*.sway"))
GPU_TARGETS = ("glsl100", "glsl300es", "wgsl")

# The thesis wind as shipped before the time convention: raw time, unreduced phases.
OLD_WIND = """
effect old_wind {
  layout thesis
  param stiffness: float = 1 in [0.05, 20]
  input time: float @time
  input wind: vec4 @wind
  variants { alpha: discard }
  let wave = (world.x + world.y + world.z) * 2 / stiffness;
  displace = wind.xyz / stiffness * (0.5 + 0.5 * sin(time * wind.w + wave)) * loose
}
"""


_TEXTURES: dict[str, list[dict]] = {}  # effect -> its manifest's textures (the meadow's)


def _smallest(path: Path, targets=GPU_TARGETS):
    (ce,) = compile_file(path, targets=list(targets))
    manifest = ce.manifest()
    _TEXTURES[ce.name] = manifest.get("textures", [])
    manifests = {v["name"]: v for v in manifest["variants"]}
    cv = next(v for v in ce.variants if v.variant.alpha == "discard")
    return ce.name, cv, manifests[cv.name]


def _uniform(mv: dict, semantic: str) -> str | None:
    return next((u["name"] for u in mv["uniforms"] if u["semantic"] == semantic), None)


def _case(effect: str, mv: dict, seed: int, origin=(0.0, 0.0, 0.0), stiffness=None, t_hit=0.0):
    """Vertices around `origin` (identity rotation), the wind blowing, players and shots among
    the vertices (shots hit at `t_hit`, unwrapped). Thesis specs: flutter mask 0, as the
    thesis's flutter is not periodic (see std.sway), everything else as drawn."""
    rng = np.random.default_rng(seed)
    values, vertices = random_case(mv, rng, n=256)
    model = np.eye(4)
    model[:3, 3] = origin
    values[_uniform(mv, "model")] = model
    values[_uniform(mv, "wind")] = np.array([0.8, 0.0, 0.5, 2.0])
    s = _uniform(mv, "stiffness")
    lo = next(u["range"][0] for u in mv["uniforms"] if u["name"] == s)
    values[s] = np.array([max(lo, stiffness) if stiffness else 1.0])
    o = np.asarray(origin)
    for sem in ("player_position", "shot_position"):
        name = _uniform(mv, sem)
        if name:
            values[name][:, :3] = o + rng.uniform(-1, 1, (len(values[name]), 3))
    if _uniform(mv, "shot_position"):
        values[_uniform(mv, "shot_position")][:, 3] = t_hit
    for name in ("touch_radius", "shot_radius"):
        if name in values:
            values[name] = np.array([1.5])
    if effect in THESIS:
        vertices["color"][:, 1] = 0.0
    for t in _TEXTURES.get(effect, []):  # the noise and the field: smooth RGBA8 patterns
        values[t["name"]] = BoundTexture(texture_pattern(8, 8, seed), t["filter"], t["wrap"])
    if "noise_texels" in values:
        # The meadow's noise on, its texel count the pattern's (8), as an engine sets it for
        # the texture it binds: the noise scrolls a texel a step, each sample fixed for the
        # step, so the 8-bit rounding of a filtered sample does not step the lean (t = 1e5 s,
        # seed 5: 3.0 %; 85 % when it was sampled where it moves each frame).
        values["noise_texels"] = np.array([8.0])
    return values, vertices


def _targets(cv) -> list[str]:
    """The GPU targets that build this variant: all but, for an effect with a field (the
    meadow), glsl100, which says why (cv.omitted)."""
    assert set(GPU_TARGETS) - set(cv.files) <= set(cv.omitted)
    return [t for t in GPU_TARGETS if t in cv.files]


def _gpu(target: str, cv, mv, values, vertices) -> np.ndarray:
    files = cv.files[target]
    if target == "wgsl":
        return run_wgsl(files["module"][1], mv, values, vertices, probe=OFFSET_PROBE)
    return run_glsl(
        files["vertex"][1], files["fragment"][1], mv, values, vertices, displacement_only=True
    )


def _at(mv: dict, values: dict, t: float, wrap: bool) -> dict:
    """The uniforms of the frame at unwrapped time t, as a driver passes them: with `wrap`,
    time mod period and the hit times on that clock."""
    base = np.floor(t / TIME_PERIOD) * TIME_PERIOD if wrap else 0.0
    out = dict(values)
    out[_uniform(mv, "time")] = np.array([t - base])
    shot = _uniform(mv, "shot_position")
    if shot:
        out[shot] = values[shot].copy()
        out[shot][:, 3] -= base
    return out


def step_error(cv, mv, values, vertices, times, target: str, wrap: bool = True) -> float:
    """Worst vertex's step error, relative to its own largest IR step (see the module doc)."""
    ir = np.stack([ir_offset(cv, mv, _at(mv, values, t, wrap=False), vertices) for t in times])
    gpu = np.stack([_gpu(target, cv, mv, _at(mv, values, t, wrap), vertices) for t in times])
    d_ir, d_gpu = np.diff(ir, axis=0), np.diff(gpu, axis=0)
    scale = np.abs(d_ir).max(axis=(0, 2))
    moving = scale > 1e-5
    assert moving.sum() > 50, "the case must move most vertices"
    return float((np.abs(d_gpu - d_ir).max(axis=(0, 2))[moving] / scale[moving]).max())


def _frames(t0: float) -> list[float]:
    return [t0 + k * DT for k in range(FRAMES + 1)]


# A day of play (1e5 s), and a window straddling a wrap of time (1.5 days = 36 periods).
LONG_TIMES = {"t=1e5": 1e5, "wrap at 36 periods": 36 * TIME_PERIOD - 12 * DT}


@pytest.mark.parametrize("when", sorted(LONG_TIMES))
@pytest.mark.parametrize("spec", SPECS)
def test_per_frame_steps_after_a_day_of_play_match_the_ir(spec, when):
    effect, cv, mv = _smallest(ROOT / spec)
    t0 = LONG_TIMES[when]
    values, vertices = _case(effect, mv, seed=5, t_hit=t0 + 0.05)
    bound = WRAP_BOUND.get(spec, BOUND) if when == "wrap at 36 periods" else BOUND
    for target in _targets(cv):
        err = step_error(cv, mv, values, vertices, _frames(t0), target)
        assert err < bound, f"{cv.name} {target} {when}: steps off by {err:.1%}"


FAR = (1e4, 0.0, 0.0)


@pytest.mark.parametrize("spec", SPECS)
def test_per_frame_steps_1e4_m_from_the_origin_match_the_ir(spec):
    """A world translated to 1e4 m, stiffness 0.05 (or the spec's least). The reference is the
    IR at the float64 world position, so float32's rounding of the vertex itself (0.5 mm, 0.02
    rad of the thesis wind's 40 rad/m) counts against the GPU: measured worst 6.6 %."""
    effect, cv, mv = _smallest(ROOT / spec)
    values, vertices = _case(effect, mv, seed=6, origin=FAR, stiffness=0.05, t_hit=9.9)
    for target in _targets(cv):
        err = step_error(cv, mv, values, vertices, _frames(10.0), target)
        assert err < BOUND, f"{cv.name} {target}: steps off by {err:.1%}"


def test_the_old_convention_fails_the_same_check(tmp_path):
    """The thesis wind as shipped before (raw float32 time, unreduced phase) fails both checks:
    the measure can tell (measured: 40.6 % at t = 1e5 s, where float32 time steps by 0.0156 /
    0.0234 s, the issue's figures; 96.8 % at 1e4 m, where the phase moves in whole float32
    steps of 0.03 rad; at (1e4, 0, 1e4) 46 % of frames do not move at all)."""
    src = tmp_path / "old_wind.sway"
    src.write_text("import std\n" + OLD_WIND)
    effect, cv, mv = _smallest(src, targets=("glsl300es",))
    values, vertices = _case(effect, mv, seed=5)
    late = step_error(cv, mv, values, vertices, _frames(1e5), "glsl300es", wrap=False)
    values, vertices = _case(effect, mv, seed=6, origin=FAR, stiffness=0.05)
    far = step_error(cv, mv, values, vertices, _frames(10.0), "glsl300es", wrap=False)
    assert late > 0.3 and far > 0.5, (late, far)


@pytest.mark.parametrize("spec", SPECS)
def test_every_shipped_spec_is_periodic_in_time(spec):
    """IR(t) == IR(t + period), hit times shifted alike: the engine's wrap is seamless (the
    thesis flutter excepted, masked out in the thesis specs by _case)."""
    effect, cv, mv = _smallest(ROOT / spec, targets=("glsl300es",))
    values, vertices = _case(effect, mv, seed=9, t_hit=1234.5)
    for t in (1234.6, 1240.0, 3599.99):
        a = ir_offset(cv, mv, _at(mv, values, t, wrap=False), vertices)
        shifted = _at(mv, values, t + TIME_PERIOD, wrap=False)
        shot = _uniform(mv, "shot_position")
        if shot:
            shifted[shot][:, 3] += TIME_PERIOD
        b = ir_offset(cv, mv, shifted, vertices)
        assert np.abs(a).max() > 1e-2
        assert np.abs(a - b).max() < 1e-8, f"{cv.name} at t={t}"


# ---- the continuous flutter ----

FLUTTER = """
import std
effect f {{
  param stiffness: float = 1 in [0.05, 20]
  input time: float @time
  input wind: vec4 @wind
  variants {{ alpha: discard }}
  displace = {term}(wind, stiffness, time, 1)
}}
"""
# std.sway's stated slope bounds of flutter_smooth, at stiffness 1 and mask 1, for 1 cm, in
# the wind these tests use, (0.8, 0, 0.5): the flutter is 0.4 |w.xyz| times the two sines along
# (-dir.z, 0, dir.x), so its largest component is 0.4 max(|w.x|, |w.z|) = 0.32 of them
WIND_SCALE = 0.4 * 0.8
SMOOTH_ANY = (
    0.01
    * WIND_SCALE
    * (0.45 * np.hypot(4.7, np.hypot(3.1, 5.9)) + 0.3 * np.hypot(-6.3, np.hypot(3.7, 2.9)))
)
SMOOTH_Z = 0.01 * WIND_SCALE * (0.45 * 5.9 + 0.3 * 2.9)


def _pairs(seed: int):
    """Vertices 1 cm apart in random directions, and pairs 1 cm apart across integer z."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-3, 3, (256, 3))
    u = rng.normal(size=(256, 3))
    b = a + 0.01 * u / np.linalg.norm(u, axis=1, keepdims=True)
    c = rng.uniform(-3, 3, (256, 3))
    c[:, 2] = rng.integers(-3, 4, 256) - 0.005
    d = c + [0, 0, 0.01]
    return (a, b), (c, d)


def _flutter_deltas(tmp_path, term: str, t: float, on_gpu: bool):
    src = tmp_path / f"{term}.sway"
    src.write_text(FLUTTER.format(term=term))
    _effect, cv, mv = _smallest(src, targets=("glsl300es",))
    values = {
        _uniform(mv, "model"): np.eye(4),
        _uniform(mv, "view_projection"): np.eye(4),
        "stiffness": np.array([1.0]),
        "time": np.array([t]),
        "wind": np.array([0.8, 0.0, 0.5, 2.0]),
    }
    out = []
    for p, q in _pairs(seed=4):
        both = np.concatenate([p, q])
        n = len(both)
        vertices = {
            "position": both,
            "normal": np.zeros((n, 3)),
            "color": np.ones((n, 4)),
            "uv0": np.zeros((n, 2)),
        }
        if on_gpu:
            d = _gpu("glsl300es", cv, mv, values, vertices)
        else:
            d = ir_offset(cv, mv, values, vertices)
        out.append(float(np.abs(d[: len(p)] - d[len(p) :]).max()))
    return out


@pytest.mark.parametrize("on_gpu", [False, True], ids=["ir", "mesa"])
def test_flutter_smooth_is_continuous_in_position(tmp_path, on_gpu):
    slack = 1e-4 if on_gpu else 1e-12  # float32 rounding on Mesa
    for t in (60.0, 1e5 % TIME_PERIOD):
        near, across_z = _flutter_deltas(tmp_path, "flutter_smooth", t, on_gpu)
        assert near <= SMOOTH_ANY + slack, (t, near, SMOOTH_ANY)
        assert across_z <= SMOOTH_Z + slack, (t, across_z, SMOOTH_Z)
        assert near > 0.5 * SMOOTH_ANY, "the bound is tight enough to mean something"


@pytest.mark.parametrize("on_gpu", [False, True], ids=["ir", "mesa"])
def test_thesis_flutter_is_kept_and_is_discontinuous(tmp_path, on_gpu):
    """The thesis's formula stays as the thesis's: after 60 s, vertices 1 cm apart differ by
    far more than flutter_smooth allows, and it jumps across integer z."""
    near, across_z = _flutter_deltas(tmp_path, "flutter", 60.0, on_gpu)
    assert near > 10 * SMOOTH_ANY and across_z > 10 * SMOOTH_Z, (near, across_z)


def test_flutter_smooth_steps_are_bounded_in_time(tmp_path):
    """C1 in time: one frame moves a vertex at most 2.2287 |w.w| / s * dt times the wind's
    scale (0.4 |w.xyz|, its largest component here 0.32; std.sway's bound)."""
    src = tmp_path / "f.sway"
    src.write_text(FLUTTER.format(term="flutter_smooth"))
    _effect, cv, mv = _smallest(src, targets=("glsl300es",))
    (a, _b), _ = _pairs(seed=8)
    vertices = {"position": a, "normal": a * 0, "color": np.ones((256, 4)), "uv0": a[:, :2] * 0}
    values = {_uniform(mv, "model"): np.eye(4), "stiffness": np.array([1.0])}
    values["wind"] = np.array([0.8, 0.0, 0.5, 2.0])
    steps = np.diff(
        np.stack(
            [ir_offset(cv, mv, {**values, "time": np.array([t])}, vertices) for t in _frames(60)]
        ),
        axis=0,
    )
    bound = (0.45 * 2.372 + 0.3 * 3.871) * 2.0 * DT * WIND_SCALE
    assert 0.5 * bound < np.abs(steps).max() <= bound * 1.001


@pytest.mark.parametrize("spec", ["spec/foliage.sway", "spec/cloth.sway"])
def test_shipped_non_thesis_specs_use_the_continuous_flutter(spec):
    (ce,) = compile_file(ROOT / spec, targets=["glsl300es"])
    code = ce.variants[0].files["glsl300es"]["vertex"][1]
    assert "fract(sway_world.z)" not in code and "fract(length(sway_world))" not in code


@pytest.mark.parametrize("spec", ["spec/thesis/wind.sway", "spec/thesis/touch.sway"])
def test_thesis_specs_keep_the_thesis_flutter(spec):
    (ce,) = compile_file(ROOT / spec, targets=["glsl300es"])
    code = ce.variants[0].files["glsl300es"]["vertex"][1]
    assert "fract(sway_world.z)" in code and "fract(length(sway_world))" in code


# ---- the drivers wrap time ----

THREE_STUB = """
class V { fromArray(a) { this.a = [...a]; return this; } copy(v) { this.a = [...v.a]; return this; } }
export class Vector2 extends V {}
export class Vector3 extends V {}
export class Vector4 extends V {}
export class Matrix4 extends V {}
export class MeshDepthMaterial {}
export class MeshDistanceMaterial {}
"""
THREE_CHECK = """
import { createSwayDriver, UNIFORMS, TIME_PERIOD } from "./cloth.three.js";
import { Vector4 } from "three";
const name = (sem) => UNIFORMS.find((u) => u.semantic === sem).name;
const uniforms = {
  [name("time")]: { value: 0 },
  [name("shot_position")]: { value: [new Vector4(), new Vector4()] },
  [name("shot_vector")]: { value: [new Vector4(), new Vector4()] },
};
const driver = createSwayDriver([{ uniforms }], { shotLifetime: 4 });
const out = { period: TIME_PERIOD };
driver.update(1e5 + 0.5);
out.day = uniforms[name("time")].value;
driver.update(3599.5);
driver.addShot([1, 2, 3], [0, 0, 1], 1);
driver.update(3600.25);
out.wrapped = uniforms[name("time")].value;
out.hit = uniforms[name("shot_position")].value[0].a[3];
console.log(JSON.stringify(out));
"""


@pytest.mark.skipif(shutil.which("node") is None, reason="node is not installed")
def test_the_three_js_driver_wraps_time_and_rebases_hit_times(tmp_path):
    (ce,) = compile_file(ROOT / "spec/cloth.sway", targets=["three"])
    (name, text) = ce.variants[0].files["three"]["module"]
    (tmp_path / "cloth.three.js").write_text(text)
    (tmp_path / "node_modules/three").mkdir(parents=True)
    (tmp_path / "node_modules/three/package.json").write_text(
        '{"name": "three", "type": "module", "main": "index.js"}'
    )
    (tmp_path / "node_modules/three/index.js").write_text(THREE_STUB)
    (tmp_path / "check.mjs").write_text(THREE_CHECK)
    proc = subprocess.run(
        ["node", "check.mjs"], cwd=tmp_path, capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    assert got["period"] == TIME_PERIOD and name.endswith("cloth.three.js")
    assert got["day"] == pytest.approx(1e5 + 0.5 - 27 * TIME_PERIOD)  # 2800.5 s into period 28
    assert got["wrapped"] == pytest.approx(0.25)
    assert got["hit"] == pytest.approx(-0.5)  # half a second before the wrap, on the new clock


def test_the_unity_driver_sets_wrapped_time_and_rebases_hit_times():
    from swaygen.targets.unity.driver import DRIVER_FILE, generate_driver

    (ce,) = compile_file(ROOT / "spec/cloth.sway", targets=["unity"])
    text = generate_driver([ce.manifest()])[DRIVER_FILE]
    assert 'const string TimeGlobal = "_SwayTime";' in text
    assert "public const double TimePeriod = 3600.0;" in text
    # the driver's clock is a double (Time.timeAsDouble, or the editor's time in Edit mode)
    assert "return Time.timeAsDouble;" in text and "double now = Now();" in text
    assert "Shader.SetGlobalFloat(TimeGlobal, (float)(now - PeriodStart(now)));" in text
    assert "shotPosition[active].w = (float)(ringTime[slot] - start);" in text
    # no float32 Time.time; the slow wind drift reads the clock modulo 1e5 s (float32 steps of
    # 8 ms there: noise steps of 4e-4 at the default rate)
    assert text.replace("Time.timeAsDouble", "").count("Time.time") == 0
    assert "float u = (float)(now % 100000.0) * driftRate;" in text
