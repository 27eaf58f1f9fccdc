"""`--variant`: a name glob (`*_blend_*`) or `axis=value` terms (`alpha=blend,players=4`).

Parsed once, before any source is compiled, so a malformed filter is one error and not one per
source. Import-light: the command line checks it before deciding whether to compile anything.
"""

from __future__ import annotations

from swaygen.diagnostics import Diagnostic, SwayError

HINT = "use a name glob ('*_blend_*') or axis=value terms ('alpha=blend,players=4')"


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
