"""Builtin functions of the effect language: signatures, constant folding and NumPy semantics.

Every builtin is generic over a float type T (float or vecN). Arguments given as a scalar where
T is a vector are broadcast by the checker with an explicit `splat` node, so that every target
receives arguments of one type (WGSL and HLSL are stricter than GLSL here).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from swaygen.ir.types import VEC3, Type


class _NumPy:
    """numpy, imported on first use (~85 ms): a build folds few builtin calls of constants,
    often none; the evaluator, verify and the preview use it at once."""

    def __getattr__(self, name: str) -> Any:
        import numpy

        globals()["np"] = numpy  # from now on the module itself
        return getattr(numpy, name)


np: Any = _NumPy()


def _np(name: str) -> Callable:
    """The NumPy function `name`, looked up when first called."""

    def call(*args):
        return getattr(np, name)(*args)

    call.__name__ = name
    return call


@dataclass(frozen=True)
class Builtin:
    name: str
    arity: int
    returns: str  # 'T' (the generic type) or 'float'
    vector_only: bool  # T must be a vector (normalize, dot, cross)
    np_fn: Callable  # NumPy implementation over arrays shaped (..., n)
    fold: Callable[[Type, list], float | tuple[float, ...]] | None = None
    fixed: Type | None = None  # T is fixed (cross: vec3)


def _sat(x):
    return np.clip(x, 0.0, 1.0)


def _smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _length(x):
    return np.sqrt(np.sum(x * x, axis=-1, keepdims=True))


def _floor(x: float) -> float:
    return float(math.floor(x))


def _fract(x: float) -> float:
    return x - float(math.floor(x))


# Folds that Python's float64 arithmetic does exactly as NumPy's (correctly rounded, or exact),
# so a build that only folds these need not import NumPy: for finite, non-zero arguments (NumPy
# keeps the sign of -0.0, and infinities and NaN go through it too).
_EXACT = {"floor": _floor, "fract": _fract, "abs": abs, "sqrt": math.sqrt}


def _componentwise(
    np_fn: Callable, name: str = ""
) -> Callable[[Type, list], float | tuple[float, ...]]:
    """Constant folding via the NumPy definition, in float64."""
    exact = _EXACT.get(name)

    def fold(ty: Type, vals: list):
        if exact is not None:
            (v,) = vals
            parts = v if isinstance(v, tuple) else (v,) * ty.size
            if all(isinstance(x, float) and math.isfinite(x) and x != 0 for x in parts):
                if name != "sqrt" or all(x > 0 for x in parts):
                    res = tuple(float(exact(x)) for x in parts)
                    return res[0] if len(res) == 1 else res
        arrs = [np.broadcast_to(np.asarray(v, dtype=np.float64), (ty.size,)) for v in vals]
        with np.errstate(all="ignore"):
            out = np.asarray(np_fn(*arrs), dtype=np.float64).reshape(-1)
        res = tuple(float(x) for x in out)
        return res[0] if len(res) == 1 else res

    return fold


def _reducing(np_fn: Callable) -> Callable[[Type, list], float]:
    """Constant folding of a builtin that reduces vectors to a float (length, distance, dot)."""

    def fold(ty: Type, vals: list) -> float:
        arrs = [np.asarray(v, dtype=np.float64).reshape(1, -1) for v in vals]
        return float(np.asarray(np_fn(*arrs)).reshape(-1)[0])

    return fold


def _b(name, arity, np_fn, returns="T", vector_only=False, fixed=None):
    fold = _reducing(np_fn) if returns == "float" else _componentwise(np_fn, name)
    return Builtin(name, arity, returns, vector_only, np_fn, fold, fixed)


BUILTINS: dict[str, Builtin] = {
    b.name: b
    for b in [
        _b("sin", 1, _np("sin")),
        _b("cos", 1, _np("cos")),
        _b("fract", 1, lambda x: x - np.floor(x)),
        _b("floor", 1, _np("floor")),
        _b("exp", 1, _np("exp")),
        _b("sqrt", 1, _np("sqrt")),
        _b("abs", 1, _np("abs")),
        _b("sign", 1, _np("sign")),
        _b("saturate", 1, _sat),
        _b("pow", 2, _np("power")),
        _b("min", 2, _np("minimum")),
        _b("max", 2, _np("maximum")),
        _b("step", 2, lambda e, x: np.where(x < e, 0.0, 1.0)),
        _b("clamp", 3, lambda x, lo, hi: np.minimum(np.maximum(x, lo), hi)),
        _b("mix", 3, lambda a, b, t: a * (1.0 - t) + b * t),
        _b("smoothstep", 3, _smoothstep),
        _b("length", 1, _length, returns="float"),
        _b("distance", 2, lambda a, b: _length(a - b), returns="float"),
        _b(
            "dot",
            2,
            lambda a, b: np.sum(a * b, axis=-1, keepdims=True),
            returns="float",
            vector_only=True,
        ),
        _b("normalize", 1, lambda x: x / _length(x), vector_only=True),
        _b("cross", 2, lambda a, b: np.cross(a, b), fixed=VEC3),
    ]
}
