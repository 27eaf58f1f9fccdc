"""Which effects the drivers filter the wind for (docs/calibration.md, "Wind steps").

An effect whose displacement holds `wind_mode`'s motion gets the drivers' wind filter: per
material, the engine's `@wind` xyz through the blade's first mode (its stiffness and length),
so a step of the wind rises and rings as a blade does instead of jumping in one frame. It is
decided from the IR, not the source text: the effect's displacement (as checked, before the
variants' specialisation) holds the value of one of its own term calls that brought
`wind_mode` (or its cheap form) in, itself or inside a term's body (Terms.results), so a call
whose value is dropped or folded away (`* 0`) filters nothing. The value node, not any node a
call brought in (Graph.inlined_at): the graph interns nodes, so `wind.xyz` or
`max(stiffness, 0.0001)` of another term in the effect can be the very nodes wind_mode
brought in first.

The filter reads the material's `stiffness` and `blade_length` params (wind_mode's `s` and
the blade length the effect's `len` is derived from); an effect without one of them uses
the defaults below (wind_mode's s = 1 reference blade, 0.5 m).
"""

from __future__ import annotations

from swaygen.ir.effect import Uniform, WindFilter
from swaygen.ir.nodes import Node, walk
from swaygen.ir.terms import Terms

TERM = "wind_mode"
STIFFNESS_PARAM = "stiffness"
LENGTH_PARAM = "blade_length"
DEFAULT_STIFFNESS = 1.0
DEFAULT_LENGTH = 0.5  # m: the reference blade's


def _param(uniforms: list[Uniform], name: str, fallback: float) -> tuple[str | None, float]:
    u = next((u for u in uniforms if u.kind == "param" and u.name == name), None)
    if u is None or u.type.name != "float":
        return None, fallback
    return u.name, float(u.default) if isinstance(u.default, int | float) else fallback


def wind_filter_of(terms: Terms, displacement: Node, uniforms: list[Uniform]) -> WindFilter | None:
    """The effect's wind filter, or None when its displacement holds no `wind_mode` motion
    or it has no `@wind` input."""
    wind = next((u for u in uniforms if u.kind == "input" and u.semantic == "wind"), None)
    family = {TERM, terms.cheap.get(TERM)}  # its cheap form is the same motion
    if wind is None or not family & terms.called:
        return None
    held = {id(n) for n in walk(displacement)}
    if not any(family & nested and id(result) in held for nested, result in terms.results):
        return None
    s_name, s = _param(uniforms, STIFFNESS_PARAM, DEFAULT_STIFFNESS)
    l_name, length = _param(uniforms, LENGTH_PARAM, DEFAULT_LENGTH)
    return WindFilter(wind.name, s_name, l_name, s, length)
