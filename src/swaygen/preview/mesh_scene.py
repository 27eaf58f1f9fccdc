"""`swaygen preview --mesh`: the user's glTF mesh as the scene, its channels as painted.

The scene the effect would get (scenes.scene_for) gives the wind, the sky texture and what
moves (walkers or shots); the mesh replaces its meshes, placed as the file places it (+Y up,
metres), on a ground under its footprint, the camera framing it, one walker lane through its
middle and the shots at its middle, half-way up.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from swaygen.preview.scenes import Mesh, Scene, _ground


def mesh_scene(path: Path, base: Scene) -> Scene:
    """Raises swaygen.paint.gltf.GltfError for a file it cannot read."""
    from swaygen.paint.vertices import read_mesh

    m = read_mesh(path)
    mesh = Mesh(m.position, m.normal, m.uv0, m.triangles, color=m.color, uv1=m.uv1, painted=True)
    lo, hi = m.position.min(axis=0), m.position.max(axis=0)
    centre = 0.5 * (lo + hi)
    size = float(max(np.linalg.norm(hi - lo), 1e-3))
    half = 0.5 * (hi - lo) + 0.25 * size
    ground = _ground(float(half[0]), float(half[2]))
    ground.position = ground.position + [centre[0], lo[1], centre[2]]
    across = float(hi[0] - lo[0]) * 0.5 + 0.3 * size
    return replace(
        base,
        name=f"mesh {path.name}",
        description=f"{path.name}: {len(m.position)} vertices as painted",
        meshes=[mesh],
        props=[ground],
        camera={**base.camera, "dist": 1.6 * size + 0.3, "y": float(centre[1])},
        target_x=float(centre[0]),
        player_lanes=[((centre[0] - across, centre[2]), (centre[0] + across, centre[2]))],
        shot_points=[(float(centre[0]), float(centre[1]), float(centre[2]))],
    )
