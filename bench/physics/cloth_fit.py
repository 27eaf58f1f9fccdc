"""Refit cloth_mode's three constants jointly over the reference's spring stiffnesses.

    PYTHONPATH=src python -m bench.physics.cloth_fit [M]    # default: the converged grid, 61

cloth_mode's own source (src/swaygen/stdlib/std.sway) with its three fitted constants (the
dent's wave-speed share, the ring's stiffening by the stretch and its amplitude: 0.163, 0.312,
0.628 today) made params, scored at k = 250, 1000, 4000 N/m with the reference's inputs
(nothing fitted per run, as calibrated.cloth_figures), against the M x M sheet's hit point.
The cost is the largest of the three residuals (the issue's 8 % is per run), minimised by
Nelder-Mead in log space from a grid within 4x of today's constants (125 points), restarted
once; then again within 4x of that, until a round gains under 0.01 point (ROUNDS at most: the
box moves with the fit, so the constants can travel). It prints the constants and the
residuals against the M x M and the 21 x 21 grids; copy the constants into std.sway by hand
(the term's comment gives the figures they reach). The constants were first found with the
term's structure by a prototype in NumPy; this refit moved them by under 0.1 point.
"""

from __future__ import annotations

import re
import sys

import numpy as np

from bench.physics import calibrated as C
from bench.physics import cloth
from bench.physics import terms as T

NUM = r"(\d+(?:\.\d+)?)"
# each fitted constant: the param that stands for it, and where the term has it (one match)
CONSTANTS = {
    "c_wave": rf"dt / \(\({NUM} \* vs",
    "c_ring": rf"\(74\.73 \+ {NUM} \* vs / l\)",
    "c_amp": rf"= {NUM} \* sqrt\(q2 / ss\)",
}


def term() -> tuple[str, dict[str, float]]:
    """cloth_mode's source as std.sway has it, and its four fitted constants."""
    std = (T.ROOT / "src/swaygen/stdlib/std.sway").read_text()
    m = re.search(r"^term cloth_mode\(.*?^\}$", std, flags=re.M | re.S)
    assert m, "std.sway no longer defines cloth_mode"
    values = {}
    for name, pattern in CONSTANTS.items():
        found = re.findall(pattern, m.group(0))
        assert len(found) == 1, f"cloth_mode has {pattern!r} {len(found)} times, not once"
        values[name] = float(found[0])
    return m.group(0), values


def term_source() -> str:
    """cloth_mode renamed cloth_fit, its fitted constants read from params of their names."""
    src, _ = term()
    src = src.replace("term cloth_mode(", "term cloth_fit(", 1)
    extra = ", ".join(f"{name}: float" for name in CONSTANTS)
    src = src.replace(") -> vec3 {", f", {extra}) -> vec3 {{", 1)
    for name, pattern in CONSTANTS.items():
        # put the name in place of the number inside the matched text
        src = re.sub(pattern, lambda mt, n=name: mt.group(0).replace(mt.group(1), n, 1), src)
    return src


def fit_probe() -> T.Probe:
    """The probe effect around cloth_fit, the constants params (defaults: std.sway's)."""
    args = ", ".join(CONSTANTS)
    expr = C.CLOTH_MODE.replace("cloth_mode(", "cloth_fit(")[:-1] + f", {args})"
    _, today = term()
    params = C.PARAMS + "".join(f"  param {n}: float = {v!r}\n" for n, v in today.items())
    text = T.PROBE_TEMPLATE.format(layout="thesis", expr=expr, params=params, lets="")
    text = text.replace("import std\n", "import std\n" + term_source() + "\n", 1)
    return T.load(T.ROOT / "bench/physics/probe.sway", text)


def residuals(p: T.Probe, values: dict[str, float], targets: list[T.Target]) -> np.ndarray:
    return np.array(
        [
            T.score(p, tg, 1.0, params={**C.cloth_params(k), **values}, amplitude=False).residual
            for k, tg in zip(cloth.STIFFNESSES, targets, strict=True)
        ]
    )


ROUNDS = 8


def fit(m: int | None = None) -> tuple[dict[str, float], np.ndarray]:
    """The constants minimising the largest residual against the m x m sheet, and those."""
    p = fit_probe()
    targets = [T.cloth_target(k, m) for k in cloth.STIFFNESSES]
    names = list(CONSTANTS)

    def cost(z: np.ndarray) -> float:
        return float(residuals(p, dict(zip(names, np.exp(z), strict=True)), targets).max())

    z = np.log(list(term()[1].values()))
    last = cost(z)
    for _ in range(ROUNDS):
        lo, hi = z - np.log(4), z + np.log(4)

        def boxed(y: np.ndarray, lo: np.ndarray = lo, hi: np.ndarray = hi) -> float:
            return cost(np.clip(y, lo, hi))

        # 625 starts, then the simplex twice (a restart gets it out of a collapsed simplex)
        y = T.nelder_mead(boxed, T.grid_start(boxed, lo, hi, n=5), lo, hi, iters=400)
        y = np.clip(T.nelder_mead(boxed, y, lo, hi, iters=400), lo, hi)
        gain = last - cost(y)
        if gain > 0:
            z, last = y, last - gain
        if gain < 1e-4:
            break
    best = dict(zip(names, np.exp(z), strict=True))
    return best, residuals(p, best, targets)


def main() -> None:
    m = int(sys.argv[1]) if len(sys.argv) > 1 else None
    p = fit_probe()
    _, today = term()
    coarse = [T.cloth_target(k, cloth.M) for k in cloth.STIFFNESSES]
    fine = [T.cloth_target(k, m) for k in cloth.STIFFNESSES]
    ks = " / ".join(f"{k:g}" for k in cloth.STIFFNESSES)

    def show(label: str, values: dict[str, float]) -> None:
        r, r21 = residuals(p, values, fine), residuals(p, values, coarse)
        consts = ", ".join(f"{n} {v:.4g}" for n, v in values.items())
        print(f"{label}: {consts}")
        print(f"  residual at k = {ks} N/m: " + " / ".join(f"{x:.1%}" for x in r), end="")
        print(" (converged grid); " + " / ".join(f"{x:.1%}" for x in r21) + " (21 x 21)")

    show("today", today)
    best, _ = fit(m)
    show("refitted", best)


if __name__ == "__main__":
    main()
