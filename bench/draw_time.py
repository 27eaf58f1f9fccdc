"""Benchmark: emitted vs hand-written vertex stage draw time on Mesa llvmpipe (issue 11).

    python bench/draw_time.py [--vertices 262144] [--runs 7] [--before]

A temporary copy of the thesis touch and shot effects with players 1..64 and shots 1..16
(the shipped specs stop at 8 and 4) is compiled to GLSL ES 3.00; each vertex shader and the
hand-written reference (bench/handwritten/common.gles300.vert, loop and written-out forms, the
faster of the two is the floor) runs by transform feedback over the same vertices. Each figure
is the median of --runs timed draws, emitted and hand-written interleaved so load hits both
alike. `--before` compiles with the per-variant rewrites of swaygen.ir.optimize turned off.
Prints the ratio per variant, ns per vertex, and the cost per added player / shot. A control
row per variant, a second compile of the written-out hand-written shader timed as if it were
the emitted one, shows the method's own noise: `emitted/hand` against the faster of the two
hand-written forms is biased up by picking the lower of two noisy medians, so the ratios
against the written-out form alone are printed too.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from swaygen.compiler import compile_file  # noqa: E402
from swaygen.ir import optimize  # noqa: E402
from swaygen.verify.gpu import gl_context  # noqa: E402

PLAYERS = [1, 2, 4, 8, 16, 24, 32, 48, 64]
SHOTS = [1, 2, 4, 8, 16]
HAND = (ROOT / "bench" / "handwritten" / "common.gles300.vert").read_text()


def tmp_specs(work: Path) -> dict[str, Path]:
    out = {}
    for name, axis, sizes in (
        ("wind", None, None),
        ("touch", "players", PLAYERS),
        ("shot", "shots", SHOTS),
    ):
        text = (ROOT / "spec" / "thesis" / f"{name}.sway").read_text()
        text = text.replace("alpha: discard, blend", "alpha: discard")
        if axis:
            start = text.index(f"    {axis}:") + 4
            end = text.index("\n", start)
            text = text[:start] + f"{axis}: {', '.join(map(str, sizes))}" + text[end:]
        path = work / f"{name}.sway"
        path.write_text(text)
        out[name] = path
    return out


def handwritten(effect: str, n: int, written_out: bool) -> str:
    defines = "#version 300 es\n"
    if effect != "wind":
        defines += f"#define EFFECT_{effect.upper()}\n#define N {n}\n"
    body = (
        " ".join(f"BODY({k})" for k in range(n))
        if written_out
        else "for (int k = 0; k < N; k++) BODY(k)"
    )
    return defines + HAND.replace("ELEMENTS", body)


def uniforms(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    pos = np.zeros((n, 4), "f4")
    pos[:, [0, 2]] = rng.uniform(-3, 3, (n, 2))
    return {
        "model": np.eye(4, dtype="f4"),
        "view_projection": np.eye(4, dtype="f4") * 0.2,
        "stiffness": np.float32(1.3),
        "time": np.float32(17.25),
        "wind": np.array([0.8, 0.0, 0.4, 1.7], "f4"),
        "touch_radius": np.float32(1.5),
        "shot_radius": np.float32(1.0),
        "player_position": pos,
        "player_movement": rng.uniform(-1, 1, (n, 4)).astype("f4"),
        "shot_position": pos,
        "shot_vector": rng.uniform(-1, 1, (n, 4)).astype("f4"),
    }


class Runner:
    def __init__(self, n_vertices: int) -> None:
        import moderngl

        self.moderngl = moderngl
        self.ctx = gl_context()
        self.n = n_vertices
        rng = np.random.default_rng(1)
        self.buffers = {
            "position": self.ctx.buffer(rng.uniform(-3, 3, (n_vertices, 3)).astype("f4").tobytes()),
            "color": self.ctx.buffer(rng.uniform(0, 1, (n_vertices, 4)).astype("f4").tobytes()),
            "uv0": self.ctx.buffer(rng.uniform(0, 1, (n_vertices, 2)).astype("f4").tobytes()),
        }
        self.fbo = self.ctx.simple_framebuffer((1, 1))
        self.out = self.ctx.buffer(reserve=n_vertices * 16)
        self.rng = rng

    def program(self, vert: str, frag: str, n: int):
        prog = self.ctx.program(vertex_shader=vert, fragment_shader=frag, varyings=["gl_Position"])
        for name, value in uniforms(np.random.default_rng(2), n).items():
            if name in prog:
                prog[name].write(
                    np.ascontiguousarray(
                        value.T
                        if value.ndim == 2 and name in ("model", "view_projection")
                        else value
                    ).tobytes()
                )
        size = {"position": "3f", "color": "4f", "uv0": "2f"}
        content = [(self.buffers[a], size[a], a) for a in size if a in prog]
        return prog, self.ctx.vertex_array(prog, content)

    def draw(self, vao) -> float:
        self.fbo.use()
        # CPU time of the process (llvmpipe's threads included): wall time here moves with
        # the other load on the machine, CPU time much less
        t0 = time.process_time()
        vao.transform(self.out, mode=self.moderngl.POINTS, vertices=self.n)
        self.ctx.finish()
        return time.process_time() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vertices", type=int, default=262144)
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--before", action="store_true", help="compile without swaygen.ir.optimize")
    args = ap.parse_args()
    if args.before:
        optimize.DEFAULTS = optimize.Options(
            reciprocals=False, scalars_first=False, unroll=False, constants=False
        )
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    runner = Runner(args.vertices)
    results: dict[str, dict[int, tuple[float, float]]] = {}
    with runner.ctx, tempfile.TemporaryDirectory() as tmp:
        for effect, spec in tmp_specs(Path(tmp)).items():
            (ce,) = compile_file(spec, targets=["glsl300es"])
            for cv in ce.variants:
                n = (
                    cv.variant.size("players" if effect == "touch" else "shots")
                    if effect != "wind"
                    else 1
                )
                files = cv.files["glsl300es"]
                vert, frag = (text for _name, text in files.values())
                t0 = time.perf_counter()
                programs = {"emitted": runner.program(vert, frag, n)}
                compile_s = time.perf_counter() - t0
                for form in (False, True):
                    programs[f"hand{int(form)}"] = runner.program(
                        handwritten(effect, n, form), frag, n
                    )
                # the method's own noise: a second compile of the written-out hand-written
                # shader, timed as if it were emitted (its ratio would be 1.000 with no noise)
                control = handwritten(effect, n, True) + "// control copy\n"
                programs["control"] = runner.program(control, frag, n)
                times: dict[str, list[float]] = {k: [] for k in programs}
                for k in programs:
                    runner.draw(programs[k][1])  # warm-up
                order = list(programs)
                for run in range(args.runs):
                    turn = run % len(order)
                    for k in order[turn:] + order[:turn]:  # no program always first
                        times[k].append(runner.draw(programs[k][1]))
                med = {k: statistics.median(v) for k, v in times.items()}
                floor = min(med["hand0"], med["hand1"])
                results.setdefault(effect, {})[n] = (med["emitted"], floor)
                print(
                    f"{cv.name:<22} emitted {med['emitted'] * 1e9 / args.vertices:7.2f} ns/vertex  "
                    f"hand loop {med['hand0'] * 1e9 / args.vertices:7.2f}  written out "
                    f"{med['hand1'] * 1e9 / args.vertices:7.2f}  emitted/hand {med['emitted'] / floor:.3f}  "
                    f"emitted/written-out {med['emitted'] / med['hand1']:.3f}  "
                    f"control/written-out {med['control'] / med['hand1']:.3f}  "
                    f"({len(vert)} chars, compile {compile_s * 1e3:.0f} ms)",
                    flush=True,
                )
                for prog, vao in programs.values():
                    vao.release()
                    prog.release()
    for effect in ("touch", "shot"):
        series = results[effect]
        sizes = sorted(series)
        base = (series[16][0] - series[1][0]) / 15 if 16 in series else None
        for n in sizes[1:]:
            # the marginal cost: from 1 up to 16, then from 16 on (a cliff shows as > 1.2x)
            lo = 1 if n <= 16 else 16
            per = (series[n][0] - series[lo][0]) / (n - lo)
            rel = f"  ({per / base:.2f}x the 1-16 figure)" if base else ""
            print(
                f"{effect} {lo}->{n}: {per * 1e9 / args.vertices:.3f} ns per added element "
                f"per vertex{rel}"
            )
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
