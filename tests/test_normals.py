"""`normals finite_difference`: the vertex stage recomputes the normal of the displaced surface.

Checked two ways on the software GPUs (GLSL ES and the Godot shader's vertex() on Mesa, WGSL on
naga + llvmpipe, the standalone HLSL and the Unity / URP programs through glslang -> SPIR-V -> llvmpipe):
- against geometry: a linear displacement d(w) = A w maps the surface through I + A, so the new
  normal is (I + A)^-T n_world exactly, and finite differences of a linear map are exact;
- against the IR: for the shipped cloth, the same construction evaluated in float64 by the IR
  evaluator.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from swaygen.compiler import compile_file
from swaygen.diagnostics import SwayError
from swaygen.execute.gpu import (
    PROBE,
    ir_displaced,
    random_case,
    random_model,
    run_glsl,
    run_wgsl,
)
from swaygen.execute.hlsl import run_probe
from swaygen.targets.godot.verify import run_godot
from swaygen.verify.programs import target_programs, target_values

ROOT = Path(__file__).resolve().parent.parent
TARGETS = ["hlsl", "unity", "urp", "glsl100", "glsl300es", "wgsl", "godot"]
# float32 rounding: positions up to ~7 units from the origin (ulp 4.8e-7) differenced over
# edges 0.005-0.02 long (epsilon 0.01 through model scales 0.5-2) are good to ~1e-4; measured
# up to 1.3e-4 (the shear, mirrored) and 1.5e-5 (the cloth).
TOL = 5e-4

SHEAR = """
effect shear {
  param k: float = 0.3 in [0, 1]
  displace = vec3(k * world.y, 0.5 * world.x, 0.2 * world.z)
  normals finite_difference
}
"""

# The harness's displacement probe, writing the displaced normal instead of the position.
_WGSL_NORMAL_PROBE = PROBE.replace(
    "    sway_probe_out[k] = vec4<f32>(world + d, 1.0);",
    "    let n = sway_displaced_normal(world, v.position.xyz, v.normal.xyz, v.color, v.uv.xy, "
    "object.model, d);\n    sway_probe_out[k] = vec4<f32>(n, 0.0);",
)
assert _WGSL_NORMAL_PROBE != PROBE


def _normalize(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _model(variant: dict, values: dict) -> np.ndarray:
    return next(values[u["name"]] for u in variant["uniforms"] if u["semantic"] == "model")


def ir_normals(cv, variant: dict, values: dict, vertices: dict, epsilon: float) -> np.ndarray:
    """The templates' construction in float64 on the IR evaluator: tangents perpendicular to
    the mesh normal, the displaced surface's edge vectors, their cross product."""
    n = _normalize(vertices["normal"])
    helper = np.where(np.abs(n[:, 1:2]) < 0.9, [0.0, 1.0, 0.0], [1.0, 0.0, 0.0])
    t = _normalize(np.cross(helper, n)) * epsilon
    b = np.cross(n, t)
    centre = ir_displaced(cv, variant, values, vertices)
    along_t = ir_displaced(cv, variant, values, {**vertices, "position": vertices["position"] + t})
    along_b = ir_displaced(cv, variant, values, {**vertices, "position": vertices["position"] + b})
    handed = np.sign(np.linalg.det(_model(variant, values)[:3, :3]))
    return _normalize(np.cross(along_t - centre, along_b - centre)) * handed


def target_normals(
    cv, variant: dict, values: dict, vertices: dict, positions: dict | None = None
) -> dict[str, np.ndarray]:
    """World-space displaced normals from every target's emitted code (and, into `positions`,
    the displaced world positions of the HLSL, Unity and URP programs)."""
    got = {}
    for target in ("glsl100", "glsl300es"):
        vert, frag = (cv.files[target][stage][1] for stage in ("vertex", "fragment"))
        got[target] = run_glsl(vert, frag, variant, values, vertices, varying="sway_normal")
    got["godot"] = run_godot(cv.files["godot"]["module"][1], variant, values, vertices, normal=True)
    got["wgsl"] = run_wgsl(
        cv.files["wgsl"]["module"][1], variant, values, vertices, probe=_WGSL_NORMAL_PROBE
    )[:, :3]
    for target in ("hlsl", "unity", "urp"):
        _labels, compiled = target_programs(target, cv, variant, normal=True)
        for k, program in enumerate(compiled):
            name = target if target == "hlsl" else f"{target} block {k}"
            out = run_probe(program, target_values(target, variant, values, program), vertices)
            got[name] = out[:, 2, :3]
            if positions is not None:
                positions[name] = out[:, 0, :3]
    return got


def _shear_case(mirrored: bool):
    (ce,) = compile_file("shear.sway", targets=TARGETS, text=SHEAR)
    (cv,) = [cv for cv in ce.variants if cv.variant.alpha == "discard"]
    (variant,) = [v for v in ce.manifest()["variants"] if v["name"] == cv.name]
    rng = np.random.default_rng(7 if mirrored else 3)
    values, vertices = random_case(variant, rng, n=256)
    model = random_model(rng)
    if mirrored:
        model[:, 0] *= -1  # a mirrored instance: det < 0
    values[next(u["name"] for u in variant["uniforms"] if u["semantic"] == "model")] = model
    return ce, cv, variant, values, vertices


@pytest.mark.parametrize("mirrored", [False, True], ids=["plain", "mirrored"])
def test_a_linear_displacement_gets_the_exact_normal_on_every_target(mirrored):
    ce, cv, variant, values, vertices = _shear_case(mirrored)
    k = float(np.ravel(values["k"])[0])
    a = np.array([[0.0, k, 0.0], [0.5, 0.0, 0.0], [0.0, 0.0, 0.2]])
    m3 = _model(variant, values)[:3, :3]
    world_normal = _normalize(vertices["normal"] @ np.linalg.inv(m3))  # M^-T n, row vectors
    expected = _normalize(world_normal @ np.linalg.inv(np.eye(3) + a))  # (I + A)^-T n
    # the IR construction itself is the geometry (float64)
    ir = ir_normals(cv, variant, values, vertices, ce.effect.normals.epsilon)
    assert np.abs(ir - expected).max() < 1e-9
    got = target_normals(cv, variant, values, vertices)
    assert sorted(got) == [
        "glsl100",
        "glsl300es",
        "godot",
        "hlsl",
        "unity block 0",
        "urp block 0",
        "urp block 1",
        "urp block 2",
        "urp block 3",
        "urp block 4",
        "urp block 5",
        "urp block 6",
        "wgsl",
    ]
    for name, normals in got.items():
        err = np.abs(normals - expected).max()
        assert err < TOL, f"{name}: max abs error {err:.2e} against (I + A)^-T n"


def test_the_shipped_cloth_normals_agree_with_the_ir_on_every_target():
    (ce,) = compile_file(ROOT / "spec/cloth.sway", targets=TARGETS)
    assert ce.effect.normals.epsilon == 0.01
    manifests = {v["name"]: v for v in ce.manifest()["variants"]}
    cv = next(cv for cv in ce.variants if cv.name == "cloth_discard_s4")
    variant = manifests[cv.name]
    rng = np.random.default_rng(11)
    values, vertices = random_case(variant, rng, n=256)
    values["shot_radius"] = np.array([2.0])  # shots that reach the vertices
    expected = ir_normals(cv, variant, values, vertices, 0.01)
    # the displacement really turns the normals (else the comparison proves little)
    world_normal = _normalize(vertices["normal"] @ np.linalg.inv(_model(variant, values)[:3, :3]))
    turned = np.degrees(np.arccos(np.clip((expected * world_normal).sum(1), -1, 1)))
    assert np.median(turned) > 1 and turned.max() > 20
    positions: dict[str, np.ndarray] = {}
    for name, normals in target_normals(cv, variant, values, vertices, positions).items():
        err = np.abs(normals - expected).max()
        assert err < TOL, f"{name}: max abs error {err:.2e} against the IR"
    # the URP passes' displaced positions too (test_execution_hlsl runs HLSL and Unity only)
    displaced = ir_displaced(cv, variant, values, vertices)
    assert len(positions) == 9  # hlsl, unity block 0, urp blocks 0-6
    for name, got in positions.items():
        assert np.abs(got - displaced).max() < 1e-4, name


def test_the_manifest_says_how_normals_are_made():
    (ce,) = compile_file("shear.sway", text=SHEAR.replace("difference", "difference(0.002)"))
    manifest = ce.manifest()
    assert manifest["normals"] == {
        "method": "finite_difference",
        "epsilon": 0.002,
        "epsilon_space": "object",
        "varying": "sway_normal",
    }
    variant = manifest["variants"][0]
    assert [a["name"] for a in variant["attributes"]] == ["position", "normal", "uv0"]
    assert variant["varyings"][-1] == {
        "name": "sway_normal",
        "type": "vec3",
        "location": 2,
        "meaning": "displaced_normal",
    }
    kept = compile_file("keep.sway", text=SHEAR.replace("finite_difference", "keep"))
    assert kept[0].manifest()["normals"] == {"method": "keep"}
    assert "sway_displaced_normal" not in kept[0].variants[0].files["glsl300es"]["vertex"][1]


@pytest.mark.parametrize(
    ("statement", "message"),
    [
        (
            "normals finite_diference",
            "bad.sway:5:3: error: unknown normals method `finite_diference`",
        ),
        ("normals keep(0.1)", "bad.sway:5:16: error: `normals keep` takes no step size"),
        (
            "normals finite_difference(0)",
            "bad.sway:5:29: error: the finite-difference step must be a constant number in (0, 1]",
        ),
        (
            "normals finite_difference(2)",
            "bad.sway:5:29: error: the finite-difference step must be a constant number in (0, 1]",
        ),
        # a parameter is not a constant: the step is in the shader's code
        ("normals finite_difference(k)", "bad.sway:5:29: error: unknown name `k`"),
        (
            "normals keep\n  normals finite_difference",
            "bad.sway:6:3: error: `normals` is given twice",
        ),
    ],
)
def test_bad_normals_statements_are_clear_errors(statement, message):
    source = SHEAR.replace("normals finite_difference", statement)
    with pytest.raises(SwayError) as caught:
        compile_file("bad.sway", text=source)
    assert str(caught.value).splitlines()[0] == message
