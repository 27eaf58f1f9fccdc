"""Benchmark: what a player would notice (issue 24 item 2), before and after, by the IR.

    PYTHONPATH=src python bench/game_checks.py [--no-cost]

Every figure is the effect's specialised IR evaluated by swaygen.ir.evaluate (bench/physics's
harness, terms.displacement) on rest meshes, every frame at once. "before" is the standard
library and the shipped specs as the commit BEFORE (git) has them, inlined in place of
`import std` (a file may define its own terms); "after" is this checkout's. Then each changed
term's IR operations and the standalone HLSL vertex stage's SPIR-V instructions (glslang,
spirv-opt -O; swaygen.validate.cost), before and after.

- flutter: spec/foliage.sway on a 0.5 m blade, its edge-flutter mask painted 1: the flutter's
  tip offset (the displacement less the same blade's with the mask 0) in calm air, a breeze
  and a gale, against the sway's; the blade's length change; flutter_smooth alone at a flag
  corner (mask 1, the cloth spec's stiffness 0.6);
- blade lengths: spec/foliage.sway's bend (the wind through wind_mode and bend_blade, and the
  tip offset alone) on blades 0.5x to 2x its 0.5 m blade_length, painted 0..1 over their own
  length: the largest length change;
- shot rays: shot_ray (and shot_mode) through bend_blade on a field of 0.5 m blades: peak tip
  offset and the area of grass moved (tip > 1 mm) for a ray at head height, 0.5 m above the
  tips, a direct hit and the blades 50 m / 1000 m past it, a bullet in a wall 1.5 m up;
- cloth: cloth_mode on a 1 x 1 m hanging sheet (21 x 21 vertices) hit at its centre (the
  reference's kick and hit size, and 4x the kick) from every direction: the largest strain of
  its grid edges; the hit point's dent (peak, how long it stays over half of it);
- flag: spec/cloth.sway's flag branch (hanging = 0) on a 1 x 0.6 m flag whose pole is the
  pivot's vertical axis, wind strength 0 to 1 from 8 directions: the closest any vertex 2 cm or
  more from the pole at rest comes to it, and how far its free corner rises;
- wind steps: the driver-side filter docs/calibration.md decides for (wind_filter), stepped at
  60 fps through a step of the wind: rise time, overshoot and ringing per stiffness;
- scenarios: today's bench/physics scenarios, each calibrated term before and after (the
  largest difference of their displacements) and its residual from the cached runs.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT))

from bench.physics import calibrated as C  # noqa: E402
from bench.physics import cloth  # noqa: E402
from bench.physics import scenarios as sc  # noqa: E402
from bench.physics import terms as T  # noqa: E402
from swaygen.ir.nodes import walk  # noqa: E402

BEFORE = "65af81b"  # main when issue 24 item 2 started
STD = "src/swaygen/stdlib/std.sway"


def git_text(path: str) -> str:
    return subprocess.run(
        ["git", "show", f"{BEFORE}:{path}"], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout


def inline(text: str, before: bool) -> str:
    """The effect text, its `import std` replaced by the BEFORE commit's std.sway."""
    return text.replace("import std\n", git_text(STD) + "\n", 1) if before else text


def spec(name: str, before: bool) -> str:
    path = f"spec/{name}.sway"
    return inline(git_text(path) if before else (ROOT / path).read_text(), before)


def load(text: str) -> T.Probe:
    return T.load(ROOT / "bench/physics/probe.sway", text)


def probe_text(expr: str, layout: str = "crysis", params: str = "", lets: str = "") -> str:
    return T.PROBE_TEMPLATE.format(layout=layout, expr=expr, params=params, lets=lets)


def both(make) -> tuple:
    return make(True), make(False)


def row(label: str, before: float, after: float, unit: str = "", fmt: str = "{:.4g}") -> None:
    print(f"  {label:<62} {fmt.format(before) + unit:>14} -> {fmt.format(after) + unit:<14}")


# ---- meshes ----


def blade_mesh(length: float, n: int = 21, root=(0.0, 0.0, 0.0), mask: float = 0.0) -> dict:
    """A straight blade along +y, xi 0..1 over its own length, crysis colours (r = edge
    flutter `mask`, g = phase 0, b = xi), the pivot at its root."""
    xi = np.linspace(0, 1, n)
    world = np.asarray(root, float) + np.c_[0 * xi, xi * length, 0 * xi]
    return {
        "world": world,
        "position": world - np.asarray(root, float),
        "normal": np.tile([0.0, 0, 1], (n, 1)),
        "world_normal": np.tile([0.0, 0, 1], (n, 1)),
        "object_origin": np.tile(np.asarray(root, float), (n, 1)),
        "color": np.c_[np.full(n, mask), 0 * xi, xi, 1 + 0 * xi],
        "uv": np.c_[np.full(n, 0.5), xi],
    }


def polyline_change(rest: np.ndarray, points: np.ndarray) -> float:
    """One blade's rest vertices (V, 3) and displaced ones (F, V, 3) -> the largest |relative
    change| of its polyline's length."""
    seg = np.linalg.norm(np.diff(points, axis=1), axis=-1).sum(1)
    return float(np.abs(seg / np.linalg.norm(np.diff(rest, axis=0), axis=-1).sum() - 1).max())


def run(p: T.Probe, inputs: dict, params: dict, vertex: dict) -> np.ndarray:
    return T.displacement(p, inputs, params, vertex)


def frame_inputs(t: np.ndarray, **over) -> dict:
    f = len(t)
    out = {
        "time": t,
        "wind": np.zeros((f, 4)),
        "player_position": np.tile([1e4, 0, 1e4, 0], (f, 1)).astype(float),
        "player_movement": np.zeros((f, 4)),
        "shot_position": np.tile([1e4, 0, 1e4, 1e9], (f, 1)).astype(float),
        "shot_vector": np.zeros((f, 4)),
    }
    for k, v in over.items():
        out[k] = np.broadcast_to(np.asarray(v, float), (f, 4)).copy() if k != "time" else v
    return out


def wind_vec(strength: float, deg: float = 0.0, speed: float = 2 * np.pi * 0.5) -> np.ndarray:
    a = np.radians(deg)
    return np.array([np.cos(a) * strength, 0, np.sin(a) * strength, speed])


# ---- the checks ----


def flutter() -> None:
    print("flutter (spec/foliage.sway, 0.5 m blade, edge-flutter mask 1; stiffness 1.5):")
    t = np.arange(0, 20, 0.02)
    figs = {}
    for before in (True, False):
        p = load(spec("foliage", before))
        one, zero = blade_mesh(0.5, mask=1.0), blade_mesh(0.5, mask=0.0)
        f = {}
        for name, a in (("calm", 0.0), ("breeze", 0.01), ("wind", 0.05), ("gale", 0.5)):
            inp = frame_inputs(t, wind=wind_vec(a))
            d1, d0 = run(p, inp, {}, one), run(p, inp, {}, zero)
            f[name] = (
                float(np.linalg.norm(d1[:, -1] - d0[:, -1], axis=-1).max()),
                float(np.linalg.norm(d0[:, -1], axis=-1).max()),
                polyline_change(one["world"], one["world"] + d1),
            )
        figs[before] = f
    for name in ("calm", "breeze", "wind", "gale"):
        (fb, sb, lb), (fa, sa, la) = figs[True][name], figs[False][name]
        a = {"calm": 0, "breeze": 0.01, "wind": 0.05, "gale": 0.5}[name]
        row(f"{name} (strength {a} m): flutter's tip offset, max (m)", fb, fa)
        row(f"{name}: the sway's tip offset, max (m)", sb, sa)
        if sb > 0:
            row(f"{name}: flutter / sway", fb / sb, fa / sa)
        row(f"{name}: blade length change, mask 1", 100 * lb, 100 * la, " %", "{:.2f}")
    # flutter_smooth alone at a flag corner, the cloth spec's stiffness
    corner = blade_mesh(0.6, n=2)
    corner["world"] = np.array([[0.0, 3.0, 0], [1.0, 2.4, 0.0]])
    for a in (0.15, 1.0):
        out = []
        for before in (True, False):
            text = probe_text("flutter_smooth(wind, 0.6, time, 1)", layout="thesis")
            p = load(inline(text, before))
            d = run(p, frame_inputs(t, wind=wind_vec(a, -75)), {}, corner)
            out.append(float(np.linalg.norm(d[:, 1], axis=-1).max()))
        row(f"flag corner, mask 1, s = 0.6, strength {a}: flutter max (m)", *out)


def blade_lengths() -> None:
    print("blade lengths (spec/foliage.sway's bend; blade_length 0.5 m; stiffness 1.5):")
    t = np.arange(0, 12, 0.05)
    lengths = (0.25, 0.3, 0.5, 0.75, 1.0)
    for label, expr_of in (
        ("the tip alone, offsets 0..1.5 m", None),
        ("wind_mode + bend_blade, strength 0.05..0.5 m", "wind"),
    ):
        res = {}
        for before in (True, False):
            if expr_of is None:
                tip = "vec3(wind.x, 0, wind.z)"
                lenx = (
                    "blade_length"
                    if before
                    else "blade_length_at(bend_stiffness, world.y - object_origin.y, blade_length)"
                )
                text = probe_text(
                    f"bend_blade({tip}, bend_stiffness, {lenx})",
                    params="  param blade_length: float = 0.5\n",
                )
                p = load(inline(text, before))
            else:
                p = load(spec("foliage", before))
            worst = {}
            for L in lengths:
                m = blade_mesh(L)
                if expr_of is None:
                    f = len(t)
                    w = np.zeros((f, 4))
                    w[:, 0] = np.linspace(0, 1.5, f)
                    d = run(p, frame_inputs(t, wind=w), {}, m)
                    worst[L] = polyline_change(m["world"], m["world"] + d)
                else:
                    worst[L] = max(
                        polyline_change(
                            m["world"],
                            m["world"] + run(p, frame_inputs(t, wind=wind_vec(a)), {}, m),
                        )
                        for a in (0.05, 0.15, 0.5)
                    )
            res[before] = worst
        for L in lengths:
            row(f"{label}: {L} m blade", 100 * res[True][L], 100 * res[False][L], " %", "{:.2f}")


def grass_field(xs: np.ndarray, zs: np.ndarray, length: float = 0.5) -> tuple[dict, int]:
    """Blades with roots on the grid xs x zs, 5 vertices each, xi 0..1."""
    blades = [blade_mesh(length, 5, (x, 0, z)) for x in xs for z in zs]
    return {k: np.concatenate([b[k] for b in blades]) for k in blades[0]}, 5


def shots() -> None:
    print("shot rays (shot_ray / shot_mode through bend_blade, 0.5 m blades, s = 1, radius 1 m):")
    t = sc.SHOT_T + np.arange(0.02, 1.2, 0.03)
    kick = C.SHOT_KICK
    params = {"shot_radius": 1.0, "stiffness": 1.0}
    step = 0.1
    xs, zs = np.arange(-4, 12 + 1e-9, step), np.arange(-2, 2 + 1e-9, step)
    field, nv = grass_field(xs, zs)
    far, _ = grass_field(np.array([55.0, 1005.0]), np.array([0.0]))  # 50 / 1000 m past x = 5

    def measure(expr: str, before: bool, pos, vec, mesh) -> tuple[float, float]:
        text = probe_text(expr, params=C.PARAMS)
        p = load(inline(text, before))
        d = run(p, frame_inputs(t, shot_position=pos, shot_vector=vec), params, mesh)
        tip = np.linalg.norm(d[:, nv - 1 :: nv], axis=-1).max(0)  # per blade
        return float(tip.max()), float((tip > 0.001).sum() * step * step)

    ray = C.SHOT_MODE.replace("shot_mode(", "shot_ray(")
    t0 = sc.SHOT_T
    cases = [
        ("ray at head height (1.7 m), hit at 5 m", ray, (-4, 1.7, 0, t0), 9, field),
        ("ray 0.5 m above the tips (1.0 m), hit at 5 m", ray, (-4, 1.0, 0, t0), 9, field),
        ("ray into the grass, hit at a stem at 5 m (0.35 m up)", ray, (-4, 0.35, 0, t0), 9, field),
        ("the same, blades 50 m and 1000 m past the hit", ray, (-4, 0.35, 0, t0), 9, far),
        ("ray into a wall 1.5 m up at 5 m", ray, (-4, 1.5, 0, t0), 9, field),
    ]
    for label, expr, pos, dist, mesh in cases:
        out = []
        for before in (True, False):
            scale = 1 if before else dist  # before: a unit direction; after: the ray to the hit
            out.append(measure(expr, before, pos, (scale, 0, 0, kick), mesh))
        row(f"{label}: peak tip (m)", out[0][0], out[1][0])
        row(f"{label}: grass moved (m^2)", out[0][1], out[1][1])
    wall = [measure(C.SHOT_MODE, b, (5, 1.5, 0, t0), (1, 0, 0, kick), field) for b in (1, 0)]
    row("shot_mode, a bullet in a wall 1.5 m up: peak tip (m)", wall[0][0], wall[1][0])
    row("shot_mode, a bullet in a wall 1.5 m up: grass moved (m^2)", wall[0][1], wall[1][1])
    direct = [measure(C.SHOT_MODE, b, (0, 0.35, 0, t0), (1, 0, 0, kick), field) for b in (1, 0)]
    row("shot_mode, a direct hit 0.35 m up a stem: peak tip (m)", direct[0][0], direct[1][0])


def sheet() -> tuple[dict, np.ndarray]:
    n = 21
    u, v = np.meshgrid(np.linspace(-0.5, 0.5, n), np.linspace(0, cloth.SIZE, n))
    rest = np.c_[u.ravel(), v.ravel(), 0 * u.ravel()]
    mesh = T.mesh_values(T.probe("vec3(0)", layout="thesis").channels, rest, 1 - rest[:, 1])
    i = np.arange(n * n).reshape(n, n)
    edges = np.r_[np.c_[i[:, :-1].ravel(), i[:, 1:].ravel()], np.c_[i[:-1].ravel(), i[1:].ravel()]]
    return mesh, edges


def cloth_checks() -> None:
    print("cloth (cloth_mode, 1 x 1 m sheet hit at its centre, the reference's kick and hit size):")
    mesh, edges = sheet()
    t = cloth.HIT_T + np.r_[np.arange(0, 0.2, 0.001), np.arange(0.2, 2, 0.01)]
    hit = (0.0, cloth.SIZE / 2, 0.0, cloth.HIT_T)
    rest = np.linalg.norm(mesh["world"][edges[:, 0]] - mesh["world"][edges[:, 1]], axis=-1)
    centre = int(np.argmin(np.linalg.norm(mesh["world"] - [0, 0.5, 0], axis=-1)))
    dirs = {
        "along the normal (+z)": (0, 0, 1),
        "from below (+y)": (0, 1, 0),
        "from above (-y)": (0, -1, 0),
        "from the side (+x)": (1, 0, 0),
        "45 deg from below": (0, 0.7071, 0.7071),
    }
    for gain in (1, 4):
        for name, d in dirs.items():
            out = []
            for before in (True, False):
                expr = C.CLOTH_MODE if not before else C.CLOTH_MODE.replace(", 1)", ")")
                p = load(inline(probe_text(expr, layout="thesis", params=C.PARAMS), before))
                vec = (*d, C.CLOTH_KICK * gain)
                disp = run(
                    p, frame_inputs(t, shot_position=hit, shot_vector=vec), C.CLOTH_PARAMS, mesh
                )
                x = mesh["world"] + disp
                length = np.linalg.norm(x[:, edges[:, 0]] - x[:, edges[:, 1]], axis=-1)
                strain = length / rest - 1
                out.append(strain.flat[np.abs(strain).argmax()])
            row(
                f"{gain}x kick, {name}: largest edge strain",
                100 * out[0],
                100 * out[1],
                " %",
                "{:+.1f}",
            )
    for gain in (1, 4):
        out = []
        for before in (True, False):
            expr = C.CLOTH_MODE if not before else C.CLOTH_MODE.replace(", 1)", ")")
            p = load(inline(probe_text(expr, layout="thesis", params=C.PARAMS), before))
            disp = run(
                p,
                frame_inputs(t, shot_position=hit, shot_vector=(0, 0, 1, C.CLOTH_KICK * gain)),
                C.CLOTH_PARAMS,
                mesh,
            )
            z = disp[:, centre, 2]
            early = t < cloth.HIT_T + 0.2
            peak = z[early].max()
            over = t[early][z[early] > peak / 2]
            out.append((peak, over.max() - over.min() if len(over) else 0.0))
        row(f"{gain}x kick: the hit point's first peak (m)", out[0][0], out[1][0])
        row(f"{gain}x kick: time over half of it (s)", out[0][1], out[1][1])


def flag_mesh(length: float = 1.0, height: float = 0.6) -> dict:
    nu, nv = 21, 7
    u, v = np.meshgrid(np.linspace(0, 1, nu), np.linspace(0, 1, nv))
    u, v = u.ravel(), v.ravel()
    world = np.c_[u * length, 3.0 - v * height, 0 * u]
    edge = np.clip((u - 0.6) / 0.4, 0, 1) * 0.3
    n = len(u)
    return {
        "world": world,
        "position": world,
        "normal": np.tile([0.0, 0, 1], (n, 1)),
        "world_normal": np.tile([0.0, 0, 1], (n, 1)),
        "object_origin": np.zeros((n, 3)),
        "color": np.c_[u, edge, 0 * u, 1 + 0 * u],
        "uv": np.c_[u, v],
    }


def flag() -> None:
    print("flag (spec/cloth.sway, hanging = 0, a 1 x 0.6 m flag on the pivot's vertical axis):")
    mesh = flag_mesh()
    t = np.arange(0, 12, 0.04)
    r0 = np.linalg.norm(mesh["world"][:, [0, 2]], axis=-1)
    far = r0 >= 0.02
    corner = int(np.argmax(r0 + mesh["world"][:, 1] * 1e-3))
    strengths = np.r_[0, 0.05, 0.15, 0.3, 0.46, 0.6, 0.8, 1.0]
    for before in (True, False):
        p = load(spec("cloth", before))
        worst, worst_at, rise = np.inf, None, 0.0
        for a in strengths:
            for deg in range(0, 360, 45):
                d = run(p, frame_inputs(t, wind=wind_vec(a, deg)), {"hanging": 0.0}, mesh)
                x = mesh["world"] + d
                r = np.linalg.norm(x[:, far][..., [0, 2]], axis=-1).min()
                if r < worst:
                    worst, worst_at = r, (a, deg)
                rise = max(rise, float(d[:, corner, 1].max()))
        tag = "before" if before else "after"
        print(
            f"  {tag}: closest to the pole {worst:.3f} m (wind {worst_at[0]} at {worst_at[1]} deg);"
            f" corner rise at most {rise:.3f} m"
        )


def scenarios() -> None:
    """Today's bench/physics scenarios: each calibrated term's displacement before and after on
    the reference blade (or the reference sheet), every frame, with the reference's inputs; the
    largest difference, and so the residuals against any reference grid (equal displacements,
    equal residuals: the 61 x 61 sheet's included, whose run takes a quarter hour of CPU)."""
    print("bench/physics scenarios (the reference's inputs): max |after - before| (m), residuals")
    t = np.arange(0, 3, sc.FRAME)
    cases = [
        (
            "wind_mode + bend_blade, wind, s = 0.1 / 1 / 8",
            "crysis",
            C.wind_mode_probe,
            "wind",
            {"wind_scale": C.WIND_STRENGTH},
            (0.1, 1.0, 8.0),
        ),
        (
            "touch_spring + bend_blade, pass-by, s = 0.25 / 1 / 8",
            "crysis",
            C.touch_spring_probe,
            "touch",
            C.TOUCH_PARAMS,
            (0.25, 1.0, 8.0),
        ),
        (
            "shot_mode + bend_blade, shot, s = 0.25 / 1 / 8",
            "crysis",
            C.shot_probe,
            "shot",
            C.SHOT_PARAMS,
            (0.25, 1.0, 8.0),
        ),
        (
            "shot_ray + bend_blade, shot_ray, s = 0.25 / 1 / 8",
            "crysis",
            lambda: C.shot_probe(True),
            "shot_ray",
            C.SHOT_PARAMS,
            (0.25, 1.0, 8.0),
        ),
    ]
    from dataclasses import replace

    for label, layout, make, scenario, params, stiffnesses in cases:
        after = make()
        text = T.PROBE_TEMPLATE.format(layout=layout, expr="EXPR", params=C.PARAMS, lets="")
        expr = {
            "wind": "bend_blade(wind_mode(wind, stiffness, time, gust, blade_length, gust_speed),"
            " bend_stiffness, blade_length)",
            "touch": C.TOUCH_SPRING,
            "shot": C.SHOT_MODE,
            "shot_ray": C.SHOT_MODE.replace("shot_mode(", "shot_ray("),
        }[scenario]
        before = load(inline(text.replace("EXPR", expr), True))
        knobs = {k: v for k, v in params.items() if k in ("shot_scale", "wind_scale")}
        inputs = sc.frame_inputs(scenario, t, knobs)
        vertex = T.vertex_values(after.channels)
        worst = 0.0
        for stiff in stiffnesses:
            args = {**params, "stiffness": stiff}
            a = T.displacement(after, inputs, args, vertex)
            b = T.displacement(before, inputs, args, vertex)
            worst = max(worst, float(np.abs(a - b).max()))
        res = []
        for stiff in stiffnesses:
            target = T.blade_target("shot" if scenario == "shot_ray" else scenario, stiff)
            if scenario == "shot_ray":
                target = replace(target, scenario="shot_ray")
            fixed = {k: v for k, v in params.items()}
            r = T.score(after, target, stiff, params=fixed, amplitude=False)
            res.append(f"{100 * r.residual:.1f}")
        print(f"  {label:<56} {worst:.1e}; residual {' / '.join(res)} %")
    # the sheet: cloth_mode on the reference grid (21 x 21), every k's stretch
    after = C.cloth_probe()
    text = T.PROBE_TEMPLATE.format(
        layout="thesis", expr=C.CLOTH_MODE.replace(", 1)", ")"), params=C.PARAMS, lets=""
    )
    before = load(inline(text, True))
    rest = cloth.rest_grid().reshape(-1, 3)
    vertex = T.mesh_values(after.channels, rest, 1 - rest[:, 1] / cloth.SIZE)
    inputs = sc.frame_inputs("cloth", t, {"shot_scale": C.CLOTH_KICK})
    worst = 0.0
    for k in cloth.STIFFNESSES:
        a = T.displacement(after, inputs, C.cloth_params(k), vertex)
        b = T.displacement(before, inputs, C.cloth_params(k), vertex)
        worst = max(worst, float(np.abs(a - b).max()))
    print(f"  {'cloth_mode, the sheet hit along +z, k = 250 / 1000 / 4000':<56} {worst:.1e}")


W0 = 88.117  # wind_mode's w0^2 (rad^2/s^2): 1.494 Hz at s = 1


def wind_filter(u: np.ndarray, h: float, s: float, sigma: float = 1.0) -> np.ndarray:
    """docs/calibration.md's driver-side wind filter: the material's first mode, y'' + 2 sigma
    y' + w0^2 s (y - u) = 0, stepped exactly over each frame of h s (u held over the frame),
    from rest at u[0]. u: (F,) the engine's wind strength per frame -> the filtered one."""
    wn2 = W0 * s
    wd = np.sqrt(wn2 - sigma**2)
    decay, cs, sn = np.exp(-sigma * h), np.cos(wd * h), np.sin(wd * h)
    y, v, out = u[0], 0.0, []
    for x in u:
        e = y - x
        e, v = (
            decay * (e * (cs + sigma / wd * sn) + v / wd * sn),
            decay * (v * (cs - sigma / wd * sn) - e * wn2 / wd * sn),
        )
        y = x + e
        out.append(y)
    return np.array(out)


def wind_steps() -> None:
    print("wind steps (the wind's strength 0 -> 0.05 m in one frame at 60 fps; the mean lean):")
    h = 1 / 60
    t = np.arange(0, 6, h)
    u = np.where(t >= 0.5, 0.05, 0.0)
    for s in (0.25, 1.0, 4.0):
        y = wind_filter(u, h, s)
        after = t >= 0.5
        lean = y[after] / s  # wind_mode's mean offset w.xyz / s
        final = 0.05 / s
        rise = t[after][np.argmax(lean >= 0.9 * final)] - t[after][np.argmax(lean >= 0.1 * final)]
        over = lean.max() / final - 1
        wd = np.sqrt(W0 * s - 1)
        print(
            f"  s = {s}: stateless wind_mode jumps {final:.3f} m in one frame; filtered: rise"
            f" (10-90 %) {rise:.3f} s, overshoot {100 * over:.1f} % (theory"
            f" {100 * np.exp(-np.pi / wd):.1f} %), rings at {wd / (2 * np.pi):.2f} Hz"
        )


def costs(no_spirv: bool) -> None:
    print(
        "cost: IR operations (each shared node once) / SPIR-V vertex instructions, before -> after"
    )
    from swaygen.compiler import compile_file
    from swaygen.project.costs import attach

    cases = {
        "flutter_smooth": ("flutter_smooth(wind, stiffness, time, 1)", "crysis", ""),
        "bend_blade, blade_length_at": (
            "bend_blade(vec3(wind.x, 0, wind.z), bend_stiffness, blade_length)",
            "crysis",
            "bend_blade(vec3(wind.x, 0, wind.z), bend_stiffness, "
            "blade_length_at(bend_stiffness, world.y - object_origin.y, blade_length))",
        ),
        "shot_mode + bend_blade": (C.SHOT_MODE, "crysis", ""),
        "shot_ray + bend_blade": (
            C.SHOT_MODE.replace("shot_mode(", "shot_ray("),
            "crysis",
            "",
        ),
        "cloth_mode": (C.CLOTH_MODE.replace(", 1)", ")"), "thesis", C.CLOTH_MODE),
    }
    for name, (expr, layout, after_expr) in cases.items():
        cells = []
        for before in (True, False):
            e = expr if before or not after_expr else after_expr
            text = inline(probe_text(e, layout=layout, params=C.PARAMS), before)
            ops = sum(1 for _ in walk(load(text).node))
            spv = "-"
            if not no_spirv:
                path = ROOT / "bench/physics/probe.sway"
                (ce,) = compile_file(path, targets=["hlsl"], text=text)
                attach([ce])
                c = getattr(ce, "costs", None) or {}
                spv = next(iter(c.values()))["vertex"]["instructions"] if c else "-"
            cells.append(f"{ops} / {spv}")
        print(f"  {name:<40} {cells[0]:>14} -> {cells[1]:<14}")
    for sp in ("foliage", "cloth"):
        cells = []
        for before in (True, False):
            text = spec(sp, before)
            ops = sum(1 for _ in walk(load(text).node))
            spv = "-"
            if not no_spirv:
                (ce,) = compile_file(ROOT / f"spec/{sp}.sway", targets=["hlsl"], text=text)
                attach([ce])
                c = getattr(ce, "costs", None) or {}
                spv = next(iter(c.values()))["vertex"]["instructions"] if c else "-"
            cells.append(f"{ops} / {spv}")
        print(f"  {'spec/' + sp + '.sway, first variant':<40} {cells[0]:>14} -> {cells[1]:<14}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-cost", action="store_true", help="skip the SPIR-V counts")
    ap.add_argument(
        "--only",
        default="",
        help="comma-separated: flutter,lengths,shots,cloth,flag,steps,scenarios,cost",
    )
    args = ap.parse_args()
    only = set(filter(None, args.only.split(",")))
    for key, fn in (
        ("flutter", flutter),
        ("lengths", blade_lengths),
        ("shots", shots),
        ("cloth", cloth_checks),
        ("flag", flag),
        ("steps", wind_steps),
        ("scenarios", scenarios),
    ):
        if not only or key in only:
            fn()
    if not only or "cost" in only:
        costs(args.no_cost)
