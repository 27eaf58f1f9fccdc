"""`swaygen verify --mesh`: the effect on a user's own mesh (glTF), beside the random probes.

The GPU rows (swaygen.verify.engine) run on the mesh's own vertices instead of random ones;
these checks run the IR (float64) on them for each variant and case: no NaN or infinity in
the displacement, nothing moves where every looseness channel (swaygen.ir.channels) is 0, the
mesh's roots and pinned edges as painted, and, where the effect claims it (its displacement is
std's `bend_blade`, which keeps a blade's length), no vertex ends up further from its root than
its height along the blade. A blade stands along +y with its root at the object's pivot
height (the blade convention), so a vertex's root is the point below it at that height.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from swaygen.ir.channels import MEANINGS

STILL = 1e-9  # m: "does not move", against float64 evaluation
# bend_blade keeps a blade's length within 1.0 % for any tip offset (std.sway, its figures)
STRETCH = 0.01
LOW = 1e-3  # m: vertices this close above the pivot height (roots) have no length to keep
LENGTH_KEEPING = ("bend_blade",)  # std's terms that keep a blade's length


@dataclass
class MeshRow:
    effect: str
    variant: str
    vertices: int = 0  # evaluated, over all cases
    not_finite: int = 0  # vertices with a NaN or infinite displacement
    still: int = 0  # vertices painted with looseness 0 (per case)
    moved: float = 0.0  # the largest |displacement| among them (m)
    loose_channels: tuple[str, ...] = ()
    keeps_length: bool = False  # its displacement is a LENGTH_KEEPING term's
    stretch: float = -np.inf  # the largest (distance to the root) / (height above it) - 1

    @property
    def ok(self) -> bool:
        stretched = self.keeps_length and self.stretch > STRETCH
        return self.not_finite == 0 and self.moved <= STILL and not stretched


@cache
def _length_keeping_lines() -> tuple[tuple[int, int], ...]:
    """The std.sway lines of each LENGTH_KEEPING term's definition."""
    from swaygen.front.parser import parse
    from swaygen.resources import library_path

    path = library_path("std")
    assert path is not None, "the package ships std.sway"
    module = parse(path.read_text("utf-8"), "<std>")
    return tuple((t.span.line, t.span.end_line) for t in module.terms if t.name in LENGTH_KEEPING)


def keeps_length(displacement) -> bool:
    """Whether a variant's displacement is a LENGTH_KEEPING term's result (its last
    expression: the term is the outermost call of `displace`)."""
    span = displacement.span
    if span is None or span.path != "<std>":
        return False
    return any(lo <= span.line <= hi for lo, hi in _length_keeping_lines())


def _channel_values(channel, vertices: dict) -> np.ndarray:
    attribute = {"color": "color", "uv": "uv0", "uv1": "uv1"}.get(channel.attribute)
    if attribute is None:
        return np.ones(len(vertices["position"]))  # bound to position / normal: not a weight
    return vertices[attribute][:, "xyzw".index(channel.components[0])]


def _stretch(values: dict, vertices: dict, mv: dict, offset, finite) -> float:
    """The largest (displaced distance to the root) / (rest height above it) - 1 of the
    vertices above the roots: > 0 where a blade is longer than at rest."""
    from swaygen.execute.gpu import world_positions

    world = world_positions(values, vertices, mv)
    (model,) = [values[u["name"]] for u in mv["uniforms"] if u["semantic"] == "model"]
    pivot = float(model[1, 3])  # the object's origin's height in the world
    rise = world[:, 1] - pivot
    root = world.copy()
    root[:, 1] = pivot
    above = (rise > LOW) & finite
    if not above.any():
        return -np.inf
    reach = np.linalg.norm(world + offset - root, axis=1)
    return float((reach[above] / rise[above]).max() - 1)


def check_mesh(ce, mesh, cases: int = 2, seed: int = 0) -> list[MeshRow]:
    from swaygen.execute.gpu import ir_offset
    from swaygen.verify.engine import sample_case

    manifests = {v["name"]: v for v in ce.manifest()["variants"]}
    samplers = {u.name: u.sampler for u in ce.effect.uniforms if u.is_texture}
    loose = [c for c in ce.effect.channels if MEANINGS.get(c.name) and
             MEANINGS[c.name].kind == "looseness"]  # fmt: skip
    rows = []
    for index, cv in enumerate(ce.variants):
        mv = manifests[cv.name]
        rng = np.random.default_rng([seed, index, 1])
        row = MeshRow(ce.name, cv.name, loose_channels=tuple(c.name for c in loose))
        row.keeps_length = keeps_length(cv.displacement)
        for _ in range(cases):
            values, _random = sample_case(mv, rng, 1, samplers)
            vertices = mesh.vertex_dict()
            offset = ir_offset(cv, mv, values, vertices)
            finite = np.isfinite(offset).all(axis=1)
            if row.keeps_length:
                row.stretch = max(row.stretch, _stretch(values, vertices, mv, offset, finite))
            row.vertices += len(offset)
            row.not_finite += int((~finite).sum())
            if loose:
                still = np.all([_channel_values(c, vertices) == 0 for c in loose], axis=0)
                row.still += int(still.sum())
                moved = np.linalg.norm(np.where(finite[:, None], offset, 0.0)[still], axis=1)
                if len(moved):
                    row.moved = max(row.moved, float(moved.max()))
        rows.append(row)
    return rows
