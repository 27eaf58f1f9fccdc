"""The Unity engine package (`swaygen package unity`): a UPM package, `com.swaygen.effects/`, that
Package Manager's "Add package from disk" takes (its package.json), following the layout of
Unity's manual ("Package layout", "Package manifest", "Assembly definition and packages"):

    package.json                    name, version, displayName, unity, description, samples
    README.md, CHANGELOG.md, LICENSE.md
    Runtime/Swaygen.Runtime.asmdef  the driver's assembly (every platform)
    Runtime/SwaygenDriver.cs        SwaygenDriver, the keyword tables
    Runtime/SwaygenOverrides.cs     SwaygenOverrides (a MonoBehaviour's file has its name)
    Editor/Swaygen.Editor.asmdef    the ShaderGUI's assembly: Editor only, references Runtime
    Editor/SwaygenShaderGUI.cs
    Shaders/<effect>.shader         built-in pipeline (unity target)
    Shaders/<effect>.urp.shader     URP (urp target)
    Shaders/<effect>.sway.hlsl      URP Shader Graph Custom Function include
    Samples~/SwayingField/          a sample (Package Manager's Import button copies it)

and a `.meta` beside every file and folder outside `Samples~` (Unity ignores folders ending in
`~` and gives what it imports from them new .meta files). Each .meta's GUID is the MD5 of the
package name and the file's path, so it never changes between builds: a material references its
shader, and a scene its scripts, by GUID. Everything is made from the effects' manifests and
files (the driver is generated again from the manifests, the same text `swaygen build` writes
to swaygen-unity/), so the same build gives the same bytes.
"""

from __future__ import annotations

import hashlib
import json

from swaygen.back.package import BuiltEffect, EnginePackage

NAME = "com.swaygen.effects"
# Unity 2022.3 LTS: the oldest Unity the C# and the shaders are written for
# (FindObjectsByType, LocalKeyword scope, Time.timeAsDouble, URP 14's ShaderLibrary names).
UNITY = "2022.3"
RUNTIME_ASSEMBLY = "Swaygen.Runtime"
EDITOR_ASSEMBLY = "Swaygen.Editor"
SAMPLE = "Samples~/SwayingField"

# Unity's importer for each kind of file, as Unity writes it in a new .meta (the same text, so
# that Unity has nothing to rewrite: a rewritten .meta would show as a change in the package).
# Unity ends the empty values with a space.
_TAIL = "  userData: \n  assetBundleName: \n  assetBundleVariant: \n"
_IMPORTERS = {
    ".cs": "MonoImporter:\n  externalObjects: {}\n  serializedVersion: 2\n"
    "  defaultReferences: []\n  executionOrder: 0\n  icon: {instanceID: 0}\n" + _TAIL,
    ".shader": "ShaderImporter:\n  externalObjects: {}\n  defaultTextures: []\n"
    "  nonModifiableTextures: []\n" + _TAIL,
    ".hlsl": "ShaderIncludeImporter:\n  externalObjects: {}\n" + _TAIL,
    ".asmdef": "AssemblyDefinitionImporter:\n  externalObjects: {}\n" + _TAIL,
    "package.json": "PackageManifestImporter:\n  externalObjects: {}\n" + _TAIL,
    ".md": "TextScriptImporter:\n  externalObjects: {}\n" + _TAIL,
}
_FOLDER = "folderAsset: yes\nDefaultImporter:\n  externalObjects: {}\n" + _TAIL


def guid(path: str) -> str:
    """The GUID of the asset at `path` (POSIX, in the package): 32 hex digits, the same every
    build."""
    return hashlib.md5(f"{NAME}/{path}".encode()).hexdigest()


def meta(path: str, folder: bool = False) -> str:
    """The .meta text of the file or folder at `path`."""
    if folder:
        importer = _FOLDER
    else:
        name = path.rsplit("/", 1)[-1]
        key = name if name in _IMPORTERS else "." + name.rsplit(".", 1)[-1]
        importer = _IMPORTERS[key]
    return f"fileFormatVersion: 2\nguid: {guid(path)}\n{importer}"


class UnityPackage(EnginePackage):
    name = "unity"
    folder = NAME
    description = "a Unity UPM package: shaders, driver, ShaderGUI, asmdefs"
    targets = ("unity", "urp")

    def files(self, effects: list[BuiltEffect]) -> dict[str, bytes]:
        from swaygen.targets.unity.driver import (
            DRIVER_FILE,
            OVERRIDES_FILE,
            SHADER_GUI_FILE,
            generate_driver,
        )
        from swaygen.version import __version__

        text: dict[str, str] = {}
        shaders: list[tuple[str, str]] = []  # (effect, file name)
        for effect in sorted(effects, key=lambda e: e.name):
            for target in self.targets:
                for name in effect.files_of(target):
                    if f"Shaders/{name}" in text:
                        raise ValueError(f"two effects write Shaders/{name}")
                    text[f"Shaders/{name}"] = effect.read(name).decode("utf-8")
                    shaders.append((effect.name, name))
        scripts = generate_driver([e.manifest for e in sorted(effects, key=lambda e: e.name)])
        text["Runtime/SwaygenDriver.cs"] = scripts[DRIVER_FILE]
        text["Runtime/SwaygenOverrides.cs"] = scripts[OVERRIDES_FILE]
        text["Editor/SwaygenShaderGUI.cs"] = scripts[SHADER_GUI_FILE]
        text[f"Runtime/{RUNTIME_ASSEMBLY}.asmdef"] = _json(_asmdef(RUNTIME_ASSEMBLY))
        editor = _asmdef(EDITOR_ASSEMBLY)
        editor["references"] = [f"GUID:{guid(f'Runtime/{RUNTIME_ASSEMBLY}.asmdef')}"]
        editor["includePlatforms"] = ["Editor"]
        text[f"Editor/{EDITOR_ASSEMBLY}.asmdef"] = _json(editor)
        names = sorted({e.name for e in effects})
        text["package.json"] = _json(
            {
                "name": NAME,
                "version": __version__,
                "displayName": "swaygen effects",
                "description": (
                    "Vertex sway effects generated by swaygen ("
                    + ", ".join(names)
                    + "): built-in pipeline and URP shaders, a Shader Graph include, the "
                    "SwaygenDriver component that sets their per-frame inputs, and their "
                    "material inspector."
                ),
                "unity": UNITY,
                "keywords": ["swaygen", "shader", "wind", "foliage", "vertex animation"],
                "author": {"name": "swaygen"},
                "samples": [
                    {
                        "displayName": "Swaying field",
                        "description": "A field of swaying quads, a driver and a walking "
                        "player, set up by one script (SwayingField.cs).",
                        "path": SAMPLE,
                    }
                ],
            }
        )
        text["README.md"] = _readme(names, shaders)
        text["CHANGELOG.md"] = (
            "# Changelog\n\n"
            f"## [{__version__}]\n\n"
            f"- Generated by swaygen {__version__} for the effects: {', '.join(names)}.\n"
        )
        text["LICENSE.md"] = _LICENSE
        text[f"{SAMPLE}/README.md"] = _SAMPLE_README
        text[f"{SAMPLE}/SwayingField.cs"] = _sample_script(effects)
        for path in list(text):
            if not path.startswith("Samples~/"):
                text[path + ".meta"] = meta(path)
        folders = {p.rsplit("/", 1)[0] for p in text if "/" in p and not p.startswith("Samples~")}
        for folder in sorted(folders):
            text[folder + ".meta"] = meta(folder, folder=True)
        return {path: body.encode("utf-8") for path, body in sorted(text.items())}


def _asmdef(name: str) -> dict:
    """An assembly definition as Unity's inspector writes one (every field, defaults)."""
    return {
        "name": name,
        "rootNamespace": "Swaygen",
        "references": [],
        "includePlatforms": [],
        "excludePlatforms": [],
        "allowUnsafeCode": False,
        "overrideReferences": False,
        "precompiledReferences": [],
        "autoReferenced": True,
        "defineConstraints": [],
        "versionDefines": [],
        "noEngineReferences": False,
    }


def _json(data: dict) -> str:
    return json.dumps(data, indent=4) + "\n"


def _readme(names: list[str], shaders: list[tuple[str, str]]) -> str:
    rows = "\n".join(f"- `Shaders/{file}` ({effect})" for effect, file in shaders)
    return f"""# swaygen effects

Generated by swaygen from the effects {", ".join(names)}. Do not edit:
rebuild with `swaygen build` and `swaygen package unity`, which rewrite this folder (files you
add beside them are kept).

Add it with Package Manager: *+* > *Add package from disk...* > this folder's `package.json`.

- `Runtime/SwaygenDriver.cs`: add *Swaygen Driver* (Add Component > Swaygen) to one object in
  each scene: it sets the shaders' per-frame inputs (time, wind, players, shots) as global
  shader properties, reads a Directional WindZone, and picks the player/shot variants on its
  own copies of the materials (never on your material assets).
- `Runtime/SwaygenOverrides.cs`: *Swaygen Overrides*, one renderer's own parameter values.
- `Editor/SwaygenShaderGUI.cs`: the material inspector of the shaders.
{rows}
"""


_LICENSE = """# License

The shaders and scripts in this package were generated by swaygen from your effect sources;
they are yours, under the terms you choose for those sources.

swaygen itself, and the parts of this package's text it writes the same for every effect, are
under the MIT License: Permission is hereby granted, free of charge, to any person obtaining a
copy of this software and associated documentation files (the "Software"), to deal in the
Software without restriction, including without limitation the rights to use, copy, modify,
merge, publish, distribute, sublicense, and/or sell copies of the Software, and to permit
persons to whom the Software is furnished to do so, subject to the following conditions: The
above copyright notice and this permission notice shall be included in all copies or
substantial portions of the Software. THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF
ANY KIND, EXPRESS OR IMPLIED, INCLUDING BUT NOT LIMITED TO THE WARRANTIES OF MERCHANTABILITY,
FITNESS FOR A PARTICULAR PURPOSE AND NONINFRINGEMENT. IN NO EVENT SHALL THE AUTHORS OR
COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM, DAMAGES OR OTHER LIABILITY, WHETHER IN AN ACTION OF
CONTRACT, TORT OR OTHERWISE, ARISING FROM, OUT OF OR IN CONNECTION WITH THE SOFTWARE OR THE USE
OR OTHER DEALINGS IN THE SOFTWARE.
"""

_SAMPLE_README = """# Swaying field

Package Manager copies this sample into `Assets/Samples/`. Open an empty scene, add an empty
GameObject, add *Swaying Field* to it and press Play: it lays out a field of quads with a
material of a swaygen shader of the render pipeline the project draws with (the URP shader,
`swaygen/urp/<effect>`, when a Universal Render Pipeline asset is active in Graphics or Quality
settings; the built-in pipeline's, `swaygen/<effect>`, when none is), a *Swaygen Driver*, and a
sphere walking in a circle through the field as a player. Give the material a texture with
alpha (grass blades) in its inspector.
"""

# The "RenderPipeline" tag of each target's SubShader: what Unity matches against the active
# pipeline asset's `renderPipelineShaderTag` ("" for the built-in pipeline: no asset).
PIPELINE_TAGS = {"unity": "", "urp": "UniversalPipeline"}


def _sample_script(effects: list[BuiltEffect]) -> str:
    from swaygen.targets.unity.driver import plan_driver

    plan = plan_driver([e.manifest for e in effects])
    register = "        driver.Register(player);\n" if plan.array_sizes.get("players") else ""
    by_target = {
        target: sorted(
            s["name"]
            for e in effects
            for key, s in e.manifest.get("shaders", {}).items()
            if key == target
        )
        for target in PIPELINE_TAGS
    }
    every = sorted(name for names in by_target.values() for name in names)

    builtin_tag, urp_tag = PIPELINE_TAGS["unity"], PIPELINE_TAGS["urp"]

    def listed(names: list[str]) -> str:
        return ", ".join(json.dumps(s) for s in names)

    return f"""// The sample scene, set up by a script: a field of quads with a swaygen material, the
// driver, and a player walking through it. Generated by swaygen for: {", ".join(every)}.
using UnityEngine;
using UnityEngine.Rendering;
using Swaygen;

[AddComponentMenu("Swaygen/Samples/Swaying Field")]
public class SwayingField : MonoBehaviour
{{
    // The shaders of each pipeline: the built-in pipeline's, and URP's (their SubShader's
    // "RenderPipeline" tag, which Unity matches against the pipeline asset's shader tag).
    static readonly string[] BuiltInShaders = {{ {listed(by_target["unity"])} }};
    static readonly string[] UniversalShaders = {{ {listed(by_target["urp"])} }};

    public int rows = 20;
    public float spacing = 0.5f;
    Transform player;

    /// <summary>The tag of the render pipeline the project draws with: "" for the built-in
    /// pipeline, "UniversalPipeline" for URP (GraphicsSettings.currentRenderPipeline: the
    /// Quality level's pipeline asset, else the Graphics settings' one).</summary>
    public static string PipelineTag()
    {{
        RenderPipelineAsset pipeline = GraphicsSettings.currentRenderPipeline;
        return pipeline == null ? "" : pipeline.renderPipelineShaderTag;
    }}

    /// <summary>The first swaygen shader of that pipeline that the project has; null if none
    /// (another pipeline, or a build without that pipeline's target).</summary>
    public static Shader ShaderForPipeline(string tag)
    {{
        string[] names = tag == "{builtin_tag}" ? BuiltInShaders
            : tag == "{urp_tag}" ? UniversalShaders : new string[0];
        foreach (string name in names)
        {{
            Shader shader = Shader.Find(name);
            if (shader != null)
                return shader;
        }}
        return null;
    }}

    void Start()
    {{
        string tag = PipelineTag();
        Shader shader = ShaderForPipeline(tag);
        if (shader == null)
        {{
            Debug.LogWarning("swaying field: no swaygen shader for this render pipeline ("
                + (tag == "" ? "built-in" : tag) + "): build with its swaygen target (unity, urp)");
            return;
        }}
        Material material = new Material(shader);
        for (int x = 0; x < rows; x++)
        {{
            for (int z = 0; z < rows; z++)
            {{
                GameObject quad = GameObject.CreatePrimitive(PrimitiveType.Quad);
                quad.transform.SetParent(transform, false);
                quad.transform.localPosition = new Vector3(x * spacing, 0.5f, z * spacing);
                quad.GetComponent<Renderer>().sharedMaterial = material;
            }}
        }}
        player = GameObject.CreatePrimitive(PrimitiveType.Sphere).transform;
        SwaygenDriver driver = gameObject.AddComponent<SwaygenDriver>();
{register}    }}

    void Update()
    {{
        if (player == null)
            return;
        float t = Time.time * 0.3f;
        float r = rows * spacing * 0.35f;
        float c = rows * spacing * 0.5f;
        player.position = new Vector3(c + Mathf.Cos(t) * r, 0.5f, c + Mathf.Sin(t) * r);
    }}
}}
"""
