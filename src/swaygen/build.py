"""The build step: compile sources, write `out/<effect>/` atomically, validate what was written.

Kept import-light: a build where nothing changed reads hashes and manifests only, and never
imports the compiler or the validators.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from swaygen.back import TARGET_NAMES
from swaygen.cache import BuildCache, sha256
from swaygen.diagnostics import Diagnostic, Span, SwayError

DEFAULT_SPEC_DIR = Path("spec")
DEFAULT_OUT_DIR = Path("out")
MANIFEST = "manifest.json"
GENERATED_SUFFIXES = {".hlsl", ".shader", ".vert", ".frag", ".wgsl", ".json"}


@dataclass
class SourceFailure:
    path: str
    error: SwayError


@dataclass
class BuildResult:
    manifests: list[tuple[Path, dict]] = field(default_factory=list)  # one per effect built
    failures: list[SourceFailure] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)  # files whose content changed
    unchanged: list[Path] = field(default_factory=list)
    removed: list[Path] = field(default_factory=list)
    stale: list[Path] = field(default_factory=list)  # --check: what a build would change
    cached_sources: list[str] = field(default_factory=list)  # not even parsed
    codegen_seconds: float = 0.0
    write_seconds: float = 0.0
    compiled: list = field(default_factory=list)  # CompiledEffect objects (API users)

    @property
    def file_count(self) -> int:
        return len(self.written) + len(self.unchanged)

    @property
    def variant_count(self) -> int:
        return sum(len(m["variants"]) for _p, m in self.manifests)


_EFFECT_WORD = re.compile(r"\beffect\b")
_COMMENTS = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)


def discover_sources(paths: list[Path] | None) -> list[Path]:
    """Explicit files as given; directories (default `spec/`) searched for *.sway, sorted.
    In a directory, files that define no effect are libraries and are skipped."""
    out: list[Path] = []
    for p in paths or [DEFAULT_SPEC_DIR]:
        if p.is_dir():
            out.extend(f for f in sorted(p.rglob("*.sway")) if not _is_library(f))
        elif p.exists():
            out.append(p)
        else:
            raise SwayError([Diagnostic(f"no such file or directory: {p}")])
    return out


def _is_library(path: Path) -> bool:
    """A readable text file with content but no `effect` keyword (cheap: no parse)."""
    try:
        text = path.read_text("utf-8")
    except (OSError, UnicodeDecodeError):
        return False  # let the build report it
    return bool(text.strip()) and not _EFFECT_WORD.search(_COMMENTS.sub("", text))


def write_if_changed(path: Path, data: bytes) -> bool:
    """Write through a temp file and rename, so a reader never sees a half-written file; leave
    the file (and its mtime) alone when the content is already right. Returns True if written."""
    try:
        if path.read_bytes() == data:
            return False
    except OSError:
        pass
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return True


def build(
    sources: list[Path] | None = None,
    out_dir: Path = DEFAULT_OUT_DIR,
    targets: list[str] | None = None,
    variant_filter: str | None = None,
    check: bool = False,
    use_cache: bool = True,
    on_source: Callable[[str], None] | None = None,
) -> BuildResult:
    """Compile and write every effect; a failing source does not stop the others and leaves its
    previous output untouched. With `check`, write nothing and list in `stale` what would change."""
    targets = list(targets) if targets else list(TARGET_NAMES)
    unknown = [t for t in targets if t not in TARGET_NAMES]
    if unknown:
        hint = "targets: " + ", ".join(TARGET_NAMES)
        raise SwayError([Diagnostic(f"unknown target `{unknown[0]}`", hint=hint)])
    out_dir = Path(out_dir)
    cache = BuildCache.load(out_dir) if use_cache else BuildCache(out_dir)
    key = BuildCache.source_key(targets, variant_filter)
    full = variant_filter is None and len(targets) == len(TARGET_NAMES)
    result = BuildResult()
    built_effects: dict[str, str] = {}  # effect name -> source
    failed_sources: set[str] = set()
    discovered = discover_sources(sources)
    for src in discovered:
        name = src.as_posix()
        if on_source:
            on_source(name)
        entry = cache.fresh(name, key)
        if entry is not None:
            result.cached_sources.append(name)
            result.unchanged.extend(out_dir / p for p in entry["outputs"])
            for effect in entry["effects"]:
                built_effects[effect] = name
                m = out_dir / effect / MANIFEST
                result.manifests.append((m, json.loads(m.read_text("utf-8"))))
            continue
        t0 = time.perf_counter()
        try:
            compiled, deps = _compile(src, targets, variant_filter)
            _check_unique(compiled, built_effects, name)
        except SwayError as exc:
            result.failures.append(SourceFailure(name, exc))
            failed_sources.add(name)
            result.codegen_seconds += time.perf_counter() - t0
            continue
        result.codegen_seconds += time.perf_counter() - t0
        t1 = time.perf_counter()
        outputs: dict[str, str] = {}
        for ce in compiled:
            built_effects[ce.name] = name
            manifest = ce.manifest()
            folder = out_dir / ce.name
            result.manifests.append((folder / MANIFEST, manifest))
            for path, data in _effect_files(ce, folder, manifest).items():
                outputs[path.relative_to(out_dir).as_posix()] = sha256(data)
                _emit(path, data, result, check)
            if full:
                _prune(folder, {out_dir / p for p in outputs}, result, check)
        result.compiled.extend(compiled)
        if not check:
            cache.record(name, key, deps, [ce.name for ce in compiled], outputs)
        result.write_seconds += time.perf_counter() - t1
    if full and not sources:
        _prune_removed_effects(out_dir, built_effects, failed_sources, result, check)
    if not check and use_cache:
        cache.save()
    return result


def _compile(src: Path, targets: list[str], variant_filter: str | None):
    from swaygen.compiler import compile_program
    from swaygen.front.loader import load_program

    program = load_program(src)
    compiled = compile_program(program, targets, variant_filter)
    if not compiled:
        raise SwayError(
            [
                Diagnostic(
                    "this file defines no effect",
                    Span(src.as_posix(), 1, 1, 1, 2),
                    hint="an effect file needs `effect NAME { ... displace = ... }`",
                )
            ],
            program.sources,
        )
    deps = {display: sha256(text.encode("utf-8")) for display, text in program.sources.items()}
    return compiled, deps


def _check_unique(compiled, built: dict[str, str], source: str) -> None:
    for ce in compiled:
        if ce.name in built:
            raise SwayError(
                [
                    Diagnostic(
                        f"effect `{ce.name}` is also defined in {built[ce.name]}",
                        ce.effect.span,
                        hint="effect names name output folders: they must be unique",
                    )
                ],
                ce.effect.sources,
            )


def _effect_files(ce, folder: Path, manifest: dict) -> dict[Path, bytes]:
    files: dict[Path, bytes] = {}
    for cv in ce.variants:
        for stages in cv.files.values():
            for fname, text in stages.values():
                files[folder / fname] = text.encode("utf-8")
    # The manifest comes last: a reader that sees the new manifest finds the files it names.
    files[folder / MANIFEST] = (json.dumps(manifest, indent=2) + "\n").encode("utf-8")
    return files


def _emit(path: Path, data: bytes, result: BuildResult, check: bool) -> None:
    if check:
        try:
            same = path.read_bytes() == data
        except OSError:
            same = False
        (result.unchanged if same else result.stale).append(path)
        return
    (result.written if write_if_changed(path, data) else result.unchanged).append(path)


def _prune(folder: Path, wanted: set[Path], result: BuildResult, check: bool) -> None:
    """Remove files a previous build wrote for variants that no longer exist."""
    if not folder.is_dir():
        return
    for old in sorted(folder.iterdir()):
        if old.is_file() and old not in wanted and old.suffix in GENERATED_SUFFIXES:
            if check:
                result.stale.append(old)
            else:
                old.unlink()
                result.removed.append(old)


def _prune_removed_effects(
    out_dir: Path, built: dict[str, str], failed: set[str], result: BuildResult, check: bool
) -> None:
    """Remove output folders of effects whose source is gone or no longer defines them."""
    if not out_dir.is_dir():
        return
    for folder in sorted(p for p in out_dir.iterdir() if p.is_dir()):
        try:
            manifest = json.loads((folder / MANIFEST).read_text("utf-8"))
        except (OSError, ValueError):
            continue  # not ours
        if not str(manifest.get("generator", "")).startswith("swaygen"):
            continue
        if folder.name in built or manifest.get("source") in failed:
            continue
        if check:
            result.stale.append(folder)
        else:
            shutil.rmtree(folder)
            result.removed.append(folder)


def load_manifests(out_dir: Path) -> list[tuple[Path, dict]]:
    """Every `<effect>/manifest.json` under out_dir, sorted by path."""
    found = []
    for m in sorted(out_dir.rglob(MANIFEST)):
        try:
            found.append((m, json.loads(m.read_text("utf-8"))))
        except (OSError, ValueError) as exc:
            raise SwayError([Diagnostic(f"cannot read {m}: {exc}")]) from None
    return found


@dataclass(frozen=True)
class JobSpec:
    """One validation job (a variant's files for one target), before the validators load."""

    target: str
    files: dict[str, Path]
    entries: dict[str, str]
    label: str


def validation_specs(manifests: list[tuple[Path, dict]]) -> list[JobSpec]:
    """One validation job per variant and target, from manifests alone."""
    specs = []
    for mpath, manifest in manifests:
        folder = mpath.parent
        for v in manifest["variants"]:
            for target, files in v["files"].items():
                stages = files if isinstance(files, dict) else {"module": files}
                entries = v.get("entry_points", {}).get(target, {})
                specs.append(
                    JobSpec(
                        target=target,
                        files={k: folder / f for k, f in stages.items()},
                        entries={k: e for k, e in entries.items() if k in ("vertex", "fragment")},
                        label=v["name"],
                    )
                )
    return specs


def validation_jobs(manifests: list[tuple[Path, dict]]):
    """The validator's jobs for every variant and target named by the manifests."""
    from swaygen.validate import ValidationJob

    return [
        ValidationJob(target=s.target, files=s.files, entries=s.entries, label=s.label)
        for s in validation_specs(manifests)
    ]
