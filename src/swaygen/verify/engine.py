"""`swaygen verify`: run every target's emitted code on the software GPUs and compare the
displaced world positions with the IR evaluator, vertex by vertex, within the error bound of
swaygen.verify.accuracy.

How each target runs is the target's own (`Target.verify_runner`, in its package's
verify.py; the test suite's execution checks use the same runners): GLSL ES and Godot on Mesa
(moderngl), WGSL through wgpu (naga, llvmpipe), HLSL and Unity through glslang (HLSL ->
SPIR-V), spirv-val and wgpu (swaygen.execute.hlsl). A target without a runner says why, and
verify prints it (three.js: its chunks run inside three.js's own shaders).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from swaygen.back.target import VerifyRunner
from swaygen.execute.gpu import BoundTexture, random_model, texture_pattern, vertex_values
from swaygen.ir.evaluate import evaluate_with_error
from swaygen.ir.uniforms import INPUT_RANGES, VERTEX_RANGES
from swaygen.targets import REGISTRY
from swaygen.verify import accuracy

# The scene of a case: a mesh SCENE metres across around an origin up to FAR metres out
# (within VERTEX_RANGES), players and shots among its vertices.
SCENE = 2.0
FAR = 1e4
assert FAR <= VERTEX_RANGES["world"][1]


@dataclass
class Row:
    """One target and variant: the worst over its cases and programs."""

    effect: str
    variant: str
    target: str
    vertices: int = 0  # compared, over all cases and programs
    max_abs: float = 0.0  # max |GPU - IR| of a displaced world coordinate (m)
    max_rel: float = 0.0  # max_abs over the case's largest |IR offset|
    ratio: float = 0.0  # max |GPU - IR| / bound (pass: <= 1)
    unbounded: int = 0  # vertices where the analysis gives no bound (a division by ~0, say)
    worst: str = ""  # which vertex, where, by how much
    skipped: str = ""  # why this target did not run this variant (it cannot bind its textures)

    @property
    def ok(self) -> bool:
        return self.ratio <= 1.0


def _uniform_named(mv: dict, semantic: str) -> str | None:
    return next((u["name"] for u in mv["uniforms"] if u["semantic"] == semantic), None)


def sample_case(
    mv: dict, rng: np.random.Generator, n: int = 256, samplers: dict | None = None
) -> tuple[dict, dict]:
    """Uniform values and vertices for one variant (its manifest entry): parameters uniform
    within their declared ranges (without one: the default), standard inputs within
    INPUT_RANGES (ir/uniforms.py), the mesh a few metres across around an origin up to FAR
    from the world's, players and shots among its vertices, hit times up to 20 s back on the
    same clock. Inputs with custom semantics get [-2, 2]. A texture parameter (`samplers`:
    name -> its Sampler) is a smooth RGBA8 pattern of 8 x 8 texels (execute.gpu.texture_pattern)."""
    origin = rng.uniform(-1, 1, 3) * 10 ** rng.uniform(0, np.log10(FAR))
    t = rng.uniform(*INPUT_RANGES["time"][0])
    values: dict[str, np.ndarray] = {}
    for u in mv["uniforms"]:
        name, semantic, ty = u["name"], u["semantic"], u["type"]
        if ty == "texture2d":
            if samplers and name in samplers:
                s = samplers[name]
                texels = texture_pattern(8, 8, int(rng.integers(0, 1000)))
                values[name] = BoundTexture(texels, s.filter, s.wrap)
            continue
        size = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4}.get(ty)
        if semantic == "model":
            model = random_model(rng)
            model[:3, 3] = origin
            values[name] = model
        elif semantic == "view_projection":
            values[name] = np.eye(4)  # clip position = displaced world position
        elif semantic == "time":
            values[name] = np.array([t])
        elif u["kind"] == "param":
            values[name] = _param(u, rng, size)
        elif semantic in INPUT_RANGES:
            ranges = INPUT_RANGES[semantic]
            count = u["count"] if u["array"] else 1
            v = np.stack([rng.uniform(lo, hi, count) for lo, hi in _finite(ranges)], axis=1)
            if semantic in ("player_position", "shot_position"):
                v[:, :3] = origin + rng.uniform(-SCENE, SCENE, (count, 3))
            if semantic == "shot_position":
                v[:, 3] = t - rng.uniform(0, 20, count)
            if semantic == "shot_vector":
                d = rng.normal(size=(count, 3))
                v[:, :3] = d / np.linalg.norm(d, axis=1, keepdims=True)
            values[name] = v if u["array"] else v[0, :size]
        elif u.get("default") is not None:
            values[name] = np.atleast_1d(np.asarray(u["default"], dtype=np.float64))
        else:
            shape = (u["count"], 4) if u["array"] else (size,)
            values[name] = rng.uniform(-2, 2, shape)
    normal = rng.normal(size=(n, 3))
    vertices = {
        "position": rng.uniform(-SCENE, SCENE, (n, 3)),
        "normal": normal / np.linalg.norm(normal, axis=1, keepdims=True),
        "color": rng.uniform(*VERTEX_RANGES["color"], (n, 4)),
        "uv0": rng.uniform(*VERTEX_RANGES["uv"], (n, 2)),
    }
    # drawn last, so the cases of effects that do not read the second UV set stay as they were
    vertices["uv1"] = rng.uniform(*VERTEX_RANGES["uv1"], (n, 2))
    return values, vertices


def _finite(ranges):
    """An unused component (ASSUMED_RANGE) gets [-1, 1]: any finite value does."""
    return [(lo, hi) if hi - lo < 1e6 else (-1.0, 1.0) for lo, hi in ranges]


def _param(u: dict, rng: np.random.Generator, size: int) -> np.ndarray:
    if u.get("range"):
        lo, hi = u["range"]
        return rng.uniform(lo, hi, size)
    return np.broadcast_to(np.asarray(u["default"], dtype=np.float64), (size,)).copy()


def _ir(cv, mv: dict, values: dict, vertices: dict) -> tuple[np.ndarray, ...]:
    """(world, IR offset, the world's and the offset's float32 error bounds), float64."""
    model = values[_uniform_named(mv, "model")]
    vertex = vertex_values(values, vertices, mv)
    textures = {k: v.data() for k, v in values.items() if isinstance(v, BoundTexture)}
    uniforms = {
        k: (v if np.ndim(v) == 2 else np.ravel(v))
        for k, v in values.items()
        if not isinstance(v, BoundTexture)
    }
    uniforms.update(textures)
    errors = {
        "world": accuracy.world_error(model, vertices["position"]),
        "world_normal": accuracy.world_normal_error(model, vertices["normal"]),
    }
    offset, e_offset = evaluate_with_error(
        cv.reference or cv.displacement, uniforms, vertex, accuracy.rule_for(errors, textures)
    )
    world, e_world = vertex["world"], errors["world"]
    return world, offset, e_world, e_offset


def bound(target: str, model: np.ndarray, world, offset, e_world, e_offset) -> np.ndarray:
    """The error bound of a displaced world position `world + offset` computed by `target`."""
    displaced = world + offset
    tol = e_world + e_offset + accuracy.U * np.abs(displaced)
    round_trip = runner(target).round_trip
    if round_trip is not None:
        moved = displaced if round_trip == "displaced" else offset
        tol = tol + accuracy.transform_round_trip(model, moved, displaced)
    return tol


def runner(target: str) -> VerifyRunner:
    """The target's runner; a target that has none is not passed here (split_runnable)."""
    found = REGISTRY[target].verify_runner()
    if isinstance(found, str):
        raise ValueError(f"{target} is not run by verify: {found}")
    return found


def split_runnable(targets: Sequence[str]) -> tuple[list[str], dict[str, str]]:
    """(the targets verify runs, {target: why it does not} for the others), in order."""
    run, not_run = [], {}
    for target in targets:
        found = REGISTRY[target].verify_runner()
        if isinstance(found, str):
            not_run[target] = found
        else:
            run.append(target)
    return run, not_run


def run_target(
    target: str, cv, mv: dict, values: dict, vertices: dict, programs=None
) -> list[tuple[str, np.ndarray]]:
    """(program, displaced world positions) of every program `target` has for this variant.
    `programs`: for the SPIR-V targets, (labels, compiled) from verify.programs.target_programs (compiled
    here when not given)."""
    return runner(target).run(target, cv, mv, values, vertices, programs)


def _spirv_programs(ce, manifests: dict, targets: Sequence[str]) -> dict:
    """(variant, target) -> (labels, compiled) of every SPIR-V target's programs of the
    effect, compiled in one batch (glslang is most of verify's time)."""
    from swaygen.execute import hlsl
    from swaygen.verify.programs import target_probes

    keys, labels, probes = [], [], []
    for cv in ce.variants:
        for target in targets:
            if target in cv.files and runner(target).probes is not None:
                found = target_probes(target, cv, manifests[cv.name])
                keys += [(cv.name, target)] * len(found)
                labels += [label for label, _ in found]
                probes += [probe for _, probe in found]
    out: dict = {}
    for key, label, program in zip(keys, labels, hlsl.compile_all(probes), strict=True):
        got = out.setdefault(key, ([], []))
        got[0].append(label)
        got[1].append(program)
    return out


Progress = Callable[[str], None]


def verify_effect(
    ce,
    targets: Sequence[str],
    cases: int = 2,
    n: int = 256,
    seed: int = 0,
    step: Progress | None = None,
    mesh=None,
) -> list[Row]:
    """One Row per target (of `targets` that this effect was compiled for) and variant;
    with `mesh` (a swaygen.paint.vertices.MeshVertices), every case draws its vertices."""
    manifests = {v["name"]: v for v in ce.manifest()["variants"]}
    programs = _spirv_programs(ce, manifests, targets)
    rows = []
    for index, cv in enumerate(ce.variants):
        mv = manifests[cv.name]
        rng = np.random.default_rng([seed, index])
        samplers = {u.name: u.sampler for u in ce.effect.uniforms if u.is_texture}
        drawn = [sample_case(mv, rng, n, samplers) for _ in range(cases)]
        if mesh is not None:  # the case's uniforms, the mesh's own vertices
            drawn = [(values, mesh.vertex_dict()) for values, _random in drawn]
        refs = [_ir(cv, mv, values, vertices) for values, vertices in drawn]
        for target in targets:
            if target not in cv.files:
                continue
            row = Row(ce.name, cv.name, target)
            if samplers and not runner(target).textures:
                row.skipped = runner(target).no_textures
                rows.append(row)
                continue
            for (values, vertices), (world, offset, e_world, e_offset) in zip(
                drawn, refs, strict=True
            ):
                model = values[_uniform_named(mv, "model")]
                tol = bound(target, model, world, offset, e_world, e_offset)
                expected = world + offset
                scale = max(float(np.abs(offset).max()), 1e-30)
                ran = run_target(target, cv, mv, values, vertices, programs.get((cv.name, target)))
                for label, got in ran:
                    _score(row, label, got, expected, tol, scale)
            rows.append(row)
            if step is not None:
                step(f"{cv.name} {target}")
    return rows


def _score(row: Row, label: str, got, expected, tol, scale: float) -> None:
    err = np.abs(got - expected)
    err = np.where(np.isfinite(err), err, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(err == 0, 0.0, err / tol)
    row.vertices += len(got)
    row.unbounded += int(np.isinf(tol).any(axis=1).sum())
    k, c = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    row.max_abs = max(row.max_abs, float(err.max()))
    row.max_rel = max(row.max_rel, float(err.max()) / scale)
    if ratio[k, c] >= row.ratio:
        row.ratio = float(ratio[k, c])
        row.worst = (
            f"{label} vertex {k} {'xyz'[c]}: GPU {got[k, c]:.7g}, IR {expected[k, c]:.7g}, "
            f"bound {tol[k, c]:.2g}"
        )
