"""Compile the shipped `.urp.shader` files against Unity's real URP ShaderLibrary with Slang.

CI cannot fetch URP, so the project's own checks compile the URP shaders against a stand-in
(`src/swaygen/targets/unity/urp_stub.hlsl`: glslang in `swaygen build`, Slang in
tests/test_urp_slang.py). This script is the check against URP itself: every pass of every
shipped `.urp.shader`, in every combination that `swaygen.targets.unity.slang.combinations`
picks (all of swaygen's own keyword combinations with URP's keywords at their defaults, then a
pairwise covering set over all of the pass's keyword sets, URP's and Unity's included), both
stages, to SPIR-V, with the macros Unity's compiler predefines (`slang.PREDEFINED`).

The library is not in this repository (its licence keeps it out): give the folder that holds
`Packages/com.unity.render-pipelines.core`, `.universal` and `.universal-config` (the three
packages, as a Unity project's `Packages/` or Library/PackageCache has them). The version used
is read from their package.json files and printed.

Slang is stricter than Unity's compilers (FXC, DXC) in places URP 17.2's library relies on,
and stops there before it reaches swaygen's code. Those places are rewritten, in a temporary copy
of the library, into what FXC makes of them (REWRITES; each must match the library's text the
stated number of times, or the script stops), in four kinds:
- FXC's preprocessor expands a macro argument before it pastes (`##`) or counts it; a conforming
  one (Slang's) does not: one more macro level, which expands it first (UnityInstancing.hlsl under
  INSTANCING_ON, EntityLighting.hlsl's lightmap arrays under DOTS_INSTANCING_ON, GBufferCommon.hlsl
  and GBufferOutput.hlsl with rendering layers or a shadow mask in the GBuffer pass);
- a property defined through itself (`#define unity_LightmapST ...(float4, unity_LightmapST)`,
  UniversalDOTSInstancing.hlsl): Slang (slangpy 0.43.1) expands the inner name again and crashes
  (SIGSEGV: `#define ID(a) a` and `#define foo ID(foo)` are enough); written out as FXC expands it;
- an `out` / `inout` argument of another type than the parameter's, which FXC converts and Slang
  refuses (DBuffer.hlsl, EntityLighting.hlsl, ProbeVolume.hlsl, GlobalIllumination.hlsl): the
  local in the parameter's type, or a copy in and out;
- a truncating vector cast (`(float3)shAr`, SphericalHarmonics.hlsl), and ProbeVolume.hlsl's
  member functions that change their struct, which Slang wants `[mutating]`.
What else fails is reported: a combination whose errors all lie in URP's files is counted apart
from one with an error in the shader's own lines, and a Slang crash apart from both. `--control`
compiles URP's own Lit.shader the same way: what fails there is the library under Slang, not
swaygen.

    python bench/urp_real_library.py --library /tmp/urp17.2 [--api vulkan] [--control]
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
_CORE = "Packages/com.unity.render-pipelines.core/ShaderLibrary/"
_URP = "Packages/com.unity.render-pipelines.universal/ShaderLibrary/"

# (file, text, replacement, how many times the text must occur)
REWRITES = [
    (
        _CORE + "SphericalHarmonics.hlsl",
        "SHEvalLinearL1(N, (float3)shAr, (float3)shAg, (float3)shAb)",
        "SHEvalLinearL1(N, shAr.xyz, shAg.xyz, shAb.xyz)",
        1,
    ),
    (
        _URP + "DBuffer.hlsl",
        "void ApplyDecalToSurfaceData(float4 positionCS, inout SurfaceData surfaceData, "
        "inout InputData inputData)\n{\n",
        "void ApplyDecalToSurfaceData(float4 positionCS, inout SurfaceData surfaceData, "
        "inout InputData inputData)\n{\n    half3 slangNormalWS = inputData.normalWS;\n",
        1,
    ),
    (_URP + "DBuffer.hlsl", "        inputData.normalWS,\n", "        slangNormalWS,\n", 2),
    (
        _URP + "DBuffer.hlsl",
        "#endif\n}\n#endif // UNIVERSAL_DBUFFER_INCLUDED",
        "#endif\n    inputData.normalWS = slangNormalWS;\n}\n#endif // UNIVERSAL_DBUFFER_INCLUDED",
        1,
    ),
]
# UnityInstancing.hlsl pastes a macro's name (`arr##Array` with arr UNITY_BUILTINS_WITH_
# WORLDTOOBJECTARRAY): FXC's preprocessor expands the argument first, a conforming one (Slang's)
# pastes the name and finds no `UNITY_BUILTINS_WITH_WORLDTOOBJECTARRAYArray`. One more macro
# level expands it first, as FXC does.
_INSTANCING = _CORE + "UnityInstancing.hlsl"
REWRITES += [
    (
        _INSTANCING,
        "UNITY_ACCESS_INSTANCED_PROP(UNITY_BUILTINS_WITH_WORLDTOOBJECTARRAY,",
        "SLANG_ACCESS_INSTANCED_PROP(UNITY_BUILTINS_WITH_WORLDTOOBJECTARRAY,",
        2,
    ),
    (
        _INSTANCING,
        "        #if UNITY_WORLDTOOBJECTARRAY_CB == 0\n"
        "            #define UNITY_BUILTINS_WITH_WORLDTOOBJECTARRAY unity_Builtins0\n",
        "        #define SLANG_ACCESS_INSTANCED_PROP(arr, var) UNITY_ACCESS_INSTANCED_PROP(arr, var)\n"
        "        #if UNITY_WORLDTOOBJECTARRAY_CB == 0\n"
        "            #define UNITY_BUILTINS_WITH_WORLDTOOBJECTARRAY unity_Builtins0\n",
        1,
    ),
]
# EntityLighting.hlsl under DOTS instancing (lightmap texture arrays) hands a macro a comma made
# by another macro (`SAMPLE_TEXTURE2D_LIGHTMAP(tex, smp, uv LIGHTMAP_SLICE_ARG_USE)`, the slice
# in `, slice`): FXC expands the arguments before it counts them, a conforming preprocessor
# counts 3 where SAMPLE_TEXTURE2D_ARRAY takes 4. The same one more macro level as above. And its
# GET_LIGHTMAP_SIZE gives Texture2DArray.GetDimensions float width and height with a uint slice
# count, which FXC converts and Slang refuses (an `out` argument is an l-value of the parameter's
# type): the slice count as a float.
_ENTITY_LIGHTING = _CORE + "EntityLighting.hlsl"
REWRITES += [
    (
        _ENTITY_LIGHTING,
        "#define SAMPLE_TEXTURE2D_LIGHTMAP SAMPLE_TEXTURE2D_ARRAY\n",
        "#define SLANG_CALL_EXPANDED(macro, args) macro args\n"
        "#define SAMPLE_TEXTURE2D_LIGHTMAP(...) "
        "SLANG_CALL_EXPANDED(SAMPLE_TEXTURE2D_ARRAY, (__VA_ARGS__))\n",
        1,
    ),
    (
        _ENTITY_LIGHTING,
        "uint _slices; tex.GetDimensions(width, height, _slices)",
        "float _slices; tex.GetDimensions(width, height, _slices)",
        1,
    ),
]
# UniversalDOTSInstancing.hlsl defines four built-in properties through themselves
# (`#define unity_LightmapST UNITY_ACCESS_DOTS_INSTANCED_PROP(float4, unity_LightmapST)`): the
# inner name must not expand again, and FXC's preprocessor does not, but Slang's (slangpy 0.43.1)
# expands it while it pre-expands the argument, recursing until it overflows the stack (SIGSEGV:
# `#define foo ID(foo)` with `#define ID(a) a` is enough). Each becomes the text FXC expands it to.
_DOTS_TYPESPEC = {"float4": "F16"}  # UnityDOTSInstancing.hlsl: UNITY_DOTS_INSTANCING_TYPESPEC_


def _dots_access(kind: str, name: str, default: str | None = None) -> str:
    """UNITY_ACCESS_DOTS_INSTANCED_PROP(kind, name) (or ..._WITH_CUSTOM_DEFAULT(kind, name,
    default)) as UnityDOTSInstancing.hlsl's macros expand it."""
    mode = f"{name}_DOTSInstancingOverrideMode"
    metadata = f"unity_DOTSInstancing{_DOTS_TYPESPEC[kind]}_Metadata{name}"
    load = f"LoadDOTSInstancedData_{kind}({default + ', ' if default else ''}{metadata})"
    return (
        f"( ({mode} == kDotsInstancedPropOverrideSupported) ? {load} "
        f": ({mode} == kDotsInstancedPropOverrideRequired) ? "
        f"LoadDOTSInstancedDataOverridden_{kind}({metadata}) : ({default or f'({kind})0'}) )"
    )


_UNIVERSAL_DOTS = _URP + "UniversalDOTSInstancing.hlsl"
REWRITES += [
    (
        _UNIVERSAL_DOTS,
        "#define unity_SpecCube0_HDR         UNITY_ACCESS_DOTS_INSTANCED_PROP_WITH_CUSTOM_DEFAULT("
        "float4, unity_SpecCube0_HDR, unity_DOTS_SpecCube0_HDR)\n",
        "#define unity_SpecCube0_HDR "
        + _dots_access("float4", "unity_SpecCube0_HDR", "unity_DOTS_SpecCube0_HDR")
        + "\n",
        1,
    ),
] + [
    (
        _UNIVERSAL_DOTS,
        f"#define {name:<27} UNITY_ACCESS_DOTS_INSTANCED_PROP(float4,   {name})\n",
        f"#define {name} {_dots_access('float4', name)}\n",
        1,
    )
    for name in ("unity_LightmapST", "unity_LightmapIndex", "unity_DynamicLightmapST")
]
# Probe volumes (PROBE_VOLUMES_L1/L2): ProbeVolume.hlsl's APVSample changes its own members in
# Decode() and Encode(), which FXC allows any member function and Slang only a `[mutating]` one;
# and four `out` / `inout` arguments of another type than the parameter's, which FXC converts
# (copy in, copy out) and Slang refuses: half3 locals handed to `out float3` parameters
# (ProbeVolume.hlsl's sampling offset, GlobalIllumination.hlsl's baked light) become float3 (half
# is float on desktop anyway), and Encode() hands EncodeSH_L2 float copies of its half members.
_PROBE_VOLUME = (
    "Packages/com.unity.render-pipelines.core/Runtime/Lighting/ProbeVolume/ProbeVolume.hlsl"
)
REWRITES += [
    (_PROBE_VOLUME, "\n    void Decode()\n", "\n    [mutating] void Decode()\n", 1),
    (_PROBE_VOLUME, "\n    void Encode()\n", "\n    [mutating] void Encode()\n", 1),
    (_PROBE_VOLUME, "\n    half3 offset;\n", "\n    float3 offset;\n", 1),
    (
        _PROBE_VOLUME,
        "            EncodeSH_L2(L0, L2_R, L2_G, L2_B, L2_C);\n",
        "            float3 l0 = L0; float4 l2R = L2_R, l2G = L2_G, l2B = L2_B; float3 l2C = L2_C;\n"
        "            EncodeSH_L2(l0, l2R, l2G, l2B, l2C);\n"
        "            L0 = l0; L2_R = l2R; L2_G = l2G; L2_B = l2B; L2_C = l2C;\n",
        1,
    ),
    (_URP + "GlobalIllumination.hlsl", "\n    half3 bakedGI;\n", "\n    float3 bakedGI;\n", 2),
]
# The GBuffer pass with rendering layers or a shadow mask (GBufferCommon.hlsl, GBufferOutput.hlsl):
# GBUFFER_IDX_AFTER pastes the name of a macro (`GBUFFER_IDX_AFTER_ ## x`, x another index
# macro) and DECL_SV_TARGET pastes a macro call (`SV_Target##idx`, idx GBUFFER_IDX_AFTER(...)),
# both expanded first by FXC only: one more macro level each.
REWRITES += [
    (
        _URP + "GBufferCommon.hlsl",
        "#define GBUFFER_IDX_AFTER(x) GBUFFER_IDX_AFTER_ ## x\n",
        "#define GBUFFER_IDX_AFTER(x) SLANG_GBUFFER_IDX_AFTER(x)\n"
        "#define SLANG_GBUFFER_IDX_AFTER(x) GBUFFER_IDX_AFTER_ ## x\n",
        1,
    ),
    (
        _URP + "GBufferOutput.hlsl",
        "#define DECL_SV_TARGET(idx) SV_Target##idx\n",
        "#define DECL_SV_TARGET(idx) SLANG_SV_TARGET(idx)\n#define SLANG_SV_TARGET(idx) SV_Target##idx\n",
        1,
    ),
]
PACKAGES = (
    "com.unity.render-pipelines.core",
    "com.unity.render-pipelines.universal",
    "com.unity.render-pipelines.universal-config",
)


def versions(library: Path) -> dict[str, str]:
    return {
        p: json.loads((library / "Packages" / p / "package.json").read_text())["version"]
        for p in PACKAGES
    }


def prepared(library: Path, into: Path) -> Path:
    """A copy of the library's three packages with REWRITES applied."""
    for p in PACKAGES:
        shutil.copytree(
            library / "Packages" / p,
            into / "Packages" / p,
            ignore=shutil.ignore_patterns("*.meta", "*.png", "*.cs", "Documentation~", "Tests"),
        )
    for name, old, new, count in REWRITES:
        path = into / name
        text = path.read_text("utf-8")
        if text.count(old) != count:
            sys.exit(f"{name}: expected {count} x {old!r}, found {text.count(old)}: another URP?")
        path.write_text(text.replace(old, new), "utf-8")
    return into


def _check(args: tuple[str, str, str]) -> list[dict]:
    from swaygen.targets.unity import slang

    shader, api, library = args
    return [
        {
            "shader": o.shader,
            "pass": o.program,
            "keywords": o.keywords,
            "ok": o.ok,
            "crashed": o.crashed,
            "errors": o.errors,
        }
        for o in slang.check_shader(Path(shader), api, library=Path(library), isolate=True)
    ]


def built_shaders(out: Path) -> list[Path]:
    subprocess.run(
        [
            sys.executable,
            "-m",
            "swaygen",
            "build",
            str(ROOT / "spec"),
            "-o",
            str(out),
            "--no-validate",
        ],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    return sorted(out.glob("*/*.urp.shader"))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--library", type=Path, required=True, help="folder holding Packages/")
    parser.add_argument("--api", default="vulkan", choices=["vulkan", "d3d11", "vulkan-mobile"])
    parser.add_argument("--control", action="store_true", help="also URP's own Lit.shader")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--shader", type=Path, action="append", help="these, not spec/'s")
    parser.add_argument("--json", type=Path, help="write every combination's outcome here")
    args = parser.parse_args()
    from swaygen.targets.unity import slang

    print(f"URP ShaderLibrary: {versions(args.library)}")
    print(f"compiler: {slang.slang_version()}, API {args.api}")
    print("predefined:", " ".join(f"{k}={v}" for k, v in slang.PREDEFINED[args.api].items()))
    print("  and per stage SHADER_STAGE_VERTEX / SHADER_STAGE_FRAGMENT, SHADER_TARGET")
    with tempfile.TemporaryDirectory(prefix="swaygen-urp-") as tmp:
        library = prepared(args.library, Path(tmp) / "lib")
        shaders = args.shader or built_shaders(Path(tmp) / "out")
        if args.control:
            shaders.append(
                library / "Packages/com.unity.render-pipelines.universal/Shaders/Lit.shader"
            )
        start = time.perf_counter()
        with ProcessPoolExecutor(args.jobs) as pool:
            results = list(pool.map(_check, [(str(s), args.api, str(library)) for s in shaders]))
        seconds = time.perf_counter() - start
        total = ours = theirs = crashed = 0
        report: list[dict] = []
        for shader, outcomes in zip(shaders, results, strict=True):
            passes: dict[str, list[int]] = {}
            where: dict[str, int] = {}  # library file -> failed combinations with an error there
            counts = {"compiled": 0, "shader": 0, "library": 0, "crashed": 0}
            for o in outcomes:
                files = {f for f in re.findall(r"--> (.+?):\d+:\d+", o["errors"])}
                own = str(shader) in files
                kind = (
                    "compiled"
                    if o["ok"]
                    else "crashed"
                    if o["crashed"]
                    else "shader"
                    if own
                    else "library"
                )
                o["kind"] = kind
                counts[kind] += 1
                row = passes.setdefault(o["pass"], [0, 0])
                row[0] += 1
                row[1] += o["ok"]
                if kind == "library":
                    for f in files:
                        name = f.split("/Packages/")[-1] if "/Packages/" in f else f
                        where[name] = where.get(name, 0) + 1
            total += len(outcomes)
            ours += counts["shader"]
            theirs += counts["library"]
            crashed += counts["crashed"]
            detail = ", ".join(f"{p} {c[1]}/{c[0]}" for p, c in passes.items())
            print(
                f"{shader.name}: {counts['compiled']} of {len(outcomes)} combinations compiled "
                f"({detail}); failed with an error in the shader's own lines: {counts['shader']}, "
                f"only in URP's library: {counts['library']}, Slang crashed: {counts['crashed']}"
            )
            for name, n in sorted(where.items(), key=lambda kv: -kv[1]):
                print(f"  URP library errors in {name}: {n} combinations")
            for o in [o for o in outcomes if o["kind"] == "shader"][:2]:
                print(f"  FAILED {o['pass']} {' '.join(o['keywords']) or '(no keywords)'}")
                print("    " + o["errors"][:1500].replace("\n", "\n    "))
            for kind in ("library", "crashed"):
                hit = [set(o["keywords"]) for o in outcomes if o["kind"] == kind]
                if hit:
                    common = set.intersection(*hit)
                    print(f"  keywords every '{kind}' combination has: {sorted(common)}")
            report += outcomes
        print(
            f"total: {total - ours - theirs - crashed} of {total} compiled; failed in the "
            f"shaders' own lines {ours}, only in URP's library {theirs}; Slang crashed {crashed}; "
            f"{seconds:.0f} s"
        )
        if args.json:
            args.json.write_text(json.dumps(report, indent=1), "utf-8")
        failed = ours
        return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
