"""A field's Godot update pass (targets/godot/field_pass.py): the addon's pass files and driver
entries; the pass on Mesa (its GLSL ES 3.00 translation, RGBA16F ping-pong) for 300 frames of
tests/fields/trample.sway's walk against the NumPy evaluation of the IR, within the float32
bound widened by the half float's rounding; and the package's own GDScript driver in the real
Godot 4.6 (its web export, Compatibility, headless Chromium: targets/godot/project_run.py),
whose use_hdr_2d SubViewport measures 8 bits there."""

from __future__ import annotations

import base64
import json
from pathlib import Path

import numpy as np
import pytest
from needs import gd_check, run_godot_project

from swaygen.compiler import compile_file
from swaygen.ir import field_eval as fe
from swaygen.ir.field import pass_node
from swaygen.ir.specialize import specialize
from swaygen.project.build import build
from swaygen.project.packaging import built_effects, package_files
from swaygen.targets.godot.field_pass import RELATIVE_ROUNDING, SUBNORMAL_STEP
from swaygen.targets.godot.package import PACKAGE

ROOT = Path(__file__).resolve().parent.parent
TRAMPLE = ROOT / "tests/fields/trample.sway"
DT = 1 / 60
# Godot: the first frame (every texel init), and two in the walk along +x (the window
# scrolled by then); each state comes back through print(), 64 KiB of base64
GODOT_FRAMES = 122
CAPTURED = [0, 1, 119, 120]


def _walk(k: int) -> tuple[list[float], list[float]]:
    """tests/test_fields.py's walk: player 0 walks +x for 2 s, stops 0.5 s, walks +z."""
    t = k * DT
    if t < 2.0:
        return [-1.0 + 1.5 * t, 0.0, 0.1], [1.5, 0.0, 0.0]
    if t < 2.5:
        return [2.0, 0.0, 0.1], [0.0, 0.0, 0.0]
    return [2.0, 0.0, 0.1 + 1.5 * (t - 2.5)], [0.0, 0.0, 1.5]


MAIN = """extends Node3D

const DT := 1.0 / 60.0
const FRAMES := %d
const CAPTURED := %s
const KEY := "trample/trample"
const WALK := %s

var driver: Node
var k := -1


func _ready() -> void:
	driver = load("res://addons/swaygen/swaygen_driver.gd").new()
	driver.manual_clock = true
	add_child(driver)
	var material := ShaderMaterial.new()
	material.shader = load("res://addons/swaygen/trample/trample_discard_p1.gdshader")
	driver.manage(material)


func _process(_delta: float) -> void:
	if k >= 0 and k in CAPTURED:
		var image: Image = driver.field_texture(KEY).get_image()
		var origin: Vector2 = driver.field_origin(KEY)
		print("@" + JSON.stringify({
			"k": k, "format": image.get_format(), "width": image.get_width(),
			"origin": [origin.x, origin.y],
			"data": Marshalls.raw_to_base64(image.get_data()),
		}))
	k += 1
	if k == FRAMES:
		get_tree().quit(0)
		return
	driver.update(k * DT)
	var p: Array = WALK[k][0]
	var m: Array = WALK[k][1]
	var position := Vector3(p[0], p[1], p[2])
	driver.set_players([{"position": position, "movement": Vector3(m[0], m[1], m[2])}])
"""
WALK = [_walk(k) for k in range(GODOT_FRAMES)]


@pytest.fixture(scope="module")
def addon(tmp_path_factory) -> dict[str, bytes]:
    out = tmp_path_factory.mktemp("godot-field") / "out"
    build([TRAMPLE], out, targets=["godot"])
    return package_files(PACKAGE, built_effects(out))


def _project(addon: dict[str, bytes], main: str) -> dict[str, bytes]:
    from swaygen.targets.godot.package import plugin_settings
    from swaygen.targets.godot.project_run import MAIN_SCENE, PROJECT

    settings = plugin_settings(addon["shader_globals.cfg"].decode(), autoload=False)
    files = {f"addons/swaygen/{name}": data for name, data in addon.items()}
    files["project.godot"] = (PROJECT + settings).encode()
    files["main.tscn"] = MAIN_SCENE.encode()
    files["main.gd"] = main.encode()
    return files


def test_the_addon_holds_each_variant_s_pass_and_the_driver_knows_it(addon, tmp_path):
    assert sorted(n for n in addon if n.startswith("trample/")) == [
        "trample/trample.gdshaderinc",
        "trample/trample_discard_p1.gdshader",
        "trample/trample_discard_p1.trample.update.gdshader",
        "trample/trample_discard_p4.gdshader",
        "trample/trample_discard_p4.trample.update.gdshader",
    ]
    text = addon["trample/trample_discard_p4.trample.update.gdshader"].decode()
    assert text.startswith("shader_type canvas_item;\nrender_mode blend_disabled, unshaded;\n")
    assert "uniform vec4 sway_player_position[4];" in text
    driver = addon["swaygen_driver.gd"].decode()
    # 64 texels over 3.2 m: 20 texels a metre; the focus is player 0's position
    assert '"size": 64,\n\t\t"scale": 20.0,\n\t\t"focus": ["player_position", 0],' in driver
    assert '"origin": "sway_trample_origin",\n\t\t"texture": "trample",' in driver
    (tmp_path / "swaygen_driver.gd").write_bytes(addon["swaygen_driver.gd"])
    gd_check([tmp_path / "swaygen_driver.gd"])


def _frames(eff, f, n: int) -> list[dict]:
    """The values the driver passes, as float32 (Godot's Vector3, Vector4 and shader floats):
    the walk's positions and velocities, the step between two clock readings (1/60 on the
    first frame, whose texels all take init), the origins of the float32 focus."""
    params = {u.name: np.float64(u.default) for u in eff.uniforms if u.kind == "param"
              and isinstance(u.default, float)}  # fmt: skip
    out, prev = [], None
    for k in range(n):
        p, m = (np.array(x, np.float32).astype(np.float64) for x in _walk(k))
        origin = fe.window_origin(f, p[[0, 2]])
        dt = DT if k == 0 else k * DT - (k - 1) * DT
        out.append({
            **params, "dt": float(np.float32(dt)), "player_position": np.array([[*p, 1.0]]),
            "player_movement": np.array([[*m, 0.0]]), "sway_origin": origin,
            "sway_prev_origin": fe.first_prev_origin(f, origin) if prev is None else prev,
        })  # fmt: skip
        prev = origin
    return out


def _pass(players: int = 1):
    (ce,) = compile_file(TRAMPLE, targets=["godot"])
    eff = ce.effect
    (f,) = eff.fields
    cv = next(cv for cv in ce.variants if cv.variant.size("players") == players)
    node = specialize(eff, cv.variant, pass_node(eff.graph, f))
    # the pass's uniform names by source name (Godot's: sway_delta_time for dt, ...)
    names = {u.source: u.name for u in cv.field_uniforms["godot"]["trample"] if u.source}
    return eff, f, node, cv.field_files["godot"]["trample"]["module"][1], names


def _half_ratio(f, node, states: dict, frames: list[dict], checked, relative: float) -> float:
    """The largest |state - NumPy step from the previous state| over the float32 bound
    widened by a rounding to `relative` of the value (half float: one unit in the last place,
    and half's smallest subnormal near zero)."""
    from swaygen.verify.field import step_with_bound

    worst = 0.0
    for k in checked:
        want, bound = step_with_bound(f, node, states[k - 1], frames[k])
        widened = bound + relative * (np.abs(want) + bound) + (SUBNORMAL_STEP if relative else 0.0)
        diff = np.abs(states[k] - want)
        with np.errstate(divide="ignore", invalid="ignore"):  # 0 / 0 where exact: taken as 0
            ratio = np.where(diff == 0, 0.0, diff / widened)
        worst = max(worst, float(np.max(ratio)))
    return worst


def test_mesa_runs_the_godot_pass_on_half_floats_as_the_numpy_evaluation():
    """The canvas_item pass, translated line for line to GLSL ES 3.00 (field_pass.as_glsl300es),
    on Mesa for 300 frames into RGBA16F textures (what use_hdr_2d asks Godot for): each frame
    within the float32 bound widened by the half float's rounding, one unit in the last place
    (2^-10 of the value: llvmpipe rounds toward zero, 1.99 x the 2^-11 of rounding to
    nearest). Without the widening it is far over: the rounding to half is what the bound is
    made of."""
    from swaygen.execute.field import run_glsl_pass
    from swaygen.targets.godot.field_pass import as_glsl300es

    eff, f, node, text, names = _pass(players=1)
    assert names["dt"] == "sway_delta_time"
    es = as_glsl300es(text)
    frames = _frames(eff, f, 300)
    declared = [{names.get(k, k): v for k, v in x.items()} for x in frames]
    gpu = run_glsl_pass(es["vertex"], es["fragment"], f.size, declared, dtype="f2")
    states = {-1: np.zeros((f.size * f.size, 4))}
    states.update({k: gpu[k].astype(np.float64) for k in range(300)})
    assert np.array_equal(gpu.astype(np.float16).astype(np.float32), gpu)  # half floats
    assert np.abs(gpu[119]).max() > 0.1 and gpu.min() < -0.1  # pushed, and signed
    ratio = _half_ratio(f, node, states, frames, range(300), RELATIVE_ROUNDING)
    print(f"Mesa RGBA16F, 300 frames: largest error / bound {ratio:.3f}")
    assert 0 < ratio <= 1.0
    assert _half_ratio(f, node, states, frames, range(300), 0.0) > 10


def test_godot_s_web_export_keeps_the_hdr_viewport_at_8_bits(addon):
    """The package's driver in the real Godot 4.6 (web export, Compatibility, WebGL 2): it
    creates the viewports, passes the origins (checked through field_origin: exact) and runs
    the pass without an engine error; but this build stores the use_hdr_2d SubViewport at 8
    bits: every state comes back a multiple of 1/255 in [0, 1] (the pass's own output,
    negative tip offsets included, is clamped), so the field cannot run in it
    (docs/godot.md#fields). Reported as a measured fact: it fails when a Godot stores more."""
    run = run_godot_project(
        _project(addon, MAIN % (GODOT_FRAMES, json.dumps(CAPTURED), json.dumps(WALK)))
    )
    assert run.code == 0, run.err
    # every engine message but the one every run of our own pack prints (no editor ran)
    errors = [e for e in run.err if "ERROR" in e and "global script cache" not in e]
    assert not errors, run.err
    got = {x["k"]: x for x in run.json_lines()}
    assert sorted(got) == CAPTURED
    eff, f, node, _text, _names = _pass(players=1)
    frames = _frames(eff, f, GODOT_FRAMES)
    for k, x in got.items():
        assert x["origin"] == list(frames[k]["sway_origin"]), k
        # Image.FORMAT_RGBAF: the texture says 32-bit floats, its values say 8 bits
        assert x["format"] == 11 and x["width"] == f.size
        raw = np.frombuffer(base64.b64decode(x["data"]), np.float32).astype(np.float64)
        eighths = raw * 255
        assert np.abs(eighths - np.round(eighths)).max() < 1e-4, k
        assert raw.min() >= 0.0 and raw.max() <= 1.0
    assert np.abs(np.frombuffer(base64.b64decode(got[0]["data"]), np.float32)).max() == 0
    assert np.frombuffer(base64.b64decode(got[120]["data"]), np.float32).max() > 0.05


def test_the_fallback_checks_the_pass_s_translation_and_finds_a_broken_one(tmp_path):
    """Where Godot cannot run, glslang checks the canvas_item pass's translation (its
    fragment() alone, with FRAGCOORD and COLOR declared): the pass compiles, and the same pass
    with COLOR given a vec3 fails at its line (Godot itself: "Invalid arguments to operator
    '=': 'vec4, vec3'", checked by the build's real check)."""
    from swaygen.targets.godot.validators import translate
    from swaygen.validate.glslang import GlslUnit, compile_glsl

    *_, text, _names = _pass(players=4)
    broken = text.replace("    COLOR = sway_update(", "    COLOR = vec3(1.0); //")
    line = next(i for i, s in enumerate(broken.split("\n"), 1) if "COLOR = vec3" in s)
    units = [GlslUnit("fragment", translate(t), tmp_path / n) for t, n in
             ((text, "good.gdshader"), (broken, "broken.gdshader"))]  # fmt: skip
    good, bad = compile_glsl(units, tmp_path / "glslang")
    assert good.ok, good
    assert not bad.ok and line in {f.line for f in bad.findings}, bad
