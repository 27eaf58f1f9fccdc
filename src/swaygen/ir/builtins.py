"""Builtin functions of the effect language: signatures, constant folding and NumPy semantics.

Every builtin is generic over a float type T (float or vecN). Arguments given as a scalar where
T is a vector are broadcast by the checker with an explicit `splat` node, so that every target
receives arguments of one type (WGSL and HLSL are stricter than GLSL here).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from swaygen.ir.types import VEC3, Type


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


def _componentwise(np_fn: Callable) -> Callable[[Type, list], float | tuple[float, ...]]:
    """Constant folding via the NumPy definition, in float64."""

    def fold(ty: Type, vals: list):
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
    fold = _reducing(np_fn) if returns == "float" else _componentwise(np_fn)
    return Builtin(name, arity, returns, vector_only, np_fn, fold, fixed)


BUILTINS: dict[str, Builtin] = {
    b.name: b
    for b in [
        _b("sin", 1, np.sin),
        _b("cos", 1, np.cos),
        _b("fract", 1, lambda x: x - np.floor(x)),
        _b("floor", 1, np.floor),
        _b("exp", 1, np.exp),
        _b("sqrt", 1, np.sqrt),
        _b("abs", 1, np.abs),
        _b("sign", 1, np.sign),
        _b("saturate", 1, _sat),
        _b("pow", 2, np.power),
        _b("min", 2, np.minimum),
        _b("max", 2, np.maximum),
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
