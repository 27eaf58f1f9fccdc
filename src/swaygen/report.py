"""Diagnostics as documents for CI: `--format json` and `--format sarif` (SARIF 2.1.0).

The command line renders each Diagnostic on the terminal and adds the same object to a
Report; at the end the Report becomes one document. Both formats are a single JSON document
(not JSON Lines): a run with no diagnostics is still a valid document (`[]`, a SARIF log with no
results), and a run killed half-way leaves no document that parses as complete.

JSON: an array, one object per diagnostic, in the order the terminal showed them:
    {"severity", "tool", "path", "line", "column", "end_line", "end_column", "message", "hint",
     "emitted"}
`path`..`end_column` are the .sway source span (null when there is none); `emitted` is
{"path", "line", "column"} where a validator (`tool`) found it in an emitted file, else null.

SARIF: one run; located diagnostics are results (at the .sway span, with the emitted file as a
related location), the rest (about the build itself: a missing validator, a cache that cannot
be written) are the invocation's toolExecutionNotifications. Relative paths are URIs relative
to %SRCROOT%, the folder swaygen ran in.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from urllib.parse import quote

from swaygen.diagnostics import Diagnostic, FileLine, Span
from swaygen.version import __version__

FORMATS = ("text", "json", "sarif")
SARIF_SCHEMA = (
    "https://docs.oasis-open.org/sarif/sarif/v2.1.0/errata01/os/schemas/sarif-schema-2.1.0.json"
)
SRCROOT = "%SRCROOT%"

# Who produces diagnostics: one SARIF rule each (reportingDescriptor), so CI can group them.
# swaygen's own; every validator of every target describes its own (Validator.tools).
TOOLS = {
    "swaygen": "the .sway front end and checker (syntax, names, types, ranges) and the build",
    "input": "reading an emitted file for validation",
}


def tool_descriptions() -> dict[str, str]:
    """Tool name -> description: swaygen's own, and those of the registry's validators."""
    from swaygen.targets import REGISTRY

    found = dict(TOOLS)
    for target in REGISTRY:
        for validator in target.all_validators():
            for tool, text in validator.tools.items():
                found.setdefault(tool, text)
    return found


_LEVEL = {"error": "error", "warning": "warning", "note": "note"}


@dataclass
class Report:
    """The diagnostics of one command, in the order they were shown."""

    diagnostics: list[Diagnostic] = field(default_factory=list)

    def add(self, diagnostic: Diagnostic) -> None:
        self.diagnostics.append(diagnostic)

    def document(self, fmt: str, exit_code: int, base: Path | None = None) -> str:
        """The `fmt` ('json' or 'sarif') document, as UTF-8 text ending in a newline."""
        data = self.json() if fmt == "json" else self.sarif(exit_code, base or Path.cwd())
        return json.dumps(data, indent=2, ensure_ascii=False) + "\n"

    def json(self) -> list[dict]:
        return [_json(d) for d in self.diagnostics]

    def sarif(self, exit_code: int, base: Path) -> dict:
        base = Path(os.path.abspath(base))
        tools = list(dict.fromkeys(d.tool for d in self.diagnostics if _location(d)))
        rules = {tool: i for i, tool in enumerate(tools)}
        results, notifications = [], []
        for d in self.diagnostics:
            where = _location(d)
            if where is None:
                notifications.append({"level": _LEVEL[d.severity], "message": _message(d)})
                continue
            result = {
                "ruleId": d.tool,
                "ruleIndex": rules[d.tool],
                "level": _LEVEL[d.severity],
                "message": _message(d),
                "locations": [_physical(where, base)],
            }
            if d.span is not None and d.emitted is not None:
                related = _physical(d.emitted, base)
                related["id"] = 1
                related["message"] = {"text": f"found here by {d.tool} (emitted file)"}
                result["relatedLocations"] = [related]
            if d.hint:
                result["properties"] = {"hint": d.hint}
            results.append(result)
        # errors with no place (a missing validator, an internal error) are the run's own failures
        failed = any(n["level"] == "error" for n in notifications)
        invocation: dict = {"executionSuccessful": not failed, "exitCode": exit_code}
        if notifications:
            invocation["toolExecutionNotifications"] = notifications
        described = tool_descriptions() if tools else {}
        driver: dict = {
            "name": "swaygen",
            "version": __version__,
            "semanticVersion": __version__,
            "rules": [
                {
                    "id": tool,
                    "name": _rule_name(tool),
                    "shortDescription": {"text": f"A message from {described.get(tool, tool)}."},
                }
                for tool in tools
            ],
        }
        home = _home_page()
        if home:
            driver["informationUri"] = home
        return {
            "$schema": SARIF_SCHEMA,
            "version": "2.1.0",
            "runs": [
                {
                    "tool": {"driver": driver},
                    "invocations": [invocation],
                    "originalUriBaseIds": {SRCROOT: {"uri": base.as_uri() + "/"}},
                    "columnKind": "unicodeCodePoints",
                    "results": results,
                }
            ],
        }


def _json(d: Diagnostic) -> dict:
    s = d.span
    return {
        "severity": d.severity,
        "tool": d.tool,
        "path": s.path if s else None,
        "line": s.line if s else None,
        "column": s.column if s else None,
        "end_line": s.end_line if s else None,
        "end_column": s.end_column if s else None,
        "message": d.message,
        "hint": d.hint,
        "emitted": (
            {"path": d.emitted.path, "line": d.emitted.line, "column": d.emitted.column}
            if d.emitted
            else None
        ),
    }


def _location(d: Diagnostic) -> Span | FileLine | None:
    """Where CI should show `d`: the .sway span, else the emitted file, else nowhere."""
    return d.span if d.span is not None else d.emitted


def _message(d: Diagnostic) -> dict:
    return {"text": d.message + (f"\nhint: {d.hint}" if d.hint else "")}


def _physical(where: Span | FileLine, base: Path) -> dict:
    physical: dict = {"artifactLocation": _artifact(where.path, base)}
    if isinstance(where, Span):
        # SARIF's endColumn is exclusive, as Span's is; an empty span is an insertion point
        end = (where.end_line, where.end_column)
        if end < (where.line, where.column):
            end = (where.line, where.column)
        physical["region"] = {
            "startLine": where.line,
            "startColumn": where.column,
            "endLine": end[0],
            "endColumn": end[1],
        }
    elif where.line is not None:
        physical["region"] = {"startLine": where.line}
        if where.column is not None:
            physical["region"]["startColumn"] = where.column
    return {"physicalLocation": physical}


def _artifact(path: str, base: Path) -> dict:
    """A relative URI under %SRCROOT% where the file is under `base`, else an absolute one.
    A `<library>` path is the .sway file shipped in the package."""
    from swaygen.validate.sourcemap import source_file

    named = source_file(path)
    if named is None:  # a library this swaygen does not ship
        return {"uri": quote(path)}
    file = Path(os.path.abspath(base / named))  # not resolve(): a link keeps its own path
    try:
        return {"uri": quote(file.relative_to(base).as_posix()), "uriBaseId": SRCROOT}
    except ValueError:
        return {"uri": file.as_uri()}


def _rule_name(tool: str) -> str:
    """SARIF rule names are PascalCase identifiers: 'spirv-val' -> 'SpirvVal'."""
    return "".join(part.capitalize() for part in tool.replace("_", "-").split("-"))


def _home_page() -> str | None:
    """The package's home page, when its metadata names one (informationUri is optional)."""
    try:
        meta = metadata.metadata("swaygen")
    except metadata.PackageNotFoundError:
        return None
    for entry in meta.get_all("Project-URL") or []:
        label, _, url = entry.partition(",")
        if label.strip().lower() in ("homepage", "home", "source", "repository"):
            return url.strip()
    return meta.get("Home-page") or None
