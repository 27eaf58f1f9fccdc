"""The Unity engine package (`swaygen package unity`: com.swaygen.effects/) against Unity's rules
for a package, as Unity's manual (2022.3) states them:

- Package layout: https://docs.unity3d.com/2022.3/Documentation/Manual/cus-layout.html
  (package.json, README.md, CHANGELOG.md, LICENSE.md at the root; Editor/ and Runtime/ with
  their .asmdef; Samples~/; "Unity ignores the contents of any folder name that ends with the ~
  character, and doesn't track them with .meta files. However, you need to include .meta files
  for the Editor, Runtime, and Tests folders and their contents");
- Naming your package: https://docs.unity3d.com/2022.3/Documentation/Manual/cus-naming.html
  (reverse domain name notation, `<domain-name-extension>.<company-name>`, only lowercase
  letters, digits, `-`, `_` and `.`, at most 50 characters to show in the Editor, 214 at all;
  no `unity` in a name of one's own);
- Package manifest: https://docs.unity3d.com/2022.3/Documentation/Manual/upm-manifestPkg.html
  (required `name` and `version`, a Semantic Versioning version; `unity` as MAJOR.MINOR;
  `displayName`, `description`; `samples` entries with `displayName`, `description`, `path`);
- Assembly definition and packages:
  https://docs.unity3d.com/2022.3/Documentation/Manual/cus-asmdef.html (an Editor assembly
  includes only the Editor platform and references the runtime assembly; scripts outside
  Assets/ belong to an assembly definition or are not compiled) and the asmdef file format,
  https://docs.unity3d.com/2022.3/Documentation/Manual/AssemblyDefinitionFileFormat.html
  (a reference by GUID is `GUID:<the .asmdef's .meta guid>`);
- Hidden assets: https://docs.unity3d.com/2022.3/Documentation/Manual/SpecialFolders.html
  (files and folders whose name starts with `.` or ends with `~` are not imported: the
  package's own record, `.swaygen-package.json`, needs no .meta).

And that the package is deterministic: the same build gives the same bytes, and a file's GUID
depends on its path alone (a material references its shader by GUID: it must never change).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from expected import shipped_specs
from needs import unavailable

from swaygen.project.build import build
from swaygen.project.packaging import RECORD, built_effects, write_package
from swaygen.targets import REGISTRY
from swaygen.targets.unity import package as unity_package
from swaygen.targets.unity.csharp import STUBS, find_mcs

ROOT = Path(__file__).resolve().parent.parent
# the shipped specs Unity builds (spec/meadow.sway with its field's update shaders included)
SPECS = shipped_specs("unity", "urp")


def _package(tmp: Path, sources=SPECS, targets=("unity", "urp")) -> Path:
    out = tmp / "out"
    build(list(sources), out, targets=list(targets))
    write_package(REGISTRY.packages()["unity"], built_effects(out), tmp / "packages")
    return tmp / "packages" / unity_package.NAME


@pytest.fixture(scope="module")
def pkg(tmp_path_factory) -> Path:
    return _package(tmp_path_factory.mktemp("unity-package"))


def _files(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _hidden(path: str) -> bool:
    """Not imported by Unity (Hidden assets): a part starting with '.' or ending with '~'."""
    return any(part.startswith(".") or part.endswith("~") for part in path.split("/"))


def test_both_unity_targets_give_the_same_package_object():
    unity, urp = REGISTRY["unity"].package(), REGISTRY["urp"].package()
    assert unity is urp and isinstance(unity, unity_package.UnityPackage)
    assert (unity.name, unity.folder, unity.targets) == (
        "unity",
        "com.swaygen.effects",
        ("unity", "urp"),
    )
    assert REGISTRY.packages()["unity"] is unity


def test_the_package_name_and_manifest_follow_unity_s_rules(pkg):
    manifest = json.loads((pkg / "package.json").read_text("utf-8"))
    name = manifest["name"]
    assert name == pkg.name == "com.swaygen.effects"
    assert re.fullmatch(r"[a-z0-9-_]+\.[a-z0-9-_]+(\.[a-z0-9-_]+)*", name)  # reverse domain
    assert re.fullmatch(r"[a-z0-9._-]+", name) and len(name) <= 50
    assert "unity" not in name
    assert re.fullmatch(r"\d+\.\d+\.\d+(-[0-9A-Za-z.-]+)?", manifest["version"])  # SemVer
    assert re.fullmatch(r"\d{4}\.\d", manifest["unity"]) and manifest["unity"] == "2022.3"
    assert manifest["displayName"] and manifest["description"]
    for effect in ("cloth", "foliage", "shot", "touch", "wind"):
        assert effect in manifest["description"]
    (sample,) = manifest["samples"]
    assert set(sample) == {"displayName", "description", "path"}
    assert sample["path"].split("/")[0] == "Samples~" and (pkg / sample["path"]).is_dir()


def test_the_layout_is_unity_s(pkg):
    files = _files(pkg)
    top = sorted(p for p in files if "/" not in p and not p.endswith(".meta"))
    assert top == [RECORD, "CHANGELOG.md", "LICENSE.md", "README.md", "package.json"]
    assert sorted(p.name for p in pkg.iterdir() if p.is_dir()) == [
        "Editor",
        "Runtime",
        "Samples~",
        "Shaders",
    ]
    assert sorted(p for p in files if p.startswith(("Runtime/", "Editor/"))) == [
        "Editor/Swaygen.Editor.asmdef",
        "Editor/Swaygen.Editor.asmdef.meta",
        "Editor/SwaygenShaderGUI.cs",
        "Editor/SwaygenShaderGUI.cs.meta",
        "Runtime/Swaygen.Runtime.asmdef",
        "Runtime/Swaygen.Runtime.asmdef.meta",
        "Runtime/SwaygenDriver.cs",
        "Runtime/SwaygenDriver.cs.meta",
        "Runtime/SwaygenOverrides.cs",
        "Runtime/SwaygenOverrides.cs.meta",
    ]
    shaders = sorted(p for p in files if p.startswith("Shaders/") and not p.endswith(".meta"))
    effects = sorted(p.stem for p in SPECS)
    assert "meadow" in effects  # with its field's update shader for each pipeline
    updates = [f"Shaders/meadow.trample.update{x}" for x in (".shader", ".urp.shader")]
    assert shaders == sorted(
        [
            f"Shaders/{e}{suffix}"
            for e in effects
            for suffix in (".shader", ".urp.shader", ".sway.hlsl")
        ]
        + updates
    )
    # Unity attaches a MonoBehaviour (Add Component, scenes, prefabs) only from a script file
    # named after it: each file holds at most one, under the file's name
    # (https://docs.unity3d.com/2022.3/Documentation/Manual/CreatingAndUsingScripts.html)
    for path in files:
        if path.endswith(".cs"):
            behaviours = re.findall(
                r"\bclass (\w+) : (?:MonoBehaviour|ScriptableObject)\b", (pkg / path).read_text()
            )
            assert behaviours in ([], [path.rsplit("/", 1)[-1][: -len(".cs")]]), (path, behaviours)
    # every script outside a ~ folder belongs to an assembly definition in its folder or above
    for path in files:
        if path.endswith(".cs") and not _hidden(path):
            folder = path.rsplit("/", 1)[0]
            assert any(p.startswith(folder + "/") and p.endswith(".asmdef") for p in files), path


def test_the_assembly_definitions(pkg):
    runtime = json.loads((pkg / "Runtime/Swaygen.Runtime.asmdef").read_text("utf-8"))
    editor = json.loads((pkg / "Editor/Swaygen.Editor.asmdef").read_text("utf-8"))
    assert runtime["name"] == "Swaygen.Runtime" and editor["name"] == "Swaygen.Editor"
    assert runtime["includePlatforms"] == [] and runtime["excludePlatforms"] == []
    assert editor["includePlatforms"] == ["Editor"]  # the Editor platform only
    runtime_meta = (pkg / "Runtime/Swaygen.Runtime.asmdef.meta").read_text("utf-8")
    runtime_guid = re.search(r"^guid: (\w+)$", runtime_meta, re.M).group(1)
    assert editor["references"] == [f"GUID:{runtime_guid}"]
    assert runtime["references"] == []
    # the shaders' CustomEditor is the Editor assembly's class
    gui = (pkg / "Editor/SwaygenShaderGUI.cs").read_text("utf-8")
    assert "namespace Swaygen.Editor" in gui and "public class SwaygenShaderGUI : ShaderGUI" in gui
    for shader in pkg.glob("Shaders/*.shader"):
        if ".update." in shader.name:  # a field's update shader: Hidden, no material inspector
            assert "CustomEditor" not in shader.read_text("utf-8")
            continue
        assert 'CustomEditor "Swaygen.Editor.SwaygenShaderGUI"' in shader.read_text("utf-8")


def test_every_file_and_folder_has_a_meta_with_its_own_guid(pkg):
    files = _files(pkg)
    assets = [p for p in files if not p.endswith(".meta") and not _hidden(p)]
    folders = sorted(
        {"/".join(p.split("/")[:i]) for p in assets for i in range(1, p.count("/") + 1)}
    )
    metas = sorted(p for p in files if p.endswith(".meta"))
    assert metas == sorted(f"{p}.meta" for p in assets + folders)  # none missing, none orphan
    assert not [p for p in files if _hidden(p) and p.endswith(".meta")]  # none in ~ folders
    guids = {}
    for path in metas:
        text = files[path].decode("utf-8")
        lines = text.splitlines()
        assert lines[0] == "fileFormatVersion: 2", path
        assert re.fullmatch(r"guid: [0-9a-f]{32}", lines[1]), path
        guids[lines[1][6:]] = path
        asset = path[: -len(".meta")]
        if asset in folders:
            assert lines[2:4] == ["folderAsset: yes", "DefaultImporter:"], path
        else:
            importer = {
                ".cs": "MonoImporter:",
                ".shader": "ShaderImporter:",
                ".hlsl": "ShaderIncludeImporter:",
                ".asmdef": "AssemblyDefinitionImporter:",
                ".md": "TextScriptImporter:",
                ".json": "PackageManifestImporter:",
            }[Path(asset).suffix]
            assert lines[2] == importer, path
    assert len(guids) == len(metas)  # unique


def test_the_guids_depend_on_the_path_alone(pkg, tmp_path):
    # pinned: a material that references swaygen/foliage keeps finding it after any rebuild
    text = (pkg / "Shaders/foliage.shader.meta").read_text("utf-8")
    assert "guid: d4246c10149ffcb3e03f427b0257ff9e\n" in text
    assert unity_package.guid("Shaders/foliage.shader") == "d4246c10149ffcb3e03f427b0257ff9e"
    # the same files from a build of one effect, and of the built-in target only
    alone = _package(tmp_path / "alone", [ROOT / "spec/foliage.sway"], ("unity",))
    assert (alone / "Shaders/foliage.shader.meta").read_bytes() == text.encode()
    assert sorted(p.name for p in (alone / "Shaders").iterdir()) == [
        "foliage.shader",
        "foliage.shader.meta",
    ]


def test_the_same_build_gives_the_same_bytes(pkg, tmp_path):
    again = _package(tmp_path, list(reversed(SPECS)))
    assert _files(again) == _files(pkg)
    change = write_package(
        REGISTRY.packages()["unity"], built_effects(tmp_path / "out"), tmp_path / "packages"
    )
    assert change.written == [] and change.removed == []


def _mcs(args: list[str], cwd: Path) -> None:
    proc = subprocess.run(
        ["mcs", "-nologo", "-warn:4", *args], cwd=cwd, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert " warning CS" not in proc.stdout + proc.stderr, proc.stdout + proc.stderr


def test_each_assembly_compiles_as_its_asmdef_says(pkg, tmp_path):
    """As Unity compiles a package: one assembly per .asmdef with the references it names
    (Runtime: UnityEngine; Editor: UnityEngine, UnityEditor and Swaygen.Runtime), each once as
    in the Editor (UNITY_EDITOR) and the runtime once as in a player; then the sample, which
    Package Manager imports into Assets/, against the runtime. The stand-ins for UnityEngine and
    UnityEditor are swaygen's stubs (src/swaygen/targets/unity/stubs/)."""
    if find_mcs() is None:
        unavailable("mcs (for the package's C#)", "not installed (apt-get install mono-mcs)")
    engine, editor = STUBS
    versions = "UNITY_2021_2_OR_NEWER;UNITY_2022_2_OR_NEWER;UNITY_2022_3_OR_NEWER"
    _mcs(["-target:library", "-out:UnityEngine.dll", str(engine)], tmp_path)
    _mcs(["-target:library", "-out:UnityEditor.dll", "-r:UnityEngine.dll", str(editor)], tmp_path)
    runtime = sorted(str(p) for p in (pkg / "Runtime").glob("*.cs"))
    _mcs(
        [
            "-target:library",
            "-out:Player.dll",
            f"-define:{versions}",
            "-r:UnityEngine.dll",
            *runtime,
        ],
        tmp_path,
    )
    _mcs(
        ["-target:library", "-out:Swaygen.Runtime.dll", f"-define:UNITY_EDITOR;{versions}"]
        + ["-r:UnityEngine.dll", "-r:UnityEditor.dll", *runtime],
        tmp_path,
    )
    gui = sorted(str(p) for p in (pkg / "Editor").glob("*.cs"))
    _mcs(
        ["-target:library", "-out:Swaygen.Editor.dll", f"-define:UNITY_EDITOR;{versions}"]
        + ["-r:UnityEngine.dll", "-r:UnityEditor.dll", "-r:Swaygen.Runtime.dll", *gui],
        tmp_path,
    )
    sample = sorted(str(p) for p in (pkg / "Samples~").rglob("*.cs"))
    _mcs(
        ["-target:library", "-out:Sample.dll", f"-define:UNITY_EDITOR;{versions}"]
        + ["-r:UnityEngine.dll", "-r:Swaygen.Runtime.dll", *sample],
        tmp_path,
    )


SAMPLE_RUN = """
using System;
using SwaygenStub;
using UnityEngine;
using UnityEngine.Rendering;

namespace UnityEngine.Rendering.Universal
{
    // as URP's own asset says it (URP 17.2, Runtime/Data/UniversalRenderPipelineAsset.cs)
    public class UniversalRenderPipelineAsset : RenderPipelineAsset
    {
        public override string renderPipelineShaderTag { get { return "UniversalPipeline"; } }
    }
}

namespace UnityEngine.Rendering.HighDefinition
{
    public class HDRenderPipelineAsset : RenderPipelineAsset
    {
        public override string renderPipelineShaderTag { get { return "HDRenderPipeline"; } }
    }
}

static class Run
{
    static void Say(string pipeline)
    {
        string tag = SwayingField.PipelineTag();
        Shader shader = SwayingField.ShaderForPipeline(tag);
        Console.WriteLine(pipeline + ": '" + tag + "' " + (shader == null ? "none" : shader.name));
    }

    static void Main()
    {
        foreach (string name in new string[] { "swaygen/cloth", "swaygen/foliage", "swaygen/urp/cloth", "swaygen/urp/foliage" })
            Recorder.Shaders.Add(name);
        Say("built-in");
        Recorder.Pipeline = new UnityEngine.Rendering.Universal.UniversalRenderPipelineAsset();
        Say("urp");
        Recorder.Pipeline = new UnityEngine.Rendering.HighDefinition.HDRenderPipelineAsset();
        Say("hdrp");
        Recorder.Shaders.Remove("swaygen/urp/cloth");
        Recorder.Pipeline = new UnityEngine.Rendering.Universal.UniversalRenderPipelineAsset();
        Say("urp without cloth");
    }
}
"""


def test_the_sample_takes_the_shader_of_the_projects_pipeline(tmp_path):
    """Under URP the built-in pipeline's Surface Shader draws magenta, so the sample picks the
    shader whose SubShader's RenderPipeline tag is the active pipeline asset's shader tag (none:
    the built-in pipeline), run by mono on the stand-ins with each pipeline."""
    if find_mcs() is None:
        unavailable("mcs (for the package's C#)", "not installed (apt-get install mono-mcs)")
    if shutil.which("mono") is None:
        unavailable("mono (to run the sample)", "not installed (apt-get install mono-runtime)")
    pkg = _package(tmp_path, [ROOT / "spec/cloth.sway", ROOT / "spec/foliage.sway"])
    script = (pkg / "Samples~/SwayingField/SwayingField.cs").read_text("utf-8")
    assert 'BuiltInShaders = { "swaygen/cloth", "swaygen/foliage" }' in script
    assert 'UniversalShaders = { "swaygen/urp/cloth", "swaygen/urp/foliage" }' in script
    (tmp_path / "Run.cs").write_text(SAMPLE_RUN, "utf-8")
    engine, _ = STUBS
    versions = "UNITY_2021_2_OR_NEWER;UNITY_2022_2_OR_NEWER;UNITY_2022_3_OR_NEWER"
    _mcs(["-target:library", "-out:UnityEngine.dll", str(engine)], tmp_path)
    runtime = sorted(str(p) for p in (pkg / "Runtime").glob("*.cs"))
    _mcs(
        ["-target:library", "-out:Swaygen.Runtime.dll", f"-define:{versions}"]
        + ["-r:UnityEngine.dll", *runtime],
        tmp_path,
    )
    _mcs(
        ["-out:Run.exe", f"-define:{versions}", "-r:UnityEngine.dll", "-r:Swaygen.Runtime.dll"]
        + [str(pkg / "Samples~/SwayingField/SwayingField.cs"), "Run.cs"],
        tmp_path,
    )
    run = subprocess.run(
        ["mono", "Run.exe"], cwd=tmp_path, capture_output=True, text=True, timeout=60
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.splitlines() == [
        "built-in: '' swaygen/cloth",
        "urp: 'UniversalPipeline' swaygen/urp/cloth",
        "hdrp: 'HDRenderPipeline' none",
        "urp without cloth: 'UniversalPipeline' swaygen/urp/foliage",
    ]


def test_without_urp_or_unity_files_the_package_is_refused(tmp_path):
    out = tmp_path / "out"
    build([ROOT / "spec/foliage.sway"], out, targets=["wgsl"])
    from swaygen.diagnostics import SwayError

    with pytest.raises(SwayError, match="no effect in the build has files of unity, urp"):
        write_package(REGISTRY.packages()["unity"], built_effects(out), tmp_path / "packages")
    assert not (tmp_path / "packages").exists()
