"""Where 32-bit floats change what an effect declares: the warnings for values a GPU does not
hold as written (issue 28, "numerics with no warning").

The range analysis (ranges.py) works in real numbers; a GPU computes in 32-bit floats, whose
smallest normal value is 2^-126 (1.2e-38). Below it a value is subnormal (GPUs may flush it
to 0, and many do: Mesa's llvmpipe, most mobile GPUs), and below 2^-150 it is 0 outright. So
`max(r, 1e-40)` guards nothing, `normalize(vec3(0, max(r, 1e-20), 0))` squares 1e-20 into
1e-40 (0 when flushed: NaN), and `param k: float = 1e-50` is 0. The fragment uniforms `tint`
and `alpha_cutoff` are `mediump` in GLSL ES 1.00, whose range is guaranteed only to 2^14.
"""

from __future__ import annotations

import math
import struct

from swaygen.diagnostics import Diagnostic
from swaygen.ir.effect import Uniform

FLT_MIN_NORMAL = 2.0**-126  # 1.1754943508222875e-38: the smallest normal 32-bit float
# GLSL ES 1.00 (section 4.5.2): mediump floats are guaranteed the range (-2^14, 2^14) only
MEDIUMP_MAX = 2.0**14
MEDIUMP_UNIFORMS = ("tint", "alpha_cutoff")  # the fragment stage's, mediump in GLSL ES 1.00

Interval = tuple[float, float]


def f32(x: float) -> float:
    """`x` rounded to a 32-bit float (±inf past its range)."""
    try:
        return struct.unpack("f", struct.pack("f", x))[0]
    except OverflowError:
        return math.copysign(math.inf, x)


def too_small(x: float) -> str | None:
    """What a 32-bit float makes of a nonzero `x` below the smallest normal one ("0" or "a
    subnormal number"), or None when it holds `x` as a normal number (or `x` is 0)."""
    if x == 0 or not abs(x) < FLT_MIN_NORMAL:
        return None
    return "0" if f32(x) == 0 else "a subnormal number"


SMALL_HINT = (
    "32-bit floats have no normal value below 1.2e-38, and GPUs may flush smaller ones to 0; "
    "use a larger value (1e-6 is a safe guard)"
)


def can_be_tiny(iv: Interval) -> bool:
    """Whether an interval that excludes 0 comes closer to 0 than the smallest normal float."""
    lo, hi = iv
    return (0 < lo < FLT_MIN_NORMAL) or (-FLT_MIN_NORMAL < hi < 0)


def flush(iv: Interval) -> Interval:
    """An interval as a GPU that flushes subnormals may hold it: a positive lower bound (or a
    negative upper one) below the smallest normal float becomes 0."""
    lo, hi = iv
    if 0 < lo < FLT_MIN_NORMAL:
        lo = 0.0
    if -FLT_MIN_NORMAL < hi < 0:
        hi = 0.0
    return (lo, hi)


def equal_in_f32(a: float, b: float) -> bool:
    """Whether edge `a` is not below edge `b` once both are 32-bit floats."""
    return f32(a) >= f32(b)


def uniform_warnings(uniforms: list[Uniform]) -> list[Diagnostic]:
    """A parameter's default or range bound that a 32-bit float holds as another value (0 or
    subnormal), and a `tint` or `alpha_cutoff` past GLSL ES 1.00's mediump range."""
    out: list[Diagnostic] = []
    for u in uniforms:
        if u.kind != "param" or u.span is None:
            continue
        values = u.default if isinstance(u.default, tuple) else (u.default,)
        named = [("its default", v) for v in values if isinstance(v, (int, float))]
        if u.range is not None:
            named += [
                ("its range's lower bound", u.range[0]),
                ("its range's upper bound", u.range[1]),
            ]
        for what, value in named:
            lost = too_small(float(value))
            if lost is not None:
                out.append(
                    Diagnostic(
                        f"`{u.name}`: {what} {value:g} is {lost} as a 32-bit float",
                        u.span,
                        SMALL_HINT,
                        severity="warning",
                    )
                )
                break
        if u.name in MEDIUMP_UNIFORMS:
            big = max((abs(float(v)) for _w, v in named), default=0.0)
            if big > MEDIUMP_MAX:
                out.append(
                    Diagnostic(
                        f"`{u.name}` can be {big:g}: past the range of GLSL ES 1.00's mediump "
                        f"floats (guaranteed to {MEDIUMP_MAX:g})",
                        u.span,
                        f"the GLSL ES 1.00 fragment shader declares `{u.name}` mediump (fp16 on "
                        "mobile GPUs: at most 65504, and only 2^14 guaranteed): keep it within "
                        "[-16384, 16384]",
                        severity="warning",
                    )
                )
    return out
