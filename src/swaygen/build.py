"""The build step: compile sources, write `out/<effect>/` atomically, validate what was written.

Kept import-light: a build where nothing changed reads hashes and manifests only, and never
imports the compiler or the validators.
"""

from __future__ import annotations

import json
import re
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

from swaygen.cache import BuildCache, sha256
from swaygen.diagnostics import Diagnostic, Span, SwayError
from swaygen.fileio import write_if_changed
from swaygen.front.roots import project_roots
from swaygen.targets import REGISTRY, TARGET_NAMES, normalize_targets

DEFAULT_SPEC_DIR = Path("spec")
DEFAULT_OUT_DIR = Path("out")
MANIFEST = "manifest.json"
# What a previous build may have written (pruned when its variant is gone).
GENERATED_SUFFIXES = (*(s for t in REGISTRY for s in t.suffixes), ".json")


@dataclass
class SourceFailure:
    path: str
    error: SwayError


@dataclass
class BuildResult:
    manifests: list[tuple[Path, dict]] = field(default_factory=list)  # one per effect built
    failures: list[SourceFailure] = field(default_factory=list)
    warnings: list[SwayError] = field(default_factory=list)  # per source, never fatal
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


_EFFECT_DEF = re.compile(r"^\s*effect\s+[A-Za-z_]", re.M)
_COMMENTS = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)


def discover_sources(paths: list[Path] | None) -> list[Path]:
    """Explicit files as given; directories (default `spec/`) searched for *.sway, sorted.
    In a directory, files that define no effect are libraries and are skipped."""
    out: list[Path] = []
    seen: set[Path] = set()
    for p in paths or [DEFAULT_SPEC_DIR]:
        if p.is_dir():
            found = [f for f in sorted(p.rglob("*.sway")) if not _is_library(f)]
        elif p.exists():
            found = [p]
        else:
            raise SwayError([Diagnostic(f"no such file or directory: {p}")])
        for f in found:
            if f.resolve() not in seen:  # the same file named twice is built once
                seen.add(f.resolve())
                out.append(f)
    return out


def _is_library(path: Path) -> bool:
    """A readable text file with content but no `effect` keyword (cheap: no parse)."""
    try:
        text = path.read_text("utf-8")
    except (OSError, UnicodeDecodeError):
        return False  # let the build report it
    return bool(text.strip()) and not _EFFECT_DEF.search(_COMMENTS.sub("", text))


def build(
    sources: list[Path] | None = None,
    out_dir: Path = DEFAULT_OUT_DIR,
    targets: list[str] | None = None,
    variant_filter: str | None = None,
    check: bool = False,
    use_cache: bool = True,
    include: list[Path] | None = None,
) -> BuildResult:
    """Compile and write every effect; a failing source does not stop the others and leaves its
    previous output untouched. With `check`, write nothing and list in `stale` what would change.

    Runs in three phases, so that nothing is written until every effect's name is known:
    compile (or find fresh in the cache), check that effect names are unique, write.

    Imports may read the folders of `sources` (default `spec/`) and the `include` folders."""
    targets = normalize_targets(targets)
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise SwayError([Diagnostic(f"output folder {out_dir} exists and is not a folder")])
    cache = BuildCache.load(out_dir) if use_cache else BuildCache(out_dir)
    roots = project_roots(sources or [DEFAULT_SPEC_DIR], include or [])
    key = BuildCache.source_key(targets, variant_filter, [str(r) for r in roots])
    full = variant_filter is None and set(targets) == set(TARGET_NAMES)
    result = BuildResult()

    # 1. compile what changed
    plans: list[tuple[str, dict | None, tuple | None]] = []  # (source, cache entry, compiled)
    for src in discover_sources(sources):
        name = src.as_posix()
        entry = cache.fresh(name, key)
        if entry is not None:
            plans.append((name, entry, None))
            continue
        t0 = time.perf_counter()
        try:
            plans.append((name, None, _compile(src, targets, variant_filter, roots)))
        except SwayError as exc:
            result.failures.append(SourceFailure(name, exc))
        result.codegen_seconds += time.perf_counter() - t0

    # 2. effect names name output folders: unchanged sources keep theirs
    owner: dict[str, str] = {}
    for name, entry, _ in plans:
        for effect in entry["effects"] if entry else []:
            owner[effect] = name
    writable = []
    for name, entry, compiled in plans:
        if entry is not None:
            writable.append((name, entry, None))
            continue
        try:
            _claim_names(compiled[0], owner, name)
        except SwayError as exc:
            result.failures.append(SourceFailure(name, exc))
            continue
        writable.append((name, None, compiled))

    # 3. write
    t1 = time.perf_counter()
    for name, entry, compiled in writable:
        if entry is not None:
            _reuse(entry, name, out_dir, result, full, check)
        else:
            try:
                _write_source(name, compiled, out_dir, cache, key, result, full, check)
            except OSError as exc:
                where = getattr(exc, "filename", None) or out_dir
                error = SwayError([Diagnostic(f"cannot write {where}: {exc.strerror or exc}")])
                result.failures.append(SourceFailure(name, error))
    if variant_filter and not result.variant_count and not result.failures:
        raise SwayError([Diagnostic(f"no variant matches `--variant {variant_filter}`")])
    if full and not sources:
        built = {name for name, _e, _c in writable}
        _prune_removed_effects(out_dir, owner, built, result, check)
    try:
        _write_engine_files(out_dir, result, full and not sources, check)
    except OSError as exc:
        where = getattr(exc, "filename", None) or out_dir
        error = SwayError([Diagnostic(f"cannot write {where}: {exc.strerror or exc}")])
        result.failures.append(SourceFailure(ENGINE_FOLDER, error))
    result.write_seconds = time.perf_counter() - t1
    if not check and use_cache:
        cache.save()
    return result


def _reuse(entry: dict, name: str, out_dir: Path, result: BuildResult, full: bool, check: bool):
    """A source found fresh in the cache: its files are already right."""
    result.cached_sources.append(name)
    result.unchanged.extend(out_dir / p for p in entry["outputs"])
    for effect in entry["effects"]:
        m = out_dir / effect / MANIFEST
        result.manifests.append((m, json.loads(m.read_text("utf-8"))))
        if full:
            _prune(out_dir / effect, {out_dir / p for p in entry["outputs"]}, result, check)


def _write_source(name, compiled, out_dir, cache, key, result, full: bool, check: bool) -> None:
    effects, deps = compiled
    for ce in effects:
        if ce.warnings:
            result.warnings.append(SwayError(ce.warnings, ce.effect.sources))
    outputs: dict[str, str] = {}
    for ce in effects:
        if not ce.variants:
            continue  # the variant filter selected nothing of this effect
        folder = out_dir / ce.name
        manifest = ce.manifest()
        if not full:
            manifest = _merge_manifest(
                folder / MANIFEST, manifest, [v.name for v in ce.effect.variants()]
            )
        result.manifests.append((folder / MANIFEST, manifest))
        for path, data in _effect_files(ce, folder, manifest).items():
            outputs[path.relative_to(out_dir).as_posix()] = sha256(data)
            _emit(path, data, result, check)
        if full:
            _prune(folder, {out_dir / p for p in outputs}, result, check)
    result.compiled.extend(effects)
    if not check:
        cache.record(name, key, deps, [ce.name for ce in effects if ce.variants], outputs)


def _merge_manifest(path: Path, new: dict, order: list[str]) -> dict:
    """A partial build (--target, --variant) updates the entries it built and keeps the rest of
    an existing manifest for the same effect, so no file on disk drops out of it."""
    try:
        old = json.loads(path.read_text("utf-8"))
    except (OSError, ValueError):
        return new
    if old.get("effect") != new["effect"] or old.get("source") != new["source"]:
        return new
    merged = {v["name"]: v for v in old.get("variants", []) if v.get("name") in order}
    shaders = {**(old.get("shaders") or {}), **new.get("shaders", {})}
    new = {**new, "shaders": {t: shaders[t] for t in TARGET_NAMES if t in shaders}}
    for v in new["variants"]:
        prev = merged.get(v["name"])
        if prev is not None:
            v = _merge_variant(prev, v)
        merged[v["name"]] = v
    return {**new, "variants": [merged[n] for n in order if n in merged]}


def _merge_variant(prev: dict, new: dict) -> dict:
    """One variant's entry: per-target fields from both builds, the new build's winning."""

    def per_target(a: dict, b: dict) -> dict:
        both = {**a, **b}
        return {t: both[t] for t in TARGET_NAMES if t in both}

    merged = {**new}
    for key in ("files", "entry_points", "keywords", "layout", "omitted"):
        merged[key] = per_target(prev.get(key) or {}, new.get(key) or {})
    if not merged["omitted"]:
        del merged["omitted"]
    merged["targets"] = list(merged["files"])
    old_uniforms = {u.get("name"): u for u in prev.get("uniforms", []) if isinstance(u, dict)}
    merged["uniforms"] = []
    for u in new["uniforms"]:
        was = old_uniforms.get(u["name"], {})
        u = {**u, "bind": per_target(was.get("bind") or {}, u["bind"])}
        engine = per_target(was.get("engine") or {}, u.get("engine") or {})
        if engine:
            u["engine"] = engine
        merged["uniforms"].append(u)
    return merged


def _compile(src: Path, targets: list[str], variant_filter: str | None, roots: tuple[Path, ...]):
    from swaygen.compiler import compile_program
    from swaygen.front.loader import load_program

    program = load_program(src, roots=roots)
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


def _claim_names(effects, owner: dict[str, str], source: str) -> None:
    """Claim the output folders of a source's effects, or fail the whole source."""
    for ce in effects:
        if owner.get(ce.name, source) != source:
            raise SwayError(
                [
                    Diagnostic(
                        f"effect `{ce.name}` is also defined in {owner[ce.name]}",
                        ce.effect.span,
                        hint="effect names name output folders: they must be unique",
                    )
                ],
                ce.effect.sources,
            )
    for ce in effects:
        owner[ce.name] = source


def _effect_files(ce, folder: Path, manifest: dict) -> dict[Path, bytes]:
    files: dict[Path, bytes] = {}
    for cv in ce.variants:
        for stages in cv.files.values():
            for fname, text in stages.values():
                if folder / fname not in files:  # effect-scoped files serve every variant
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
        if old.is_file() and old not in wanted and old.name.endswith(GENERATED_SUFFIXES):
            if check:
                result.stale.append(old)
            else:
                old.unlink()
                result.removed.append(old)


def _prune_removed_effects(
    out_dir: Path, owner: dict[str, str], built: set[str], result: BuildResult, check: bool
) -> None:
    """Remove output folders of effects whose source is gone, or was built and no longer
    defines them. Output of a source that failed, or was not part of this build, stays."""
    if not out_dir.is_dir():
        return
    for folder in sorted(p for p in out_dir.iterdir() if p.is_dir()):
        try:
            manifest = json.loads((folder / MANIFEST).read_text("utf-8"))
        except (OSError, ValueError):
            continue  # not ours
        if not str(manifest.get("generator", "")).startswith("swaygen"):
            continue
        source = str(manifest.get("source", ""))
        gone = not Path(source).is_file()
        dropped = source in built and owner.get(folder.name) != source
        if not (gone or dropped):
            continue
        if check:
            result.stale.append(folder)
        else:
            shutil.rmtree(folder)
            result.removed.append(folder)


# Files for a whole Unity project (the C# driver and ShaderGUI), from every effect's manifest.
# Not an effect folder: an effect name cannot contain a hyphen.
ENGINE_FOLDER = "swaygen-unity"


def _write_engine_files(out_dir: Path, result: BuildResult, complete: bool, check: bool) -> None:
    """The Unity driver and ShaderGUI, for every effect with a Unity shader under out_dir:
    this build's manifests, plus (for a partial build) those of effects already there."""
    manifests = {p: m for p, m in result.manifests}
    if not complete and out_dir.is_dir():
        for path, m in load_manifests(out_dir):
            manifests.setdefault(path, m)
    unity = [
        m for _p, m in sorted(manifests.items()) if {"unity", "urp"} & set(m.get("shaders", {}))
    ]
    if not unity:
        return
    from swaygen.targets.unity.driver import generate_driver

    folder = out_dir / ENGINE_FOLDER
    for rel, text in sorted(generate_driver(unity).items()):
        _emit(folder / rel, text.encode("utf-8"), result, check)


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
    """One validation job per variant and target, from manifests alone. An effect-scoped
    target's files (the same for many variants) are one job: its validator compiles every
    keyword combination the files declare."""
    specs = []
    seen: set[tuple] = set()
    for mpath, manifest in manifests:
        folder = mpath.parent
        for v in manifest["variants"]:
            for target, files in v["files"].items():
                stages = files if isinstance(files, dict) else {"module": files}
                entries = v.get("entry_points", {}).get(target, {})
                key = (target, tuple(sorted((k, str(folder / f)) for k, f in stages.items())))
                if key in seen:
                    continue
                seen.add(key)
                label = (
                    manifest.get("effect", v["name"])
                    if target in v.get("keywords", {})
                    else v["name"]
                )
                specs.append(
                    JobSpec(
                        target=target,
                        files={k: folder / f for k, f in stages.items()},
                        entries={k: e for k, e in entries.items() if k in ("vertex", "fragment")},
                        label=label,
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
