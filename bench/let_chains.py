"""Benchmark: long chains of `let` bindings, from source to emitted text and through the compilers.

    python bench/let_chains.py [--repeat N] [--lets 5000,20000] [--mesa 300,1300,2600]

Prints, per chain length, the CPU time (user + system, from `resource.getrusage` of the child)
and the wall time of `swaygen build --no-validate` on a fresh output folder, as a subprocess
(median of N runs; one run for chains over 10000 lets). Two chains: `single`, each let used
once, so the printers inline it into one expression as deep as the chain, and `shared`, each
let used twice, so every let is a temporary. With `--mesa`, it also times Mesa's compile+link
(moderngl) and glslangValidator on the GLSL ES 3.00 pair of one variant of each chain, and of
the `single` chain printed with a temporary per node, to see what the printing costs the
compilers.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

STEPS = {
    "single": "{p} * 0.999 + vec3(time, 0, 0)",  # used once: inlined
    "shared": "{p} * {p} * 0.5 + vec3(0.25)",  # used twice: a temporary
}


def chain_source(n: int, kind: str) -> str:
    lines = ["effect chain {", "  input time: float @time", "  let a0 = world * 0.001;"]
    step = STEPS[kind]
    lines += [f"  let a{i} = {step.format(p=f'a{i - 1}')};" for i in range(1, n + 1)]
    return "\n".join([*lines, f"  displace = a{n}", "}", ""])


def timed_build(source: Path, out: Path) -> tuple[float, float, int]:
    """(CPU s, wall s, exit code) of one `swaygen build --no-validate` subprocess."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "swaygen", "build", "--no-validate", "-o", str(out), str(source)]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode != 0:
        print(proc.stderr[-2000:], file=sys.stderr)
    return cpu, wall, proc.returncode


def bench_builds(lengths: list[int], repeat: int, tmp: Path) -> None:
    env_path = os.environ.get("PYTHONPATH", "")
    os.environ["PYTHONPATH"] = str(ROOT / "src") + (os.pathsep + env_path if env_path else "")
    for n in lengths:
        for kind in STEPS:
            src = tmp / f"chain_{kind}_{n}.sway"
            src.write_text(chain_source(n, kind))
            runs = []
            for r in range(repeat if n <= 10000 else 1):
                runs.append(timed_build(src, tmp / f"out_{kind}_{n}_{r}"))
            codes = {code for _, _, code in runs}
            cpu = statistics.median(c for c, _, _ in runs)
            wall = statistics.median(w for _, w, _ in runs)
            status = "ok" if codes == {0} else f"FAILED (exit {sorted(codes)})"
            print(
                f"build --no-validate, {n:>6} lets ({kind}): {cpu:6.2f} s CPU, {wall:6.2f} s wall "
                f"(median of {len(runs)}) {status}"
            )


def _pair(n: int, kind: str, every_node: bool) -> tuple[str, str]:
    """The GLSL ES 3.00 vertex and fragment text of the chain's one variant; `every_node`: as
    printed when every node is a temporary (a plan that says each is used twice)."""
    from swaygen.back.printer import Schedule, schedule
    from swaygen.back.render import render
    from swaygen.compiler import compile_file
    from swaygen.targets import REGISTRY

    (ce,) = compile_file(f"chain_{kind}_{n}.sway", ["glsl300es"], text=chain_source(n, kind))
    cv = ce.variants[0]
    if not every_node:
        files = cv.files["glsl300es"]
        return files["vertex"][1], files["fragment"][1]
    plan = schedule(cv.displacement)
    plan = Schedule(plan.root, dict.fromkeys(plan.uses, 2), plan.deps)
    target = REGISTRY["glsl300es"]
    texts = render(target, ce.effect, cv.interface, cv.displacement, ce.bindings[target.name], plan)
    return texts["vertex"], texts["fragment"]


def bench_compilers(lengths: list[int], repeat: int, tmp: Path) -> None:
    os.environ["MESA_SHADER_CACHE_DISABLE"] = "true"  # time real compiles, not Mesa's cache
    from swaygen.validate import mesa
    from swaygen.validate.tools import GLSLANG, find_tool

    glslang = find_tool(GLSLANG)
    print(f"Mesa: {mesa.ensure_context()}; {glslang.name} {glslang.version}")
    for n in lengths:
        for kind, every_node, label in (
            ("single", False, "single, one deep expression"),
            ("single", True, "single, a temporary per node"),
            ("shared", False, "shared, a temporary per let"),
        ):
            vert, frag = _pair(n, kind, every_node)
            vpath, fpath = tmp / f"c{n}.vert", tmp / f"c{n}.frag"
            vpath.write_text(vert)
            fpath.write_text(frag)
            mesa_s, glslang_s, ok = [], [], True
            for _ in range(repeat):
                res = mesa.submit_pair(vpath, fpath, vert, frag).result()
                ok = ok and res.ok
                mesa_s.append(res.seconds)
                t0 = time.perf_counter()
                proc = glslang.run([str(vpath)])
                glslang_s.append(time.perf_counter() - t0)
                ok = ok and proc.returncode == 0
            print(
                f"{n:>6} lets, {label:<30} {len(vert.splitlines()):>6} lines: "
                f"Mesa compile+link {statistics.median(mesa_s):6.3f} s, "
                f"glslangValidator {statistics.median(glslang_s):6.3f} s "
                f"(median of {repeat}){'' if ok else '  FAILED'}"
            )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--lets", default="5000,20000", help="chain lengths to build (commas)")
    ap.add_argument("--mesa", default="", help="chain lengths to time in Mesa and glslang")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        if args.lets:
            bench_builds([int(x) for x in args.lets.split(",")], args.repeat, tmp)
        if args.mesa:
            bench_compilers([int(x) for x in args.mesa.split(",")], args.repeat, tmp)


if __name__ == "__main__":
    main()
