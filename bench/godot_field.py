"""The meadow's Godot update pass (256 x 256 texels, 64 players) in the real Godot 4.6: its
web export, Compatibility renderer, headless Chromium on SwiftShader.

    python bench/godot_field.py [--runs 2]

Runs the package's own driver (targets/godot/templates/driver.gd.j2) for 70 frames, once
managing a material of spec/meadow.sway's p64 variant (the driver steps the field each frame)
and once managing nothing (the same players set, no pass), alternately, and prints the mean
wall time of frames 10 to 70 of each: the difference is the pass's cost a frame, as Godot
draws it there. The viewport is 8 bits in this build (docs/godot.md#fields), which changes
nothing of the cost.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

MAIN = """extends Node3D

const RUN := %s
var driver: Node
var k := -1
var t0 := 0


func _ready() -> void:
	driver = load("res://addons/swaygen/swaygen_driver.gd").new()
	driver.manual_clock = true
	add_child(driver)
	if RUN:
		var material := ShaderMaterial.new()
		material.shader = load("res://addons/swaygen/meadow/meadow_discard_p64.gdshader")
		driver.manage(material)


func _process(_delta: float) -> void:
	k += 1
	if k == 10:
		t0 = Time.get_ticks_usec()
	if k == 70:
		print("@" + JSON.stringify({"ms": (Time.get_ticks_usec() - t0) / 60000.0}))
		get_tree().quit(0)
		return
	driver.update(k / 60.0)
	var players := []
	for i in range(64):
		var position := Vector3(0.1 * i, 0.0, 0.05 * i + k * 0.02)
		players.append({"position": position, "movement": Vector3(0, 0, 1.2)})
	driver.set_players(players)
"""


def main() -> None:
    from swaygen.project.build import build
    from swaygen.project.packaging import built_effects, package_files
    from swaygen.targets.godot.package import PACKAGE, plugin_settings
    from swaygen.targets.godot.project_run import MAIN_SCENE, PROJECT, run_project

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=2, help="pairs of runs (default 2)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        build([ROOT / "spec/meadow.sway"], out, targets=["godot"])
        addon = package_files(PACKAGE, built_effects(out))
    settings = plugin_settings(addon["shader_globals.cfg"].decode(), autoload=False)
    for _ in range(args.runs):
        times = {}
        for run in ("false", "true"):
            files = {f"addons/swaygen/{n}": d for n, d in addon.items()}
            files["project.godot"] = (PROJECT + settings).encode()
            files["main.tscn"] = MAIN_SCENE.encode()
            files["main.gd"] = (MAIN % run).encode()
            result = run_project(files, timeout_s=300)
            if result.code != 0:
                raise SystemExit(f"Godot exited with {result.code}: {result.err}")
            (line,) = result.json_lines()
            times[run] = line["ms"]
        print(
            f"frame: {times['true']:.1f} ms with the pass, {times['false']:.1f} ms without: "
            f"the pass {times['true'] - times['false']:.1f} ms a frame"
        )


if __name__ == "__main__":
    main()
