"""The large-deflection check (issue 24): the reference blade under a large tip load against the
exact elastica.

A clamped blade (along +y) with a dead tip load P along +x. With theta the tangent's angle from
the clamp's direction and s the arc length, the moment balance EI theta' = P (y_tip - y) gives,
differentiated, EI theta'' = -P cos(theta), and once integrated (theta' = 0 at the free tip,
where theta = theta0)

    EI theta'^2 / 2 = P (sin theta0 - sin theta).

So ds = sqrt(EI / 2P) dtheta / sqrt(sin theta0 - sin theta), and

    L       = sqrt(EI / 2P) int_0^theta0 dtheta / sqrt(sin theta0 - sin theta)
    x_tip   = sqrt(EI / 2P) int_0^theta0 sin theta dtheta / sqrt(sin theta0 - sin theta)
    y_tip   = sqrt(EI / 2P) int_0^theta0 cos theta dtheta / sqrt(...) = sqrt(2 EI sin theta0 / P).

These are the elliptic integrals of the classical solution (Bisshopp and Drucker 1945: with
k^2 = (1 + sin theta0) / 2, sqrt(P L^2 / EI) = K(k) - F(k, phi1)). scipy is not among the
project's dependencies, so they are evaluated directly: the substitution sin theta = sin theta0
- u^2 (dtheta = 2 u du / cos theta) removes the end singularity,

    int_0^theta0 g(theta) dtheta / sqrt(sin theta0 - sin theta)
        = 2 int_0^sqrt(sin theta0) g(theta(u)) du / sqrt(1 - (sin theta0 - u^2)^2),

a smooth integrand for theta0 < pi / 2, which Gauss-Legendre quadrature (64 points) takes to
machine precision; theta0 is found from the L equation by bisection. Exact to ~1e-14.

The simulated tip is blade.py's chain in static equilibrium under the same dead load (Newton's
method, the load raised in steps from the straight blade: a continuation, since one Newton
solve from the straight blade does not reach a 40 degree bend).
"""

from __future__ import annotations

import numpy as np

from bench.physics import blade

_U, _W = np.polynomial.legendre.leggauss(64)


def _integrals(theta0: float) -> tuple[float, float, float]:
    """(int 1, int sin, int cos) of dtheta / sqrt(sin theta0 - sin theta) over [0, theta0]."""
    s0 = np.sin(theta0)
    top = np.sqrt(s0)
    u = (_U + 1) * top / 2
    w = _W * top / 2
    sin = s0 - u * u
    cos = np.sqrt(np.maximum(1 - sin * sin, 0.0))
    return tuple(float(2 * np.sum(w * g / cos)) for g in (np.ones_like(u), sin, cos))


def exact_tip(alpha: float) -> tuple[float, float, float]:
    """The elastica's tip for a load parameter alpha = P L^2 / EI: (x_tip / L, y_tip / L,
    theta0), x along the load, y along the clamp."""
    lo, hi = 1e-9, np.pi / 2 - 1e-9

    def length(theta0: float) -> float:  # L / sqrt(EI / P) - 1 at this tip angle
        return _integrals(theta0)[0] / np.sqrt(2) - np.sqrt(alpha)

    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if length(mid) < 0 else (lo, mid)
    theta0 = (lo + hi) / 2
    i1, isin, icos = _integrals(theta0)
    scale = 1 / np.sqrt(2 * alpha)  # sqrt(EI / 2P) / L
    return isin * scale, icos * scale, theta0


def chain_tip(alpha: float, s: float = 1.0, steps: int = 8, iters: int = 8) -> np.ndarray:
    """The reference chain's tip (x, y) / L under the dead tip load P = alpha EI / L^2 along +x,
    by Newton's method with the load raised in `steps` equal steps."""
    k = blade.hinge_stiffness(np.array([s]))
    n = blade.N
    x = blade.rest_nodes()[None].copy()
    p_full = alpha * s * blade.EI0 / blade.L**2
    for j in range(1, steps + 1):
        load = np.zeros((1, n, 3))
        load[0, -1, 0] = p_full * j / steps

        def residual(y: np.ndarray, load: np.ndarray = load) -> np.ndarray:
            return (blade.internal_forces(y.reshape(1, n, 3), k) + load).ravel()

        for _ in range(iters):
            r = residual(x.ravel())
            jac = np.empty((3 * n, 3 * n))
            eps = 1e-8
            for c in range(3 * n):
                y = x.ravel().copy()
                y[c] += eps
                jac[:, c] = (residual(y) - r) / eps
            x = x - np.linalg.solve(jac, r).reshape(1, n, 3)
    return x[0, -1, :2] / blade.L


ALPHAS = (1.0, 3.0)  # P L^2 / EI: a 30 % and a 60 % tip deflection (of L)


def elastica_checks() -> dict[str, tuple[float, float]]:
    """(simulated, exact) tip deflection along the load, over L, at each alpha."""
    out = {}
    for a in ALPHAS:
        sim = chain_tip(a)
        ex = exact_tip(a)
        out[f"elastica tip x / L, P L^2 / EI = {a:g}"] = (float(sim[0]), ex[0])
        out[f"elastica tip y / L, P L^2 / EI = {a:g}"] = (float(sim[1]), ex[1])
    return out
