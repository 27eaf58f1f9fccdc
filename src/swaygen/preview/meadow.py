"""The `meadow` preview scene: grass in clumps, each clump one object, for an effect with a field
(spec/meadow.sway), where walkers stop and turn and a player stands on a bridge above the grass.

A field effect reads the field at the blade's root, `object_origin` (the model matrix's
translation), so the blades cannot be one mesh at the world origin as in the `grass` scene:
here every clump of 3 blades is its own object, drawn with its own model matrix, as an engine
draws (or instances) them. The clumps stand on a 12.5 cm grid, jittered, over 4.5 x 3 m.

The players, in seconds after the clip's start (`Scene.player_paths`):
- 0, the local player (the meadow's field focus, `player_position[0]`), stands on a bridge
  at the back whose deck is 1 m up: its body is above the tips, so it bends nothing;
- 1 walks +x at 1.47 m/s for 1.5 s and stops;
- 2 walks +x at 1.5 m/s, turns 90 degrees at 1 s (towards the camera, across 1's lane), and
  180 degrees at 1.8 s, back along its own trail and on under the bridge.
"""

from __future__ import annotations

import numpy as np

from .scenes import GRASS_ALBEDO, Scene, _box, _ground, blade_mesh

SPACING = 0.125  # m between clumps
BLADES = 3  # per clump
HALF = (2.25, 1.5)  # half the patch, x and z (m)
DECK = 1.0  # the bridge's deck height (m): a player's feet there are 0.5 m above 0.5 m tips
BRIDGE_Z = -1.1  # the bridge runs along x at this z, at the back, from x = 0 to 2.2
BRIDGE_X = (0.0, 2.2)

PATHS = [
    [(0.0, 1.1, DECK, BRIDGE_Z)],
    [(0.0, -2.0, 0.0, 0.7), (1.5, 0.2, 0.0, 0.7)],
    [(0.0, -1.8, 0.0, -0.3), (1.0, -0.3, 0.0, -0.3), (1.8, -0.3, 0.0, 0.9), (3.0, -0.3, 0.0, -0.9)],
]


def meadow(seed: int = 3) -> Scene:
    rng = np.random.default_rng(seed)
    gx = np.arange(-HALF[0], HALF[0] + 1e-9, SPACING)
    gz = np.arange(-HALF[1], HALF[1] + 1e-9, SPACING)
    x, z = np.meshgrid(gx, gz, indexing="xy")
    origins = np.c_[x.ravel(), np.zeros(x.size), z.ravel()]
    origins[:, [0, 2]] += rng.uniform(-0.3, 0.3, (len(origins), 2)) * SPACING
    k = len(origins)
    # each clump's blades around its origin, in object space (the origin at 0)
    spread = rng.uniform(-0.03, 0.03, (k, BLADES, 2))
    local = np.zeros((k * BLADES, 3))
    local[:, [0, 2]] = spread.reshape(-1, 2)
    mesh = blade_mesh(local, rng)
    per_clump = len(mesh.position) // k
    # one phase and variation per clump: the whole object moves as one in the wind's phase
    for paint in ("phase", "variation"):
        mesh.paint[paint] = np.repeat(rng.uniform(0, 1, k), per_clump)
    mesh.objects = origins
    mesh.object_triangles = len(mesh.indices) // k
    wood = (0.45, 0.33, 0.20)
    (x0, x1), z = BRIDGE_X, BRIDGE_Z
    deck = _box((x0, DECK - 0.06, z - 0.3), (x1, DECK, z + 0.3), wood)
    posts = [
        _box((x - 0.04, 0, z + dz - 0.04), (x + 0.04, DECK, z + dz + 0.04), wood)
        for x in (x0 + 0.1, x1 - 0.1)
        for dz in (-0.25, 0.25)
    ]
    return Scene(
        "meadow",
        f"{k} clumps of {BLADES} blades on 4.5 x 3 m; walkers stop and turn, a player stands "
        f"on a bridge {DECK:g} m up",
        [mesh],
        [_ground(2.6, 1.9), deck, *posts],
        GRASS_ALBEDO,
        {"az": 20, "el": 30, "dist": 5.2, "fov": 45, "y": 0.3},
        wind=0.12,
        wind_dir=-20,
        player_paths=PATHS,
        players=len(PATHS),
    )
