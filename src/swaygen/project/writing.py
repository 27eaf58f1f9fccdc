"""Writing one source's effect folders (staged, then swapped in together), or reusing a fresh
source's files as the cache found them."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from swaygen.bounded import read_json
from swaygen.diagnostics import Diagnostic, Span, SwayError, source_lines
from swaygen.project.cache import BuildCache, sha256
from swaygen.project.fileio import StagedFolder, fix_private_modes, plan_folder
from swaygen.project.manifests import MANIFEST, Manifests, effect_files, merge_manifest
from swaygen.project.messages import shown_file
from swaygen.project.outputs import owned_files, refuse_foreign
from swaygen.project.result import BuildResult

if TYPE_CHECKING:
    from swaygen.compiler import CompiledEffect


def reuse(
    entry: dict, name: str, out_dir: Path, result: BuildResult, on_disk: Manifests
) -> list[Path]:
    """A source found fresh in the cache: its files are already right (`fresh` just hashed
    them). Returns them: the caller fixes their modes (`fix_private_modes`) all at once."""
    result.cached_sources.append(name)
    if entry.get("warnings"):  # the compile's warnings, said again as that build said them
        result.warnings.append(replayed_warnings(entry["warnings"]))
    paths = [out_dir / p for p in entry["outputs"]]
    result.unchanged.extend(paths)
    result.outputs.extend(paths)
    result.deps.extend(entry["deps"])
    for effect in entry["effects"]:
        m = out_dir / effect / MANIFEST
        data = on_disk.read(m)
        if data is None:  # gone or damaged since `fresh` hashed it: fail as reading it fails
            data = read_json(m)
        result.manifests.append((m, data))
        digest = entry["outputs"].get(f"{effect}/{MANIFEST}")
        if digest is not None:
            result.manifest_digests[m] = digest
    return paths


def warnings_entry(effects: list[CompiledEffect]) -> list[dict]:
    """The compile's warnings as the cache keeps them for a build that reuses the source:
    each with its place and the source line it shows."""
    out = []
    for ce in effects:
        for d in ce.warnings:
            s = d.span
            line = None
            if s is not None:
                lines = source_lines(ce.effect.sources.get(s.path, ""))
                line = lines[s.line - 1] if 1 <= s.line <= len(lines) else None
            out.append(
                {
                    "message": d.message,
                    "severity": d.severity,
                    "hint": d.hint,
                    "span": None
                    if s is None
                    else [s.path, s.line, s.column, s.end_line, s.end_column],
                    "line": line,
                }
            )
    return out


def replayed_warnings(entries: list[dict]) -> SwayError:
    """warnings_entry's warnings as the compile reported them (each source line at its place)."""
    shown: dict[str, dict[int, str]] = {}
    diagnostics = []
    for w in entries:
        span = None
        if w["span"] is not None:
            span = Span(*w["span"])
            if w["line"] is not None:
                shown.setdefault(span.path, {})[span.line] = w["line"]
        diagnostics.append(Diagnostic(w["message"], span, w["hint"], w["severity"]))
    sources = {
        path: "\n".join(lines.get(k, "") for k in range(1, max(lines) + 1))
        for path, lines in shown.items()
    }
    return SwayError(diagnostics, sources)


def write_source(
    ident: str,
    compiled: tuple[list[CompiledEffect], dict[str, str]],
    out_dir: Path,
    cache: BuildCache,
    key: str,
    result: BuildResult,
    full: bool,
    check: bool,
    on_disk: Manifests,
) -> None:
    """All of one source's effect folders are staged before any becomes visible; any error
    while staging discards them all, so the previous output stays complete."""
    effects, deps = compiled
    result.deps.extend(deps)
    for ce in effects:
        if ce.warnings:
            result.warnings.append(SwayError(ce.warnings, ce.effect.sources))
    outputs: dict[str, str] = {}
    plans = []
    for ce in effects:
        if not ce.variants:
            continue  # the variant filter selected nothing of this effect
        folder = out_dir / ce.name
        if folder.exists() and not folder.is_dir():
            raise SwayError(
                [
                    Diagnostic(
                        f"{shown_file(folder)} exists and is not a folder: cannot write {ce.name}"
                    )
                ]
            )
        manifest = {**ce.manifest(), "owner": ident}
        if not full:
            manifest = merge_manifest(
                folder / MANIFEST, manifest, [v.name for v in ce.effect.variants()]
            )
        files = effect_files(ce, manifest)
        owned = owned_files(folder, cache, on_disk)
        refuse_foreign(folder, files, owned)
        for name, data in files.items():
            outputs[f"{ce.name}/{name}"] = sha256(data)
        plans.append((folder, manifest, files, owned if full else set()))
    staged: list[StagedFolder] = []
    changes = []
    if check:
        changes = [plan_folder(folder, files, prune) for folder, _m, files, prune in plans]
    else:
        try:
            for folder, _m, files, prune in plans:
                staged.append(StagedFolder(folder, files, prune))
        except BaseException:
            for s in staged:
                s.discard()
            raise
        # Commits are swaps, which fail only on a broken file system; should one fail, the
        # folders not yet swapped keep their old set and their stages are discarded.
        for k, s in enumerate(staged):
            try:
                changes.append(s.commit())
            except BaseException:
                for rest in staged[k + 1 :]:
                    rest.discard()
                raise
    for (folder, manifest, _f, _p), change in zip(plans, changes, strict=True):
        result.manifests.append((folder / MANIFEST, manifest))
        if not check:
            result.manifest_digests[folder / MANIFEST] = outputs[f"{folder.name}/{MANIFEST}"]
        result.outputs.extend([*change.written, *change.unchanged])
        result.unchanged.extend(change.unchanged)
        if check:
            result.stale.extend(change.written + change.removed)
        else:
            result.written.extend(change.written)
            result.removed.extend(change.removed)
            fix_private_modes(change.unchanged)
    result.compiled.extend(effects)
    if not check:
        names = [ce.name for ce in effects if ce.variants]
        cache.record(ident, key, deps, names, outputs, warnings_entry(effects))
