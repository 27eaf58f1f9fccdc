"""A field's update pass on the software GPU (issue 23): agreement with the IR, and cost.

    python bench/field_pass.py               # from the repository root
    python bench/field_pass.py --size 256 --players 64 --frames 60 --no-check
    python bench/field_pass.py --cost --players 64
    python bench/field_pass.py --draw --players 64

tests/fields/trample.sway's field (bench/field_scene.py's rule) at SIZE x SIZE texels of 5 cm
with PLAYERS players: the first walks +x through the window for 2 s (it scrolls), stops for
0.5 s and walks +z; the others stand in the grass. Prints, for the GLSL ES 3.00 pass on Mesa
(llvmpipe), the WGSL pass's update on wgpu (naga, llvmpipe) and the HLSL pass's update through
glslang's HLSL front end, spirv-val and wgpu (swaygen.execute.hlsl's path):

  - agreement: the largest |GPU - one NumPy step from the GPU's previous state| over every
    texel and frame, and its largest ratio to the float32 bound (swaygen.verify.accuracy);
    how far a float64 run that never sees the GPU's states drifts, per component;
  - cost: milliseconds a frame over the whole run (the pass and its readback, which an engine
    does not do, and the pipeline's creation once), and the field's memory: 2 textures x
    SIZE^2 x 16 bytes.

`--cost` prints instead the vertex stage's static cost (the manifest's `cost`: docs/manifest.md)
of the field variant with 1 and PLAYERS players, beside the stateless loop it replaces
(touch_spring summed over the players, bent by bend_blade: spec/foliage.sway's trample).
`--draw` times the same four vertex stages (GLSL ES 3.00) on llvmpipe by transform feedback
over 262,144 vertices (the field a random SIZE x SIZE RGBA32F texture): the process's CPU time
a draw, the median over rounds that draw each program once in a shuffled order.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from swaygen import scratch  # noqa: E402
from swaygen.compiler import compile_file  # noqa: E402
from swaygen.execute.field import run_glsl_pass, run_hlsl_pass, run_wgsl_pass  # noqa: E402
from swaygen.ir import field_eval as fe  # noqa: E402
from swaygen.ir.field import pass_node  # noqa: E402
from swaygen.ir.specialize import specialize  # noqa: E402
from swaygen.targets.field_pass import FORMAT  # noqa: E402
from swaygen.verify.field import agreement  # noqa: E402

DT = 1 / 60
BYTES = FORMAT["bytes_per_texel"]  # RGBA32F, whatever the state's type


def effect_text(size: int, players: int) -> str:
    text = (ROOT / "tests/fields/trample.sway").read_text("utf-8")
    text = re.sub(r"players: 1, 4", f"players: {players}", text)
    return text.replace("size 64 extent 3.2", f"size {size} extent {size * 0.05:g}")


def frames_for(eff, f, players: int, n: int) -> list[dict]:
    params = {
        u.name: np.float64(u.default)
        for u in eff.uniforms
        if u.kind == "param" and isinstance(u.default, float)
    }
    out, prev = [], None
    for k in range(n):
        t = k * DT
        pos, vel = np.zeros((players, 4)), np.zeros((players, 4))
        if t < 2.0:
            pos[0, :3], vel[0, :3] = [-1.0 + 1.5 * t, 0, 0.1], [1.5, 0, 0]
        elif t < 2.5:
            pos[0, :3] = [2.0, 0, 0.1]
        else:
            pos[0, :3], vel[0, :3] = [2.0, 0, 0.1 + 1.5 * (t - 2.5)], [0, 0, 1.5]
        for i in range(1, players):
            pos[i, :3] = [0.4 * (i % 8) - 0.5, 0, -0.3 * (i // 8) - 0.3]
        origin = fe.window_origin(f, pos[0, [0, 2]])
        first = fe.first_prev_origin(f, origin)
        out.append(
            {
                **params,
                "dt": DT,
                "player_position": pos,
                "player_movement": vel,
                "sway_origin": origin,
                "sway_prev_origin": first if prev is None else prev,
            }
        )
        prev = origin
    return out


LOOP = """import std

effect loop {
  layout thesis
  param touch_radius: float = 0.8 in [0, 5]
  param stiffness: float = 1.5 in [0.1, 20]
  param blade_length: float = 0.5 in [0.05, 10]
  input player_position: vec4[players] @player_position
  input player_movement: vec4[players] @player_movement
  variants { alpha: discard  players: PLAYERS }
  let trample = sum i in players {
    touch_spring(player_position[i], player_movement[i], touch_radius, stiffness, blade_length)
  };
  displace = bend_blade(trample, 1, blade_length)
}
"""


def vertex_costs(size: int, players: int) -> None:
    from swaygen.project.costs import attach

    keys = ("instructions", "transcendentals", "texture_fetches", "uniform_vectors")
    print(f"vertex stage ({', '.join(keys)}), standalone HLSL after spirv-opt -O:")
    with scratch.temporary_directory("field-bench-") as tmp:
        for name, text in _sources(size, players).items():
            path = Path(tmp) / f"{name}.sway"
            path.write_text(text, "utf-8")
            (ce,) = compile_file(path, targets=["glsl300es", "wgsl", "hlsl"])
            attach([ce])
            for cv in ce.variants:
                c = ce.costs[cv.name]["vertex"]
                print(f"  {name:5s} {cv.variant.size('players'):3d} player(s): "
                      + " ".join(f"{c[k]:5d}" for k in keys))  # fmt: skip


def _sources(size: int, players: int) -> dict[str, str]:
    sizes = f"1, {players}" if players > 1 else "1"
    return {
        "field": effect_text(size, players).replace(f"players: {players}", f"players: {sizes}"),
        "loop": LOOP.replace("PLAYERS", sizes),
    }


def vertex_draws(size: int, players: int, vertices: int = 262144, rounds: int = 41) -> None:
    import moderngl

    from swaygen.execute.gpu import gl_context, write_uniform

    ctx, rng = gl_context(), np.random.default_rng(1)
    attrs = {"position": 3, "color": 4, "uv0": 2, "normal": 3}
    buffers = {
        a: ctx.buffer(rng.uniform(-1.5, 1.5, (vertices, n)).astype("f4").tobytes())
        for a, n in attrs.items()
    }
    state = ctx.texture((size, size), 4, rng.uniform(-0.1, 0.1, (size, size, 4)).astype("f4"),
                        dtype="f4")  # fmt: skip
    state.filter = (moderngl.NEAREST, moderngl.NEAREST)
    out, fbo = ctx.buffer(reserve=vertices * 16), ctx.simple_framebuffer((1, 1))
    progs = {}
    with scratch.temporary_directory("field-bench-") as tmp:
        for name, text in _sources(size, players).items():
            path = Path(tmp) / f"{name}.sway"
            path.write_text(text, "utf-8")
            (ce,) = compile_file(path, targets=["glsl300es"])
            values = {u.name: u.default for u in ce.effect.uniforms
                      if u.kind == "param" and isinstance(u.default, float)}  # fmt: skip
            for cv in ce.variants:
                n = cv.variant.size("players")
                files = cv.files["glsl300es"]
                prog = ctx.program(vertex_shader=files["vertex"][1],
                                   fragment_shader=files["fragment"][1],
                                   varyings=["gl_Position"])  # fmt: skip
                pos = np.zeros((n, 4), "f4")
                pos[:, [0, 2]] = rng.uniform(-1.5, 1.5, (n, 2))
                uni = {**values, "dt": 1 / 60, "player_position": pos,
                       "player_movement": rng.uniform(-1, 1, (n, 4)),
                       "trample_origin": np.array([-size / 2, -size / 2]),
                       "model": np.eye(4), "view_projection": np.eye(4) * 0.2}  # fmt: skip
                for k, v in uni.items():
                    write_uniform(prog, k, v, k in ("model", "view_projection"))
                if "trample" in prog:
                    prog["trample"].value = 1
                content = [(buffers[a], f"{attrs[a]}f", a) for a in attrs if a in prog]
                progs[f"{name} {n:3d} player(s)"] = ctx.vertex_array(prog, content)
    times: dict[str, list[float]] = {k: [] for k in progs}
    for _ in range(rounds + 1):  # the first round warms up
        for key in rng.permutation(list(progs)):
            fbo.use()
            state.use(1)
            t0 = time.process_time()
            progs[key].transform(out, mode=moderngl.POINTS, vertices=vertices)
            ctx.finish()
            times[key].append(time.process_time() - t0)
    print(f"vertex stage draw on llvmpipe, {vertices} vertices, median of {rounds} rounds:")
    for key, ts in times.items():
        ms = float(np.median(ts[1:])) * 1e3
        print(f"  {key}: {ms:7.2f} ms a draw, {ms * 1e6 / vertices:6.1f} ns a vertex")
    keys = list(times)
    for one, many in zip(keys[::2], keys[1::2], strict=True):  # per round, so load cancels
        r = np.array(times[many][1:]) / np.array(times[one][1:])
        print(f"  {many} / {one}: median of the rounds' ratios {np.median(r):.3f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=64, help="texels along x and z (power of two)")
    ap.add_argument("--players", type=int, default=4)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--no-check", action="store_true", help="time only (no NumPy agreement)")
    ap.add_argument("--cost", action="store_true", help="the vertex stage's cost, 1 vs PLAYERS")
    ap.add_argument("--draw", action="store_true", help="the vertex stage's llvmpipe draw time")
    args = ap.parse_args()
    if args.cost:
        vertex_costs(args.size, args.players)
        return
    if args.draw:
        vertex_draws(args.size, args.players)
        return
    with scratch.temporary_directory("field-bench-") as tmp:
        path = Path(tmp) / "trample.sway"
        path.write_text(effect_text(args.size, args.players), "utf-8")
        (ce,) = compile_file(path, targets=["glsl300es", "wgsl", "hlsl"])
    eff = ce.effect
    (f,) = eff.fields
    (cv,) = ce.variants
    node = specialize(eff, cv.variant, pass_node(eff.graph, f))
    frames = frames_for(eff, f, args.players, args.frames)
    entry = ce.manifest()["variants"][0]["fields"][f.name]["wgsl"]
    gl = cv.field_files["glsl300es"][f.name]
    wg = cv.field_files["wgsl"][f.name]["module"][1]
    hl = cv.field_files["hlsl"][f.name]["module"][1]
    print(
        f"field {f.size} x {f.size} ({f.extent:g} m), {args.players} player(s), "
        f"{args.frames} frames; memory {2 * f.size * f.size * BYTES / 1024:.0f} KiB (2 textures "
        f"x {f.size * f.size} texels x {BYTES} bytes a texel, RGBA32F; {2 * BYTES} bytes a texel "
        "with the ping-pong pair)"
    )
    for label, run in (
        (
            "glsl300es/Mesa",
            lambda fr: run_glsl_pass(gl["vertex"][1], gl["fragment"][1], f.size, fr),
        ),
        ("wgsl/wgpu", lambda fr: run_wgsl_pass(wg, entry["layout"], f.size, 4, fr)),
        ("hlsl/wgpu", lambda fr: run_hlsl_pass(hl, f.size, 4, fr)),
    ):
        run(frames[:2])  # warm up (the driver's caches)
        start = time.perf_counter()
        gpu = run(frames)
        ms = (time.perf_counter() - start) * 1e3 / len(frames)
        if args.no_check:
            print(f"{label:15s} {ms:.2f} ms a frame")
            continue
        a = agreement(f, node, gpu, frames)
        free = ", ".join(f"{x:.2g}" for x in a.free_max)
        print(
            f"{label:15s} step max {a.step_max:.3g}, ratio to bound {a.step_ratio:.3f}; "
            f"free-running drift per component {free}; "
            f"{ms:.2f} ms a frame"
        )


if __name__ == "__main__":
    main()
