"""A field's update pass for the standalone HLSL, Unity's built-in pipeline and URP (issue 23,
items 2, 4 and 5): the HLSL pass executed for 300 frames against the NumPy evaluation, the
Unity update shaders (one per effect and field, the effect's keywords, every combination
validated), and the C# driver that runs them, compiled by mcs and run by mono on the
recording stand-ins."""

from __future__ import annotations

import re
import subprocess
import sys
import warnings
from pathlib import Path

import pytest
from test_fields import TRAMPLE, _frames
from test_unity_driver import _run_mono, need

from swaygen.compiler import compile_file
from swaygen.ir.field import pass_node
from swaygen.ir.specialize import specialize
from swaygen.targets import REGISTRY
from swaygen.targets.unity.driver import generate_driver, plan_driver

ROOT = Path(__file__).resolve().parent.parent
MEADOW = ROOT / "spec" / "meadow.sway"
UNITY = ("unity", "urp")


@pytest.mark.parametrize("players", [1, 4])
def test_the_hlsl_pass_runs_as_the_numpy_evaluation(players):
    """300 frames of the standalone HLSL pass's `sway_update` through glslang's HLSL front
    end, spirv-val and wgpu (naga, llvmpipe), every texel of every frame within the float32
    bound of one NumPy step from the GPU's previous state, as the GLSL and WGSL passes."""
    from swaygen.execute.field import run_hlsl_pass
    from swaygen.verify.field import agreement

    (ce,) = compile_file(TRAMPLE, targets=["hlsl"])
    eff = ce.effect
    (f,) = eff.fields
    cv = next(cv for cv in ce.variants if cv.variant.size("players") == players)
    (fname, module) = cv.field_files["hlsl"]["trample"]["module"]
    assert fname == f"trample_discard_p{players}.trample.update.hlsl"
    frames = _frames(eff, f, players)
    gpu = run_hlsl_pass(module, f.size, f.type.size, frames)
    node = specialize(eff, cv.variant, pass_node(eff.graph, f))
    a = agreement(f, node, gpu, frames)
    print(f"hlsl players {players}: {a}")
    assert a.frames == 300 and a.state_max > 1.0  # the body pushed blades
    assert 0 < a.step_max and a.step_ratio <= 1.0


def test_a_wrong_hlsl_pass_exceeds_the_bound():
    """The comparison can fail: the HLSL pass run with dt off by 1 % in the GPU's frames."""
    from swaygen.execute.field import run_hlsl_pass
    from swaygen.verify.field import agreement

    (ce,) = compile_file(TRAMPLE, targets=["hlsl"])
    eff = ce.effect
    (f,) = eff.fields
    cv = ce.variants[0]
    frames = _frames(eff, f, 1, 60)
    module = cv.field_files["hlsl"]["trample"]["module"][1]
    gpu = run_hlsl_pass(module, f.size, f.type.size, [{**x, "dt": x["dt"] * 1.01} for x in frames])
    node = specialize(eff, cv.variant, pass_node(eff.graph, f))
    assert agreement(f, node, gpu, frames).step_ratio > 10


def test_one_update_shader_per_effect_and_field_with_the_effects_keywords():
    (ce,) = compile_file(TRAMPLE, targets=list(UNITY))
    m = ce.manifest()
    for target in UNITY:
        shader = m["shaders"][target]
        (fname, text) = ce.variants[0].field_files[target]["trample"]["module"]
        assert {cv.field_files[target]["trample"]["module"] for cv in ce.variants} == {
            (fname, text)
        }  # one file for every variant
        prefix = "Hidden/Swaygen/urp/" if target == "urp" else "Hidden/Swaygen/"
        assert shader["fields"] == {
            "trample": {"name": f"{prefix}trample/trample update", "file": fname}
        }
        assert re.findall(r'^Shader "(.*)"$', text, re.M) == [shader["fields"]["trample"]["name"]]
        assert len(re.findall(r"^\s*Pass$", text, re.M)) == 1
        for state in ("Cull Off", "ZWrite Off", "ZTest Always", "Blend Off"):
            assert f"            {state}\n" in text
        assert ("HLSLPROGRAM" in text) == (target == "urp") == ("UniversalPipeline" in text)
        # the effect's own keywords for its axes (not the alpha mode: the pass has none)
        words = [
            w for axis, kw in shader["keywords"].items() if axis != "alpha" for w in kw.values()
        ]
        assert re.findall(r"#pragma multi_compile_local (.*)", text) == [" ".join(words)]
        # one sway_update per players size, under its keyword's size
        sizes = sorted(int(n) for n in shader["keywords"]["players"])
        assert re.findall(r"#(?:el)?if \(SWAY_PLAYERS == (\d+)\)", text) == [str(n) for n in sizes]
        assert text.count("float4 sway_update(") == len(sizes)
        for v in m["variants"]:
            entry = v["fields"]["trample"][target]
            assert entry["files"] == {"module": fname}
            assert entry["entry_points"] == {"vertex": "sway_field_vs", "fragment": "sway_field_fs"}
            names = [u["name"] for u in entry["uniforms"]]
            assert names[-2:] == ["sway_origin", "sway_prev_origin"]
            assert "_SwayPlayerPosition" in names and "_Omega" in names  # the Unity names


def test_every_keyword_combination_of_the_update_shaders_is_validated(tmp_path):
    """An error in the 4-player branch alone is found in that combination only."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "swaygen"]
    proc = subprocess.run([*cmd, "build", str(TRAMPLE), "-t", "unity", "-t", "urp", "-o", str(out)],
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for target in UNITY:
        path = out / "trample" / f"trample.trample{REGISTRY[target].field_pass_outputs['module']}"
        text = path.read_text()
        branch = "#elif (SWAY_PLAYERS == 4)\n"
        assert text.count(branch) == 1
        path.write_text(text.replace(branch, branch + "float broken = sway_missing;\n"))
    proc = subprocess.run([*cmd, "validate", str(out), "-q"], capture_output=True, text=True,
                          timeout=300)  # fmt: skip
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "validation: 5 files, 2 failed" in output  # 2 shaders, 2 update shaders, 1 graph
    assert output.count("'sway_missing' : unknown variable") == 2
    assert output.count("keywords SWAY_PLAYERS_4: 1 of 2]") == 2


def test_the_driver_plans_each_field_from_the_manifest():
    (ce,) = compile_file(MEADOW, targets=list(UNITY))
    m = ce.manifest()
    plan = plan_driver([m])
    (spec,) = m["fields"]
    assert [(t.shader, t.pass_shader) for t in plan.fields] == [
        (m["shaders"][t]["name"], m["shaders"][t]["fields"]["trample"]["name"]) for t in UNITY
    ]
    for t in plan.fields:
        assert (t.size, t.cells_per_metre, t.format) == (256, 256 / 12.8, "ARGBFloat")
        assert (spec["size"], spec["extent"], spec["focus"]) == ([256] * 2, [12.8] * 2,
                                                                   "player_position[0]")  # fmt: skip
        assert (t.texture, t.origin, t.focus) == ("_Trample", "_SwayFieldOrigin", ("player", "", 0))
        # the rule's params, copied from the material to the update's each frame
        assert t.floats == ("_BladeLength", "_BodyHeight", "_BodyRadius", "_Ground", "_Omega",
                            "_Sigma") and t.vectors == ()  # fmt: skip
    # the update shaders are in the keyword tables, with the effect's axes
    tables = {s.shader: s.axes for s in plan.shaders}
    for t in plan.fields:
        assert tables[t.pass_shader] == tables[t.shader]
    assert plan.globals["delta_time"] == "_SwayDeltaTime"


FIELD_RUN = """
using System;
using System.Collections;
using System.Globalization;
using System.Reflection;
using UnityEngine;
using Swaygen;
using SwaygenStub;

static class Run
{
    static void Message(object target, string name)
    {
        target.GetType().GetMethod(name, BindingFlags.Instance | BindingFlags.Public | BindingFlags.NonPublic).Invoke(target, null);
    }

    static string F(float v) { return v.ToString("R", CultureInfo.InvariantCulture); }
    static string V(Vector4 v) { return F(v.x) + " " + F(v.y); }

    static Material Update(SwaygenDriver driver)
    {
        object states = typeof(SwaygenDriver).GetField("fieldStates", BindingFlags.Instance | BindingFlags.NonPublic).GetValue(driver);
        foreach (object s in (IEnumerable)states)
            return (Material)s.GetType().GetField("update").GetValue(s);
        return null;
    }

    static void Frame(SwaygenDriver driver, Material copy, string label)
    {
        foreach (string line in Recorder.Log)
            Console.WriteLine(label + ": " + line);
        Recorder.Log.Clear();
        Material u = Update(driver);
        Console.WriteLine(label + ": origin " + V(copy.GetVector("_SwayFieldOrigin")) + ", update " + V(u.GetVector("sway_origin")) + " prev " + V(u.GetVector("sway_prev_origin")) + ", _Trample " + copy.GetTexture("_Trample").name + ", _Omega " + F(u.GetFloat("_Omega")) + ", SWAY_PLAYERS_16 " + u.IsKeywordEnabled("SWAY_PLAYERS_16") + ", dt " + F((float)Recorder.Globals["_SwayDeltaTime"]));
    }

    static void Main()
    {
        Recorder.Reset();
        Recorder.Shaders.Add("Hidden/Swaygen/meadow/trample update");
        Material meadow = new Material(new Shader("swaygen/meadow"));
        meadow.name = "Meadow";
        meadow.SetFloat("_Omega", 9.5f);
        MeshRenderer a = new GameObject("a").AddComponent<MeshRenderer>();
        a.sharedMaterial = meadow;
        SwaygenDriver driver = new GameObject("swaygen").AddComponent<SwaygenDriver>();
        for (int i = 0; i < 2; i++)
        {
            GameObject p = new GameObject("p" + i);
            p.transform.position = new Vector3(1.03f + i, 0f, -2.51f);
            driver.Register(p.transform);
        }
        Recorder.Now = 1.0;
        Message(driver, "OnEnable");
        Material copy = a.sharedMaterial;
        Frame(driver, copy, "1");
        driver.players[0].position = new Vector3(1.13f, 0f, -2.51f);
        Recorder.Now = 1.0 + 1.0 / 64.0;
        Message(driver, "LateUpdate");
        Frame(driver, copy, "2");
        Message(driver, "LateUpdate");  // no time has passed: no draw, the window stays
        Frame(driver, copy, "3");
        Console.WriteLine("meadow asset _Trample " + (meadow.GetTexture("_Trample") == null));
        Message(driver, "OnDisable");
        foreach (string line in Recorder.Log)
            Console.WriteLine("disable: " + line);
    }
}
"""


def test_the_driver_runs_the_update_ping_pong_under_mono(tmp_path):
    """The driver (mcs, then mono on the recording stand-ins) creates two ARGBFloat textures
    per material copy of a field effect, draws the update shader (3 vertices) into the one it
    does not read, swaps, and binds the result and the window origin to the copy: the origin
    floor(focus.xz * 256 / 12.8) - 128 in double precision, last frame's on the first frame
    `size` cells away; the rule's params copied from the material, the players keyword chosen
    as for the effect's material, dt set; a frame with no time passed draws nothing."""
    (ce,) = compile_file(MEADOW, targets=["unity"])
    out = _run_mono({**generate_driver([ce.manifest()]), "Run.cs": FIELD_RUN}, tmp_path)
    update = "Hidden/Swaygen/meadow/trample update"
    # player 0 at x = 1.03, z = -2.51: floor(20.6) - 128 = -108, floor(-50.2) - 128 = -179
    assert out == [
        "1: Create Meadow (swaygen) trample 0",
        "1: Create Meadow (swaygen) trample 1",
        f"1: Draw {update} 3 Meadow (swaygen) trample 1 reads Meadow (swaygen) trample 0",
        "1: origin -108 -179, update -108 -179 prev 148 77, _Trample Meadow (swaygen) trample 1,"
        " _Omega 9.5, SWAY_PLAYERS_16 True, dt 0",
        # x = 1.13: floor(22.6) - 128 = -106
        f"2: Draw {update} 3 Meadow (swaygen) trample 0 reads Meadow (swaygen) trample 1",
        "2: origin -106 -179, update -106 -179 prev -108 -179, _Trample Meadow (swaygen) trample"
        " 0, _Omega 9.5, SWAY_PLAYERS_16 True, dt 0.015625",
        "3: origin -106 -179, update -106 -179 prev -108 -179, _Trample Meadow (swaygen) trample"
        " 0, _Omega 9.5, SWAY_PLAYERS_16 True, dt 0",
        "meadow asset _Trample True",
        "disable: Release Meadow (swaygen) trample 0",
        "disable: Destroy Meadow (swaygen) trample 0",
        "disable: Release Meadow (swaygen) trample 1",
        "disable: Destroy Meadow (swaygen) trample 1",
        "disable: Destroy Meadow (swaygen) trample update",
        "disable: Destroy Meadow (swaygen)",
    ]


def test_the_driver_of_a_field_effect_compiles_without_warnings(tmp_path):
    """Both pipelines' tables, every #if branch (mcs warnings are errors here)."""
    need("mcs")
    from test_unity_driver import DEFINE_SETS, write

    from swaygen.targets.unity.csharp import CSharpWarning, compile_csharp

    (ce,) = compile_file(MEADOW, targets=list(UNITY))
    sources = write(generate_driver([ce.manifest()]), tmp_path / "src")
    for k, defines in enumerate(DEFINE_SETS):
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            assert compile_csharp(sources, tmp_path / f"build{k}", list(defines)) == []
        assert [str(w.message) for w in seen if w.category is CSharpWarning] == []
