"""`world_normal`, `object_origin`, `uv1` and the model matrix `model` (issue 9): every target
computes what the IR says, under a model matrix that rotates, scales unevenly, mirrors and
translates, and the IR says what the formulas say."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest

from swaygen.compiler import compile_file
from swaygen.execute.gpu import (
    ir_offset,
    random_case,
    run_glsl,
    run_wgsl,
    world_positions,
)
from swaygen.execute.hlsl import run_probe
from swaygen.resources import PACKAGE_DIR
from swaygen.targets.godot.verify import run_godot
from swaygen.verify.programs import target_programs, target_values

TOL = 1e-4

# A bend about the pivot: the vertex's height above the object's origin along the world normal's
# side, scaled by the second UV set (a painted mask) and a channel bound from it.
SPEC = """
effect pivot {
  param k: float = 0.5 in [0, 2]
  channel tip = uv1.y
  let up = world - object_origin;
  displace = world_normal * (k * tip) + vec3(0.3 * up.y * uv1.x, 0.0, 0.2 * object_origin.x)
}
"""

# The model matrix itself: the object's up axis in world space (scaled with the object), a point
# on its stem at the vertex's height, the normal by the matrix (not its inverse transpose), and
# the bottom row (`.w` of a point: 1 for an affine model); a term reads `model` as any vertex value.
MODEL_SPEC = """
term stem_at(h: float) -> vec3 {
  transform_point(model, vec3(0, h, 0))
}

effect frame {
  param k: float = 0.5 in [0, 2]
  channel tip = uv1.y
  let up = transform_dir(model, vec3(0, 1, 0));
  let stem = stem_at(position.y);
  let tilt = model * vec4(normal, 1);
  displace = up * (k * tip) + (stem - world) * 0.25 + tilt.xyz * 0.1 + vec3(0, 0.05 * tilt.w, 0)
}
"""
TARGETS = ["glsl100", "glsl300es", "wgsl", "godot", "hlsl", "unity", "urp"]


def _rotation(axis, angle: float) -> np.ndarray:
    x, y, z = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    c, s = np.cos(angle), np.sin(angle)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + s * k + (1 - c) * k @ k


MODELS = {
    "rotated, scaled unevenly, translated": (
        _rotation([1, 2, 0.5], 0.9),
        np.diag([1.5, 0.7, 1.2]),
        [2.0, -1.0, 3.0],
    ),
    "mirrored": (_rotation([0, 1, 0], -0.6), np.diag([-1.0, 1.3, 0.8]), [-4.0, 0.5, 1.0]),
}


def model_case(variant: dict, model: tuple, rng, n: int = 256):
    """random_case with the model matrix translation x rotation x scale of `model`."""
    values, vertices = random_case(variant, rng, n=n)
    rotation, scale, translation = model
    m = np.eye(4)
    m[:3, :3] = rotation @ scale
    m[:3, 3] = translation
    values["model"] = m
    return values, vertices


def _formula(values: dict, vertices: dict, model: tuple) -> np.ndarray:
    """SPEC's displacement written out: the world normal by R S^-1 (the inverse transpose of
    R S), the pivot as the translation."""
    rotation, scale, translation = model
    world = vertices["position"] @ (rotation @ scale).T + translation
    normal = vertices["normal"] @ (rotation @ np.linalg.inv(scale)).T
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    k = values["k"][0]
    uv1 = vertices["uv1"]
    rest = np.c_[0.3 * (world[:, 1] - translation[1]) * uv1[:, 0], 0 * uv1[:, 0], 0 * uv1[:, 0]]
    rest[:, 2] = 0.2 * translation[0]
    return normal * (k * uv1[:, 1:2]) + rest


def _model_formula(values: dict, vertices: dict, model: tuple) -> np.ndarray:
    """MODEL_SPEC's displacement written out with A = R S and t the translation."""
    rotation, scale, translation = model
    a = rotation @ scale
    p, n = vertices["position"], vertices["normal"]
    world = p @ a.T + translation
    stem = np.c_[0 * p[:, 0], p[:, 1], 0 * p[:, 0]] @ a.T + translation
    tilt = n @ a.T + translation  # vec4(normal, 1): the translation is added too
    up = a[:, 1]  # A e_y
    k = values["k"][0]
    return up * (k * vertices["uv1"][:, 1:2]) + (stem - world) * 0.25 + tilt * 0.1 + [0, 0.05, 0]


def _compile(tmp_path_factory, name: str, text: str):
    path = tmp_path_factory.mktemp("vv") / f"{name}.sway"
    (ce,) = compile_file(path, targets=TARGETS, text=text)
    (cv,) = [v for v in ce.variants if v.variant.alpha == "discard"]
    manifest = ce.manifest()
    (mv,) = [v for v in manifest["variants"] if v["name"] == cv.name]
    return cv, mv, manifest


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    return _compile(tmp_path_factory, "pivot", SPEC)


@pytest.fixture(scope="module")
def compiled_model(tmp_path_factory):
    return _compile(tmp_path_factory, "frame", MODEL_SPEC)


def test_the_interface_asks_for_the_normal_and_the_second_uv_set(compiled):
    _cv, mv, manifest = compiled
    schema = json.loads((PACKAGE_DIR / "schema" / "manifest.schema.json").read_text("utf-8"))
    jsonschema.Draft202012Validator(schema).validate(manifest)
    (tip,) = manifest["channels"]
    assert (tip["attribute"], tip["source"], tip["written"]) == ("uv1", "uv1.y", "uv1.y")
    assert [(a["name"], a["location"]) for a in mv["attributes"]] == [
        ("position", 0),
        ("normal", 1),
        ("uv0", 3),
        ("uv1", 4),
    ]


def _every_target(cv, mv, values, vertices) -> dict[str, np.ndarray]:
    """Displaced world positions of one case from every target's emitted code."""
    got = {}
    for target in ("glsl100", "glsl300es"):
        files = cv.files[target]
        got[target] = run_glsl(files["vertex"][1], files["fragment"][1], mv, values, vertices)
    got["wgsl"] = run_wgsl(cv.files["wgsl"]["module"][1], mv, values, vertices)
    got["godot"] = run_godot(cv.files["godot"]["module"][1], mv, values, vertices)
    for target in ("hlsl", "unity", "urp"):
        labels, programs = target_programs(target, cv, mv)
        for label, program in zip(labels, programs, strict=True):
            uniforms = target_values(target, mv, values, program)
            got[f"{target}: {label}"] = run_probe(program, uniforms, vertices)[:, 0, :3]
    # GLSL ES 1.00, 3.00, Godot, WGSL, standalone HLSL, Unity's surface pass, URP's 7 passes
    assert len(got) == 13, sorted(got)
    return got


@pytest.mark.parametrize("model", list(MODELS))
def test_every_target_computes_the_ir_s_vertex_values(compiled, model):
    cv, mv, _manifest = compiled
    values, vertices = model_case(mv, MODELS[model], np.random.default_rng(21))
    expected = ir_offset(cv, mv, values, vertices)
    assert np.abs(expected - _formula(values, vertices, MODELS[model])).max() < 1e-9
    assert np.abs(expected).max() > 0.1
    displaced = world_positions(values, vertices, mv) + expected
    for what, positions in _every_target(cv, mv, values, vertices).items():
        err = np.abs(positions - displaced).max()
        assert err < TOL, f"{model}: {what}: max abs error {err:.2e}"


@pytest.mark.parametrize("model", list(MODELS))
def test_every_target_multiplies_by_the_model_matrix_as_the_ir(compiled_model, model):
    """`model * v`, transform_point and transform_dir: column vectors in every target (HLSL's
    mul(M, v), GLSL's and WGSL's M * v), the matrix each engine supplies."""
    cv, mv, _manifest = compiled_model
    values, vertices = model_case(mv, MODELS[model], np.random.default_rng(22))
    expected = ir_offset(cv, mv, values, vertices)
    assert np.abs(expected - _model_formula(values, vertices, MODELS[model])).max() < 1e-9
    assert np.abs(expected).max() > 0.1
    # the transposed matrix (a row-vector product) would be far off: the test can tell
    transposed = dict(values, model=values["model"].T)
    assert np.abs(ir_offset(cv, mv, transposed, vertices) - expected).max() > 0.1
    displaced = world_positions(values, vertices, mv) + expected
    for what, positions in _every_target(cv, mv, values, vertices).items():
        err = np.abs(positions - displaced).max()
        assert err < TOL, f"{model}: {what}: max abs error {err:.2e}"


def test_reading_the_model_matrix_passes_it_and_nothing_else(compiled_model):
    """The displacement takes the matrix (as for object_origin), no attribute is added for it,
    and Unity turns batching off (a batch's model matrix is the identity)."""
    cv, mv, _manifest = compiled_model
    assert [a["name"] for a in mv["attributes"]] == ["position", "normal", "uv0", "uv1"]
    glsl = cv.files["glsl300es"]["vertex"][1]
    assert "vec2 sway_uv, mat4 sway_model, vec2 sway_uv1) {" in glsl
    assert "(sway_model * vec4(0.0, 1.0, 0.0, 0.0)).xyz" in glsl
    assert "mul(sway_model, float4(0.0, 1.0, 0.0, 0.0)).xyz" in cv.files["hlsl"]["module"][1]
    (shader,) = (text for _name, text in cv.files["unity"].values())
    assert '"DisableBatching"="True"' in shader
