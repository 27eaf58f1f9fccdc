"""`swaygen paint`'s time and peak memory on a large mesh: a meadow of grass blades in one
primitive (each blade a strip of 6 quads' 12 vertices, 4 cm apart, random lean and height).

    python bench/paint_time.py [--vertices 1000000] [--preset grass]

Writes the mesh as GLB in a temporary folder, runs `swaygen paint` on it with spec/foliage.sway
in a child process (so its peak resident memory is its own: ru_maxrss of the child), and
prints the wall and CPU time, the peak memory and the mesh's size.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def meadow(vertices: int, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(positions (n, 3) float32, triangles (t, 3) uint32) of vertices // 12 blades."""
    rng = np.random.default_rng(seed)
    blades = max(vertices // 12, 1)
    side = int(np.ceil(np.sqrt(blades)))
    i = np.arange(blades)
    root = np.stack([(i % side) * 0.04, np.zeros(blades), (i // side) * 0.04], axis=1)
    height = rng.uniform(0.2, 0.6, blades)
    lean = rng.uniform(-0.1, 0.1, (blades, 2))
    t = np.repeat(np.linspace(0, 1, 6), 2)  # 6 rows, 2 sides
    width = 0.01 * (1 - t) + 0.002
    side_sign = np.tile([-1.0, 1.0], 6)
    pos = np.empty((blades, 12, 3))
    pos[:, :, 0] = root[:, None, 0] + side_sign * width + lean[:, None, 0] * t**2
    pos[:, :, 1] = height[:, None] * t
    pos[:, :, 2] = root[:, None, 2] + lean[:, None, 1] * t**2
    quads = []
    for r in range(5):
        a, b, c, d = 2 * r, 2 * r + 1, 2 * r + 2, 2 * r + 3
        quads += [(a, b, c), (b, d, c)]
    tri = (np.array(quads)[None] + (12 * i)[:, None, None]).reshape(-1, 3)
    return pos.reshape(-1, 3).astype(np.float32), tri.astype(np.uint32)


def write_glb(path: Path, pos: np.ndarray, tri: np.ndarray) -> None:
    import pygltflib

    blob = pos.tobytes() + tri.tobytes()
    gltf = pygltflib.GLTF2(
        scene=0,
        scenes=[pygltflib.Scene(nodes=[0])],
        nodes=[pygltflib.Node(mesh=0, name="meadow")],
        meshes=[pygltflib.Mesh(primitives=[pygltflib.Primitive(
            attributes=pygltflib.Attributes(POSITION=0), indices=1)])],
        accessors=[
            pygltflib.Accessor(bufferView=0, componentType=5126, count=len(pos), type="VEC3",
                               min=pos.min(axis=0).tolist(), max=pos.max(axis=0).tolist()),
            pygltflib.Accessor(bufferView=1, componentType=5125, count=tri.size, type="SCALAR"),
        ],
        bufferViews=[
            pygltflib.BufferView(buffer=0, byteOffset=0, byteLength=pos.nbytes, target=34962),
            pygltflib.BufferView(buffer=0, byteOffset=pos.nbytes, byteLength=tri.nbytes,
                                 target=34963),
        ],
        buffers=[pygltflib.Buffer(byteLength=len(blob))],
    )  # fmt: skip
    gltf.set_binary_blob(blob)
    gltf.save_binary(str(path))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--vertices", type=int, default=1_000_000)
    ap.add_argument("--preset", default="grass")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        src, out = Path(tmp) / "meadow.glb", Path(tmp) / "painted.glb"
        pos, tri = meadow(args.vertices)
        write_glb(src, pos, tri)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "swaygen", "paint", str(src), "--effect",
             str(ROOT / "spec" / "foliage.sway"), "--preset", args.preset, "-o", str(out)],
            capture_output=True, text=True,
        )  # fmt: skip
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if proc.returncode != 0:
            print(proc.stdout + proc.stderr)
            return 1
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        print(proc.stdout.strip())
        print(
            f"{len(pos):,} vertices, {len(tri):,} triangles, {src.stat().st_size / 2**20:.1f} MiB "
            f"in, {out.stat().st_size / 2**20:.1f} MiB out: wall {wall:.2f} s, CPU {cpu:.2f} s, "
            f"peak memory {after.ru_maxrss / 1024:.0f} MiB (the child's ru_maxrss)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
