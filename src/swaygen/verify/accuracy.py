"""The tolerance of `swaygen verify`: how far float32 code on the software GPU may be from the
float64 IR evaluator, vertex by vertex, derived from measured builtin accuracy.

The measured figures (max error of each builtin on Mesa llvmpipe, GLSL ES 3.00 through moderngl
and WGSL through wgpu/naga, which on this machine is llvmpipe through wgpu's GL backend; both
paths gave the same figures) come from

    PYTHONPATH=src python bench/gpu_accuracy.py

on Mesa 22.3.6, llvmpipe (LLVM 15.0.6). A float32 ulp is 2^-23 2^floor(log2 |x|), so k ulps is
at most k 2^-23 |x| (`_ulps`). llvmpipe compiles each builtin for the CPU it runs on (its vector
width, AVX2 or AVX-512 or NEON, and where it fuses a multiply-add), so a builtin computed with
more than one rounding measures differently on another CPU: `length` measured 1.34 ulp on an
AMD EPYC Zen 5 (AVX-512), 1.40 on the CPU these figures were first recorded on and 1.417 on
another AVX-512 EPYC, a spread of 6 %. The figures of those builtins (sin, cos, exp, pow,
length, normalize) are the largest measured on any CPU times `CPU_MARGIN`, four times that
spread; + - * / and sqrt are correctly rounded by IEEE 754 on every x86-64 and AArch64 vector
unit, and fract is one such subtraction: their figures are the exact 0.5 ulp. The bench is
seeded (the same draws every run); tests/test_verify.py checks on the machine it runs on that
each figure bounds what the bench measures there, and is not more than twice it (a stale,
loose figure would weaken every bound).

The bound is a forward (running) error analysis over the IR, node by node (see `rule`): every
node's error bound is what its arguments' bounds can move its exact value by (a Lipschitz or
monotonicity argument per operation, exact across the jumps of floor/step/sign/select), plus
its own rounding: U |v| for IEEE float32 + - * (U = 2^-24, measured 0.5 ulp), the measured
figure for each builtin. Inputs carry their float32 rounding (exactly: |f32(x) - x|) and the
world position the rounding of the 4x4 product the shader computes (gamma_4 |M| |p|, Higham's
gamma_n = n U / (1 - n U)). Nothing here is a fitted factor: a GPU result outside the bound
means the emitted code does not compute what the IR says (or the GPU is less accurate than
measured: rerun the bench).
"""

from __future__ import annotations

import functools

import numpy as np

from swaygen.ir.nodes import Node, walk

U = 2.0**-24  # unit roundoff of float32 (round to nearest): + - * measured at 0.5 ulp

# The builtins whose figures differ by CPU get this factor on the largest figure measured.
CPU_MARGIN = 1.25


def _spread(table: tuple[tuple[float, float], ...]) -> tuple[tuple[float, float], ...]:
    return tuple((hi, CPU_MARGIN * figure) for hi, figure in table)


# Max abs error of sin and cos over |x| bins (upper bound of |x|, error), both paths; the
# error stays at ~1.3 ulp of 1 up to 1e6 rad (llvmpipe reduces the argument exactly enough).
# Measured 7.74e-08 at most; beyond 1e6 rad nothing was measured: the bound is 2.
SIN_COS_ABS = _spread(((1e6, 7.8e-08),))
# Max error in ulps of exp(x), binned by |x log2 e| (llvmpipe computes exp2(x log2 e), whose
# error grows with the exponent), and of pow(x, y), x > 0, binned by |y log2 x|.
EXP_ULPS = _spread(((1.0, 3.4), (4.0, 4.6), (16.0, 9.9), (64.0, 33.0), (126.0, 65.0)))
EXP_UNDERFLOW_ABS = 1.18e-38  # x log2 e in [-1000, -126]: 0 or subnormal (2^-126 = 1.175e-38)
POW_ULPS = _spread(((1.0, 8.3), (4.0, 10.5), (16.0, 20.0), (64.0, 61.0), (126.0, 120.0)))
SQRT_ULPS = 0.5  # x in [0, 1e6]
DIVIDE_ULPS = 0.5  # a in [-1e3, 1e3], |b| in [1e-3, 1e3]
LENGTH_ULPS = CPU_MARGIN * 1.417  # vec3, |v| in [1e-5, 1e5]
NORMALIZE_ABS = CPU_MARGIN * 1.6e-07  # per component of the unit result, |v| in [1e-5, 1e5]
FRACT_ABS = 3.0e-08  # x in [-1, 1]: 1 - tiny rounds (0 for |x| in [1, 1e5])
FLOOR_ABS = 0.0  # exact


def gamma(n: int) -> float:
    return n * U / (1 - n * U)


def _ulps(k: float, v: np.ndarray) -> np.ndarray:
    return k * 2.0**-23 * np.abs(v)


def _binned(table, x: np.ndarray) -> np.ndarray:
    """The figure of the bin holding each |x|; inf beyond the last (not measured)."""
    out = np.full(np.shape(x), np.inf)
    for hi, figure in reversed(table):
        out = np.where(np.abs(x) <= hi, figure, out)
    return out


def representation_error(v: np.ndarray) -> np.ndarray:
    """|f32(v) - v|: a constant or input, as the GPU holds it."""
    v = np.asarray(v, dtype=np.float64)
    with np.errstate(over="ignore"):
        return np.abs(v.astype(np.float32).astype(np.float64) - v)


def world_error(model: np.ndarray, position: np.ndarray) -> np.ndarray:
    """Bound on the float32 world position `model * vec4(position, 1)` per vertex and
    component: the inputs' rounding through the product, and the product's own (gamma_4)."""
    p = np.c_[position, np.ones(len(position))]
    m = np.abs(model)
    dm, dp = representation_error(model), representation_error(p)
    return ((dm @ np.abs(p).T + m @ dp.T + gamma(4) * (m @ np.abs(p).T)).T)[:, :3]


def world_normal_error(model: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Bound on the float32 `world_normal` per vertex and component. The shader takes the
    model's cofactors (2x2 determinants: gamma_2 of |a d| + |b c| each), their product with
    the normal (gamma_3) and normalises; the inputs' rounding is inside gamma_8 of the
    absolute terms (|C| |n|), a relative error the normalisation at most doubles (its
    Jacobian has norm 1 / |C n|), plus normalize's own measured error."""
    m = model[:3, :3]
    cof = np.array(
        [[np.linalg.det(np.delete(np.delete(m, i, 0), j, 1)) for j in range(3)] for i in range(3)]
    )
    terms = np.full((3, 3), 2 * np.abs(m).max() ** 2)  # each cofactor's |a d| + |b c| <= this
    v = normal @ cof.T
    size = np.linalg.norm(v, axis=1, keepdims=True)
    return 2 * gamma(8) * (np.abs(normal) @ terms.T) / size + NORMALIZE_ABS


def transform_round_trip(model: np.ndarray, moved: np.ndarray, displaced: np.ndarray) -> np.ndarray:
    """Extra error of a target that takes `moved` (the world offset, or the displaced world
    position) back to object space and the result to world space again (Godot, Unity's
    Surface Shader): the inverse's entries off by up to 8 U (Godot inverts on the GPU by
    cofactors and one division; Unity rounds a float64 inverse: U), the two 3- or 4-term
    products gamma_4 each, and the model matrix's own rounding."""
    m = np.abs(model[:3, :3])
    inv = np.abs(np.linalg.inv(model[:3, :3]))
    back = (8 * U + gamma(4)) * (np.abs(moved) @ inv.T)  # error of the object-space result
    obj = np.abs(displaced) @ inv.T + np.abs(model[:3, 3]) @ inv.T
    return back @ m.T + (gamma(4) + U) * (obj @ m.T + np.abs(model[:3, 3]))


def rule_for(vertex_errors: dict[str, np.ndarray], textures: dict | None = None):
    """The per-node error rule (swaygen.ir.evaluate.evaluate_with_error) for vertex values
    whose error bounds are `vertex_errors` (world; the others are float32 attributes), and
    the bound textures (name -> swaygen.ir.sampling.TextureData) a `sample` reads."""

    def rule(node: Node, v: np.ndarray, args: list, errs: list) -> np.ndarray:
        with np.errstate(all="ignore"):
            if node.op == "sample":
                return sample_error((textures or {})[node.value], args[0], errs[0], v)
            out = _rule(node, v, args, errs, vertex_errors)
        # no bound where it is undefined (a bound times an exact 0 is handled by _mul)
        return np.nan_to_num(out, nan=np.inf, posinf=np.inf)

    return rule


# Sub-texel bits of a bilinear weight: Vulkan's minimum subTexelPrecisionBits (4; llvmpipe has
# 8), and the filtered value's rounding to the 8-bit format (llvmpipe rounds RGBA8 results).
SUBTEXEL_BITS = 4
FILTERED_ROUNDING = 2.0**-8


def sample_error(texture, uv: np.ndarray, e_uv: np.ndarray, v: np.ndarray) -> np.ndarray:
    """How far a GPU's sample of `texture` (level 0) may be from the exact one, per component:
    the coordinate's error in texels (its own, and float32's rounding of uv * size) times the
    largest neighbour step, plus the weights' quantisation (linear), or the whole step where
    the coordinate may cross a texel edge (nearest)."""
    from swaygen.ir.sampling import texel_step

    w, h = texture.size
    step = texel_step(texture)
    size = np.array([w, h], dtype=np.float64)
    coord = uv * size
    e_coord = e_uv * size + _ulps(2.0, np.abs(coord) + 1.0)
    if texture.filter == "nearest":
        near = np.abs(coord - np.round(coord)) <= e_coord
        out = np.where(near.any(axis=1), step, 0.0)
    else:
        out = step * (e_coord.sum(axis=1) + 2 * 2.0**-SUBTEXEL_BITS) + FILTERED_ROUNDING
    # a sample mixes texels with weights that sum to 1, so it is never further from the exact
    # one than the texels' spread: the bound where the coordinate is off by many texels (a
    # field read at a far origin, a noise scrolled at a large time)
    spread = float(texture.texels.max() - texture.texels.min())
    out = np.minimum(out, spread + FILTERED_ROUNDING)
    return np.repeat(out[:, None], v.shape[1], axis=1)


# the functions whose value is >= 0 for any argument (exactly and in float32)
_NONNEGATIVE = ("sqrt", "length", "abs", "exp", "exp2")


@functools.lru_cache(maxsize=4096)  # by identity: a node's bound is static, asked per case
def lower_bound(node: Node) -> float:
    """A value that every component of `node` is at least, both exactly and as a GPU computes
    it in float32 from any inputs (round-to-nearest is monotone, so the rules below hold for
    the rounded operations too), or -inf: constants, squares (x * x, dot(x, x)), the
    nonnegative functions, sums and products of bounded terms, max / min / clamp."""
    lows: dict[int, float] = {}
    for n in walk(node):  # children first, without recursion (a divisor may be deep)
        lows[id(n)] = _lower(n, [lows[id(a)] for a in n.args])
    return lows[id(node)]


def _lower(node: Node, low: list[float]) -> float:
    """lower_bound of `node` from its arguments' (`low`)."""
    out = -np.inf
    if node.op == "const":
        out = float(np.min(node.value))
    elif node.op == "binop" and node.value == "+":
        out = low[0] + low[1]
    elif node.op == "binop" and node.value == "*":
        if node.args[0] is node.args[1]:
            out = 0.0
        elif low[0] >= 0 and low[1] >= 0:
            out = low[0] * low[1]
    elif node.op == "binop" and node.value == "/":
        # a nonnegative over a positive is nonnegative (rounding keeps the sign; bend_blade's
        # z = |side| / (1.5225 l), whose z^4 keeps sqrt(sqrt(1 + z^4)) >= 1 as a divisor)
        if low[0] >= 0 and low[1] > 0:
            out = 0.0
    elif node.op == "call":
        name = node.value
        if (name == "dot" and node.args[0] is node.args[1]) or name in _NONNEGATIVE:
            out = 0.0
            if name == "sqrt" and low[0] > 0:
                out = float(np.sqrt(low[0]))
        elif name == "max":
            out = max(low)
        elif name == "min":
            out = min(low)
        elif name == "clamp":
            out = max(low[0], low[1])
        elif name == "saturate":
            out = max(low[0], 0.0)
    # a positive bound shrunk by a few float32 roundings of the constants it adds up
    return out * (1 - 2.0**-20) if out > 0 else out


def _rule(node: Node, v, args, errs, vertex_errors) -> np.ndarray:
    op = node.op
    if op in ("const", "uniform", "index"):
        return representation_error(v)
    if op == "vertex":
        if node.value in vertex_errors:
            return np.asarray(vertex_errors[node.value]).reshape(v.shape)
        return representation_error(v)
    if op == "loopvar":
        return np.zeros_like(v, dtype=np.float64)
    if op == "sum":  # recursive summation of the loop's terms: gamma_n sum |term|
        total_abs = sum(np.abs(t) for t in args)
        return sum(errs) + gamma(len(args)) * total_abs
    if op == "neg":
        return errs[0]
    if op == "swizzle":
        return errs[0][:, ["xyzw".index(c) for c in node.value]]
    if op == "vec":
        return np.concatenate(errs, axis=1)
    if op == "splat":
        return np.repeat(errs[0], node.type.size, axis=1)
    if op == "binop":
        (a, b), (ea, eb) = args, errs
        if node.value in "+-":
            return ea + eb + U * np.abs(v)
        if node.value == "*":
            return _mul(np.abs(a), eb) + _mul(np.abs(b), ea) + _mul(ea, eb) + U * np.abs(v)
        # a/b - (a + da)/(b + db) = (da - v db) / (b + db); |b + db| is at least |b| - eb,
        # and at least the least value the divisor's expression can take (1 / sqrt(1 + r^2):
        # the GPU's divisor is >= 1 however far off r is)
        least = np.maximum(np.abs(b) - eb, lower_bound(node.args[1]))
        with np.errstate(divide="ignore", invalid="ignore"):
            moved = (ea + np.abs(v) * eb) / least
        moved = np.where(least > 0, moved, np.inf)
        return moved + _ulps(DIVIDE_ULPS, np.abs(v) + moved)
    if op == "matvec":  # row r: a 4-term dot of the matrix's row with the vector, gamma_4
        (m, x), (em, ex) = args, errs
        n = len(x)
        m, em = m.reshape(n, 4, 4), em.reshape(n, 4, 4)  # (vertex, column, row)
        moved = np.einsum("ncr,nc->nr", np.abs(m), ex) + np.einsum("ncr,nc->nr", em, np.abs(x) + ex)
        # the rounding of the product the GPU computes, of the inputs as it holds them
        return moved + gamma(4) * np.einsum("ncr,nc->nr", np.abs(m) + em, np.abs(x) + ex)
    if op == "compare":  # 1 where the comparison may come out the other way
        (a, b), (ea, eb) = args, errs
        return (np.abs(a - b) <= ea + eb).astype(np.float64)
    if op == "select":
        (_c, x, y), (ec, ex, ey) = args, errs
        chosen = np.where(_c > 0.5, ex, ey)
        return np.where(ec > 0, np.abs(x - y) + np.maximum(ex, ey), chosen)
    if op == "call":
        return _call(node.value, v, args, errs)
    raise AssertionError(f"no error rule for {op}")


def _mul(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """x y, with 0 where either is exactly 0 (an unbounded error times an exact 0 is 0)."""
    return np.where((x == 0) | (y == 0), 0.0, x * y)


def _jump(fn, x: np.ndarray, e: np.ndarray) -> np.ndarray:
    """How far a nondecreasing step function moves over [x - e, x + e]."""
    return fn(x + e) - fn(x - e)


def _call(name: str, v, args, errs) -> np.ndarray:
    a = args[0]
    ea = errs[0]
    if name in ("sin", "cos"):  # Lipschitz 1, never more than 2 apart
        return np.minimum(ea, 2.0) + np.minimum(_binned(SIN_COS_ABS, np.abs(a) + ea), 2.0)
    if name == "exp":
        with np.errstate(over="ignore"):
            moved = np.abs(v) * np.expm1(ea)
        exponent = (a + np.sign(a) * ea) * np.log2(np.e)
        rounding = _ulps(1.0, np.abs(v) + moved) * _binned(EXP_ULPS, exponent)
        return moved + np.where(exponent < -126, EXP_UNDERFLOW_ABS, rounding)
    if name == "pow":  # monotone in each argument for x >= 0: the box's corners bound it
        y, ey = args[1], errs[1]
        lo_x, hi_x = np.maximum(a - ea, 0.0), a + ea
        with np.errstate(all="ignore"):
            corners = [np.power(x, w) for x in (lo_x, hi_x) for w in (y - ey, y + ey)]
            moved = np.max([np.abs(c - v) for c in corners], axis=0)
            exponent = np.abs(y) * np.abs(np.log2(np.maximum(a, 1e-38))) + 1.0
        return np.nan_to_num(moved, nan=np.inf) + _ulps(1.0, np.abs(v) + moved) * _binned(
            POW_ULPS, exponent
        )
    if name == "sqrt":  # |sqrt(x + e) - sqrt(x)| <= min(sqrt(e), e / sqrt(x))
        with np.errstate(divide="ignore", invalid="ignore"):
            moved = np.minimum(np.sqrt(ea), np.where(a > 0, ea / np.sqrt(np.abs(a)), np.inf))
        return moved + _ulps(SQRT_ULPS, np.abs(v) + moved)
    if name == "abs":
        return ea
    if name == "sign":
        return np.where(np.abs(a) <= ea, 2.0, 0.0)
    if name == "floor":
        return _jump(np.floor, a, ea) + FLOOR_ABS
    if name == "fract":  # x - floor(x): the argument's error, and floor's jump; both the
        # exact and the GPU's fract lie in [0, 1], so never more than 1 apart
        return np.minimum(ea + _jump(np.floor, a, ea) + FRACT_ABS, 1.0)
    # min, max, clamp and saturate are nondecreasing in every argument: the results at the
    # two extreme corners of the arguments' error box bound them (so an unbounded argument
    # error stays bounded where the clamp holds: saturate moves by at most 1)
    if name in ("saturate", "min", "max", "clamp"):
        fn = {"saturate": lambda x: np.clip(x, 0.0, 1.0), "min": np.minimum, "max": np.maximum}
        fn = fn.get(name, lambda x, lo, hi: np.minimum(np.maximum(x, lo), hi))
        hi = fn(*(x + e for x, e in zip(args, errs, strict=True)))
        lo = fn(*(x - e for x, e in zip(args, errs, strict=True)))
        return np.maximum(np.abs(hi - v), np.abs(v - lo))
    if name == "step":  # step(edge, x): 1 where x may fall on the other side of the edge
        x, ex = args[1], errs[1]
        return np.where(np.abs(x - a) <= ex + ea, 1.0, 0.0)
    if name == "mix":  # a (1 - t) + b t, or a + t (b - a): gamma_4 covers either form
        b, t = args[1], args[2]
        eb, et = errs[1], errs[2]
        moved = ea * np.abs(1 - t) + eb * np.abs(t) + (np.abs(b - a) + ea + eb) * et
        return moved + gamma(4) * (np.abs(a) + np.abs(b)) * (1 + np.abs(t))
    if name == "smoothstep":
        # nondecreasing in x and nonincreasing in both edges (e0 < e1): the box's two extreme
        # corners bound it; rounding: the quotient (gamma_3 of t <= 1) through the cubic's
        # slope <= 1.5, and the cubic's five operations on values <= 3 (3 gamma_5)
        from swaygen.ir.builtins import BUILTINS

        fn = BUILTINS["smoothstep"].np_fn
        e1, x = args[1], args[2]
        ee1, ex = errs[1], errs[2]
        with np.errstate(all="ignore"):
            hi = fn(a - ea, e1 - ee1, x + ex)
            lo = fn(a + ea, e1 + ee1, x - ex)
        moved = np.nan_to_num(np.maximum(np.abs(hi - v), np.abs(v - lo)), nan=1.0)
        return np.minimum(moved, 1.0) + 1.5 * gamma(3) + 3 * gamma(5)
    if name == "length":
        moved = np.linalg.norm(ea, axis=1, keepdims=True)
        return moved + _ulps(LENGTH_ULPS, np.abs(v) + moved)
    if name == "distance":
        b, eb = args[1], errs[1]
        diff_err = ea + eb + U * (np.abs(a) + np.abs(b))  # the subtraction's rounding too
        moved = np.linalg.norm(diff_err, axis=1, keepdims=True)
        return moved + _ulps(LENGTH_ULPS, np.abs(v) + moved)
    if name == "dot":
        b, eb = args[1], errs[1]
        moved = (np.abs(a) * eb + np.abs(b) * ea + ea * eb).sum(axis=1, keepdims=True)
        return moved + gamma(a.shape[1]) * (np.abs(a * b)).sum(axis=1, keepdims=True)
    if name == "normalize":  # |n(v + d) - n(v)| <= 2 |d| / |v|, and at most 2
        norm = np.linalg.norm(a, axis=1, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            moved = np.minimum(2 * np.linalg.norm(ea, axis=1, keepdims=True) / norm, 2.0)
        moved = np.nan_to_num(moved, nan=2.0)
        return np.repeat(moved, a.shape[1], axis=1) + NORMALIZE_ABS
    if name == "cross":
        b, eb = args[1], errs[1]
        out = np.zeros_like(v)
        for i in range(3):
            j, k = (i + 1) % 3, (i + 2) % 3
            terms = (
                np.abs(a[:, j]) * eb[:, k]
                + np.abs(b[:, k]) * ea[:, j]
                + ea[:, j] * eb[:, k]
                + np.abs(a[:, k]) * eb[:, j]
                + np.abs(b[:, j]) * ea[:, k]
                + ea[:, k] * eb[:, j]
            )
            out[:, i] = terms + gamma(2) * (np.abs(a[:, j] * b[:, k]) + np.abs(a[:, k] * b[:, j]))
        return out
    raise AssertionError(f"no error rule for builtin {name}")
