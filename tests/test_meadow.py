"""spec/meadow.sway (issue 23 item 6): grass trampled through a field, bent with bend_blade,
in the wind broken up by a scrolling noise texture. It builds and validates where a field's
update pass is generated, says in one warning line per other target why not, its vertex stage
costs the same for 1, 16 and 64 players, and `swaygen verify` passes."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from swaygen.cli import main
from swaygen.compiler import check_file, compile_file, no_field_pass
from swaygen.ir import field_eval as fe
from swaygen.ir.evaluate import evaluate
from swaygen.ir.field import pass_node
from swaygen.ir.sampling import TextureData
from swaygen.ir.specialize import specialize
from swaygen.targets import REGISTRY

ROOT = Path(__file__).resolve().parent.parent
MEADOW = ROOT / "spec" / "meadow.sway"
TRAMPLE = ROOT / "tests" / "fields" / "trample.sway"
PLAYERS = (1, 16, 64)
# the targets that generate a field's update pass build the meadow; the others say why not
PASSES = [t.name for t in REGISTRY if t.field_pass_outputs is not None]
OTHERS = [t.name for t in REGISTRY if t.field_pass_outputs is None]
LINE = next(i for i, s in enumerate(MEADOW.read_text().splitlines(), 1) if "effect meadow" in s)


@pytest.fixture(scope="module")
def meadow():
    (ce,) = compile_file(MEADOW)
    return ce


def test_the_variants_are_the_players_axis_on_the_pass_targets(meadow):
    assert [cv.name for cv in meadow.variants] == [f"meadow_discard_p{n}" for n in PLAYERS]
    assert PASSES and OTHERS  # both kinds exist in the registry
    for v in meadow.manifest()["variants"]:
        assert v["targets"] == PASSES
        assert v["omitted"] == {t: no_field_pass(meadow.effect, REGISTRY[t]) for t in OTHERS}


def test_every_other_target_gets_one_warning_line_that_says_why(meadow):
    """One warning per target that builds no variant, at the effect's line, on one line: those
    that could run a field name the targets whose pass is generated; GLSL ES 1.00, which never
    could (0 vertex texture units guaranteed), says that instead of "so far"."""
    warnings = [w for w in meadow.warnings if w.severity == "warning"]
    assert len(warnings) == len(OTHERS)
    for target, w in zip(OTHERS, warnings, strict=True):
        assert w.message.startswith(f"target {target} builds no variant of `meadow`: ")
        assert w.span.line == LINE and w.hint is None and "\n" not in w.message
        if REGISTRY[target].limits.vertex_textures == 0:
            assert w.message.endswith(
                "it has a field (`trample`), read by a vertex texture fetch; "
                "GLSL ES 1.00 / WebGL 1 guarantees 0 vertex texture units"
            )
        else:
            assert w.message.endswith(
                f"it has a field (`trample`), whose update pass is generated for "
                f"{', '.join(PASSES)} only so far"
            )


def test_it_builds_and_every_file_and_pass_validates(tmp_path):
    """The build's own validation (glslang and Mesa for GLSL ES 3.00, naga for WGSL) of each
    variant's files and its update pass's files, and the warnings as a user sees them: one
    line per other target, at the effect's line (the source excerpt under each)."""
    from expected import engine_files, field_effect_files

    (tmp_path / "spec").mkdir()
    shutil.copy(MEADOW, tmp_path / "spec")  # short paths: the -v table does not cut them
    env = {**os.environ, "COLUMNS": "200"}
    proc = subprocess.run(
        [sys.executable, "-m", "swaygen", "build", "spec/meadow.sway", "-o", "out", "-v"],
        capture_output=True, text=True, timeout=600, env=env, cwd=tmp_path,
    )  # fmt: skip
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output
    files = field_effect_files(len(PLAYERS))  # each target's files and its pass's
    assert (
        f"built 1 effect(s), {len(PLAYERS)} variant(s), {files + 1 + engine_files()} file(s)"
        in output
    )
    assert f"validation: {files} files, 0 failed" in output
    rows = dict(re.findall(r"^│ out/meadow/(\S+) +│ \w+ +│.*│ (\w+) +│$", output, re.M))
    assert len(rows) == files
    for t in PASSES:
        target = REGISTRY[t]
        names = (
            ["meadow"] if target.scope == "effect" else [f"meadow_discard_p{n}" for n in PLAYERS]
        )
        for name in names:
            for suffix in [o.suffix for o in target.outputs] + [
                f".trample{x}" for x in target.field_pass_outputs.values()
            ]:
                assert rows[f"{name}{suffix}"] == "ok", (name, suffix)
    lines = [s for s in output.splitlines() if ": warning: " in s]
    assert lines == [
        f"spec/meadow.sway:{LINE}:1: warning: {w}"
        for w in (
            f"target {t} builds no variant of `meadow`: {no_field_pass(check_file(MEADOW)[0], REGISTRY[t])}"
            for t in OTHERS
        )
    ]


def test_the_vertex_stage_is_the_same_for_every_number_of_players(meadow, tmp_path):
    """The players axis sizes the pass's sum only: the vertex stage reads the field with one
    fetch, so its cost (the manifest's, counted in the standalone HLSL) is the same for 1, 16
    and 64, and is the CLIs' own count. Its texts differ only in the variant's name and the
    declared sizes of the player arrays, which it does not read (they are the material's
    uniforms the pass takes: WGSL's struct offsets after them move)."""
    from test_cost import reference

    from swaygen.project.costs import attach, hlsl_texts

    attach([meadow])
    costs = [meadow.costs[cv.name]["vertex"] for cv in meadow.variants]
    assert costs[0] == costs[1] == costs[2]
    # two fetches: the noise and the field, and nothing of the players
    assert costs[0]["texture_fetches"] == 2
    counted = reference(hlsl_texts(meadow)[meadow.variants[0].name], "vertex", tmp_path)
    assert (costs[0]["instructions"], costs[0]["transcendentals"], 2) == counted
    assert [v["cost"]["vertex"] for v in meadow.manifest()["variants"]] == costs

    def plain(cv, target: str, key: str) -> str:
        text = cv.files[target][key][1].replace(cv.name, "VARIANT")
        text = re.sub(
            r"(player_position|player_movement)(\[|: array<vec4<f32>, )\d+", r"\1\2N", text
        )
        return re.sub(r"// offset \d+", "// offset", text)

    for target, key in (("glsl300es", "vertex"), ("wgsl", "module")):
        one, *rest = (plain(cv, target, key) for cv in meadow.variants)
        assert all(other == one for other in rest), target
    vert = meadow.variants[0].files["glsl300es"]["vertex"][1]
    assert vert.count("player_position") == 1  # declared, never read


def _trample_rule(players: int):
    """tests/fields/trample.sway's rule on the meadow's window (256 texels over 12.8 m)."""
    text = TRAMPLE.read_text().replace("players: 1, 4", f"players: {players}")
    (eff,) = check_file("trample.sway", text.replace("size 64 extent 3.2", "size 256 extent 12.8"))
    return eff


@pytest.mark.parametrize("players", [1, 16])
def test_the_field_is_tests_fields_trample_rule(players):
    """The meadow's update is tests/fields/trample.sway's (bench/field_scene.py's candidate
    rule, within 4e-15 m: test_fields): over 8 frames of players walking through the window,
    the two passes' NumPy evaluations are the same to the bit. The window is 5 cm texels,
    the bench's blade spacing."""
    (eff,) = check_file(MEADOW)
    (f,) = eff.fields
    assert (f.size, f.extent, f.texel_size, f.focus_text) == (256, 12.8, 0.05, "player_position[0]")
    other = _trample_rule(players)
    nodes = []
    for e in (eff, other):
        v = next(v for v in e.variants() if v.size("players") == players)
        nodes.append(specialize(e, v, pass_node(e.graph, e.fields[0])))
    params = {u.name: np.float64(u.default) for u in eff.uniforms
              if u.kind == "param" and isinstance(u.default, float)}  # fmt: skip
    rng = np.random.default_rng(23)
    spots = rng.uniform(-3, 3, (players, 4)) * [1, 0, 1, 0]
    states = [np.zeros((f.size * f.size, 4)) for _ in nodes]
    prev = None
    dt = 1 / 60
    for k in range(8):
        pos = spots.copy()
        pos[0, :3] = [-1 + 1.5 * k * dt, 0, 0.1]  # player 0 walks +x; the others stand
        vel = np.zeros((players, 4))
        vel[0, 0] = 1.5
        origin = fe.window_origin(f, pos[0, [0, 2]])
        before = fe.first_prev_origin(f, origin) if prev is None else prev
        values = {**params, "dt": dt, "player_position": pos, "player_movement": vel}
        states = [
            fe.step(f, n, s, origin, before, values) for n, s in zip(nodes, states, strict=True)
        ]
        prev = origin
    assert np.array_equal(states[0], states[1])
    assert np.abs(states[0][:, :2]).max() > 0.01  # the walker bent blades


def _vertices(roots: np.ndarray, xi: float = 1.0) -> dict:
    n = len(roots)
    return {
        "world": roots + [0, 0.5 * xi, 0],
        "position": np.tile([0, 0.5 * xi, 0], (n, 1)),
        "normal": np.zeros((n, 3)),
        "color": np.tile([0, 0.25, xi, 0], (n, 1)),  # green = phase, blue = up the blade
        "uv": np.full((n, 2), 0.5),
        "object_origin": roots,
    }


def _displace(node, uniforms: dict, roots: np.ndarray) -> np.ndarray:
    return evaluate(node, uniforms, _vertices(roots))


@pytest.fixture(scope="module")
def vertex_stage():
    (eff,) = check_file(MEADOW)
    v = next(v for v in eff.variants() if v.size("players") == 1)
    node = specialize(eff, v)
    uniforms = {u.name: np.atleast_1d(np.float64(u.default)) for u in eff.uniforms
                if u.kind == "param" and isinstance(u.default, float)}  # fmt: skip
    uniforms |= {"player_position": np.zeros((1, 4)), "player_movement": np.zeros((1, 4))}
    uniforms |= {"dt": np.array([1 / 60]), "trample_origin": np.array([-128.0, -128.0])}
    uniforms["trample"] = TextureData(np.zeros((256, 256, 4)), "nearest", "repeat")
    noise = np.random.default_rng(6).uniform(0, 1, (16, 16, 4))
    uniforms["wind_noise"] = TextureData(noise, "linear", "repeat")
    return eff, node, uniforms


def test_a_gray_noise_texture_is_the_mean_wind(vertex_stage):
    """Unassigned, the noise texture reads gray (0.5 * 2 - 1 = 0): the wind as if the noise
    were off (noise_amount 0), to the bit."""
    eff, node, u = vertex_stage
    gray = TextureData(np.full((4, 4, 4), 0.5), "linear", "repeat")
    assert eff.uniform("wind_noise").sampler.default == "gray"
    roots = np.random.default_rng(1).uniform(-20, 20, (64, 3)) * [1, 0, 1]
    base = {**u, "wind": np.array([0.08, 0, 0.03, 2.0]), "time": np.array([7.3])}
    with_gray = _displace(node, {**base, "wind_noise": gray}, roots)
    off = _displace(node, {**base, "noise_amount": np.array([0.0])}, roots)
    assert np.array_equal(with_gray, off) and np.abs(off).max() > 0.01
    varied = _displace(node, base, roots)  # the random noise: blades differ from the mean
    assert np.abs(varied - off).max() > 0.01


def test_the_noise_travels_along_the_wind_at_gust_speed(vertex_stage):
    """With the gust's oscillation off (w.w = 0) time moves only the noise: a blade 5 m/s x dt
    downwind, dt later, reads what this one reads now (gust_speed 5 m/s, noise_scale 0.125 /m:
    2250 repeats per 3600 s, a whole number, so std's `angle` rounds nothing)."""
    _eff, node, u = vertex_stage
    assert (u["gust_speed"][0], u["noise_scale"][0]) == (5.0, 0.125)
    roots = np.random.default_rng(2).uniform(-10, 10, (64, 3)) * [1, 0, 1]
    wind = {"wind": np.array([0.1, 0, 0, 0.0])}  # along +x
    now = _displace(node, {**u, **wind, "time": np.array([12.0])}, roots)
    later = _displace(node, {**u, **wind, "time": np.array([12.4])}, roots + [5 * 0.4, 0, 0])
    np.testing.assert_allclose(later, now, rtol=0, atol=1e-12)
    still = _displace(node, {**u, **wind, "time": np.array([12.4])}, roots)
    assert np.abs(still - now).max() > 0.01  # the pattern did move


def test_the_wind_is_seamless_where_time_wraps(vertex_stage):
    """The engine wraps `time` at 3600 s (docs/precision.md): each texture coordinate scrolls
    whole repeats per period and the gusts make whole cycles, so t = 3600 draws t = 0, for a
    wind in any direction."""
    _eff, node, u = vertex_stage
    roots = np.random.default_rng(3).uniform(-10, 10, (64, 3)) * [1, 0, 1]
    wind = {"wind": np.array([0.06, 0, -0.08, 2.3])}
    start = _displace(node, {**u, **wind, "time": np.array([0.0])}, roots)
    wrapped = _displace(node, {**u, **wind, "time": np.array([3600.0])}, roots)
    np.testing.assert_allclose(wrapped, start, rtol=0, atol=1e-9)
    assert np.abs(start).max() > 0.01


def test_the_trampled_tip_is_bent_by_bend_blade(vertex_stage):
    """The field's tip offset is the blade's (no wind): bend_blade moves the tip sideways by
    it (0.1 m of a 0.5 m blade: its saturation takes a little) and drops it, keeping the
    length; the root (blue 0) stays put. Two roots read two cells of the field."""
    _eff, node, u = vertex_stage
    state = np.zeros((256, 256, 4))
    state[..., 0] = 0.1  # every texel: tip 0.1 m along +x
    calm = {**u, "wind": np.zeros(4), "time": np.array([1.0])}
    calm["trample"] = TextureData(state, "nearest", "repeat")
    roots = np.array([[0.3, 0, 0.2], [-2.0, 0, 1.0]])
    tip = evaluate(node, calm, _vertices(roots))
    assert np.all((tip[:, 0] > 0.099) & (tip[:, 0] <= 0.1))
    assert np.all(tip[:, 1] < -0.005) and np.all(tip[:, 2] == 0)
    root = evaluate(node, calm, _vertices(roots, xi=0.0))
    assert np.array_equal(root, np.zeros_like(root))


def test_verify_passes_on_every_target_that_builds_it():
    result = CliRunner().invoke(main, ["verify", str(MEADOW)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    rows = len(PLAYERS) * len(PASSES)
    assert f"verify: {rows} target x variant rows, 0 failed" in result.output
