"""Air on a blade or a sheet (issue 24): pressure drag, quadratic in the relative wind.

Which drag. A body in a flow of speed U, size b, kinematic viscosity nu = 1.5e-5 m^2/s, feels
a force that depends on the Reynolds number Re = U b / nu. Below Re ~ 1 (Stokes flow: pollen,
dust, a hair in a draught) the force is viscous and linear in U, F = c U; that is what
bench/physics/blade.py's wind uses (q = c (w - (w.t) t), linear in the lean's cosine). A grass
blade (b = 2-10 mm) in a breeze of 0.5-5 m/s has Re = 10^2-10^3: the flow separates behind it
and the force is the pressure drag, F = 1/2 rho_air C_d b U_n |U_n| per length, C_d ~ 1.2
(a flat strip or a cylinder across the flow, roughly constant over 10^2-10^4). By the
independence principle only the part of the relative wind normal to the blade pushes, so for a
blade leaning by phi from the vertical in a horizontal wind the load goes as U^2 cos^2 phi,
where the linear law had U cos phi: a bent blade unloads faster, and a gust of +50 % in speed
loads it +125 %. This reference uses the quadratic law for grass.

The drag acts on the relative velocity (wind - blade), so the blade's own motion is damped by
the air too: linearised about a mean wind U, d F / d v = -rho_air C_d b U per length, for the
reference blade an extra decay rate of C_Q U / (rho A) = 2.3 s^-1 at the mean wind (on top of
blade.py's 1 s^-1, kept as the blade's own damping). In still air the drag is |v| v, small.

Constants: rho_air = 1.2 kg/m^3, C_d = 1.2, b = 5 mm (a blade's width), so C_Q = 1/2 rho C_d
b = 3.6e-3 kg/m^2. The mean wind U0 is chosen so that its load on the straight blade is
scenarios.WIND_Q (the issue-9 load, 0.05 m static tip offset at s = 1): U0 = 1.26 m/s,
Re = U0 b / nu = 420.

For a sheet (sheet.py's flag), the same law per area (C_d = 1.2 on the normal part) plus a
skin friction C_f = 0.02 (both sides together) on the tangential part: without it a flag lying
along the wind would feel nothing.
"""

from __future__ import annotations

import numpy as np

from bench.physics import blade
from bench.physics.scenarios import WIND_Q

RHO_AIR = 1.2  # kg/m^3
NU_AIR = 1.5e-5  # m^2/s
CD = 1.2
WIDTH = 0.005  # m: the blade's width
C_Q = 0.5 * RHO_AIR * CD * WIDTH  # kg/m^2: drag per length = C_Q |u_n| u_n
U0 = float(np.sqrt(WIND_Q / C_Q))  # m/s: the mean wind of the issue-9 load
CF_SHEET = 0.02  # skin friction of a sheet, both sides


def reynolds(u: float, size: float = WIDTH) -> float:
    return u * size / NU_AIR


def blade_drag(
    x: np.ndarray, v: np.ndarray, wind: np.ndarray, c: float = C_Q, share: np.ndarray = blade.SHARE
) -> np.ndarray:
    """Pressure drag on each node (B, N, 3) of blades at x moving at v in a wind (B, 3) (m/s):
    c |u_n| u_n times the length each node stands for, u_n the part of (wind - v) normal to
    the local tangent (`share`: the length per node, blade.SHARE for the reference blade)."""
    t = blade.tangents(x)
    u = wind[:, None, :] - v
    un = u - np.einsum("bjk,bjk->bj", u, t)[..., None] * t
    mag = np.sqrt(np.einsum("bjk,bjk->bj", un, un))[..., None]
    return c * mag * un * share[None, :, None]


def sheet_drag(normal: np.ndarray, u: np.ndarray, area: np.ndarray) -> np.ndarray:
    """Drag on a sheet's nodes: u (..., 3) the relative wind (wind - node velocity), normal
    (..., 3) unit normals, area (...) each node's area: pressure 1/2 rho C_d |u_n| u_n plus skin
    friction 1/2 rho C_f |u_t| u_t."""
    un = np.einsum("...k,...k->...", u, normal)[..., None] * normal
    ut = u - un
    nn = np.linalg.norm(un, axis=-1, keepdims=True)
    nt = np.linalg.norm(ut, axis=-1, keepdims=True)
    return 0.5 * RHO_AIR * (CD * nn * un + CF_SHEET * nt * ut) * area[..., None]
