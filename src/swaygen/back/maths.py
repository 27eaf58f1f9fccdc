"""Shader maths that every target's skeleton needs beside the displacement: the vertex values
`object_origin` and `world_normal` (from the model matrix) and the finite-difference normal of
`normals finite_difference`. Each is defined once here and printed by the target's `Dialect`
(its type names, matrix products, conditionals and local declarations); the templates only
place the lines (`maths` in their context).

The model matrix is `sway_model` (column vectors: `M v`; HLSL's `mul(M, v)`), whose `[i]` are
its columns in GLSL and WGSL and its rows in HLSL (`Dialect.matrix_vectors`). The normal's
lines are the body of a function of `sway_world, sway_position, sway_normal, ...,
sway_model, sway_offset` that the template declares (its signature differs per engine).
"""

from __future__ import annotations

from swaygen.back.printer import PREC_ATOM, Dialect
from swaygen.ir.types import FLOAT, VEC3, VEC4

# The least length `world_normal` divides by: a zero mesh normal gives a zero vector, not the
# NaN of normalize (a normal 32-bit float, far below any real normal's length).
WORLD_NORMAL_FLOOR = "1e-15"


MODEL = "sway_model"


class SharedMaths:
    """The shared functions, printed in one dialect."""

    def __init__(self, dialect: Dialect) -> None:
        self.d = dialect

    # ---- helpers ----
    def _vec3(self, x: str, y: str, z: str) -> str:
        return self.d.construct(VEC3, [x, y, z])

    def _transform(self, vector: str) -> str:
        """The xyz of `sway_model` times the direction `vector` (a vec3, w = 0)."""
        text, prec = self.d.matvec(MODEL, self.d.construct(VEC4, [vector, "0.0"]))
        return (text if prec >= PREC_ATOM else f"({text})") + ".xyz"

    def _row(self, i: int) -> str:
        return f"{MODEL}[{i}].xyz"

    # ---- vertex values ----
    def object_origin(self) -> list[str]:
        """`sway_object_origin`: the pivot, the model matrix's translation."""
        origin = self.d.translation(MODEL)
        return [self.d.declare_local(VEC3, "sway_object_origin", origin) + _PIVOT]

    def world_normal(self) -> list[str]:
        """`sway_world_normal`: the mesh normal in world space. The inverse transpose of the
        model's upper 3x3 is its cofactor matrix over its determinant; the cofactor matrix's
        vectors are the crosses of the model's, in the same (column or row) order, and the
        determinant's sign is kept (a mirroring model still gives an outward normal). A zero
        mesh normal (a degenerate vertex) gives a zero vector, not normalize's NaN: the length
        is bounded below by WORLD_NORMAL_FLOOR, as the reference (execute/gpu.py) is."""
        d, c = self.d, self._row
        vectors = d.matrix_vectors
        cofactor = d.construct_name(
            "mat3",
            [
                f"cross({c(1)}, {c(2)})",
                f"cross({c(2)}, {c(0)})",
                f"cross({c(0)}, {c(1)})",
            ],
        )
        product, _ = d.matvec(cofactor, "sway_normal")
        determinant = f"dot({c(0)}, cross({c(1)}, {c(2)}))"
        sign = d.select(f"{determinant} < 0.0", "-1.0", "1.0")
        raw = "sway_world_normal_raw"
        value = f"{raw} / max(length({raw}), {WORLD_NORMAL_FLOOR}) * {sign}"
        return [
            "// The mesh normal in world space: the model's inverse transpose is its cofactor matrix",
            f"// ({vectors}: crosses of the {vectors}) over its determinant, whose sign is kept;",
            "// a zero mesh normal gives a zero vector (normalize would give NaN).",
            d.declare_local(VEC3, raw, product),
            d.declare_local(VEC3, "sway_world_normal", value),
        ]

    # ---- `normals finite_difference` ----
    def displaced_normal(self, epsilon: str, fn: str, tail: str) -> list[str]:
        """The body of the displaced surface's normal: the displacement again (`fn`, called
        with `(world, position, ` + `tail` + `)`) at two points `epsilon` object-space units
        away along tangents perpendicular to the mesh normal; the sign of the model's
        determinant keeps it outward under a mirroring model."""
        d = self.d
        up, side = self._vec3("0.0", "1.0", "0.0"), self._vec3("1.0", "0.0", "0.0")
        local = d.declare_local

        def again(world: str, position: str) -> str:
            return f"{fn}({world}, {position}, {tail})"

        return [
            local(VEC3, "n", d.ternary("length(sway_normal) > 1e-6", "normalize(sway_normal)", up)),
            local(VEC3, "helper", d.ternary("abs(n.y) < 0.9", up, side)),
            local(VEC3, "t", f"normalize(cross(helper, n)) * {epsilon}"),
            local(VEC3, "b", "cross(n, t)"),
            local(VEC3, "wt", self._transform("t")),
            local(VEC3, "wb", self._transform("b")),
            local(
                VEC3, "dt", f"wt + {again('sway_world + wt', 'sway_position + t')} - sway_offset"
            ),
            local(
                VEC3, "db", f"wb + {again('sway_world + wb', 'sway_position + b')} - sway_offset"
            ),
            # cross(M t, M b) = det(M) M^-T n (b = n x t): the sign of det(M) turns it outward
            # (det(M) = det(M^T): the model's rows or columns give the same sign)
            "// cross(M t, M b) = det(M) M^-T n: under a mirroring model (det(M) < 0) it turns.",
            local(
                FLOAT,
                "handed",
                d.ternary(
                    f"dot({self._row(0)}, cross({self._row(1)}, {self._row(2)})) < 0.0",
                    "-1.0",
                    "1.0",
                ),
            ),
            "return normalize(cross(dt, db)) * handed;",
        ]


_PIVOT = " // the pivot: the model's translation"
