"""The build step: compile sources, write `out/<effect>/` atomically, validate what was written."""

from __future__ import annotations

import json
import os
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from swaygen.compiler import CompiledEffect, check_targets, compile_file
from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.front.loader import load_program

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
    effects: list[CompiledEffect] = field(default_factory=list)
    failures: list[SourceFailure] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)  # files whose content changed
    unchanged: list[Path] = field(default_factory=list)
    removed: list[Path] = field(default_factory=list)
    codegen_seconds: float = 0.0
    write_seconds: float = 0.0

    @property
    def file_count(self) -> int:
        return len(self.written) + len(self.unchanged)


def discover_sources(paths: list[Path] | None) -> list[Path]:
    """Explicit files as given; directories (default `spec/`) searched for *.sway, sorted.
    In a directory, files that define no effect are libraries and are skipped."""
    if not paths:
        paths = [DEFAULT_SPEC_DIR]
    out: list[Path] = []
    for p in paths:
        if p.is_dir():
            for f in sorted(p.rglob("*.sway")):
                if _defines_effect(f):
                    out.append(f)
        elif p.exists():
            out.append(p)
        else:
            raise SwayError([Diagnostic(f"no such file or directory: {p}")])
    return out


def _defines_effect(path: Path) -> bool:
    try:
        return bool(load_program(path).root.effects) or not path.read_text("utf-8").strip()
    except (SwayError, OSError, UnicodeDecodeError):
        return True  # let the build report it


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
    on_effect: Callable[[str], None] | None = None,
) -> BuildResult:
    """Compile and write every effect. A failing source does not stop the others."""
    targets = check_targets(targets)
    result = BuildResult()
    t0 = time.perf_counter()
    for src in discover_sources(sources):
        try:
            compiled = compile_file(src, targets, variant_filter)
        except SwayError as exc:
            result.failures.append(SourceFailure(str(src), exc))
            continue
        if not compiled:
            err = SwayError([Diagnostic(f"{src}: defines no effect")])
            result.failures.append(SourceFailure(str(src), err))
            continue
        result.effects.extend(compiled)
        if on_effect:
            for ce in compiled:
                on_effect(ce.name)
    result.codegen_seconds = time.perf_counter() - t0
    names: dict[str, str] = {}
    for ce in result.effects:
        if ce.name in names:
            err = SwayError(
                [
                    Diagnostic(
                        f"effect `{ce.name}` is defined in {names[ce.name]} and {ce.effect.path}"
                    )
                ]
            )
            result.failures.append(SourceFailure(ce.effect.path, err))
        names[ce.name] = ce.effect.path
    t1 = time.perf_counter()
    full = variant_filter is None and len(targets) == len(check_targets(None))
    for ce in result.effects:
        _write_effect(ce, out_dir / ce.name, result, prune=full)
    result.write_seconds = time.perf_counter() - t1
    return result


def _write_effect(ce: CompiledEffect, folder: Path, result: BuildResult, prune: bool) -> None:
    wanted: dict[Path, bytes] = {}
    for cv in ce.variants:
        for stages in cv.files.values():
            for fname, text in stages.values():
                wanted[folder / fname] = text.encode("utf-8")
    manifest = json.dumps(ce.manifest(), indent=2, sort_keys=False) + "\n"
    # The manifest is written last: a reader that sees it can rely on the files it names.
    wanted[folder / MANIFEST] = manifest.encode("utf-8")
    for path, data in wanted.items():
        (result.written if write_if_changed(path, data) else result.unchanged).append(path)
    if prune and folder.is_dir():
        for old in sorted(folder.iterdir()):
            if old.is_file() and old not in wanted and old.suffix in GENERATED_SUFFIXES:
                old.unlink()
                result.removed.append(old)


def load_manifests(out_dir: Path) -> list[tuple[Path, dict]]:
    """Every `<effect>/manifest.json` under out_dir, sorted by path."""
    found = []
    for m in sorted(out_dir.rglob(MANIFEST)):
        try:
            found.append((m, json.loads(m.read_text("utf-8"))))
        except (OSError, ValueError) as exc:
            raise SwayError([Diagnostic(f"cannot read {m}: {exc}")]) from None
    return found


def validation_jobs(manifests: list[tuple[Path, dict]]):
    """One validation job per variant and target, from manifests alone."""
    from swaygen.validate import ValidationJob

    jobs = []
    for mpath, manifest in manifests:
        folder = mpath.parent
        for v in manifest["variants"]:
            for target, files in v["files"].items():
                stages = files if isinstance(files, dict) else {"module": files}
                entries = v.get("entry_points", {}).get(target, {})
                jobs.append(
                    ValidationJob(
                        target=target,
                        files={k: folder / f for k, f in stages.items()},
                        entries={k: e for k, e in entries.items() if k in ("vertex", "fragment")},
                        label=v["name"],
                    )
                )
    return jobs
