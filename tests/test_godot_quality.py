"""The quality tiers in the Godot addon (issue 25 item 2): a tiered effect's .gdshaderinc picks
the cheap tier by `#define SWAYGEN_<EFFECT>_CHEAP`, and the driver keeps a managed material in
its own tier when it swaps it for the players' count, and drops every managed material to the
cheap tier (or back) with set_quality; both in the real Godot 4.6."""

from __future__ import annotations

import json

import pytest
from test_godot_package import _include_snippet, _project, _run
from test_quality import SPEC

from swaygen.project.build import build
from swaygen.project.packaging import built_effects, package_files
from swaygen.targets.godot.package import PACKAGE


@pytest.fixture(scope="module")
def tiered_addon(tmp_path_factory) -> dict[str, bytes]:
    folder = tmp_path_factory.mktemp("tiers")
    source = folder / "tiers.sway"
    source.write_text(SPEC.format(axes="alpha: discard  players: 1, 2  quality: full, cheap"))
    build([source], folder / "out", targets=["godot"])
    return package_files(PACKAGE, built_effects(folder / "out"))


def test_the_driver_s_table_gives_each_shader_its_tier(tiered_addon):
    driver = tiered_addon["swaygen_driver.gd"].decode()
    for name, players, tier in [
        ("tiers_discard_p1", 1, "full"),
        ("tiers_discard_p1_cheap", 1, "cheap"),
        ("tiers_discard_p2", 2, "full"),
        ("tiers_discard_p2_cheap", 2, "cheap"),
    ]:
        entry = f'"res://addons/swaygen/tiers/{name}.gdshader":\n'
        # the fifth entry: its holes (none here: tests/test_fragment_godot.py has some)
        entry += f'\t\t["tiers", "discard", {{"players": {players}}}, "{tier}", []],'
        assert entry in driver


def test_the_include_chooses_the_tier_by_define(tiered_addon):
    text = tiered_addon["tiers/tiers.gdshaderinc"].decode()
    assert [line for line in text.splitlines() if line.startswith(("#if ", "#elif "))] == [
        "#if SWAYGEN_TIERS_PLAYERS == 1 && !defined(SWAYGEN_TIERS_CHEAP)",
        "#elif SWAYGEN_TIERS_PLAYERS == 1 && defined(SWAYGEN_TIERS_CHEAP)",
        "#elif SWAYGEN_TIERS_PLAYERS == 2 && !defined(SWAYGEN_TIERS_CHEAP)",
        "#elif SWAYGEN_TIERS_PLAYERS == 2 && defined(SWAYGEN_TIERS_CHEAP)",
    ]
    assert "// SWAYGEN_TIERS_CHEAP: define it for the cheap tier" in text
    assert "SWAYGEN_TIERS_QUALITY" not in text  # the tier is no loop size


TIER_MAIN = """extends Node3D

const SNIPPET = %s


func _displaced(cheap: bool) -> Shader:
	var shader := Shader.new()
	shader.code = "shader_type spatial;\\n"
	if cheap:
		shader.code += "#define SWAYGEN_TIERS_CHEAP\\n"
	shader.code += "#include \\"res://addons/swaygen/tiers/tiers.gdshaderinc\\"\\n"
	shader.code += "void vertex() {\\n" + SNIPPET + "}\\n"
	return shader


func _ready() -> void:
	var seen := []
	# the include, each tier, compiled by Godot: the cheap one's code is another
	for cheap in [false, true]:
		var shader := _displaced(cheap)
		var material := ShaderMaterial.new()
		material.shader = shader
		var node := MeshInstance3D.new()
		node.mesh = QuadMesh.new()
		node.material_override = material
		add_child(node)
	var camera := Camera3D.new()
	camera.position = Vector3(0, 0, 2)
	add_child(camera)
	for i in range(3):
		await RenderingServer.frame_post_draw
	# the driver: a cheap material stays cheap as the players come and go; set_quality drops
	# every managed material to a tier and back
	var driver = load("res://addons/swaygen/swaygen_driver.gd").new()
	driver.manual_clock = true
	var material := ShaderMaterial.new()
	material.shader = load("res://addons/swaygen/tiers/tiers_discard_p1_cheap.gdshader")
	driver.manage(material)
	var one := {"position": Vector3.ZERO, "movement": Vector3.ZERO}
	driver.set_players([one, one])
	seen.append(material.shader.resource_path.get_file())
	driver.set_quality("full")
	seen.append(material.shader.resource_path.get_file())
	driver.set_players([])
	seen.append(material.shader.resource_path.get_file())
	driver.set_quality("cheap")
	seen.append(material.shader.resource_path.get_file())
	driver.set_quality("")
	driver.set_players([one, one])
	seen.append(material.shader.resource_path.get_file())
	print("@" + JSON.stringify(seen))
	get_tree().quit(0)
"""


def test_the_tiers_in_godot(tiered_addon):
    snippet = _include_snippet(tiered_addon["tiers/tiers.gdshaderinc"].decode())
    run = _run(_project(tiered_addon, TIER_MAIN % json.dumps(snippet)))
    assert run.code == 0, run.err
    assert not [e for e in run.err if "SHADER ERROR" in e or "compilation" in e.lower()], run.err
    assert run.json_lines() == [
        [
            "tiers_discard_p2_cheap.gdshader",  # 2 players, in its own tier
            "tiers_discard_p2.gdshader",  # set_quality("full")
            "tiers_discard_p1.gdshader",  # no players, still full
            "tiers_discard_p1_cheap.gdshader",  # set_quality("cheap")
            "tiers_discard_p2_cheap.gdshader",  # "": its own tier, cheap now
        ]
    ]
