"""spec/meadow.sway (issue 23 item 6): grass trampled through a field, bent with bend_blade,
in the wind broken up by a scrolling noise texture. It builds and validates where a field's
update pass is generated, says in one warning line per other target why not, its vertex stage
costs the same for 1, 16 and 64 players, and `swaygen verify` passes."""

from __future__ import annotations

import json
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
from swaygen.compiler import check_file, compile_file
from swaygen.ir import field_eval as fe
from swaygen.ir.evaluate import evaluate
from swaygen.ir.field import pass_node
from swaygen.ir.sampling import TextureData
from swaygen.ir.specialize import specialize
from swaygen.targets import REGISTRY
from swaygen.targets.field_pass import no_field_pass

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
    """The build's own validation (glslang and Mesa for GLSL ES 3.00, naga for WGSL, Godot's
    compiler for Godot, or glslang on its translation where Godot cannot run) of each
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
    and 64, and is the CLIs' own count. Its texts differ only in the variant's name: the
    uniforms only the update pass reads (the player arrays, dt and the spring's params) are
    declared by no material stage, and the manifest lists them with stage "field"."""
    from test_cost import reference

    from swaygen.project.costs import attach, hlsl_texts

    attach([meadow])
    costs = [meadow.costs[cv.name]["vertex"] for cv in meadow.variants]
    assert costs[0] == costs[1] == costs[2]
    # three fetches: the noise either side of the blade's place in its scroll, and the field;
    # nothing of the players
    assert costs[0]["texture_fetches"] == 3
    counted = reference(hlsl_texts(meadow)[meadow.variants[0].name], "vertex", tmp_path)
    # The CLI's spirv-opt (another SPIRV-Tools build than the library the manifest's count
    # runs) leaves 2 more instructions of this legalized module: 243 against 241, measured
    # with both on the same glslang output (swaygen.validate.cost.optimise, _optimise_cli).
    # bend_blade's arc and blade_length_at's len at or below the root (issue 24) took it from
    # 214 / 4 transcendentals to 241 / 9; products and sums regrouped, lone reciprocals as
    # divisions, the scroll's vec2 as one vector floor and field_at's texel as one fract
    # (issue 25, against bench/handwritten/meadow_same.hlsl) to 229 / 9 (243 -> 231 by the CLI).
    assert (costs[0]["instructions"], costs[0]["transcendentals"]) == (229, 9)
    assert counted == (231, 9, 3)
    assert [v["cost"]["vertex"] for v in meadow.manifest()["variants"]] == costs

    def plain(cv, target: str, key: str) -> str:
        return cv.files[target][key][1].replace(cv.name, "VARIANT")

    for target, key in (("glsl300es", "vertex"), ("wgsl", "module")):
        one, *rest = (plain(cv, target, key) for cv in meadow.variants)
        assert all(other == one for other in rest), target
    vert = meadow.variants[0].files["glsl300es"]["vertex"][1]
    assert "player_position" not in vert  # read by the pass only: not declared (issue 23)


FIELD_ONLY = ["omega", "sigma", "body_radius", "body_height", "ground", "dt",
              "player_position", "player_movement"]  # fmt: skip


def test_the_material_declares_only_what_its_stages_read(meadow):
    """The manifest lists every uniform, those only the update pass reads with stage "field",
    and each pass's uniforms name them by `source`, with their semantic in the variant's list
    (what a driver feeds them from). WGSL's frame struct is 96 bytes for 1, 16 and 64 players
    (view_projection 64, wind 16, trample_origin 8, time 4, padded to 16): 2144 at 64 players
    while the player arrays were declared, 64 bytes each of them."""
    for v in meadow.manifest()["variants"]:
        field = [u["name"] for u in v["uniforms"] if u["stage"] == "field"]
        assert field == FIELD_ONLY
        by_name = {u["name"]: u for u in v["uniforms"]}
        assert by_name["player_position"]["semantic"] == "player_position"
        assert by_name["player_position"]["count"] == v["players"]
        # every target with pass files of its own (three.js's module holds its passes)
        assert set(v["fields"]["trample"]) == {t for t in PASSES if REGISTRY[t].field_pass_outputs}
        for target in v["fields"]["trample"]:
            sources = {u["source"] for u in v["fields"]["trample"][target]["uniforms"]} - {None}
            assert set(FIELD_ONLY) <= sources <= set(by_name)
        groups = {g["name"]: g for g in v["layout"]["wgsl"]["groups"]}
        assert groups["frame"]["size"] == 96
        members = {f["name"] for g in groups.values() for f in g["fields"]}
        assert not members & set(FIELD_ONLY)
    for cv in meadow.variants:
        text = cv.files["wgsl"]["module"][1]
        assert not any(re.search(rf"\b{name}\b", text) for name in FIELD_ONLY)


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
    2250 repeats per 3600 s, a whole number, rounded to nothing; 64 texels, so 144000 steps of
    a texel per 3600 s: 0.4 s is 16 whole steps)."""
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
    from swaygen.verify.engine import split_runnable

    rows = len(PLAYERS) * len(split_runnable(PASSES)[0])  # three.js runs inside three.js
    assert f"verify: {rows} target x variant rows, 0 failed" in result.output


def test_verify_bounds_every_vertex_of_the_meadow(meadow):
    """Every vertex has a finite bound, so every row checks something (the noise scrolled at a
    large time and bend_blade's k = 1 / sqrt(sqrt(1 + r2^2)) once gave none: 512 of 512), and
    the targets' code is inside it."""
    from swaygen.verify.engine import split_runnable, verify_effect

    rows = verify_effect(meadow, split_runnable(PASSES)[0])
    assert len(rows) == len(PLAYERS) * len(split_runnable(PASSES)[0])
    for row in rows:
        # 2 cases x 256 vertices per program (URP has 7: its passes)
        assert row.vertices % 512 == 0 and row.vertices and not row.unbounded, row
        assert 0 < row.ratio <= 1, (row.variant, row.target, row.worst)


def test_the_summary_counts_no_variant_for_targets_that_build_none(tmp_path):
    """Built for GLSL ES 1.00 alone the meadow writes its manifest only (its 3 variants have no
    target, each says why in `omitted`): the summary says 0 variant(s) built and 3 left out;
    with WGSL too, the 3 are built (3 modules and 3 update passes, and the manifest again:
    its variants now have a target)."""
    (tmp_path / "spec").mkdir()
    shutil.copy(MEADOW, tmp_path / "spec")

    def summary(*targets: str) -> str:
        args = [a for t in targets for a in ("-t", t)]
        r = subprocess.run(
            [sys.executable, "-m", "swaygen", "build", "spec/meadow.sway", "-o", "out",
             "--no-validate", *args],
            capture_output=True, text=True, timeout=300, cwd=tmp_path,
        )  # fmt: skip
        assert r.returncode == 0, r.stdout + r.stderr
        (line,) = [s for s in r.stdout.splitlines() if s.startswith("built ")]
        return re.sub(r" in [0-9.]+ s$", "", line)

    assert summary("glsl100") == (
        "built 1 effect(s), 0 variant(s) (3 left out by every target), 1 file(s) "
        "(1 written, 0 unchanged, 0 removed)"
    )
    manifest = json.loads((tmp_path / "out/meadow/manifest.json").read_text())
    assert [v["targets"] for v in manifest["variants"]] == [[], [], []]
    assert [list(v["omitted"]) for v in manifest["variants"]] == [["glsl100"]] * 3
    assert summary("wgsl", "glsl100") == (
        "built 1 effect(s), 3 variant(s), 7 file(s) (7 written, 0 unchanged, 0 removed)"
    )
