"""Run a small Godot project of our own in the real Godot 4.6 (the web export, headless
Chromium): its GDScript, its shaders, its prints.

The official export template is built with `disable_path_overrides`: it ignores `--script`
and refuses a scene on the command line ("Scene path was specified on the command line, but
this Godot binary was compiled without support for path overrides. Aborting."). So the project
goes in as the main pack instead: `make_pck` writes a Godot 4 PCK (format 3: the header, the
files, the directory) holding a text project.godot, scenes and scripts, and the page starts
the engine with `mainPack` naming it. The scripts print JSON through print() (onPrint).
"""

from __future__ import annotations

import hashlib
import json
import struct
import time
from dataclasses import dataclass

from swaygen.browser import HeadlessChromium

PAGE = """<!DOCTYPE html><html><body><canvas id="canvas" width="64" height="64"></canvas>
<script src="index.js"></script>
<script>
window.__sg = {state: "loading", out: [], err: [], code: null};
(async function () {
  const engine = new Engine(/*CONFIG*/ {});
  try {
    await engine.startGame({
      canvas: document.getElementById("canvas"), canvasResizePolicy: 0,
      onPrint: function () { __sg.out.push(Array.prototype.map.call(arguments, String).join(" ")); },
      onPrintError: function () { __sg.err.push(Array.prototype.map.call(arguments, String).join(" ")); },
      onExit: function (code) { __sg.code = code; __sg.state = "exited"; },
    });
  } catch (e) { __sg.state = "failed"; __sg.err.push(String((e && e.message) || e)); }
})();
</script></body></html>
"""
PACK = "swaygen.pck"


@dataclass
class Run:
    out: list[str]  # print() lines
    err: list[str]  # printerr() and engine error lines
    code: int | None  # the exit code (get_tree().quit(code)); None: it did not exit
    seconds: float

    def json_lines(self, prefix: str = "@") -> list:
        """The values of the print() lines that start with `prefix`, parsed as JSON."""
        return [json.loads(line[len(prefix) :]) for line in self.out if line.startswith(prefix)]


def make_pck(files: dict[str, bytes]) -> bytes:
    """A Godot 4.6 PCK (format 3, file base relative to the pack) holding `files` (res://
    path without the prefix -> bytes), in sorted order: the same files, the same bytes."""
    blobs = b""
    entries = []
    for name in sorted(files):
        data = files[name]
        entries.append((name.encode("utf-8"), len(blobs), len(data), hashlib.md5(data).digest()))
        blobs += data + b"\0" * (-len(data) % 16)
    header = 4 + 5 * 4 + 8 + 8 + 64
    directory = struct.pack("<I", len(entries))
    for path, offset, size, md5 in entries:
        padded = path + b"\0" * (-len(path) % 4)
        directory += struct.pack("<I", len(padded)) + padded
        directory += struct.pack("<QQ", offset, size) + md5 + struct.pack("<I", 0)
    head = b"GDPC" + struct.pack("<IIIII", 3, 4, 6, 0, 2)  # format 3, Godot 4.6.0, relative
    head += struct.pack("<QQ", header, header + len(blobs)) + b"\0" * 64
    return head + blobs + directory


PROJECT = """config_version=5

[application]

config/name="swaygen-test"
run/main_scene="res://main.tscn"
config/features=PackedStringArray("4.6")

[rendering]

renderer/rendering_method="gl_compatibility"
"""

MAIN_SCENE = """[gd_scene load_steps=2 format=3]

[ext_resource type="Script" path="res://main.gd" id="1"]

[node name="Main" type="Node3D"]
script = ExtResource("1")
"""


def run_project(files: dict[str, bytes], timeout_s: float = 90.0) -> Run:
    """Run the project (`files`, which must hold project.godot and its main scene) until it
    quits or `timeout_s` passes. Raises ValidatorUnavailable when Chromium or the export is
    missing."""
    from swaygen.targets.godot import engine

    chromium, web = engine.locate()
    pck = make_pck(files)
    config = engine.engine_config(web, (PACK, len(pck)))
    page = PAGE.replace("/*CONFIG*/ {}", json.dumps(config)).encode("utf-8")
    browser = HeadlessChromium(
        chromium,
        web,
        {"/": page, f"/{PACK}": pck},
        flags=("--single-process", "--window-size=256,256"),
        timeout_s=timeout_s,
        prefix="swaygen-godot-run-",
    )
    started = time.monotonic()
    browser.start(started)
    state: dict = {"out": [], "err": [], "code": None}
    try:
        while time.monotonic() - started < timeout_s:
            try:
                # As long as the run may take: a frame that compiles many materials holds the
                # page for seconds on a loaded machine (a 10 s wait timed out at load 17).
                left = max(1.0, timeout_s - (time.monotonic() - started))
                text = browser.evaluate("JSON.stringify(window.__sg || null)", left)
            except RuntimeError:  # the page is still loading
                time.sleep(0.1)
                continue
            state = json.loads(text) if text else state
            if state and state.get("state") in ("exited", "failed"):
                break
            time.sleep(0.1)
    finally:
        browser.close()
    return Run(state["out"], state["err"], state["code"], time.monotonic() - started)
