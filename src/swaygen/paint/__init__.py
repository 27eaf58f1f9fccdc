"""`swaygen paint`: bake an effect's vertex channels into a glTF mesh from its geometry.

The effect says which channels it reads and where each is bound (`loose = color.r`, ...; its
manifest's `channels`); swaygen.ir.channels says what each standard channel means; this package
computes them (swaygen.paint.rules, on the welded geometry of swaygen.paint.geometry) and
writes them into the file through swaygen.paint.gltf, leaving everything else as it was.
Channels already in the file are kept unless `overwrite`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from swaygen.ir.channels import MEANINGS
from swaygen.paint.gltf import (
    GltfError,
    append_accessor,
    indices,
    load,
    read_accessor,
    save,
    world_matrices,
)

ATTRIBUTE = {"color": "COLOR_0", "uv": "TEXCOORD_0", "uv1": "TEXCOORD_1"}
COMPONENT = {"x": 0, "y": 1, "z": 2, "w": 3}


@dataclass(frozen=True)
class Binding:
    name: str
    attribute: str  # glTF attribute, COLOR_0 ...
    component: int
    written: str  # as the effect wrote it, e.g. color.r


@dataclass
class PaintReport:
    meshes: int = 0
    primitives: int = 0
    vertices: int = 0
    plants: int = 0
    painted: dict[str, int] = field(default_factory=dict)  # channel -> vertices written
    kept: list[str] = field(default_factory=list)  # "mesh/primitive: channel (attribute)"
    warnings: list[str] = field(default_factory=list)


def bindings_of(channels) -> list[Binding]:
    """The effect's channels as glTF attribute components; raises ValueError for a channel
    paint cannot write (bound to position or normal, or one it knows no meaning for)."""
    out = []
    for c in channels:
        if c.attribute not in ATTRIBUTE:
            raise ValueError(
                f"channel `{c.name}` is bound to {c.source}: paint writes vertex colours and "
                "UV sets only, not the mesh's own positions or normals"
            )
        if c.name not in MEANINGS:
            known = ", ".join(sorted(MEANINGS))
            raise ValueError(
                f"channel `{c.name}` ({c.source}) has no standard meaning paint can compute "
                f"(it knows {known}); paint it by hand, or rename it to the meaning it has"
            )
        out.extend(Binding(c.name, ATTRIBUTE[c.attribute], COMPONENT[k], c.source)
                   for k in c.components[:1])  # fmt: skip
    return out


def paint_file(
    mesh_path: Path,
    bindings: list[Binding],
    out: Path,
    preset: str = "grass",
    seed: int = 0,
    overwrite: bool = False,
) -> PaintReport:
    """Paint every triangle primitive of mesh_path and write out (raises GltfError)."""
    from swaygen.paint.geometry import weld
    from swaygen.paint.rules import paint_mesh, per_plant

    doc = load(mesh_path)
    gltf = doc.gltf
    report = PaintReport()
    ups = _up_axes(gltf)
    for mi, mesh in enumerate(gltf.meshes or []):
        prims = [p for p in mesh.primitives
                 if p.attributes.POSITION is not None and (p.mode is None or p.mode in (4, 5, 6))]  # fmt: skip
        if not prims:
            continue
        report.meshes += 1
        positions = [read_accessor(doc, p.attributes.POSITION)[:, :3] for p in prims]
        offsets = np.cumsum([0] + [len(p) for p in positions])
        tris = [indices(doc, p) + offsets[k] for k, p in enumerate(prims)]
        welded = weld(np.concatenate(positions), np.concatenate(tris))
        up = ups.get(mi, np.array([0.0, 1.0, 0.0]))
        painted = paint_mesh(welded, up, preset)
        plants = len(painted.roots)
        report.plants += plants
        values = {
            "looseness": painted.looseness,
            "flutter": painted.flutter,
        }
        for b in bindings:
            kind = MEANINGS[b.name].kind
            if kind == "per_plant" and b.name not in values:
                v = per_plant(painted.roots, seed, b.name)
                values[b.name] = np.where(painted.plant >= 0, v[painted.plant.clip(0)], 0.0)
        for k, prim in enumerate(prims):
            rows = welded.point[offsets[k] : offsets[k + 1]]
            report.primitives += 1
            report.vertices += len(rows)
            _write(doc, prim, bindings, values, rows, overwrite, report, f"{mesh.name or mi}/{k}")
    if not report.meshes:
        raise GltfError(f"{mesh_path} has no triangle mesh to paint")
    save(doc, out)
    return report


def _write(doc, prim, bindings, values, rows, overwrite, report, where) -> None:
    by_attribute: dict[str, list[Binding]] = {}
    for b in bindings:
        by_attribute.setdefault(b.attribute, []).append(b)
    for attribute, bs in by_attribute.items():
        existing = getattr(prim.attributes, attribute)
        width = 4 if attribute == "COLOR_0" else 2
        if existing is not None:
            data = read_accessor(doc, existing)
            if attribute == "COLOR_0" and data.shape[1] == 3:
                data = np.concatenate([data, np.ones((len(data), 1))], axis=1)
        else:
            fill = 1.0 if attribute == "COLOR_0" else 0.0  # white: the base colour unchanged
            data = np.full((len(rows), width), fill)
        changed = False
        for b in bs:
            if existing is not None and not overwrite:
                report.kept.append(f"{where}: {b.name} ({b.written}, {attribute})")
                continue
            meaning = MEANINGS[b.name].kind
            v = values[meaning if meaning in ("looseness", "flutter") else b.name]
            data[:, b.component] = v[rows]
            report.painted[b.name] = report.painted.get(b.name, 0) + len(rows)
            changed = True
        if changed:
            setattr(prim.attributes, attribute,
                    append_accessor(doc, data, "VEC4" if width == 4 else "VEC2"))  # fmt: skip


def _up_axes(gltf) -> dict[int, np.ndarray]:
    """Per mesh: glTF's +Y (world up) in the mesh's own space, through the first node that
    places it (a mesh no node uses: +Y)."""
    world = world_matrices(gltf)
    ups: dict[int, np.ndarray] = {}
    for index, node in enumerate(gltf.nodes or []):
        if node.mesh is not None and node.mesh not in ups and index in world:
            linear = world[index][:3, :3]
            try:
                u = np.linalg.solve(linear, np.array([0.0, 1.0, 0.0]))
            except np.linalg.LinAlgError:
                continue
            if np.linalg.norm(u) > 0:
                ups[node.mesh] = u / np.linalg.norm(u)
    return ups
