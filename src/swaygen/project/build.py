"""The build step: compile sources, write `out/<effect>/` atomically, validate what was written.

Kept import-light: a build where nothing changed reads hashes and manifests only, and never
imports the compiler or the validators.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from swaygen.cache import CACHE_FILE, BuildCache, dep_digest, file_hash, fingerprint, sha256
from swaygen.diagnostics import Diagnostic, Span, SwayError
from swaygen.fileio import (
    StagedFolder,
    clean_leftovers,
    fix_private_modes,
    folder_lock,
    is_leftover,
    manifest_files,
    plan_folder,
    shown_part,
    write_if_changed,
)
from swaygen.front.roots import project_roots
from swaygen.front.source import lexer_text
from swaygen.ir.names import CASE_HINT
from swaygen.targets import TARGET_NAMES, normalize_targets

if TYPE_CHECKING:  # the compiler is imported only when a source must be compiled
    from collections.abc import Callable, Sequence

    from swaygen.compiler import CompiledEffect
    from swaygen.front.loader import Program
    from swaygen.ir.effect import EffectIR
    from swaygen.shard import ShardPlan

DEFAULT_SPEC_DIR = Path("spec")
DEFAULT_OUT_DIR = Path("out")
MANIFEST = "manifest.json"


@dataclass
class SourceFailure:
    path: str
    error: SwayError


@dataclass
class BuildResult:
    manifests: list[tuple[Path, dict]] = field(default_factory=list)  # one per effect built
    # the content hash of those manifest files on disk, where the build knows it without reading
    manifest_digests: dict[Path, str] = field(default_factory=dict)
    failures: list[SourceFailure] = field(default_factory=list)
    warnings: list[SwayError] = field(default_factory=list)  # per source, never fatal
    written: list[Path] = field(default_factory=list)  # files whose content changed
    unchanged: list[Path] = field(default_factory=list)
    removed: list[Path] = field(default_factory=list)
    stale: list[Path] = field(default_factory=list)  # --check: what a build would change
    outputs: list[Path] = field(default_factory=list)  # every file the build writes or keeps
    # every file read to make them, as the cache records it (absolute path as reached, `<std>`)
    deps: list[str] = field(default_factory=list)
    cached_sources: list[str] = field(default_factory=list)  # not even parsed
    notes: list[str] = field(default_factory=list)  # one-line warnings about the build itself
    cache_error: str | None = None  # the cache could not be written (the outputs were)
    codegen_seconds: float = 0.0
    write_seconds: float = 0.0
    compiled: list[CompiledEffect] = field(default_factory=list)  # for API users
    shard: ShardPlan | None = None  # --shard: the split, for validating this shard's part

    def __repr__(self) -> str:
        # the dataclass's own would print every compiled file's text (megabytes)
        return (
            f"BuildResult({len(self.manifests)} effect(s), {self.variant_count} variant(s), "
            f"{len(self.written)} written, {len(self.unchanged)} unchanged, "
            f"{len(self.removed)} removed, {len(self.failures)} failed)"
        )

    @property
    def file_count(self) -> int:
        return len(self.written) + len(self.unchanged)

    @property
    def variant_count(self) -> int:
        return sum(len(m["variants"]) for _p, m in self.manifests)


# the `effect` keyword as a token, anywhere (after another item on one line too): it is
# reserved, so it starts no other name, and comments and strings are blanked first
_EFFECT_DEF = re.compile(r"(?<![A-Za-z0-9_])effect\s+[A-Za-z_]")


@dataclass
class Found:
    """What `find_sources` found: the effect sources to build, the library files (in a named
    folder, with no `effect` keyword: they are parsed by the build, not compiled) and the
    folders that were named (the default `spec/` included)."""

    sources: list[Path]
    libraries: list[Path]
    folders: list[Path]


def find_sources(paths: list[Path] | None) -> Found:
    """Explicit files as given; directories (default `spec/`) searched for *.sway, sorted.
    In a directory, a file with no `effect` keyword (a cheap test: no parse) is a library. A
    link that cannot be followed (a symlink loop) is kept as a source: the build reports it as
    that source's error. Raises SwayError for a path that does not exist."""
    found = Found([], [], [])
    seen: set[str] = set()
    # a file named on the command line is a source, even where a named folder holds it too
    named = {os.path.realpath(p) for p in paths or [] if not p.is_dir()}
    for p in paths or [DEFAULT_SPEC_DIR]:
        if p.is_dir():
            found.folders.append(p)
            files = sorted(p.rglob("*.sway"))
        elif p.exists() or p.is_symlink():
            files = [p]
        else:
            raise SwayError([Diagnostic(f"no such file or directory: {p}")])
        for f in files:
            key = os.path.realpath(f)  # the same file named twice is built once
            if key in seen or (f is not p and key in named):
                continue
            seen.add(key)
            (found.libraries if f is not p and _is_library(f) else found.sources).append(f)
    return found


def discover_sources(paths: list[Path] | None) -> list[Path]:
    """The effect sources `find_sources` finds. Raises SwayError when there is none."""
    found = find_sources(paths)
    if not found.sources:
        raise _nothing_to_build(paths, len(found.libraries))
    return found.sources


def _nothing_to_build(paths: list[Path] | None, libraries: int) -> SwayError:
    where = ", ".join(str(p) for p in paths or [DEFAULT_SPEC_DIR])
    libs = f" ({libraries} library file(s) that define no effect)" if libraries else ""
    return SwayError([Diagnostic(f"nothing to build: no effect source (.sway) in {where}{libs}")])


def _is_library(path: Path) -> bool:
    """A readable text file with content but no `effect` keyword (cheap: no parse)."""
    try:
        text = path.read_text("utf-8")
    except (OSError, UnicodeDecodeError):
        return False  # let the build report it
    # comments blanked as the lexer blanks them (a `//` inside a doc string is not one)
    return bool(text.strip()) and not _EFFECT_DEF.search(lexer_text(text).text)


def _check_libraries(
    libraries: list[Path],
    used: set[str],
    roots: tuple[Path, ...],
    out_dir: Path,
    result: BuildResult,
    cache: BuildCache | None = None,
    key: str = "",
) -> set[str]:
    """Parse (with its imports) every library file no source of this build read (`used`: real
    paths), so that a broken file in a named folder is an error as it is when named (an effect
    whose `effect` keyword is mistyped looks like a library to `find_sources`), and warn, one
    line each, of those that parse but that nothing imports. A library a source read was parsed
    by that source's build (or is unchanged since). One that parsed is recorded in `cache`
    (under `key`, with what it read), so that a no-change build does not parse it again (nor
    import the parser). Returns the source ids of the libraries that parsed: they define no
    effect, so output they owned as an effect source is dropped."""
    parsed: set[str] = set()
    unused: list[Path] = []
    # one error per broken file, however many sources or libraries import it
    reported = {
        os.path.realpath(d.span.path)
        for f in result.failures
        for d in f.error.diagnostics
        if d.span is not None and not d.span.path.startswith("<")
    }
    for lib in libraries:
        real = os.path.realpath(lib)
        ident = source_id(lib, out_dir)
        if real in used:
            parsed.add(ident)
            continue
        deps = cache.library_fresh(ident, key) if cache is not None else None
        if deps is None:
            from swaygen.front.loader import load_program  # only for an unused library

            try:
                program = load_program(lib, roots=roots)
            except SwayError as exc:
                span = exc.diagnostics[0].span if exc.diagnostics else None
                where = os.path.realpath(span.path) if span is not None else real
                if where not in reported:
                    reported.add(where)
                    result.failures.append(SourceFailure(lib.as_posix(), exc))
                continue
            deps = _program_deps(program)
            if cache is not None:
                cache.record_library(ident, key, deps)
        used.update(r for r in _read_paths(deps) if r != real)
        parsed.add(ident)
        unused.append(lib)
    for lib in unused:
        if os.path.realpath(lib) not in used:  # not even imported by another unused library
            result.notes.append(
                f"{lib.as_posix()} defines no effect and no source of this build imports it: "
                "nothing was built from it"
            )
    return parsed


def _read_paths(deps: object) -> set[str]:
    """The real paths of the files a source read (its cache `deps` or its diagnostics'
    `sources`), shipped libraries (`<std>`) left out."""
    return {os.path.realpath(d) for d in deps if not str(d).startswith("<")}


def source_id(source: Path, out_dir: Path) -> str:
    """Who owns output: a source's path relative to the output folder, from both absolute paths
    as written (symlinks not resolved). The working directory does not change it (building from
    `tools/` with `-o ../out` names the same source as building from the root with `-o out`), and
    neither does moving the project with its output. Where no relative path exists (another
    drive) it is the absolute path."""
    src, out = os.path.abspath(source), os.path.abspath(out_dir)
    try:
        return Path(os.path.relpath(src, out)).as_posix()
    except ValueError:
        return Path(src).as_posix()


def source_of(ident: str, out_dir: Path) -> Path:
    """The file a `source_id` names (joined lexically, as it was made)."""
    return Path(os.path.normpath(os.path.join(os.path.abspath(out_dir), ident)))


def _write_message(exc: OSError, fallback: Path) -> str:
    where = getattr(exc, "filename", None) or fallback
    return f"cannot write {_shown(where)}: {exc.strerror or exc}"


def _cannot_write(exc: OSError, fallback: Path) -> SwayError:
    return SwayError([Diagnostic(_write_message(exc, fallback))])


def _shown(path: Path | str) -> str:
    """A path in a message: relative to the working folder where it is inside it, else as it
    is (an absolute path outside is not shown as `../../..`)."""
    path = Path(*[shown_part(p) for p in Path(path).parts])  # a temp file: the file it becomes
    if not path.is_absolute():
        return path.as_posix()
    try:
        relative = Path(os.path.relpath(path))
    except ValueError:  # another drive (Windows)
        return path.as_posix()
    return path.as_posix() if relative.parts[:1] == ("..",) else relative.as_posix()


def _out_dir_error(out_dir: Path, exc: OSError) -> SwayError:
    """The output folder cannot be made: one error, before any source is compiled (each
    source's write would fail the same way, and name no source). The folder as it was given."""
    reason = exc.strerror or str(exc)
    if isinstance(exc, (NotADirectoryError, FileExistsError)):
        blocker = next((p for p in out_dir.parents if p.exists() and not p.is_dir()), None)
        if blocker is not None:
            reason = f"{blocker.as_posix()} is not a folder"
    return SwayError([Diagnostic(f"cannot make the output folder {out_dir.as_posix()}: {reason}")])


def build(
    sources: Sequence[Path | str] | None = None,
    out_dir: Path | str = DEFAULT_OUT_DIR,
    targets: list[str] | None = None,
    variant_filter: str | None = None,
    check: bool = False,
    use_cache: bool = True,
    include: Sequence[Path | str] | None = None,
    shard: tuple[int, int] | None = None,
    waiting: Callable[[], None] | None = None,
) -> BuildResult:
    """Compile and write every effect (see `_build`) while holding a lock on the output folder:
    a second build of the same folder (a file watcher's and a manual one) waits for the first
    instead of taking its staged files for a killed build's leftovers (calling `waiting` first,
    if given, when it must wait). The lock is an advisory
    flock, which the kernel releases when a build dies: a kill never leaves it held.
    A build that writes makes the folder first, so that every build of it locks that folder:
    one locking the parent while another, which made the folder meanwhile, locks the folder
    itself would not exclude each other. (--check and --list write nothing, not even it.)"""
    # The API takes str as well as Path, as out_dir does (the rest of the build reads Paths).
    sources = None if sources is None else [Path(s) for s in sources]
    include = None if include is None else [Path(i) for i in include]
    made = False
    if not check and not Path(out_dir).exists() and str(out_dir):
        try:
            Path(out_dir).mkdir(parents=True)
            made = True
        except FileExistsError:  # made meanwhile (by another build), or a file
            if not Path(out_dir).is_dir():
                raise SwayError(
                    [Diagnostic(f"output folder {Path(out_dir)} exists and is not a folder")]
                ) from None
        except OSError as exc:
            raise _out_dir_error(Path(out_dir), exc) from None
    try:
        with folder_lock(out_dir, waiting):
            return _build(
                sources, out_dir, targets, variant_filter, check, use_cache, include, shard
            )
    finally:
        if made:  # a build that wrote nothing (no effect to build) leaves no empty folder
            with contextlib.suppress(OSError):
                Path(out_dir).rmdir()


def _build(
    sources: list[Path] | None = None,
    out_dir: Path | str = DEFAULT_OUT_DIR,
    targets: list[str] | None = None,
    variant_filter: str | None = None,
    check: bool = False,
    use_cache: bool = True,
    include: list[Path] | None = None,
    shard: tuple[int, int] | None = None,
) -> BuildResult:
    """Compile and write every effect; a failing source does not stop the others and leaves its
    previous output untouched. With `check`, write nothing and list in `stale` what would change
    (every source is compiled: the files on disk are compared with what a build would write,
    whatever the cache says).

    Runs in three phases, so that nothing is written until every effect's name is known:
    compile (or find fresh in the cache), check that effect names are unique, write. Each
    source's files are staged and made visible together (see fileio.StagedFolder).

    Imports may read the folders of `sources` (default `spec/`) and the `include` folders.

    `shard` (K, N): build only part K of N of the variants (see swaygen.shard): every source is
    compiled (the split depends on all of them), manifests list the part's variants, no Unity
    C# files are written, and `<out>/.swaygen-shard.json` records the split for `merge`."""
    if str(out_dir) == "":
        raise SwayError([Diagnostic("the output folder is empty (`-o ''`): name a folder")])
    targets = normalize_targets(targets)
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise SwayError([Diagnostic(f"output folder {out_dir} exists and is not a folder")])
    found = find_sources(sources)
    roots = project_roots(sources or [DEFAULT_SPEC_DIR], include or [])
    result = BuildResult()
    full = variant_filter is None and set(targets) == set(TARGET_NAMES)
    on_disk = _Manifests()  # the manifests several phases below read: parsed once
    libraries: set[str] | None = None  # the source ids of the libraries that parsed
    if not found.sources:  # a broken effect file looks like a library: say so, not "nothing"
        libraries = _check_libraries(found.libraries, set(), roots, out_dir, result)
        if result.failures:
            return result
        # a folder whose last effect source is gone still has its output to remove
        if not (full and shard is None and _owns_output(out_dir, found.folders, on_disk)):
            raise _nothing_to_build(sources, len(found.libraries))
    cache = BuildCache.load(out_dir) if use_cache else BuildCache(out_dir)
    if cache.problem:
        result.notes.append(
            f"ignoring {_shown(cache.path)} ({cache.problem}): rebuilding every source"
        )
    # sorted: imports may read any root, so the order in which folders were named does not
    # matter, and one source built alone with `-I` for the others' folders (the CMake module's
    # per-source steps) shares its cache entries with a build of them all
    key = BuildCache.source_key(targets, variant_filter, sorted(str(r) for r in roots))
    # A shard writes exactly its part: its manifests list its variants, not a merge with the
    # folder's previous ones. Its cache entries never pass for a full build's.
    whole = full or shard is not None
    record_key = key if shard is None else sha256(f"{key} shard {shard[0]}/{shard[1]}".encode())
    t1 = time.perf_counter()
    try:
        _clean_leftovers(out_dir, cache, result, check, on_disk)
    except OSError as exc:
        result.notes.append(
            f"could not remove a killed build's leftovers: {_write_message(exc, out_dir)}"
        )
    result.write_seconds += time.perf_counter() - t1

    # 1. compile what changed
    plans: list[tuple[str, dict | None, tuple | None]] = []  # (source id, cache entry, compiled)
    shown: dict[str, str] = {}
    if shard is not None:  # every source is checked before any is compiled: see shard.py
        result.shard, plans, shown = _compile_shard(
            found.sources, out_dir, targets, variant_filter, roots, shard, result
        )
    for src in found.sources if shard is None else []:
        ident = source_id(src, out_dir)
        shown[ident] = src.as_posix()
        entry = None if check else cache.fresh(ident, key)
        if entry is not None:
            plans.append((ident, entry, None))
            continue
        t0 = time.perf_counter()
        try:
            plans.append((ident, None, _compile(src, targets, variant_filter, roots)))
        except SwayError as exc:
            result.failures.append(SourceFailure(src.as_posix(), exc))
        result.codegen_seconds += time.perf_counter() - t0

    # the library files of named folders: each is read by a source, or parsed now
    if libraries is None and found.libraries:
        used = set()
        for _ident, entry, compiled in plans:
            used |= _read_paths(entry["deps"] if entry else compiled[1])
        for failure in result.failures:
            used |= _read_paths(failure.error.sources)
        libraries = _check_libraries(  # --check trusts no cache
            found.libraries, used, roots, out_dir, result, None if check else cache, key
        )
    libraries = libraries or set()
    if cache.libraries:  # forget libraries that are gone, or are effect sources now
        cache.libraries = {
            ident: entry
            for ident, entry in cache.libraries.items()
            if ident not in shown and os.path.lexists(source_of(ident, out_dir))
        }

    # 2. effect names name output folders: unchanged sources keep theirs, and a folder another
    # existing source wrote (not part of this build) is not taken over
    # (a source of this build that failed keeps its folders: it cannot say what it defines now;
    # a library defines none: a folder it wrote as an effect source is free)
    in_build = {ident for ident, _e, _c in plans} | libraries
    owner: dict[str, str] = {}
    for ident, entry, _ in plans:
        for effect in entry["effects"] if entry else []:
            owner[effect] = ident
    writable = []

    def owns_a_folder(plan) -> bool:  # a source claims the folders it already owns first
        ident, _entry, compiled = plan
        return any(_folder_owner(out_dir / ce.name, on_disk) == ident for ce in compiled[0])

    compiled_first = sorted((p for p in plans if p[1] is None), key=lambda p: not owns_a_folder(p))
    for ident, entry, compiled in [p for p in plans if p[1] is not None] + compiled_first:
        if entry is not None:
            writable.append((ident, entry, None))
            continue
        try:
            _claim_names(compiled[0], owner, ident, shown, out_dir, in_build, on_disk)
        except SwayError as exc:
            result.failures.append(SourceFailure(shown[ident], exc))
            continue
        writable.append((ident, None, compiled))

    # 3. write
    t1 = time.perf_counter()
    reused: list[Path] = []
    for ident, entry, compiled in writable:
        if entry is not None:
            reused.extend(_reuse(entry, shown[ident], out_dir, result, on_disk))
            continue
        try:
            _write_source(
                ident, compiled, out_dir, cache, record_key, result, whole, check, on_disk
            )
        except SwayError as exc:
            result.failures.append(SourceFailure(shown[ident], exc))
        except OSError as exc:
            result.failures.append(SourceFailure(shown[ident], _cannot_write(exc, out_dir)))
    fix_private_modes(reused)  # once: each call reads the umask
    matched = result.variant_count  # a shard's part may be empty where the build's is not
    if result.shard is not None:
        matched = sum(len(names) for names in result.shard.variants.values())
    if variant_filter and not matched and not result.failures:
        from swaygen.variant_filter import no_match

        compiled_effects = [ce.effect for _i, _e, c in plans if c is not None for ce in c[0]]
        raise SwayError([no_match(variant_filter, compiled_effects)])
    pruned: set[str] = set()
    if full and found.folders and shard is None:
        # a named folder is the complete set of effect sources under it (see `_prune_...`)
        built = {ident for ident, _e, _c in writable} | libraries
        try:
            pruned = _prune_removed_effects(
                out_dir, cache, owner, built, found.folders, result, check, on_disk
            )
        except OSError as exc:
            result.notes.append(f"could not remove old output: {_write_message(exc, out_dir)}")
    try:
        if shard is None:  # a shard's manifests are partial: merge writes these
            write_engine_files(out_dir, result, False, check, cache, on_disk, pruned)
    except OSError as exc:
        result.failures.append(SourceFailure(ENGINE_FOLDER, _cannot_write(exc, out_dir)))
    except SwayError as exc:  # a manifest already in out/ that cannot be read
        result.failures.append(SourceFailure(ENGINE_FOLDER, exc))
    result.write_seconds += time.perf_counter() - t1
    result.stale = list(dict.fromkeys(result.stale))  # a leftover is found twice in --check
    if result.shard is not None and not check:
        from swaygen.shard import RECORD, write_record

        sources_of = {
            os.path.abspath(shown[ident]): (ident, [ce.name for ce in compiled[0]])
            for ident, _e, compiled in writable
        }
        try:
            out_dir.mkdir(parents=True, exist_ok=True)  # a shard may have no variant at all
            write_record(out_dir, result.shard, key, sources_of)
        except OSError as exc:
            result.failures.append(SourceFailure(RECORD, _cannot_write(exc, out_dir)))
    if not check and use_cache:
        try:
            cache.save()
        except OSError as exc:
            result.cache_error = (
                f"cannot write {_shown(cache.path)}: {exc.strerror or exc} "
                "(the outputs above were written; the next build rebuilds every source)"
            )
    return result


def _clean_leftovers(
    out_dir: Path, cache: BuildCache, result: BuildResult, check: bool, on_disk: _Manifests
) -> None:
    """Temp files and stage folders a killed build left: in out/, in each effect folder and in
    the engine folder. A stage folder still holding a user's file gives it back first."""
    if not out_dir.is_dir():
        return
    folders = [(out_dir, {CACHE_FILE})]
    for d in sorted(out_dir.iterdir()):
        if d.is_dir() and not d.is_symlink() and not d.name.startswith("."):
            owned = _owned_files(d, cache, on_disk)
            folders.append((d, owned))
            if d.name == ENGINE_FOLDER:
                folders.extend((sub, set()) for sub in d.rglob("*") if sub.is_dir())
    owned_in = {folder.name: owned for folder, owned in folders[1:]}
    for folder, owned in folders:
        if check:
            result.stale.extend(p for p in sorted(folder.iterdir()) if is_leftover(p, owned))
        else:
            result.removed.extend(clean_leftovers(folder, owned, owned_in))


def _owned_files(folder: Path, cache: BuildCache, on_disk: _Manifests) -> set[str]:
    """The names of the files in an effect folder that swaygen wrote: those its manifest names
    (if swaygen wrote that manifest) and those the cache records."""
    if folder.name == ENGINE_FOLDER:
        return set()
    return manifest_files(on_disk.read(folder / MANIFEST)) | cache.written_in(folder.name)


def _reuse(
    entry: dict, name: str, out_dir: Path, result: BuildResult, on_disk: _Manifests
) -> list[Path]:
    """A source found fresh in the cache: its files are already right (`fresh` just hashed
    them). Returns them: the caller fixes their modes (`fix_private_modes`) all at once."""
    result.cached_sources.append(name)
    paths = [out_dir / p for p in entry["outputs"]]
    result.unchanged.extend(paths)
    result.outputs.extend(paths)
    result.deps.extend(entry["deps"])
    for effect in entry["effects"]:
        m = out_dir / effect / MANIFEST
        data = on_disk.read(m)
        if data is None:  # gone or damaged since `fresh` hashed it: fail as reading it fails
            data = json.loads(m.read_text("utf-8"))
        result.manifests.append((m, data))
        digest = entry["outputs"].get(f"{effect}/{MANIFEST}")
        if digest is not None:
            result.manifest_digests[m] = digest
    return paths


def _write_source(
    ident: str,
    compiled: tuple[list[CompiledEffect], dict[str, str]],
    out_dir: Path,
    cache: BuildCache,
    key: str,
    result: BuildResult,
    full: bool,
    check: bool,
    on_disk: _Manifests,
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
                [Diagnostic(f"{_shown(folder)} exists and is not a folder: cannot write {ce.name}")]
            )
        manifest = {**ce.manifest(), "owner": ident}
        if not full:
            manifest = _merge_manifest(
                folder / MANIFEST, manifest, [v.name for v in ce.effect.variants()]
            )
        files = effect_files(ce, manifest)
        owned = _owned_files(folder, cache, on_disk)
        _refuse_foreign(folder, files, owned)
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
        cache.record(ident, key, deps, [ce.name for ce in effects if ce.variants], outputs)


def _refuse_foreign(folder: Path, files: dict[str, bytes], owned: set[str]) -> None:
    """A file swaygen would write but did not write before (a user's file of the same name) is
    never overwritten: the source fails instead."""
    for name, data in files.items():
        path = folder / name
        if name not in owned and os.path.lexists(path):
            try:
                same = not path.is_symlink() and path.read_bytes() == data
            except OSError:
                same = False
            if not same:
                raise SwayError(
                    [
                        Diagnostic(
                            f"{_shown(path)} exists and was not written by swaygen: not "
                            "overwriting it",
                            hint="move it away (or delete it) and build again",
                        )
                    ]
                )


def _merge_manifest(path: Path, new: dict, order: list[str]) -> dict:
    """A partial build (--target, --variant) updates the entries it built and keeps the rest of
    an existing manifest for the same effect, so no file on disk drops out of it."""
    try:
        old = json.loads(path.read_text("utf-8"))
    except (OSError, ValueError):
        return new
    if not isinstance(old, dict) or old.get("effect") != new["effect"]:
        return new
    if old.get("owner", new["owner"]) != new["owner"] or _manifest_problem(old):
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


def _compile_shard(
    found: list[Path],
    out_dir: Path,
    targets: list[str],
    variant_filter: str | None,
    roots: tuple[Path, ...],
    shard: tuple[int, int],
    result: BuildResult,
) -> tuple[ShardPlan, list[tuple[str, None, tuple]], dict[str, str]]:
    """Check every source, split the variants of all of them, then compile this shard's part."""
    from swaygen.compiler import select_variants
    from swaygen.shard import split

    t0 = time.perf_counter()
    loaded = []
    shown: dict[str, str] = {}
    for src in found:
        ident = source_id(src, out_dir)
        shown[ident] = src.as_posix()
        try:
            loaded.append((src, ident, _load(src, roots)))
        except SwayError as exc:
            result.failures.append(SourceFailure(src.as_posix(), exc))
    effects = [
        (e, select_variants(e.variants(), variant_filter))
        for _s, _i, (_p, checked) in loaded
        for e in checked
    ]
    plan = split(effects, *shard)
    plan.out_dir = out_dir
    plans = []
    for src, ident, (program, checked) in loaded:
        try:
            compiled = _compile(src, targets, variant_filter, roots, plan.own, (program, checked))
            plans.append((ident, None, compiled))
        except SwayError as exc:
            result.failures.append(SourceFailure(src.as_posix(), exc))
    result.codegen_seconds += time.perf_counter() - t0
    return plan, plans, shown


def _load(src: Path, roots: tuple[Path, ...]) -> tuple[Program, list[EffectIR]]:
    """Parse and check one source: its program and effects."""
    from swaygen.compiler import check_loaded
    from swaygen.front.loader import load_program

    program = load_program(src, roots=roots)
    effects = check_loaded(program)
    if not effects:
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
    return program, effects


def _compile(
    src: Path,
    targets: list[str],
    variant_filter: str | None,
    roots: tuple[Path, ...],
    only: dict[str, list[str]] | None = None,
    loaded: tuple[Program, list[EffectIR]] | None = None,
) -> tuple[list[CompiledEffect], dict[str, str]]:
    """Compile one source (`only`: effect -> the variants to emit, for a shard; `loaded`: the
    source already parsed and checked) -> its effects and the digests of what it read."""
    from swaygen.compiler import compile_program

    program, effects = loaded or _load(src, roots)
    compiled = compile_program(program, targets, variant_filter, only, effects)
    return compiled, _program_deps(program)


def _program_deps(program: Program) -> dict[str, str]:
    """The digests of every file a loaded program read, as the cache records them."""
    deps = {}
    for reached, display in program.reached.items():
        dep = str(Path.cwd() / reached)  # absolute, as written: links are followed when read
        deps[dep] = dep_digest(dep, program.sources[display].encode("utf-8"))
    for display, text in program.sources.items():
        if display.startswith("<"):  # a shipped library
            deps[display] = dep_digest(display, text.encode("utf-8"))
    return deps


def _claim_names(
    effects: list[CompiledEffect],
    owner: dict[str, str],
    source: str,
    shown: dict[str, str],
    out_dir: Path,
    in_build: set[str],
    on_disk: _Manifests,
) -> None:
    """Claim the output folders of a source's effects, or fail the whole source: a folder is
    taken by another source of this build, or was written by a source outside this build that
    still exists."""
    folded = {name.casefold(): name for name in owner}
    for ce in effects:
        like = folded.get(ce.name.casefold(), ce.name)
        if like != ce.name:  # another source's effect, by another case
            where = shown.get(owner[like]) or _shown(source_of(owner[like], out_dir))
            raise SwayError(
                [
                    Diagnostic(
                        f"effect `{ce.name}` differs only in case from `{like}` in {where}",
                        ce.effect.span,
                        hint=CASE_HINT,
                    )
                ],
                ce.effect.sources,
            )
        other = owner.get(ce.name, source)
        if other == source:
            other = _folder_owner(out_dir / ce.name, on_disk)
            if other in (None, source) or other in in_build:
                continue
            if not os.path.lexists(source_of(other, out_dir)):
                continue  # its source is gone: the folder is free
        where = shown.get(other) or _shown(source_of(other, out_dir))
        raise SwayError(
            [
                Diagnostic(
                    f"effect `{ce.name}` is also defined in {where}",
                    ce.effect.span,
                    hint="effect names name output folders: they must be unique",
                )
            ],
            ce.effect.sources,
        )
    for ce in effects:
        owner[ce.name] = source


class _Manifests:
    """The manifests in the output folder, each parsed once per build: the leftover clean-up,
    the reuse of cached sources and the pruning each read every one. A manifest is read again
    when its inode, size or modification time changed (this build replaced it: swaygen writes
    by rename, so a new manifest is a new inode). Shared dicts: callers must not change them."""

    _UNREADABLE = object()

    def __init__(self) -> None:
        self._seen: dict[Path, tuple[tuple[int, int, int], object]] = {}

    def read(self, path: Path) -> object | None:
        """The parsed manifest, or None where it cannot be read or is not JSON."""
        try:
            st = os.stat(path)
        except OSError:
            return None
        stamp = (st.st_ino, st.st_size, st.st_mtime_ns)
        seen = self._seen.get(path)
        if seen is None or seen[0] != stamp:
            try:
                data = json.loads(path.read_text("utf-8"))
            except (OSError, ValueError):
                data = self._UNREADABLE
            seen = self._seen[path] = (stamp, data)
        return None if seen[1] is self._UNREADABLE else seen[1]


def _folder_owner(folder: Path, on_disk: _Manifests) -> str | None:
    """The `owner` a swaygen manifest in `folder` records (None: no such manifest, or one
    written before swaygen recorded owners)."""
    manifest = on_disk.read(folder / MANIFEST)
    if not manifest_files(manifest):
        return None
    owner = manifest.get("owner")
    return owner if isinstance(owner, str) else None


def effect_files(ce, manifest: dict) -> dict[str, bytes]:
    """File name -> content, for one effect folder."""
    files: dict[str, bytes] = {}
    for cv in ce.variants:
        for stages in cv.files.values():
            for fname, text in stages.values():
                if fname not in files:  # effect-scoped files serve every variant
                    files[fname] = text.encode("utf-8")
    files[MANIFEST] = (json.dumps(manifest, indent=2) + "\n").encode("utf-8")
    return files


def _emit(path: Path, data: bytes, result: BuildResult, check: bool) -> None:
    result.outputs.append(path)
    if check:
        try:
            same = path.read_bytes() == data
        except OSError:
            same = False
        (result.unchanged if same else result.stale).append(path)
        return
    (result.written if write_if_changed(path, data) else result.unchanged).append(path)


def _prune_removed_effects(
    out_dir: Path,
    cache: BuildCache,
    owner: dict[str, str],
    built: set[str],
    folders: list[Path],
    result: BuildResult,
    check: bool,
    on_disk: _Manifests,
) -> set[str]:
    """Remove the output of effects whose source was under one of the named `folders` and is
    gone, or was built and no longer defines them: only the files swaygen wrote there (a user's
    files stay, and so does the folder then). Output of a source that failed, or whose source
    is outside those folders, stays. The owner is the manifest's `owner` (a path from the
    output folder, so the working directory does not matter); for a manifest written before
    owners were recorded, the cache's record. Returns the names of the effect folders whose
    output is removed (with `check`: would be)."""
    pruned: set[str] = set()
    if not out_dir.is_dir():
        return pruned
    scope = _scope(folders)
    recorded = {e: ident for ident, entry in cache.sources.items() for e in entry["effects"]}
    for folder in sorted(p for p in out_dir.iterdir() if p.is_dir() and not p.is_symlink()):
        if folder.name.startswith(".") or folder.name == ENGINE_FOLDER:
            continue
        ident = _folder_owner(folder, on_disk) or (
            recorded.get(folder.name) if (folder / MANIFEST).is_file() else None
        )
        if ident is None:
            continue  # not ours, or no record of whose
        src = source_of(ident, out_dir)
        if not _in_scope(src, scope):
            continue  # another folder's, or a named file's
        gone = not os.path.lexists(src)
        dropped = ident in built and owner.get(folder.name) != ident
        if not (gone or dropped):
            continue
        pruned.add(folder.name)
        owned = _owned_files(folder, cache, on_disk)
        if check:
            result.stale.extend(plan_folder(folder, {}, owned).removed)
            continue
        change = StagedFolder(folder, {}, owned).commit()
        result.removed.extend(change.removed)
        with contextlib.suppress(OSError):
            folder.rmdir()  # only if nothing of the user's is left in it
        if gone:
            cache.forget(ident)
    return pruned


def _scope(folders: list[Path]) -> list[str]:
    """The named folders as `_in_scope` compares them: lexically, as `source_id` makes owners
    (a source found under a named folder has an owner under it)."""
    return [os.path.join(os.path.normpath(os.path.abspath(f)), "") for f in folders]


def _in_scope(source: Path, scope: list[str]) -> bool:
    return any(str(source).startswith(folder) for folder in scope)


def _owns_output(out_dir: Path, folders: list[Path], on_disk: _Manifests) -> bool:
    """Whether an effect folder in out_dir was written by a source under one of `folders`."""
    if not folders or not out_dir.is_dir():
        return False
    scope = _scope(folders)
    for folder in out_dir.iterdir():
        ident = _folder_owner(folder, on_disk)
        if ident is not None and _in_scope(source_of(ident, out_dir), scope):
            return True
    return False


# Files for a whole Unity project (the C# driver and ShaderGUI), from every effect's manifest.
# Not an effect folder: an effect name cannot contain a hyphen.
ENGINE_FOLDER = "swaygen-unity"


def write_engine_files(
    out_dir: Path,
    result: BuildResult,
    complete: bool,
    check: bool,
    cache: BuildCache,
    on_disk: _Manifests | None = None,
    pruned: set[str] = frozenset(),
) -> None:
    """The Unity driver and ShaderGUI, for every effect with a Unity shader under out_dir:
    this build's manifests, plus (unless `complete`) those of the other effect folders there
    (of sources outside this build, or that failed), except the `pruned` ones (a --check
    build has not removed them). When the manifests and swaygen are those the files on disk
    were made from, they are not made again (a no-change build then imports no template
    engine)."""
    manifests = {p: m for p, m in result.manifests}
    if not complete and out_dir.is_dir():
        for path, m in _effect_manifests(out_dir, on_disk or _Manifests(), set(manifests), pruned):
            manifests[path] = m
    unity = {
        p: m for p, m in sorted(manifests.items()) if {"unity", "urp"} & set(m.get("shaders", {}))
    }
    if not unity:
        return
    fresh = key = None
    if not check:  # --check makes them again whatever the cache says
        key = _engine_key(unity, result.manifest_digests)
        fresh = cache.engine_fresh(key)
    if fresh is not None:
        result.outputs.extend(out_dir / rel for rel in fresh)
        result.unchanged.extend(out_dir / rel for rel in fresh)
        return
    from swaygen.targets.unity.driver import generate_driver

    folder = out_dir / ENGINE_FOLDER
    try:
        texts = generate_driver(list(unity.values()))
    except (KeyError, ValueError) as exc:  # manifests that disagree, or a hand-edited one
        what = f"`{exc.args[0]}` is missing" if isinstance(exc, KeyError) else str(exc)
        raise SwayError(
            [Diagnostic(f"cannot write the Unity driver: {what}", hint="rebuild every effect")]
        ) from None
    outputs = {}
    for rel, text in sorted(texts.items()):
        data = text.encode("utf-8")
        _emit(folder / rel, data, result, check)
        outputs[(folder / rel).relative_to(out_dir).as_posix()] = sha256(data)
    if not check:
        cache.engine = {"key": key, "outputs": outputs}


def _effect_manifests(
    out_dir: Path, on_disk: _Manifests, known: set[Path], skip: set[str]
) -> list[tuple[Path, dict]]:
    """The swaygen manifests of the effect folders in out_dir (`<effect>/manifest.json`) but
    the `known` ones (this build's) and those of the folders in `skip`, read through `on_disk`.
    A manifest swaygen wrote that lacks what the engine files need is an error naming it; one
    of the user's is not looked at."""
    found = []
    for folder in sorted(out_dir.iterdir()):
        if folder.name.startswith(".") or folder.name in skip or folder.name == ENGINE_FOLDER:
            continue
        path = folder / MANIFEST
        if path in known:
            continue
        data = on_disk.read(path)
        if not manifest_files(data):
            continue
        problem = _manifest_problem(data)
        if problem:
            raise _unusable(path, problem)
        found.append((path, data))
    return found


def _engine_key(unity: dict[Path, dict], digests: dict[Path, str]) -> str:
    """What the engine files are made from: swaygen and the manifests' files. A manifest file
    is a function of its content (one JSON dump), so its hash stands for it: this build knows
    most of those hashes already, and dumping ~2 MB of manifests again cost ~35 ms."""
    # a file gone since it was read hashes as None: the key then matches no earlier one
    parts = [fingerprint(), *(digests.get(path) or file_hash(path) for path in unity)]
    return sha256(json.dumps(parts).encode())


def load_manifests(out_dir: Path) -> list[tuple[Path, dict]]:
    """Every `<effect>/manifest.json` under out_dir, sorted by path (hidden folders, such as
    the stage folders of a build in progress, skipped). A manifest that cannot be read, or that
    lacks what validation reads, is an error naming the file and what is wrong."""
    found = []
    for m in sorted(out_dir.rglob(MANIFEST)):
        if any(part.startswith(".") for part in m.relative_to(out_dir).parts):
            continue
        try:
            data = json.loads(m.read_text("utf-8"))
        except (OSError, ValueError, RuntimeError) as exc:
            reason = getattr(exc, "strerror", None) or exc
            raise SwayError([Diagnostic(f"cannot read {_shown(m)}: {reason}")]) from None
        problem = _manifest_problem(data)
        if problem:
            raise _unusable(m, problem)
        found.append((m, data))
    return found


def _unusable(manifest: Path, problem: str) -> SwayError:
    return SwayError(
        [
            Diagnostic(
                f"{_shown(manifest)} is not a usable swaygen manifest: {problem}",
                hint="rebuild it with `swaygen build`",
            )
        ]
    )


def _manifest_problem(data: object) -> str | None:
    """What validation and the engine files need of a manifest, checked before they read it."""
    if not isinstance(data, dict):
        return f"expected an object, found {type(data).__name__}"
    variants = data.get("variants")
    if variants is None:
        return "`variants` is missing"
    if not isinstance(variants, list):
        return "`variants` is not a list"
    for i, v in enumerate(variants):
        if not isinstance(v, dict):
            return f"variant {i + 1} is not an object"
        if not isinstance(v.get("name"), str):
            return f"variant {i + 1} has no `name`"
        files = v.get("files")
        if not isinstance(files, dict) or not all(
            isinstance(f, str)
            or (isinstance(f, dict) and all(isinstance(x, str) for x in f.values()))
            for f in files.values()
        ):
            return f"`files` of variant {v['name']} is missing or malformed"
        for key in ("entry_points", "keywords"):
            if key in v and not isinstance(v[key], dict):
                return f"`{key}` of variant {v['name']} is not an object"
    if "shaders" in data and not isinstance(data["shaders"], dict):
        return "`shaders` is not an object"
    return None


@dataclass(frozen=True)
class JobSpec:
    """One validation job (a variant's files for one target), before the validators load."""

    target: str
    files: dict[str, Path]
    entries: dict[str, str]
    label: str
    part: object | None = None  # a shard's keyword part (ValidationJob.part)


def validation_specs(
    manifests: list[tuple[Path, dict]], shard: ShardPlan | None = None
) -> list[JobSpec]:
    """One validation job per variant and target, from manifests alone. An effect-scoped
    target's files (the same for many variants) are one job: its validator compiles every
    keyword combination the files declare. For a `shard`, that job covers the keyword
    combinations of the shard's variants, or, for a target that cannot split its file, is the
    job of the effect's lead shard alone (see swaygen.shard)."""
    from swaygen.targets import REGISTRY

    specs = []
    seen: set[tuple] = set()
    for mpath, manifest in manifests:
        folder = mpath.parent
        effect = manifest.get("effect")
        for v in manifest["variants"]:
            for target, files in v["files"].items():
                stages = files if isinstance(files, dict) else {"module": files}
                entries = v.get("entry_points", {}).get(target, {})
                key = (target, tuple(sorted((k, str(folder / f)) for k, f in stages.items())))
                if key in seen:
                    continue
                seen.add(key)
                scoped = target in v.get("keywords", {})
                part = None
                if shard is not None and scoped:
                    if not REGISTRY[target].validates_keyword_parts:
                        if not shard.lead(effect):
                            continue
                    else:
                        part = shard.part(effect, target)
                label = manifest.get("effect", v["name"]) if scoped else v["name"]
                if part is not None:
                    label += f" (shard {shard.index}/{shard.count})"
                specs.append(
                    JobSpec(
                        target=target,
                        files={k: folder / f for k, f in stages.items()},
                        entries={k: e for k, e in entries.items() if k in ("vertex", "fragment")},
                        label=label,
                        part=part,
                    )
                )
    return specs


def validation_jobs(manifests: list[tuple[Path, dict]]):
    """The validator's jobs for every variant and target named by the manifests."""
    from swaygen.validate import ValidationJob

    return [
        ValidationJob(target=s.target, files=s.files, entries=s.entries, label=s.label, part=s.part)
        for s in validation_specs(manifests)
    ]
