"""A field's update pass in headless Chromium (issue 23): its cost per frame in WebGL 2 and in
WebGPU, run by the web manifest driver (src/swaygen/web/manifest_fields.js) from the manifest
alone.

    python bench/field_chromium.py                     # from the repository root
    python bench/field_chromium.py --size 256 --players 64 --frames 300 --runs 3

tests/fields/trample.sway's field at SIZE x SIZE texels of 5 cm with PLAYERS players (the
first walks +x through the window, the others stand in the grass, all inside it), built for
glsl300es and wgsl. Per API, after 10 warm-up frames and a GPU sync, FRAMES frames are timed
back to back with one sync at the end: WebGL 2 reads back 1 texel (readPixels waits for the
pass), WebGPU awaits device.queue.onSubmittedWorkDone(). Each frame is what an engine does:
the origins, the pass's uniforms written (WebGL 2: one uniform call each; WebGPU: one
writeBuffer), one full-screen triangle into the other RGBA32F texture, a swap. Prints
milliseconds a frame (the median and range over RUNS runs) and the field's memory: bytes a
texel (one texture, and the ping-pong pair) and in all.

Chromium: ANGLE on SwiftShader (a CPU rasteriser, as in the tests), with --enable-unsafe-webgpu;
the figures are SwiftShader's on this machine's cores, not a GPU's.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "bench"))

from field_pass import effect_text  # noqa: E402

from swaygen.browser import WEBGPU_FLAGS, HeadlessChromium, find_chromium  # noqa: E402
from swaygen.compiler import compile_file  # noqa: E402
from swaygen.targets.field_pass import FORMAT  # noqa: E402
from swaygen.web import DRIVER_JS, DRIVER_PAGE, FIELDS_JS  # noqa: E402

DT = 1 / 60

TIME = """(async () => {
  const {gl, device} = await swayReady;
  const url = new URL("bench/manifest.json", location.href);
  const manifest = await (await fetch(url)).json();
  const v = manifest.variants[0];
  const api = %(api)s;
  const field = api === "webgl2"
    ? await SwayManifestDriver.fieldWebGL2(gl, manifest, v, "trample", url)
    : await SwayManifestDriver.fieldWebGPU(device, manifest, v, "trample", url);
  const players = %(players)s;
  const values = (k) => ({
    dt: %(dt)r,
    player_position: players.map((p, i) => i === 0 ? [-1 + 1.5 * k * %(dt)r, 0, 0.1, 0] : p),
    player_movement: players.map((p, i) => i === 0 ? [1.5, 0, 0, 0] : [0, 0, 0, 0]),
  });
  if (api === "webgpu") device.pushErrorScope("validation");
  let k = 0;
  for (; k < 10; k++) field.step(values(k));
  await field.finish();
  const runs = [];
  for (let r = 0; r < %(runs)d; r++) {
    const start = performance.now();
    for (let n = 0; n < %(frames)d; n++, k++) field.step(values(k));
    await field.finish();
    runs.push((performance.now() - start) / %(frames)d);
  }
  const error = api === "webgpu" ? await device.popErrorScope() : null;
  const glError = api === "webgl2" ? gl.getError() : 0;
  field.dispose();
  return {runs, error: error && error.message, glError};
})()"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--players", type=int, default=64)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="swaygen-field-bench-") as tmp:
        out = Path(tmp)
        source = out / "bench.sway"
        source.write_text(
            effect_text(args.size, args.players).replace("effect trample", "effect bench")
        )
        (ce,) = compile_file(source, targets=["glsl300es", "wgsl"])
        (out / "bench").mkdir()
        (cv,) = [cv for cv in ce.variants]
        for target in ("glsl300es", "wgsl"):
            for fname, text in cv.field_files[target]["trample"].values():
                (out / "bench" / fname).write_text(text)
        (out / "bench" / "manifest.json").write_text(json.dumps(ce.manifest()))
        # the others stand in a ring inside the window, 2 m around the first's start
        players = [[0.0, 0.0, 0.0, 0.0]] + [
            [-1 + 2 * ((i * 0.618) % 1 - 0.5), 0, 2 * ((i * 0.382) % 1 - 0.5), 0]
            for i in range(1, args.players)
        ]
        routes = {
            "/": DRIVER_PAGE.read_bytes(),
            "/manifest_driver.js": DRIVER_JS.read_bytes(),
            "/manifest_fields.js": FIELDS_JS.read_bytes(),
        }
        page = HeadlessChromium(find_chromium(), out, routes, flags=WEBGPU_FLAGS, timeout_s=600)
        with page:
            page.wait_for("window.swayReady && swayReady.then(r => !!r.gl && !!r.device)")
            print(
                f"field {args.size} x {args.size}, {args.players} players, {args.frames} frames "
                f"x {args.runs} runs, headless Chromium (ANGLE/SwiftShader)"
            )
            for api in ("webgl2", "webgpu"):
                expr = TIME % {
                    "api": json.dumps(api), "players": json.dumps(players), "dt": DT,
                    "runs": args.runs, "frames": args.frames,
                }  # fmt: skip
                r = page.evaluate(expr, timeout_s=600)
                if r["error"] or r["glError"]:
                    print(f"{api}: GPU error {r['error'] or r['glError']}")
                    return 1
                ms = sorted(r["runs"])
                print(
                    f"  {api:7s} {statistics.median(ms):8.3f} ms a frame "
                    f"(runs {', '.join(f'{x:.3f}' for x in ms)})"
                )
    b = FORMAT["bytes_per_texel"]
    total = 2 * b * args.size * args.size
    print(
        f"memory: {b} bytes a texel ({FORMAT['webgl2']} / {FORMAT['webgpu']}), {2 * b} with the "
        f"ping-pong pair: {total} bytes ({total / 2**20:g} MiB)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
