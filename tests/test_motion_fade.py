"""The distance fade of the motion (`input fade: float @motion_fade`, issue 25 item 2): the
compiler multiplies the whole displacement by it, so 0 moves nothing and 1 moves as the effect
without it, in the IR and on Mesa (GLSL ES 3.00) and wgpu (WGSL); it is a per-object value
(WGSL's object group, Godot's instance uniform), in [0, 1] for the range analysis; and each
driver computes it from the camera distance (1 nearer than near, 0 beyond far, a smoothstep
between)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from swaygen.compiler import compile_file
from swaygen.diagnostics import SwayError
from swaygen.execute.gpu import ir_displaced, random_case, run_glsl, run_wgsl, world_positions
from swaygen.ir.uniforms import INPUT_RANGES

ROOT = Path(__file__).resolve().parent.parent
FOLIAGE = (ROOT / "spec" / "foliage.sway").read_text()
FADE_LINE = "  input fade: float @motion_fade\n"


def _foliage(tmp_path: Path, fade: bool) -> Path:
    """spec/foliage.sway (every calibrated term and bend_blade), with the fade's one line."""
    text = FOLIAGE.replace("  variants {", FADE_LINE + "  variants {") if fade else FOLIAGE
    path = tmp_path / ("faded" if fade else "plain") / "foliage.sway"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _compiled(path: Path, targets: list[str]):
    (ce,) = compile_file(path, targets=targets)
    return ce, {v["name"]: v for v in ce.manifest()["variants"]}


def test_the_fade_is_a_per_object_input_in_0_1(tmp_path):
    ce, manifests = _compiled(_foliage(tmp_path, True), ["wgsl", "godot", "unity"])
    mv = next(iter(manifests.values()))
    (u,) = [u for u in mv["uniforms"] if u["semantic"] == "motion_fade"]
    assert (u["name"], u["kind"], u["type"], u["default"]) == ("fade", "input", "float", 1.0)
    assert u["bind"]["godot"] == "sway_motion_fade" and u["bind"]["unity"] == "_SwayMotionFade"
    assert INPUT_RANGES["motion_fade"] == ((0.0, 1.0),)
    groups = {g["name"]: g for g in mv["layout"]["wgsl"]["groups"]}
    assert [f["name"] for f in groups["object"]["fields"]] == ["model", "fade"]
    assert "fade" not in [f["name"] for f in groups["frame"]["fields"]]
    godot = ce.variants[0].files["godot"]["module"][1]
    assert "instance uniform float sway_motion_fade : hint_range(0, 1) = 1.0;" in godot
    assert "global uniform float sway_motion_fade" not in godot


def test_fade_0_moves_nothing_and_1_moves_as_without_it(tmp_path):
    """The IR evaluator, GLSL ES 3.00 on Mesa and WGSL on wgpu, every players size."""
    faded, fm = _compiled(_foliage(tmp_path, True), ["glsl300es", "wgsl"])
    plain, pm = _compiled(_foliage(tmp_path, False), ["glsl300es", "wgsl"])
    rng = np.random.default_rng(5)
    checked = 0
    for cv, pv in zip(faded.variants, plain.variants, strict=True):
        if cv.variant.alpha != "discard":
            continue
        mv = fm[cv.name]
        values, vertices = random_case(pm[pv.name], rng)
        values["touch_radius"] = np.array([rng.uniform(1.0, 3.0)])
        rest = world_positions(values, vertices, pm[pv.name])
        without = ir_displaced(pv, pm[pv.name], values, vertices)
        assert np.abs(without - rest).max() > 1e-2, "the case must move vertices"
        for fade, want in ((1.0, without), (0.0, rest), (0.25, rest + 0.25 * (without - rest))):
            values["fade"] = np.array([fade])
            ir = ir_displaced(cv, mv, values, vertices)
            assert np.abs(ir - want).max() < 1e-9, (cv.name, fade)
            files = cv.files["glsl300es"]
            gl = run_glsl(files["vertex"][1], files["fragment"][1], mv, values, vertices)
            assert np.abs(gl - want).max() < 1e-4, (cv.name, fade, "glsl300es")
            wg = run_wgsl(cv.files["wgsl"]["module"][1], mv, values, vertices)
            assert np.abs(wg - want).max() < 1e-4, (cv.name, fade, "wgsl")
            checked += 1
    assert checked == 12  # 4 players sizes x 3 fades


def test_a_displacement_that_reads_the_fade_itself_is_an_error(tmp_path):
    path = tmp_path / "twice.sway"
    path.write_text(
        "import std\neffect twice {\n  layout thesis\n  param stiffness: float = 1\n"
        "  input time: float @time\n  input wind: vec4 @wind\n"
        "  input fade: float @motion_fade\n"
        "  displace = wind(wind, stiffness, time) * loose * fade\n}\n"
    )
    with pytest.raises(SwayError) as err:
        compile_file(path, targets=["glsl300es"])
    text = str(err.value)
    assert "the displacement reads `fade`, the effect's `@motion_fade` input" in text
    assert "twice.sway:7:3" in text


def test_the_fade_must_be_a_float_input(tmp_path):
    path = tmp_path / "vec.sway"
    path.write_text(
        "import std\neffect vec {\n  layout thesis\n  param stiffness: float = 1\n"
        "  input time: float @time\n  input wind: vec4 @wind\n"
        "  input fade: vec4 @motion_fade\n"
        "  displace = wind(wind, stiffness, time) * loose\n}\n"
    )
    with pytest.raises(SwayError, match=r"`@motion_fade` is a float input"):
        compile_file(path, targets=["glsl300es"])


# ---- the drivers' fade from the camera distance ------------------------------------------

# (distance, near, far) -> 1 - smoothstep(near, far, distance); a step at near when far <= near
CASES = [(0.0, 20, 40), (20.0, 20, 40), (25.0, 20, 40), (30.0, 20, 40), (39.0, 20, 40),
         (40.0, 20, 40), (100.0, 20, 40), (5.0, 10, 10), (10.0, 10, 10), (11.0, 10, 10)]  # fmt: skip


def _want(d: float, near: float, far: float) -> float:
    if far <= near:
        return 1.0 if d <= near else 0.0
    t = min(1.0, max(0.0, (d - near) / (far - near)))
    return 1.0 - t * t * (3.0 - 2.0 * t)


def test_the_law_itself():
    assert [round(_want(*c), 6) for c in CASES] == [
        1.0, 1.0, 0.84375, 0.5, 0.00725, 0.0, 0.0, 1.0, 1.0, 0.0,
    ]  # fmt: skip


FADE_HARNESS = """
using System;
using System.Globalization;
using System.Reflection;
using UnityEngine;
using Swaygen;
using SwaygenStub;

static class FadeRun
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
        object v;
        return b.values.TryGetValue("_SwayMotionFade", out v) ? F((float)v) : "none";
    }

    static void Main()
    {
        foreach (string c in Environment.GetCommandLineArgs()[1].Split(';'))
        {
            string[] p = c.Split(',');
            Console.WriteLine("law " + F(SwaygenDriver.MotionFade(float.Parse(p[0], CultureInfo.InvariantCulture), float.Parse(p[1], CultureInfo.InvariantCulture), float.Parse(p[2], CultureInfo.InvariantCulture))));
        }
        Recorder.Reset();
        Camera cam = new GameObject("camera").AddComponent<Camera>();
        cam.transform.position = new Vector3(0f, 2f, 0f);
        Recorder.MainCamera = cam;
        Material grass = new Material(new Shader("swaygen/foliage"));
        MeshRenderer near = new GameObject("near").AddComponent<MeshRenderer>();
        MeshRenderer mid = new GameObject("mid").AddComponent<MeshRenderer>();
        MeshRenderer far = new GameObject("far").AddComponent<MeshRenderer>();
        near.sharedMaterial = grass;
        mid.sharedMaterial = grass;
        far.sharedMaterial = grass;
        near.transform.position = new Vector3(10f, 2f, 0f);
        mid.transform.position = new Vector3(0f, 2f, 30f);
        far.transform.position = new Vector3(0f, 2f, -50f);
        SwaygenDriver driver = new GameObject("swaygen").AddComponent<SwaygenDriver>();
        Recorder.Playing = true;
        Recorder.Now = 1.0;
        Message(driver, "OnEnable");
        Console.WriteLine("global " + F((float)Recorder.Globals["_SwayMotionFade"]));
        Console.WriteLine("blocks " + Block(near) + " " + Block(mid) + " " + Block(far));
        driver.fadeNear = 40f;
        driver.fadeFar = 60f;
        Recorder.Now = 1.1;
        Message(driver, "LateUpdate");
        Console.WriteLine("wider " + Block(near) + " " + Block(mid) + " " + Block(far));
        driver.fadeMotion = false;
        Message(driver, "LateUpdate");
        Console.WriteLine("off " + Block(near) + " " + Block(mid) + " " + Block(far));
        driver.fadeMotion = true;
        Message(driver, "LateUpdate");
        Message(driver, "OnDisable");
        Console.WriteLine("given back " + Block(far));
    }
}
"""


def test_the_unity_driver_fades_each_renderer_by_its_camera_distance(tmp_path):
    """The generated C# driver under mono on the recording stand-in: MotionFade is the law,
    and in Play mode each renderer of a faded shader gets its own fade in its property block
    (the global stays 1), following fadeNear / fadeFar / fadeMotion, 1 again on disable."""
    from test_unity_driver import _run_mono

    from swaygen.targets.unity.driver import generate_driver, plan_driver

    (ce,) = compile_file(_foliage(tmp_path, True), targets=["unity", "urp"])
    manifest = ce.manifest()
    assert plan_driver([manifest]).faded == ("swaygen/foliage", "swaygen/urp/foliage")
    cases = ";".join(f"{d},{n},{f}" for d, n, f in CASES)
    files = {**generate_driver([manifest]), "FadeRun.cs": FADE_HARNESS}
    lines = _run_mono(files, tmp_path, args=[cases])
    law = [float(x.split()[1]) for x in lines[: len(CASES)]]
    assert law == pytest.approx([_want(*c) for c in CASES], abs=1e-6)
    mid = _want(30.0, 20, 40)
    assert lines[len(CASES) :] == [
        "global 1",
        f"blocks 1 {mid:.1f} 0",  # 10 m, 30 m (0.5), 50 m
        f"wider 1 1 {_want(50.0, 40, 60):.1f}",
        "off 1 1 1",
        "given back 1",
    ]


FADE_JS = """
import { pathToFileURL } from "node:url";
import { BufferGeometry, Float32BufferAttribute, Mesh, MeshStandardMaterial, PerspectiveCamera } from "three";
const [modulePath, cases] = process.argv.slice(2);
const mod = await import(pathToFileURL(modulePath).href);
const law = JSON.parse(cases).map(([d, n, f]) => mod.motionFade(d, n, f));
const sway = mod.swayMaterial(new MeshStandardMaterial(), { fade: { near: 20, far: 40 } });
const mesh = (x, z) => {
  const g = new BufferGeometry();
  g.setAttribute("position", new Float32BufferAttribute([-0.5, 0, 0, 0.5, 0, 0, 0, 1, 0], 3));
  const m = sway.apply(new Mesh(g));
  m.position.set(x, 0, z);
  m.updateMatrixWorld();
  return m;
};
const camera = new PerspectiveCamera();
camera.position.set(0, 0.5, 0);
camera.updateMatrixWorld();
const meshes = [mesh(10, 0), mesh(0, 30), mesh(0, -50)];
const fades = () => meshes.map((m) => {
  m.onBeforeRender(null, null, camera, m.geometry, m.material, null);
  return m.material.userData.sway.uniforms[mod.FADE].value;
});
const first = fades();
const own = new Set(meshes.map((m) => m.material)).size;
const shadowShares = meshes[1].customDepthMaterial.userData.sway.uniforms[mod.FADE] === meshes[1].material.userData.sway.uniforms[mod.FADE];
sway.fade.far = 60;
const wider = fades();
sway.fade.enabled = false;
const off = fades();
const driver = mod.createSwayDriver([sway]);
driver.setWind([1, 0, 0, 2]);
const wind = meshes.map((m) => m.material.userData.sway.uniforms.wind.value.toArray());
process.stdout.write(JSON.stringify({ law, first, own, shadowShares, wider, off, wind, defaults: mod.FADE_DEFAULTS }));
"""


def test_the_three_js_module_fades_each_mesh_by_its_camera_distance(tmp_path):
    """Under node with three.js: motionFade is the law; each mesh apply() is given draws with
    its own materials (three.js uploads a built-in material's uniforms only when the material
    changes), its fade set in onBeforeRender from the camera distance, shared with its shadow
    materials; the other uniforms stay shared, so the driver still sets every mesh's wind."""
    from test_three import run_with_three

    (ce,) = compile_file(_foliage(tmp_path, True), targets=["three"])
    got = run_with_three(tmp_path, ce, FADE_JS, json.dumps(CASES))
    assert got["law"] == pytest.approx([_want(*c) for c in CASES], abs=1e-12)
    # bounding sphere centres 0.5 m up: 10, 30 and 50 m from a camera 0.5 m up
    assert got["first"] == pytest.approx([1.0, 0.5, 0.0], abs=1e-6)
    assert got["own"] == 3 and got["shadowShares"] is True
    assert got["wider"] == pytest.approx([1.0, _want(30.0, 20, 60), _want(50.0, 20, 60)])
    assert got["off"] == [1, 1, 1]
    assert got["wind"] == [[1, 0, 0, 2]] * 3
    assert got["defaults"] == {"enabled": True, "near": 20, "far": 40}
