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
and stops there before it reaches swaygen's code. Three are rewritten, in a temporary copy of
the library, into what FXC makes of them (REWRITES; each must match the library's text the
stated number of times, or the script stops): a C-style cast that truncates a vector
(`(float3)shAr`, SphericalHarmonics.hlsl); an implicit float3 -> half3 conversion of an `inout`
argument (DBuffer.hlsl); a `##` paste of a macro's name that FXC's preprocessor expands first
(UnityInstancing.hlsl, with INSTANCING_ON). The rest are reported, not rewritten: a combination
whose errors all lie in URP's files (probe volumes: ProbeVolume.hlsl's member functions that
change their struct, which Slang wants `[mutating]`, and more) is counted apart from one with an
error in the shader's own lines, and Slang 2026.12 crashes (SIGSEGV) on some programs with
DOTS_INSTANCING_ON, URP's own Lit.shader's too. `--control` compiles URP's own Lit.shader the
same way: what fails there is the library under Slang, not swaygen.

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
