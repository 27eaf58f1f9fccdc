"""Parsing, checking and compiling the sources of a build (the compiler is imported only when
a source must be compiled), the library files no source read, and a shard's split."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import TYPE_CHECKING

from swaygen.diagnostics import Diagnostic, Span, SwayError
from swaygen.project.cache import BuildCache, dep_digest
from swaygen.project.result import BuildResult, SourceFailure
from swaygen.project.sources import read_paths, source_id

if TYPE_CHECKING:
    from swaygen.compiler import CompiledEffect
    from swaygen.front.loader import Program
    from swaygen.ir.effect import EffectIR
    from swaygen.project.shard import ShardPlan
    from swaygen.targets import TargetList
    from swaygen.variant_filter import VariantFilter


def check_libraries(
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
    parses: dict = {}  # each file parsed once, however many libraries reach it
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
                program = load_program(lib, roots=roots, parsed=parses)
            except SwayError as exc:
                span = exc.diagnostics[0].span if exc.diagnostics else None
                where = os.path.realpath(span.path) if span is not None else real
                if where not in reported:
                    reported.add(where)
                    result.failures.append(SourceFailure(lib.as_posix(), exc))
                # the files it read before the error parsed: they are not loaded again on their
                # own (a chain of libraries importing each other costs one walk, not one each)
                used.update(r for r in read_paths(exc.sources) if r not in (where, real))
                continue
            deps = program_deps(program)
            if cache is not None:
                cache.record_library(ident, key, deps)
        used.update(r for r in read_paths(deps) if r != real)
        parsed.add(ident)
        unused.append(lib)
    for lib in unused:
        if os.path.realpath(lib) not in used:  # not even imported by another unused library
            result.notes.append(
                f"{lib.as_posix()} defines no effect and no source of this build imports it: "
                "nothing was built from it"
            )
    return parsed


def compile_shard(
    found: list[Path],
    out_dir: Path,
    targets: TargetList,
    variant_filter: VariantFilter | None,
    roots: tuple[Path, ...],
    shard: tuple[int, int],
    result: BuildResult,
) -> tuple[ShardPlan, list[tuple[str, None, tuple]], dict[str, str]]:
    """Check every source, split the variants of all of them, then compile this shard's part."""
    from swaygen.project.shard import split

    t0 = time.perf_counter()
    loaded = []
    shown: dict[str, str] = {}
    for src in found:
        ident = source_id(src, out_dir)
        shown[ident] = src.as_posix()
        try:
            loaded.append((src, ident, load_source(src, roots)))
        except SwayError as exc:
            result.failures.append(SourceFailure(src.as_posix(), exc))
    effects = [
        (e, variant_filter.select(e.variants()) if variant_filter else e.variants())
        for _s, _i, (_p, checked) in loaded
        for e in checked
    ]
    plan = split(effects, *shard)
    plan.out_dir = out_dir
    plans = []
    for src, ident, (program, checked) in loaded:
        try:
            compiled = compile_source(
                src, targets, variant_filter, roots, plan.own, (program, checked)
            )
            plans.append((ident, None, compiled))
        except SwayError as exc:
            result.failures.append(SourceFailure(src.as_posix(), exc))
    result.codegen_seconds += time.perf_counter() - t0
    return plan, plans, shown


def load_source(src: Path, roots: tuple[Path, ...]) -> tuple[Program, list[EffectIR]]:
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


def compile_source(
    src: Path,
    targets: TargetList,
    variant_filter: VariantFilter | None,
    roots: tuple[Path, ...],
    only: dict[str, list[str]] | None = None,
    loaded: tuple[Program, list[EffectIR]] | None = None,
) -> tuple[list[CompiledEffect], dict[str, str]]:
    """Compile one source (`only`: effect -> the variants to emit, for a shard; `loaded`: the
    source already parsed and checked) -> its effects and the digests of what it read."""
    from swaygen.compiler import compile_program

    program, effects = loaded or load_source(src, roots)
    from swaygen.project.costs import attach

    compiled = compile_program(program, targets, variant_filter, only, effects)
    attach(compiled)
    return compiled, program_deps(program)


def program_deps(program: Program) -> dict[str, str]:
    """The digests of every file a loaded program read, as the cache records them."""
    deps = {}
    for reached, display in program.reached.items():
        dep = str(Path.cwd() / reached)  # absolute, as written: links are followed when read
        deps[dep] = dep_digest(dep, program.sources[display].encode("utf-8"))
    for display, text in program.sources.items():
        if display.startswith("<"):  # a shipped library
            deps[display] = dep_digest(display, text.encode("utf-8"))
    return deps
