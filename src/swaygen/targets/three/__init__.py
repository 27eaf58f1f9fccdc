"""three.js: one ES module per effect (`<effect>.three.js`) that patches any built-in material.

`swayMaterial(material, options)` hooks the material's `onBeforeCompile`: it declares the
effect's uniforms, adds the displacement (GLSL ES 3.00, the `glsl` dialect) before three.js's
`#include <project_vertex>`, and returns the material with a MeshDepthMaterial and a
MeshDistanceMaterial patched the same way (shadows move). Each loop-size combination is one GLSL
chunk in the module; the module picks the smallest compiled size that holds what the options ask
for (as Unity's driver does). `createSwayDriver(materials)` writes the per-frame inputs.

Before <project_vertex>, three.js's `transformed` is the object-space position after morph
targets, skinning and the displacement map; <project_vertex> takes it to world space with
`modelMatrix * instanceMatrix * batchingMatrix` (each where it applies). The chunk composes
the same matrix, displaces in world space and takes the offset back with the inverse of its
3x3 (GLSL ES 3.00 has `inverse`; no extra uniform to keep in sync). With `normals
finite_difference` it also replaces three.js's view-space normal and its varyings. An effect
that reads the vertex colour declares `color` itself and turns `vertexColors` off: the
painted data never tints the material.

Validated without a browser: every chunk, with the call that three.js's vertex shader makes, is
compiled by glslang as a GLSL ES 3.00 vertex shader that declares the three.js built-ins it uses
(COLOR_CASES), errors mapped to lines of the .three.js file; and node parses the module (as
`node --check` does; every module of a run in one process) when node is on PATH.
"""

from __future__ import annotations

import re
import shutil
import time
from pathlib import Path
from typing import Any

from swaygen.back.keywords import glsl as glsl_words
from swaygen.back.keywords import three as three_words
from swaygen.back.package import EnginePackage
from swaygen.back.printer import Dialect
from swaygen.back.target import Limits, Output, Target
from swaygen.targets.glsl import GLSLDialect, GLSLTarget
from swaygen.validate.plugin import GLSLANG, Validator

THREE_VERSION = "0.187.0"

# What the module's chunks declare themselves (three.js's own names: back/keywords/three.py).
GENERATED = frozenset(
    """sway_world sway_position sway_normal sway_uv sway_world_position sway_object_position
    sway_color sway_offset sway_displacement sway_inverse_model sway_displaced_normal
    sway_world_normal sway_model""".split()
)


class ThreeTarget(Target):
    name = "three"
    description = (
        "three.js: one ES module per effect; swayMaterial() patches any built-in material "
        "(and its depth/distance materials) through onBeforeCompile, plus a small driver"
    )
    template_folder = "three"
    template_imports = (GLSLTarget,)
    outputs = (Output("module", "module.js.j2", ".three.js"),)
    entry_points: dict[str, str] = {}
    scope = "effect"
    keywords = glsl_words.WORDS | three_words.WORDS
    generated_names = GENERATED
    reserved_patterns = (*glsl_words.PATTERNS, *three_words.PATTERNS)
    engine_names = {"model": "modelMatrix", "view_projection": "(projectionMatrix * viewMatrix)"}
    # WebGL 2 guarantees 256 vertex uniform vectors; three.js's own uniforms (matrices, lights'
    # shadow matrices, ...) take some of them, so keep a margin.
    limits = Limits(
        vertex_uniform_vectors=224,
        fragment_uniform_vectors=192,
        reason="WebGL 2 (256, less three.js's own)",
        fragment_reason="WebGL 2 (224 fragment uniform vectors, less three.js's own)",
    )
    # A field's update pass lives inside the module (targets/three/field_pass.py: the GLSL ES
    # 3.00 pass in a RawShaderMaterial, run by the driver): no files of its own.
    field_pass_outputs = {}  # noqa: RUF012 (a ClassVar in Target)
    # the fragment outputs: in the material's fragment shader and its depth and distance
    # materials' (module.js.j2's FRAGMENT_CALL), fragment uniforms limited as WebGL 2's 224
    fragment_stage = True

    @property
    def dialect(self) -> Dialect:
        return GLSLDialect()

    def variant_keywords(self, effect, variant) -> list[str]:
        words = [f"{axis}={size}" for axis, size in variant.sizes]
        return words + ([f"quality={variant.quality}"] if effect.quality != ["full"] else [])

    def shader_info(self, effect) -> dict:
        table = [
            {"variant": v.name, "alpha": v.alpha, "sizes": dict(v.sizes)}
            | ({"quality": v.quality} if effect.quality != ["full"] else {})
            for v in effect.variants()
        ]
        return {
            "file": self.filenames(effect.name)["module"],
            "function": "swayMaterial",
            "driver": "createSwayDriver",
            "three": THREE_VERSION,
            "axes": {axis: sorted(sizes) for axis, sizes in effect.axes.items()},
            "variants": table,
        }

    def context(self, effect, iface) -> dict[str, Any]:
        import json

        from swaygen.ir.uniforms import TIME_PERIOD
        from swaygen.targets.three.field_pass import three_fields

        # three.js's attribute names ("uv" is the first uv set, as in three.js itself)
        channels = [
            {"name": c.name, "attribute": c.attribute, "components": c.components}
            for c in effect.channels
        ]
        return {
            "json": lambda v: json.dumps(v),
            "time_period": TIME_PERIOD,
            "channel_list": channels,
            "fields": three_fields(self, effect, iface.variant),
            # createSwayDriver's per-material wind filter (ir/wind_filter.py), or None
            "wind_filter": effect.wind_filter.manifest() if effect.wind_filter else None,
        }

    def package(self) -> EnginePackage:
        from swaygen.targets.three.package import PACKAGE

        return PACKAGE

    def verify_runner(self) -> str:
        return (
            "its chunks run inside three.js's materials (tests/test_three.py checks them in "
            "headless Chromium)"
        )

    def validators(self, options: dict[str, str]) -> list[Validator]:
        return [THREE_CHUNKS, THREE_NODE]

    def notices(self, options: dict[str, str]) -> list[str]:
        if shutil.which("node") is None:
            return ["three: node not on PATH, the .three.js modules' JavaScript is not parsed"]
        return []


# --- validation -------------------------------------------------------------------------------

BEGIN = re.compile(r"^\s*// sway-glsl-begin (\S+)\s*$")
END = re.compile(r"^\s*// sway-glsl-end\s*$")

# The three.js built-ins a chunk may use, declared as WebGLProgram's prefix and the chunks
# before <project_vertex> declare them (batching_pars_vertex, skinning_pars_vertex,
# morphtarget_pars_vertex, normal_pars_vertex).
STUB_HEAD = """#version 300 es
precision highp float;
precision highp int;
precision highp sampler2DArray;
{defines}
#define PI 3.141592653589793
#define saturate( a ) clamp( a, 0.0, 1.0 )
uniform mat4 modelMatrix;
uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform mat4 viewMatrix;
uniform mat3 normalMatrix;
uniform vec3 cameraPosition;
uniform bool isOrthographic;
in vec3 position;
in vec3 normal;
in vec2 uv;
#ifdef USE_TANGENT
in vec4 tangent;
#endif
#ifdef USE_INSTANCING
in mat4 instanceMatrix;
#endif
#if defined( USE_COLOR_ALPHA )
in vec4 color;
#elif defined( USE_COLOR )
in vec3 color;
#endif
#ifdef USE_SKINNING
in vec4 skinIndex;
in vec4 skinWeight;
uniform mat4 bindMatrix;
uniform mat4 bindMatrixInverse;
uniform highp sampler2D boneTexture;
mat4 getBoneMatrix( const in float i ) {{ return mat4( texelFetch( boneTexture, ivec2( int( i ), 0 ), 0 ), vec4( 0.0 ), vec4( 0.0 ), vec4( 1.0 ) ); }}
#endif
#ifdef USE_MORPHTARGETS
uniform float morphTargetBaseInfluence;
uniform float morphTargetInfluences[ MORPHTARGETS_COUNT ];
uniform sampler2DArray morphTargetsTexture;
vec4 getMorph( const in int vertexIndex, const in int morphTargetIndex, const in int offset ) {{
    return texelFetch( morphTargetsTexture, ivec3( vertexIndex, offset, morphTargetIndex ), 0 );
}}
#endif
#ifdef SWAY_VARYING_NORMAL
out vec3 vNormal;
#ifdef USE_TANGENT
out vec3 vTangent;
out vec3 vBitangent;
#endif
#endif
"""
# The cases three.js compiles: vertexColors turned on again by the user (three.js declares a
# vec4 or a vec3 `color`), the module's own `color` (vertexColors off), instanced, batched,
# skinned and morphed meshes, lit (view-space normal and its varyings, mirrored) or a depth pass.
COLOR_CASES = {
    "vec4 color": "#define USE_COLOR\n#define USE_COLOR_ALPHA",
    "vec3 color, instanced, tangents": "#define USE_COLOR\n#define USE_INSTANCING\n#define USE_TANGENT",
    "own color, batched, skinned, morphed, lit, tangents, mirrored": (
        "#define USE_BATCHING\n#define USE_SKINNING\n#define USE_MORPHTARGETS\n"
        "#define USE_MORPHNORMALS\n#define MORPHTARGETS_COUNT 2\n#define USE_TANGENT\n"
        "#define SWAY_VIEW_NORMAL\n#define SWAY_VARYING_NORMAL\n#define FLIP_SIDED"
    ),
    "own color, depth pass": "",
}


def extract_chunks(text: str) -> tuple[dict[str, tuple[int, list[str]]], list[tuple[int, str]]]:
    """The marked GLSL chunks of a .three.js module: name -> (1-based line of the chunk's first
    line, its lines), and problems (line, message)."""
    chunks: dict[str, tuple[int, list[str]]] = {}
    problems: list[tuple[int, str]] = []
    current: str | None = None
    start = 0
    body: list[str] = []
    for number, line in enumerate(text.splitlines(), 1):
        begin = BEGIN.match(line)
        if begin:
            if current is not None:
                problems.append((number, f"chunk `{begin.group(1)}` inside `{current}`"))
            current, start, body = begin.group(1), number + 1, []
        elif END.match(line):
            if current is None:
                problems.append((number, "sway-glsl-end without a begin"))
            else:
                chunks[current] = (start, body)
                current = None
        elif current is not None:
            body.append(line)
    if current is not None:
        problems.append((start - 1, f"chunk `{current}` is not closed"))
    if "call" not in chunks:
        problems.append((1, "no `call` chunk (the code added before <project_vertex>)"))
    if not any(name.startswith("group") for name in chunks):
        problems.append((1, "no `group` chunk (declarations and displacement)"))
    return chunks, problems


def stub_program(chunks: dict[str, tuple[int, list[str]]], group: str, defines: str) -> str:
    """A GLSL ES 3.00 vertex shader like three.js's: the group chunk at global scope, the call
    chunk in main() where three.js has it, before <project_vertex> (`transformed`, the
    batching, skinning and normal locals exist); `#line` keeps the .three.js line numbers."""
    start, body = chunks[group]
    call_start, call = chunks["call"]
    return "\n".join(
        [
            STUB_HEAD.format(defines=defines),
            f"#line {start}",
            *body,
            "void main() {",
            "#ifdef USE_BATCHING",
            "    mat4 batchingMatrix = mat4( 1.0 );",
            "#endif",
            "#ifdef USE_SKINNING",
            "    mat4 boneMatX = getBoneMatrix( skinIndex.x );",
            "    mat4 boneMatY = getBoneMatrix( skinIndex.y );",
            "    mat4 boneMatZ = getBoneMatrix( skinIndex.z );",
            "    mat4 boneMatW = getBoneMatrix( skinIndex.w );",
            "#endif",
            "    vec3 objectNormal = vec3( normal );",
            "#ifdef USE_TANGENT",
            "    vec3 objectTangent = vec3( tangent.xyz );",
            "#endif",
            "#ifdef SWAY_VIEW_NORMAL",
            "    vec3 transformedNormal = normalMatrix * objectNormal;",
            "#ifdef USE_TANGENT",
            "    vec3 transformedTangent = ( modelViewMatrix * vec4( objectTangent, 0.0 ) ).xyz;",
            "#endif",
            "#endif",
            "    vec3 transformed = vec3( position );",
            f"#line {call_start}",
            *call,
            "    gl_Position = projectionMatrix * modelViewMatrix * vec4( transformed, 1.0 );",
            "}",
            "",
        ]
    )


FRAGMENT_HEAD = """#version 300 es
precision highp float;
precision highp int;
#define saturate( a ) clamp( a, 0.0, 1.0 )
out highp vec4 pc_fragColor;
"""


def fragment_program(chunks: dict[str, tuple[int, list[str]]], name: str) -> str:
    """A stand-in for three.js's fragment shader with the fragment outputs (chunk `fs<group>`
    after <common>, `fscall` before <alphatest_fragment>, where `diffuseColor` is the
    material's colour), as the material and its depth and distance materials have them."""
    start, body = chunks[name]
    call_start, call = chunks["fscall"]
    return "\n".join(
        [
            FRAGMENT_HEAD,
            f"#line {start}",
            *body,
            "void main() {",
            "    vec4 diffuseColor = vec4( 1.0 );",
            f"#line {call_start}",
            *call,
            "    if ( diffuseColor.a < 0.5 ) discard;",
            "    pc_fragColor = diffuseColor;",
            "}",
            "",
        ]
    )


def field_program(chunks: dict[str, tuple[int, list[str]]], name: str) -> str:
    """A field's update pass stage (chunk `field<group>-<field>-vertex|fragment`) as three.js
    compiles it for a RawShaderMaterial with glslVersion GLSL3: `#version 300 es` first."""
    start, body = chunks[name]
    return "\n".join(["#version 300 es", f"#line {start}", *body, ""])


class ThreeChunks(Validator):
    """Every GLSL chunk of a .three.js module, inside a stand-in for three.js's vertex shader,
    compiled by glslang (COLOR_CASES: three.js's vec3 and vec4 vertex colours and the module's
    own, batched, skinned, morphed, lit and depth passes; `plugin.submit_glsl`), and each
    field's update pass, vertex and fragment, as three.js compiles them (`field_program`)."""

    name = "three-glsl"
    tools = {"three": "the check of the emitted three.js module", **GLSLANG}

    def warm_up(self):
        from swaygen.validate.plugin import warm_glslang

        return warm_glslang

    def prepare(self) -> str:
        from swaygen.validate.plugin import glslang_description

        return glslang_description()

    def plan(self, work, run) -> None:
        from swaygen.validate.glslang import GlslUnit
        from swaygen.validate.model import CheckResult, Finding
        from swaygen.validate.plugin import submit_glsl

        units: list[GlslUnit] = []
        owners: list[int] = []
        for w in work:
            module = Path(w.job.files["module"])
            chunks, problems = extract_chunks(w.texts["module"])
            if problems:
                findings = [Finding("three", module, ln, None, "error", m) for ln, m in problems]
                run.done(w.index, [CheckResult("three", module, False, findings, 0.0)])
                continue
            for group in (name for name in chunks if name.startswith("group")):
                for defines in COLOR_CASES.values():
                    units.append(GlslUnit("vertex", stub_program(chunks, group, defines), module))
                    owners.append(w.index)
            for name in (name for name in chunks if name.startswith("field")):
                units.append(GlslUnit(name.rsplit("-", 1)[1], field_program(chunks, name), module))
                owners.append(w.index)
            for name in (n for n in chunks if n.startswith("fs") and n != "fscall"):
                units.append(GlslUnit("fragment", fragment_program(chunks, name), module))
                owners.append(w.index)
        submit_glsl(run, units, owners, run.tmp / "three")


class NodeCheck(Validator):
    """node parses every module of the run as an ES module, in one process (js_syntax.cjs:
    what `node --check` does, per file): the JavaScript parses. Without node the check
    reports that it did not run (a warning on the file), never a silent pass."""

    name = "three-node"
    tools = {"node": "Node.js loading the emitted three.js module"}

    def prepare(self) -> str:
        node = shutil.which("node")
        return f"node ({node})" if node else "node not found: the JavaScript is not parsed"

    def identity(self) -> str:
        # A verdict reached without node must not be reused once node is there.
        return f"{self.name} node={shutil.which('node')}"

    def plan(self, work, run) -> None:
        if not work:
            return
        modules = [(Path(w.job.files["module"]), w.texts["module"]) for w in work]
        owners = [w.index for w in work]
        run.submit(owners, lambda: list(zip(owners, node_check(modules), strict=True)))


JS_SYNTAX = Path(__file__).with_name("js_syntax.cjs")


def node_check(modules: list[tuple[Path, str]]) -> list:
    """One CheckResult per (path, text): node's first syntax error in it, at its line."""
    import json
    import subprocess  # here: every command imports the targets, few run node

    from swaygen.validate.glslang import failure, output_tail
    from swaygen.validate.model import CheckResult, Finding

    node = shutil.which("node")
    if node is None:
        note = "node not on PATH: the module's JavaScript was not parsed (install nodejs)"
        return [
            CheckResult("node", m, True, [Finding("node", m, None, None, "warning", note)], 0.0)
            for m, _ in modules
        ]
    jobs = [{"file": str(module), "text": text} for module, text in modules]
    # SourceTextModule is behind this flag; --no-warnings drops the notice that it is
    # experimental (the only warning node prints here).
    args = [node, "--experimental-vm-modules", "--no-warnings", str(JS_SYNTAX)]
    start = time.perf_counter()
    verdicts = None
    try:
        proc = subprocess.run(
            args, input=json.dumps(jobs), capture_output=True, text=True, timeout=120
        )
        why = f"node's syntax check failed (exit {proc.returncode}): "
        why += output_tail(proc.stdout, proc.stderr)
        verdicts = json.loads(proc.stdout) if proc.returncode == 0 else None
    except (OSError, subprocess.TimeoutExpired) as exc:
        why = f"node's syntax check did not run: {exc}"
    except json.JSONDecodeError:
        pass
    seconds = (time.perf_counter() - start) / len(modules)  # amortised over the batch
    if not isinstance(verdicts, list) or len(verdicts) != len(modules):
        return [failure("node", module, why, seconds) for module, _ in modules]
    results = []
    for (module, _), verdict in zip(modules, verdicts, strict=True):
        if verdict["ok"]:
            results.append(CheckResult("node", module, True, [], seconds))
            continue
        finding = Finding("node", module, verdict["line"], None, "error", verdict["message"])
        results.append(CheckResult("node", module, False, [finding], seconds))
    return results


THREE_CHUNKS = ThreeChunks()
THREE_NODE = NodeCheck()
TARGETS = (ThreeTarget(),)
