"""Benchmark: how long `swaygen serve` takes to answer one edit (POST /api/build), per spec.

    python bench/serve_rebuild.py [--repeat N]

Starts the playground server in-process on a free 127.0.0.1 port over the shipped specs and
posts each source's text N times (the page does this after each pause in typing): prints the
median and worst round-trip per spec (compile of every variant for glsl300es and wgsl, the
manifest, the JSON answer). The page's own redraw (fetching the manifest and vertex shader,
compiling and linking in WebGL2, the WebGPU check) comes on top and is not timed here.
"""

from __future__ import annotations

import argparse
import http.client
import json
import statistics
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10)
    args = ap.parse_args()

    from swaygen.project.sources import discover_sources
    from swaygen.serve import Playground, make_server

    sources = discover_sources([ROOT / "spec"])
    server = make_server(Playground(sources), port=0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    port = server.server_address[1]

    def post(index: int, text: str) -> float:
        conn = http.client.HTTPConnection("127.0.0.1", port)
        body = json.dumps({"source": index, "text": text})
        started = time.perf_counter()
        conn.request(
            "POST",
            f"/{server.token}/api/build",
            body,
            {"Content-Type": "application/json", "Host": f"127.0.0.1:{port}"},
        )
        answer = json.loads(conn.getresponse().read())
        took = time.perf_counter() - started
        conn.close()
        assert answer["ok"], answer
        return took

    post(0, sources[0].read_text())  # warm: imports, the grammar, the standard library
    print(f"{'source':28} {'variants':>8} {'median ms':>10} {'max ms':>8}")
    for i, src in enumerate(sources):
        text = src.read_text()
        times = [post(i, text) for _ in range(args.repeat)]
        files = next(iter(Playground([src]).build(0, text).effects.values()))
        variants = len(json.loads(files["manifest.json"])["variants"])
        print(
            f"{src.relative_to(ROOT).as_posix():28} {variants:8d} "
            f"{statistics.median(times) * 1000:10.1f} {max(times) * 1000:8.1f}"
        )
    server.shutdown()


if __name__ == "__main__":
    main()
