"""The emitted shaders, run by real drivers (Mesa llvmpipe through GL and through wgpu/naga),
compute the thesis's displacement formulas and the IR's own semantics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from expected import shipped_specs

from swaygen.compiler import compile_file
from swaygen.execute.gpu import (
    ir_displaced,
    random_case,
    run_glsl,
    run_wgsl,
    world_positions,
)
from swaygen.targets.godot.verify import run_godot

ROOT = Path(__file__).resolve().parent.parent
TOL = 1e-4


def _saturate(x):
    return np.clip(x, 0.0, 1.0)


def _fract(x):
    return x - np.floor(x)


def _whole_cycles(f: float) -> float:
    """The time convention (docs/precision.md, "Time and large worlds"): a frequency (rad/s) rounded to a
    whole number of cycles per 3600 s, so the engine's wrap of time is seamless."""
    return np.floor(f * 3600 / (2 * np.pi) + 0.5) * 2 * np.pi / 3600


def thesis_reference(effect: str, values: dict, vertices: dict, variant: dict) -> np.ndarray:
    """The issue's formulas, written independently of the compiler (float64); the wind's
    frequency under the time convention."""
    p = world_positions(values, vertices, variant)
    c = vertices["color"]
    s = values["stiffness"][0]
    t = values["time"][0]
    W = values["wind"]
    wave = (p[:, 0] + p[:, 1] + p[:, 2]) * 2 / s
    wind = W[:3] / s * (0.5 + 0.5 * np.sin(t * _whole_cycles(W[3]) + wave))[:, None]
    flutter = (
        np.ones(3)
        * (
            np.sin(2.372 * t * W[3] * _fract(p[:, 2]))
            * _fract(np.linalg.norm(p, axis=1))
            / s
            * c[:, 1]
        )[:, None]
    )
    total = wind + flutter
    if effect == "touch":
        R = values["touch_radius"][0]
        for C, M in zip(values["player_position"], values["player_movement"], strict=True):
            m = M[:3]
            bend = m - np.array([0, 1, 0]) * np.linalg.norm(m)
            reach = _saturate(R - np.linalg.norm(p[:, [0, 2]] - C[[0, 2]], axis=1))
            total = total + bend * (reach * c[:, 1] * 0.2 / s)[:, None]
    if effect == "shot":
        Rs = values["shot_radius"][0]
        for S, V in zip(values["shot_position"], values["shot_vector"], strict=True):
            reach = _saturate(Rs - np.linalg.norm(p[:, [0, 2]] - S[[0, 2]], axis=1))
            total = total + V[:3] * V[3] / s * reach[:, None]
    return p + total * c[:, 0:1]


def _compiled(spec: str, targets: list[str]):
    (ce,) = compile_file(ROOT / spec, targets=targets)
    manifest = ce.manifest()
    return ce, {v["name"]: v for v in manifest["variants"]}


def _scaled_case(variant, rng):
    values, vertices = random_case(variant, rng)
    # Keep the touch/shot radii large enough that some vertices are inside them.
    for name in ("touch_radius", "shot_radius"):
        if name in values:
            values[name] = np.array([rng.uniform(1.0, 3.0)])
    return values, vertices


@pytest.mark.parametrize(
    "spec", ["spec/thesis/wind.sway", "spec/thesis/touch.sway", "spec/thesis/shot.sway"]
)
def test_thesis_presets_on_mesa_match_the_formulas(spec):
    ce, manifests = _compiled(spec, ["glsl100", "glsl300es"])
    rng = np.random.default_rng(7)
    effect = ce.name
    checked = 0
    for cv in ce.variants:
        mv = manifests[cv.name]
        for trial in range(3):
            values, vertices = _scaled_case(mv, rng)
            expected = thesis_reference(effect, values, vertices, mv)
            moved = np.abs(expected - world_positions(values, vertices, mv)).max()
            assert moved > 1e-2, "the random case must actually displace vertices"
            for target in ("glsl100", "glsl300es"):
                files = cv.files[target]
                got = run_glsl(files["vertex"][1], files["fragment"][1], mv, values, vertices)
                err = np.abs(got - expected).max()
                assert err < TOL, f"{cv.name} {target} trial {trial}: max abs error {err:.2e}"
                checked += 1
    assert checked >= 6


def test_touch_reaches_eight_players():
    """Each of the 8 players matters: moving only the last one changes the result."""
    ce, manifests = _compiled("spec/thesis/touch.sway", ["glsl300es"])
    cv = next(v for v in ce.variants if v.name == "touch_discard_p8")
    mv = manifests[cv.name]
    rng = np.random.default_rng(3)
    values, vertices = _scaled_case(mv, rng)
    values["player_position"][:, :3] = 50.0  # all players far away ...
    values["player_position"][7, [0, 2]] = 0.0  # ... but the last stands in the middle
    values["player_movement"][7, :3] = [1.0, 0.0, 0.5]
    expected = thesis_reference("touch", values, vertices, mv)
    files = cv.files["glsl300es"]
    got = run_glsl(files["vertex"][1], files["fragment"][1], mv, values, vertices)
    assert np.abs(got - expected).max() < TOL
    values["player_movement"][7, :3] = 0.0
    still = run_glsl(files["vertex"][1], files["fragment"][1], mv, values, vertices)
    assert np.abs(still - got).max() > 1e-2


# the shipped specs these targets build: spec/meadow.sway (a field and a noise texture, which
# these cases do not bind; GLSL ES 3.00, WGSL and Godot only) is drawn on Mesa and wgpu, its
# textures bound, by `swaygen verify` (tests/test_meadow.py)
GL_SPECS = [str(p.relative_to(ROOT)) for p in shipped_specs("glsl100", "glsl300es", "wgsl")]
GODOT_SPECS = [str(p.relative_to(ROOT)) for p in shipped_specs("godot", "glsl100")]


@pytest.mark.parametrize("spec", GL_SPECS)
def test_every_spec_agrees_with_the_ir_on_glsl_and_wgsl(spec):
    """GLSL ES (Mesa) and WGSL (naga -> llvmpipe) both compute what the IR evaluator says."""
    ce, manifests = _compiled(spec, ["glsl100", "glsl300es", "wgsl"])
    rng = np.random.default_rng(11)
    for cv in ce.variants:
        if cv.variant.alpha != "discard":
            continue  # the vertex stage is the same for both alpha modes
        mv = manifests[cv.name]
        values, vertices = _scaled_case(mv, rng)
        expected = ir_displaced(cv, mv, values, vertices)
        for target in ("glsl100", "glsl300es"):
            files = cv.files[target]
            got = run_glsl(files["vertex"][1], files["fragment"][1], mv, values, vertices)
            assert np.abs(got - expected).max() < TOL, f"{cv.name} {target}"
        got = run_wgsl(cv.files["wgsl"]["module"][1], mv, values, vertices)
        assert np.abs(got - expected).max() < TOL, f"{cv.name} wgsl"


@pytest.mark.parametrize("spec", GODOT_SPECS)
def test_every_spec_agrees_with_the_ir_in_godot_s_vertex_function(spec):
    """The .gdshader's vertex() (world-space offset taken back to model space) on Mesa, with
    Godot's built-ins bound by the manifest's names, computes what the IR evaluator says."""
    ce, manifests = _compiled(spec, ["godot"])
    rng = np.random.default_rng(12)
    for cv in ce.variants:
        if cv.variant.alpha != "discard":
            continue
        mv = manifests[cv.name]
        values, vertices = _scaled_case(mv, rng)
        expected = ir_displaced(cv, mv, values, vertices)
        assert np.abs(expected - world_positions(values, vertices, mv)).max() > 1e-3
        got = run_godot(cv.files["godot"]["module"][1], mv, values, vertices)
        assert np.abs(got - expected).max() < TOL, cv.name
