"""A player touching a blade, with friction (issue 24): the body and the paths it walks.

The body is a sphere, as in scenarios.py's pass-by (radius 0.25 m, centre 0.40 m above the
player's ground: it stands for the legs and hips; a capsule would add the feet below 0.15 m,
which a blade bent away by the sphere does not reach in these paths). Contact is the penalty
spring of scenarios.contact_force (2000 N/m per node, critically damped along the normal, never
pulling) plus Coulomb friction on the blade's velocity relative to the body's surface, tangent
to it: |f_t| = MU N, MU = 0.3 (cloth or skin on a leaf, dry: 0.2-0.5), opposing the sliding.
Regularised so the explicit step stays stable: f_t = -MU N v_t / max(|v_t|, EPS_SLIP), and
never more than stops the sliding in one step (|f_t| dt / m <= |v_t|): a stuck node moves with
the body.

A path is the body's centre and velocity as functions of time (all vectorised over t).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.physics import blade
from bench.physics import scenarios as sc

MU = 0.3
EPS_SLIP = 0.01  # m/s: below this the friction is viscous (regularised Coulomb)
RADIUS = sc.PLAYER_R
HIP = sc.PLAYER_Y  # the centre's height above the player's ground


@dataclass(frozen=True)
class Path:
    """A straight walk along +x at `speed` from x0, `side` m beside the blade (+z), the centre
    `height` m up; then, at x = turn_x, one of: 'none' (keep walking), 'stop' (brake at
    `brake` m/s^2 to a stop at turn_x), 'turn90' (walk on along +z, away from the blade),
    'turn180' (walk back along -x). 'step_in': standing at x = 0, `side` m beside, having
    arrived sideways from side + 0.5 m at `speed` along -z between t = -1 / speed and
    t = -0.5 / speed (before the window: game.py settles the blade against it)."""

    speed: float = sc.PLAYER_V
    side: float = sc.PLAYER_SIDE
    height: float = HIP
    x0: float = sc.PLAYER_X0
    kind: str = "none"
    turn_x: float = 0.0
    brake: float = 5.0

    def at(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """(centre, velocity), each (..., 3)."""
        t = np.asarray(t, float)
        zero = np.zeros_like(t)
        u = self.speed
        if self.kind == "step_in":
            z = self.side + np.maximum(-u * t - 0.5, 0.0)
            vz = np.where(z > self.side, -u, 0.0)
            return np.stack([zero, zero + self.height, z], -1), np.stack([zero, zero, vz], -1)
        if self.kind == "stop":
            x_brake = self.turn_x - u * u / (2 * self.brake)
            t_brake = (x_brake - self.x0) / u
            tb = np.clip(t - t_brake, 0, u / self.brake)
            walk = np.minimum(t, t_brake)
            x = self.x0 + u * walk + u * tb - self.brake * tb * tb / 2
            vx = np.where(t < t_brake, u, np.maximum(u - self.brake * (t - t_brake), 0.0))
            return np.stack([x, zero + self.height, zero + self.side], -1), np.stack(
                [vx, zero, zero], -1
            )
        t_turn = (self.turn_x - self.x0) / u if self.kind != "none" else np.inf
        before = t < t_turn
        x_lin = self.x0 + u * t
        after = np.maximum(t - t_turn, 0.0) if np.isfinite(t_turn) else zero
        if self.kind == "turn90":
            x = np.where(before, x_lin, self.turn_x)
            z = self.side + u * after
            v = np.stack([np.where(before, u, 0.0), zero, np.where(before, 0.0, u)], -1)
        elif self.kind == "turn180":
            x = np.where(before, x_lin, self.turn_x - u * after)
            z = zero + self.side
            v = np.stack([np.where(before, u, -u), zero, zero], -1)
        else:
            x, z = x_lin, zero + self.side
            v = np.stack([zero + u, zero, zero], -1)
        return np.stack([x, zero + self.height, z], -1), v


def friction_contact(path: Path, mu: float = MU, dt: float = blade.DT) -> blade.Forcing:
    """The body on `path` pushing the blade's nodes (normal as scenarios.contact_force) with
    Coulomb friction mu on the sliding velocity."""
    mass = blade.MASS[None, :, None]

    def force(t: float, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        c, u = path.at(t)
        d = x - c
        r = np.sqrt(np.einsum("bjk,bjk->bj", d, d))
        n = d / np.maximum(r, 1e-9)[..., None]
        rel = v - u
        vn = np.einsum("bjk,bjk->bj", rel, n)
        push = np.where(r < RADIUS, sc.K_CONTACT * (RADIUS - r) - sc.C_CONTACT * vn, 0)
        push = np.maximum(push, 0)
        vt = rel - vn[..., None] * n
        slip = np.sqrt(np.einsum("bjk,bjk->bj", vt, vt))
        ft = mu * push / np.maximum(slip, EPS_SLIP)
        ft = np.minimum(ft[..., None], mass / dt)  # never reverses the sliding in one step
        return push[..., None] * n - ft * vt

    return force
