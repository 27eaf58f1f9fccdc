"""The drivers' per-material wind filter (docs/calibration.md, "Wind steps"): which effects get
it (ir/wind_filter.py) and each driver's filter against the law's Python reference,
bench/physics/game_report.wind_filter, on a step of the wind at 60 frames/s for an under-, a
critically and an over-damped material."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from bench.physics.game_report import K_AIR, W0, wind_filter
from swaygen.compiler import compile_file

ROOT = Path(__file__).resolve().parent.parent
FOLIAGE = ROOT / "spec" / "foliage.sway"
H = 1 / 60
STEP = np.array([0.05, 0.0, 0.02])


def _critical(length: float) -> float:
    """The stiffness whose first mode is critically damped in the stepped wind."""
    sigma = 1 + K_AIR * np.sqrt(np.linalg.norm(STEP) / length)
    return float(sigma**2 / W0)


# (stiffness, blade_length): under-, critically and over-damped, and a short stiff blade
MATERIALS = [(1.5, 0.5), (_critical(0.5), 0.5), (0.05, 0.5), (4.0, 0.3)]
FRAMES = 150


def _winds() -> np.ndarray:
    """The engine's wind per frame: calm for 20 frames, a step, a second step back halfway
    before the first has rung out (a history, not one change)."""
    u = np.zeros((FRAMES, 4))
    u[:, 3] = 2.0
    u[20:, :3] = STEP
    u[100:, :3] = STEP * 0.4
    return u


def _want(s: float, length: float) -> np.ndarray:
    u = _winds()
    return wind_filter(u[:, :3], H, s, length)


def _close(got, want) -> None:
    got, want = np.asarray(got, float), np.asarray(want, float)
    assert got.shape == want.shape
    scale = np.abs(want).max()
    assert np.abs(got - want).max() <= 1e-5 * scale, np.abs(got - want).max() / scale


def test_the_law_s_materials_are_under_critically_and_over_damped():
    for (s, length), kind in zip(MATERIALS[:3], (1, 0, -1), strict=True):
        sigma = 1 + K_AIR * np.sqrt(np.linalg.norm(STEP) / length)
        assert np.sign(round(W0 * s - sigma**2, 9)) == kind
    # the reference rises and rings: the under-damped one overshoots the step, the over-damped
    # one does not, and none jumps in one frame
    under, _, over = (_want(*m) for m in MATERIALS[:3])
    assert under[20:100, 0].max() > 1.2 * STEP[0] and over[20:100, 0].max() < STEP[0]
    assert under[20, 0] < 0.2 * STEP[0]


def _effect_ir(tmp_path: Path, text: str):
    path = tmp_path / "e.sway"
    path.write_text(text)
    (ce,) = compile_file(path, targets=["three"])
    return ce


WIND_EFFECT = """import std
effect e {{
  layout thesis
  param stiffness: float = 2 in [0.1, 20]
  input time: float @time
  input wind: vec4 @wind
  variants {{ alpha: discard }}
  let sway = wind_mode(wind, stiffness, time, 0.5, 0.5, 5);
  displace = {displace}
}}
"""


@pytest.mark.parametrize(
    ("displace", "filtered"),
    [
        ("bend_blade(sway, 1, 0.5)", True),
        ("sway * loose", True),
        ("wind(wind, stiffness, time) * loose", False),  # the call's value is dropped
        ("sway * 0", False),  # folded away
    ],
)
def test_an_effect_is_filtered_when_its_displacement_holds_wind_mode(tmp_path, displace, filtered):
    ce = _effect_ir(tmp_path, WIND_EFFECT.format(displace=displace))
    module = next(iter(ce.variants[0].files["three"].values()))[1]
    assert ("export const WIND_FILTER" in module) is filtered
    if filtered:
        want = {
            "wind": "wind",
            "stiffness_param": "stiffness",
            "length_param": None,  # no blade_length param: the default length
            "stiffness": 2.0,
            "length": 0.5,
            "w0": W0,
            "k_air": K_AIR,
        }
        assert f"export const WIND_FILTER = {json.dumps(want)};" in module


def test_the_shipped_effects_that_call_wind_mode_are_filtered():
    for spec, filtered in [("foliage", True), ("meadow", True), ("cloth", False)]:
        for ce in compile_file(ROOT / "spec" / f"{spec}.sway", targets=["three"]):
            module = next(iter(ce.variants[0].files["three"].values()))[1]
            assert ("export const WIND_FILTER" in module) is filtered, spec


FILTER_JS = """
import { pathToFileURL } from "node:url";
import { MeshStandardMaterial } from "three";
const [modulePath, args] = process.argv.slice(2);
const { materials, winds, h, off } = JSON.parse(args);
const mod = await import(pathToFileURL(modulePath).href);
const sways = materials.map(([s, len]) => mod.swayMaterial(new MeshStandardMaterial(),
  s === null ? {} : { uniforms: { stiffness: s, blade_length: len } }));
const driver = mod.createSwayDriver(sways, off ? { windFilter: false } : {});
const out = sways.map(() => []);
winds.forEach((u, k) => {
  driver.setWind(u);
  driver.update(k * h);
  sways.forEach((m, i) => out[i].push(m.uniforms.wind.value.toArray()));
});
process.stdout.write(JSON.stringify(out));
"""


def _three(tmp_path: Path, materials: list, off: bool = False) -> np.ndarray:
    from test_three import run_with_three

    (ce,) = compile_file(FOLIAGE, targets=["three"])
    args = {"materials": materials, "winds": _winds().tolist(), "h": H, "off": off}
    return np.array(run_with_three(tmp_path, ce, FILTER_JS, json.dumps(args)))


def test_the_three_js_driver_filters_each_material_s_wind(tmp_path):
    """createSwayDriver under node: each swayMaterial's wind uniform, frame by frame, is the
    reference's filtered wind at its own stiffness and blade length (a material given neither
    uses foliage's defaults, 1.5 and 0.5 m), w passed through."""
    got = _three(tmp_path, [*MATERIALS, [None, None]])
    for (s, length), have in zip([*MATERIALS, (1.5, 0.5)], got, strict=True):
        _close(have[:, :3], _want(s, length))
        assert np.all(have[:, 3] == 2.0)


def test_the_three_js_driver_s_filter_can_be_turned_off(tmp_path):
    got = _three(tmp_path, MATERIALS[:1], off=True)
    assert np.array_equal(got[0], _winds())


def test_the_manifest_says_which_params_the_filter_reads():
    import jsonschema

    schema = json.loads((ROOT / "src/swaygen/schema/manifest.schema.json").read_text())
    for spec, stiffness in [("foliage", 1.5), ("meadow", 1.0)]:
        (ce,) = compile_file(ROOT / "spec" / f"{spec}.sway", targets=["three", "unity"])
        manifest = ce.manifest()
        jsonschema.validate(manifest, schema)
        assert manifest["wind_filter"] == {
            "wind": "wind",
            "stiffness_param": "stiffness",
            "length_param": "blade_length",
            "stiffness": stiffness,
            "length": 0.5,
            "w0": W0,
            "k_air": K_AIR,
        }
    (ce,) = compile_file(ROOT / "spec" / "cloth.sway", targets=["three"])
    assert "wind_filter" not in ce.manifest()


UNITY_HARNESS = """
using System;
using System.Collections.Generic;
using System.Globalization;
using System.Reflection;
using UnityEngine;
using Swaygen;
using SwaygenStub;

static class FilterRun
{
    static void Message(object target, string name)
    {
        target.GetType().GetMethod(name, BindingFlags.Instance | BindingFlags.Public | BindingFlags.NonPublic).Invoke(target, null);
    }

    static string F(float v) { return v.ToString("R", CultureInfo.InvariantCulture); }

    static string Block(Renderer r)
    {
        MaterialPropertyBlock b = new MaterialPropertyBlock();
        r.GetPropertyBlock(b);
        object o;
        if (!b.values.TryGetValue("_SwayWind", out o))
            return "none";
        Vector4 w = (Vector4)o;
        return F(w.x) + " " + F(w.y) + " " + F(w.z) + " " + F(w.w);
    }

    static void Main()
    {
        // args: h, heading (degrees), then per frame the wind strength; then per renderer
        // "stiffness,length" on its material ("-": not set), "+block" for its own stiffness
        string[] args = Environment.GetCommandLineArgs();
        double h = double.Parse(args[1], CultureInfo.InvariantCulture);
        float heading = float.Parse(args[2], CultureInfo.InvariantCulture);
        string[] strengths = args[3].Split(',');
        List<Renderer> renderers = new List<Renderer>();
        foreach (string spec in args[4].Split(';'))
        {
            string[] p = spec.Split(',');
            Material m = new Material(new Shader(args[5]));
            if (p[0] != "-")
                m.SetFloat("_Stiffness", float.Parse(p[0], CultureInfo.InvariantCulture));
            if (p[1] != "-")
                m.SetFloat("_BladeLength", float.Parse(p[1], CultureInfo.InvariantCulture));
            MeshRenderer r = new GameObject("r").AddComponent<MeshRenderer>();
            r.sharedMaterial = m;
            if (p.Length > 2)
            {
                MaterialPropertyBlock own = new MaterialPropertyBlock();
                own.SetFloat("_Stiffness", float.Parse(p[2], CultureInfo.InvariantCulture));
                r.SetPropertyBlock(own);
            }
            renderers.Add(r);
        }
        SwaygenDriver driver = new GameObject("swaygen").AddComponent<SwaygenDriver>();
        driver.useWindZone = false;
        driver.windHeading = heading;
        driver.windSpeed = 2f;
        driver.filterWind = args[6] == "on";
        Recorder.Playing = true;
        for (int k = 0; k < strengths.Length; k++)
        {
            driver.windStrength = float.Parse(strengths[k], CultureInfo.InvariantCulture);
            Recorder.Now = k * h;
            if (k == 60)
                driver.Refresh();  // mid-ring, as after a spawn: the renderers keep their filter
            Message(driver, k == 0 ? "OnEnable" : "LateUpdate");
            foreach (Renderer r in renderers)
                Console.WriteLine(Block(r));
        }
        Message(driver, "OnDisable");
        Vector4 g = (Vector4)Recorder.Globals["_SwayWind"];
        Console.WriteLine("given back " + (Block(renderers[0]) == F(g.x) + " " + F(g.y) + " " + F(g.z) + " " + F(g.w)));
    }
}
"""


def _unity(tmp_path: Path, shader: str, renderers: list[str], on: bool = True) -> tuple:
    from test_unity_driver import _run_mono

    from swaygen.targets.unity.driver import generate_driver

    (ce,) = compile_file(FOLIAGE, targets=["unity", "urp"])
    # the wind as the driver sets it: heading and strength, the drift off (the stand-in's
    # noise is 0.5)
    winds = _winds()
    strength = np.linalg.norm(winds[:, :3], axis=1)
    heading = float(np.degrees(np.arctan2(STEP[0], STEP[2])))
    args = [f"{H!r}", f"{heading!r}", ",".join(f"{float(x)!r}" for x in strength)]
    args += [";".join(renderers), shader, "on" if on else "off"]
    files = {**generate_driver([ce.manifest()]), "FilterRun.cs": UNITY_HARNESS}
    lines = _run_mono(files, tmp_path, args=args)
    *frames, last = lines
    n = len(renderers)
    got = np.array([[float(x) for x in line.split()] for line in frames]).reshape(FRAMES, n, 4)
    return got.transpose(1, 0, 2), last


def test_the_unity_driver_filters_each_renderer_s_wind(tmp_path):
    """SwaygenDriver under mono on the recording stand-in, in Play mode: each renderer of a
    filtered shader draws, in its property block, the reference's filtered wind at its
    material's stiffness and blade length (unset: foliage's defaults, 1.5 and 0.5 m; a
    renderer's own stiffness in its block wins over its material's), frame by frame, w passed
    through, across a Refresh() mid-ring; the block holds the global's wind again on
    disable."""
    specs = [f"{s!r},{length!r}" for s, length in MATERIALS]
    specs += ["-,-", f"{MATERIALS[0][0]!r},-,4.0"]
    got, last = _unity(tmp_path, "swaygen/urp/foliage", specs)
    want = [*MATERIALS, (1.5, 0.5), (4.0, 0.5)]
    for (s, length), have in zip(want, got, strict=True):
        _close(have[:, :3], _want(s, length))
        assert np.all(have[:, 3] == 2.0)
    assert last == "given back True"


def test_the_unity_driver_s_filter_can_be_turned_off(tmp_path):
    got, _ = _unity(tmp_path, "swaygen/foliage", [f"{MATERIALS[0][0]!r},0.5"], on=False)
    _close(got[0], _winds())


def test_the_unity_driver_filters_only_the_effects_that_hold_wind_mode(tmp_path):
    from swaygen.targets.unity.driver import generate_driver, plan_driver

    manifests = [
        ce.manifest()
        for spec in ("foliage", "cloth")
        for ce in compile_file(ROOT / "spec" / f"{spec}.sway", targets=["unity", "urp"])
    ]
    plan = plan_driver(manifests)
    assert [(f.shader, f.stiffness_property, f.length_property) for f in plan.wind_filters] == [
        ("swaygen/foliage", "_Stiffness", "_BladeLength"),
        ("swaygen/urp/foliage", "_Stiffness", "_BladeLength"),
    ]
    assert plan.wind_law == (W0, K_AIR)
    text = generate_driver(manifests)["SwaygenDriver.cs"]
    assert "swaygen/cloth" in text and "public bool filterWind = true;" in text
    assert '{ "swaygen/cloth", new WindFilterParams' not in text
    (cloth,) = compile_file(ROOT / "spec" / "cloth.sway", targets=["unity", "urp"])
    assert "filterWind" not in generate_driver([cloth.manifest()])["SwaygenDriver.cs"]


GODOT_MAIN = """extends Node3D

const ARGS = %s


func _node(path: String) -> MeshInstance3D:
	var material := ShaderMaterial.new()
	material.shader = load("res://addons/swaygen/" + path)
	var node := MeshInstance3D.new()
	node.mesh = QuadMesh.new()
	node.material_override = material
	add_child(node)
	return node


func _ready() -> void:
	var driver = load("res://addons/swaygen/swaygen_driver.gd").new()
	driver.manual_clock = true
	driver.wind_filter_enabled = ARGS["on"]
	var nodes := []
	for m in ARGS["materials"]:
		var node := _node("foliage/foliage_discard_p1.gdshader")
		if m[0] != null:
			node.set_instance_shader_parameter("stiffness", m[0])
			node.set_instance_shader_parameter("blade_length", m[1])
		driver.filter_wind(node)
		nodes.append(node)
	# grass as a MultiMeshInstance3D, its material on its mesh's surface (no override), at
	# the first material's stiffness and length
	var mesh := QuadMesh.new()
	mesh.material = nodes[0].material_override
	var multimesh := MultiMesh.new()
	multimesh.transform_format = MultiMesh.TRANSFORM_3D
	multimesh.mesh = mesh
	multimesh.instance_count = 4
	var grass := MultiMeshInstance3D.new()
	grass.multimesh = multimesh
	add_child(grass)
	grass.set_instance_shader_parameter("stiffness", ARGS["materials"][0][0])
	grass.set_instance_shader_parameter("blade_length", ARGS["materials"][0][1])
	driver.filter_wind(grass)
	nodes.append(grass)
	# an instance of an effect without the filter, and a foliage one nobody gave the driver
	var cloth := _node("cloth/cloth_discard_s1.gdshader")
	driver.filter_wind(cloth)
	var alone := _node("foliage/foliage_discard_p1.gdshader")
	var frames := []
	for k in range(ARGS["winds"].size()):
		var u: Array = ARGS["winds"][k]
		driver.set_wind(Vector4(u[0], u[1], u[2], u[3]))
		driver.update(k * ARGS["h"])
		var row := []
		for node in nodes:
			var w: Vector4 = node.get_instance_shader_parameter("sway_filtered_wind")
			row.append([w.x, w.y, w.z, w.w])
		frames.append(row)
	var c: Vector4 = cloth.get_instance_shader_parameter("sway_filtered_wind")
	print("@" + JSON.stringify([frames, [c.x, c.y, c.z, c.w], alone.get_instance_shader_parameter("sway_filtered_wind") == null]))
	get_tree().quit(0)
"""


@pytest.fixture(scope="module")
def godot_addon(tmp_path_factory) -> dict[str, bytes]:
    from swaygen.project.build import build
    from swaygen.project.packaging import built_effects, package_files
    from swaygen.targets.godot.package import PACKAGE

    out = tmp_path_factory.mktemp("filtered") / "out"
    build([FOLIAGE, ROOT / "spec" / "cloth.sway"], out, targets=["godot"])
    return package_files(PACKAGE, built_effects(out))


def _godot(addon: dict[str, bytes], materials: list, on: bool = True) -> tuple:
    from test_godot_package import _project, _run

    args = {"materials": materials, "winds": _winds().tolist(), "h": H, "on": on}
    run = _run(_project(addon, GODOT_MAIN % json.dumps(args)))
    assert run.code == 0, run.err
    (got,) = run.json_lines()
    frames, cloth, alone = got
    return np.array(frames).transpose(1, 0, 2), cloth, alone


def test_the_godot_shaders_read_the_instance_s_filtered_wind(godot_addon):
    """A filtered effect's Godot shader declares the per-instance filtered wind beside the
    global and reads whichever the instance has (w < 0, the default: the global); cloth's
    shader, whose motion holds no wind_mode, has neither."""
    foliage = godot_addon["foliage/foliage_discard_p1.gdshader"].decode()
    assert "global uniform vec4 sway_wind;" in foliage
    assert "instance uniform vec4 sway_filtered_wind = vec4(0.0, 0.0, 0.0, -1.0);" in foliage
    choice = "vec4 sway_wind_now = sway_filtered_wind.w < 0.0 ? sway_wind : sway_filtered_wind;"
    assert choice in foliage
    body = foliage[foliage.index(choice) + len(choice) : foliage.index("// sway-include-end")]
    assert "sway_wind_now" in body and "sway_wind." not in body and "sway_wind)" not in body
    cloth = godot_addon["cloth/cloth_discard_s1.gdshader"].decode()
    assert "sway_filtered_wind" not in cloth and "sway_wind_now" not in cloth
    driver = godot_addon["swaygen_driver.gd"].decode()
    want = '\t"foliage": {"stiffness": ["stiffness", 1.5], "length": ["blade_length", 0.5]},\n'
    assert "const WIND_FILTERS := {\n" + want + "}\n" in driver


def test_the_godot_driver_filters_each_instance_s_wind(godot_addon):
    """Swaygen.filter_wind(instance) in the real Godot 4.6: each foliage instance's
    `sway_filtered_wind`, frame by frame, is the reference's filtered wind at its own
    stiffness and blade length (instance uniforms; unset: foliage's defaults, 1.5 and 0.5 m),
    w passed through, a MultiMeshInstance3D's too (its material on its mesh); a cloth instance
    given to it reads the global (w = -1), and an instance not given to it is left alone."""
    got, cloth, alone = _godot(godot_addon, [*[list(m) for m in MATERIALS], [None, None]])
    for (s, length), have in zip([*MATERIALS, (1.5, 0.5), MATERIALS[0]], got, strict=True):
        _close(have[:, :3], _want(s, length))
        assert np.all(have[:, 3] == 2.0)
    assert cloth == [0.0, 0.0, 0.0, -1.0] and alone is True


def test_the_godot_driver_s_filter_can_be_turned_off(godot_addon):
    got, _, _ = _godot(godot_addon, [list(MATERIALS[0])], on=False)
    assert np.all(got == [0.0, 0.0, 0.0, -1.0])  # every instance reads the global


RENDER_READY = """
func _ready() -> void:
	RenderingServer.set_default_clear_color(Color.BLACK)
	var camera := Camera3D.new()
	camera.position = Vector3(0, 0, 1.5)
	add_child(camera)
	add_child(DirectionalLight3D.new())
	var material := ShaderMaterial.new()
	material.shader = load("res://addons/swaygen/foliage/foliage_discard_p1.gdshader")
	var node := _grid(material)
	add_child(node)
	var wind := Vector4(0.3, 0.0, 0.0, 2.0)
	if MODE == "global" or MODE == "calm instance":
		RenderingServer.global_shader_parameter_set("sway_wind", wind)
	if MODE == "instance" or MODE == "instance over global":
		node.set_instance_shader_parameter("sway_filtered_wind", wind)
	if MODE == "instance over global":
		RenderingServer.global_shader_parameter_set("sway_wind", Vector4(-0.3, 0.0, 0.0, 2.0))
	if MODE == "calm instance":  # a filtered wind at rest at calm: no motion, whatever is set
		node.set_instance_shader_parameter("sway_filtered_wind", Vector4(0.0, 0.0, 0.0, 2.0))
	for i in range(4):
		await RenderingServer.frame_post_draw
	var image := get_viewport().get_texture().get_image()
	var lit := 0
	var columns := 0.0
	for y in range(image.get_height()):
		for x in range(image.get_width()):
			if image.get_pixel(x, y).r > 0.05:
				lit += 1
				columns += x
	print("@" + JSON.stringify({"lit": lit, "mean_x": columns / max(lit, 1)}))
	get_tree().quit(0)
"""


def test_godot_draws_the_instance_s_filtered_wind_over_the_global(godot_addon):
    """Rendered by the real Godot 4.6 (a foliage grid, tip everywhere): an instance's own
    `sway_filtered_wind` bends it exactly as the same wind set globally does, and wins over
    another global wind; a filtered wind at rest at calm bends nothing though the global
    blows; nothing set, it reads the global (calm: the grid upright)."""
    from test_godot_package import RENDER_MAIN, _project, _run

    grid = RENDER_MAIN[: RENDER_MAIN.index("\nfunc _ready")]
    seen = {}
    for mode in ("calm", "global", "instance", "instance over global", "calm instance"):
        run = _run(_project(godot_addon, grid % mode + RENDER_READY))
        assert run.code == 0, run.err
        assert not [line for line in run.err if "SHADER ERROR" in line], run.err
        (seen[mode],) = run.json_lines()
    assert seen["calm"]["lit"] > 500, seen
    # bent along +x: 2.7 pixels of the 64 wide viewport at 0.3 m (measured)
    assert seen["global"]["mean_x"] > seen["calm"]["mean_x"] + 2, seen
    assert seen["instance"] == seen["global"] == seen["instance over global"], seen
    assert seen["calm instance"] == seen["calm"], seen
