"""Built-in preview scenes: procedural meshes (NumPy) painted for an effect's channels.

A scene is meshes the effect displaces plus static props (ground, poles, player markers). Each
displaced mesh carries meaning-level paint, from which the effect's own channel bindings (the
manifest's `channels`) are filled:

- `height`: the blade convention, 0 at the root (it does not move) .. 1 at the tip; for cloth,
  0 where it hangs .. 1 at the free edge (`loose`, `bend_stiffness`);
- `edge`: where loose edges flutter (`flutter_mask`, `edge_flutter`);
- `phase`: a per-plant time offset, 0..1; `variation`: a per-plant stiffness variation, 0..1.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Channel name -> the paint it gets (the layouts of std.sway; docs/language.md, the blade convention).
MEANINGS = {
    "loose": "height",
    "bend_stiffness": "height",
    "flutter_mask": "edge",
    "edge_flutter": "edge",
    "phase": "phase",
    "stiffness_variation": "variation",
}


def meaning_of(channel: str) -> str | None:
    """The paint a channel name asks for: the standard names, else a word in the name."""
    if channel in MEANINGS:
        return MEANINGS[channel]
    for word, paint in (
        ("phase", "phase"),
        ("variation", "variation"),
        ("flutter", "edge"),
        ("edge", "edge"),
        ("loose", "height"),
        ("bend", "height"),
        ("height", "height"),
    ):
        if word in channel:
            return paint
    return None


@dataclass
class Mesh:
    """Triangles with the vertex values of the manifest's attributes (object space)."""

    position: np.ndarray  # (n, 3)
    normal: np.ndarray  # (n, 3)
    uv0: np.ndarray  # (n, 2)
    indices: np.ndarray  # (m, 3)
    paint: dict[str, np.ndarray] = field(default_factory=dict)  # height, edge, phase, variation
    color: np.ndarray | None = None  # (n, 4): painted channels (displaced) or RGB (props)
    # Objects drawn one by one, each with its own model matrix (the translation to its origin):
    # (k, 3) world origins, each object `object_triangles` consecutive triangles of `indices`
    # in object space. None: one object at the world origin (the identity model matrix).
    objects: np.ndarray | None = None
    object_triangles: int = 0
    uv1: np.ndarray | None = None  # (n, 2); None: the built-in scenes' one UV set stands for it
    painted: bool = False  # its attributes hold the channels already (a user's mesh)

    def attribute(self, name: str) -> np.ndarray:
        n = len(self.position)
        # The preview's meshes have one UV set: it stands for the second (uv1) too.
        uvs = {"uv0": self.uv0, "uv1": self.uv0 if self.uv1 is None else self.uv1}
        value = {"position": self.position, "normal": self.normal, **uvs}.get(name)
        if name == "color":
            value = self.color if self.color is not None else np.zeros((n, 4))
        if value is None:
            raise KeyError(name)
        return value


@dataclass
class Scene:
    name: str
    description: str
    meshes: list[Mesh]  # displaced by the effect
    props: list[Mesh]  # static, drawn with the preview's own shader
    albedo: np.ndarray  # (h, w, 4) uint8: the texture the effect's `albedo` samples
    camera: dict[str, float]  # az, el (degrees), dist (m), fov (degrees), target y (m)
    target_x: float = 0.0
    wind: float = 0.3  # wind strength of the scenario (xyz length), m
    wind_dir: float = 0.0  # base wind direction (degrees about y, 0 = +x)
    player_lanes: list[tuple[tuple[float, float], tuple[float, float]]] = field(
        default_factory=list
    )  # (start xz, end xz) per walker
    # Or scripted players: per player, (seconds after the start, x, y, z) keyframes, walked
    # straight from one to the next and held after the last (`Scenario.players_at`).
    player_paths: list[list[tuple[float, float, float, float]]] = field(default_factory=list)
    players: int = 2  # the players drawn when --players is not given
    shot_points: list[tuple[float, float, float]] = field(default_factory=list)
    shot_direction: tuple[float, float, float] = (0.0, 0.0, -1.0)
    # params the scene sets where the effect declares them and --param/--grid set none (the
    # flag: spec/cloth.sway's `hanging` = 0, its flag branch)
    params: dict[str, float] = field(default_factory=dict)


def paint_channels(mesh: Mesh, channels: list[dict]) -> list[str]:
    """Fill the attributes the effect's channels read from the mesh's paint. Returns the
    channels with no known meaning (painted 0)."""
    unknown = []
    mesh.color = np.zeros((len(mesh.position), 4))
    for ch in channels:
        paint = meaning_of(ch["name"])
        if paint is None or paint not in mesh.paint:
            unknown.append(ch["name"])
            value = np.zeros(len(mesh.position))
        else:
            value = mesh.paint[paint]
        target = mesh.attribute(ch["attribute"])
        for comp in ch["components"]:
            target[:, "xyzw".index(comp)] = value
    return unknown


# ---- helpers ----


def _grid(nu: int, nv: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """u, v in [0, 1] on an nu x nv vertex grid, and its triangles."""
    u, v = np.meshgrid(np.linspace(0, 1, nu), np.linspace(0, 1, nv), indexing="xy")
    i = np.arange(nu * nv).reshape(nv, nu)
    a, b, c, d = i[:-1, :-1], i[:-1, 1:], i[1:, :-1], i[1:, 1:]
    tris = np.concatenate([np.stack([a, b, d], -1), np.stack([a, d, c], -1)]).reshape(-1, 3)
    return u.ravel(), v.ravel(), tris


def _box(lo, hi, rgb) -> Mesh:
    """An axis-aligned box (a prop: poles, bars, markers), colour in `color`."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    p = lo + corners * (hi - lo)
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = np.array([[f[0], f[1], f[2]] for f in faces] + [[f[0], f[2], f[3]] for f in faces])
    return _prop(p, tris, rgb)


def _prop(position: np.ndarray, indices: np.ndarray, rgb) -> Mesh:
    n = len(position)
    color = np.tile([*rgb, 1.0], (n, 1))
    return Mesh(position, np.zeros((n, 3)), np.zeros((n, 2)), indices.astype("u4"), color=color)


def _ground(half_x: float, half_z: float, rgb=(0.36, 0.30, 0.20)) -> Mesh:
    p = np.array(
        [[-half_x, 0, -half_z], [half_x, 0, -half_z], [half_x, 0, half_z], [-half_x, 0, half_z]]
    )
    return _prop(p, np.array([[0, 1, 2], [0, 2, 3]]), rgb)


def marker(rgb) -> Mesh:
    """A player marker: a slim upright box, 1.2 m, feet at the origin."""
    return _box((-0.12, 0, -0.12), (0.12, 1.2, 0.12), rgb)


def _gradient(top, bottom, size=(64, 16)) -> np.ndarray:
    """A texture running from `bottom` (v = 0) to `top` (v = 1)."""
    h, w = size
    t = np.linspace(0, 1, h)[:, None, None]
    rgb = np.asarray(bottom)[None, None] * (1 - t) + np.asarray(top)[None, None] * t
    img = np.concatenate([np.broadcast_to(rgb, (h, w, 3)), np.ones((h, w, 1))], -1)
    return (img * 255).astype(np.uint8)


def _stripes(a, b, bands: int = 8, size: int = 64) -> np.ndarray:
    """Cloth: bands across u (the distance from where it hangs) and a checker along v."""
    u, v = np.meshgrid(np.arange(size) / size, np.arange(size) / size, indexing="xy")
    k = (np.floor(u * bands) + np.floor(v * 4)) % 2
    rgb = np.where(k[..., None] > 0, np.asarray(a), np.asarray(b))
    img = np.concatenate([rgb, np.ones((size, size, 1))], -1)
    return (img * 255).astype(np.uint8)


# ---- scenes ----


def grass(blades: int = 1500, seed: int = 1) -> Scene:
    """A 6 x 4 m field of tapered blades (0.4-0.6 m), two walkers crossing it."""
    rng = np.random.default_rng(seed)
    n = blades
    root = np.c_[rng.uniform(-3, 3, n), np.zeros(n), rng.uniform(-2, 2, n)]
    mesh = blade_mesh(root, rng)
    return Scene(
        "grass",
        "a 6 x 4 m field of grass blades; walkers cross it",
        [mesh],
        [_ground(3.4, 2.4)],
        GRASS_ALBEDO,
        {"az": 15, "el": 32, "dist": 5.6, "fov": 45, "y": 0.2},
        wind=0.25,
        wind_dir=-20,
        player_lanes=[
            ((-2.8, 0.5), (2.8, 0.5)),
            ((2.8, -0.8), (-2.8, -0.8)),
            ((-1.5, -2), (1.5, 2)),
            ((1.5, -2), (-1.5, 2)),
        ],
    )


GRASS_ALBEDO = _gradient((0.75, 0.85, 0.35), (0.10, 0.32, 0.08))


def blade_mesh(root: np.ndarray, rng: np.random.Generator, segs: int = 4) -> Mesh:
    """Tapered blades (0.4-0.6 m, around the foliage spec's blade_length, 0.5 m) standing at
    `root` (n, 3), each with a random width, yaw and lean, phase and variation from `rng`."""
    n = len(root)
    height = rng.uniform(0.4, 0.6, n)
    width = rng.uniform(0.025, 0.045, n)
    yaw = rng.uniform(0, np.pi, n)
    lean = rng.uniform(-0.15, 0.15, (n, 2))
    across = np.c_[np.cos(yaw), np.zeros(n), np.sin(yaw)]
    # Vertices per blade: a left/right pair per level below the tip, then the tip.
    f = np.r_[np.repeat(np.arange(segs) / segs, 2), 1.0]  # height fraction
    side = np.r_[np.tile([-0.5, 0.5], segs), 0.0]
    pos = (
        root[:, None]
        + across[:, None] * (side * (1 - f))[None, :, None] * width[:, None, None]
        + np.stack([lean[:, 0], np.zeros(n), lean[:, 1]], -1)[:, None]
        * (f**2)[None, :, None]
        * height[:, None, None]
    )
    pos[..., 1] = root[:, None, 1] + f[None] * height[:, None]
    normal = np.broadcast_to(np.c_[-np.sin(yaw), np.zeros(n), np.cos(yaw)][:, None], pos.shape)
    nv = len(f)
    local = [(2 * j, 2 * j + 1, 2 * j + 3) for j in range(segs - 1)]
    local += [(2 * j, 2 * j + 3, 2 * j + 2) for j in range(segs - 1)]
    local += [(2 * segs - 2, 2 * segs - 1, 2 * segs)]
    tris = (np.array(local)[None] + (np.arange(n) * nv)[:, None, None]).reshape(-1, 3)
    per_blade = lambda values: np.repeat(values, nv)  # noqa: E731
    return Mesh(
        pos.reshape(-1, 3),
        normal.reshape(-1, 3).copy(),
        np.c_[np.tile(side + 0.5, n), np.tile(f, n)],
        tris.astype("u4"),
        paint={
            "height": np.tile(f, n),
            "edge": 0.5 * np.tile(f, n),  # a blade is all edge: its tip flutters most
            "phase": per_blade(rng.uniform(0, 1, n)),
            "variation": per_blade(rng.uniform(0, 1, n)),
        },
    )


def bush(leaves: int = 700, seed: int = 2) -> Scene:
    """A bush: leaves (small quads) on 24 curved branches from one root."""
    rng = np.random.default_rng(seed)
    branches = 24
    b = rng.integers(0, branches, leaves)
    azim = rng.uniform(0, 2 * np.pi, branches)
    tilt = rng.uniform(0.25, 1.0, branches)
    length = rng.uniform(0.6, 1.0, branches)
    s = rng.uniform(0.25, 1.0, leaves)  # where along its branch
    d = np.c_[np.cos(azim[b]) * np.sin(tilt[b]), np.cos(tilt[b]), np.sin(azim[b]) * np.sin(tilt[b])]
    base = d * (s * length[b])[:, None]
    base[:, 1] -= 0.25 * (s * np.sin(tilt[b])) ** 2  # branches droop outwards
    la = rng.uniform(0, 2 * np.pi, leaves)
    out = np.c_[np.cos(la), rng.uniform(-0.3, 0.6, leaves), np.sin(la)]
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    wide = np.cross(out, np.r_[0, 1, 0])
    wide /= np.maximum(np.linalg.norm(wide, axis=1, keepdims=True), 1e-6)
    size = rng.uniform(0.09, 0.14, leaves)[:, None]
    quad = np.stack(
        [
            base - wide * size * 0.35,
            base + wide * size * 0.35,
            base + out * size + wide * size * 0.3,
            base + out * size - wide * size * 0.3,
        ],
        1,
    )
    reach = (s * length[b]) / length.max()
    tip = np.array([0.0, 0.0, 1.0, 1.0])
    normal = np.cross(wide, out)
    n = leaves
    tris = (np.array([[0, 1, 2], [0, 2, 3]])[None] + (np.arange(n) * 4)[:, None, None]).reshape(
        -1, 3
    )
    mesh = Mesh(
        quad.reshape(-1, 3),
        np.repeat(normal, 4, 0),
        np.tile([[0.2, 0.2], [0.8, 0.2], [0.8, 0.9], [0.2, 0.9]], (n, 1)),
        tris.astype("u4"),
        paint={
            "height": np.repeat(reach, 4) * (0.9 + 0.1 * np.tile(tip, n)),
            "edge": np.tile(tip, n),
            "phase": np.repeat(rng.uniform(0, 1, branches)[b], 4),
            "variation": np.repeat(rng.uniform(0, 1, branches)[b], 4),
        },
    )
    return Scene(
        "bush",
        "a bush of 700 leaves on 24 branches",
        [mesh],
        [_ground(2.5, 2.5)],
        _gradient((0.45, 0.70, 0.22), (0.12, 0.35, 0.10)),
        {"az": 20, "el": 18, "dist": 3.4, "fov": 45, "y": 0.45},
        wind=0.2,
        player_lanes=[((-2.2, 0.9), (2.2, 0.9))],
    )


# Flutter masks on cloth peak at 0.3: the thesis's flutter moves up to 0.75 / stiffness m at mask
# 1 (std.sway), half the banner's height at the cloth spec's stiffness 0.6 (flutter_smooth: 0.3 x
# the wind's strength / stiffness).
EDGE = 0.3


def _sheet(nu: int, nv: int, corner, along_u, along_v, normal) -> tuple[np.ndarray, ...]:
    u, v, tris = _grid(nu, nv)
    p = np.asarray(corner) + u[:, None] * np.asarray(along_u) + v[:, None] * np.asarray(along_v)
    return u, v, p, np.tile(normal, (len(u), 1)).astype(float), tris


def _hanging(p, nrm, tris, loose, across, free_from: float, side: float) -> Mesh:
    """A sheet attached along one edge: `loose` runs from the attachment (0) to the free edge
    (1), `across` along the attachment (0..1). It flutters on the free edge (from `free_from`)
    and, the more the looser, along its two sides (within `side`). uv.x = loose (the cloth
    spec's ripple runs from the pole outwards), uv.y = across."""
    edge = np.maximum(
        np.clip((loose - free_from) / (1 - free_from), 0, 1),
        np.clip(1 - np.minimum(across, 1 - across) / side, 0, 1) * loose,
    )
    zero = loose * 0
    return Mesh(
        p,
        nrm,
        np.c_[loose, across],
        tris.astype("u4"),
        paint={"height": loose, "edge": EDGE * edge, "phase": zero, "variation": zero},
    )


def cloth() -> Scene:
    """A 2 x 1.6 m banner hanging from a bar between two posts; shots hit it."""
    u, v, p, nrm, tris = _sheet(48, 40, (-1, 2.0, 0), (2, 0, 0), (0, -1.6, 0), (0, 0, 1))
    mesh = _hanging(p, nrm, tris, loose=v, across=u, free_from=0.7, side=0.12)  # from the bar
    posts = [
        _box((-1.1, 0, -0.04), (-1.02, 2.1, 0.04), (0.3, 0.25, 0.2)),
        _box((1.02, 0, -0.04), (1.1, 2.1, 0.04), (0.3, 0.25, 0.2)),
    ]
    bar = _box((-1.1, 2.0, -0.03), (1.1, 2.06, 0.03), (0.3, 0.25, 0.2))
    return Scene(
        "cloth",
        "a 2 x 1.6 m banner hanging from a bar; two shots hit it",
        [mesh],
        [_ground(3, 3, (0.30, 0.36, 0.22)), *posts, bar],
        _stripes((0.80, 0.15, 0.12), (0.92, 0.88, 0.80)),
        {"az": 20, "el": 8, "dist": 4.2, "fov": 45, "y": 1.2},
        wind=0.12,
        wind_dir=-60,
        shot_points=[(-0.35, 1.1, 0.0), (0.45, 0.8, 0.0), (0.0, 1.4, 0.0)],
    )


def flag() -> Scene:
    """A 1.5 x 1 m flag on a 3 m pole; shots hit it."""
    u, v, p, nrm, tris = _sheet(40, 28, (0, 3.0, 0), (1.5, 0, 0), (0, -1.0, 0), (0, 0, 1))
    mesh = _hanging(p, nrm, tris, loose=u, across=v, free_from=0.6, side=0.1)  # from the pole
    pole = _box((-0.04, 0, -0.04), (0.0, 3.1, 0.04), (0.75, 0.75, 0.72))
    return Scene(
        "flag",
        "a 1.5 x 1 m flag on a pole; two shots hit it",
        [mesh],
        [_ground(3, 3, (0.30, 0.36, 0.22)), pole],
        _stripes((0.15, 0.25, 0.70), (0.95, 0.80, 0.20), bands=3),
        {"az": 25, "el": 5, "dist": 4.0, "fov": 45, "y": 2.2},
        target_x=0.7,
        wind=0.15,
        wind_dir=-75,
        shot_points=[(0.8, 2.5, 0.0), (1.1, 2.3, 0.0), (0.5, 2.7, 0.0)],
        params={"hanging": 0.0},
    )


def tent() -> Scene:
    """A 2.4 m ridge tent like the thesis's: pegged at the ground, held at the ridge ends."""
    nu, nv = 36, 18
    meshes_p, meshes_n, meshes_uv, loose, edge, tris_all = [], [], [], [], [], []
    offset = 0
    for sidez in (1, -1):
        u, v, p, nrm, tris = _sheet(
            nu, nv, (-1.2, 1.3, 0), (2.4, 0, 0), (0, -1.3, 1.0 * sidez), (0, 0.6, 0.8 * sidez)
        )
        meshes_p.append(p)
        meshes_n.append(nrm)
        meshes_uv.append(np.c_[v, u])
        # Held along the ridge ends and pegged at the ground: loosest mid-panel.
        loose.append(np.sin(np.pi * u) ** 0.7 * np.sin(np.pi * np.clip(v * 0.9 + 0.1, 0, 1)) ** 0.8)
        edge.append(np.clip(1 - np.minimum(u, 1 - u) / 0.15, 0, 1) * np.sin(np.pi * v))
        tris_all.append(tris + offset)
        offset += len(u)
    loose_all = np.concatenate(loose)
    mesh = Mesh(
        np.concatenate(meshes_p),
        np.concatenate(meshes_n),
        np.concatenate(meshes_uv),
        np.concatenate(tris_all).astype("u4"),
        paint={
            "height": loose_all,
            "edge": EDGE * np.concatenate(edge),
            "phase": loose_all * 0,
            "variation": loose_all * 0,
        },
    )
    poles = [
        _box((x - 0.03, 0, -0.03), (x + 0.03, 1.36, 0.03), (0.35, 0.3, 0.25)) for x in (-1.22, 1.22)
    ]
    return Scene(
        "tent",
        "a ridge tent like the thesis's, pegged at the ground",
        [mesh],
        [_ground(3, 3, (0.30, 0.36, 0.22)), *poles],
        _stripes((0.85, 0.55, 0.15), (0.70, 0.42, 0.10), bands=6),
        {"az": 35, "el": 20, "dist": 4.6, "fov": 45, "y": 0.6},
        wind=0.5,
        wind_dir=-50,
    )


SCENES = {"grass": grass, "bush": bush, "cloth": cloth, "flag": flag, "tent": tent}


def scene_for(manifest: dict) -> str:
    """The scene that fits an effect: a field -> the meadow (its update pass simulated),
    shots -> the hanging cloth, players or plant channels (phase, main bending) -> the grass
    field, else (the thesis's wind) -> the tent."""
    if any(v.get("fields") for v in manifest["variants"]):
        return "meadow"
    semantics = {u["semantic"] for v in manifest["variants"] for u in v["uniforms"]}
    channels = {c["name"] for c in manifest["channels"]}
    if "shot_position" in semantics or "shot_vector" in semantics:
        return "cloth"
    if "player_position" in semantics or channels & {"bend_stiffness", "phase", "edge_flutter"}:
        return "grass"
    return "tent"
