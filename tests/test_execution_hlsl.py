"""The emitted HLSL and Unity ShaderLab code, compiled by glslang and run on naga + llvmpipe
(see swaygen.execute.hlsl), computes what the IR evaluator says."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from expected import shipped_specs

from swaygen.compiler import check_file, compile_file
from swaygen.execute.gpu import ir_displaced, random_case, world_positions
from swaygen.execute.hlsl import (
    Probe,
    compile_all,
    compile_probe,
    probe_source,
    run_probe,
)
from swaygen.targets.hlsl.verify import hlsl_probe
from swaygen.targets.unity.verify import unity_blocks, unity_probe, unity_values

ROOT = Path(__file__).resolve().parent.parent
TOL = 1e-4
# the shipped specs HLSL and Unity build, but those with texture parameters (spec/meadow.sway:
# this harness binds none; `swaygen verify` runs it on both, tests/test_meadow.py)
ALL_SPECS = [
    str(p.relative_to(ROOT))
    for p in shipped_specs("hlsl", "unity")
    if not any(u.is_texture for e in check_file(p) for u in e.uniforms)
]


def _case(variant: dict, rng: np.random.Generator):
    """random_case, with radii that reach some vertices and a non-trivial view-projection
    (so that the vertex entries' `mul(view_projection, ...)` is checked as well)."""
    values, vertices = random_case(variant, rng)
    for name in ("touch_radius", "shot_radius"):
        if name in values:
            values[name] = np.array([rng.uniform(1.0, 3.0)])
    for u in variant["uniforms"]:
        if u["semantic"] == "view_projection":
            values[u["name"]] = np.eye(4) + rng.uniform(-0.5, 0.5, (4, 4))
    return values, vertices


def _expected(cv, variant: dict, values: dict, vertices: dict) -> tuple[np.ndarray, np.ndarray]:
    """(displaced world positions, clip positions) from the IR evaluator, float64."""
    displaced = ir_displaced(cv, variant, values, vertices)
    vp = next(values[u["name"]] for u in variant["uniforms"] if u["semantic"] == "view_projection")
    clip = np.c_[displaced, np.ones(len(displaced))] @ vp.T
    return displaced, clip


def _check(got: np.ndarray, displaced: np.ndarray, clip: np.ndarray, what: str, outputs) -> None:
    moved = np.abs(displaced - got[:, 0, :3]).max()
    err_world = max(moved, np.abs(got[:, 0, 3] - 1.0).max())
    assert err_world < TOL, f"{what}: {outputs[0]}: max abs error {err_world:.2e}"
    err_clip = np.abs(got[:, 1, :] - clip).max()
    assert err_clip < TOL, f"{what}: {outputs[1]}: max abs error {err_clip:.2e}"


def _discard_variants(spec: str):
    (ce,) = compile_file(ROOT / spec, targets=["hlsl", "unity"])
    manifests = {v["name"]: v for v in ce.manifest()["variants"]}
    # the vertex stage is the same for both alpha modes
    return [(cv, manifests[cv.name]) for cv in ce.variants if cv.variant.alpha == "discard"]


@pytest.mark.parametrize("spec", ALL_SPECS)
def test_every_spec_agrees_with_the_ir_on_hlsl_and_unity(spec):
    """Standalone HLSL: world + sway_displacement(world, ...) and vert()'s clip position.
    Unity: the Surface Shader's vertex modifier, in the keyword combination of each variant
    (unity_ObjectToWorld, _Time.y, unity_WorldToObject back to object space), and the clip
    position of the entry point Unity's generator would write (UNITY_MATRIX_VP)."""
    variants = _discard_variants(spec)
    jobs: list[tuple[str, object, dict, Probe]] = []
    for cv, mv in variants:
        entry = mv["entry_points"]["hlsl"]["vertex"]
        jobs.append((f"{cv.name}.hlsl", cv, mv, hlsl_probe(cv.files["hlsl"]["module"][1], entry)))
        blocks = unity_blocks(cv.files["unity"]["module"][1], mv["keywords"]["unity"])
        assert len(blocks) == 1  # one Surface Shader program (Unity generates the passes)
        for i, (entry, source) in enumerate(blocks):
            jobs.append(
                (f"{cv.name}.shader block {i} ({entry})", cv, mv, unity_probe(source, entry))
            )
    compiled = compile_all([job[3] for job in jobs])
    rng = np.random.default_rng(13)
    cases = {cv.name: _case(mv, rng) for cv, mv in variants}
    for (what, cv, mv, _probe), program in zip(jobs, compiled, strict=True):
        values, vertices = cases[cv.name]
        displaced, clip = _expected(cv, mv, values, vertices)
        moved = np.abs(displaced - world_positions(values, vertices, mv)).max()
        assert moved > 1e-2, "the random case must actually displace vertices"
        uniforms = unity_values(mv, values) if ".shader" in what else values
        got = run_probe(program, uniforms, vertices)
        _check(got, displaced, clip, what, program.outputs)


def test_matrix_byte_layout():
    """The finding the harness relies on: HLSL's default (column_major) float4x4, through
    glslang and naga, reads a matrix written column by column so that mul(M, v) == M @ v;
    `row_major` reads the same bytes as the transpose."""
    rng = np.random.default_rng(5)
    m = rng.uniform(-2, 2, (4, 4))
    vertices = {
        "position": rng.uniform(-2, 2, (64, 3)),
        "normal": np.zeros((64, 3)),
        "color": np.zeros((64, 4)),
        "uv0": np.zeros((64, 2)),
    }
    p = np.c_[vertices["position"], np.ones(64)]
    outputs = ("mul(M, float4(position, 1))", "M[0] (first row)")
    for qualifier, expected in (("", m), ("row_major ", m.T)):
        source = probe_source(
            f"{qualifier}float4x4 M;\n",
            [],
            ["mul(M, float4(sway_probe_v.position.xyz, 1.0))", "M[0]"],
        )
        program = compile_probe(Probe(source, outputs))
        assert program.members["M"].hlsl_column_major is (qualifier == "")
        got = run_probe(program, {"M": m}, vertices)
        assert np.abs(got[:, 0] - p @ expected.T).max() < 1e-5, qualifier or "column_major"
        assert np.abs(got[:, 1] - expected[0]).max() < 1e-6, qualifier or "column_major"


def test_emitted_matrices_are_hlsl_column_major():
    """model / view_projection (and Unity's unity_ObjectToWorld / UNITY_MATRIX_VP) get HLSL's
    default column_major layout, matching the manifest's column-major convention."""
    (cv, mv), *_ = _discard_variants("spec/thesis/wind.sway")
    entry = mv["entry_points"]["hlsl"]["vertex"]
    probes = [hlsl_probe(cv.files["hlsl"]["module"][1], entry)]
    shader = cv.files["unity"]["module"][1]
    probes += [unity_probe(s, e) for e, s in unity_blocks(shader, mv["keywords"]["unity"])]
    matrices = {
        name: m.hlsl_column_major
        for program in compile_all(probes)
        for name, m in program.members.items()
        if m.floats == 16
    }
    assert matrices == {
        "model": True,
        "view_projection": True,
        "unity_ObjectToWorld": True,
        "unity_WorldToObject": True,  # the vertex modifier hands Unity object space
        "UNITY_MATRIX_VP": True,
    }


# Every builtin and vertex value the language has, including those no shipped spec uses
# (floor abs sign pow min clamp mix normalize cross step, normal, uv, position, a sum).
BUILTINS_SPEC = """
effect builtins {
  param stiffness: float = 1 in [0.2, 5]
  input time: float @time
  input wind: vec4 @wind
  input probe: vec4[n] @probe
  variants {
    alpha: discard
    n: 1, 3
  }
  let a = floor(world * 1.7) + abs(position) * sign(normal - 0.2);
  let b = pow(color.rgb + 0.1, vec3(1.3, 0.7, 2.1)) + min(world, position)
    + clamp(normal, -0.5, 0.4);
  let c = mix(world, normal, uv.x) + normalize(normal + vec3(0.01, 0, 0)) + cross(world, normal);
  let d = vec3(step(0.3, uv.y), smoothstep(0.2, 0.9, uv.x), max(time * wind.w, 1))
    * fract(-world.x * 3);
  let e = sum i in n {
    probe[i].xyz * cos(dot(world.xy, probe[i].zw)) - vec3(exp(-distance(world, probe[i].xyz)))
  };
  displace = (a + b + c + d + e) / stiffness
}
"""


def test_every_builtin_agrees_with_the_ir_on_hlsl_and_unity(tmp_path):
    (ce,) = compile_file(tmp_path / "builtins.sway", targets=["hlsl", "unity"], text=BUILTINS_SPEC)
    manifests = {v["name"]: v for v in ce.manifest()["variants"]}
    rng = np.random.default_rng(17)
    for cv in ce.variants:
        mv = manifests[cv.name]
        values, vertices = _case(mv, rng)
        displaced, clip = _expected(cv, mv, values, vertices)
        blocks = unity_blocks(cv.files["unity"]["module"][1], mv["keywords"]["unity"])
        entry = mv["entry_points"]["hlsl"]["vertex"]
        probes = [hlsl_probe(cv.files["hlsl"]["module"][1], entry)]
        probes += [unity_probe(source, entry) for entry, source in blocks]
        for i, program in enumerate(compile_all(probes)):
            uniforms = unity_values(mv, values) if i else values
            got = run_probe(program, uniforms, vertices)
            _check(got, displaced, clip, f"{cv.name} probe {i}", program.outputs)
