"""Measure the accuracy of the software GPU's builtins, the figures `swaygen verify`'s tolerance
is derived from (src/swaygen/verify/accuracy.py records them, with this command):

    PYTHONPATH=src python bench/gpu_accuracy.py

Each builtin runs on float32 arguments drawn over the ranges the emitted code meets, on both
paths verify uses: GLSL ES 3.00 on Mesa (moderngl, transform feedback) and WGSL through wgpu
(naga, then Mesa: on this machine wgpu's adapter is llvmpipe through its GL backend). The result
is compared with float64 NumPy of the same float32 arguments. Printed per builtin and range:
the max abs error, and the max error in units of the float32 ulp of the exact result
(2^-23 * 2^floor(log2 |exact|); for sin/cos near a zero the abs error is the figure that
matters). `--json` prints the figures as JSON (tests/test_verify.py reads them).
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from swaygen.execute.gpu import gl_context, wgpu_device

N = 1 << 16  # arguments per range
# sin/cos: |x| bins up to 1e6 rad; the thesis flutter reaches 2.372 * 3600 s * 20 = 1.7e5 rad.
ANGLE_BINS = (math.pi, 2 * math.pi, 1e2, 1e3, 1e4, 1e5, 1e6)
EXPONENT_BINS = (1.0, 4.0, 16.0, 64.0, 126.0)


def _cases(rng: np.random.Generator) -> list[tuple[str, str, str, np.ndarray, np.ndarray]]:
    """(builtin, range label, GLSL expression of a and b, a, b): a and b are (N, 4) float32."""
    out = []

    def add(name, label, expr, a, b=None):
        a = np.asarray(a, dtype="f4").reshape(N, 4)
        b = np.ones_like(a) if b is None else np.asarray(b, dtype="f4").reshape(N, 4)
        out.append((name, label, expr, a, b))

    lo = 0.0
    for hi in ANGLE_BINS:
        x = rng.uniform(lo, hi, 4 * N) * rng.choice([-1.0, 1.0], 4 * N)
        for name in ("sin", "cos"):
            add(name, f"|x| <= {hi:.4g}", f"{name}(a)", x)
        lo = hi
    # exp and pow go through exp2 (x log2 e, y log2 x): their relative error grows with that
    # exponent, so they are binned by it.
    lo = 0.0
    for hi in EXPONENT_BINS:
        x = rng.uniform(lo, hi, 4 * N) * rng.choice([-1.0, 1.0], 4 * N)
        add("exp", f"|x log2 e| <= {hi:g}", "exp(a)", x / np.log2(np.e))
        e = rng.uniform(lo, hi, 4 * N) * rng.choice([-1.0, 1.0], 4 * N)  # y log2 x
        y = rng.uniform(1, 4, 4 * N) * rng.choice([-1.0, 1.0], 4 * N)  # x = 2^(e/y) finite
        add("pow", f"|y log2 x| <= {hi:g}, x > 0", "pow(a, b)", np.exp2(e / y), y)
        lo = hi
    # below 2^-126 the result is 0 or subnormal: its abs error is the figure
    add(
        "exp",
        "x log2 e in [-1000, -126]",
        "exp(a)",
        rng.uniform(-1000, -126, 4 * N) / np.log2(np.e),
    )
    a, b = rng.uniform(-1e3, 1e3, (2, 4 * N))
    add("add", "a, b in [-1e3, 1e3]", "a + b", a, b)
    add("multiply", "a, b in [-1e3, 1e3]", "a * b", a, b)
    add("sqrt", "x in [0, 1e6]", "sqrt(a)", np.exp(rng.uniform(-20, np.log(1e6), 4 * N)))
    a = rng.uniform(-1e3, 1e3, 4 * N)
    b = np.exp(rng.uniform(np.log(1e-3), np.log(1e3), 4 * N)) * rng.choice([-1, 1], 4 * N)
    add("divide", "a in [-1e3, 1e3], |b| in [1e-3, 1e3]", "a / b", a, b)
    add("fract", "x in [-1e5, 1e5]", "fract(a)", rng.uniform(-1e5, 1e5, 4 * N))
    add("fract", "x in [-1, 1]", "fract(a)", rng.uniform(-1, 1, 4 * N))
    add("floor", "x in [-1e5, 1e5]", "floor(a)", rng.uniform(-1e5, 1e5, 4 * N))
    v = rng.normal(size=(N, 4)) * np.exp(rng.uniform(-5, 5, (N, 1)))
    add("length", "vec3, |v| in [e-5, e5]", "vec4(length(a.xyz))", v)
    add("normalize", "vec3, |v| in [e-5, e5]", "vec4(normalize(a.xyz), 0.0)", v)
    return out


def _exact(expr: str, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a, b = a.astype(np.float64), b.astype(np.float64)
    if expr.startswith("vec4(length"):
        return np.repeat(np.linalg.norm(a[:, :3], axis=1, keepdims=True), 4, axis=1)
    if expr.startswith("vec4(normalize"):
        n = a[:, :3] / np.linalg.norm(a[:, :3], axis=1, keepdims=True)
        return np.c_[n, np.zeros(len(a))]
    fns = {
        "sin(a)": np.sin,
        "cos(a)": np.cos,
        "exp(a)": np.exp,
        "sqrt(a)": np.sqrt,
        "fract(a)": lambda x: x - np.floor(x),
        "floor(a)": np.floor,
    }
    if expr in fns:
        return fns[expr](a)
    if expr == "pow(a, b)":
        return np.power(a, b)
    return {"a / b": np.divide, "a + b": np.add, "a * b": np.multiply}[expr](a, b)


_GLSL = """#version 300 es
in vec4 a; in vec4 b; out vec4 r;
void main() { r = {expr}; gl_Position = vec4(0.0); }
"""
_FRAGMENT = "#version 300 es\nprecision highp float;\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"


def run_glsl(expr: str, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    import moderngl

    ctx = gl_context()
    with ctx:
        prog = ctx.program(
            vertex_shader=_GLSL.replace("{expr}", expr), fragment_shader=_FRAGMENT, varyings=["r"]
        )
        bufs = [ctx.buffer(x.tobytes()) for x in (a, b)]
        names = [n for n in ("a", "b") if n in prog]
        content = [(buf, "4f", n) for buf, n in zip(bufs, ("a", "b"), strict=True) if n in names]
        vao = ctx.vertex_array(prog, content)
        fbo = ctx.simple_framebuffer((1, 1))
        fbo.use()
        out = ctx.buffer(reserve=len(a) * 16)
        vao.transform(out, mode=moderngl.POINTS, vertices=len(a))
        got = np.frombuffer(out.read(), dtype="f4").reshape(-1, 4).astype(np.float64)
        for obj in (out, vao, fbo, prog, *bufs):
            obj.release()
    return got


_WGSL = """
@group(0) @binding(0) var<storage, read> xa: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read> xb: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> xr: array<vec4<f32>>;
@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if (k >= arrayLength(&xr)) { return; }
    let a = xa[k];
    let b = xb[k];
    xr[k] = {expr};
}
"""


def _wgsl_expr(expr: str) -> str:
    return (
        expr.replace("vec4(length(a.xyz))", "vec4<f32>(length(a.xyz))")
        .replace("vec4(normalize(a.xyz), 0.0)", "vec4<f32>(normalize(a.xyz), 0.0)")
        .replace("fract(a)", "fract(a)")
    )


def run_wgsl(expr: str, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    import wgpu

    dev = wgpu_device()
    module = dev.create_shader_module(code=_WGSL.replace("{expr}", _wgsl_expr(expr)))
    storage = wgpu.BufferUsage.STORAGE
    ins = [dev.create_buffer_with_data(data=x.tobytes(), usage=storage) for x in (a, b)]
    out = dev.create_buffer(size=a.nbytes, usage=storage | wgpu.BufferUsage.COPY_SRC)
    pipe = dev.create_compute_pipeline(
        layout="auto", compute={"module": module, "entry_point": "main"}
    )
    entries = [
        {"binding": i, "resource": {"buffer": buf, "offset": 0, "size": buf.size}}
        for i, buf in enumerate([*ins, out])
    ]
    group = dev.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=entries)
    enc = dev.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, group)
    cp.dispatch_workgroups((len(a) + 63) // 64)
    cp.end()
    dev.queue.submit([enc.finish()])
    return np.frombuffer(dev.queue.read_buffer(out), dtype="f4").reshape(-1, 4).astype(np.float64)


def _ulp(x: np.ndarray) -> np.ndarray:
    """The float32 ulp at |x| (normal range; the smallest normal's below it)."""
    e = np.floor(np.log2(np.maximum(np.abs(x), 2.0**-126)))
    return 2.0 ** (e - 23)


def measure(seed: int = 1) -> list[dict]:
    """One row per builtin, range and path: max abs error and max ulp error."""
    rng = np.random.default_rng(seed)
    rows = []
    for name, label, expr, a, b in _cases(rng):
        exact = _exact(expr, a, b)
        width = 3 if "normalize" in expr else 1 if "length" in expr else 4
        for path, run in (("mesa", run_glsl), ("wgsl", run_wgsl)):
            got = run(expr, a, b)
            err = np.abs(got - exact)[:, :width]
            ulps = err / _ulp(exact[:, :width])
            rows.append(
                {
                    "builtin": name,
                    "range": label,
                    "path": path,
                    "max_abs": float(err.max()),
                    "max_ulp": float(ulps.max()),
                }
            )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = parser.parse_args()
    rows = measure()
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    adapter = wgpu_device().adapter.info
    with gl_context() as ctx:
        renderer = ctx.info["GL_RENDERER"]
    print(f"GL: {renderer}; wgpu: {adapter['device']} ({adapter['backend_type']})")
    print(f"{'builtin':10} {'range':40} {'path':5} {'max abs':>10} {'max ulp':>10}")
    for r in rows:
        print(
            f"{r['builtin']:10} {r['range']:40} {r['path']:5} {r['max_abs']:10.3g} {r['max_ulp']:10.3g}"
        )


if __name__ == "__main__":
    main()
