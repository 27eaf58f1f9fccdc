"""Benchmark: `swaygen preview` of the default grass scene, 120 frames at 640x480.

    python bench/preview.py [--frames 120] [--size 640x480]

Prints the machine's load, the time to compile and render the frames (the foliage spec's default
variant, the emitted GLSL ES 3.00 vertex shader on Mesa llvmpipe) and to encode them as a GIF,
and the total against the 30 s target (issue 10).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=120)
    ap.add_argument("--size", default="640x480")
    args = ap.parse_args()
    width, height = (int(x) for x in args.size.split("x"))

    import swaygen
    from swaygen.preview import Scenario, media, render
    from swaygen.preview.render import open_context

    load = os.getloadavg()
    print(
        f"machine: {os.cpu_count()} cores, load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f}"
    )
    t0 = time.perf_counter()
    ctx = open_context()
    print(f"renderer: {ctx.info.get('GL_RENDERER', '?')}")
    t1 = time.perf_counter()
    (effect,) = swaygen.compile_file(ROOT / "spec/foliage.sway", targets=["glsl300es"])
    t2 = time.perf_counter()
    result = render(effect, Scenario(frames=args.frames, fps=24), (width, height), ctx=ctx)
    t3 = time.perf_counter()
    gif = media.gif_bytes(result.frames, 24)
    t4 = time.perf_counter()
    triangles = sum(len(m.indices) for m in result.scene.meshes)
    print(
        f"scene: {result.scene.name}, {triangles} displaced triangles, variant {result.cells[0].label}"
    )
    print(f"context          {t1 - t0:6.2f} s")
    print(f"compile          {t2 - t1:6.2f} s")
    print(
        f"render {args.frames} frames {t3 - t2:6.2f} s  ({1000 * (t3 - t2) / args.frames:.1f} ms a frame, {width}x{height})"
    )
    print(f"encode GIF       {t4 - t3:6.2f} s  ({len(gif) / 1e6:.1f} MB)")
    total = t4 - t0
    print(f"total            {total:6.2f} s  (target < 30 s: {'met' if total < 30 else 'MISSED'})")
    print(f"process CPU time {time.process_time():6.2f} s")


if __name__ == "__main__":
    main()
