"""The reference blade in game situations (issue 24): its own weight, quadratic pressure drag
(aero.py), a body with friction (contact.py), and the scenarios a player sees.

Everything of blade.py stays (the chain, its beam and elastica checks, its 1 s^-1 damping); what
this adds:
- gravity on every node (g = 9.81 m/s^2 down -y): the blade's own weight, q = rho A g =
  0.0196 N/m, q L^3 / EI = 2.73 / s. An upright blade buckles under its own weight above
  q L^3 / EI = 7.837 (Greenhill), i.e. below s = 0.35 at 0.5 m: such a blade droops as soon as
  anything pushes it, and a material of s = 1 buckles at 1.42x the nominal length. The blade is
  settled under its weight first (1 s at 10 s^-1 damping); the motion is measured from that
  settled shape, the mesh an engine has (for an upright blade it differs from the straight one
  by its axial shortening only, ~1e-5 m).
- the wind as a speed, pushing by the quadratic law on the relative velocity (aero.py), the
  mean speed aero.U0 = 1.26 m/s whose load on the straight blade is the issue-9 WIND_Q; gusts
  of +-50 % in the load on the straight blade (U^2 = U0^2 (1 + 0.5 sin(2 pi 0.5 Hz t))).
- contact with friction 0.3 (contact.py; the body is the issue-9 sphere).

Blades of several lengths in one material (`length_module`): blade.py's own source with L, the
stretch spring (EA = 75 N kept) and the step (as L^2 below the nominal length) replaced, EI
kept at the nominal blade's s EI0.

Runs are cached in bench/physics/.cache/ keyed by this file's, aero.py's, contact.py's and
blade.py's source and the scenario.
"""

from __future__ import annotations

import hashlib
import inspect
import re
import types
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bench.physics import aero, blade, contact
from bench.physics import scenarios as sc

HERE = Path(__file__).resolve().parent
G = 9.81
SETTLE = 1.0  # s of settling under the weight (damped at SETTLE_SIGMA) before t = 0
SETTLE_SIGMA = 10.0
GAME_S = (0.5, 1.0, 2.0, 4.0)  # the stiffnesses of the touch and shot targets
WIND_S = (0.1, 0.2, 0.5, 1.0, 2.0, 4.0, 8.0)
STEP_S = (0.25, 0.5, 1.0, 2.0, 4.0)
STEP_T = 0.2  # s: the wind steps from calm to aero.U0
WIND_LEAD = 4.0  # s before the window (the air's damping adds 2.3 s^-1 at U0)
LENGTHS = (0.5, 0.75, 1.0, 1.5, 2.0)  # x the nominal 0.5 m
LENGTH_S = 4.0  # their material: stiff enough that 2x (1 m) stands under its own weight
GREENHILL = 7.837347  # q L^3 / EI at which an upright column buckles under its own weight
HEAD = 1.7  # m: head height of a shot
WALL_HIT = 1.5  # m: a bullet hitting a wall this high
ABOVE_TIPS = 0.5  # m between the tips and the lowest point of a body or shot above them
BRIDGE = 3.0  # m: a player's ground on a bridge


@dataclass(frozen=True)
class GameScenario:
    name: str
    s: tuple[float, ...]
    t_end: float
    window: tuple[float, float]
    wind: str = "none"  # 'none', 'gust', 'step'
    path: contact.Path | None = None
    shot: bool = False
    note: str = field(default="", compare=False)


def _walk(**kw) -> contact.Path:
    return contact.Path(**kw)


SCENARIOS = {
    g.name: g
    for g in (
        GameScenario("pass_by", GAME_S, 4.0, (0.0, 3.0), path=_walk(), note="0.12 m beside"),
        GameScenario("walk_through", GAME_S, 4.0, (0.0, 3.0), path=_walk(side=0.0)),
        GameScenario(
            "stand_beside",
            GAME_S,
            3.0,
            (0.0, 3.0),
            path=_walk(kind="step_in", speed=1.0),
            note="standing at x = 0, 0.12 m beside, from before t = 0",
        ),
        GameScenario(
            "running", GAME_S, 3.0, (0.0, 3.0), path=_walk(speed=4.0, x0=-1.0), note="4 m/s"
        ),
        GameScenario(
            "stopping",
            GAME_S,
            4.0,
            (0.0, 3.0),
            path=_walk(kind="stop", turn_x=0.0),
            note="brakes at 5 m/s^2 to stand beside the blade",
        ),
        GameScenario("turn90", GAME_S, 4.0, (0.0, 3.0), path=_walk(kind="turn90")),
        GameScenario("turn180", GAME_S, 4.0, (0.0, 3.0), path=_walk(kind="turn180", turn_x=0.1)),
        GameScenario("shot_gravity", GAME_S, 3.0, (0.0, 3.0), shot=True),
        GameScenario(
            "wind_gust", WIND_S, WIND_LEAD + 3.0, (WIND_LEAD, WIND_LEAD + 3.0), wind="gust"
        ),
        GameScenario("wind_step", STEP_S, 3.0, (0.0, 3.0), wind="step"),
    )
}
# the reference blade does not move in these (nothing reaches it): the terms' motion is the
# figure; calm air is simulated too, as the check that the settled blade stays put
CALM = GameScenario("calm", (1.0,), 3.0, (0.0, 3.0))


def weight(mod: types.ModuleType = blade) -> np.ndarray:
    """The nodes' weight (1, N, 3), newtons."""
    w = np.zeros((1, mod.N, 3))
    w[0, :, 1] = -G * mod.MASS
    return w


def wind_speed(kind: str, t: float) -> float:
    if kind == "gust":
        return aero.U0 * np.sqrt(1 + sc.GUST * np.sin(2 * np.pi * sc.GUST_HZ * t))
    if kind == "step":
        return aero.U0 if t >= STEP_T else 0.0
    return 0.0


def forcing(g: GameScenario, mod: types.ModuleType = blade, dt: float = blade.DT) -> blade.Forcing:
    """Weight + drag (+ the body, with friction), on blades of module `mod`."""
    w = weight(mod)
    touch = contact.friction_contact(g.path, dt=dt) if g.path is not None else None

    def force(t: float, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        f = np.broadcast_to(w, x.shape).copy()
        u = wind_speed(g.wind, t)
        if u > 0 or g.wind != "none":
            wind = np.zeros((x.shape[0], 3))
            wind[:, 0] = u
            f += aero.blade_drag(x, v, wind, share=mod.SHARE)
        if touch is not None:
            f += touch(t, x, v)
        return f

    return force


def _settle(g: GameScenario, s: np.ndarray, mod: types.ModuleType, dt: float) -> np.ndarray:
    """The blades settled under their weight for SETTLE s before t = 0 (a body that is there
    from the start, 'step_in', arrives during it: its clock runs from -SETTLE)."""
    w = weight(mod)
    body = forcing(g, mod, dt) if g.path is not None and g.path.kind == "step_in" else None

    def force(t: float, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        if body is not None:
            return body(t - SETTLE, x, v)
        return np.broadcast_to(w, x.shape).copy()

    return mod.simulate(s, SETTLE, force, sigma=SETTLE_SIGMA, frame=SETTLE, dt=dt).x[-1]


def simulate(g: GameScenario, mod: types.ModuleType = blade, dt: float = blade.DT) -> blade.Run:
    s = np.asarray(g.s, float)
    x0 = _settle(g, s, mod, dt)
    force = forcing(g, mod, dt)
    if not g.shot:
        run = mod.simulate(s, g.t_end, force, x0=x0, frame=sc.FRAME, dt=dt)
        return blade.Run(run.t, run.x, s)
    # at rest until the kick (scenarios.SHOT_T), then kicked as scenarios.shot_run
    v0 = np.zeros_like(x0)
    v0[:, sc.SHOT_NODE - 1, 0] = sc.SHOT_DV
    run = mod.simulate(s, g.t_end - sc.SHOT_T, force, x0=x0, v0=v0, frame=sc.FRAME, dt=dt)
    before = round(sc.SHOT_T / sc.FRAME)
    rest = np.broadcast_to(x0, (before, *x0.shape))
    return blade.Run(np.arange(before + len(run.t)) * sc.FRAME, np.concatenate([rest, run.x]), s)


def _key(*parts: object) -> str:
    """The cache key: blade.py, aero.py, contact.py, the simulation's own functions and
    constants here, and the run's parameters (editing the analysis reruns nothing)."""
    src = "".join((HERE / f).read_text() for f in ("aero.py", "contact.py", "blade.py"))
    src += "".join(
        inspect.getsource(f)
        for f in (weight, wind_speed, forcing, _settle, simulate, length_module)
    )
    consts = (G, SETTLE, SETTLE_SIGMA, STEP_T, sc.FRAME, sc.SHOT_T, sc.SHOT_DV, sc.SHOT_NODE)
    return hashlib.sha256((src + repr(consts) + repr(parts)).encode()).hexdigest()[:16]


def run(name: str) -> tuple[blade.Run, np.ndarray]:
    """The scenario's run (cached) and its settled rest (B, N, 3)."""
    g = CALM if name == "calm" else SCENARIOS[name]
    return _cached(name, _key(g), lambda: simulate(g))


def _cached(name: str, key: str, make) -> tuple[blade.Run, np.ndarray]:
    path = sc.CACHE / f"game-{name}-{key}.npz"
    if path.exists():
        z = np.load(path)
        return blade.Run(z["t"], z["x"], z["s"]), z["rest"]
    r = make()
    # the settled rest: the first frame (the blade at rest there in every scenario)
    rest = r.x[0].copy()
    sc.CACHE.mkdir(exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, t=r.t, x=r.x, s=r.s, rest=rest)
    tmp.replace(path)
    return r, rest


# ---- blades of several lengths in one material ----


def length_module(scale: float) -> types.ModuleType:
    """blade.py for a blade `scale` times the nominal length in the same material: L, the
    stretch spring (EA = 75 N) and DT (x scale^2 below 1: the bending's fastest mode goes as
    1 / h^2) replaced, EI0 kept at the nominal blade's."""
    src = (HERE / "blade.py").read_text()
    length = blade.L * scale
    for name, value in (
        ("L", length),
        ("EI0", blade.EI0),
        ("K_STRETCH", blade.K_STRETCH * blade.H / (length / blade.N)),
        ("DT", blade.DT * min(1.0, scale * scale)),
    ):
        src, n = re.subn(rf"^{name} = .*$", f"{name} = {value!r}", src, count=1, flags=re.M)
        assert n == 1, f"blade.py no longer sets {name} on a line of its own"
    mod = types.ModuleType(f"blade_x{scale:g}")
    exec(compile(src, str(HERE / "blade.py"), "exec"), mod.__dict__)
    return mod


LENGTH_WIND = GameScenario(
    "lengths", (LENGTH_S,), WIND_LEAD + 3.0, (WIND_LEAD, WIND_LEAD + 3.0), "gust"
)


def length_run(scale: float) -> tuple[blade.Run, np.ndarray]:
    """The gusting wind (quadratic drag, weight) on a blade `scale` x 0.5 m of s = LENGTH_S."""
    mod = length_module(scale)
    return _cached(
        f"length{scale:g}",
        _key(LENGTH_WIND, scale),
        lambda: simulate(LENGTH_WIND, mod, mod.DT),
    )


# ---- the reference's own figures ----


def step_figures(t: np.ndarray, tip: np.ndarray, start: float = STEP_T) -> dict[str, float]:
    """A step response's rise time (10-90 % of the final value, s), overshoot (peak over final,
    less 1) and ringing frequency (Hz, from the crossings of the final value), from tip (F,)
    (the offset along the wind); the final value is the mean over the last second."""
    i = t >= start - 1e-9
    t, y = t[i] - start, tip[i]
    final = float(np.mean(y[t >= t[-1] - 1.0]))
    if abs(final) < 1e-12:
        return {"final": final, "rise": np.nan, "overshoot": np.nan, "ring_hz": np.nan}
    y = y / final
    t10 = np.interp(0.1, np.maximum.accumulate(y), t)
    t90 = np.interp(0.9, np.maximum.accumulate(y), t)
    z = y - 1
    # the ringing's crossings while it is above 2 % of the final value (later ones are noise;
    # a heavily damped blade crosses twice: half a period)
    loud = np.nonzero(np.abs(z) > 0.02)[0]
    z = z[: loud[-1] + 1] if len(loud) else z
    c = np.nonzero(np.signbit(z[:-1]) != np.signbit(z[1:]))[0]
    ring = (len(c) - 1) / 2 / (t[c[-1]] - t[c[0]]) if len(c) >= 2 else np.nan
    return {"final": final, "rise": t90 - t10, "overshoot": float(y.max() - 1), "ring_hz": ring}


def buckling_stiffness(scale: float = 1.0) -> float:
    """The s below which an upright blade `scale` x 0.5 m buckles under its own weight."""
    q = blade.RHO_A * G
    return q * (blade.L * scale) ** 3 / (GREENHILL * blade.EI0)
