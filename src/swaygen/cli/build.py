"""`swaygen build`: compile sources into OUT/<effect>/ and validate what was written."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import click

from swaygen.cli.options import (
    PROTECTED,
    Command,
    check_targets,
    check_variant_filter,
    file_option,
    format_option,
    include_option,
    jobs_option,
    out_option,
    report_of,
    report_sway_error,
    show,
    start_report,
    target_option_values,
    target_options,
)
from swaygen.console import err, out, shown_path
from swaygen.diagnostics import Diagnostic, FileLine, SwayError
from swaygen.exit_codes import EXIT_BAD_INPUT, EXIT_INVALID, EXIT_OK

_STALE = "stale: a build would change, add or remove this file (run `swaygen build`)"


def _check_shard(
    ctx: click.Context, param: click.Parameter, value: str | None
) -> tuple[int, int] | None:
    if value is None:
        return None
    from swaygen.project.shard import parse_shard  # here: a build without --shard never needs it

    try:
        return parse_shard(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


@click.command(cls=Command)
@click.argument("sources", nargs=-1, type=click.Path(path_type=Path))
@out_option("Output folder; each effect goes to OUT/<effect>/.")
@click.option(
    "-t",
    "--target",
    "targets",
    multiple=True,
    callback=check_targets,
    help="Emit only this target (repeatable). See `swaygen targets`.",
)
@click.option(
    "--variant",
    "variant_filter",
    default=None,
    help="Only variants whose name matches this glob (e.g. '*_blend_*'), or axis=value terms "
    "(e.g. 'alpha=blend,players=4'). One that selects no variant is an error (exit 2) naming "
    "the axes, sizes or variants there are.",
    callback=check_variant_filter,
)
@include_option
@click.option("--no-validate", is_flag=True, help="Write the files without running validators.")
@jobs_option
@target_options
@click.option(
    "-v", "--verbose", is_flag=True, help="Print every validated file, not only failures."
)
@click.option(
    "--check",
    is_flag=True,
    help="Write nothing; exit 1 if OUT is stale (a build would change, add or remove files), "
    "2 if a source fails (it cannot be checked).",
)
@click.option(
    "--list",
    "list_only",
    is_flag=True,
    help="Write nothing; print every file a build would write (one path a line) and exit. "
    "Not with --check.",
)
@click.option(
    "--no-cache", is_flag=True, help="Ignore OUT/.swaygen-cache.json: rebuild and revalidate all."
)
@click.option(
    "--depfile",
    type=click.Path(path_type=Path, dir_okay=False),
    default=None,
    callback=file_option,
    help="Also write a Make/Ninja depfile to FILE: every output depends on the sources, their "
    "imports and swaygen's own files (for CMake's DEPFILE and Ninja's `depfile =`). Written "
    "once every source built (with --list too: the outputs a build would write).",
)
@click.option(
    "--list-file",
    type=click.Path(path_type=Path, dir_okay=False),
    default=None,
    callback=file_option,
    help="Also write to FILE what --list prints (every file of the build, one path a line), "
    "rewritten only when that changes: a build system's configure step can depend on it (CMake's "
    "module reconfigures only when a source's set of files changes). Written once every source "
    "built.",
)
@format_option
@click.option(
    "--shard",
    metavar="K/N",
    default=None,
    callback=_check_shard,
    help="Build and validate only part K of N of the variants of all sources (a CI matrix "
    "job; the split depends only on the sources), into its own OUT; `swaygen merge` combines "
    "the N folders into what one full build writes.",
)
@click.option(
    "--budget",
    type=click.IntRange(min=0),
    default=None,
    metavar="N",
    help="Warn, at the effect's line, for each variant whose vertex stage has more than N "
    "SPIR-V instructions (the manifest's `cost`), naming the terms that cost it most.",
)
@click.option(
    "--fragment-budget",
    type=click.IntRange(min=0),
    default=None,
    metavar="N",
    help="The same for the fragment stage.",
)
@click.option(
    "--budget-error",
    is_flag=True,
    help="A variant over a budget is an error: the build fails (exit 1, as for validation).",
)
def build(
    sources,
    out_dir,
    targets,
    variant_filter,
    include,
    no_validate,
    jobs,
    verbose,
    check,
    list_only,
    no_cache,
    report_format,
    report_file,
    depfile,
    list_file,
    shard,
    budget,
    fragment_budget,
    budget_error,
    **rest,
) -> None:
    """Compile SOURCES (files or folders; default: spec/) into OUT/<effect>/ and validate.

    A folder is the complete set of effects under it: every .sway file in it is parsed (one
    that defines no effect is a library, and a warning when no source imports it), and the
    output of its sources that are gone, or no longer define an effect, is removed. Output of
    sources elsewhere is left alone.

    Unchanged sources are neither recompiled nor revalidated (content hashes in
    OUT/.swaygen-cache.json); unchanged files keep their modification time.
    """
    from swaygen.project.build import build as run_build

    if list_only and report_format != "text" and report_file is None:
        raise click.UsageError("--list prints the file list on stdout: give --format-output FILE")
    if depfile is not None and check:
        raise click.UsageError("--depfile does not go with --check, which writes nothing")
    if list_file is not None and check:
        raise click.UsageError("--list-file does not go with --check, which writes nothing")
    if (list_only or list_file is not None) and any(c in str(out_dir) for c in "\r\n"):
        # one path a line: a line break in OUT would make one output read as two
        raise click.UsageError(
            f"--list{'-file' if not list_only else ''} writes one path a line, and the output "
            f"folder's name {str(out_dir)!r} has a line break: rename it"
        )
    if check and list_only:
        raise click.UsageError(
            "--check and --list do not go together: --check compares OUT with a build, "
            "--list prints what a build would write"
        )
    from swaygen.project import side_files

    named = [*(list(sources) or [Path("spec")]), *include]
    for option, path in (("--depfile", depfile), ("--list-file", list_file)) + (
        (("--format-output", report_file),) if report_format != "text" else ()
    ):
        why = path and side_files.sources_clash(option, path, named, Path(out_dir))
        if why:  # before anything is built: a source is never overwritten
            raise SwayError([Diagnostic(why)])
    start_report(report_format, report_file)
    will_validate = not (no_validate or check or list_only)
    if will_validate:
        from swaygen.project.cache import CACHE_FILE

        if no_cache or not (Path(out_dir) / CACHE_FILE).is_file():
            # Nothing cached: the validators will run, so their worker processes start (and
            # naga's device, ~0.5 s, opens) during codegen.
            from swaygen.targets import REGISTRY

            options = target_option_values(dict(rest))  # a copy: the build takes `rest` below
            chosen = [t for t in targets if t in REGISTRY] if targets else REGISTRY.names()
            validators = (v for t in chosen for v in REGISTRY[t].validators(options))
            for warm in dict.fromkeys(filter(None, (v.warm_up() for v in validators))):
                warm(jobs)
    t0 = time.perf_counter()
    result = run_build(
        list(sources) or None,
        out_dir,
        targets or None,
        variant_filter,
        check=check or list_only,
        use_cache=not no_cache,
        include=list(include),
        shard=shard,
        waiting=lambda: err.print(
            f"waiting for another build of {shown_path(Path(out_dir))} to finish", markup=False
        ),
    )
    # what no file the build writes beside its output may replace (--format-output's too)
    written = (
        [*result.deps, *(f.path for f in result.failures)],
        [*result.outputs, *result.written, *result.removed],
    )
    click.get_current_context().meta[PROTECTED] = written
    depfile_error = _write_depfile(depfile, result, written)
    depfile_error = _write_list_file(list_file, result, written) or depfile_error
    if list_only:  # for build systems: the outputs, nothing else on stdout
        for line in _listed(result):
            out.print(line, markup=False, highlight=False, soft_wrap=True)
        for failure in result.failures:
            report_sway_error(failure.error)
        sys.exit(EXIT_BAD_INPUT if result.failures or depfile_error else EXIT_OK)
    for note in result.notes:
        show(Diagnostic(note, severity="warning"))
    for warning in result.warnings:
        report_sway_error(warning)
    for failure in result.failures:
        report_sway_error(failure.error)
    status = EXIT_OK
    over_budget = EXIT_OK
    if budget is not None or fragment_budget is not None:
        over_budget = _check_budget(result, budget, fragment_budget, budget_error, sources, include)
    if check:
        report = report_of(click.get_current_context())
        for path in result.stale:
            out.print(f"stale: {shown_path(path)}", markup=False)
            if report is not None:  # for CI, a stale file is an error in that file
                report.add(Diagnostic(_STALE, emitted=FileLine(shown_path(path))))
        # "up to date" only when every source could be compiled and compared
        verdict = [f"{len(result.stale)} stale"] if result.stale else []
        if result.failures:
            verdict.append(f"{len(result.failures)} source(s) failed and were not checked")
        out.print(
            f"{shown_path(out_dir)}: {', '.join(verdict) or 'up to date'} "
            f"({result.file_count + len(result.stale)} files checked)",
            markup=False,
        )
        status = EXIT_INVALID if result.stale else EXIT_OK
    else:
        cached = (
            f", {len(result.cached_sources)} source(s) unchanged" if result.cached_sources else ""
        )
        # a failed source's files are kept as they were, and not counted (it built nothing)
        failed = f"{len(result.failures)} source(s) failed; " if result.failures else ""
        # a variant no chosen target wrote (an effect with a field, for targets that generate no
        # update pass) is not counted as built: the summary says how many were left out so
        empty = result.targetless_variant_count
        left_out = f" ({empty} left out by every target)" if empty else ""
        out.print(
            f"{failed}built {len(result.manifests)} effect(s), {result.variant_count - empty} "
            f"variant(s){left_out}, {result.file_count} file(s) ({len(result.written)} written, "
            f"{len(result.unchanged)} unchanged, {len(result.removed)} removed{cached}) "
            f"in {result.codegen_seconds + result.write_seconds:.2f} s"
        )
        if result.shard is not None:
            plan = result.shard
            total = sum(len(v) for v in plan.variants.values())
            out.print(
                f"shard {plan.index}/{plan.count}: {result.variant_count} of {total} variant(s)"
            )
        if not no_validate and (result.manifests or result.shard is not None):
            from swaygen.project.cache import BuildCache
            from swaygen.project.validation import run_validation, start_project_checks

            cache = None if no_cache or result.cache_error else BuildCache.load(out_dir)
            options = target_option_values(rest)
            scripts = start_project_checks(out_dir, show, cache)  # mcs runs during validation
            status = run_validation(
                result.manifests, jobs, verbose, options, show, cache, result.shard
            )
            status = max(status, scripts())
    status = max(status, over_budget)
    if result.cache_error:
        show(Diagnostic(result.cache_error))
        status = max(status, EXIT_BAD_INPUT)
    if depfile_error:
        status = max(status, EXIT_BAD_INPUT)
    if result.failures:
        names = ", ".join(f.path for f in result.failures)
        err.print(
            f"{len(result.failures)} source(s) failed: {names}", style="bold red", markup=False
        )
        status = max(status, EXIT_BAD_INPUT)
    if not check:  # --check's last line is its verdict (`out: up to date (...)`), for CI logs
        out.print(f"total {time.perf_counter() - t0:.2f} s")
    sys.exit(status)


def _check_budget(result, vertex, fragment, as_error, sources, include) -> int:
    """Report the variants over a budget (see swaygen.project.budget); the status to exit with."""
    from swaygen.front.roots import project_roots
    from swaygen.project import budget

    roots = project_roots(list(sources) or [Path("spec")], list(include))
    severity = "error" if as_error else "warning"
    found = budget.check(result.manifests, vertex, fragment, roots, severity)
    for error in found:
        report_sway_error(error)
    return EXIT_INVALID if found and as_error else EXIT_OK


def _listed(result) -> list[str]:
    """What --list prints: every output once, sorted, as shown_path spells it."""
    return [shown_path(path) for path in sorted(dict.fromkeys(result.outputs))]


def _clash(option: str, path: Path, written: tuple[list, list]) -> bool:
    """Whether `path` is a file the build read or wrote (then one line is printed)."""
    from swaygen.project import side_files

    why = side_files.outputs_clash(option, path, *written)
    if why:
        show(Diagnostic(why))
    return bool(why)


def _write_list_file(path: Path | None, result, written: tuple[list, list]) -> bool:
    """--list-file: --list's lines into FILE, left alone (modification time too) when they are
    already its content; not after a failed source (its outputs are not known). Returns True on
    an error (one line printed)."""
    if path is None or result.failures:
        return False
    if _clash("--list-file", path, written):
        return True
    from swaygen.project import side_files

    text = "".join(f"{line}\n" for line in _listed(result))
    try:
        side_files.write(path, text.encode("utf-8"))
    except OSError as exc:
        show(Diagnostic(f"cannot write {shown_path(path)}: {exc.strerror or exc}"))
        return True
    return False


def _write_depfile(path: Path | None, result, written: tuple[list, list]) -> bool:
    """Write the depfile (before validation: it names what was written, whatever validators
    say of it). Not after a failed source: the step fails, so the build tool reruns it anyway,
    and the previous depfile stays as it was. Returns True on an error (one line printed)."""
    if path is None or result.failures:
        return False
    if _clash("--depfile", path, written):
        return True
    from swaygen.project import depfile

    try:
        depfile.write(path, result.outputs, result.deps)
    except OSError as exc:
        reason = exc.strerror or exc
        if isinstance(exc, FileExistsError) and exc.filename:  # a file where a folder must be
            reason = f"{shown_path(Path(exc.filename))} is not a folder"
        show(Diagnostic(f"cannot write {shown_path(path)}: {reason}"))
        return True
    except SwayError as exc:
        report_sway_error(exc)
        return True
    return False
