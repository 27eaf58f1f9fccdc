"""Grass that remembers (issue 23): a field of blades in a game scene, scored three ways.

    python bench/field_scene.py        # from the repository root

The scene: blades of the reference (bench/physics/blade.py: 0.5 m, s = 1, 1.49 Hz, air
damping exp(-t)) on a 5 cm grid, and a player, the pass-by's sphere (radius 0.25 m, centre
0.40 m up, 1.5 m/s), on six paths an engine sees every day:

  walk      straight along +x through the field
  stop      along +x for 1 s, then standing still (the velocity drops to 0 in one frame)
  turn90    along +x for 1 s, then along +z
  turn180   along +x for 1 s, then back along -x
  teleport  standing for 1 s, then standing 1 m behind (a respawn)
  above     the walk with the sphere's lowest point 0.5 m above the tips (a bridge)

Frames are 60 a second. Three models of the same scene:

  reference  one simulated chain per blade that the sphere can reach, on a ground (an inelastic
             penalty, no friction: a blade pressed under the body lies on the ground); a blade
             whose root never comes within the sphere's radius, horizontally, is never touched
             (there is no coupling between blades), so it stays exactly at rest and is not
             simulated;
  stateless  today's `touch_spring` + `bend_blade` (spec/foliage.sway's terms, the calibrated
             reach), evaluated by the IR evaluator per blade and frame: a function of this
             frame's player position and velocity only;
  field      a candidate update rule for a persistent field (a texel per blade, NumPy): a damped
             spring per texel (the blade's own first mode and air damping), and a contact that
             pushes the texel's contact point out of the body's cross-section at the height it
             meets the blade (none when the body is above the tips), inelastic (the blade takes
             the body's normal velocity); the vertex stage reads the texel's tip offset and bends
             it with `bend_blade` (evaluated by the IR evaluator, as the shader would).

Figures, per path: the largest per-frame tip step (m) and the number of blades whose tip jumps
more than 2 cm in one frame, each after the path's event (the stop, the turn, the teleport);
'ghosts': blades the body never came within its radius of that still move more than 1 cm; for
`walk`, the trail (tip lean 1 s after the body's closest pass, over the blade's peak lean,
median over the touched blades) and the settle time (from the last contact until the tip stays
within 5 % of its peak, median) against the reference's; for `above`, the largest tip offset.
Reference runs are cached in bench/physics/.cache/ (keyed by the source), a few minutes of CPU
each the first time.
"""

from __future__ import annotations

import hashlib
import inspect
import sys
import time
from dataclasses import dataclass
from pathlib import Path as _Path

import numpy as np

ROOT = _Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "src")]  # bench.physics, and swaygen from this checkout

from bench.physics import blade  # noqa: E402
from bench.physics import calibrated as C  # noqa: E402
from bench.physics import scenarios as sc  # noqa: E402
from bench.physics import terms as T  # noqa: E402
from swaygen.ir.evaluate import evaluate  # noqa: E402

FPS = 60
FRAME = 1 / FPS
DT = FRAME / 267  # the reference's step, 62.4 us: 267 steps a frame
EVENT = 1.0  # s: when the path stops, turns or teleports
GRID = 0.05  # m between blade roots
R = sc.PLAYER_R
Y = sc.PLAYER_Y
V = sc.PLAYER_V
L = blade.L
START = np.array([-0.5, 0.0])  # where every path starts (xz): the body reaches x = 0 at 1/3 s
# the field's extent (xz, m): the body starts outside it (a spawn in the grass is the teleport's
# case), and a blade past x = 2 m is passed too late for its trail to be scored
FIELD = (np.array([-0.2, -1.0]), np.array([2.0, 1.8]))


@dataclass(frozen=True)
class Path:
    name: str
    height: float  # the sphere centre's height (m)
    t_end: float = 3.0  # s simulated

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The sphere's centre (F, 3) and velocity (F, 3) at times t."""
        t = np.asarray(t, float)
        before = np.minimum(t, EVENT)[:, None]
        after = np.maximum(t - EVENT, 0)[:, None]
        ex = np.array([1.0, 0.0])
        turn = {
            "walk": ex,
            "stop": np.zeros(2),
            "turn90": np.array([0.0, 1.0]),
            "turn180": -ex,
            "above": ex,
        }
        if self.name == "teleport":
            xz = np.where(t[:, None] < EVENT, START + 1.5 * ex, START + 0.5 * ex)
            vel = np.zeros((len(t), 2))
        else:
            xz = START + V * before * ex + V * after * turn[self.name]
            vel = np.where(t[:, None] < EVENT, V * ex, V * turn[self.name])
        centre = np.stack([xz[:, 0], np.full(len(t), self.height), xz[:, 1]], 1)
        velocity = np.stack([vel[:, 0], np.zeros(len(t)), vel[:, 1]], 1)
        return centre, velocity


GROUND = Y
ABOVE = L + 0.5 + R  # the sphere's lowest point 0.5 m above the tips
PATHS = (
    Path("walk", GROUND, 5.0),  # 5 s: the settle time (to 5 % of the peak) is about 3 s
    Path("stop", GROUND),
    Path("turn90", GROUND),
    Path("turn180", GROUND),
    Path("teleport", GROUND),
    Path("above", ABOVE),
)


def frames(path: Path) -> np.ndarray:
    return np.arange(round(path.t_end * FPS) + 1) * FRAME


def roots(path: Path, reach: float) -> np.ndarray:
    """Blade roots (B, 2) on the grid within `reach` (horizontally) of the path."""
    centre, _ = path.at(np.linspace(0, path.t_end, 2000))
    lo = centre[:, [0, 2]].min(0) - reach
    hi = centre[:, [0, 2]].max(0) + reach
    gx = np.arange(np.floor(lo[0] / GRID), np.ceil(hi[0] / GRID) + 1) * GRID
    gz = np.arange(np.floor(lo[1] / GRID), np.ceil(hi[1] / GRID) + 1) * GRID
    grid = np.stack(np.meshgrid(gx, gz, indexing="ij"), -1).reshape(-1, 2)
    grid = grid[((grid >= FIELD[0] - 1e-9) & (grid <= FIELD[1] + 1e-9)).all(1)]
    d = np.linalg.norm(grid[:, None] - centre[None, :, [0, 2]], axis=-1).min(1)
    return grid[d <= reach]


# ---- the reference ----


def reference(path: Path, where: np.ndarray) -> np.ndarray:
    """Tip displacements (F, B, 3) of the simulated blades rooted at `where` (B, 2)."""
    key = hashlib.sha256(
        (
            (sc.HERE / "blade.py").read_text()
            + inspect.getsource(Path)
            + inspect.getsource(reference)
            + repr((path, where.round(6).tolist(), DT, FPS, R, Y, V, sc.K_CONTACT))
        ).encode()
    ).hexdigest()[:16]
    cache = sc.CACHE / f"field-{path.name}-{key}.npz"
    if cache.exists():
        return np.load(cache)["tip"]
    root3 = np.stack([where[:, 0], np.zeros(len(where)), where[:, 1]], 1)[:, None]  # (B, 1, 3)

    def contact(t: float, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        c, u = path.at(np.array([t]))
        d = x + root3 - c[0]  # the nodes are relative to their root
        r = np.sqrt(np.einsum("bjk,bjk->bj", d, d))
        n = d / np.maximum(r, 1e-9)[..., None]
        vn = np.einsum("bjk,bjk->bj", v - u[0], n)
        push = np.where(r < R, sc.K_CONTACT * (R - r) - sc.C_CONTACT * vn, 0)
        f = np.maximum(push, 0)[..., None] * n
        # the ground: the same inelastic penalty on a node below it (a blade pressed under the
        # body lies on the ground instead of passing through it); no friction
        y = x[..., 1]
        f[..., 1] += np.maximum(np.where(y < 0, -sc.K_CONTACT * y - sc.C_CONTACT * v[..., 1], 0), 0)
        return f

    run = blade.simulate(np.ones(len(where)), path.t_end, contact, frame=FRAME, dt=DT)
    tip = run.tip()
    sc.CACHE.mkdir(exist_ok=True)
    tmp = cache.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, tip=tip)
    tmp.replace(cache)
    return tip


# ---- the stateless term, through the IR evaluator ----


def _tip_vertex(p: T.Probe, where: np.ndarray) -> dict:
    """The tip vertex (xi = 1) of each blade rooted at `where`, painted as the harness paints."""
    rest = np.stack([where[:, 0], np.full(len(where), L), where[:, 1]], 1)
    return T.mesh_values(p.channels, rest, np.ones(len(where)))


def _per_blade(p: T.Probe, inputs: dict, params: dict, where: np.ndarray) -> np.ndarray:
    """The probe's displacement at every frame and blade tip, (F, B, 3)."""
    return T.displacement(p, inputs, params, _tip_vertex(p, where))


def stateless(path: Path, where: np.ndarray) -> np.ndarray:
    t = frames(path)
    centre, velocity = path.at(t)
    inputs = sc.frame_inputs("touch", t)
    inputs["player_position"] = np.concatenate([centre, np.zeros((len(t), 1))], 1)
    inputs["player_movement"] = np.concatenate([velocity, np.zeros((len(t), 1))], 1)
    return _per_blade(C.touch_spring_probe(), inputs, C.TOUCH_PARAMS, where)


# ---- the candidate field ----

OMEGA = 2 * np.pi * 1.494  # the reference blade's first mode at s = 1 (rad/s)
SIGMA = blade.SIGMA  # its air damping (1/s)


def contact_height(centre_y: float) -> tuple[float, float]:
    """Where the body meets an upright blade (m above the root) and the radius of its
    cross-section there: the widest section inside the blade's height, none above the tips."""
    a = float(np.clip(centre_y, 0.0, L))
    r2 = R * R - (centre_y - a) ** 2
    return a, float(np.sqrt(max(r2, 0.0)))


def lever(a: float) -> float:
    """A cantilever's tip offset over its offset at height a, loaded at a: (3 L - a) / (2 a)."""
    return (3 * L - a) / (2 * max(a, 1e-3))


def field(path: Path, where: np.ndarray) -> np.ndarray:
    """The candidate update rule, one step a frame; returns the tip offsets (F, B, 3) after
    `bend_blade`, as the vertex stage would draw them."""
    t = frames(path)
    centre, velocity = path.at(t)
    b = np.zeros((len(where), 2))  # tip offset (xz)
    w = np.zeros((len(where), 2))  # its rate
    out = np.zeros((len(t), len(where), 2))
    for f in range(1, len(t)):
        # the free blade: its first mode, semi-implicit Euler (omega FRAME = 0.16: stable)
        w += FRAME * (-(OMEGA**2) * b - 2 * SIGMA * w)
        b += FRAME * w
        a, rf = contact_height(centre[f, 1])
        if rf > 0:
            g = lever(a)
            c, u = centre[f, [0, 2]], velocity[f, [0, 2]]
            p = where + b / g - c  # the blade's point at the contact height, from the body
            d = np.linalg.norm(p, axis=1)
            n = p / np.maximum(d, 1e-6)[:, None]
            n[d < 1e-6] = [1.0, 0.0]
            # a blade pressed flat ahead of the body lies under it as the body passes over:
            # the body does not flip it to its other side
            flat = np.linalg.norm(b, axis=1) > 0.8 * L
            inside = (d < rf) & ~(flat & (np.einsum("bk,bk->b", n, b) < 0))
            # the contact pushes the point out of the body's section, inelastic (the blade
            # moves with the push), no faster than the body's surface plus 1 m/s: a texel's
            # point near the body's centre changes side over frames, not in one
            delta = g * (c + n * rf - where) - b
            most = (np.linalg.norm(u) * g + 1.0) * FRAME
            delta *= np.minimum(1, most / np.maximum(np.linalg.norm(delta, axis=1), 1e-9))[:, None]
            b[inside] += delta[inside]
            w[inside] = delta[inside] / FRAME
        # a blade bends no further than lying flat: its tip at most L from the root
        size = np.linalg.norm(b, axis=1)
        over = size > L
        if over.any():
            unit = b[over] / size[over][:, None]
            b[over] = unit * L
            w[over] -= np.maximum(np.einsum("bk,bk->b", w[over], unit), 0)[:, None] * unit
        out[f] = b
    # the vertex stage: bend_blade of the texel's tip offset (a vec3 side offset)
    probe = T.probe(
        "bend_blade(player_position.xyz, bend_stiffness, blade_length)", params=C.PARAMS
    )
    side = np.zeros((len(t) * len(where), 4))
    side[:, 0] = out[..., 0].ravel()
    side[:, 2] = out[..., 1].ravel()
    shown = _rows(probe, {"player_position": side}, {}, np.zeros((len(side), 2)))
    return shown.reshape(len(t), len(where), 3)


def _rows(p: T.Probe, inputs: dict, params: dict, where: np.ndarray) -> np.ndarray:
    """The probe at one tip vertex per row (rooted at where[i]), with per-row inputs by
    semantic, (N, 3); every other input is the harness's 'nothing here'."""
    n = len(where)
    base = sc.frame_inputs("touch", np.zeros(n))
    base["player_position"][:] = [sc.FAR, 0, sc.FAR, 0]
    base["player_movement"][:] = 0
    base.update(inputs)
    uni = {}
    for name, sem in p.uniforms.items():
        if sem in base:
            uni[name] = np.asarray(base[sem], float).reshape(n, -1)
        elif name in params or name in p.defaults:
            uni[name] = np.float64(params.get(name, p.defaults.get(name)))
    return evaluate(p.node, uni, _tip_vertex(p, where), per_row=True).reshape(n, 3)


# ---- figures ----


@dataclass
class Figures:
    step: float  # largest per-frame tip step after the event (m)
    jumps: int  # blades whose tip jumps > 2 cm in one frame after the event
    ghosts: int  # never-reached blades that move > 1 cm
    ghost_max: float  # their largest tip offset (m)
    peak: float  # the largest tip offset (m)


def figures(path: Path, tips: np.ndarray, where: np.ndarray) -> Figures:
    t = frames(path)
    centre, _ = path.at(t)
    after = t >= EVENT - 1e-9 if path.name not in ("walk", "above") else t >= 0
    steps = np.linalg.norm(np.diff(tips, axis=0), axis=-1)  # (F - 1, B)
    steps = steps[after[1:]]
    a, rf = contact_height(path.height)
    reach = np.linalg.norm(where[:, None] - centre[None, :, [0, 2]], axis=-1).min(1)
    never = reach >= max(rf, 1e-9) + GRID / 2 if rf > 0 else np.ones(len(where), bool)
    mag = np.linalg.norm(tips, axis=-1)
    ghost_mag = mag[:, never].max(0) if never.any() else np.zeros(1)
    return Figures(
        step=float(steps.max()),
        jumps=int((steps > 0.02).any(0).sum()),
        ghosts=int((ghost_mag > 0.01).sum()),
        ghost_max=float(ghost_mag.max()),
        peak=float(mag.max()),
    )


def trail(path: Path, tips: np.ndarray, where: np.ndarray, touched: np.ndarray) -> tuple:
    """Median over the touched blades: the tip lean 1 s after the body's closest pass over the
    blade's peak lean, and the settle time (from the last frame the root is within the body's
    radius until the tip stays within 5 % of its peak; bench/physics's definition, with the
    contact read from the path)."""
    t = frames(path)
    centre, _ = path.at(t)
    dist = np.linalg.norm(where[:, None] - centre[None, :, [0, 2]], axis=-1)  # (B, F)
    closest = dist.argmin(1)
    mag = np.linalg.norm(tips, axis=-1)  # (F, B)
    later = np.minimum(closest + FPS, len(t) - 1)
    lean = mag[later, np.arange(len(where))] / np.maximum(mag.max(0), 1e-9)
    settle = []
    for b in np.nonzero(touched)[0]:
        in_contact = np.nonzero(dist[b] < R)[0]
        release = in_contact[-1] + 1 if len(in_contact) else 0
        outside = np.nonzero(mag[release:, b] > 0.05 * mag[:, b].max())[0]
        settle.append((outside[-1] + 1 if len(outside) else 0) * FRAME)
    return float(np.median(lean[touched])), float(np.median(settle))


def main() -> None:
    print(
        f"scene: blades on a {GRID * 100:.0f} cm grid, s = 1, sphere r = {R} m, "
        f"{V} m/s, {FPS} fps; event at {EVENT} s"
    )
    for path in PATHS:
        t0 = time.perf_counter()
        # every blade the stateless term can reach, and the reference's touched ones among them
        where = roots(path, C.TOUCH_RADIUS * 4)
        a, rf = contact_height(path.height)
        reachable = (
            np.linalg.norm(
                where[:, None] - path.at(np.linspace(0, path.t_end, 2000))[0][None, :, [0, 2]],
                axis=-1,
            ).min(1)
            < R + GRID
        )
        ref = np.zeros((len(frames(path)), len(where), 3))
        if rf > 0:
            ref[:, reachable] = reference(path, where[reachable])
        models = {
            "reference": ref,
            "stateless": stateless(path, where),
            "field": field(path, where),
        }
        print(f"\n{path.name} ({len(where)} blades, {reachable.sum()} simulated)")
        print("  model        step(m)  jumps>2cm  ghosts>1cm  ghost_max(m)  peak(m)")
        for name, tips in models.items():
            fg = figures(path, tips, where)
            print(
                f"  {name:<11} {fg.step:8.3f}  {fg.jumps:9d}  {fg.ghosts:10d}  "
                f"{fg.ghost_max:12.3f}  {fg.peak:7.3f}"
            )
        if path.name == "walk":
            touched = np.linalg.norm(ref, axis=-1).max(0) > 0.01
            peak = np.linalg.norm(ref[:, touched], axis=-1).max(0)
            for name, tips in models.items():
                lean, settle = trail(path, tips, where, touched)
                err = np.linalg.norm(tips[:, touched] - ref[:, touched], axis=-1)
                resid = np.sqrt((err**2).mean(0)) / peak
                print(
                    f"  {name:<11} trail at 1 s {lean:5.1%} of peak, settle {settle:.2f} s, "
                    f"tip residual {np.median(resid):5.1%} (median over {touched.sum()} blades)"
                )
        print(f"  ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
