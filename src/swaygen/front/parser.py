"""Parse effect source text into `front.ast` nodes with spans (lark, LALR)."""

from __future__ import annotations

import functools
from importlib import resources

from lark import Lark, Token, Transformer, Tree, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from swaygen.diagnostics import Diagnostic, Span, SwayError, source_lines
from swaygen.front import ast
from swaygen.front.recovery import collect_errors
from swaygen.front.source import MAX_NAME_LENGTH, describe_unexpected, lexer_text

# Friendly names for the grammar's terminals in "expected ..." messages.
_TOKEN_NAMES = {
    "NAME": "a name",
    "INT": "an integer",
    "FLOAT": "a number",
    "STRING": "a quoted path",
    "LBRACE": "`{`",
    "RBRACE": "`}`",
    "LPAR": "`(`",
    "RPAR": "`)`",
    "LSQB": "`[`",
    "RSQB": "`]`",
    "COLON": "`:`",
    "SEMICOLON": "`;`",
    "COMMA": "`,`",
    "EQUAL": "`=`",
    "PLUS": "`+`",
    "MINUS": "`-`",
    "STAR": "`*`",
    "SLASH": "`/`",
    "DOT": "`.`",
    "AT": "`@`",
    "$END": "end of file",
}


@functools.cache
def _lark() -> Lark:
    grammar = resources.files("swaygen.front").joinpath("sway.lark").read_text()
    return Lark(grammar, parser="lalr", propagate_positions=True, maybe_placeholders=True)


@functools.lru_cache(maxsize=128)
def parse(text: str, path: str) -> ast.Module:
    """Parse one source file; raises SwayError with a located diagnostic on bad syntax.

    Memoised: every effect imports the standard library, and ASTs are never mutated."""
    lexed = lexer_text(text)  # comments blanked, line ends as lark counts them; same offsets
    unclosed = _unterminated_comment(lexed, path)
    try:
        tree = _lark().parse(lexed.text)
    except UnexpectedInput as exc:
        first = _syntax_diagnostic(exc, lexed.text, path)
        found = _all_syntax_errors(lexed.text, path) or [first]
        raise SwayError(sorted([*unclosed, *found], key=_position), {path: text}) from None
    if unclosed:
        raise SwayError(unclosed, {path: text})
    deep = _too_deep(tree)
    if deep is not None:
        span = Span(path, deep.line, deep.column, deep.line, deep.column + 1)
        raise SwayError(
            [
                Diagnostic(
                    f"expression nested more than {MAX_DEPTH} levels deep",
                    span,
                    hint="split it with `let` bindings (a long chain of operators counts too)",
                )
            ],
            {path: text},
        )
    long_names = _long_names(tree, path)
    if long_names:
        raise SwayError(long_names, {path: text})
    return _ToAst(path).transform(tree)


def _position(d: Diagnostic) -> tuple[int, int]:
    return (d.span.line, d.span.column) if d.span else (0, 0)


def _unterminated_comment(lexed, path: str) -> list[Diagnostic]:
    at = lexed.unterminated_comment
    if at is None:
        return []
    line = lexed.text.count("\n", 0, at) + 1
    col = at - (lexed.text.rfind("\n", 0, at) + 1) + 1
    return [
        Diagnostic(
            "unterminated block comment",
            Span(path, line, col, line, col + 2),
            hint="close it with `*/`",
        )
    ]


def _long_names(tree: Tree, path: str) -> list[Diagnostic]:
    """Names over MAX_NAME_LENGTH, each reported once (where it first appears)."""
    seen: set[str] = set()
    out = []
    for tok in tree.scan_values(lambda v: isinstance(v, Token) and v.type == "NAME"):
        if len(tok) <= MAX_NAME_LENGTH or str(tok) in seen:
            continue
        seen.add(str(tok))
        out.append(
            Diagnostic(
                f"a name of {len(tok)} characters is too long (at most {MAX_NAME_LENGTH})",
                Span(path, tok.line, tok.column, tok.end_line, tok.end_column),
                hint="shading languages and file systems limit names (GLSL ES 1.00 to 1024 "
                "characters, a file name to 255 bytes), and swaygen builds longer ones from them",
            )
        )
    return sorted(out, key=_position)


def _all_syntax_errors(text: str, path: str) -> list[Diagnostic]:
    """One diagnostic per broken item or effect statement (see recovery.py), in file order."""

    def first_error(masked: str) -> Diagnostic | None:
        try:
            _lark().parse(masked)
        except UnexpectedInput as exc:
            return _syntax_diagnostic(exc, masked, path)
        return None

    found: dict[tuple, Diagnostic] = {}
    for d in collect_errors(text, first_error):
        key = (d.span.line, d.span.column, d.message) if d.span else (0, 0, d.message)
        found.setdefault(key, d)
    return [found[k] for k in sorted(found)]


MAX_DEPTH = 200  # syntax-tree depth; the later stages recurse over it


def _too_deep(tree: Tree):
    """The meta of the first node deeper than MAX_DEPTH, or None (iterative: no recursion)."""
    stack = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            return node.meta
        stack.extend((c, depth + 1) for c in node.children if isinstance(c, Tree))
    return None


def _syntax_diagnostic(exc: UnexpectedInput, text: str, path: str) -> Diagnostic:
    line = getattr(exc, "line", 1) or 1
    col = getattr(exc, "column", 1) or 1
    if isinstance(exc, UnexpectedEOF) or (
        isinstance(exc, UnexpectedToken) and exc.token.type == "$END"
    ):
        opener = _unclosed(text)
        if opener is not None:
            ch, oline, ocol = opener
            closer = {"{": "}", "(": ")", "[": "]"}[ch]
            return Diagnostic(
                f"unexpected end of file: this `{ch}` is never closed",
                Span(path, oline, ocol, oline, ocol + 1),
                hint=f"add the missing `{closer}`",
            )
        lines = source_lines(text) or [""]
        line, col = len(lines), len(lines[-1]) + 1
        expected = _expected(exc)
        return Diagnostic(
            "unexpected end of file" + (f", expected {expected}" if expected else ""),
            Span(path, line, col, line, col + 1),
            hint="is a `}` or `)` missing?",
        )
    if isinstance(exc, UnexpectedCharacters):
        ch = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else "?"
        message, hint = describe_unexpected(ch)
        if ch == '"':
            hint = "strings must close on the same line"
        return Diagnostic(message, Span(path, line, col, line, col + 1), hint=hint)
    assert isinstance(exc, UnexpectedToken)
    tok = exc.token
    width = max(1, len(str(tok)))
    expected = _expected(exc)
    allowed = set(getattr(exc, "expected", None) or ())
    hint = None
    if tok.type in ("NAME", "INT", "FLOAT") and {"PLUS", "STAR"} <= allowed:
        hint = "two values in a row: is an operator such as `+` or `*` missing?"
    elif tok.type == "COMPARE" and "COMPARE" not in allowed:
        hint = (
            "comparisons do not chain (`a < b < c`): nest two selects, "
            "`select(a < b, select(b < c, x, y), y)`"
        )
    elif str(tok).startswith(".") and str(tok)[1:2].isdigit():
        # where only a whole number fits, `2.5` is read as `2` and then `.5`
        hint = "a whole number goes here: loop sizes are integers from 1 to 64"
    return Diagnostic(
        f"unexpected {_describe(tok)}" + (f", expected {expected}" if expected else ""),
        Span(path, line, col, line, col + width),
        hint=hint,
    )


def _unclosed(text: str) -> tuple[str, int, int] | None:
    """The innermost bracket left open at the end of the text, skipping comments and strings."""
    stack: list[tuple[str, int, int]] = []
    pairs = {"}": "{", ")": "(", "]": "["}
    i, line, col = 0, 1, 1
    n = len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                i += 1
            continue
        if text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            chunk = text[i:end]
            line += chunk.count("\n")
            col = len(chunk) - chunk.rfind("\n") if "\n" in chunk else col + len(chunk)
            i = end
            continue
        if c in "{([":
            stack.append((c, line, col))
        elif c in pairs and stack and stack[-1][0] == pairs[c]:
            stack.pop()
        if c == "\n":
            line, col = line + 1, 1
        else:
            col += 1
        i += 1
    return stack[-1] if stack else None


def _describe(tok: Token) -> str:
    if tok.type in ("NAME", "INT", "FLOAT"):
        return f"`{tok}`"
    return f"`{tok}`" if str(tok) else _TOKEN_NAMES.get(tok.type, tok.type)


def _expected(exc: UnexpectedInput) -> str:
    names: set[str] = set()
    for t in getattr(exc, "expected", None) or getattr(exc, "allowed", None) or ():
        if t in _TOKEN_NAMES:
            names.add(_TOKEN_NAMES[t])
        elif t.isupper() and not t.startswith("__"):
            # keyword terminals are named after their text by lark, e.g. LET or "let"
            names.add(f"`{t.lower()}`")
    items = sorted(names)
    if not items:
        return ""
    if len(items) > 6:
        items = items[:6] + ["..."]
    return ", ".join(items[:-1]) + (" or " if len(items) > 1 else "") + items[-1]


class _ToAst(Transformer):
    """Tree -> dataclasses. Methods are named after grammar rules and aliases."""

    def __init__(self, path: str) -> None:
        super().__init__()
        self.path = path

    def _span(self, meta) -> Span:
        if getattr(meta, "empty", True):
            return Span(self.path, 1, 1, 1, 2)
        return Span(self.path, meta.line, meta.column, meta.end_line, meta.end_column)

    def _tok_span(self, tok: Token) -> Span:
        return Span(self.path, tok.line, tok.column, tok.end_line, tok.end_column)

    # ---- top level ----
    def start(self, items):
        mod = ast.Module(self.path, [], [], [], [])
        for it in items:
            {
                ast.Import: mod.imports,
                ast.TermDef: mod.terms,
                ast.LayoutDef: mod.layouts,
                ast.EffectDef: mod.effects,
            }[type(it)].append(it)
        return mod

    @v_args(meta=True)
    def import_stmt(self, meta, children):
        (tok,) = children
        is_path = tok.type == "STRING"
        return ast.Import(tok[1:-1] if is_path else str(tok), is_path, self._span(meta))

    @v_args(meta=True)
    def term_def(self, meta, children):
        name, *rest = children
        block, tier = rest[-1], rest[-2]
        result_tok = rest[-3]
        params = [p for p in rest[:-3] if p is not None]
        result = ast.TypeRef(str(result_tok), None, self._tok_span(result_tok))
        return ast.TermDef(str(name), params, result, block, self._span(meta), self.path, tier)

    @v_args(meta=True)
    def term_tier(self, meta, children):
        tier, of = children
        return ast.TermTier(str(tier), str(of), self._span(meta))

    @v_args(meta=True)
    def term_param(self, meta, children):
        name, type_ref = children
        return ast.TermParam(str(name), type_ref, self._span(meta))

    @v_args(meta=True)
    def layout_def(self, meta, children):
        name, *binds = children
        return ast.LayoutDef(str(name), binds, self._span(meta))

    @v_args(meta=True)
    def channel_bind(self, meta, children):
        name, attr, comp = children
        return ast.ChannelBind(str(name), str(attr), str(comp), self._span(meta))

    @v_args(meta=True)
    def effect_def(self, meta, children):
        name, *stmts = children
        eff = ast.EffectDef(str(name), self._span(meta), self.path)
        flat = [x for s in stmts for x in (s if isinstance(s, list) else [s])]
        for s in flat:
            {
                ast.UseLayout: eff.layouts,
                ast.ChannelBind: eff.channels,
                ast.Param: eff.params,
                ast.Input: eff.inputs,
                ast.Axis: eff.axes,
                ast.Let: eff.lets,
                ast.Displace: eff.displace,
                ast.Normals: eff.normals,
                ast.FieldDef: eff.fields,
                ast.FragmentOutput: eff.fragment,
            }[type(s)].append(s)
        return eff

    def variants_stmt(self, children):
        return children  # flattened by effect_def below

    @v_args(meta=True)
    def use_layout(self, meta, children):
        return ast.UseLayout(str(children[0]), self._span(meta))

    def channel_stmt(self, children):
        return children[0]

    @v_args(meta=True)
    def param_stmt(self, meta, children):
        name, type_ref, default, rng, sampler, sem, doc = children
        return ast.Param(
            str(name), type_ref, default, rng, sem, self._span(meta), doc, sampler or []
        )

    def sampler(self, children):
        return list(children)

    @v_args(meta=True)
    def sampler_opt(self, meta, children):
        key, value = children
        return ast.SamplerOption(str(key), str(value), self._tok_span(value), self._span(meta))

    def range(self, children):
        return (children[0], children[1])

    @v_args(meta=True)
    def input_stmt(self, meta, children):
        name, type_ref, sem, doc = children
        return ast.Input(str(name), type_ref, sem, self._span(meta), doc)

    def semantic(self, children):
        return str(children[0])

    def doc(self, children):
        return str(children[0])[1:-1]

    @v_args(meta=True)
    def type_ref(self, meta, children):
        name, axis = children
        return ast.TypeRef(str(name), str(axis) if axis is not None else None, self._span(meta))

    @v_args(meta=True)
    def axis(self, meta, children):
        name, *values = children
        return ast.Axis(str(name), values, self._span(meta))

    def axis_name(self, children):
        return str(children[0])

    def axis_int(self, children):
        return int(children[0])

    @v_args(meta=True)
    def displace_stmt(self, meta, children):
        return ast.Displace(children[0], self._span(meta))

    @v_args(meta=True)
    def fragment_stmt(self, meta, children):
        name, value = children
        return ast.FragmentOutput(str(name), value, self._span(meta))

    @v_args(meta=True)
    def normals_stmt(self, meta, children):
        method, epsilon = children
        return ast.Normals(str(method), epsilon, self._span(meta))

    @v_args(meta=True)
    def field_stmt(self, meta, children):
        name, type_ref, size, extent, focus, doc, init, *lets, update = children
        return ast.FieldDef(
            str(name), type_ref, int(size), self._tok_span(size), extent, focus, doc,
            init, lets, update, self._span(meta),
        )  # fmt: skip

    def field_init(self, children):
        return children[0]

    def field_update(self, children):
        return children[0]

    @v_args(meta=True)
    def let_stmt(self, meta, children):
        name, value = children
        return ast.Let(str(name), value, self._span(meta))

    def block(self, children):
        *lets, result = children
        return ast.Block(lets, result)

    # ---- expressions ----
    def _bin(op):  # noqa: N805 - helper building a method
        @v_args(meta=True)
        def method(self, meta, children):
            return ast.Binary(self._span(meta), op, children[0], children[1])

        return method

    @v_args(meta=True)
    def compare(self, meta, children):
        left, op, right = children
        return ast.Binary(self._span(meta), str(op), left, right)

    add = _bin("+")
    sub = _bin("-")
    mul = _bin("*")
    div = _bin("/")

    @v_args(meta=True)
    def neg(self, meta, children):
        return ast.Unary(self._span(meta), "-", children[0])

    def unary(self, children):  # unary plus
        return children[0]

    @v_args(meta=True)
    def field(self, meta, children):
        value, name = children
        return ast.Field(self._span(meta), value, str(name), self._tok_span(name))

    @v_args(meta=True)
    def index(self, meta, children):
        value, idx = children
        return ast.Index(self._span(meta), value, idx)

    @v_args(meta=True)
    def float_lit(self, meta, children):
        return ast.Number(self._span(meta), float(children[0]), False)

    @v_args(meta=True)
    def int_lit(self, meta, children):
        return ast.Number(self._span(meta), float(int(children[0])), True)

    @v_args(meta=True)
    def name(self, meta, children):
        return ast.Name(self._span(meta), str(children[0]))

    @v_args(meta=True)
    def call(self, meta, children):
        func, *args = children
        args = [a for a in args if a is not None]
        return ast.Call(self._span(meta), str(func), self._tok_span(func), args)

    @v_args(meta=True)
    def sum(self, meta, children):
        var, axis, body = children
        return ast.Sum(self._span(meta), str(var), str(axis), self._tok_span(axis), body)
