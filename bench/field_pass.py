"""A field's update pass on the software GPU (issue 23): agreement with the IR, and cost.

    python bench/field_pass.py               # from the repository root
    python bench/field_pass.py --size 256 --players 64 --frames 60 --no-check

tests/fields/trample.sway's field (bench/field_scene.py's rule) at SIZE x SIZE texels of 5 cm
with PLAYERS players: the first walks +x through the window for 2 s (it scrolls), stops for
0.5 s and walks +z; the others stand in the grass. Prints, for the GLSL ES 3.00 pass on Mesa
(llvmpipe) and the WGSL pass's update on wgpu (naga, llvmpipe):

  - agreement: the largest |GPU - one NumPy step from the GPU's previous state| over every
    texel and frame, and its largest ratio to the float32 bound (swaygen.verify.accuracy);
    how far a float64 run that never sees the GPU's states drifts, per component;
  - cost: milliseconds a frame over the whole run (the pass and its readback, which an engine
    does not do, and the pipeline's creation once), and the field's memory: 2 textures x
    SIZE^2 x 16 bytes.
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

from swaygen.compiler import compile_file  # noqa: E402
from swaygen.execute.field import run_glsl_pass, run_wgsl_pass  # noqa: E402
from swaygen.ir import field_eval as fe  # noqa: E402
from swaygen.ir.field import pass_node  # noqa: E402
from swaygen.ir.specialize import specialize  # noqa: E402
from swaygen.verify.field import agreement  # noqa: E402

DT = 1 / 60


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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=64, help="texels along x and z (power of two)")
    ap.add_argument("--players", type=int, default=4)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--no-check", action="store_true", help="time only (no NumPy agreement)")
    args = ap.parse_args()
    path = Path("/tmp") / f"swaygen-field-bench-{args.size}-{args.players}.sway"
    path.write_text(effect_text(args.size, args.players), "utf-8")
    (ce,) = compile_file(path, targets=["glsl300es", "wgsl"])
    eff = ce.effect
    (f,) = eff.fields
    (cv,) = ce.variants
    node = specialize(eff, cv.variant, pass_node(eff.graph, f))
    frames = frames_for(eff, f, args.players, args.frames)
    entry = ce.manifest()["variants"][0]["fields"][f.name]["wgsl"]
    gl = cv.field_files["glsl300es"][f.name]
    wg = cv.field_files["wgsl"][f.name]["module"][1]
    print(
        f"field {f.size} x {f.size} ({f.extent:g} m), {args.players} player(s), "
        f"{args.frames} frames; memory {2 * f.size * f.size * 16 / 1024:.0f} KiB (2 x RGBA32F)"
    )
    for label, run in (
        (
            "glsl300es/Mesa",
            lambda fr: run_glsl_pass(gl["vertex"][1], gl["fragment"][1], f.size, fr),
        ),
        ("wgsl/wgpu", lambda fr: run_wgsl_pass(wg, entry["layout"], f.size, 4, fr)),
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
