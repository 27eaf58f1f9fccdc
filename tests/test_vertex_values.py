"""`world_normal`, `object_origin` and `uv1` (issue 9): every target computes what the IR says,
under a model matrix that rotates, scales unevenly, mirrors and translates, and the IR says
what the formulas say."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest

from swaygen.compiler import compile_file
from swaygen.resources import PACKAGE_DIR
from swaygen.verify.gpu import (
    ir_offset,
    random_case,
    run_glsl,
    run_godot,
    run_wgsl,
    world_positions,
)
from swaygen.verify.hlsl import run_probe, target_programs, target_values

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


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    path = tmp_path_factory.mktemp("vv") / "pivot.sway"
    (ce,) = compile_file(
        path, targets=["glsl100", "glsl300es", "wgsl", "godot", "hlsl", "unity", "urp"], text=SPEC
    )
    (cv,) = [v for v in ce.variants if v.variant.alpha == "discard"]
    manifest = ce.manifest()
    (mv,) = [v for v in manifest["variants"] if v["name"] == cv.name]
    return cv, mv, manifest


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


@pytest.mark.parametrize("model", list(MODELS))
def test_every_target_computes_the_ir_s_vertex_values(compiled, model):
    cv, mv, _manifest = compiled
    values, vertices = model_case(mv, MODELS[model], np.random.default_rng(21))
    expected = ir_offset(cv, mv, values, vertices)
    assert np.abs(expected - _formula(values, vertices, MODELS[model])).max() < 1e-9
    assert np.abs(expected).max() > 0.1
    displaced = world_positions(values, vertices, mv) + expected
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
    # GLSL ES 1.00, 3.00, Godot, WGSL, standalone HLSL, Unity's surface pass, URP's 4 passes
    assert len(got) == 10, sorted(got)
    for what, positions in got.items():
        err = np.abs(positions - displaced).max()
        assert err < TOL, f"{model}: {what}: max abs error {err:.2e}"
