"""`swaygen build --budget N [--fragment-budget M]`: a variant whose stage costs more SPIR-V
instructions than its budget (the manifest's `cost`, see swaygen.validate.cost) is reported at
its effect's line, naming the terms that cost it most.

What a term costs (`attribution`): the variant's vertex instructions minus those of the same
variant with every call of that term in the effect (its lets and `displace`) replaced by a zero
of the term's result type, compiled and counted the same way. That is the saving had the term
contributed nothing: the term's own code and whatever only it uses (for a term that wraps
others, such as `bend_blade(sway + trample, ...)`, its arguments as well: the message says so).
It costs one compile per term of each variant over budget, and nothing when none is."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Sequence
from pathlib import Path

from swaygen.diagnostics import Diagnostic, Span, SwayError
from swaygen.front import ast

SHOWN = 3  # terms named per variant
_ZERO = {"float": "0.0", "vec2": "vec2(0, 0)", "vec3": "vec3(0, 0, 0)", "vec4": "vec4(0, 0, 0, 0)"}


def check(
    manifests: Sequence[tuple[Path, dict]],
    vertex: int | None,
    fragment: int | None,
    roots: tuple[Path, ...],
    severity: str = "warning",
) -> list[SwayError]:
    """One diagnostic per variant over a budget, in manifest order (each with its sources)."""
    found = []
    for _path, manifest in manifests:
        over = []
        for v in manifest["variants"]:
            cost = v.get("cost")
            if cost is None:
                continue
            stages = [
                (stage, cost[stage]["instructions"], limit)
                for stage, limit in (("vertex", vertex), ("fragment", fragment))
                if limit is not None and cost[stage]["instructions"] > limit
            ]
            if stages:
                over.append((v["name"], cost, stages))
        if not over:
            continue
        source = Path(manifest["source"])
        bases = {name: cost["vertex"]["instructions"] for name, cost, _s in over}
        try:
            program, effect = _effect(source, manifest["effect"], roots)
        except (OSError, LookupError, SwayError):  # moved, or broken since: no line, no terms
            program, effect, costly = None, None, {name: [] for name in bases}
        else:
            costly = attribution(program, effect, bases, roots)
        for name, _cost, stages in over:
            said = "; ".join(
                f"{s} stage {n} instructions, budget {limit}" for s, n, limit in stages
            )
            terms = ", ".join(f"{t} {saving:+d}" for t, saving in costly[name][:SHOWN] if saving)
            hint = (
                f"the terms that cost most (vertex instructions saved without each): {terms}"
                if terms
                else None
            )
            message = f"variant {name} is over its instruction budget: {said}"
            if effect is None:
                message = f"{source}: effect {manifest['effect']}: {message}"
            span = effect.span if effect is not None else None
            diagnostic = Diagnostic(message, span, hint, severity=severity)
            found.append(SwayError([diagnostic], program.sources if program else {}))
    return found


def _effect(source: Path, name: str, roots: tuple[Path, ...]):
    from swaygen.front.loader import load_program

    program = load_program(source, roots=roots or None)
    for effect in program.root.effects:
        if effect.name == name:
            return program, effect
    raise LookupError(f"{source} no longer defines effect {name}")


def attribution(
    program, effect: ast.EffectDef, bases: dict[str, int], roots: tuple[Path, ...]
) -> dict[str, list[tuple[str, int]]]:
    """Variant -> (term name, vertex instructions saved without it), most first, for each
    variant of `bases` (variant -> its vertex instructions); a term whose calls replaced by zero
    no longer compile is left out. One compile of the named variants per term."""
    from swaygen.compiler import compile_program
    from swaygen.front.loader import load_program
    from swaygen.validate.cost import program_cost

    terms = {t.name: t for m in program.modules.values() for t in m.terms}
    calls: dict[str, list[ast.Call]] = {}
    for call in _calls(effect):
        if call.func in terms and terms[call.func].result.name in _ZERO:
            calls.setdefault(call.func, []).append(call)
    text = program.sources[effect.path]
    lets = {let.name for let in effect.lets}
    out: dict[str, list[tuple[str, int]]] = {v: [] for v in bases}
    for name, sites in calls.items():
        zero = _ZERO[terms[name].result.name]
        edited = _replace(text, [c.span for c in _outermost(sites)], zero)
        try:
            changed = load_program(Path(effect.path), edited, roots or None)
            only = {effect.name: list(bases)}
            compiled = compile_program(changed, ["hlsl"], None, only)
            (ce,) = [c for c in compiled if c.name == effect.name]
            texts = {cv.name: cv.files["hlsl"]["module"][1] for cv in ce.variants}
            costs = {v: program_cost(texts[v])["vertex"].instructions for v in bases}
        except Exception:  # noqa: BLE001 - an edit the checker refuses says nothing
            continue
        wraps = any(
            (isinstance(a, ast.Call) and a.func in terms)
            or (isinstance(a, ast.Name) and a.name in lets)
            for c in sites
            for a in _args(c)
        )
        label = f"{name}{' (with its arguments)' if wraps else ''}"
        for v, base in bases.items():
            out[v].append((label, base - costs[v]))
    return {v: sorted(terms, key=lambda t: -t[1]) for v, terms in out.items()}


def _args(call: ast.Call) -> Iterator[ast.Expr]:
    for arg in call.args:
        yield from _walk(arg)


def _calls(effect: ast.EffectDef) -> Iterator[ast.Call]:
    for let in effect.lets:
        yield from (e for e in _walk(let.value) if isinstance(e, ast.Call))
    for d in effect.displace:
        yield from (e for e in _walk(d.value) if isinstance(e, ast.Call))


def _walk(node: object) -> Iterator[ast.Expr]:
    if isinstance(node, ast.Expr):
        yield node
    if dataclasses.is_dataclass(node) and not isinstance(node, type):
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            for item in value if isinstance(value, list) else [value]:
                if dataclasses.is_dataclass(item) and not isinstance(item, Span):
                    yield from _walk(item)


def _outermost(calls: list[ast.Call]) -> list[ast.Call]:
    def inside(a: Span, b: Span) -> bool:
        return (b.line, b.column) <= (a.line, a.column) and (a.end_line, a.end_column) <= (
            b.end_line,
            b.end_column,
        )

    return [c for c in calls if not any(o is not c and inside(c.span, o.span) for o in calls)]


def _replace(text: str, spans: list[Span], by: str) -> str:
    """`text` with each span (1-based lines and columns, end exclusive) replaced by `by`."""
    starts = [0]
    for line in text.splitlines(keepends=True):
        starts.append(starts[-1] + len(line))
    cuts = sorted(
        (
            (starts[s.line - 1] + s.column - 1, starts[s.end_line - 1] + s.end_column - 1)
            for s in spans
        ),
        reverse=True,
    )
    for lo, hi in cuts:
        text = text[:lo] + by + text[hi:]
    return text
