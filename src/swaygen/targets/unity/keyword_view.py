"""One keyword combination's view of a ShaderLab program: the `#if` groups that swaygen's own
keywords decide, resolved before glslang sees the text.

Why: a .shader holds every variant of its effect, each under `#if SWAY_PLAYERS == P &&
SWAY_SHOTS == S`, and the validator compiles every keyword combination. glslang's
preprocessor reads all of them each time: for an effect of 256 variants each program is 459 KB
of which 12 KB is live, and preprocessing is ~75 % of its compile. So each group whose
condition is decided by the combination's keywords (and by integer macros the live text
defines from them, like SWAY_PLAYERS) is resolved here: its directive lines and the branches
not taken become empty lines (line numbers do not move), the branch taken stays as written.

It resolves only what it can decide exactly as the C preprocessor would: conditions made of
`defined`, integers, `! && || == != < > <= >=` and parentheses over the block's own keywords
(defined exactly when in the combination), macros `#define NAME <integer>` met in live text,
and swaygen's own names (SWAYGEN_*, SWAY_*) not defined before (so undefined: the text holds
everything glslang reads, stubs included, and no compiler predefines such a name). Any other group, and everything inside it, is left to glslang as it is; a name that such
a group, or a `#define` of another form, or an `#undef`, could change is no longer known. An
own keyword that the text itself defines or undefines is not decided at all: `view` then
returns the text unchanged. tests/test_keyword_view.py checks that glslang gives the same
SPIR-V and findings for the view as for the whole text, for every program of the shipped specs
and a sample of 256 variants.
"""

from __future__ import annotations

import functools
import operator
import re
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass

_DIRECTIVE = re.compile(r"^[ \t]*#[ \t]*(\w+)(.*)$", re.MULTILINE)
_TOKEN = re.compile(r"\s*(?:(\d+)[uUlL]*\b|([A-Za-z_]\w*)|(&&|\|\||==|!=|<=|>=|[()!<>]))")
_DEFINE = re.compile(r"^\s+([A-Za-z_]\w*)(\(?)\s*(.*?)\s*$")
_COMMENTS = re.compile(r'//[^\n]*|"(?:[^"\\\n]|\\.)*"|/\*.*?(?:\*/|\Z)', re.S)
_OWN_PREFIXES = ("SWAYGEN_", "SWAY_", "_SWAY_")
_CONDITIONALS = {"if", "ifdef", "ifndef", "elif", "else", "endif"}


@dataclass(frozen=True)
class _Line:
    start: int  # offset of the directive line in the text
    end: int  # offset just past its newline
    name: str  # if, ifdef, ifndef, elif, else, endif, define, undef, or another directive
    rest: str  # what follows the directive's name, comments removed
    plain: bool  # no line continuation and no block comment left open
    # a #define / #undef's (name, "(" for a function-like macro or "", value); None: another
    # directive, or one _DEFINE does not match
    define: tuple[str, str, str] | None = None
    row: int = 0  # the newlines before `start` (the line's index)
    breaks: int = 1  # the newlines in [start, end): 1, or 0 for a last line without one


UNDEFINED = -(2**70)  # a macro known to be undefined (no #if value can be this)


class Undecided(Exception):
    """A condition outside the subset this module evaluates."""


@functools.lru_cache(maxsize=16)
def _skeleton(text: str) -> tuple[_Line, ...] | None:
    """The directive lines of `text`; None where a directive line lies inside a block comment
    (the preprocessor skips it; telling which `/*` opens a comment needs a tokenizer) or one
    is an `#include` (of text not seen here)."""
    # left to right, as the lexer reads: a `/*` inside a line comment or a string opens nothing
    comments = [
        (m.start(), m.end()) for m in _COMMENTS.finditer(text) if m.group(0).startswith("/*")
    ]
    lines = []
    row = seen = 0  # newlines before `seen`
    for match in _DIRECTIVE.finditer(text):
        if any(start < match.start() < end for start, end in comments):
            return None
        if match.group(1) == "include":
            return None
        row += text.count("\n", seen, match.start())
        seen = match.start()
        end = match.end() + 1 if match.end() < len(text) else match.end()
        rest = match.group(2)
        plain = not rest.rstrip().endswith("\\")
        rest = re.sub(r"/\*.*?\*/", " ", rest)
        if "/*" in rest:
            plain = False
        rest = rest.split("//")[0]
        name = match.group(1)
        define = _DEFINE.match(rest) if name in ("define", "undef") else None
        groups = define and define.groups()
        breaks = int(end > match.end())
        lines.append(_Line(match.start(), end, name, rest, plain, groups, row, breaks))
    return tuple(lines)


@functools.lru_cache(maxsize=64)
def _own_defines(text: str, keywords: frozenset[str]) -> tuple[tuple[str, str], ...]:
    """(directive, name) of each #define / #undef in `text` of one of the block's own
    keywords (usually none: found once per text, not once per keyword combination)."""
    skeleton = _skeleton(text) or ()
    return tuple((x.name, x.define[0]) for x in skeleton if x.define and x.define[0] in keywords)


def program(body: str, keywords: Collection[str], defines: Sequence[str]) -> str:
    """A keyword combination's program: `#define D 1` for each of `defines`, then the view of
    `body` (the program's text without them; `keywords`: the block's own keywords)."""
    own = [d for d in defines if d in keywords]
    others = {d: 1 for d in defines if d not in keywords}
    head = "".join(f"#define {d} 1\n" for d in defines)
    return head + view(body, keywords, own, others)


def view(
    text: str,
    keywords: Collection[str],
    defined: Collection[str],
    predefined: Mapping[str, int] | None = None,
) -> str:
    """`text` as glslang would see it with `defined` (a subset of `keywords`, the block's own
    keywords) enabled and the `predefined` macros defined before it, its keyword-decided
    groups resolved; `text` itself if that cannot be done exactly."""
    keywords, defined = frozenset(keywords), frozenset(defined)
    skeleton = _skeleton(text)
    if skeleton is None:
        return text  # a directive in a comment; an #include of text not seen here
    for directive, name in _own_defines(text, keywords):
        if directive == "undef" or name not in defined:
            return text  # the text changes an own keyword: decide nothing
    macros: dict[str, int | None] = dict(predefined or {})  # an integer, UNDEFINED, or None
    # Open groups: ["decided", live branch, a branch taken, #else seen], ["opaque"] (left to
    # glslang, with all it holds), or ["dead"] (nested in a branch that is dropped).
    stack: list[list] = []
    # how many open groups are not live ("dead", or "decided" in a branch not taken), and how
    # many are "opaque": a line is live when the first is 0
    counts = {"not live": 0, "opaque": 0}
    drop: list[list[int]] = []  # [start, end, its newlines]: ranges to blank, in order

    def push(frame: list) -> None:
        stack.append(frame)
        counts["opaque"] += frame[0] == "opaque"
        counts["not live"] += frame[0] == "dead" or (frame[0] == "decided" and not frame[1])

    def pop() -> None:
        frame = stack.pop()
        counts["opaque"] -= frame[0] == "opaque"
        counts["not live"] -= frame[0] == "dead" or (frame[0] == "decided" and not frame[1])

    def set_live(frame: list, value: bool) -> None:  # a decided group's branch changes
        counts["not live"] += (not value) - (not frame[1])
        frame[1] = value

    def blank(start: int, end: int, newlines: int) -> None:
        if drop and drop[-1][1] == start:  # adjacent: one range
            drop[-1][1] = end
            drop[-1][2] += newlines
        elif end > start:
            drop.append([start, end, newlines])

    env = (keywords, defined, macros)

    def evaluate(expression: str) -> bool:
        compiled = _compiled(expression)
        if compiled is None:
            raise Undecided(expression)
        return compiled(env) != 0

    at = at_row = 0  # where the text after the last directive line starts, and its row
    for line in skeleton:
        was_live = counts["not live"] == 0
        if not was_live:
            blank(at, line.start, line.row - at_row)
        blank_line = not was_live
        name = line.name
        if name in ("if", "ifdef", "ifndef"):
            if not was_live:
                push(["dead"])
            elif counts["opaque"] or not line.plain:
                push(["opaque"])
            else:
                try:
                    if name == "if":
                        value = evaluate(line.rest)
                    else:
                        value = evaluate(f"defined({line.rest.strip()})") == (name == "ifdef")
                except Undecided:
                    push(["opaque"])
                else:
                    push(["decided", value, value, False])
                    blank_line = True
        elif name in ("elif", "else", "endif"):
            if not stack:
                return text  # unbalanced: glslang reports it
            frame = stack[-1]
            if frame[0] == "decided":
                if frame[3] and name != "endif" or name != "elif" and line.rest.strip():
                    return text  # #else or #elif after #else, tokens after one: an error
                blank_line = True
                if name == "endif":
                    pop()
                elif name == "else":
                    set_live(frame, not frame[2])
                    frame[2], frame[3] = True, True
                elif frame[2]:
                    set_live(frame, False)
                else:
                    if not line.plain:
                        return text
                    try:
                        taken = evaluate(line.rest)
                    except Undecided:
                        return text  # an #elif we cannot decide after ones we did
                    set_live(frame, taken)
                    frame[2] = taken
            elif name == "endif":
                pop()
        elif was_live and name in ("define", "undef"):
            if line.define and line.define[0] not in keywords:
                macro, paren, value = line.define
                certain = line.plain and not counts["opaque"]  # else it may or may not happen
                if certain and name == "undef":
                    macros[macro] = UNDEFINED
                elif certain and not paren and re.fullmatch(r"0|[1-9]\d*", value):
                    macros[macro] = int(value)
                else:
                    macros[macro] = None
        if blank_line:
            blank(line.start, line.end, line.breaks)
        at, at_row = line.end, line.row + line.breaks
    if stack:
        return text
    out = []
    at = 0
    for start, end, newlines in drop:  # in order, not overlapping: each replaced by its newlines
        out.append(text[at:start])
        out.append("\n" * newlines)
        at = end
    out.append(text[at:])
    return "".join(out)


# What a compiled condition reads: the block's own keywords, those of them defined, the macros.
_Env = tuple[frozenset[str], frozenset[str], dict[str, "int | None"]]
_Condition = Callable[[_Env], int]
_COMPARE = {
    "==": operator.eq,
    "!=": operator.ne,
    "<": operator.lt,
    ">": operator.gt,
    "<=": operator.le,
    ">=": operator.ge,
}


@functools.lru_cache(maxsize=4096)
def _compiled(text: str) -> _Condition | None:
    """An #if expression as a function of the keywords and macros (a view evaluates each of
    an effect's `#elif` chain, one group per loop-size combination, for every keyword
    combination: parsed once here instead of each time); None where it is outside the subset
    (Undecided, whatever the keywords)."""
    try:
        return _Compiler(text).compile()
    except Undecided:
        return None


def _macro(macros: dict[str, int | None], name: str) -> int | None:
    if name not in macros and name.startswith(_OWN_PREFIXES):
        # swaygen's own names (include guards, SWAY_PLAYERS) that nothing before has defined:
        # no compiler predefines them, and the text before this line is all here
        return UNDEFINED
    return macros.get(name)


def _value(env: _Env, name: str) -> int:
    keywords, defined, macros = env
    if name in keywords:
        return 1 if name in defined else 0  # `#define KW 1`, or undefined: 0
    value = _macro(macros, name)
    if value is None:
        raise Undecided(name)
    return 0 if value == UNDEFINED else value


def _is_defined(env: _Env, name: str) -> int:
    keywords, defined, macros = env
    if name in keywords:
        return int(name in defined)
    known = _macro(macros, name)
    if known is None:
        raise Undecided(name)
    return int(known != UNDEFINED)


def _either(a: _Condition, b: _Condition) -> _Condition:
    return lambda env: int(bool(a(env)) | bool(b(env)))  # both evaluated, as `|` does


def _both(a: _Condition, b: _Condition) -> _Condition:
    return lambda env: int(bool(a(env)) & bool(b(env)))


def _compare(op: Callable[[int, int], bool], a: _Condition, b: _Condition) -> _Condition:
    return lambda env: int(op(a(env), b(env)))


class _Compiler:
    """The C preprocessor's #if expression, over the subset described above, as closures.
    Both operands of `&&` and `||` are evaluated, left first: an operand this module cannot
    decide makes the whole condition Undecided, as it would if it were parsed each time."""

    def __init__(self, text: str) -> None:
        self.tokens = self._tokens(text)
        self.at = 0

    @staticmethod
    def _tokens(text: str) -> tuple[str, ...]:
        tokens, at = [], 0
        while at < len(text):
            if text[at:].strip() == "":
                break
            match = _TOKEN.match(text, at)
            if not match:
                raise Undecided(text)
            number = match.group(1)
            if number and len(number) > 1 and number[0] == "0":
                raise Undecided(number)  # octal
            tokens.append(number or match.group(2) or match.group(3))
            at = match.end()
        return tuple(tokens)

    def compile(self) -> _Condition:
        condition = self.disjunction()
        if self.at != len(self.tokens):
            raise Undecided(self.tokens)
        return condition

    def peek(self) -> str | None:
        return self.tokens[self.at] if self.at < len(self.tokens) else None

    def take(self, expected: str | None = None) -> str:
        token = self.peek()
        if token is None or (expected is not None and token != expected):
            raise Undecided(self.tokens)
        self.at += 1
        return token

    def disjunction(self) -> _Condition:
        left = self.conjunction()
        while self.peek() == "||":
            self.take()
            right = self.conjunction()
            left = _either(left, right)
        return left

    def conjunction(self) -> _Condition:
        left = self.comparison()
        while self.peek() == "&&":
            self.take()
            right = self.comparison()
            left = _both(left, right)
        return left

    def comparison(self) -> _Condition:
        left = self.unary()
        while self.peek() in _COMPARE:
            op = _COMPARE[self.take()]
            left = _compare(op, left, self.unary())
        return left

    def unary(self) -> _Condition:
        token = self.take()
        if token == "!":
            operand = self.unary()
            return lambda env: int(not operand(env))
        if token == "(":
            inner = self.disjunction()
            self.take(")")
            return inner
        if token.isdigit():
            number = int(token)
            return lambda env: number
        if token == "defined":
            if self.peek() == "(":
                self.take()
                name = self.take()
                self.take(")")
            else:
                name = self.take()
            return lambda env: _is_defined(env, name)
        return lambda env: _value(env, token)
