"""The Godot addon (`swaygen package godot`): its files, its GDScript through gdtoolkit, and in
the real Godot 4.6 (the web export, our own main pack: targets/godot/project_run.py) the driver
over tests/drivers/frames.json, the .gdshaderinc in a user's shader, and a material nobody
drives bending nothing at the origin."""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pytest
from needs import gd_check, gdtoolkit, run_godot_project, unavailable

from swaygen.project.build import build
from swaygen.project.packaging import built_effects, package_files, write_package
from swaygen.targets.godot.package import PACKAGE
from swaygen.validate.model import ValidatorUnavailable

ROOT = Path(__file__).resolve().parent.parent
FRAMES = json.loads((ROOT / "tests/drivers/frames.json").read_text())

TABLE_EFFECT = ROOT / "tests/drivers/table.sway"  # the table's effect, every driver's: 1 or 4
# players (the variant swap's two), 2 shots


SPECS = ["thesis/touch.sway", "foliage.sway", "cloth.sway"]


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("godot")
    out = folder / "out"
    sources = [TABLE_EFFECT, *(ROOT / "spec" / n for n in SPECS)]
    build(sources, out, targets=["godot"])
    return out


@pytest.fixture(scope="module")
def addon(built) -> dict[str, bytes]:
    return package_files(PACKAGE, built_effects(built))


@pytest.fixture(scope="module")
def table_addon(built) -> dict[str, bytes]:
    """The addon of the table's effect alone: 4 player slots, 2 shot slots."""
    return package_files(PACKAGE, [e for e in built_effects(built) if e.name == "table"])


def test_the_addon_s_files(addon):
    assert sorted(addon) == [
        "cloth/cloth.gdshaderinc",
        *[f"cloth/cloth_{a}_s{n}.gdshader" for a in ("blend", "discard") for n in (1, 2, 4, 8)],
        "foliage/foliage.gdshaderinc",
        *[
            f"foliage/foliage_{a}_p{n}.gdshader"
            for a in ("blend", "discard")
            for n in (1, 16, 4, 8)
        ],
        "plugin.cfg",
        "plugin.gd",
        "shader_globals.cfg",
        "swaygen_driver.gd",
        "table/table.gdshaderinc",
        "table/table_discard_p1_s2.gdshader",
        "table/table_discard_p4_s2.gdshader",
        "touch/touch.gdshaderinc",
        *[f"touch/touch_{a}_p{n}.gdshader" for a in ("blend", "discard") for n in (1, 2, 4, 8)],
    ]
    assert 'script="plugin.gd"' in addon["plugin.cfg"].decode()
    globals_ = addon["shader_globals.cfg"].decode()
    # foliage's 16 players, cloth's 8 shots, one wind, one time; far away until set
    assert globals_.count('"type": "vec4"') == 16 + 16 + 8 + 8 + 1
    assert 'sway_time={\n"type": "float",\n"value": 0.0\n}' in globals_
    assert (
        'sway_player_position_15={\n"type": "vec4",\n"value": Vector4(1000000.0, 1000000.0, 1000000.0, 0.0)\n}'
        in globals_
    )
    assert (
        'sway_shot_position_1={\n"type": "vec4",\n"value": Vector4(1000000.0, 1000000.0, 1000000.0, -10000.0)\n}'
        in globals_
    )
    assert (
        'sway_shot_vector_0={\n"type": "vec4",\n"value": Vector4(0.0, 1.0, 0.0, 0.0)\n}' in globals_
    )
    assert 'sway_wind={\n"type": "vec4",\n"value": Vector4(0.0, 0.0, 0.0, 0.0)\n}' in globals_


def test_the_addon_is_deterministic_and_written_where_godot_looks(built, addon, tmp_path):
    assert package_files(PACKAGE, built_effects(built)) == addon
    change = write_package(PACKAGE, built_effects(built), tmp_path)
    assert change.folder == tmp_path / "addons/swaygen"
    assert (tmp_path / "addons/swaygen/plugin.cfg").read_bytes() == addon["plugin.cfg"]


def test_the_include_chooses_a_variant_by_define(addon):
    text = addon["touch/touch.gdshaderinc"].decode()
    assert "#ifndef SWAYGEN_TOUCH_PLAYERS\n#define SWAYGEN_TOUCH_PLAYERS 1\n#endif" in text
    assert [line for line in text.splitlines() if line.startswith(("#if ", "#elif "))] == [
        f"#{'if' if n == 1 else 'elif'} SWAYGEN_TOUCH_PLAYERS == {n}" for n in (1, 2, 4, 8)
    ]
    assert text.count("vec3 sway_displacement(") == 4


def test_every_gd_file_parses_and_lints_clean(addon, tmp_path):
    scripts = [name for name in addon if name.endswith(".gd")]
    assert scripts == ["plugin.gd", "swaygen_driver.gd"]
    for name in scripts:
        (tmp_path / name).write_bytes(addon[name])
    paths = [tmp_path / name for name in scripts]
    gd_check(paths)
    linted = subprocess.run([gdtoolkit("gdlint"), *map(str, paths)], capture_output=True, text=True)
    assert "Success: no problems found" in linted.stdout + linted.stderr


# ---- in the real Godot 4.6 ----------------------------------------------------------------


def _project(addon: dict[str, bytes], main: str) -> dict[str, bytes]:
    """A project holding the addon, its [shader_globals] as the enabled plugin leaves them in
    project.godot (no autoload: nothing drives the shaders unless `main` does), and a main
    scene running `main`."""
    from swaygen.targets.godot.package import plugin_settings
    from swaygen.targets.godot.project_run import MAIN_SCENE, PROJECT

    settings = plugin_settings(addon["shader_globals.cfg"].decode(), autoload=False)
    files = {f"addons/swaygen/{name}": data for name, data in addon.items()}
    files["project.godot"] = (PROJECT + settings).encode()
    files["main.tscn"] = MAIN_SCENE.encode()
    files["main.gd"] = main.encode()
    return files


def _run(files: dict[str, bytes]):
    return run_godot_project(files)


TABLE_MAIN = """extends Node3D

const FRAMES = %s


func _ready() -> void:
	var driver = load("res://addons/swaygen/swaygen_driver.gd").new()
	driver.manual_clock = true
	for frame in FRAMES:
		for op in frame["ops"]:
			match op[0]:
				"update":
					driver.update(op[1])
				"set_wind":
					driver.set_wind(Vector4(op[1][0], op[1][1], op[1][2], op[1][3]))
				"set_players":
					var players := []
					for p in op[1]:
						players.append({
							"position": Vector3(p["position"][0], p["position"][1], p["position"][2]),
							"movement": Vector3(p["movement"][0], p["movement"][1], p["movement"][2]),
						})
					driver.set_players(players)
				"add_shot":
					driver.add_shot(Vector3(op[1][0], op[1][1], op[1][2]),
						Vector3(op[2][0], op[2][1], op[2][2]), op[3])
		var got := {"shader_time": driver.shader_time()}
		for semantic in driver.INPUTS:
			var slots := []
			for name in driver.INPUTS[semantic]:
				var v = driver.values[name]
				slots.append(v if v is float else [v.x, v.y, v.z, v.w])
			got[semantic] = slots[0] if semantic in ["time", "wind"] else slots
		print("@" + JSON.stringify(got))
	get_tree().quit(0)
"""


def test_the_gdscript_driver_gives_the_shared_table_s_uniforms_in_godot(table_addon):
    """Every column of tests/drivers/frames.json, `time` included: the shaders read the global
    `sway_time`, not Godot's TIME. The values are those the driver passed to
    RenderingServer.global_shader_parameter_set (Godot reads globals back in the editor only;
    test_the_autoload_s_clock_is_what_the_shaders_read checks one arrives)."""
    frames = [{"ops": f["ops"]} for f in FRAMES["frames"]]
    run = _run(_project(table_addon, TABLE_MAIN % json.dumps(frames)))
    assert run.code == 0, run.err
    got = run.json_lines()
    assert len(got) == len(FRAMES["frames"])
    for frame, values in zip(FRAMES["frames"], got, strict=True):
        expect = frame["expect"]
        assert values["shader_time"] == expect["time"], frame["say"]
        assert sorted(values) == sorted(["shader_time", *expect]), frame["say"]
        for semantic in expect:
            # exact: every figure of the table is a float32 (Godot's float and Vector4)
            assert values[semantic] == expect[semantic], (frame["say"], semantic)


RENDER_MAIN = """extends Node3D

const MODE := "%s"


func _grid(material: Material) -> MeshInstance3D:
	var plane := PlaneMesh.new()
	plane.size = Vector2(1, 1)
	plane.subdivide_width = 16
	plane.subdivide_depth = 16
	# above the pivot, facing the camera (world y = -local z): foliage reads each blade's length
	# from its height above the pivot over blue (blade_length_at), so a tip needs a height
	plane.center_offset = Vector3(0, 0, -0.5)
	var tool := SurfaceTool.new()
	tool.create_from(plane, 0)
	var arrays := tool.commit_to_arrays()
	var colors := PackedColorArray()
	colors.resize(arrays[Mesh.ARRAY_VERTEX].size())
	# foliage (crysis layout): no edge flutter, no phase, bending as a blade's tip everywhere;
	# touch (thesis layout): loose everywhere, flutter mask on
	colors.fill(Color(0, 0, 1, 1) if MODE != "include" else Color(1, 1, 0, 1))
	arrays[Mesh.ARRAY_COLOR] = colors
	var mesh := ArrayMesh.new()
	mesh.add_surface_from_arrays(Mesh.PRIMITIVE_TRIANGLES, arrays)
	var node := MeshInstance3D.new()
	node.mesh = mesh
	node.material_override = material
	node.rotation_degrees = Vector3(90, 0, 0)  # facing the camera
	return node


func _ready() -> void:
	RenderingServer.set_default_clear_color(Color.BLACK)
	var camera := Camera3D.new()
	camera.position = Vector3(0, 0, 1.5)
	add_child(camera)
	var light := DirectionalLight3D.new()  # shines along -z, onto the grid's face
	add_child(light)
	var material := ShaderMaterial.new()
	if MODE == "plain":
		var shader := Shader.new()
		shader.code = "shader_type spatial;\\nrender_mode unshaded, cull_disabled;\\n"
		shader.code += "void fragment() { ALBEDO = vec3(1.0); }\\n"
		material.shader = shader
	elif MODE == "include":
		var shader := Shader.new()
		shader.code = "shader_type spatial;\\nrender_mode unshaded, cull_disabled;\\n"
		shader.code += "#define SWAYGEN_TOUCH_PLAYERS 4\\n"
		shader.code += "#include \\"res://addons/swaygen/touch/touch.gdshaderinc\\"\\n"
		shader.code += "void vertex() {\\n"
		shader.code += "  vec3 world = (MODEL_MATRIX * vec4(VERTEX, 1.0)).xyz;\\n"
		shader.code += "  VERTEX += inverse(mat3(MODEL_MATRIX)) * "
		shader.code += "sway_displacement(world, VERTEX, NORMAL, COLOR, UV);\\n}\\n"
		shader.code += "void fragment() { ALBEDO = vec3(1.0); }\\n"
		material.shader = shader
	else:
		material.shader = load("res://addons/swaygen/foliage/foliage_discard_p4.gdshader")
	if MODE == "trampled":
		# what an unset slot was before: a player standing at the origin (the control: the
		# render can differ)
		RenderingServer.global_shader_parameter_set("sway_player_position_0", Vector4(0, 0, 0, 1))
	if MODE == "include":
		RenderingServer.global_shader_parameter_set("sway_player_position_0", Vector4(0, 0, 0, 1))
		RenderingServer.global_shader_parameter_set("sway_player_movement_0", Vector4(3, 0, 0, 0))
	add_child(_grid(material))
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
	print("@" + JSON.stringify({"lit": lit, "mean_x": columns / max(lit, 1), "w": image.get_width()}))
	get_tree().quit(0)
"""


def test_a_material_nobody_drives_bends_nothing_at_the_origin(addon):
    """A grid at the origin with the foliage shader and no driver (the globals at the values the
    plugin puts in project.godot: players far away) covers the same pixels as an unbent one;
    with a player standing at the origin (what an unset slot used to be) it does not."""
    silhouettes = {}
    for mode in ("plain", "undriven", "trampled", "no project globals"):
        files = _project(addon, RENDER_MAIN % mode.replace("no project globals", "undriven"))
        if mode == "no project globals":  # the plugin never enabled: the globals do not exist
            files["project.godot"] = files["project.godot"].split(b"\n[shader_globals]")[0]
        run = _run(files)
        assert run.code == 0, run.err
        assert not [line for line in run.err if "SHADER ERROR" in line], run.err
        (silhouettes[mode],) = run.json_lines()
    assert 500 < silhouettes["plain"]["lit"] < 2000, silhouettes  # the grid on black
    assert silhouettes["undriven"] == silhouettes["plain"]
    assert silhouettes["trampled"]["lit"] > silhouettes["plain"]["lit"] + 100  # blades lean out
    # Without the project's globals Godot reads no usable value (a shader-side default on a
    # global uniform is accepted and ignored, measured): the plugin's settings are needed.
    assert silhouettes["no project globals"] != silhouettes["plain"]


def test_the_include_compiles_in_a_user_shader_in_godot(addon):
    run = _run(_project(addon, RENDER_MAIN % "include"))
    assert run.code == 0, run.err
    assert not [line for line in run.err if "SHADER ERROR" in line or "compilation" in line], (
        run.err
    )
    (lit,) = run.json_lines()
    assert 500 < lit["lit"] < 2000


def test_the_vertex_values_effect_compiles_in_godot(tmp_path):
    """object_origin (NODE_POSITION_WORLD), world_normal, uv1 and the model matrix, on the
    model-space path (no world_vertex_coords: it reads the mesh normal), through Godot 4.6's own
    compiler; test_vertex_values runs the same code on Mesa."""
    from test_vertex_values import SPEC

    from swaygen.compiler import compile_file
    from swaygen.targets.godot import engine

    (tmp_path / "pivot.sway").write_text(SPEC)
    (ce,) = compile_file(tmp_path / "pivot.sway", targets=["godot"])
    texts = [cv.files["godot"]["module"][1] for cv in ce.variants]
    assert all("NODE_POSITION_WORLD" in t and "world_vertex_coords" not in t for t in texts)
    try:
        located = engine.locate()
    except ValidatorUnavailable as exc:
        unavailable("the real Godot check", str(exc))
    with engine.GodotEngine(*located) as godot:
        assert [godot.check(t) for t in texts] == [[] for _ in texts]


SWAP_MAIN = """extends Node3D


func _ready() -> void:
	var driver = load("res://addons/swaygen/swaygen_driver.gd").new()
	driver.manual_clock = true
	var material := ShaderMaterial.new()
	material.shader = load("res://addons/swaygen/table/table_discard_p1_s2.gdshader")
	driver.manage(material)
	var seen := [material.shader.resource_path.get_file()]
	var one := {"position": Vector3.ZERO, "movement": Vector3.ZERO}
	for players in [[one, one, one], [one, one, one, one, one], [], [one]]:
		driver.set_players(players)
		seen.append(material.shader.resource_path.get_file())
	print("@" + JSON.stringify(seen))
	get_tree().quit(0)
"""


def test_the_driver_swaps_a_material_s_variant_by_the_player_count(table_addon):
    run = _run(_project(table_addon, SWAP_MAIN))
    assert run.code == 0, run.err
    assert run.json_lines() == [
        [
            "table_discard_p1_s2.gdshader",  # as given
            "table_discard_p4_s2.gdshader",  # 3 players: the smallest that holds them
            "table_discard_p4_s2.gdshader",  # 5: the largest (extra players left out)
            "table_discard_p1_s2.gdshader",  # none
            "table_discard_p1_s2.gdshader",
        ]
    ]


CLOCK_MAIN = """extends Node3D

var material := ShaderMaterial.new()
var offset := 0.0


func _process(_delta: float) -> void:
	# The autoload Swaygen has processed this frame already (autoloads come first).
	material.set_shader_parameter("lo", Swaygen.shader_time() + offset - 0.0005)
	material.set_shader_parameter("hi", Swaygen.shader_time() + offset + 0.0005)


func _ready() -> void:
	RenderingServer.set_default_clear_color(Color.BLACK)
	var shader := Shader.new()
	shader.code = "shader_type spatial;\\nrender_mode unshaded, cull_disabled;\\n"
	shader.code += "global uniform float sway_time;\\nuniform float lo;\\nuniform float hi;\\n"
	shader.code += "void fragment() { ALBEDO = sway_time > lo && sway_time < hi ? "
	shader.code += "vec3(1, 0, 0) : vec3(0, 0, 1); }\\n"
	material.shader = shader
	var camera := Camera3D.new()
	camera.position = Vector3(0, 0, 1)
	add_child(camera)
	var quad := MeshInstance3D.new()
	quad.mesh = QuadMesh.new()
	quad.mesh.size = Vector2(4, 4)
	quad.material_override = material
	add_child(quad)
	var seen := []
	for shift in [0.0, 0.05, 0.0]:
		offset = shift
		for i in range(20):
			await RenderingServer.frame_post_draw
		var pixel := get_viewport().get_texture().get_image().get_pixel(32, 32)
		seen.append([Swaygen.shader_time() > 0.1, pixel.r > 0.5, pixel.b > 0.5])
	print("@" + JSON.stringify(seen))
	get_tree().quit(0)
"""


def test_the_autoload_s_clock_is_what_the_shaders_read(table_addon):
    """A quad red where the shader's `sway_time` lies within 0.5 ms of Swaygen.shader_time()
    (blue elsewhere), after 20 frames of the autoload's own clock; 50 ms off, it is blue (the
    comparison can fail). With Godot's TIME in place of sway_time it was blue: TIME led the
    autoload's summed steps by about 0.3 s (measured, read back through an 8-bit colour),
    which is why the shaders do not read TIME."""
    from swaygen.targets.godot.package import plugin_settings
    from swaygen.targets.godot.project_run import PROJECT

    files = _project(table_addon, CLOCK_MAIN)
    settings = plugin_settings(table_addon["shader_globals.cfg"].decode(), autoload=True)
    files["project.godot"] = (PROJECT + settings).encode()
    run = _run(files)
    assert run.code == 0, run.err
    assert run.json_lines() == [[[True, True, False], [True, False, True], [True, True, False]]]


def _include_snippet(text: str) -> str:
    """The code lines of an include's header (`//   ...`, continued by `//       ...`)."""
    lines: list[str] = []
    for line in text.split("\n"):
        if not line.startswith("//"):
            break
        if line.startswith("//       "):
            lines[-1] += " " + line[9:]
        elif line.startswith("//   "):
            lines.append(line[5:])
    return "".join(f"{line}\n" for line in lines)


INCLUDES_MAIN = """extends Node3D

const INCLUDES = %s


func _ready() -> void:
	var camera := Camera3D.new()
	camera.position = Vector3(0, 0, 2)
	add_child(camera)
	for path in INCLUDES:
		var shader := Shader.new()
		shader.code = "shader_type spatial;\\n#include \\"" + path + "\\"\\n"
		shader.code += "void vertex() {\\n" + INCLUDES[path] + "}\\n"
		shader.code += "void fragment() { NORMAL_MAP = vec3(0.5, 0.5, 1.0); }\\n"
		var material := ShaderMaterial.new()
		material.shader = shader
		var node := MeshInstance3D.new()
		node.mesh = QuadMesh.new()
		node.material_override = material
		add_child(node)
	for i in range(3):
		await RenderingServer.frame_post_draw
	print("@" + JSON.stringify(INCLUDES.size()))
	get_tree().quit(0)
"""


def test_every_effect_s_include_compiles_in_godot(addon):
    """Each .gdshaderinc (its default sizes) #included in a shader of its own, drawn, with the
    vertex() its header shows (cloth's: the displaced normal and the tangent frame after it,
    for the normal map the fragment() writes)."""
    includes = {
        f"res://addons/swaygen/{n}": _include_snippet(addon[n].decode())
        for n in sorted(addon)
        if n.endswith(".gdshaderinc")
    }
    assert len(includes) == 4
    assert (
        "sway_tangent_frame(NORMAL, TANGENT, BINORMAL);"
        in includes["res://addons/swaygen/cloth/cloth.gdshaderinc"]
    )
    run = _run(_project(addon, INCLUDES_MAIN % json.dumps(includes)))
    assert run.code == 0, run.err
    assert not [e for e in run.err if "SHADER ERROR" in e or "compilation" in e.lower()], run.err
    assert run.json_lines() == [4]


SURFACE_MAIN = """extends Node3D

const NAMES := ["normal_map", "normal_scale", "roughness", "metallic", "backlight"]


func _texture(color: Color) -> ImageTexture:
	var image := Image.create(4, 4, false, Image.FORMAT_RGB8)
	image.fill(color)
	return ImageTexture.create_from_image(image)


func _brightness() -> float:
	for i in range(3):
		await RenderingServer.frame_post_draw
	var image := get_viewport().get_texture().get_image()
	var total := 0.0
	for y in range(image.get_height()):
		for x in range(image.get_width()):
			var c := image.get_pixel(x, y)
			total += c.r + c.g + c.b
	return snappedf(total, 0.01)


func _ready() -> void:
	var shader: Shader = load("res://addons/swaygen/foliage/foliage_discard_p1.gdshader")
	var uniforms := {}
	for u in shader.get_shader_uniform_list():
		if u["name"] in NAMES:
			var value = RenderingServer.shader_get_parameter_default(shader.get_rid(), u["name"])
			uniforms[u["name"]] = [type_string(u["type"]), u["hint"], u["hint_string"], str(value)]
	print("@" + JSON.stringify(uniforms))
	var material := ShaderMaterial.new()
	material.shader = shader
	var quad := MeshInstance3D.new()
	quad.mesh = QuadMesh.new()
	quad.material_override = material
	add_child(quad)
	var camera := Camera3D.new()
	camera.position = Vector3(0, 0, 1.5)
	add_child(camera)
	var light := DirectionalLight3D.new()
	light.rotation_degrees = Vector3(0, 60, 0)  # 60 degrees off the quad's normal, in front
	light.light_energy = 0.25  # no pixel saturates
	add_child(light)
	var seen := {}
	seen["front"] = await _brightness()
	material.set_shader_parameter("normal_map", _texture(Color(0.5, 0.5, 1.0)))
	seen["front, flat map"] = await _brightness()
	material.set_shader_parameter("normal_map", _texture(Color(0.9, 0.5, 1.0)))
	seen["front, tilted map"] = await _brightness()
	material.set_shader_parameter("normal_map", null)
	light.rotation_degrees = Vector3(0, 180, 0)  # behind the quad
	seen["behind"] = await _brightness()
	material.set_shader_parameter("backlight", Color(1, 1, 1))
	seen["behind, backlight"] = await _brightness()
	print("@" + JSON.stringify(seen))
	get_tree().quit(0)
"""


def test_the_surface_options_light_as_godot_s_own_in_godot(addon):
    """The fragment stage's options, in Godot 4.6 itself: named and hinted as StandardMaterial3D's
    (an inspector shows a texture slot and sliders), with their defaults; a flat normal map
    draws what no normal map draws (an unset one is flat), a tilted one changes the shading;
    backlight lets a light behind the leaf through."""
    run = _run(_project(addon, SURFACE_MAIN))
    assert run.code == 0, run.err
    assert not [e for e in run.err if "SHADER ERROR" in e or "compilation" in e.lower()], run.err
    uniforms, seen = run.json_lines()
    step = "0.0010000000475"  # Godot's default slider step, as a float32
    assert uniforms == {
        "normal_map": ["Object", 17, "Texture2D", "<null>"],  # PROPERTY_HINT_RESOURCE_TYPE
        "normal_scale": ["float", 1, f"-16.0,16.0,{step}", "1.0"],  # PROPERTY_HINT_RANGE
        "roughness": ["float", 1, f"0.0,1.0,{step}", "0.80000001192093"],
        "metallic": ["float", 1, f"0.0,1.0,{step}", "0.0"],
        "backlight": ["Color", 0, "", "(0.0, 0.0, 0.0, 1.0)"],
    }
    # Measured (sum of r + g + b over the 64x64 frame): front 3860.74, the same with a flat
    # map, 4113.81 with the tilted one; behind 3201.39 (the light adds nothing to the face it
    # is behind), 4107.20 with a white backlight.
    assert seen["front, flat map"] == seen["front"]
    assert seen["front, tilted map"] - seen["front"] > 200
    assert seen["behind"] < seen["front"] - 500
    assert seen["behind, backlight"] - seen["behind"] > 800


@pytest.mark.parametrize("params", [14, 15])
def test_parameters_are_instance_uniforms_up_to_godot_s_16(params, tmp_path):
    """14 parameters + tint + alpha_cutoff = 16 instance uniforms (Godot's most); one more and
    they are all material uniforms. Both compile in Godot 4.6."""
    from swaygen.compiler import compile_file
    from swaygen.targets.godot import engine

    names = [f"p{i}" for i in range(params)]
    source = (
        "import std\n\neffect many {\n  layout thesis\n"
        + "".join(f"  param {n}: float = 0.1 in [0, 1]\n" for n in names)
        + f"  displace = vec3({' + '.join(names)}) * loose\n}}\n"
    )
    (tmp_path / "many.sway").write_text(source)
    (ce,) = compile_file(tmp_path / "many.sway", targets=["godot"])
    text = next(
        cv.files["godot"]["module"][1] for cv in ce.variants if cv.variant.alpha == "discard"
    )
    surface = {"normal_scale", "roughness", "metallic", "backlight"}  # the material's own
    declared = [
        ln
        for ln in text.splitlines()
        if (found := re.match(r"(?:instance )?uniform (?:float|vec4) (\w+)", ln))
        and found.group(1) not in surface
    ]
    assert len(declared) == params + 2
    assert sum(ln.startswith("instance ") for ln in declared) == (16 if params == 14 else 0)
    try:
        located = engine.locate()
    except ValidatorUnavailable as exc:
        unavailable("the real Godot check", str(exc))
    with engine.GodotEngine(*located) as godot:
        assert godot.check(text) == []
