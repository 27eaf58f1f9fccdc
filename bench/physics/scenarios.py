"""The blade scenarios of issue 9, as reference runs and as the per-frame inputs a term sees.

World frame: the blade's root at the origin, the blade along +y; the wind and the shot push
along +x; the player walks along +x, 0.12 m to the side (+z).

Each scenario simulates a batch of stiffnesses at once and records 100 frames a second. The
runs are cached under bench/physics/.cache/, keyed by the source of the reference.
"""

from __future__ import annotations

import hashlib
import inspect
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bench.physics import blade, cloth
from bench.physics.blade import EI0, SHARE, L, Run

HERE = Path(__file__).resolve().parent
CACHE = HERE / ".cache"
FRAME = 0.01  # s between recorded frames (100 fps)
WINDOW = 3.0  # s: the metric's window

# (a) wind: a steady drag plus a +-50 % sinusoidal gust at 0.5 Hz (a 2 s gust period, below
# the blade's 1.5 Hz at s = 1 and at the 0.47 Hz of s = 0.1). The mean load alone would bend
# a blade of s = 1 by 10 % of its length (q L^4 / 8 EI0 = 0.05 m).
WIND_Q = 8 * EI0 * 0.1 * L / L**4  # N/m
GUST = 0.5  # relative gust amplitude
GUST_HZ = 0.5
WIND_LEAD = 6.0  # s of lead-in before the window: the start-up transient decays as exp(-6)

# (b) touch: a sphere (radius 0.25 m, centre 0.40 m up) passing 0.12 m beside the blade at
# 1.5 m/s along +x, from x = -0.5 m (out of reach) at t = 0. Contact is a stiff penalty
# spring on each node inside the sphere, pushing it out along the radius, with a dashpot
# (inelastic contact).
PLAYER_R = 0.25
PLAYER_Y = 0.40
PLAYER_SIDE = 0.12
PLAYER_V = 1.5
PLAYER_X0 = -0.5
K_CONTACT = 2000.0  # N/m per node (penetration ~1e-5 m)
C_CONTACT = 2 * np.sqrt(K_CONTACT * blade.RHO_A * blade.H)  # N s/m: critical for one node

# (c) shot: an impulse at 0.7 L (node 14), along +x, at t = 0.2 s: a velocity kick of
# SHOT_DV on that node's mass.
SHOT_NODE = 14
SHOT_T = 0.2
SHOT_DV = 5.0  # m/s
SHOT_J = SHOT_DV * blade.MASS[SHOT_NODE - 1]  # N s
SHOOTER = 5.0  # m: 'shot_ray' gives the shooter's position, this far back along the shot

STIFFNESSES = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)


@dataclass(frozen=True)
class Scenario:
    name: str
    s: tuple[float, ...]
    t_end: float  # s simulated
    window: tuple[float, float]  # the metric's window (s)
    extra: dict = field(default_factory=dict, hash=False, compare=False)


WIND = Scenario("wind", (0.1, 0.2, 1.0, 8.0), WIND_LEAD + WINDOW, (WIND_LEAD, WIND_LEAD + WINDOW))
TOUCH = Scenario("touch", STIFFNESSES, 4.0, (0.0, WINDOW))
SHOT = Scenario("shot", STIFFNESSES, WINDOW, (0.0, WINDOW))
SCENARIOS = {sc.name: sc for sc in (WIND, TOUCH, SHOT)}


def player_centre(t: np.ndarray | float) -> np.ndarray:
    """The sphere's centre at time t, (..., 3)."""
    t = np.asarray(t, float)
    return np.stack(
        [PLAYER_X0 + PLAYER_V * t, np.full_like(t, PLAYER_Y), np.full_like(t, PLAYER_SIDE)], -1
    )


# ---- forcings ----


def wind_force(q0: np.ndarray, hz: np.ndarray) -> blade.Forcing:
    """Drag of a wind along +x whose load per length is q0 (1 + GUST sin(2 pi hz t)), per row."""

    def force(t: float, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        q = np.zeros((len(q0), 3))
        q[:, 0] = q0 * (1 + GUST * np.sin(2 * np.pi * hz * t))
        return blade.drag(x, q)

    return force


def contact_force(t: float, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Penalty contact with the player's sphere, inelastic: a spring k (R - d) along the outward
    radius plus a critically damped dashpot on the normal relative velocity, never pulling
    (a leg does not throw a blade off elastically; the blade slides round it)."""
    d = x - player_centre(t)
    r = np.sqrt(np.einsum("bjk,bjk->bj", d, d))
    n = d / np.maximum(r, 1e-9)[..., None]
    vn = np.einsum("bjk,bjk->bj", v - np.array([PLAYER_V, 0, 0]), n)
    push = np.where(r < PLAYER_R, K_CONTACT * (PLAYER_R - r) - C_CONTACT * vn, 0)
    return np.maximum(push, 0)[..., None] * n


# ---- reference runs ----


def _key(fns: tuple, consts: tuple, *parts: object) -> str:
    """A cache key: blade.py, the run's own functions and constants, and its parameters, so
    that editing the analysis (or another scenario) does not rerun a simulation."""
    src = (HERE / "blade.py").read_text() + "".join(inspect.getsource(f) for f in fns)
    return hashlib.sha256((src + repr(consts) + repr(parts)).encode()).hexdigest()[:16]


def _cached(name: str, key: str, make) -> Run:
    path = CACHE / f"{name}-{key}.npz"
    if path.exists():
        z = np.load(path)
        return Run(z["t"], z["x"], z["s"])
    run = make()
    CACHE.mkdir(exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, t=run.t, x=run.x, s=run.s)
    tmp.replace(path)
    return run


def wind_run(
    s: tuple[float, ...] = WIND.s,
    hz: float | tuple = GUST_HZ,
    q0: float = WIND_Q,
    t_end: float = WIND.t_end,
) -> Run:
    """The blade from rest, in the gusting wind from t = 0 (one row per stiffness and gust)."""
    s = np.asarray(s, float)
    hz_row = np.broadcast_to(np.asarray(hz, float), s.shape)
    q_row = np.broadcast_to(np.asarray(q0, float), s.shape)
    key = _key(
        (wind_force, wind_run), (GUST, FRAME), s.tolist(), hz_row.tolist(), q_row.tolist(), t_end
    )
    return _cached(
        "wind",
        key,
        lambda: blade.simulate(s, t_end, wind_force(q_row, hz_row), frame=FRAME),
    )


def touch_run(s: tuple[float, ...] = TOUCH.s, t_end: float = TOUCH.t_end) -> Run:
    s = np.asarray(s, float)
    return _cached(
        "touch",
        _key(
            (player_centre, contact_force, touch_run),
            (PLAYER_R, PLAYER_Y, PLAYER_SIDE, PLAYER_V, PLAYER_X0, K_CONTACT, C_CONTACT, FRAME),
            s.tolist(),
            t_end,
        ),
        lambda: blade.simulate(s, t_end, contact_force, frame=FRAME),
    )


def shot_run(s: tuple[float, ...] = SHOT.s, t_end: float = SHOT.t_end) -> Run:
    """At rest until SHOT_T, then the kick: simulated from the kick on."""
    s = np.asarray(s, float)

    def make() -> Run:
        v0 = np.zeros((len(s), blade.N, 3))
        v0[:, SHOT_NODE - 1, 0] = SHOT_DV
        run = blade.simulate(s, t_end - SHOT_T, v0=v0, frame=FRAME)
        before = round(SHOT_T / FRAME)
        rest = np.broadcast_to(blade.rest_nodes(), (before, len(s), blade.N, 3))
        return Run(np.arange(before + len(run.t)) * FRAME, np.concatenate([rest, run.x]), s)

    key = _key((shot_run,), (SHOT_NODE, SHOT_T, SHOT_DV, FRAME), s.tolist(), t_end)
    return _cached("shot", key, make)


def reference(name: str) -> Run:
    return {"wind": wind_run, "touch": touch_run, "shot": shot_run}[name]()


# ---- per-frame inputs for a term (semantic -> (F, 4) or (F,)) ----

FAR = 1e4  # a player or shot that is nowhere near


def frame_inputs(name: str, t: np.ndarray, knobs: dict[str, float] | None = None) -> dict:
    """The engine's per-frame inputs in scenario `name` at times t, under the standard
    semantics (src/swaygen/ir/uniforms.py). `knobs` are what an engine or artist would choose:
    wind_scale (wind.xyz's strength), shot_scale (shot_vector.w), shot_hold (s the engine keeps
    a shot's inputs set; the thesis shot has no time of its own). 'shot_ray' is the shot
    with shot_position = the shooter's position (SHOOTER m back along the shot, at the hit's
    height) instead of the hit point: the thesis's ray form."""
    k = {"wind_scale": 1.0, "shot_scale": 1.0, "shot_hold": np.inf, **(knobs or {})}
    f = len(t)
    out = {"time": t.copy()}
    wind = np.zeros((f, 4))
    pos = np.tile([FAR, 0, FAR, 0], (f, 1)).astype(float)
    mov = np.zeros((f, 4))
    shot_p = np.tile([FAR, 0, FAR, 1e9], (f, 1)).astype(float)
    shot_v = np.zeros((f, 4))
    if name == "wind":
        # the thesis's wind vec4: xyz = direction * strength, w = the gust's angular speed
        wind[:, 0] = k["wind_scale"]
        wind[:, 3] = 2 * np.pi * GUST_HZ
    elif name == "touch":
        pos[:, :3] = player_centre(t)
        mov[:, 0] = PLAYER_V
    elif name in ("shot", "shot_ray", "cloth"):
        # blade: hit at 0.7 L along +x; cloth: hit in the centre of the sheet along +z
        if name == "shot":
            shot_p[:] = [0, SHOT_NODE * blade.H, 0, SHOT_T]
            shot_v[:, 0] = 1
        elif name == "shot_ray":
            shot_p[:] = [-SHOOTER, SHOT_NODE * blade.H, 0, SHOT_T]
            shot_v[:, 0] = 1
        else:
            shot_p[:] = [0, cloth.SIZE / 2, 0, cloth.HIT_T]
            shot_v[:, 2] = 1
        held = (t >= shot_p[0, 3]) & (t < shot_p[0, 3] + k["shot_hold"])
        shot_v[:, 3] = np.where(held, k["shot_scale"], 0)
    out.update(
        wind=wind,
        player_position=pos,
        player_movement=mov,
        shot_position=shot_p,
        shot_vector=shot_v,
    )
    return out


def window_frames(run: Run, window: tuple[float, float]) -> np.ndarray:
    """Indices of the frames in [start, end)."""
    return np.nonzero((run.t >= window[0] - 1e-9) & (run.t < window[1] - 1e-9))[0]


# ---- the reference's own figures ----


def linear_response(s: float = 1.0, hz: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Frequency response of the tip to a uniform load along x, linearised about the straight
    blade: H(w) = tip[(K - w^2 M + i w C)^-1 F] / tip[K^-1 F] (complex; |H| = gain over the
    static deflection, -arg H = phase lag). K by finite differences of the real forces."""
    hz = np.linspace(0.05, 4, 800) if hz is None else hz
    k = blade.hinge_stiffness(np.array([s]))
    x0 = blade.rest_nodes()[None]
    n = 3 * blade.N
    stiff = np.empty((n, n))
    eps = 1e-7
    f0 = blade.internal_forces(x0, k).ravel()
    for j in range(n):
        y = x0.ravel().copy()
        y[j] += eps
        stiff[:, j] = -(blade.internal_forces(y.reshape(x0.shape), k).ravel() - f0) / eps
    m = np.repeat(blade.MASS, 3)
    load = np.zeros((blade.N, 3))
    load[:, 0] = SHARE
    load = load.ravel()
    tip = 3 * (blade.N - 1)
    static = np.linalg.solve(stiff, load)[tip]
    h = []
    for w in 2 * np.pi * hz:
        a = stiff - w * w * np.diag(m) + 1j * w * 2 * blade.SIGMA * np.diag(m)
        h.append(np.linalg.solve(a, load)[tip] / static)
    return hz, np.array(h)


def harmonic(t: np.ndarray, y: np.ndarray, hz: float) -> complex:
    """Least-squares fit y = c + Re(A e^{i 2 pi hz t}); returns A (amplitude and phase)."""
    w = 2 * np.pi * hz
    basis = np.stack([np.ones_like(t), np.cos(w * t), -np.sin(w * t)], 1)
    c = np.linalg.lstsq(basis, y, rcond=None)[0]
    return complex(c[1], c[2])


def touch_figures(run: Run) -> dict[str, np.ndarray]:
    """Per stiffness: peak tip offset, overshoot after the player leaves (the largest swing to
    the other side, over the peak push) and settle time (from the last contact until the tip
    stays within 5 % of the peak)."""
    tip = run.tip()  # (F, B, 3)
    mag = np.linalg.norm(tip, axis=-1)
    peak_i = mag.argmax(0)
    out = {"peak": mag.max(0), "overshoot": [], "settle": [], "release": []}
    centre = player_centre(run.t)  # (F, 3)
    for b in range(tip.shape[1]):
        d = np.linalg.norm(run.x[:, b] - centre[:, None], axis=-1).min(-1)  # (F,)
        # in contact: within 1 mm of the sphere (frames are 10 ms apart; a light blade can
        # fly clear of the sphere between frames while still being pushed)
        touching = np.nonzero(d < PLAYER_R + 1e-3)[0]
        release = touching[-1] + 1
        push = tip[peak_i[b], b] / mag[peak_i[b], b]
        back = -(tip[release:, b] @ push)
        out["overshoot"].append(back.max() / mag[peak_i[b], b])
        outside = np.nonzero(mag[release:, b] > 0.05 * mag[peak_i[b], b])[0]
        last = outside[-1] + 1 if len(outside) else 0
        out["settle"].append(last * FRAME)
        out["release"].append(run.t[release])
    return {k: np.asarray(v) for k, v in out.items()}


def power_law(s: np.ndarray, y: np.ndarray) -> float:
    """The exponent p of a least-squares fit y ~ s^p."""
    return float(np.polyfit(np.log(s), np.log(y), 1)[0])
