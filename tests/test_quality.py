"""The `quality` variant axis (issue 25): it expands into `_cheap` variants, a cheap variant
computes each term that has a cheap form by that form (the IR evaluator against a NumPy
reference of wind_mode_cheap), the build validates the cheap variants on every target, Unity
and URP select the tier by a keyword, and an effect without the axis is unchanged."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from swaygen.cli import main
from swaygen.compiler import compile_file
from swaygen.explain import explain_file
from swaygen.ir.effect import ALPHA_MODES, QUALITY_TIERS
from swaygen.ir.evaluate import evaluate
from swaygen.ir.nodes import walk
from swaygen.ir.specialize import specialize
from swaygen.targets import REGISTRY
from swaygen.variant_filter import select_variants

SPEC = """import std

effect tiers {{
  layout crysis
  param stiffness: float = 1 in [0.1, 20]
  param blade_length: float = 0.5 in [0.01, 10]
  param gust: float = 0.5 in [0, 1]
  param gust_speed: float = 5 in [0.5, 50]
  input time: float @time
  input wind: vec4 @wind
  input player_position: vec4[players] @player_position
  input player_movement: vec4[players] @player_movement
  variants {{ {axes} }}
  let sway = wind_mode(wind, stiffness, time, gust, blade_length, gust_speed);
  let trample = sum i in players {{
    touch_spring(player_position[i], player_movement[i], 0.3, stiffness, blade_length)
  }};
  displace = bend_blade(sway + trample, bend_stiffness, blade_length)
}}
"""
BOTH = "alpha: discard, blend  players: 1, 2  quality: " + ", ".join(QUALITY_TIERS)


def _effect(tmp_path: Path, axes: str = BOTH, expr: str | None = None):
    text = SPEC.format(axes=axes)
    if expr is not None:
        text = text.replace(
            "displace = bend_blade(sway + trample, bend_stiffness, blade_length)",
            f"displace = {expr}",
        )
    (ce,) = compile_file(tmp_path / "tiers.sway", targets=["hlsl"], text=text)
    return ce


def test_the_axis_expands_into_a_variant_per_tier(tmp_path):
    ce = _effect(tmp_path)
    names = [cv.name for cv in ce.variants]
    assert len(names) == len(ALPHA_MODES) * 2 * len(QUALITY_TIERS)
    assert len(set(names)) == len(names)
    cheap = [n for n in names if n.endswith("_cheap")]
    assert len(cheap) == len(names) // len(QUALITY_TIERS)
    assert {cv.variant.quality for cv in ce.variants} == set(QUALITY_TIERS)
    assert "tiers_blend_p2_cheap" in names and "tiers_blend_p2" in names
    manifest = ce.manifest()
    assert manifest["axes"]["quality"] == list(QUALITY_TIERS)
    assert {v["name"]: v["quality"] for v in manifest["variants"]}["tiers_discard_p1_cheap"] == (
        "cheap"
    )
    assert [v.name for v in select_variants(ce.effect.variants(), "quality=cheap")] == cheap


def test_the_cheap_tier_is_cheaper_and_calls_the_cheap_forms(tmp_path):
    ce = _effect(tmp_path)
    by = {cv.name: cv for cv in ce.variants}
    full, cheap = by["tiers_discard_p1"].displacement, by["tiers_discard_p1_cheap"].displacement
    assert not any(n.op == "tier" for cv in ce.variants for n in walk(cv.displacement))
    assert sum(1 for _ in walk(cheap)) < sum(1 for _ in walk(full))
    # wind_mode's gust advection (space_angle's fract) and touch_spring's sine are gone
    assert any(n.op == "call" and n.value == "fract" for n in walk(full))
    calls = {n.value for n in walk(cheap) if n.op == "call"}
    assert "sin" in calls and "cos" in calls  # the wind's mode, the touch's damped cosine


def test_one_tier_leaves_no_tier_node_and_changes_nothing(tmp_path):
    plain = _effect(tmp_path, "alpha: discard  players: 2")
    full = _effect(tmp_path, "alpha: discard  players: 2  quality: full")
    assert [cv.name for cv in plain.variants] == [cv.name for cv in full.variants]
    assert plain.variants[0].files == full.variants[0].files
    assert "quality" not in plain.manifest()["axes"]
    assert "quality" not in plain.manifest()["variants"][0]
    assert not any(n.op == "tier" for n in walk(plain.effect.displacement))
    only_cheap = _effect(tmp_path, "alpha: discard  players: 2  quality: cheap")
    assert only_cheap.variants[0].name == "tiers_discard_p2_cheap"
    assert only_cheap.variants[0].files["hlsl"] != full.variants[0].files["hlsl"]


def _wind_mode_cheap(
    w: np.ndarray, s: float, t: np.ndarray, gust: float, length: float
) -> np.ndarray:
    """wind_mode_cheap's formula (std.sway), written out in NumPy."""
    sm = max(s, 1e-4)
    wn2 = 88.117 * sm
    sigma = 1 + 6.908 * np.sqrt(np.linalg.norm(w[:, :3], axis=1) / length)
    q = 1 - w[:, 3] ** 2 / wn2
    c = 2 * sigma * w[:, 3] / wn2
    ph = 2 * np.pi * np.mod(np.floor(w[:, 3] * 572.9578 + 0.5) * (t / 3600), 1.0)
    h = (q * np.sin(ph) - c * np.cos(ph)) / (q * q + c * c + 1e-6)
    return w[:, :3] / sm * (1 + gust * h)[:, None]


@pytest.mark.parametrize("s", [0.2, 1.0, 8.0])
def test_the_cheap_wind_mode_is_its_formula(tmp_path, s):
    expr = "wind_mode(wind, stiffness, time, gust, blade_length, gust_speed)"
    ce = _effect(tmp_path, "alpha: discard  players: 1  quality: full, cheap", expr)
    variant = next(v for v in ce.effect.variants() if v.quality == "cheap")
    node = specialize(ce.effect, variant)
    rng = np.random.default_rng(25)
    n = 64
    w = np.column_stack([rng.uniform(-0.1, 0.1, (n, 3)), rng.uniform(0.5, 12, n)])
    t = rng.uniform(0, 3600, n)
    world = rng.uniform(-50, 50, (n, 3))  # no advection: the position changes nothing
    uniforms = {
        "wind": w,
        "time": t[:, None],
        "stiffness": np.float64(s),
        "gust": np.float64(0.5),
        "blade_length": np.float64(0.5),
        "gust_speed": np.float64(5),
    }
    vertex = {"world": world, "position": world, "color": np.ones((n, 4))}
    got = evaluate(node, uniforms, vertex, per_row=True)
    assert np.allclose(got, _wind_mode_cheap(w, s, t, 0.5, 0.5), rtol=1e-4, atol=1e-7)
    full = evaluate(specialize(ce.effect, ce.effect.variants()[0]), uniforms, vertex, per_row=True)
    assert not np.allclose(full, got, rtol=1e-3)  # the full form is another formula


def test_the_cheap_variants_build_and_validate_on_every_target(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tiers.sway").write_text(
        SPEC.format(axes="alpha: discard  players: 1, 2  quality: full, cheap")
    )
    result = CliRunner().invoke(main, ["build", "tiers.sway", "-o", "out"])
    assert result.exit_code == 0, result.output
    assert "0 failed" in result.output
    manifest = json.loads((tmp_path / "out/tiers/manifest.json").read_text())
    built = {t for v in manifest["variants"] for t in v["targets"]}
    assert built == {t.name for t in REGISTRY}
    for v in manifest["variants"]:
        assert set(v["targets"]) == built  # no target leaves a cheap variant out
    for target in (t for t in REGISTRY if t.scope == "effect" and t.name in ("unity", "urp")):
        shader = manifest["shaders"][target.name]
        keyword = shader["quality_keywords"]["cheap"]
        text = (tmp_path / "out/tiers" / shader["file"]).read_text()
        assert f"#pragma multi_compile _ {keyword}" in text
        assert f"#elif SWAY_PLAYERS == 2 && defined({keyword})" in text
        for v in manifest["variants"]:
            assert (keyword in v["keywords"][target.name]) == (v["quality"] == "cheap")
    for v in manifest["variants"]:  # one file per variant elsewhere
        for t, files in v["files"].items():
            if REGISTRY[t].scope != "effect":
                names = [files] if isinstance(files, str) else list(files.values())
                assert all(f.split(".")[0] == v["name"] for f in names)


def test_a_quality_axis_nothing_answers_is_a_warning(tmp_path):
    text = SPEC.format(axes="alpha: discard  players: 1  quality: full, cheap").replace(
        "displace = bend_blade(sway + trample, bend_stiffness, blade_length)",
        "displace = wind(wind, stiffness, time)",
    )
    (ce,) = compile_file(tmp_path / "w.sway", targets=["hlsl"], text=text)
    (warning,) = [w for w in ce.warnings if "quality" in w.message]
    assert warning.message == (
        "the `quality` axis changes nothing: no term this effect calls has a cheap form"
    )
    assert warning.span.line == 13


def test_explain_shows_each_tier(tmp_path):
    path = tmp_path / "tiers.sway"
    path.write_text(SPEC.format(axes="alpha: discard  players: 1  quality: full, cheap"))
    text = explain_file(path)
    assert "variant axes: alpha: discard; quality: full, cheap; players: 1" in text
    assert "displacement IR (the full variants; sums unsized):" in text
    assert "displacement IR (the cheap variants; sums unsized):" in text
    assert "tiers_discard_p1_cheap " in text  # in the cost table
