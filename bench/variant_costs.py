"""Benchmark: every shipped spec's variants as the manifest's `cost` gives them, and what
counting them costs.

    python bench/variant_costs.py [--ab N]

Prints each variant's vertex and fragment stage (swaygen.validate.cost: the standalone HLSL
through glslang's HLSL front end and SPIRV-Tools' -O passes; instructions in function bodies,
of which transcendentals and texture fetches; uniform registers; varyings), then the wall
time and this process's CPU of `swaygen.project.costs.attach` over them (the worker
processes' glslang compiles are not in that CPU figure: `--ab N` measures the whole process
tree instead, N validated `swaygen build spec --no-cache` runs with the cost and N without it,
interleaved, with the load average before each)."""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

SPECS = ["thesis/wind", "thesis/touch", "thesis/shot", "foliage", "cloth"]
KEYS = ("instructions", "transcendentals", "texture_fetches", "uniform_vectors", "varyings")
OFF = "import swaygen.project.costs as c; c.attach = lambda effects: None; "


def table() -> None:
    from swaygen.compiler import compile_file
    from swaygen.project.costs import attach
    from swaygen.validate import workers

    effects = [ce for s in SPECS for ce in compile_file(ROOT / "spec" / f"{s}.sway")]
    native = workers.native_tools()
    if native is not None:
        native.warm(None)
        time.sleep(2)  # let them start

    def worker_cpu() -> float:  # the glslang worker processes' CPU so far (utime + stime)
        ticks = os.sysconf("SC_CLK_TCK")
        total = 0
        for w in native._all if native is not None else []:
            fields = Path(f"/proc/{w.proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += int(fields[11]) + int(fields[12])
        return total / ticks

    cpu0, w0, t0 = time.process_time(), worker_cpu(), time.perf_counter()
    attach(effects)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - t0
    in_workers = worker_cpu() - w0
    print(f"{'variant':<20} {'vertex: instr trans fetch unif vary':>36}   {'fragment: same':>30}")
    for ce in effects:
        for cv in ce.variants:
            c = ce.costs[cv.name]
            cells = ["".join(f"{c[s][k]:>6}" for k in KEYS) for s in ("vertex", "fragment")]
            print(f"{cv.name:<20} {cells[0]:>36}   {cells[1]:>30}")
    n = sum(len(ce.variants) for ce in effects)
    print(
        f"{n} variants counted in {wall:.2f} s wall, {cpu:.2f} s CPU in this process "
        f"(the optimizer) + {in_workers:.2f} s in the glslang workers (load {os.getloadavg()[0]:.1f})"
    )


def ab(rounds: int) -> None:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    for i in range(rounds):
        for side, pre in (("without", OFF), ("with", "")):
            out = Path(tempfile.mkdtemp(prefix=f"swaygen-cost-{side}-"))
            load = os.getloadavg()[0]
            code = f"{pre}import sys; from swaygen.cli import main; sys.argv = "
            code += f"['swaygen', 'build', 'spec', '-o', {str(out)!r}, '--no-cache']; main()"
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True,
                           capture_output=True)  # fmt: skip
            wall = time.perf_counter() - t0
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
            print(f"{i + 1} {side:<8} cost: {wall:6.2f} s wall {cpu:6.2f} s CPU (load {load:.1f})")
            shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ab", type=int, default=0, metavar="N")
    args = ap.parse_args()
    ab(args.ab) if args.ab else table()
