"""`swaygen verify --mesh`: the effect on a user's own mesh (glTF), beside the random probes.

The GPU rows (swaygen.verify.engine) run on the mesh's own vertices instead of random ones;
these checks run the IR (float64) on them for each variant and case: no NaN or infinity in
the displacement, and nothing moves where every looseness channel (swaygen.ir.channels) is 0,
the mesh's roots and pinned edges as painted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swaygen.ir.channels import MEANINGS

STILL = 1e-9  # m: "does not move", against float64 evaluation


@dataclass
class MeshRow:
    effect: str
    variant: str
    vertices: int = 0  # evaluated, over all cases
    not_finite: int = 0  # vertices with a NaN or infinite displacement
    still: int = 0  # vertices painted with looseness 0 (per case)
    moved: float = 0.0  # the largest |displacement| among them (m)
    loose_channels: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return self.not_finite == 0 and self.moved <= STILL


def _channel_values(channel, vertices: dict) -> np.ndarray:
    attribute = {"color": "color", "uv": "uv0", "uv1": "uv1"}.get(channel.attribute)
    if attribute is None:
        return np.ones(len(vertices["position"]))  # bound to position / normal: not a weight
    return vertices[attribute][:, "xyzw".index(channel.components[0])]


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
        for _ in range(cases):
            values, _random = sample_case(mv, rng, 1, samplers)
            vertices = mesh.vertex_dict()
            offset = ir_offset(cv, mv, values, vertices)
            finite = np.isfinite(offset).all(axis=1)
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
