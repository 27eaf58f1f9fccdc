"""The reference grass blade: a clamped chain of point masses with bending and stretching springs.

A blade L = 0.5 m long, linear density rho A = 2 g/m, is cut into N = 20 segments of length
h = L / N; the root node sits at the origin and the blade stands along +y. Node i (1..N) is at
height i h and carries the mass of its share of the blade: rho A h, the tip rho A h / 2 (lumped
mass, the trapezoidal rule).

Bending is a rotational spring at every joint with moment k theta (theta = the angle between
the two segments, the exact angle in 3D, so large bends stay elastic). A joint stands for the
length of blade around it: k = EI / h at the interior joints, and k = EI / (h / 2) = 2 EI / h at
the root, which stands for the first half segment against the clamp (the clamp direction is +y).
With this midpoint rule the curvature M / EI is integrated over each segment's own half length,
so the static tip deflections and the first frequency converge as 1 / N^2: at N = 20 they are
0.1 %, 0.25 % and 0.1 % off beam theory (a uniform k = EI / h at every joint, the plain finite
difference, is 7.6 % too soft at N = 20). EI = s x EI0, with EI0 chosen so that beam theory gives
a first natural frequency of 1.5 Hz at s = 1.

Stretching: a stiff axial spring per segment, so the length is kept to ~1e-4.
Air damping: a force -2 sigma m v, so a free vibration decays as exp(-sigma t), sigma = 1 s^-1.
Wind: a drag force per unit length on the part of the wind normal to the blade, q = c (w - (w.t)t)
(t = the local tangent), linear in the wind (drag on the wind, not on the relative velocity, so
the damping stays the stated one).
Time: semi-implicit (symplectic) Euler, dt = 62.5 us (stable up to s = 8 and beyond).

Everything is vectorised over a batch of blades (one stiffness each): positions are (B, N, 3).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

L = 0.5  # blade length (m)
N = 20  # point masses
RHO_A = 0.002  # linear density (kg/m): 2 g/m
H = L / N  # segment length (m)
F1 = 1.5  # first natural frequency at s = 1 (Hz)
BETA1 = 1.8751040687119611  # first root of 1 + cos(b) cosh(b) = 0 (clamped-free beam)
# f1 = beta1^2 / (2 pi L^2) sqrt(EI / rho A)  =>  EI0 = rho A (2 pi f1 L^2 / beta1^2)^2
EI0 = RHO_A * (2 * np.pi * F1 * L**2 / BETA1**2) ** 2
SIGMA = 1.0  # air damping: amplitude decay rate (1/s)
K_STRETCH = 3000.0  # axial spring per segment (N/m): EA = K h = 75 N
DT = 1 / 16000  # time step (s): 62.5 us
UP = np.array([0.0, 1.0, 0.0])

# lumped masses (kg) and the length of blade each node stands for (m), nodes 1..N
MASS = np.full(N, RHO_A * H)
MASS[-1] /= 2
SHARE = MASS / RHO_A


def rest_nodes() -> np.ndarray:
    """Rest positions of nodes 1..N, shape (N, 3)."""
    return np.outer(np.arange(1, N + 1) * H, UP)


def rest_vertices() -> np.ndarray:
    """The blade's mesh vertices at rest: the root and the N nodes, shape (N + 1, 3)."""
    return np.vstack([np.zeros(3), rest_nodes()])


def hinge_stiffness(s: np.ndarray) -> np.ndarray:
    """k per joint (N m / rad), shape (B, N): joint 0 is the root (2 EI / h), then EI / h."""
    k = np.full((len(s), N), EI0 / H) * np.asarray(s, float)[:, None]
    k[:, 0] *= 2
    return k


def internal_forces(x: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Bending and stretching forces on nodes 1..N, shape (B, N, 3)."""
    b = x.shape[0]
    seg = np.diff(x, axis=1, prepend=np.zeros((b, 1, 3)))  # u_j = x_{j+1} - x_j, j = 0..N-1
    ln = np.sqrt(np.einsum("bjk,bjk->bj", seg, seg))
    e = seg / ln[..., None]
    prev = np.concatenate([np.broadcast_to(UP, (b, 1, 3)), e[:, :-1]], axis=1)  # a of joint j
    c = np.clip(np.einsum("bjk,bjk->bj", prev, e), -1.0, 1.0)
    theta = np.arccos(c)
    sin = np.sqrt(np.maximum(1 - c * c, 0.0))
    # E = k theta^2 / 2; dE/dc = -k theta / sin(theta) (-> -k as theta -> 0)
    ratio = np.where(theta < 1e-4, 1 + theta * theta / 6, theta / np.maximum(sin, 1e-300))
    w = -k * ratio
    # dE/db = w (a - c b) / |b| for the segment after the joint, dE/da = w (b - c a) / |a| before
    g = (w / ln)[..., None] * (prev - c[..., None] * e)
    ga = (w[:, 1:] / ln[:, :-1])[..., None] * (e[:, 1:] - c[:, 1:, None] * e[:, :-1])
    g[:, :-1] += ga
    g += (K_STRETCH * (ln - H))[..., None] * e  # stretching
    # node j+1 feels -dE/du_j + dE/du_{j+1}
    f = -g
    f[:, :-1] += g[:, 1:]
    return f


def tangents(x: np.ndarray) -> np.ndarray:
    """Unit tangent at nodes 1..N: the mean of the two neighbouring segment directions."""
    b = x.shape[0]
    seg = np.diff(x, axis=1, prepend=np.zeros((b, 1, 3)))
    e = seg / np.linalg.norm(seg, axis=-1, keepdims=True)
    t = e.copy()
    t[:, :-1] += e[:, 1:]
    return t / np.linalg.norm(t, axis=-1, keepdims=True)


def drag(x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Wind drag on each node: q (B, 3) is the load per unit length (N/m) of a wind normal to
    the blade; only its part normal to the local tangent pushes."""
    t = tangents(x)
    qn = q[:, None, :] - np.einsum("bjk,bk->bj", t, q)[..., None] * t
    return qn * SHARE[None, :, None]


# external force (t, x, v) -> (B, N, 3) in newtons
Forcing = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


@dataclass
class Run:
    """A recorded simulation: frame times (F,) and node positions (F, B, N, 3)."""

    t: np.ndarray
    x: np.ndarray
    s: np.ndarray

    def tip(self) -> np.ndarray:
        """Tip displacement from rest, (F, B, 3)."""
        return self.x[:, :, -1] - rest_nodes()[-1]

    def vertices(self) -> np.ndarray:
        """Displaced mesh vertices (root included), (F, B, N + 1, 3)."""
        f, b = self.x.shape[:2]
        return np.concatenate([np.zeros((f, b, 1, 3)), self.x], axis=2)


def simulate(
    s: np.ndarray,
    t_end: float,
    force: Forcing | None = None,
    x0: np.ndarray | None = None,
    v0: np.ndarray | None = None,
    frame: float = 0.01,
    sigma: float = SIGMA,
    dt: float = DT,
) -> Run:
    """Integrate from t = 0 to t_end with semi-implicit Euler, recording every `frame` seconds.

    v += dt (F / m - 2 sigma v); x += dt v   (velocity first: symplectic, energy-stable)."""
    s = np.atleast_1d(np.asarray(s, float))
    b = len(s)
    k = hinge_stiffness(s)
    x = np.broadcast_to(rest_nodes(), (b, N, 3)).copy() if x0 is None else x0.copy()
    v = np.zeros_like(x) if v0 is None else v0.copy()
    per = round(frame / dt)
    n_frames = round(t_end / frame) + 1
    inv_m = (1 / MASS)[None, :, None]
    xs = np.empty((n_frames, b, N, 3))
    xs[0] = x
    step = 0
    for fi in range(1, n_frames):
        for _ in range(per):
            f = internal_forces(x, k)
            if force is not None:
                f += force(step * dt, x, v)
            v += dt * (f * inv_m - 2 * sigma * v)
            x += dt * v
            step += 1
        xs[fi] = x
    return Run(np.arange(n_frames) * per * dt, xs, s)


def static(s: np.ndarray, load: Callable[[np.ndarray], np.ndarray], iters: int = 8) -> np.ndarray:
    """Static equilibrium internal_forces(x) + load(x) = 0 by Newton's method (finite-difference
    Jacobian, one blade at a time), from the straight blade. Returns x, (B, N, 3)."""
    s = np.atleast_1d(np.asarray(s, float))
    out = []
    for si in s:
        k = hinge_stiffness(np.array([si]))
        x = rest_nodes()[None].copy()

        def residual(y: np.ndarray, k: np.ndarray = k) -> np.ndarray:
            z = y.reshape(1, N, 3)
            return (internal_forces(z, k) + load(z)).ravel()

        for _ in range(iters):
            r = residual(x.ravel())
            eps = 1e-7
            jac = np.empty((3 * N, 3 * N))
            for j in range(3 * N):
                y = x.ravel().copy()
                y[j] += eps
                jac[:, j] = (residual(y) - r) / eps
            x = x - np.linalg.solve(jac, r).reshape(1, N, 3)
        out.append(x[0])
    return np.array(out)


def blade_length(vertices: np.ndarray) -> np.ndarray:
    """Polyline length, root to tip, of vertices (..., N + 1, 3)."""
    return np.linalg.norm(np.diff(vertices, axis=-2), axis=-1).sum(axis=-1)


# ---- checks against beam theory ----


def beam_checks() -> dict[str, tuple[float, float]]:
    """(simulated, beam theory) for the static tip loads and the first frequency, at s = 1."""
    s1 = np.array([1.0])
    ei = EI0
    f_tip = 1e-4  # N: a 1.5 mm tip deflection, deep in the linear range
    tip_load = np.zeros((1, N, 3))
    tip_load[0, -1, 0] = f_tip
    x = static(s1, lambda z: tip_load)
    out = {"tip load deflection (m)": (x[0, -1, 0], f_tip * L**3 / (3 * ei))}
    q = 2e-4  # N/m, uniform, normal to the straight blade (a dead load along x)
    uniform = np.zeros((1, N, 3))
    uniform[0, :, 0] = q * SHARE
    x = static(s1, lambda z: uniform)
    out["uniform load deflection (m)"] = (x[0, -1, 0], q * L**4 / (8 * ei))
    out["first frequency (Hz)"] = (free_frequency(1.0), F1)
    return out


def free_frequency(s: float, t_end: float = 2.7) -> float:
    """First natural frequency from an undamped free vibration: release the blade from its
    static shape under a small tip load and time the tip's zero crossings."""
    tip_load = np.zeros((1, N, 3))
    tip_load[0, -1, 0] = 1e-4 * s
    x0 = static(np.array([s]), lambda z: tip_load)
    run = simulate(np.array([s]), t_end, x0=x0, sigma=0.0, frame=DT * 4)
    return zero_crossing_frequency(run.t, run.tip()[:, 0, 0])


def zero_crossing_frequency(t: np.ndarray, y: np.ndarray) -> float:
    """Frequency from the first and last zero crossings (linear interpolation between frames)."""
    i = np.nonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))[0]
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return (len(tc) - 1) / 2 / (tc[-1] - tc[0])
