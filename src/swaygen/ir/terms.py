"""User terms: each is checked once, with placeholder parameters, and inlined at each call by
substitution into the interned graph, so a term used twice costs nothing extra and shared
subexpressions (`length(M)`, `1/s`, ...) are computed once in the emitted code.

A term may read channels by name (`phase`, `loose`, ...): any channel some layout or effect
of the program binds. Its body holds a placeholder for each; the call site puts in the calling
effect's binding, so one term works with every layout that has the channel."""

from __future__ import annotations

import bisect
import math

from swaygen.diagnostics import Span, did_you_mean
from swaygen.front import ast
from swaygen.ir.effect import QUALITY_TIERS
from swaygen.ir.expressions import Expressions, resolve_type
from swaygen.ir.nodes import FLOAT, TYPES, Graph, Node, Type, walk
from swaygen.ir.report import Abort, Report
from swaygen.ir.scope import Scope

# The most operations an effect's term calls may copy into it (each call is a copy of the
# term's body): the shipped specs copy under 700; 2,000 lets each calling a 1,000-deep chain
# of terms copied 2 million, and ran out of time (over 300 s) and memory (3.8 GB) instead of
# saying so. 100,000 builds in about 15 s.
MAX_INLINED = 100_000
# The most operations checking a program's terms may copy in all (a term's body holds a copy of
# each term it calls, so a chain of terms each calling the one before holds every body below
# it): 10,000 such terms copied about 150 million and ran for minutes (issue 28) with no
# effect over MAX_INLINED; the shipped specs copy under 700 (foliage 677), and 200,000 take
# about 1.5 s.
MAX_CHECKED = 200_000


class Terms:
    def __init__(
        self,
        graph: Graph,
        report: Report,
        definitions: dict[str, ast.TermDef],
        channels: dict[str, Type] | None = None,
    ):
        self.graph = graph
        self.report = report
        self.definitions = definitions
        self.channels = channels or {}  # every channel name the program binds, and its type
        self._checked: dict[str, tuple[list[Node], Node] | None] = {}  # None: it failed
        self._stack: list[str] = []  # terms being checked (recursion detection)
        # operations the current effect's term calls copied in (the checker resets it per
        # effect), and whether it went over MAX_INLINED (said once, at the call that did)
        self.inlined = 0
        self.over_budget = False
        # the terms the current effect called, nested calls included (reset per effect), and
        # each checked term's own nested calls (ir/wind_filter.py asks who called wind_mode)
        self.called: set[str] = set()
        self.calls_of: dict[str, set[str]] = {}
        # the current effect's own calls: (the terms each brought in, its value's node)
        self.results: list[tuple[set[str], Node]] = []
        # operations every inlining copied, term bodies included (never reset), and whether
        # that went over MAX_CHECKED (said once: every later call then stops at once)
        self.copied = 0
        self.too_large = False
        # the calls in progress when checking ran out of Python stack (terms calling terms
        # thousands deep are checked inside each other): what the diagnostic names
        self.too_deep: list[str] | None = None
        # per file, the term definitions' (start, end) positions in order: they never overlap,
        # so one bisection finds the only one a position can be in
        self._bodies: dict[str, list[tuple[tuple[int, int], tuple[int, int]]]] = {}
        for t in definitions.values():
            where = ((t.span.line, t.span.column), (t.span.end_line, t.span.end_column))
            self._bodies.setdefault(t.span.path, []).append(where)
        for spans in self._bodies.values():
            spans.sort()
        # term -> its cheap form (`tier cheap of TERM`): a call of the term is both, in a
        # `tier` node that specialisation resolves by the variant's quality (ir/specialize.py)
        self.cheap: dict[str, str] = declared_tiers(definitions, report)

    def __contains__(self, name: object) -> bool:
        return name in self.definitions

    def names(self) -> set[str]:
        return set(self.definitions)

    def check_all(self) -> None:
        """Terms nobody calls are still checked, so a library's mistakes are reported."""
        for name, term in self.definitions.items():
            if name not in self._checked:
                try:
                    self.checked(name, term.span)
                except Abort:
                    pass
                except RecursionError:
                    self.report_too_deep(term.span)

    def checked(self, name: str, call_span: Span) -> tuple[list[Node], Node]:
        """The term's placeholder parameters and body (checked on first use)."""
        if name in self._stack:
            cycle = " -> ".join([*self._stack[self._stack.index(name) :], name])
            self.report.fail(
                f"term `{name}` is recursive ({cycle})", call_span, "terms cannot call themselves"
            )
        if name in self._checked:
            done = self._checked[name]
            if done is None:
                raise Abort
            return done
        term = self.definitions[name]
        self._stack.append(name)
        try:
            result = self._check(name, term)
            self._checked[name] = result
            return result
        except RecursionError:
            if self.too_deep is None:
                self.too_deep = list(self._stack)
            self._checked[name] = None
            raise
        except Abort:
            self._checked[name] = None
            raise
        finally:
            self._stack.pop()

    def report_too_deep(self, span: Span) -> None:
        """Report (once) that checking ran out of stack: a chain of terms calling terms."""
        chain, self.too_deep = self.too_deep, []
        if not chain:  # reported already, or the depth was not in term calls
            if chain is None:
                self.report.err("effect too deeply nested to check", span)
            return
        shown = [f"`{t}`" for t in chain]
        if len(shown) > 6:
            shown = [*shown[:3], "...", *shown[-2:]]
        self.report.err(
            f"terms call each other {len(chain)} deep ({' -> '.join(shown)}): too deep to check",
            span,
            "each call is checked inside the one that makes it; call some of them one after "
            "another from the effect (`let a = inner(x); let b = outer(a);`) or merge them",
        )

    def _in_a_term(self, span: Span | None) -> bool:
        """Whether `span` starts within some term definition."""
        bodies = self._bodies.get(span.path) if span is not None else None
        if not bodies:
            return False
        start = (span.line, span.column)
        i = bisect.bisect_right(bodies, (start, (math.inf, math.inf))) - 1
        return i >= 0 and start < bodies[i][1]

    def _check(self, name: str, term: ast.TermDef) -> tuple[list[Node], Node]:
        exprs = Expressions(self.graph, self.report, self, axes=None)
        params: list[Node] = []
        placeholders = {c: self.graph.make("channel", ty, (), c) for c, ty in self.channels.items()}
        names: dict[str, object] = {**placeholders, **exprs.vertex_values()}
        bad = False
        for i, p in enumerate(term.params):
            ty = resolve_type(self.report, p.type, {}, allow_array=False)
            if p.name in [q.name for q in term.params[:i]]:
                self.report.err(f"parameter `{p.name}` is defined twice", p.span)
                bad = True
            if ty is None:
                bad = True
                ty = FLOAT
            node = self.graph.make("param", ty, (), (name, i))
            params.append(node)
            names[p.name] = node
        result_ty = TYPES.get(term.result.name)
        if result_ty is None:
            self.report.err(f"unknown type `{term.result.name}`", term.result.span)
            bad = True
        body = exprs.block(term.body, Scope(names, channels=placeholders))
        if result_ty is not None and body.type != result_ty:
            self.report.err(
                f"term `{name}` returns {body.type}, but is declared `-> {result_ty}`",
                term.body.result.span,
            )
            bad = True
        if bad:
            raise Abort
        return params, body

    def inline(self, call: ast.Call, args: list[Node], scope: Scope) -> Node:
        """The call's value: the term's body with the arguments put in; for a term with a cheap
        form, a `tier` node of both (the full form first)."""
        full = self._inline(call.func, call, args, scope)
        cheap = self.cheap.get(call.func)
        if cheap is None:
            return full
        low = self._inline(cheap, call, args, scope)
        return self.graph.make("tier", full.type, (full, low), call.func, call.span)

    def _inline(self, name: str, call: ast.Call, args: list[Node], scope: Scope) -> Node:
        term = self.definitions[name]
        if len(args) != len(term.params):
            self.report.fail(
                f"term `{name}` takes {len(term.params)} argument(s), got {len(args)}",
                call.span,
                "(" + ", ".join(f"{p.name}: {p.type.name}" for p in term.params) + ")",
            )
        params, body = self.checked(name, call.func_span)
        for a, p, e, tp in zip(args, params, call.args, term.params, strict=True):
            if a.type != p.type:
                self.report.fail(
                    f"argument `{tp.name}` of `{name}` is a {p.type}, got {a.type}", e.span
                )
        by_param: dict[int, Node] = {id(p): a for p, a in zip(params, args, strict=True)}
        if self.over_budget or self.too_large:
            raise Abort
        size = 0
        for n in walk(body):
            size += 1
            if n.op == "channel":  # the caller's binding of the channel
                bound = scope.channel(n.value)  # never a parameter or let of that name
                if bound is None or bound.type != n.type:
                    self.report.fail(
                        f"term `{name}` reads channel `{n.value}`, which is not bound here",
                        call.span,
                        f"bind it (`channel {n.value} = color.b`) or use a layout that has it",
                    )
                by_param[id(n)] = bound
        nested = {name} | self.calls_of.get(name, set())
        if not self._stack:  # a call of the effect's own (one in a term body is in that body)
            self.inlined += size
            self.called |= nested
        else:
            self.calls_of.setdefault(self._stack[-1], set()).update(nested)
        self.copied += size
        if self.copied > MAX_CHECKED:
            self.too_large = True
            self.report.fail(
                f"term calls copy over {MAX_CHECKED} operations into the program's terms "
                f"(`{name}`'s body of {size}, copied here): too large to check",
                call.span,
                "a term's body holds a copy of each term it calls, so a chain of terms each "
                "calling the one before holds every body below it: call them one after another "
                "from the effect (`let a = inner(x); let b = outer(a);`) or merge them",
            )
        if self.inlined > MAX_INLINED:
            self.over_budget = True
            self.report.fail(
                f"term calls add up to over {MAX_INLINED} operations once inlined "
                f"(`{name}` adds {size} here): too large to emit",
                call.span,
                "each call of a term is a copy of its body in the shader: compute a value once "
                "with `let` and reuse it, or make the terms smaller",
            )
        result = self.graph.substitute(body, lambda n: by_param.get(id(n)))
        # Remember which call brought in each node of a term body (nested terms included):
        # the arguments are the caller's own nodes, so the walk stops at them.
        args_ids = {id(a) for a in args}
        for node in walk(result, expand=lambda n: id(n) not in args_ids):
            if id(node) not in args_ids and self._in_a_term(node.span):
                self.graph.inlined_at.setdefault(id(node), (name, call.span))
        if not self._stack:
            self.results.append((nested, result))
        return result


def declared_tiers(definitions: dict[str, ast.TermDef], report: Report) -> dict[str, str]:
    """Each term's cheap form, from the `tier cheap of TERM` declarations, checked: a known
    tier other than `full`, a term that exists and is not itself a cheap form, one cheap form
    per term, and the same parameters (names aside) and result, since a call of the one
    becomes a call of the other."""
    out: dict[str, str] = {}
    for name, t in definitions.items():
        tier = t.tier
        if tier is None:
            continue
        if tier.tier not in QUALITY_TIERS:
            report.err(
                f"unknown quality tier `{tier.tier}`",
                tier.span,
                did_you_mean(tier.tier, set(QUALITY_TIERS))
                or "quality tiers: " + ", ".join(QUALITY_TIERS),
            )
            continue
        if tier.tier == "full":
            report.err(
                "`full` is the term as written: a form declares a lower tier",
                tier.span,
                f"write `tier cheap of {tier.of}`",
            )
            continue
        full = definitions.get(tier.of)
        if full is None:
            report.err(
                f"`{name}` is a cheap form of unknown term `{tier.of}`",
                tier.span,
                did_you_mean(tier.of, set(definitions)),
            )
            continue
        if full.tier is not None:
            report.err(
                f"`{tier.of}` is itself a cheap form (of `{full.tier.of}`)",
                tier.span,
                f"declare `{name}` a form of `{full.tier.of}`",
            )
            continue
        if tier.of in out:
            report.err(
                f"term `{tier.of}` has two cheap forms, `{out[tier.of]}` and `{name}`",
                tier.span,
            )
            continue
        mine = [p.type.name for p in t.params] + [t.result.name]
        theirs = [p.type.name for p in full.params] + [full.result.name]
        if mine != theirs:
            report.err(
                f"cheap form `{name}` must take and return what `{tier.of}` does",
                tier.span,
                f"`{tier.of}`: ({', '.join(theirs[:-1])}) -> {theirs[-1]}; "
                f"`{name}`: ({', '.join(mine[:-1])}) -> {mine[-1]}",
            )
            continue
        out[tier.of] = name
    return out
