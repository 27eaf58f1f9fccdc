"""The distance fade of the motion: an input declared `@motion_fade` (a float in [0, 1], 1 =
full motion, 0 = none) scales the whole displacement.

The compiler applies it, not the effect: declaring `input fade: float @motion_fade` is the
whole opt-in, so every effect gets the same law by one line (its terms stay as written), the
range analysis knows the factor is in [0, 1] (INPUT_RANGES), and an effect cannot fade part of
its motion by mistake. The drivers set it per object from the camera distance (docs/language.md,
"Distance fade"). A displacement that reads the input itself would be faded twice: an error.
"""

from __future__ import annotations

from swaygen.ir.effect import Uniform
from swaygen.ir.nodes import FLOAT, VEC3, Graph, Node, walk
from swaygen.ir.report import Report
from swaygen.ir.scope import Scope

MOTION_FADE = "motion_fade"


def fade_uniform(uniforms: list[Uniform]) -> Uniform | None:
    """The effect's `@motion_fade` input, if it declares one."""
    return next((u for u in uniforms if u.kind == "input" and u.semantic == MOTION_FADE), None)


def apply_motion_fade(
    graph: Graph, report: Report, displacement: Node, uniforms: list[Uniform], scope: Scope
) -> Node:
    """`displacement * fade` where the effect declares a `@motion_fade` input, else as it is."""
    u = fade_uniform(uniforms)
    if u is None:
        return displacement
    fade = scope.names.get(u.name)
    if not isinstance(fade, Node) or fade.type != FLOAT or displacement.type != VEC3:
        return displacement  # its declaration was reported already
    if any(n is fade for n in walk(displacement)):
        report.err(
            f"the displacement reads `{u.name}`, the effect's `@motion_fade` input",
            u.span,
            "the compiler multiplies the whole displacement by it already: remove it from "
            "`displace` and the lets (read twice, the motion would fade as its square)",
        )
        return displacement
    return graph.make("binop", VEC3, (displacement, fade), "*", u.span)
