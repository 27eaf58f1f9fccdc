"""A glTF mesh's vertices as `verify --mesh` and `preview --mesh` read them: every triangle
primitive of every node in the default scene, placed by its node's transform, in one object
space (+Y up, metres), with the attributes the effects read."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swaygen.paint.gltf import GltfError, indices, load, read_accessor, world_matrices


@dataclass(frozen=True)
class MeshVertices:
    position: np.ndarray  # (n, 3)
    normal: np.ndarray  # (n, 3), unit; (0, 1, 0) where the file has none
    color: np.ndarray  # (n, 4), COLOR_0 (RGB: alpha 1); 0 where the file has none
    uv0: np.ndarray  # (n, 2)
    uv1: np.ndarray  # (n, 2)
    triangles: np.ndarray  # (t, 3)
    has_color: bool  # COLOR_0 on every primitive

    def vertex_dict(self) -> dict[str, np.ndarray]:
        """The vertices as the verify engine draws them (fresh copies)."""
        return {
            "position": self.position.copy(),
            "normal": self.normal.copy(),
            "color": self.color.copy(),
            "uv0": self.uv0.copy(),
            "uv1": self.uv1.copy(),
        }


def read_mesh(path: Path) -> MeshVertices:
    """Raises GltfError (a file paint cannot read, or one without triangles)."""
    doc = load(path)
    gltf = doc.gltf
    parts: list[tuple] = []
    has_color = True
    for node_index, matrix in world_matrices(gltf).items():
        node = gltf.nodes[node_index]
        if node.mesh is None:
            continue
        for prim in gltf.meshes[node.mesh].primitives:
            if prim.attributes.POSITION is None or (prim.mode not in (None, 4, 5, 6)):
                continue
            p = read_accessor(doc, prim.attributes.POSITION)[:, :3]
            n = len(p)

            def attr(name, width, fill, prim=prim, n=n):
                index = getattr(prim.attributes, name)
                if index is None:
                    return None
                v = read_accessor(doc, index)
                if v.shape[1] < width:  # COLOR_0 as RGB
                    v = np.concatenate([v, np.full((n, width - v.shape[1]), fill)], axis=1)
                return v[:, :width]

            normal = attr("NORMAL", 3, 0.0)
            color = attr("COLOR_0", 4, 1.0)
            has_color &= color is not None
            linear = matrix[:3, :3]
            world = p @ linear.T + matrix[:3, 3]
            if normal is None:
                normal = np.tile([0.0, 1.0, 0.0], (n, 1))
            else:
                normal = normal @ np.linalg.inv(linear)  # the inverse transpose, row vectors
            length = np.linalg.norm(normal, axis=1, keepdims=True)
            normal = np.where(length > 0, normal / np.maximum(length, 1e-30), [0.0, 1.0, 0.0])
            uv0 = attr("TEXCOORD_0", 2, 0.0)
            uv1 = attr("TEXCOORD_1", 2, 0.0)
            parts.append((
                world, normal,
                color if color is not None else np.zeros((n, 4)),
                uv0 if uv0 is not None else np.zeros((n, 2)),
                uv1 if uv1 is not None else np.zeros((n, 2)),
                indices(doc, prim),
            ))  # fmt: skip
    if not parts:
        raise GltfError(f"{path} has no triangle mesh in its scene")
    offsets = np.cumsum([0] + [len(p[0]) for p in parts])
    return MeshVertices(
        np.concatenate([p[0] for p in parts]),
        np.concatenate([p[1] for p in parts]),
        np.concatenate([p[2] for p in parts]),
        np.concatenate([p[3] for p in parts]),
        np.concatenate([p[4] for p in parts]),
        np.concatenate([p[5] + offsets[k] for k, p in enumerate(parts)]).astype(np.uint32),
        has_color,
    )
