"""User terms: each is checked once, with placeholder parameters, and inlined at each call by
substitution into the interned graph, so a term used twice costs nothing extra and shared
subexpressions (`length(M)`, `1/s`, ...) are computed once in the emitted code.

A term may read channels by name (`phase`, `loose`, ...): any channel some layout or effect
of the program binds. Its body holds a placeholder for each; the call site puts in the calling
effect's binding, so one term works with every layout that has the channel."""

from __future__ import annotations

from swaygen.diagnostics import Span
from swaygen.front import ast
from swaygen.ir.expressions import Expressions, resolve_type
from swaygen.ir.nodes import FLOAT, TYPES, Graph, Node, Type, walk
from swaygen.ir.report import Abort, Report
from swaygen.ir.scope import Scope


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
        self._spans = [t.span for t in definitions.values()]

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
                except (Abort, RecursionError):
                    pass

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
        except Abort:
            self._checked[name] = None
            raise
        finally:
            self._stack.pop()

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
        term = self.definitions[call.func]
        if len(args) != len(term.params):
            self.report.fail(
                f"term `{call.func}` takes {len(term.params)} argument(s), got {len(args)}",
                call.span,
                "(" + ", ".join(f"{p.name}: {p.type.name}" for p in term.params) + ")",
            )
        params, body = self.checked(call.func, call.func_span)
        for a, p, e, tp in zip(args, params, call.args, term.params, strict=True):
            if a.type != p.type:
                self.report.fail(
                    f"argument `{tp.name}` of `{call.func}` is a {p.type}, got {a.type}", e.span
                )
        by_param: dict[int, Node] = {id(p): a for p, a in zip(params, args, strict=True)}
        for n in walk(body):
            if n.op == "channel":  # the caller's binding of the channel
                bound = scope.channel(n.value)  # never a parameter or let of that name
                if bound is None or bound.type != n.type:
                    self.report.fail(
                        f"term `{call.func}` reads channel `{n.value}`, which is not bound here",
                        call.span,
                        f"bind it (`channel {n.value} = color.b`) or use a layout that has it",
                    )
                by_param[id(n)] = bound
        result = self.graph.substitute(body, lambda n: by_param.get(id(n)))
        # Remember which call brought in each node of a term body (nested terms included):
        # the arguments are the caller's own nodes, so the walk stops at them.
        args_ids = {id(a) for a in args}
        for node in walk(result, expand=lambda n: id(n) not in args_ids):
            if id(node) not in args_ids and any(_inside(node.span, t) for t in self._spans):
                self.graph.inlined_at.setdefault(id(node), (call.func, call.span))
        return result


def _inside(span: Span | None, outer: Span) -> bool:
    """Whether `span` starts within `outer` (a term definition)."""
    if span is None or span.path != outer.path:
        return False
    start = (span.line, span.column)
    return (outer.line, outer.column) <= start < (outer.end_line, outer.end_column)
