"""Benchmark: emitted vs hand-written vertex stage draw time on Mesa llvmpipe (issue 11).

    python bench/draw_time.py [--vertices 262144] [--runs 15] [--copies 3] [--before]

A temporary copy of the thesis touch and shot effects with players 1..64 and shots 1..16
(the shipped specs stop at 8 and 4) is compiled to GLSL ES 3.00; each vertex shader and the
hand-written reference (bench/handwritten/common.gles300.vert, loop and written-out forms, the
faster of the two is the floor) runs by transform feedback over the same vertices.

The method, and why: where llvmpipe puts a program's code moves its draw time by ~1 % from
one compile to the next, and other load on the machine moves it from one draw to the next.
So each form is compiled --copies times, every round draws every copy once in a shuffled
order, a form's time in a round is the mean over its copies, and the figure is the median
over --runs rounds of the per-round ratio (emitted / hand-written), with a 95 % bootstrap
interval. The interval resamples rounds, not compiles: it shows the draws' noise, not the
spread from one set of copies to another, which the control row and repeated runs show.
The hand-written figure is the faster of its loop and written-out forms, picked from the same
draws, which biases emitted / hand-written up a little; the control is against the
written-out form alone. A control row per variant, more copies of the written-out hand-written shader timed
as if they were emitted, shows what the method resolves (1.000 with no noise). Times are the
process's CPU time (llvmpipe's threads included). `--before` compiles with the per-variant
rewrites of swaygen.ir.optimize turned off. Prints the ratio per variant, ns per vertex, and
the cost per added player / shot, of the emitted and of the written-out hand-written code.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from swaygen.compiler import compile_file  # noqa: E402
from swaygen.execute.gpu import gl_context, write_uniform  # noqa: E402
from swaygen.ir import optimize  # noqa: E402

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
            matrix = value.ndim == 2 and name in ("model", "view_projection")
            write_uniform(prog, name, value, matrix)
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


def paired_ratio(num: np.ndarray, den: np.ndarray, rng: np.random.Generator) -> str:
    """Median over rounds of num / den, with its 95 % bootstrap interval."""
    ratio = num / den
    boot = np.median(rng.choice(ratio, (2000, len(ratio))), axis=1)
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return f"{np.median(ratio):.3f} [{lo:.3f}, {hi:.3f}]"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vertices", type=int, default=262144)
    ap.add_argument("--runs", type=int, default=15, help="rounds (each draws every copy once)")
    ap.add_argument("--copies", type=int, default=3, help="compiles of each form")
    ap.add_argument("--before", action="store_true", help="compile without swaygen.ir.optimize")
    args = ap.parse_args()
    if args.before:
        optimize.DEFAULTS = optimize.Options.off()
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    runner = Runner(args.vertices)
    rng = np.random.default_rng(3)
    # per effect and size, the median time of the emitted and the written-out hand-written form
    results: dict[str, dict[int, tuple[float, float]]] = {}
    worst = 0.0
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
                forms = {
                    "emitted": vert,
                    "hand0": handwritten(effect, n, False),
                    "hand1": handwritten(effect, n, True),
                    # the method's own noise: the written-out hand-written shader again
                    "control": handwritten(effect, n, True),
                }
                t0 = time.perf_counter()
                programs = {
                    (form, c): runner.program(text + f"// copy {c}\n", frag, n)
                    for c in range(args.copies)
                    for form, text in forms.items()
                }
                compile_s = (time.perf_counter() - t0) / len(programs)
                for _prog, vao in programs.values():
                    runner.draw(vao)  # warm-up
                times: dict[tuple[str, int], list[float]] = {k: [] for k in programs}
                order = list(programs)
                for _run in range(args.runs):
                    rng.shuffle(order)  # no program always first
                    for k in order:
                        times[k].append(runner.draw(programs[k][1]))
                per_round = {
                    form: np.mean([times[(form, c)] for c in range(args.copies)], axis=0)
                    for form in forms
                }
                med = {form: float(np.median(v)) for form, v in per_round.items()}
                hand = "hand0" if med["hand0"] < med["hand1"] else "hand1"
                results.setdefault(effect, {})[n] = (med["emitted"], med["hand1"])
                worst = max(worst, float(np.median(per_round["emitted"] / per_round[hand])))
                ns = {form: v * 1e9 / args.vertices for form, v in med.items()}
                print(
                    f"{cv.name:<22} emitted {ns['emitted']:6.2f} ns/vertex  hand loop "
                    f"{ns['hand0']:6.2f}  written out {ns['hand1']:6.2f}  emitted/hand "
                    f"{paired_ratio(per_round['emitted'], per_round[hand], rng)}  control "
                    f"{paired_ratio(per_round['control'], per_round['hand1'], rng)}  "
                    f"({len(vert)} chars; compile {compile_s * 1e3:.0f} ms, the mean over all forms)",
                    flush=True,
                )
                for prog, vao in programs.values():
                    vao.release()
                    prog.release()
    print(f"worst emitted/hand: {worst:.3f}")
    for effect in ("touch", "shot"):
        series = results[effect]
        sizes = sorted(series)
        for form, label in ((0, "emitted"), (1, "hand-written (written out)")):
            base = (series[16][form] - series[1][form]) / 15 if 16 in series else None
            for n in sizes[1:]:
                # the marginal cost: from 1 up to 16, then from 16 on (a cliff shows as > 1.2x)
                lo = 1 if n <= 16 else 16
                per = (series[n][form] - series[lo][form]) / (n - lo)
                rel = f"  ({per / base:.2f}x the 1-16 figure)" if base else ""
                print(
                    f"{effect} {label} {lo}->{n}: {per * 1e9 / args.vertices:.3f} ns per added "
                    f"element per vertex{rel}"
                )
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
