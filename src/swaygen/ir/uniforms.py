"""The effect's interface policy: parameters and inputs become uniforms (types, defaults,
ranges, semantics), plus the uniforms every generated shader has (model, view_projection,
tint, alpha_cutoff, albedo)."""

from __future__ import annotations

from swaygen.diagnostics import Span, did_you_mean
from swaygen.front import ast
from swaygen.ir.effect import FRAGMENT_UNIFORMS, Uniform
from swaygen.ir.expressions import (
    Expressions,
    channel_taken,
    format_value,
    resolve_type,
    vertex_value_taken,
)
from swaygen.ir.names import reserved_reason
from swaygen.ir.nodes import FLOAT, MAT4, TEXTURE, VEC4, Node
from swaygen.ir.report import Abort
from swaygen.ir.scope import ArrayInput, FragmentOnly, Scope, TextureParam
from swaygen.ir.textures import declare_texture, sampler_misplaced

SEMANTICS = {
    "model", "view_projection", "time", "wind", "stiffness", "touch_radius", "shot_radius",
    "player_position", "player_movement", "shot_position", "shot_vector", "albedo", "tint",
    "alpha_cutoff", "delta_time", "motion_fade", "hole_position", "hole_direction",
}  # fmt: skip

# The time convention (docs/precision.md): engines pass `@time` as seconds into
# the current period, t mod TIME_PERIOD, taken in double precision, and every time stamp they
# pass (a shot's hit time) on that same clock. The standard library's `angle` rounds each
# frequency to whole cycles per period so the wrap is seamless; the manifest records the period
# (`period` of the @time uniform) for drivers. 3600 s is Godot's default TIME rollover.
TIME_PERIOD = 3600.0

# Inputs the drivers set per object, not once a frame for every material: the distance fade,
# and the holes (recorded in each object's own rest space: issue 26).
PER_OBJECT = frozenset({"motion_fade", "hole_position", "hole_direction"})

# What a standard semantic's value means, for the manifest, when the declaration carries no doc
# string. Effects that read a component differently say so in their own doc string.
STANDARD_DOCS = {
    "model": "object-to-world matrix (column-major)",
    "view_projection": "world-to-clip matrix (column-major); clip conventions: see `clip_space`",
    "time": "seconds into the current time period: (seconds since the level started) mod `period`",
    "stiffness": "material stiffness: the sway amplitude divides by it",
    "touch_radius": "metres around a player within which vertices bend",
    "shot_radius": "metres around a hit within which vertices are pushed",
    "wind": "xyz = direction * strength (world space), w = speed",
    "player_position": "xyz = world position of a player's feet, w unused",
    "player_movement": "xyz = the player's velocity (m/s), w unused",
    "shot_position": "xyz = where the shot hits (world space), w = time of the hit in seconds",
    "shot_vector": "xyz = direction of the shot (unit length), w = strength",
    "tint": "rgba multiplied with the albedo texture",
    "alpha_cutoff": "alpha below which a fragment is discarded (discard variants)",
    "albedo": "base colour texture (sRGB), alpha in a",
    "delta_time": "seconds since the previous frame: a field update's time step",
    "motion_fade": "per object: 1 = full motion, 0 = none (the drivers fade it with the "
    "camera distance); the compiler multiplies the whole displacement by it",
    "hole_position": "xyz = where a bullet hit, in the object's rest space (the mesh's own "
    "coordinates, before the model matrix and the displacement), w = the hole's radius in those "
    "units (0: an empty slot)",
    "hole_direction": "xyz = the bullet's direction in the object's rest space (unit length), "
    "w = time of the hit in seconds",
}

# The documented range of each component of a standard input, which the range analysis
# (ranges.py) assumes and an engine must keep to: world coordinates within 100 km of the
# origin, time within one period (the time convention above), hit times on the same clock
# (negative for a hit before the last wrap, kept within 1e6 s), wind up to 50 m/s at speeds
# up to 20, players up to 100 m/s, shot directions of unit length with strengths up to 100. A
# component documented as unused may hold anything finite; it gets ASSUMED_RANGE.
WORLD_EXTENT = 1e5  # metres from the origin
MAX_TIME = 1e6  # seconds: how far back a time stamp may lie
ASSUMED_RANGE = (-1e6, 1e6)  # a parameter without `in [lo, hi]`, an input with a custom semantic
_WORLD = (-WORLD_EXTENT, WORLD_EXTENT)
INPUT_RANGES: dict[str, tuple[tuple[float, float], ...]] = {
    "time": ((0.0, TIME_PERIOD),),
    "delta_time": ((0.0, 1.0),),
    "motion_fade": ((0.0, 1.0),),
    "wind": ((-50.0, 50.0),) * 3 + ((0.0, 20.0),),
    "player_position": (_WORLD,) * 3 + (ASSUMED_RANGE,),
    "player_movement": ((-100.0, 100.0),) * 3 + (ASSUMED_RANGE,),
    "shot_position": (_WORLD,) * 3 + ((-MAX_TIME, TIME_PERIOD),),
    "shot_vector": ((-1.0, 1.0),) * 3 + ((0.0, 100.0),),
    "hole_position": (_WORLD,) * 3 + ((0.0, 10.0),),
    "hole_direction": ((-1.0, 1.0),) * 3 + ((-MAX_TIME, TIME_PERIOD),),
}
# The vertex values, per component: positions as world coordinates (object space is no larger,
# nor is the object's pivot), unit normals (object and world space), vertex colours in [0, 1]
# (unorm), and both UV sets in [0, 1] (the channels painted in them; a tiling UV beyond that is
# fine for the analysis unless it divides by or takes the square root of one).
VERTEX_RANGES: dict[str, tuple[float, float]] = {
    "world": _WORLD,
    "position": _WORLD,
    "normal": (-1.0, 1.0),
    "color": (0.0, 1.0),
    "uv": (0.0, 1.0),
    "world_normal": (-1.0, 1.0),
    "object_origin": _WORLD,
    "uv1": (0.0, 1.0),
    # every entry of the model matrix: its translation is a world position, and its rotation
    # and scale entries are no larger
    "model": _WORLD,
}


def declare_uniforms(
    eff: ast.EffectDef, scope: Scope, exprs: Expressions, axes: dict[str, list[int]]
) -> list[Uniform]:
    """Bind every param and input in `scope` and return the effect's uniforms."""
    report = exprs.report
    out = [
        Uniform("model", MAT4, "builtin", "model", doc=STANDARD_DOCS["model"]),
        Uniform(
            "view_projection",
            MAT4,
            "builtin",
            "view_projection",
            doc=STANDARD_DOCS["view_projection"],
        ),
    ]
    declared: dict[str, Span] = {}
    semantics: dict[str, tuple[str, Span]] = {}  # an input's semantic -> the input bound to it
    for decl in [*eff.params, *eff.inputs]:
        is_param = isinstance(decl, ast.Param)
        why = reserved_reason(decl.name)
        # a reserved name says why, even where it is also a vertex value (`model`)
        if decl.name in declared:
            report.err(f"`{decl.name}` is defined twice", decl.span)
            continue
        if decl.name in scope.names and not why:
            known = scope.names[decl.name]
            if isinstance(known, Node) and known.op == "vertex":
                what = "a parameter" if is_param else "an input"
                report.err(*vertex_value_taken(decl.name, what, decl.span))
                scope.names[decl.name] = None  # poisoned: its uses are not reported again
            elif scope.is_channel(decl.name):  # a layout's channel (`loose`)
                what = "a parameter" if is_param else "an input"
                report.err(*channel_taken(decl.name, what, decl.span, scope))
            else:
                report.err(f"`{decl.name}` is defined twice", decl.span)
            continue
        declared[decl.name] = decl.span
        scope.names[decl.name] = None  # poisoned until it checks: no follow-on errors
        if why:
            shown = decl.name if len(decl.name) <= 40 else decl.name[:32] + "..."
            report.err(f"`{shown}` cannot be used as a parameter or input name", decl.span, why)
            continue
        if decl.type.name == TEXTURE.name:
            texture = declare_texture(decl, exprs)
            if texture is not None:
                scope.names[decl.name] = TextureParam(decl.name)
                out.append(texture)
            continue
        if is_param and sampler_misplaced(decl, report):
            continue
        ty = resolve_type(report, decl.type, axes, allow_array=not is_param)
        if ty is None:
            continue
        default = rng = None
        if is_param:
            try:
                default, rng = _param_values(decl, ty, exprs)
            except Abort:
                continue
            if rng is None and decl.name == "alpha_cutoff" and ty == FLOAT:
                # the built-in's range stays unless the effect gives its own: a cutoff above 1
                # discards every fragment, below 0 none
                rng = (0.0, 1.0)
                if not 0.0 <= float(default) <= 1.0:
                    report.err(
                        f"`alpha_cutoff` = {format_value(default)} is outside its range [0, 1]",
                        decl.span,
                        "above 1 every fragment is discarded, below 0 none; to allow it anyway, "
                        "give the param a range of its own (`in [LO, HI]`)",
                    )
                    continue
        axis = decl.type.array_axis
        if not _semantic_ok(decl, ty, axis, exprs):
            continue
        if not is_param:
            sem = decl.semantic or decl.name
            first = semantics.setdefault(sem, (decl.name, decl.span))
            if first[0] != decl.name:
                # engines bind one global per semantic (Unity's driver, Godot's global
                # uniforms): a second input would be a second name for one value
                report.err(
                    f"`@{sem}` is already the semantic of input `{first[0]}`",
                    decl.span,
                    f"an engine supplies one value per semantic: read `{first[0]}` (declared "
                    f"at {first[1]}) instead of declaring another input",
                )
                continue
        node = exprs.graph.make("uniform", ty, (), decl.name)
        scope.names[decl.name] = ArrayInput(node, axis) if axis else node
        if decl.name in FRAGMENT_UNIFORMS:
            scope.names[decl.name] = FragmentOnly()
        kind = "param" if is_param else "input"
        semantic = decl.semantic or decl.name
        if semantic == "motion_fade":
            default = 1.0  # full motion until a driver fades it (Godot's instance default)
        doc = decl.doc if decl.doc is not None else STANDARD_DOCS.get(semantic)
        out.append(Uniform(decl.name, ty, kind, semantic, axis, default, rng, decl.span, doc))
    names = {u.name for u in out}
    if "tint" not in names:
        out.append(
            Uniform(
                "tint", VEC4, "param", "tint", None, (1.0, 1.0, 1.0, 1.0), doc=STANDARD_DOCS["tint"]
            )
        )
    if "alpha_cutoff" not in names:
        out.append(
            Uniform(
                "alpha_cutoff",
                FLOAT,
                "param",
                "alpha_cutoff",
                None,
                0.5,
                (0.0, 1.0),
                doc=STANDARD_DOCS["alpha_cutoff"],
            )
        )
    out.append(Uniform("albedo", TEXTURE, "param", "albedo", doc=STANDARD_DOCS["albedo"]))
    for fixed, ty in (("tint", VEC4), ("alpha_cutoff", FLOAT)):
        u = next(u for u in out if u.name == fixed)
        if u.type != ty:
            report.err(f"`{fixed}` must be a {ty}", u.span)
    return out


def _semantic_ok(decl: ast.Param | ast.Input, ty, axis: str | None, exprs: Expressions) -> bool:
    """Semantics tell the engine (and the engine targets) what to bind; some have one shape."""
    report = exprs.report
    sem = decl.semantic or decl.name
    if sem in ("model", "view_projection"):
        report.err(
            f"`@{sem}` is the generated shader's own matrix",
            decl.span,
            "the model and view-projection matrices are always declared",
        )
        return False
    if sem == "time" and (ty != FLOAT or axis or isinstance(decl, ast.Param)):
        report.err(
            "`@time` is a float input (seconds)", decl.span, "declare `input time: float @time`"
        )
        return False
    if sem == "motion_fade" and (ty != FLOAT or axis or isinstance(decl, ast.Param)):
        report.err(
            "`@motion_fade` is a float input (1 = full motion, 0 = none)",
            decl.span,
            "declare `input fade: float @motion_fade`",
        )
        return False
    if decl.semantic and decl.semantic not in SEMANTICS:
        close = did_you_mean(decl.semantic, SEMANTICS)
        if close:
            report.err(
                f"unknown semantic `@{decl.semantic}`",
                decl.span,
                close + " (custom semantics are fine, but not this close to a standard one)",
            )
            return False
    return True


def _param_values(decl: ast.Param, ty, exprs: Expressions):
    fail = exprs.report.fail
    empty = Scope({})
    default = exprs.expr(decl.default, empty)
    if not default.is_const:
        fail("a parameter default must be a constant", decl.default.span)
    if default.type != ty:
        if default.type == FLOAT and ty.size > 1:
            default = exprs.graph.make("splat", ty, (default,))
        else:
            fail(f"default is a {default.type}, but `{decl.name}` is a {ty}", decl.default.span)
    rng = None
    if decl.range is not None:
        lo, hi = (exprs.expr(e, empty) for e in decl.range)
        for node, e in ((lo, decl.range[0]), (hi, decl.range[1])):
            if not node.is_const or node.type != FLOAT:
                fail("a range bound must be a constant number", e.span)
        if lo.value > hi.value:
            fail(f"empty range [{lo.value:g}, {hi.value:g}]", decl.range[0].span)
        rng = (lo.value, hi.value)
        vals = default.value if isinstance(default.value, tuple) else (default.value,)
        if any(not rng[0] <= v <= rng[1] for v in vals):
            fail(
                f"default {format_value(default.value)} is outside the range [{lo.value:g}, {hi.value:g}]",
                decl.default.span,
            )
    return default.value, rng
