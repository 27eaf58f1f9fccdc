"""Cases that went wrong without saying why (issue 28, "unclear"): each now builds what it
should, or stops with one line that names the file and what to do."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from swaygen.cli import main

SOURCE = "effect a {\n  param k: float = 0.5 in [0, 1]\n  displace = vec3(0, k, 0)\n}\n"
NO_GODOT = ("--godot-engine", "off")


@pytest.fixture
def proj(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec").mkdir()
    (tmp_path / "spec" / "a.sway").write_text(SOURCE)
    return tmp_path


def _build(*args: str):
    return CliRunner().invoke(main, ["build", "--no-validate", *args])


def test_a_renamed_uniform_stays_within_webgls_256_character_tokens(proj):
    name = "gl_" + "a" * 252  # 255 characters: reserved in GLSL, so renamed there
    (proj / "spec" / "a.sway").write_text(SOURCE.replace("k", name).replace("effect a", "effect e"))
    assert _build("-t", "glsl100", "-t", "glsl300es", "-t", "three").exit_code == 0
    renamed = {}
    for f in sorted((proj / "out" / "e").iterdir()):
        tokens = re.findall(r"\w+", f.read_text())
        assert max(map(len, tokens)) <= 256, f.name  # was 262: "token too long" in WebGL 1
        renamed[f.name] = {t for t in tokens if t.startswith("sway_u_gl_")}
    used = {name: t for name, t in renamed.items() if t}
    assert sorted(used) == [
        "e.three.js",
        "e_blend.gles100.vert",
        "e_blend.gles300.vert",
        "e_discard.gles100.vert",
        "e_discard.gles300.vert",
        "manifest.json",  # the GLSL targets' binding names
    ]
    (token,) = set.union(*used.values())
    assert len(token) == 256 and token.startswith("sway_u_gl_aaa")


def test_two_time_inputs_are_one_error_at_the_second(proj):
    (proj / "spec" / "a.sway").write_text(
        "effect tt {\n  input t1: float @time\n  input t2: float @time\n"
        "  displace = vec3(0, sin(t1) + sin(t2), 0)\n}\n"
    )
    result = _build()
    assert result.exit_code == 2
    assert result.output.startswith(
        "spec/a.sway:3:3: error: `@time` is already the semantic of input `t1`\n"
        "   3 |   input t2: float @time\n"
        "         ^^^^^^^^^^^^^^^^^^^^^\n"
        "  = hint: an engine supplies one value per semantic: read `t1` (declared at "
        "spec/a.sway:2:3) instead of declaring another input\n"
    ), result.output
    assert "Unity driver" not in result.output  # it was: "bound to several globals"


def test_cmake_refuses_an_include_folder_with_a_semicolon(tmp_path):
    from test_build_systems import CMAKE, ENV, NINJA

    from swaygen.resources import PACKAGE_DIR

    (tmp_path / "fx").mkdir()
    (tmp_path / "inc;lude").mkdir()
    (tmp_path / "fx" / "a.sway").write_text(SOURCE)
    (tmp_path / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.20)\nproject(fx NONE)\n"
        "find_package(swaygen CONFIG REQUIRED)\n"
        'swaygen_add_effects(TARGET shaders SOURCES fx/a.sway INCLUDE "inc;lude" NO_VALIDATE)\n'
    )
    proc = subprocess.run(
        [
            CMAKE,
            "-S",
            str(tmp_path),
            "-B",
            str(tmp_path / "build"),
            "-G",
            "Ninja",
            f"-DCMAKE_MAKE_PROGRAM={NINJA}",
            f"-Dswaygen_DIR={PACKAGE_DIR / 'cmake'}",
            f"-DSWAYGEN_EXECUTABLE={sys.executable};-m;swaygen",
        ],
        env=ENV,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode != 0
    message = " ".join(proc.stderr.split())
    assert (
        "swaygen_add_effects(shaders): INCLUDE folder `inc;lude` has a `;` in its name, which "
        "CMake lists split at: rename it" in message
    ), proc.stderr


def _huge(name: str, sizes: str) -> str:
    """An effect whose 64-player variants need 4,488 vec4 uniforms: more than any target has."""
    inputs = "".join(f"  input a{i}: vec4[players]\n" for i in range(70))
    total = " + ".join(f"a{i}[j].xyz" for i in range(70))
    return (
        f"effect {name} {{\n{inputs}  variants {{ players: {sizes} }}\n"
        f"  displace = sum j in players {{ {total} }} * 0.001\n}}\n"
    )


def test_an_effect_no_target_can_hold_is_an_error(proj):
    (proj / "spec" / "a.sway").write_text(_huge("big", "64"))
    result = _build()
    assert result.exit_code == 2, result.output
    assert result.output.startswith(
        "spec/a.sway:72:14: error: no target can hold any variant of effect `big`: nothing "
        "would be built\n"
    ), result.output
    assert (
        "  = hint: for three, the largest needs 4488 vec4 vertex uniforms; WebGL 2 (256, less "
        "three.js's own) guarantees 224: make the axes' sizes or the arrays smaller\n"
    ) in result.output
    assert not (proj / "out" / "big").exists()


def test_variants_no_target_holds_are_one_warning(proj):
    (proj / "spec" / "a.sway").write_text(_huge("big", "1, 64"))
    result = _build()
    assert result.exit_code == 0, result.output
    warnings = re.findall(r"^\S+: warning: .*$", result.output, re.M)
    assert warnings == [
        "spec/a.sway:72:14: warning: no target holds 2 variant(s): big_discard_p64, "
        "big_blend_p64: nothing is built for them"
    ]  # not eight "target X leaves out ...; the other targets have them"


def test_list_refuses_an_output_folder_with_a_line_break(proj):
    result = _build("--list", "-o", "o\nx")
    assert result.exit_code == 2
    assert result.output.endswith(
        "Error: --list writes one path a line, and the output folder's name 'o\\nx' has a line "
        "break: rename it\n"
    )


def test_a_users_own_csharp_file_in_swaygen_unity_is_not_compiled(proj):
    from swaygen.targets.unity.csharp import find_mcs

    assert find_mcs() is not None, "mcs is needed (apt-get install mono-mcs)"
    assert _build().exit_code == 0
    mine = proj / "out" / "swaygen-unity" / "Mine.cs"
    # compiles in Unity; swaygen's stub UnityEngine has no Debug.DrawRay
    mine.write_text(
        "using UnityEngine;\npublic class Mine : MonoBehaviour {\n"
        "  void Update() { Debug.DrawRay(Vector3.zero, Vector3.up); }\n}\n"
    )
    result = CliRunner().invoke(main, ["build", *NO_GODOT, "--no-cache"])
    assert result.exit_code == 0, result.output
    assert "unity scripts: 3 C# file(s) in out/swaygen-unity compiled" in result.output
    assert mine.is_file()


def test_validate_leaves_out_another_tools_manifest_json(proj):
    assert _build("-t", "wgsl").exit_code == 0
    web = proj / "out" / "site"
    web.mkdir()
    (web / "manifest.json").write_text(json.dumps({"name": "My app", "icons": []}))
    result = CliRunner().invoke(main, ["validate", "out", "-q", *NO_GODOT])
    assert result.exit_code == 0, result.output
    assert (
        "note: out/site/manifest.json is not a swaygen manifest (no `generator: swaygen ...`): "
        "left out\n" in result.output
    )


def test_merge_into_a_symlink_says_so(proj):
    for k in (1, 2):
        assert _build("--shard", f"{k}/2", "-o", f"s{k}").exit_code == 0
    (proj / "empty").mkdir()
    (proj / "link").symlink_to("empty")
    result = CliRunner().invoke(main, ["merge", "s1", "s2", "-o", "link"])
    assert result.exit_code == 2
    assert result.output == (
        "error: link is a symlink (to empty): merge writes a fresh folder in its place\n"
        "  = hint: name the folder itself with -o, or remove the link\n"
    )
    assert (proj / "link").is_symlink() and not any((proj / "empty").iterdir())


def test_merge_into_the_folder_a_link_names_works(proj):
    for k in (1, 2):
        assert _build("--shard", f"{k}/2", "-o", f"s{k}").exit_code == 0
    (proj / "empty").mkdir()
    result = CliRunner().invoke(main, ["merge", "s1", "s2", "-o", "empty"])
    assert result.exit_code == 0, result.output
    assert (proj / "empty" / "a" / "manifest.json").is_file()
    assert Path("empty").is_dir()


# the emitted GLSL ES pairs compiled and linked in Chromium's WebGL 1 and 2 (ANGLE), where
# the validators (glslang, Mesa) did not see WebGL's rules: `webgl_` names are reserved there
# ("reserved built-in name"), and a token over 256 characters is an error ("token too long")
_COMPILE = """(() => {
  const pairs = %s, out = [];
  for (const [api, vs, fs] of pairs) {
    const gl = document.createElement("canvas").getContext(api);
    if (!gl) { out.push(api + ": no context"); continue; }
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) out.push(api + ": " + gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) out.push(api + " link: " + gl.getProgramInfoLog(p));
  }
  return out;
})()"""


def test_webgl_reserved_and_255_character_names_compile_in_chromium_webgl(proj):
    from needs import unavailable

    from swaygen.browser import BrowserUnavailable, HeadlessChromium, find_chromium

    long = "gl_" + "a" * 252
    (proj / "spec" / "a.sway").write_text(
        f"effect e {{\n  param webgl_k: float = 0.5 in [0, 1]\n  param {long}: float = 1\n"
        f"  displace = vec3(0, webgl_k * {long}, 0)\n}}\n"
    )
    assert _build("-t", "glsl100", "-t", "glsl300es").exit_code == 0
    out = proj / "out" / "e"
    pairs = [
        [api, (out / f"e_discard.{v}.vert").read_text(), (out / f"e_discard.{v}.frag").read_text()]
        for api, v in (("webgl", "gles100"), ("webgl2", "gles300"))
    ]
    try:
        chromium = find_chromium()
    except BrowserUnavailable as exc:
        unavailable("headless Chromium with WebGL", str(exc))
    page = HeadlessChromium(chromium, proj, {"/": b"<!doctype html><body></body>"})
    try:
        page.start()
        errors = page.evaluate(_COMPILE % json.dumps(pairs), timeout_s=60)
    except BrowserUnavailable as exc:
        unavailable("headless Chromium with WebGL", str(exc))
    finally:
        page.close()
    assert errors == []
