"""Range analysis of the displacement: interval arithmetic over the IR, per component.

Every value the vertex stage computes gets a closed interval per component, seeded by the
declared parameter ranges (`param k: float = 1 in [0.5, 2]`), the documented ranges of the
standard input semantics and vertex values (`INPUT_RANGES`, `VERTEX_RANGES` in uniforms.py),
and the loop sizes of the variant axes. Where an operation is undefined somewhere in its
argument ranges, one warning says where (the operator's or call's span), with the range and a
hint:

- division by a value whose range contains 0;
- `normalize` of a vector that can be zero;
- `smoothstep` whose edges can be equal (GLSL and WGSL leave edge0 >= edge1 undefined);
- `sqrt` of a value that can be negative, `pow` of a negative base (or of 0 with an exponent
  that can be <= 0);
- any value that can leave the 32-bit float range (an `exp` that overflows, ...);
- where 32-bit floats change it (float32.py): a constant below the smallest normal float (0 or
  subnormal on the GPU), a divisor or a vector's squared length that can underflow there (a
  guard `max(r, 1e-40)`, `normalize(vec3(r, 0, 0))` for a tiny r), `clamp` whose bounds can
  cross, and `smoothstep` edges that are equal once rounded to 32 bits.

A value downstream of a reported hazard is not reported again (one cause, one warning). The
analysis is sound for the ranges it is given and exact where it matters in practice:
`max(x, 1e-4)` and `length(v) + eps` are provably positive, `x * x` and `dot(v, v)` are
non-negative, clamp/saturate/smoothstep/sin/cos/fract bound their results.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from swaygen.diagnostics import Diagnostic, Span
from swaygen.ir.effect import Uniform
from swaygen.ir.float32 import SMALL_HINT, can_be_tiny, equal_in_f32, flush, too_small
from swaygen.ir.nodes import Node, walk
from swaygen.ir.textures import texture_range
from swaygen.ir.uniforms import ASSUMED_RANGE, INPUT_RANGES, VERTEX_RANGES

FLT_MAX = 3.4028234663852886e38  # the largest finite 32-bit float
INF = math.inf

Interval = tuple[float, float]
Value = tuple[Interval, ...]  # one interval per component


def analyze(
    displacement: Node,
    uniforms: list[Uniform],
    axes: dict[str, list[int]],
    inlined_at: dict[int, tuple[str, Span]] | None = None,
) -> list[Diagnostic]:
    """Warnings (severity `warning`) for the numeric hazards of one effect's displacement.
    `inlined_at` maps a node of an inlined term body to (term name, call span), so a warning
    inside a library term also says which call brought it in."""
    return _Analysis(uniforms, axes, inlined_at or {}).run(displacement)


def value_range(node: Node, uniforms: list[Uniform], axes: dict[str, list[int]]) -> Value | None:
    """The interval of each component of `node` (None for integer nodes): for tests and tools."""
    a = _Analysis(uniforms, axes, {})
    for n in walk(node):
        a.visit(n)
    return a.values[id(node)]


# ---- interval arithmetic on one component ----
def _clean(lo: float, hi: float) -> Interval:
    if math.isnan(lo) or math.isnan(hi):
        return (-INF, INF)
    return (lo, hi)


def _add(a: Interval, b: Interval) -> Interval:
    return _clean(a[0] + b[0], a[1] + b[1])


def _neg(a: Interval) -> Interval:
    return (-a[1], -a[0])


def _sub(a: Interval, b: Interval) -> Interval:
    return _add(a, _neg(b))


def _times(x: float, y: float) -> float:
    return 0.0 if x == 0 or y == 0 else x * y  # 0 * inf is 0 here: a bound, not a value


def _mul(a: Interval, b: Interval) -> Interval:
    p = [_times(x, y) for x in a for y in b]
    return flush(_clean(min(p), max(p)))  # a product below 1.2e-38 can be 0 on the GPU


def _square(a: Interval) -> Interval:
    lo, hi = a
    if lo >= 0:
        return flush((lo * lo, hi * hi))
    if hi <= 0:
        return flush((hi * hi, lo * lo))
    return (0.0, max(lo * lo, hi * hi))


def _has_zero(a: Interval) -> bool:
    return a[0] <= 0 <= a[1]


def _recip(a: Interval) -> Interval:
    """1/a for an interval that excludes 0."""
    return (1 / a[1], 1 / a[0])


def _hull(*ivs: Interval) -> Interval:
    return (min(i[0] for i in ivs), max(i[1] for i in ivs))


def _min(a: Interval, b: Interval) -> Interval:
    return (min(a[0], b[0]), min(a[1], b[1]))


def _max(a: Interval, b: Interval) -> Interval:
    return (max(a[0], b[0]), max(a[1], b[1]))


def _clamp01(a: Interval) -> Interval:
    return (min(max(a[0], 0.0), 1.0), min(max(a[1], 0.0), 1.0))


def _sin(a: Interval) -> Interval:
    lo, hi = a
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo >= 2 * math.pi:
        return (-1.0, 1.0)
    vals = [math.sin(lo), math.sin(hi)]
    # the extrema pi/2 + k pi that lie inside
    k = math.ceil((lo - math.pi / 2) / math.pi)
    while math.pi / 2 + k * math.pi <= hi:
        vals.append(1.0 if k % 2 == 0 else -1.0)
        k += 1
    return (max(-1.0, min(vals)), min(1.0, max(vals)))


def _exp(x: float) -> float:
    try:
        return math.exp(x)
    except OverflowError:
        return INF


def _monotone(fn: Callable[[float], float]) -> Callable[[Interval], Interval]:
    return lambda a: _clean(fn(a[0]), fn(a[1]))


def _fract(a: Interval) -> Interval:
    lo, hi = a
    if math.isfinite(lo) and math.isfinite(hi) and math.floor(lo) == math.floor(hi):
        f = math.floor(lo)
        return (lo - f, hi - f)
    return (0.0, 1.0)


def _abs(a: Interval) -> Interval:
    lo, hi = a
    if lo >= 0:
        return a
    if hi <= 0:
        return (-hi, -lo)
    return (0.0, max(-lo, hi))


def _sign(a: Interval) -> Interval:
    s = (math.copysign(1, a[0]) if a[0] else 0.0, math.copysign(1, a[1]) if a[1] else 0.0)
    return (float(s[0]), float(s[1]))


def _step(e: Interval, x: Interval) -> Interval:
    if x[1] < e[0]:
        return (0.0, 0.0)
    if x[0] >= e[1]:
        return (1.0, 1.0)
    return (0.0, 1.0)


def _smooth(t: float) -> float:
    return t * t * (3 - 2 * t)


def _sqrt(a: Interval) -> Interval:
    return (math.sqrt(max(a[0], 0.0)), math.sqrt(max(a[1], 0.0)))


def _pow(x: Interval, y: Interval) -> Interval:
    """x ** y for x >= 0 (the hazard check comes first): monotone in each argument there,
    so the extrema are at the corners (0 ** y is 0 for y > 0)."""
    vals = []
    for b in (max(x[0], 0.0), x[1]):
        for e in y:
            try:
                vals.append(0.0 if b == 0 and e > 0 else math.pow(b, e))
            except (OverflowError, ValueError, ZeroDivisionError):
                vals.append(INF)
    return _clean(min(vals), max(vals))


def fmt(v: Value) -> str:
    """`[lo, hi]` for a scalar, `([..], [..], ...)` for a vector."""
    parts = [f"[{lo:g}, {hi:g}]" for lo, hi in v]
    return parts[0] if len(parts) == 1 else "(" + ", ".join(parts) + ")"


# ---- the analysis ----
class _Analysis:
    def __init__(
        self,
        uniforms: list[Uniform],
        axes: dict[str, list[int]],
        inlined_at: dict[int, tuple[str, Span]],
    ):
        self.uniforms = {u.name: u for u in uniforms}
        self.axes = axes
        self.inlined_at = inlined_at
        self.values: dict[int, Value | None] = {}
        self.tainted: set[int] = set()  # downstream of a reported hazard
        self.warnings: dict[tuple, Diagnostic] = {}

    def run(self, root: Node) -> list[Diagnostic]:
        for node in walk(root):
            self.visit(node)
        return sorted(
            self.warnings.values(),
            key=lambda d: (d.span.path, d.span.line, d.span.column) if d.span else ("", 0, 0),
        )

    # ---- reporting ----
    def warn(self, node: Node, kind: str, message: str, hint: str) -> None:
        self.tainted.add(id(node))
        site = self.inlined_at.get(id(node))
        if site is not None:
            hint = f"in term `{site[0]}`, called at {site[1]}; {hint}"
        key = (node.span, kind)
        if key not in self.warnings:
            self.warnings[key] = Diagnostic(message, node.span, hint, severity="warning")

    # ---- evaluation ----
    def visit(self, node: Node) -> None:
        args = [self.values.get(id(a)) for a in node.args]
        if any(id(a) in self.tainted for a in node.args):
            self.tainted.add(id(node))
        value = self._value(node, args)
        if value is not None and id(node) not in self.tainted:
            if any(abs(b) > FLT_MAX for iv in value for b in iv):
                self.warn(
                    node,
                    "overflow",
                    f"this value can overflow a 32-bit float: it is in {fmt(value)}",
                    "32-bit floats end at 3.4e38 (exp overflows above 88.7): bound the "
                    "arguments, e.g. with clamp or a narrower parameter range",
                )
        self.values[id(node)] = value

    def _value(self, node: Node, args: list[Value | None]) -> Value | None:
        op = node.op
        size = node.type.size
        if node.type.name in ("int", "bool"):  # loop indices, comparisons: not numbers
            return None
        if op == "const":
            v = node.value if isinstance(node.value, tuple) else (node.value,) * size
            lost = next((x for x in v if too_small(float(x))), None)
            if lost is not None:
                self.warn(
                    node,
                    "float32",
                    f"{lost:g} is {too_small(float(lost))} as a 32-bit float",
                    SMALL_HINT,
                )
            return tuple((float(x), float(x)) for x in v)
        if op == "uniform":
            return self._uniform(node.value, size)
        if op == "index":
            return self._uniform(node.args[0].value, size)
        if op == "vertex":
            return (VERTEX_RANGES[node.value],) * size
        if op == "param":  # an unsubstituted term parameter: nothing is known
            return ((-INF, INF),) * size
        if op == "neg":
            return tuple(_neg(a) for a in args[0])
        if op == "swizzle":
            return tuple(args[0]["xyzw".index(c)] for c in node.value)
        if op == "vec":
            return tuple(iv for a in args for iv in a)
        if op == "splat":
            return args[0] * size
        if op == "sum":
            axis, _loop, count = node.value
            counts = [count] if count is not None else self.axes.get(axis, [1])
            return tuple(_hull(*(_mul(iv, (float(c), float(c))) for c in counts)) for iv in args[0])
        if op == "binop":
            return self._binop(node, args, size)
        if op == "matvec":  # row r: sum over columns c of m[c][r] v[c]
            m, v = args
            return tuple(
                _add(
                    _add(_mul(m[r], v[0]), _mul(m[4 + r], v[1])),
                    _add(_mul(m[8 + r], v[2]), _mul(m[12 + r], v[3])),
                )
                for r in range(4)
            )
        if op in ("select", "tier"):  # either branch (or quality tier): their hull
            yes, no = args[-2], args[-1]
            if yes is None or no is None:
                return None
            return tuple(_hull(a, b) for a, b in zip(yes, no, strict=True))
        if op == "call":
            return self._call(node, args, size)
        if op == "sample":  # a unorm texture's [0, 1], or the declared range
            return (texture_range(self.uniforms.get(node.value)),) * size
        return ((-INF, INF),) * size

    def _uniform(self, name: str, size: int) -> Value:
        u = self.uniforms.get(name)
        if u is not None and u.kind == "param" and u.range is not None:
            return (tuple(map(float, u.range)),) * size
        if u is not None and u.kind == "input" and u.semantic in INPUT_RANGES:
            return INPUT_RANGES[u.semantic][:size]
        return (ASSUMED_RANGE,) * size

    def _binop(self, node: Node, args, size: int) -> Value:
        a, b = (_broadcast(x, size) for x in args)
        op = node.value
        if op == "+":
            return tuple(map(_add, a, b))
        if op == "-":
            return tuple(map(_sub, a, b))
        if op == "*":
            if node.args[0] is node.args[1]:
                return tuple(map(_square, a))
            return tuple(map(_mul, a, b))
        # division
        if any(_has_zero(iv) for iv in b) and id(node.args[1]) not in self.tainted:
            self.warn(
                node,
                "division",
                f"division by a value that can be 0: the divisor is in {fmt(args[1])}",
                "guard the divisor, e.g. `x / max(d, 1e-4)` for a d >= 0, or declare a "
                "range that excludes 0",
            )
        elif any(can_be_tiny(iv) for iv in b) and id(node.args[1]) not in self.tainted:
            self.warn(
                node,
                "division",
                f"division by a value that can be 0 in 32-bit floats: the divisor is in "
                f"{fmt(args[1])}, which comes below the smallest normal 32-bit float (1.2e-38)",
                "GPUs may flush it to 0 (inf or NaN): guard with a normal value, e.g. "
                "`x / max(d, 1e-6)`",
            )
        if any(_has_zero(iv) for iv in b):
            return ((-INF, INF),) * size
        return tuple(_mul(x, _recip(y)) for x, y in zip(a, b, strict=True))

    def _call(self, node: Node, args, size: int) -> Value:
        name = node.value
        tainted = any(id(a) in self.tainted for a in node.args)
        one = {
            "sin": _sin,
            "cos": lambda a: _sin(_add(a, (math.pi / 2, math.pi / 2))),
            "fract": _fract,
            "floor": _monotone(lambda x: float(math.floor(x)) if math.isfinite(x) else x),
            "exp": _monotone(_exp),
            "abs": _abs,
            "sign": _sign,
            "saturate": _clamp01,
        }
        if name in one:
            return tuple(one[name](a) for a in args[0])
        if name == "sqrt":
            if any(iv[0] < 0 for iv in args[0]) and not tainted:
                self.warn(
                    node,
                    "sqrt",
                    f"`sqrt` of a value that can be negative: its argument is in {fmt(args[0])}",
                    "use `sqrt(max(x, 0))`, or declare a range that excludes negative values",
                )
            return tuple(_sqrt(a) for a in args[0])
        if name == "pow":
            return self._pow(node, args, tainted)
        if name in ("min", "max"):
            fn = _min if name == "min" else _max
            return tuple(map(fn, args[0], args[1]))
        if name == "clamp":
            if any(lo[1] > hi[0] for lo, hi in zip(args[1], args[2], strict=True)) and not tainted:
                self.warn(
                    node,
                    "clamp",
                    f"`clamp` bounds can cross: its min is in {fmt(args[1])}, its max in "
                    f"{fmt(args[2])}",
                    "clamp(x, lo, hi) is undefined for lo > hi (targets differ): keep lo <= hi, "
                    "or write min(max(x, lo), hi)",
                )
            return tuple(
                _min(_max(x, lo), hi) for x, lo, hi in zip(args[0], args[1], args[2], strict=True)
            )
        if name == "step":
            return tuple(map(_step, args[0], args[1]))
        if name == "mix":
            return tuple(
                _add(_mul(a, _sub((1.0, 1.0), t)), _mul(b, t))
                for a, b, t in zip(args[0], args[1], args[2], strict=True)
            )
        if name == "smoothstep":
            return self._smoothstep(node, args, tainted)
        if name in ("length", "distance"):
            v = args[0] if name == "length" else tuple(map(_sub, args[0], args[1]))
            return (_sqrt(_sum_intervals([_square(c) for c in v])),)
        if name == "dot":
            if node.args[0] is node.args[1]:
                return (_sum_intervals([_square(c) for c in args[0]]),)
            return (_sum_intervals([_mul(x, y) for x, y in zip(args[0], args[1], strict=True)]),)
        if name == "normalize":
            if all(_has_zero(c) for c in args[0]) and not tainted:
                self.warn(
                    node,
                    "normalize",
                    f"`normalize` of a vector that can be zero: its components are in "
                    f"{fmt(args[0])}",
                    "normalize(v) divides by length(v): use `v / max(length(v), 1e-4)`, "
                    "which is 0 for a zero vector",
                )
            elif _sum_intervals([_square(c) for c in args[0]])[0] == 0 and not tainted:
                self.warn(
                    node,
                    "normalize",
                    f"`normalize` of a vector whose squared length can underflow to 0 in 32-bit "
                    f"floats: its components are in {fmt(args[0])}",
                    "a vector shorter than 1.1e-19 squares below the smallest normal 32-bit "
                    "float (NaN where the GPU flushes it): keep it longer, e.g. `max(r, 1e-6)`",
                )
            return tuple((-1.0 if c[0] < 0 else 0.0, 1.0 if c[1] > 0 else 0.0) for c in args[0])
        if name == "cross":
            (ax, ay, az), (bx, by, bz) = args
            return (
                _sub(_mul(ay, bz), _mul(az, by)),
                _sub(_mul(az, bx), _mul(ax, bz)),
                _sub(_mul(ax, by), _mul(ay, bx)),
            )
        return ((-INF, INF),) * size

    def _pow(self, node: Node, args, tainted: bool) -> Value:
        base, expo = args
        if not tainted:
            if any(iv[0] < 0 for iv in base):
                self.warn(
                    node,
                    "pow",
                    f"`pow` of a base that can be negative: the base is in {fmt(base)}",
                    "pow(x, y) is undefined for x < 0: use `pow(max(x, 0), y)` or `pow(abs(x), y)`",
                )
            elif any(b[0] <= 0 and e[0] <= 0 for b, e in zip(base, expo, strict=True)):
                self.warn(
                    node,
                    "pow",
                    f"`pow` of a base that can be 0 with an exponent that can be <= 0: the base "
                    f"is in {fmt(base)}, the exponent in {fmt(expo)}",
                    "pow(0, y) is undefined for y <= 0: use `pow(max(x, 1e-4), y)`",
                )
        return tuple(map(_pow, base, expo))

    def _smoothstep(self, node: Node, args, tainted: bool) -> Value:
        e0, e1, x = args
        if any(equal_in_f32(a[1], b[0]) for a, b in zip(e0, e1, strict=True)):
            if not tainted:
                same = (
                    " (as 32-bit floats)"
                    if any(a[1] < b[0] for a, b in zip(e0, e1, strict=True))
                    else ""
                )
                self.warn(
                    node,
                    "smoothstep",
                    f"`smoothstep` edges can be equal{same}: edge0 is in {fmt(e0)}, edge1 in "
                    f"{fmt(e1)}",
                    "smoothstep is undefined for edge0 >= edge1 (NaN in the IR, a step on Mesa "
                    "and WGSL): keep the edges apart, e.g. "
                    "`smoothstep(0, 1, (r - d) / max(r, 1e-4))` for a falloff of radius r >= 0",
                )
            return ((0.0, 1.0),) * len(x)
        out = []
        for a, b, v in zip(e0, e1, x, strict=True):
            t = _clamp01(_mul(_sub(v, a), _recip(_sub(b, a))))
            out.append((_smooth(t[0]), _smooth(t[1])))
        return tuple(out)


def _broadcast(v: Value, size: int) -> Value:
    return v * size if len(v) == 1 and size > 1 else v


def _sum_intervals(ivs: list[Interval]) -> Interval:
    total = (0.0, 0.0)
    for iv in ivs:
        total = _add(total, iv)
    return total
