"""Plain dataclasses for parsed effect sources. Every node keeps the span it came from."""

from __future__ import annotations

from dataclasses import dataclass, field

from swaygen.diagnostics import Span


# ---- expressions ----
@dataclass
class Expr:
    span: Span


@dataclass
class Number(Expr):
    value: float
    is_int: bool


@dataclass
class Name(Expr):
    name: str


@dataclass
class Unary(Expr):
    op: str  # '-'
    operand: Expr


@dataclass
class Binary(Expr):
    op: str  # '+', '-', '*', '/', or a comparison: '<', '>', '<=', '>=', '==', '!='
    left: Expr
    right: Expr


@dataclass
class Call(Expr):
    func: str
    func_span: Span
    args: list[Expr]


@dataclass
class Field(Expr):
    """`value.xyz`: a swizzle (the only field access the language has)."""

    value: Expr
    name: str
    name_span: Span


@dataclass
class Index(Expr):
    value: Expr
    index: Expr


@dataclass
class Let:
    name: str
    value: Expr
    span: Span


@dataclass
class Block:
    lets: list[Let]
    result: Expr


@dataclass
class Sum(Expr):
    """`sum i in players { ... }`: a loop over a variant-sized axis."""

    var: str
    axis: str
    axis_span: Span
    body: Block


# ---- declarations ----
@dataclass
class TypeRef:
    name: str
    array_axis: str | None
    span: Span


@dataclass
class TermParam:
    name: str
    type: TypeRef
    span: Span


@dataclass
class TermTier:
    """`tier cheap of wind_mode`: the term is another term's form at a quality tier."""

    tier: str
    of: str
    span: Span


@dataclass
class TermDef:
    name: str
    params: list[TermParam]
    result: TypeRef
    body: Block
    span: Span
    path: str
    tier: TermTier | None = None


@dataclass
class ChannelBind:
    name: str
    attribute: str
    component: str
    span: Span


@dataclass
class LayoutDef:
    name: str
    channels: list[ChannelBind]
    span: Span


@dataclass
class UseLayout:
    name: str
    span: Span


@dataclass
class SamplerOption:
    """`filter linear` or `wrap clamp` after a texture parameter's default."""

    key: str  # 'filter' | 'wrap'
    value: str  # as written (checked by the IR)
    value_span: Span
    span: Span


@dataclass
class Param:
    name: str
    type: TypeRef
    default: Expr
    range: tuple[Expr, Expr] | None
    semantic: str | None
    span: Span
    doc: str | None = None  # what the value means, for the manifest
    sampler: list[SamplerOption] = field(default_factory=list)  # texture parameters only


@dataclass
class Input:
    name: str
    type: TypeRef
    semantic: str | None
    span: Span
    doc: str | None = None


@dataclass
class Axis:
    name: str
    values: list[str | int]
    span: Span


@dataclass
class Displace:
    value: Expr
    span: Span


@dataclass
class FragmentOutput:
    """`coverage = expr` or `shade = expr`: a fragment-stage output (ir/fragment.py)."""

    name: str  # 'coverage' | 'shade'
    value: Expr
    span: Span


@dataclass
class Normals:
    method: str  # 'keep' | 'finite_difference' (checked by the IR)
    epsilon: Expr | None
    span: Span


@dataclass
class FieldDef:
    """`field NAME: TYPE size N extent E focus F { init = I  let ...;  update = U }`."""

    name: str
    type: TypeRef
    size: int
    size_span: Span
    extent: Expr
    focus: Expr
    doc: str | None
    init: Expr
    lets: list[Let]
    update: Expr
    span: Span


@dataclass
class EffectDef:
    name: str
    span: Span
    path: str
    layouts: list[UseLayout] = field(default_factory=list)
    channels: list[ChannelBind] = field(default_factory=list)
    params: list[Param] = field(default_factory=list)
    inputs: list[Input] = field(default_factory=list)
    axes: list[Axis] = field(default_factory=list)
    lets: list[Let] = field(default_factory=list)
    displace: list[Displace] = field(default_factory=list)
    normals: list[Normals] = field(default_factory=list)
    fields: list[FieldDef] = field(default_factory=list)
    fragment: list[FragmentOutput] = field(default_factory=list)


@dataclass
class Import:
    target: str  # a library name (`std`) or a quoted relative path
    is_path: bool
    span: Span


@dataclass
class Module:
    path: str
    imports: list[Import]
    terms: list[TermDef]
    layouts: list[LayoutDef]
    effects: list[EffectDef]
