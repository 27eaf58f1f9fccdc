"""The fragment stage in the real Godot 4.6 (issue 26; the web export in headless Chromium, as
tests/test_godot_package.py runs it): the driver's add_hole records a world-space hit in the
object's rest space, and Godot draws the hole there, following the object when it moves."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
HOLES = ROOT / "tests" / "fragment" / "holes.sway"

# hits on the sheet, in its rest coordinates (the PlaneMesh's xz plane), and their radii (m)
REST_HITS = [([-0.12, 0.0, -0.08], 0.06), ([0.16, 0.0, 0.1], 0.05), ([0.04, 0.0, -0.16], 0.04)]


MAIN = """extends Node3D

const ARGS = %s


func _basis(b: Array) -> Basis:
	return Basis(Vector3(b[0], b[1], b[2]), Vector3(b[3], b[4], b[5]), Vector3(b[6], b[7], b[8]))


func _lit(image: Image, at: Vector2) -> bool:
	return image.get_pixelv(Vector2i(at)).r > 0.05


func _ready() -> void:
	RenderingServer.set_default_clear_color(Color.BLACK)
	var driver = load("res://addons/swaygen/swaygen_driver.gd").new()
	driver.manual_clock = true
	driver.update(2.0)
	var camera := Camera3D.new()
	camera.position = Vector3(0, 0, 1.6)
	add_child(camera)
	add_child(DirectionalLight3D.new())  # shines along -z, onto the sheet
	var plane := PlaneMesh.new()  # its rest plane is xz, facing +y
	plane.size = Vector2(1, 1)
	plane.subdivide_width = 32
	plane.subdivide_depth = 32
	var material := ShaderMaterial.new()
	material.shader = load("res://addons/swaygen/holes/holes_discard_holes4.gdshader")
	var node := MeshInstance3D.new()
	node.mesh = plane
	node.material_override = material
	node.transform = Transform3D(_basis(ARGS["basis"]), Vector3(0, 0, 0))
	add_child(node)
	var added := []
	for hit in ARGS["hits"]:
		var p: Array = hit[0]
		var d: Array = hit[2]
		added.append(driver.add_hole(node, Vector3(p[0], p[1], p[2]), Vector3(d[0], d[1], d[2]), hit[1]))
	var own: ShaderMaterial = node.material_override
	var positions := []
	for v in own.get_shader_parameter("hole_position"):
		positions.append([v.x, v.y, v.z, v.w])
	var directions := []
	for v in own.get_shader_parameter("hole_direction"):
		directions.append([v.x, v.y, v.z, v.w])
	var frames := []
	for move in ARGS["moves"]:
		node.position = Vector3(move[0][0], move[0][1], move[0][2])
		for i in range(4):
			await RenderingServer.frame_post_draw
		var image := get_viewport().get_texture().get_image()
		var row := []
		for at in move[1]:  # per hit: where the moved sheet carries it, and a point beside it
			var centre := Vector3(at[0][0], at[0][1], at[0][2])
			var beside := Vector3(at[1][0], at[1][1], at[1][2])
			row.append([_lit(image, camera.unproject_position(centre)), _lit(image, camera.unproject_position(beside))])
		frames.append(row)
	print("@" + JSON.stringify({"added": added, "positions": positions, "directions": directions, "frames": frames, "other": material != own}))
	get_tree().quit(0)
"""


@pytest.fixture(scope="module")
def addon(tmp_path_factory) -> dict[str, bytes]:
    from swaygen.project.build import build
    from swaygen.project.packaging import built_effects, package_files
    from swaygen.targets.godot.package import PACKAGE

    out = tmp_path_factory.mktemp("holes") / "out"
    build([HOLES], out, targets=["godot"])
    return package_files(PACKAGE, built_effects(out))


def test_godot_records_each_hit_in_the_object_s_rest_space_and_draws_the_hole_there(addon):
    """A sheet turned to face the camera (the PlaneMesh's rest plane is xz), scaled 1.25 and
    tilted: add_hole's slots hold the hits through the inverse of its transform (radius and
    direction in rest units), its material is made its own, and Godot draws each hole where
    the hit was, and where the moved object carries it (the sheet lit around it), the fourth
    slot empty."""
    from test_godot_package import _project, _run

    angle = 0.3
    turn = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float)  # rest +y (its face) -> +z
    tilt = np.array(
        [[np.cos(angle), 0, np.sin(angle)], [0, 1, 0], [-np.sin(angle), 0, np.cos(angle)]]
    )
    basis = tilt @ turn * 1.25
    shot = np.array([0.1, 0.05, -1.0]) / np.linalg.norm([0.1, 0.05, -1.0])  # into the sheet
    hits = [(basis @ rest, radius, shot) for rest, radius in REST_HITS]
    moves = []
    for origin in ([0.0, 0.0, 0.0], [0.15, -0.1, 0.05]):
        at = []
        for rest, radius in REST_HITS:
            side = np.array(rest) + [2.5 * radius / 1.25, 0.0, 0.0]  # 2.5 radii along rest x
            at.append([(basis @ rest + origin).tolist(), (basis @ side + origin).tolist()])
        moves.append([origin, at])
    args = {
        "basis": basis.T.ravel().tolist(),  # Godot's Basis(x, y, z) takes its columns
        "hits": [[w.tolist(), r, d.tolist()] for w, r, d in hits],
        "moves": moves,
    }
    run = _run(_project(addon, MAIN % json.dumps(args)))
    assert run.code == 0, run.err
    (got,) = run.json_lines()
    assert got["added"] == [True] * len(hits) and got["other"], run.err[-3000:]
    inverse = np.linalg.inv(basis)
    for k, (world, radius, _d) in enumerate(hits):
        along = inverse @ shot
        want = [*(inverse @ world), radius * np.linalg.norm(along)]
        assert np.allclose(got["positions"][k], want, atol=1e-6), (k, got["positions"][k], want)
        assert np.allclose(got["directions"][k][:3], along / np.linalg.norm(along), atol=1e-6)
        assert got["directions"][k][3] == pytest.approx(2.0)
    assert got["positions"][3] == [0.0, 0.0, 0.0, 0.0]  # the empty slot
    for frame in got["frames"]:
        assert frame == [[False, True]] * len(hits), frame
