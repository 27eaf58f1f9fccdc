"""The IR's value types (kept apart from the nodes, so builtins can use them without a cycle)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Type:
    name: str  # 'float', 'vec2', 'vec3', 'vec4', 'int'
    size: int

    def __str__(self) -> str:
        return self.name


FLOAT = Type("float", 1)
VEC2 = Type("vec2", 2)
VEC3 = Type("vec3", 3)
VEC4 = Type("vec4", 4)
INT = Type("int", 1)
# A comparison's result: only `select(condition, a, b)` takes it.
BOOL = Type("bool", 1)
# 4x4 matrix, column-major as in GLSL (component c * 4 + r is row r of column c): the model
# matrix. The displacement only reads `model` and multiplies a vec4 by it (op `matvec`).
MAT4 = Type("mat4", 16)
# Interface-only type: the displacement IR never computes with it.
TEXTURE = Type("texture2d", 0)
TYPES = {t.name: t for t in (FLOAT, VEC2, VEC3, VEC4)}


def vec(n: int) -> Type:
    return (FLOAT, VEC2, VEC3, VEC4)[n - 1]
