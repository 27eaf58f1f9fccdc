"""The build step: compile sources, write `out/<effect>/` atomically, validate what was written.

Kept import-light: a build where nothing changed reads hashes and manifests only, and never
imports the compiler or the validators. The parts: sources (discovery), compiling, manifests,
outputs (ownership, pruning), writing, engine_files (Unity's), result; this module runs them.
"""

from __future__ import annotations

import contextlib
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING

from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.front.roots import project_roots
from swaygen.project import compiling
from swaygen.project.cache import BuildCache, sha256
from swaygen.project.engine_files import write_engine_files
from swaygen.project.fileio import fix_private_modes, folder_lock
from swaygen.project.manifests import ENGINE_FOLDERS, Manifests, folder_owner
from swaygen.project.messages import cannot_write, out_dir_error, shown_file, write_message
from swaygen.project.outputs import (
    claim_names,
    owns_output,
    prune_removed_effects,
    remove_leftovers,
)
from swaygen.project.result import BuildResult, SourceFailure
from swaygen.project.sources import (
    DEFAULT_SPEC_DIR,
    find_sources,
    nothing_to_build,
    read_paths,
    source_id,
    source_of,
)
from swaygen.project.writing import reuse, write_source
from swaygen.targets import TARGET_NAMES, TargetList, normalize_targets
from swaygen.variant_filter import VariantFilter, no_match, parse_filter

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

DEFAULT_OUT_DIR = Path("out")


def build(
    sources: Sequence[Path | str] | None = None,
    out_dir: Path | str = DEFAULT_OUT_DIR,
    targets: Sequence[str] | None = None,
    variant_filter: str | VariantFilter | None = None,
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
            raise out_dir_error(Path(out_dir), exc) from None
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
    targets: Sequence[str] | None = None,
    variant_filter: str | VariantFilter | None = None,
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

    `shard` (K, N): build only part K of N of the variants (see swaygen.project.shard): every
    source is compiled (the split depends on all of them), manifests list the part's variants,
    no Unity C# files are written, and `<out>/.swaygen-shard.json` records the split for
    `merge`."""
    if str(out_dir) == "":
        raise SwayError([Diagnostic("the output folder is empty (`-o ''`): name a folder")])
    # each parsed once, here: the compiler takes them as they are
    targets: TargetList = normalize_targets(targets)
    variant_filter = parse_filter(variant_filter)
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise SwayError([Diagnostic(f"output folder {out_dir} exists and is not a folder")])
    found = find_sources(sources)
    roots = project_roots(sources or [DEFAULT_SPEC_DIR], include or [])
    result = BuildResult()
    full = variant_filter is None and set(targets) == set(TARGET_NAMES)
    on_disk = Manifests()  # the manifests several phases below read: parsed once
    libraries: set[str] | None = None  # the source ids of the libraries that parsed
    if not found.sources:  # a broken effect file looks like a library: say so, not "nothing"
        libraries = compiling.check_libraries(found.libraries, set(), roots, out_dir, result)
        if result.failures:
            return result
        # a folder whose last effect source is gone still has its output to remove
        if not (full and shard is None and owns_output(out_dir, found.folders, on_disk)):
            raise nothing_to_build(sources, len(found.libraries))
    cache = BuildCache.load(out_dir) if use_cache else BuildCache(out_dir)
    if cache.problem:
        result.notes.append(
            f"ignoring {shown_file(cache.path)} ({cache.problem}): rebuilding every source"
        )
    # sorted: imports may read any root, so the order in which folders were named does not
    # matter, and one source built alone with `-I` for the others' folders (the CMake module's
    # per-source steps) shares its cache entries with a build of them all
    key = BuildCache.source_key(
        targets, None if variant_filter is None else variant_filter.text, sorted(map(str, roots))
    )
    # A shard writes exactly its part: its manifests list its variants, not a merge with the
    # folder's previous ones. Its cache entries never pass for a full build's.
    whole = full or shard is not None
    record_key = key if shard is None else sha256(f"{key} shard {shard[0]}/{shard[1]}".encode())
    t1 = time.perf_counter()
    try:
        remove_leftovers(out_dir, cache, result, check, on_disk)
    except OSError as exc:
        result.notes.append(
            f"could not remove a killed build's leftovers: {write_message(exc, out_dir)}"
        )
    result.write_seconds += time.perf_counter() - t1

    # 1. compile what changed
    plans: list[tuple[str, dict | None, tuple | None]] = []  # (source id, cache entry, compiled)
    shown: dict[str, str] = {}
    if (
        shard is not None
    ):  # every source is checked before any is compiled: see compiling.compile_shard
        result.shard, plans, shown = compiling.compile_shard(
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
            plans.append(
                (ident, None, compiling.compile_source(src, targets, variant_filter, roots))
            )
        except SwayError as exc:
            result.failures.append(SourceFailure(src.as_posix(), exc))
        result.codegen_seconds += time.perf_counter() - t0

    # the library files of named folders: each is read by a source, or parsed now
    if libraries is None and found.libraries:
        used = set()
        for _ident, entry, compiled in plans:
            used |= read_paths(entry["deps"] if entry else compiled[1])
        for failure in result.failures:
            used |= read_paths(failure.error.sources)
        libraries = compiling.check_libraries(  # --check trusts no cache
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
        return any(folder_owner(out_dir / ce.name, on_disk) == ident for ce in compiled[0])

    compiled_first = sorted((p for p in plans if p[1] is None), key=lambda p: not owns_a_folder(p))
    for ident, entry, compiled in [p for p in plans if p[1] is not None] + compiled_first:
        if entry is not None:
            writable.append((ident, entry, None))
            continue
        try:
            claim_names(compiled[0], owner, ident, shown, out_dir, in_build, on_disk)
        except SwayError as exc:
            result.failures.append(SourceFailure(shown[ident], exc))
            continue
        writable.append((ident, None, compiled))

    # 3. write
    t1 = time.perf_counter()
    reused: list[Path] = []
    for ident, entry, compiled in writable:
        if entry is not None:
            reused.extend(reuse(entry, shown[ident], out_dir, result, on_disk))
            continue
        try:
            write_source(ident, compiled, out_dir, cache, record_key, result, whole, check, on_disk)
        except SwayError as exc:
            result.failures.append(SourceFailure(shown[ident], exc))
        except OSError as exc:
            result.failures.append(SourceFailure(shown[ident], cannot_write(exc, out_dir)))
    fix_private_modes(reused)  # once: each call reads the umask
    matched = result.variant_count  # a shard's part may be empty where the build's is not
    if result.shard is not None:
        matched = sum(len(names) for names in result.shard.variants.values())
    if variant_filter and not matched and not result.failures:
        compiled_effects = [ce.effect for _i, _e, c in plans if c is not None for ce in c[0]]
        raise SwayError([no_match(variant_filter, compiled_effects)])
    pruned: set[str] = set()
    if full and found.folders and shard is None:
        # a named folder is the complete set of effect sources under it
        # (see `outputs.prune_removed_effects`)
        built = {ident for ident, _e, _c in writable} | libraries
        try:
            pruned = prune_removed_effects(
                out_dir, cache, owner, built, found.folders, result, check, on_disk
            )
        except OSError as exc:
            result.notes.append(f"could not remove old output: {write_message(exc, out_dir)}")
    try:
        if shard is None:  # a shard's manifests are partial: merge writes these
            write_engine_files(out_dir, result, False, check, cache, on_disk, pruned)
    except OSError as exc:
        result.failures.append(SourceFailure(", ".join(ENGINE_FOLDERS), cannot_write(exc, out_dir)))
    except SwayError as exc:  # a manifest already in out/ that cannot be read
        result.failures.append(SourceFailure(", ".join(ENGINE_FOLDERS), exc))
    result.write_seconds += time.perf_counter() - t1
    result.stale = list(dict.fromkeys(result.stale))  # a leftover is found twice in --check
    if result.shard is not None and not check:
        from swaygen.project.shard import RECORD, write_record

        sources_of = {
            os.path.abspath(shown[ident]): (ident, [ce.name for ce in compiled[0]])
            for ident, _e, compiled in writable
        }
        try:
            out_dir.mkdir(parents=True, exist_ok=True)  # a shard may have no variant at all
            write_record(out_dir, result.shard, key, sources_of)
        except OSError as exc:
            result.failures.append(SourceFailure(RECORD, cannot_write(exc, out_dir)))
    if not check and use_cache:
        try:
            cache.save()
        except OSError as exc:
            result.cache_error = (
                f"cannot write {shown_file(cache.path)}: {exc.strerror or exc} "
                "(the outputs above were written; the next build rebuilds every source)"
            )
    return result
