"""`--variant`: a name glob (`*_blend_*`) or `axis=value` terms (`alpha=blend,players=4`).

Parsed once (`parse_filter`, into a `VariantFilter`), before any source is compiled, so a
malformed filter is one error and not one per source. Import-light: the command line parses
it before deciding whether to compile anything. A filter that selects nothing is one error too
(`require_match`), the same for every command that takes it, saying what the effects have:
axes, sizes, variant names.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swaygen.diagnostics import Diagnostic, SwayError, did_you_mean

if TYPE_CHECKING:
    from swaygen.ir.effect import EffectIR, Variant

HINT = "use a name glob ('*_blend_*') or axis=value terms ('alpha=blend,players=4')"
SHOWN_NAMES = 12  # variant names listed in a hint, then "and N more"


@dataclass(frozen=True)
class VariantFilter:
    """A parsed `--variant`: `text` as given, and its `axis=value` terms (None: a name glob).
    Made once (`parse_filter`), then handed on: selecting variants and saying what matched
    nothing read it, never the text again. The empty filter selects every variant and is false,
    as the empty string was."""

    text: str
    terms: tuple[tuple[str, str], ...] | None = None

    @classmethod
    def parse(cls, text: str) -> VariantFilter:
        """Raises SwayError for a malformed term."""
        return cls(text, None if (terms := filter_terms(text)) is None else tuple(terms.items()))

    def __bool__(self) -> bool:
        return bool(self.text)

    def __str__(self) -> str:
        return self.text

    @property
    def wanted(self) -> dict[str, str] | None:
        """The terms as a dict (None for a glob)."""
        return None if self.terms is None else dict(self.terms)

    def select(self, variants: list[Variant]) -> list[Variant]:
        """The variants this filter selects: a glob on the name, or every term matching (a term
        on an axis a variant does not have does not match it)."""
        if not self.text:
            return variants
        if self.terms is None:
            return [v for v in variants if fnmatch.fnmatchcase(v.name, self.text)]
        return [v for v in variants if all(_value(v, k) == val for k, val in self.terms)]


def parse_filter(value: str | VariantFilter | None) -> VariantFilter | None:
    """A filter as the API and the command line take it (text, or already parsed) -> parsed
    (None: no filter). Raises SwayError for a malformed term."""
    if value is None or isinstance(value, VariantFilter):
        return value
    return VariantFilter.parse(value)


def filter_terms(pattern: str | None) -> dict[str, str] | None:
    """`axis=value` terms as a dict, None for a glob (or no filter); raises SwayError for a
    malformed term."""
    if not pattern or "=" not in pattern:
        return None
    wanted: dict[str, str] = {}
    for part in pattern.split(","):
        key, sep, val = part.partition("=")
        if not sep or not key.strip() or not val.strip():
            raise SwayError([Diagnostic(f"bad variant filter term `{part}`", hint=HINT)])
        wanted[key.strip()] = val.strip()
    return wanted


def select_variants(variants: list[Variant], pattern: str | VariantFilter | None) -> list[Variant]:
    """Filter variants: a glob on the name (`*_blend_*`) or `axis=value` terms joined by commas
    (`alpha=blend,players=4`). A term on an axis a variant does not have does not match it."""
    if not pattern:
        return variants
    return parse_filter(pattern).select(variants)


def _value(variant: Variant, axis: str) -> str | None:
    if axis == "alpha":
        return variant.alpha
    if axis == "quality":
        return variant.quality
    size = dict(variant.sizes).get(axis)
    return None if size is None else str(size)


def require_match(pattern: str | VariantFilter | None, effects: Sequence[EffectIR]) -> None:
    """Raise SwayError (`no_match`) when `pattern` selects no variant of any of `effects`."""
    if pattern and not any(select_variants(e.variants(), pattern) for e in effects):
        raise SwayError([no_match(pattern, effects)])


def no_match(pattern: str | VariantFilter, effects: Sequence[EffectIR]) -> Diagnostic:
    """The error for a filter that selects no variant of `effects`: an unknown axis (with a
    did-you-mean), a value no variant has (with the values there are), or else the names."""
    parsed = parse_filter(pattern)
    pattern = parsed.text
    where = f"`--variant {pattern}`"
    wanted = parsed.wanted
    values: dict[str, dict[str, None]] = {"alpha": {}}  # axis -> its values, as ordered sets
    for e in effects:
        values["alpha"].update(dict.fromkeys(e.alpha_modes))
        if e.quality != ["full"]:  # declared (every variant of the others is `full`)
            values.setdefault("quality", {}).update(dict.fromkeys(e.quality))
        for axis, sizes in e.axes.items():
            values.setdefault(axis, {}).update(dict.fromkeys(str(n) for n in sizes))
    if wanted is not None and effects:
        for axis in wanted:
            if axis not in values:
                close = did_you_mean(axis, set(values))
                known = "axes: " + ", ".join(values)
                return Diagnostic(
                    f"unknown variant axis `{axis}` in {where}",
                    hint=_hint(close, known),
                )
        for axis, val in wanted.items():
            if val not in values[axis]:
                there = list(values[axis]) if axis == "alpha" else sorted(values[axis], key=int)
                close = did_you_mean(val, set(there)) if axis == "alpha" else None
                known = f"{axis}: {', '.join(there)}"
                return Diagnostic(
                    f"no variant has {axis}={val} ({where})",
                    hint=_hint(close, known),
                )
    names = [v.name for e in effects for v in e.variants()]
    if not names:
        return Diagnostic(f"no variant matches {where}")
    shown = ", ".join(names[:SHOWN_NAMES])
    if len(names) > SHOWN_NAMES:
        shown += f" and {len(names) - SHOWN_NAMES} more"
    close = did_you_mean(pattern, set(names)) if wanted is None else None
    known = f"variants: {shown}"
    return Diagnostic(f"no variant matches {where}", hint=_hint(close, known))


def _hint(close: str | None, known: str) -> str:
    """What there is, after the did-you-mean where there is one."""
    return f"{close} {known}" if close else known
