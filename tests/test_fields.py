"""Fields (issue 23, items 2 and 3): the language and its checks, toroidal addressing, the
NumPy evaluation against bench/field_scene.py's rule, the emitted update passes (validated) and
the GLSL ES 3.00 pass executed on Mesa for 300 frames against the NumPy evaluation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from swaygen.compiler import check_file, compile_file
from swaygen.diagnostics import SwayError
from swaygen.ir import field_eval as fe
from swaygen.ir.evaluate import evaluate
from swaygen.ir.field import CELL, PREV, pass_node
from swaygen.ir.specialize import specialize
from swaygen.targets import REGISTRY

TRAMPLE = Path(__file__).parent / "fields" / "trample.sway"
DT = 1 / 60


def _errors(text: str) -> list[str]:
    with pytest.raises(SwayError) as info:
        check_file("t.sway", text)
    return [f"{d.span.line}: {d.message}" for d in info.value.diagnostics]


def _effect(field: str, displace: str = "vec3(0)") -> str:
    return (
        "effect t {\n  input dt: float @delta_time\n  input focus: vec4 @player_position\n"
        f"  {field}\n  displace = {displace}\n}}\n"
    )


COUNTER = (
    "field c: vec2 size 8 extent 4 focus focus { init = vec2(0)  update = prev + vec2(1, dt) }"
)


@pytest.mark.parametrize(
    ("field", "displace", "expected"),
    [
        (COUNTER.replace("size 8", "size 12"), "vec3(0)",
         "4: a field's size is a power of two from 2 to 4096, not 12"),
        (COUNTER.replace("extent 4", "extent dt"), "vec3(0)",
         "4: a field's extent is a positive constant (metres)"),
        (COUNTER.replace("prev + vec2(1, dt)", "prev + world.xz"), "vec3(0)",
         "4: a field's update sees no vertex (it reads `world`)"),
        (COUNTER.replace("prev + vec2(1, dt)", "prev.x"), "vec3(0)",
         "4: a field's update is its new state, a vec2, not a float"),
        (COUNTER.replace("init = vec2(0)", "init = prev"), "vec3(0)",
         "4: a field's init reads `prev`"),
        (COUNTER.replace("focus focus", "focus dt"), "vec3(0)",
         "4: a field's focus is a world position (vec3 or vec4: its xz; or a vec2 xz), not a float"),
        (COUNTER, "vec3(c.x, 0, 0)", "5: `c` is a field; it can only be read with `field_at`"),
        (COUNTER, "vec3(field_at(dt, world).x, 0, 0)",
         "5: the first argument of `field_at` is a field"),
        (COUNTER, "vec3(field_at(c, 1.0).x, 0, 0)",
         "5: `field_at` reads at a world position (vec3, or a vec2 xz), not a float"),
    ],
)  # fmt: skip
def test_errors_at_the_line(field, displace, expected):
    assert _errors(_effect(field, displace)) == [expected]


def test_checked_field():
    (eff,) = check_file(TRAMPLE)
    (f,) = eff.fields
    assert (f.name, f.type.name, f.size, f.extent, f.texel_size) == (
        "trample",
        "vec4",
        64,
        3.2,
        0.05,
    )
    assert f.focus_text == "player_position[0]"
    # its texture and window origin join the uniforms; nothing the pass reads is "unused"
    assert [u.name for u in eff.uniforms][-2:] == ["trample", "trample_origin"]
    assert not [w.message for w in eff.warnings if "never used" in w.message]


def _counter():
    (eff,) = check_file("t.sway", _effect(COUNTER, "vec3(field_at(c, world).x, 0, 0)"))
    (f,) = eff.fields
    node = specialize(eff, eff.variants()[0], pass_node(eff.graph, f))
    return eff, f, node


def test_toroidal_addressing_keeps_each_cell_and_resets_new_ones():
    """The counter field counts the frames each cell has been in the window: after a move of
    (+3, -2) cells, the cells still inside keep counting, the 3 x 8 + 2 x 8 - 3 x 2 = 34 new
    ones start again; the texel of a cell is cell mod 8 whatever the window."""
    eff, f, node = _counter()
    origin = fe.window_origin(f, [0.3, 0.3])  # 8 texels over 4 m: cell 0 is [0, 0.5)
    assert origin.tolist() == [-4.0, -4.0]
    state = np.zeros((64, 2))
    values = {"dt": DT}
    state = fe.step(f, node, state, origin, fe.first_prev_origin(f, origin), values)
    assert state[:, 0].tolist() == [0.0] * 64  # the first frame: every texel takes init
    for _ in range(5):
        state = fe.step(f, node, state, origin, origin, values)
    assert state[:, 0].tolist() == [5.0] * 64
    moved = origin + [3, -2]
    state = fe.step(f, node, state, moved, origin, values)
    texel = fe.texels(8)
    cell = moved + (texel - moved) % 8  # the cell each texel holds now
    kept = ((cell >= origin) & (cell < origin + 8)).all(1)
    assert int((~kept).sum()) == 34
    assert state[kept, 0].tolist() == [6.0] * 30 and state[~kept, 0].tolist() == [0.0] * 34
    # the window's cells are origin .. origin + 7 and each lives in texel cell mod 8
    assert cell.min(0).tolist() == moved.tolist() and cell.max(0).tolist() == (moved + 7).tolist()
    assert ((cell % 8) == texel).all()


def test_field_at_reads_the_cell_and_init_outside():
    eff, f, _node = _counter()
    from swaygen.ir.sampling import TextureData

    state = np.zeros((8, 8, 4))
    state[..., 0] = np.arange(64).reshape(8, 8)  # texel (i, j) holds 8 j + i
    tex = TextureData(state, "nearest", "repeat")
    world = np.array([[0.3, 0, 0.3], [1.1, 0, -0.2], [-1.9, 0, 1.9], [2.0, 0, 0], [-2.1, 0, 0]])
    out = evaluate(
        eff.displacement,
        {"c": tex, "c_origin": np.array([-4.0, -4.0]), "dt": DT, "focus": np.zeros(4)},
        {"world": world},
    )
    # cells (0, 0), (2, -1), (-4, 3), (4, 0: outside), (-5, 0: outside); texel = cell mod 8
    assert out[:, 0].tolist() == [0.0, 8 * 7 + 2, 8 * 3 + 4, 0.0, 0.0]


# ---- bench/field_scene.py's rule ----


def test_numpy_evaluation_matches_the_bench_rule():
    """tests/fields/trample.sway's update, evaluated by the IR at bench/field_scene.py's blade
    roots frame by frame, against its `field()`: the tips drawn (after the same bend_blade)
    agree within 1e-12 m on every path (the rules differ only in how the contact's rate is
    written: w1 + (delta / dt - w1) for a sum over players, delta / dt in the bench)."""
    from bench import field_scene as fs

    (eff,) = check_file(TRAMPLE)
    (f,) = eff.fields
    v = next(v for v in eff.variants() if v.size("players") == 1)
    update = specialize(eff, v, f.update)
    params = {u.name: np.float64(u.default) for u in eff.uniforms if u.kind == "param"
              and isinstance(u.default, float)}  # fmt: skip
    assert abs(params["omega"] - fs.OMEGA) < 1e-7 and params["sigma"] == fs.SIGMA
    params["omega"] = fs.OMEGA  # the default is the bench's figure to 8 digits: use it whole
    worst = {}
    for path in fs.PATHS:
        if path.name not in ("walk", "turn180", "above"):
            continue
        where = fs.roots(path, fs.R + 0.05)[::7]
        t = fs.frames(path)[:121]  # 2 s
        centre, velocity = path.at(t)
        feet = centre - [0, params["body_height"], 0]
        state = np.zeros((len(where), 4))
        out = np.zeros((len(t), len(where), 2))
        for k in range(1, len(t)):
            values = {
                **params, "dt": fs.FRAME, PREV: state, CELL: where,
                "player_position": np.r_[feet[k], 0][None], "player_movement": np.r_[velocity[k], 0][None],
            }  # fmt: skip
            state = evaluate(update, values, {"world": np.zeros((len(where), 3))})
            out[k] = state[:, :2]
        probe = fs.T.probe(
            "bend_blade(player_position.xyz, bend_stiffness, blade_length)", params=fs.C.PARAMS
        )
        side = np.zeros((out.shape[0] * out.shape[1], 4))
        side[:, 0], side[:, 2] = out[..., 0].ravel(), out[..., 1].ravel()
        ours = fs._rows(probe, {"player_position": side}, {}, np.zeros((len(side), 2)))
        theirs = fs.field(fs.Path(path.name, path.height, 2.0), where)
        worst[path.name] = float(np.abs(ours.reshape(theirs.shape) - theirs).max())
        if path.name != "above":
            assert np.abs(theirs).max() > 0.05  # the body did bend these blades
    print("max |IR - bench| tip (m):", worst)
    assert max(worst.values()) < 1e-12


# ---- the emitted passes ----


def test_targets_without_a_pass_build_no_variant_and_say_why():
    from swaygen.targets import REGISTRY

    (ce,) = compile_file(TRAMPLE)
    m = ce.manifest()
    v = m["variants"][0]
    built = [t.name for t in REGISTRY if t.field_pass_outputs is not None]
    assert v["targets"] == built
    later = ("it has a field (`trample`), whose update pass is generated for "
             f"{', '.join(built)} only so far")  # fmt: skip
    # GLSL ES 1.00 never will: the field's read is a vertex texture fetch
    never = ("it has a field (`trample`), read by a vertex texture fetch; GLSL ES 1.00 / "
             "WebGL 1 guarantees 0 vertex texture units")  # fmt: skip
    left = [t.name for t in REGISTRY if t.field_pass_outputs is None]  # registration order
    reasons = {t: never if t == "glsl100" else later for t in left}
    assert v["omitted"] == reasons
    lines = [w.message for w in ce.warnings if "builds no variant" in w.message]
    assert lines == [f"target {t} builds no variant of `trample`: {reasons[t]}"
                     for t in left]  # fmt: skip
    assert {w.span.line for w in ce.warnings if "builds no variant" in w.message} == {7}


def test_manifest_describes_the_field_and_its_passes():
    (ce,) = compile_file(TRAMPLE)
    m = ce.manifest()
    (fm,) = m["fields"]
    assert (fm["size"], fm["extent"], fm["texel_size"], fm["init"]) == (
        [64, 64],
        [3.2, 3.2],
        0.05,
        [0.0] * 4,
    )
    assert (fm["format"], fm["origin_uniform"], fm["focus"]) == (
        {"webgl2": "RGBA32F", "webgpu": "rgba32float", "bytes_per_texel": 16},
        "trample_origin", "player_position[0]",
    )  # fmt: skip
    assert [t["name"] for t in m["textures"]] == ["trample"] and m["textures"][0][
        "field"
    ] == "trample"
    assert fm["sampler"] == m["textures"][0]["sampler"]  # one sampler state, said once each
    assert fm["sampler"]["min_filter"] == fm["sampler"]["mag_filter"] == "nearest"
    p4 = next(v for v in m["variants"] if v["players"] == 4)
    passes = p4["fields"]["trample"]
    assert passes["glsl300es"]["files"] == {
        "vertex": "trample_discard_p4.trample.update.gles300.vert",
        "fragment": "trample_discard_p4.trample.update.gles300.frag",
    }
    assert passes["wgsl"]["entry_points"] == {
        "vertex": "sway_field_vs",
        "fragment": "sway_field_fs",
    }
    names = [(u["name"], u["count"]) for u in passes["wgsl"]["uniforms"]]
    assert names == [
        ("blade_length", 1), ("omega", 1), ("sigma", 1), ("body_radius", 1), ("body_height", 1),
        ("ground", 1), ("dt", 1), ("player_position", 4), ("player_movement", 4),
        ("sway_origin", 1), ("sway_prev_origin", 1),
    ]  # fmt: skip
    # WGSL's uniform layout: seven f32 at 0..24, the arrays at 32 and 96, the origins after
    offsets = [x["offset"] for x in passes["wgsl"]["layout"]["members"]]
    assert offsets == [0, 4, 8, 12, 16, 20, 24, 32, 96, 160, 168]
    assert passes["wgsl"]["layout"]["size"] == 176


def test_every_pass_validates(tmp_path):
    """A build validates the passes as it does the variants' files (glslang and Mesa for GLSL
    ES 3.00, naga for WGSL, glslang + spirv-val for HLSL and each keyword combination of the
    Unity update shaders, Godot's compiler or glslang's translation for Godot, glslang and node
    for the three.js module, which holds both variants' passes): every file of the build but
    the manifest."""
    import subprocess
    import sys

    from expected import field_effect_files

    proc = subprocess.run(
        [sys.executable, "-m", "swaygen", "build", str(TRAMPLE), "-o", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    files = field_effect_files(2)  # each target's files and its pass's, per variant or once
    assert f"validation: {files} files, 0 failed" in proc.stdout + proc.stderr
    assert (tmp_path / "trample" / "trample_discard_p1.trample.update.wgsl").is_file()


def _walk_path(k: int, players: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Player 0 walks +x for 2 s (3 m: the window scrolls), stops for 0.5 s, then walks +z;
    the others (if any) stand at fixed spots in the grass. Feet positions and velocities."""
    t = k * DT
    if t < 2.0:
        p, v = [-1.0 + 1.5 * t, 0, 0.1], [1.5, 0, 0]
    elif t < 2.5:
        p, v = [2.0, 0, 0.1], [0, 0, 0]
    else:
        p, v = [2.0, 0, 0.1 + 1.5 * (t - 2.5)], [0, 0, 1.5]
    pos = np.zeros((players, 4))
    vel = np.zeros((players, 4))
    pos[0, :3], vel[0, :3] = p, v
    for i in range(1, players):
        pos[i, :3] = [0.4 * i - 0.5, 0, -0.3 * i]
    return pos, vel


def _frames(eff, f, players: int, n: int = 300) -> list[dict]:
    params = {u.name: np.float64(u.default) for u in eff.uniforms if u.kind == "param"
              and isinstance(u.default, float)}  # fmt: skip
    frames, prev = [], None
    for k in range(n):
        pos, vel = _walk_path(k, players)
        origin = fe.window_origin(f, pos[0, [0, 2]])
        frames.append({
            **params, "dt": DT, "player_position": pos, "player_movement": vel,
            "sway_origin": origin,
            "sway_prev_origin": fe.first_prev_origin(f, origin) if prev is None else prev,
        })  # fmt: skip
        prev = origin
    return frames


@pytest.mark.parametrize("players", [1, 4])
def test_mesa_runs_the_pass_as_the_numpy_evaluation(players):
    """300 frames of the GLSL ES 3.00 pass on Mesa (RGBA32F ping-pong): every texel of every
    frame within the float32 bound of one NumPy step from the GPU's previous state (the ratio
    is the largest |GPU - NumPy| over its bound). How far a free-running float64 evaluation
    drifts from the GPU's is printed, not checked: a texel at the body's edge may take the
    other branch in one run, and the spring carries the difference (docs/language.md#fields)."""
    from swaygen.execute.field import run_glsl_pass
    from swaygen.targets import REGISTRY
    from swaygen.verify.field import agreement

    (ce,) = compile_file(TRAMPLE, targets=["glsl300es"])
    eff = ce.effect
    (f,) = eff.fields
    cv = next(cv for cv in ce.variants if cv.variant.size("players") == players)
    files = cv.field_files["glsl300es"]["trample"]
    frames = _frames(eff, f, players)
    gpu = run_glsl_pass(files["vertex"][1], files["fragment"][1], f.size, frames)
    node = specialize(eff, cv.variant, pass_node(eff.graph, f))
    a = agreement(f, node, gpu, frames)
    print(f"players {players}: {a}")
    assert REGISTRY["glsl300es"].field_pass_outputs is not None
    assert a.frames == 300 and a.state_max > 1.0  # the body pushed blades
    assert 0 < a.step_max and a.step_ratio <= 1.0


def test_a_wrong_pass_exceeds_the_bound():
    """The comparison can fail: the pass run with dt off by 1 % in the GPU's frames only."""
    from swaygen.execute.field import run_glsl_pass
    from swaygen.verify.field import agreement

    (ce,) = compile_file(TRAMPLE, targets=["glsl300es"])
    eff = ce.effect
    (f,) = eff.fields
    cv = ce.variants[0]
    files = cv.field_files["glsl300es"]["trample"]
    frames = _frames(eff, f, 1, 60)
    gpu = run_glsl_pass(
        files["vertex"][1], files["fragment"][1], f.size, [{**x, "dt": DT * 1.01} for x in frames]
    )
    node = specialize(eff, cv.variant, pass_node(eff.graph, f))
    assert agreement(f, node, gpu, frames).step_ratio > 10


def test_wgpu_runs_the_wgsl_pass_as_the_numpy_evaluation():
    """The same 300 frames through the WGSL pass's update (naga, wgpu on llvmpipe), its
    uniforms bound from the manifest's layout alone: within the same float32 bound."""
    from swaygen.execute.field import run_wgsl_pass
    from swaygen.verify.field import agreement

    (ce,) = compile_file(TRAMPLE, targets=["wgsl"])
    eff = ce.effect
    (f,) = eff.fields
    cv = next(cv for cv in ce.variants if cv.variant.size("players") == 4)
    entry = ce.manifest()["variants"][1]["fields"]["trample"]["wgsl"]
    frames = _frames(eff, f, 4)
    gpu = run_wgsl_pass(
        cv.field_files["wgsl"]["trample"]["module"][1], entry["layout"], f.size, 4, frames
    )  # fmt: skip
    node = specialize(eff, cv.variant, pass_node(eff.graph, f))
    a = agreement(f, node, gpu, frames)
    print(f"wgsl players 4: {a}")
    assert a.frames == 300 and a.state_max > 1.0
    assert 0 < a.step_max and a.step_ratio <= 1.0


def test_verify_runs_the_vertex_read_on_mesa_and_wgpu():
    """`swaygen verify` draws the vertex stage that reads the field (its texture bound as a
    pattern, its origin a random input) on Mesa and wgpu against the IR, within the bound."""
    from swaygen.verify.engine import verify_effect

    (ce,) = compile_file(TRAMPLE, targets=["glsl300es", "wgsl"])
    rows = verify_effect(ce, ["glsl300es", "wgsl"])
    assert [(r.target, r.ok, r.skipped) for r in rows] == [
        ("glsl300es", True, ""), ("wgsl", True, ""),
    ] * 2  # fmt: skip
    assert all(r.vertices >= 512 and 0 < r.ratio <= 1 for r in rows)


COST_KEYS = ("instructions", "transcendentals", "texture_fetches", "uniform_vectors", "varyings")


def test_a_field_variants_cost_is_counted_and_does_not_grow_with_players(tmp_path):
    """The cost of a field variant (the standalone HLSL's stages, reading the field's texture)
    is counted. The vertex stage reads the field once whatever the number of players: the same
    SPIR-V for 1 and 64."""
    from test_cost import reference

    from swaygen.explain import _costs
    from swaygen.project.costs import attach, hlsl_texts

    source = tmp_path / "trample.sway"
    source.write_text(TRAMPLE.read_text().replace("players: 1, 4", "players: 1, 64"))
    (ce,) = compile_file(source)
    attach([ce])
    assert [cv.name for cv in ce.variants] == ["trample_discard_p1", "trample_discard_p64"]
    texts = hlsl_texts(ce)
    one, many = (ce.costs[n]["vertex"] for n in ("trample_discard_p1", "trample_discard_p64"))
    assert one == many
    assert texts["trample_discard_p1"] != texts["trample_discard_p64"]  # the cbuffer's arrays
    # one fetch (field_at), one varying; the pinned counts come from the CLIs (test_cost)
    assert (one["texture_fetches"], one["varyings"]) == (1, 1)
    counted = reference(texts["trample_discard_p1"], "vertex", tmp_path)
    assert (one["instructions"], one["transcendentals"], 1) == counted
    assert ce.manifest()["variants"][1]["cost"]["vertex"] == many
    rows = {r.split()[0]: [int(c) for c in r.split()[1:]] for r in _costs(ce.effect)[3:]}
    assert rows["trample_discard_p64"][:5] == [many[k] for k in COST_KEYS]


def test_only_targets_without_a_pass_build_nothing_and_say_so_in_one_line_each():
    """A build for the targets that build no pass only (a folder holding a field effect, built
    for them): the effect builds nothing, as in a build for every target, one warning line per
    target; no size of its axes would make a pass appear, so it is not the error of variants
    too big."""
    from swaygen.targets.field_pass import no_field_pass

    left = [t.name for t in REGISTRY if t.field_pass_outputs is None]  # GLSL ES 1.00 at least
    (ce,) = compile_file(TRAMPLE, targets=left)
    assert all(cv.files == {} for cv in ce.variants)
    assert [w.message for w in ce.warnings if w.severity == "warning"] == [
        f"target {t} builds no variant of `trample`: {no_field_pass(ce.effect, REGISTRY[t])}"
        for t in left
    ]


def test_the_three_module_holds_each_variants_pass_and_validates_it(tmp_path):
    """three.js runs the field inside its module (targets/three/field_pass.py): each players
    group holds its GLSL ES 3.00 pass without the `#version` line three.js prepends; the module's
    check compiles both stages of each, and a broken one fails at its line of the module."""
    from swaygen import validate_jobs
    from swaygen.targets.three import extract_chunks
    from swaygen.validate.model import ValidationJob

    (ce,) = compile_file(TRAMPLE, targets=["three"])
    (fname, text) = ce.variants[0].files["three"]["module"]
    chunks, problems = extract_chunks(text)
    assert problems == []
    names = sorted(n for n in chunks if n.startswith("field"))
    assert names == [f"field{g}-trample-{s}" for g in (0, 1) for s in ("fragment", "vertex")]
    assert not any("#version" in line for n in names for line in chunks[n][1])
    assert "uniform highp vec4 player_position[4];" in chunks["field1-trample-fragment"][1]
    start, body = chunks["field1-trample-fragment"]
    number = start + next(i for i, line in enumerate(body) if "sqrt(" in line)
    lines = text.splitlines()
    lines[number - 1] = lines[number - 1].replace("sqrt(", "sqrtt(", 1)
    for name, t in (("good", text), ("bad", "\n".join(lines) + "\n")):
        path = tmp_path / name / fname
        path.parent.mkdir()
        path.write_text(t)
        (result,) = validate_jobs([ValidationJob("three", {"module": path}, {}, fname)])
        errors = [(f.line, f.message) for f in result.findings if f.severity == "error"]
        if name == "good":
            assert result.ok, errors
        else:
            assert errors and {ln for ln, _ in errors} == {number}, errors
            assert "sqrtt" in errors[0][1]
