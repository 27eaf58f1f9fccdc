"""Command line: swaygen build | merge | validate | targets | explain.

Exit codes: 0 ok, 1 validation failed (or a validator is missing), 2 bad input or usage,
3 internal error (a bug in swaygen: please report it).
"""

from __future__ import annotations

import os
import sys
import time
import traceback
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table
from rich.text import Text

from swaygen import __version__
from swaygen.diagnostics import SwayError

EXIT_OK, EXIT_INVALID, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3

# Piped output (CI logs) gets wide tables instead of rich's 80-column default. No emoji codes:
# text from sources and file names (`// :warning:`, `root:x:0`) is printed as it is, never as
# pictures; markup is off for every line that carries such text (`markup=False`, `Text`).
out = Console(
    highlight=False, soft_wrap=True, emoji=False, width=None if sys.stdout.isatty() else 160
)
err = Console(stderr=True, highlight=False, soft_wrap=True, emoji=False)


def _out_folder(value: str) -> Path:
    if not value.strip():
        raise click.BadParameter("the output folder is empty: name a folder (e.g. `-o out`)")
    return Path(value)


def _report_sway_error(exc: SwayError) -> None:
    for d in exc.diagnostics:
        text = d.render(exc.sources)
        head, _, rest = text.partition("\n")
        err.print(head, style="bold red" if d.severity == "error" else "yellow", markup=False)
        if rest:
            err.print(rest, markup=False)


class _Group(click.Group):
    """Turns user errors into diagnostics and bugs into a short report request."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except SwayError as exc:
            _report_sway_error(exc)
            sys.exit(EXIT_BAD_INPUT)
        except (click.exceptions.Exit, click.ClickException, click.Abort, SystemExit):
            raise
        except KeyboardInterrupt:
            err.print("interrupted")
            sys.exit(130)
        except Exception:
            err.print(
                "swaygen: internal error (a bug in swaygen, not in your sources). "
                "Please report it with the trace below.",
                style="bold red",
                markup=False,
            )
            err.print(traceback.format_exc(), markup=False)
            sys.exit(EXIT_INTERNAL)


def _target_options(command):
    """The validator options the registered targets declare, as options of `command`; their
    values reach the command as one `options` dict."""
    from swaygen.targets import REGISTRY

    for target in reversed(list(REGISTRY)):
        for opt in reversed(target.options):
            command = click.option(
                opt.flag,
                opt.key,
                type=click.Choice(opt.choices),
                default=opt.default,
                show_default=True,
                help=opt.help,
            )(command)
    return command


def _options(kwargs: dict) -> dict[str, str]:
    from swaygen.targets import REGISTRY

    return {o.key: kwargs.pop(o.key) for t in REGISTRY for o in t.options if o.key in kwargs}


def _check_variant_filter(
    ctx: click.Context, param: click.Parameter, value: str | None
) -> str | None:
    """A malformed `--variant` is one usage error, before any source is compiled."""
    from swaygen.variant_filter import filter_terms

    try:
        filter_terms(value)
    except SwayError as exc:
        d = exc.diagnostics[0]
        raise click.BadParameter(d.message + (f"; {d.hint}" if d.hint else "")) from None
    return value


def _check_shard(
    ctx: click.Context, param: click.Parameter, value: str | None
) -> tuple[int, int] | None:
    from swaygen.shard import parse_shard

    if value is None:
        return None
    try:
        return parse_shard(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


def _out_option(help: str):
    return click.option(
        "-o",
        "--out",
        "out_dir",
        default="out",
        show_default=True,
        type=click.Path(path_type=str),
        callback=lambda _ctx, _param, value: _out_folder(value),
        help=help,
    )


_include_option = click.option(
    "-I",
    "--include",
    "include",
    multiple=True,
    type=click.Path(path_type=Path, exists=True, file_okay=False),
    help='A folder `import "..."` may read besides the sources\' own folders (repeatable).',
)

_jobs_option = click.option(
    "-j",
    "--jobs",
    type=click.IntRange(1, 256),
    default=None,
    help="Parallel validator processes (default: the core count).",
)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="swaygen")
def main() -> None:
    """swaygen: vertex-displacement shaders (wind, flutter, touch, shot) from effect sources.

    Effects are written in the .sway language; swaygen emits Cg/HLSL, Unity ShaderLab,
    GLSL ES 1.00, GLSL ES 3.00 and WGSL for every variant, a manifest.json per effect, and
    validates every file with real compilers (glslang, spirv-val, Mesa, naga).
    """


@main.command()
@click.argument("sources", nargs=-1, type=click.Path(path_type=Path))
@_out_option("Output folder; each effect goes to OUT/<effect>/.")
@click.option(
    "-t",
    "--target",
    "targets",
    multiple=True,
    help="Emit only this target (repeatable). See `swaygen targets`.",
)
@click.option(
    "--variant",
    "variant_filter",
    default=None,
    help="Only variants whose name matches this glob (e.g. '*_blend_*'), or axis=value terms "
    "(e.g. 'alpha=blend,players=4').",
    callback=_check_variant_filter,
)
@_include_option
@click.option("--no-validate", is_flag=True, help="Write the files without running validators.")
@_jobs_option
@_target_options
@click.option(
    "-v", "--verbose", is_flag=True, help="Print every validated file, not only failures."
)
@click.option(
    "--check",
    is_flag=True,
    help="Write nothing; exit 1 if OUT is stale (a build would change, add or remove files).",
)
@click.option(
    "--list",
    "list_only",
    is_flag=True,
    help="Write nothing; print every file a build would write (one path a line) and exit.",
)
@click.option(
    "--no-cache", is_flag=True, help="Ignore OUT/.swaygen-cache.json: rebuild and revalidate all."
)
@click.option(
    "--shard",
    metavar="K/N",
    default=None,
    callback=_check_shard,
    help="Build and validate only part K of N of the variants of all sources (a CI matrix "
    "job; the split depends only on the sources), into its own OUT; `swaygen merge` combines "
    "the N folders into what one full build writes.",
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
    shard,
    **rest,
) -> None:
    """Compile SOURCES (files or folders; default: spec/) into OUT/<effect>/ and validate.

    Unchanged sources are neither recompiled nor revalidated (content hashes in
    OUT/.swaygen-cache.json); unchanged files keep their modification time.
    """
    from swaygen.build import build as run_build

    t0 = time.perf_counter()
    result = run_build(
        list(sources) or None,
        out_dir,
        list(targets) or None,
        variant_filter,
        check=check or list_only,
        use_cache=not no_cache,
        include=list(include),
        shard=shard,
    )
    if list_only:  # for build systems: the outputs, nothing else on stdout
        for path in sorted(dict.fromkeys(result.outputs)):
            out.print(_shown(path), markup=False, highlight=False, soft_wrap=True)
        for failure in result.failures:
            _report_sway_error(failure.error)
        sys.exit(EXIT_BAD_INPUT if result.failures else EXIT_OK)
    for note in result.notes:
        err.print(f"warning: {note}", style="yellow", markup=False)
    for warning in result.warnings:
        _report_sway_error(warning)
    for failure in result.failures:
        _report_sway_error(failure.error)
    status = EXIT_OK
    if check:
        for path in result.stale:
            out.print(f"stale: {_shown(path)}", markup=False)
        verdict = f"{len(result.stale)} stale" if result.stale else "up to date"
        out.print(
            f"{_shown(out_dir)}: {verdict} ({result.file_count + len(result.stale)} files checked)",
            markup=False,
        )
        status = EXIT_INVALID if result.stale else EXIT_OK
    else:
        cached = (
            f", {len(result.cached_sources)} source(s) unchanged" if result.cached_sources else ""
        )
        out.print(
            f"built {len(result.manifests)} effect(s), {result.variant_count} variant(s), "
            f"{result.file_count} file(s) ({len(result.written)} written, "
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
            from swaygen.cache import BuildCache

            cache = None if no_cache or result.cache_error else BuildCache.load(out_dir)
            options = _options(rest)
            status = _validate(result.manifests, jobs, verbose, options, cache, result.shard)
            status = max(status, _check_unity_scripts(out_dir))
    if result.cache_error:
        err.print(f"error: {result.cache_error}", style="bold red", markup=False)
        status = max(status, EXIT_BAD_INPUT)
    if result.failures:
        names = ", ".join(f.path for f in result.failures)
        err.print(
            f"{len(result.failures)} source(s) failed: {names}", style="bold red", markup=False
        )
        status = max(status, EXIT_BAD_INPUT)
    out.print(f"total {time.perf_counter() - t0:.2f} s")
    sys.exit(status)


@main.command()
@click.argument(
    "shards", nargs=-1, required=True, metavar="SHARD_DIR...", type=click.Path(path_type=Path)
)
@_out_option("The folder to write (it must not exist, or be empty).")
def merge(shards, out_dir) -> None:
    """Combine the output folders of `swaygen build --shard K/N` (all N of them, any order)
    into OUT: exactly what one full build writes, manifests, swaygen-unity/ and
    .swaygen-cache.json included, so a later `swaygen build -o OUT` does nothing.

    Compiles nothing and reads no source; run it in the checkout the shards were built from.
    Refuses (exit 2, nothing written) shards that are missing, given twice, of different
    builds (sources, options, swaygen version) or overlapping. Where the shards were
    validated, the Unity C# files it writes are compiled (mcs), as a build does.
    """
    from swaygen.shard import merge as run_merge

    t0 = time.perf_counter()
    result = run_merge(list(shards), out_dir)
    out.print(
        f"merged {len(shards)} shard(s): {result.effects} effect(s), {result.variants} "
        f"variant(s), {result.files} file(s) into {_shown(out_dir)}",
        markup=False,
    )
    status = _check_unity_scripts(out_dir) if result.validated else EXIT_OK
    out.print(f"total {time.perf_counter() - t0:.2f} s")
    sys.exit(status)


@main.command()
@click.argument("directory", default="out", type=click.Path(path_type=Path))
@_jobs_option
@_target_options
@click.option("-q", "--quiet", is_flag=True, help="List only the files that failed.")
def validate(directory, jobs, quiet, **rest) -> None:
    """Validate every file named by the manifests under DIRECTORY (default: out/)."""
    from swaygen.build import load_manifests

    if not directory.is_dir():
        raise SwayError([_diag(f"no such directory: {directory}")])
    manifests = load_manifests(directory)
    if not manifests:
        raise SwayError([_diag(f"no manifest.json under {directory}; run `swaygen build` first")])
    sys.exit(_validate(manifests, jobs, not quiet, _options(rest)))


def _check_unity_scripts(out_dir: Path) -> int:
    """Compile the generated Unity C# (driver, ShaderGUI) with mcs against swaygen's stub
    UnityEngine/UnityEditor; without mcs, one line says that this check did not run."""
    import tempfile

    from swaygen.build import ENGINE_FOLDER
    from swaygen.targets.unity import csharp

    folder = out_dir / ENGINE_FOLDER
    sources = sorted(folder.rglob("*.cs")) if folder.is_dir() else []
    if not sources:
        return EXIT_OK
    if csharp.find_mcs() is None:
        err.print(
            f"note: mcs not found: {_shown(folder)} (Unity C# driver and ShaderGUI) was not "
            "compiled (apt-get install mono-mcs)",
            style="yellow",
            markup=False,
        )
        return EXIT_OK
    with tempfile.TemporaryDirectory(prefix="swaygen-mcs-") as tmp:
        errors = csharp.compile_csharp(sources, Path(tmp))
    for line in errors:
        err.print(f"error: {line} [mcs]", style="red", markup=False)
    shown = f"{len(sources)} C# file(s) in {_shown(folder)}"
    out.print(
        f"unity scripts: {shown} {'failed' if errors else 'compiled'} (mcs, stub Unity API)",
        markup=False,
    )
    return EXIT_INVALID if errors else EXIT_OK


def _diag(message: str):
    from swaygen.diagnostics import Diagnostic

    return Diagnostic(message)


def _validate(
    manifests, jobs, verbose: bool, options: dict[str, str], cache=None, shard=None
) -> int:
    """Validate every file the manifests name (skipping jobs the cache has seen pass with the
    same validators); print a table and the findings, mapped back to the .sway source.
    `shard`: a --shard build's plan: validate its part only, and record for `merge` what the
    split jobs found. Returns the exit status."""
    from swaygen.build import validation_specs
    from swaygen.targets import REGISTRY

    specs = validation_specs(manifests, shard)
    used = sorted({s.target for s in specs})
    for target in used:
        for notice in REGISTRY[target].notices(options):
            err.print(f"note: {notice}", style="yellow", markup=False)
    keys = {}
    if cache is not None:
        from swaygen.validate.runner import validators_for

        checks = {t: [v.identity() for v in validators_for(t, options)] for t in used}
        keys = {
            id(s): cache.job_key(s.target, s.entries, s.files, checks[s.target])
            for s in specs
            if s.part is None  # a shard's part of a job is not the job: never cached
        }
    pending = [s for s in specs if not (keys.get(id(s)) and cache.validated.get(keys[id(s)]))]
    pending_ids = {id(s) for s in pending}
    cached_files = {
        p: s.target for s in specs if id(s) not in pending_ids for p in s.files.values()
    }
    t0 = time.perf_counter()
    results = []
    if pending:
        from swaygen.validate import ValidationJob, ValidatorUnavailable, validate_jobs

        vjobs = [ValidationJob(s.target, s.files, s.entries, s.label, s.part) for s in pending]
        try:
            if out.is_terminal:
                from rich.progress import Progress

                with Progress(console=out, transient=True) as progress:
                    task = progress.add_task("validating", total=len(vjobs))
                    results = validate_jobs(
                        vjobs,
                        jobs or os.cpu_count(),
                        progress=lambda done, total: progress.update(task, completed=done),
                        options=options,
                    )
            else:
                results = validate_jobs(vjobs, jobs or os.cpu_count(), options=options)
        except ValidatorUnavailable as exc:
            err.print(f"error: validator unavailable: {exc}", style="bold red", markup=False)
            return EXIT_INVALID
        if cache is not None:
            for spec, r in zip(pending, results, strict=True):
                if r.ok and keys.get(id(spec)):
                    cache.validated[keys[id(spec)]] = True
            try:
                cache.save()
            except OSError as exc:  # the results stand; they are validated again next time
                err.print(
                    f"warning: cannot write {_shown(cache.path)}: {exc.strerror or exc}",
                    style="yellow",
                    markup=False,
                )
    seconds = time.perf_counter() - t0
    if shard is not None:
        _record_split_jobs(shard, pending, results, options)
    rows: dict[Path, dict[str, bool]] = {}
    targets: dict[Path, str] = {}
    findings = []
    for r in results:
        for path in r.job.files.values():
            rows.setdefault(path, {})
            targets[path] = r.job.target
        for c in r.checks:
            cell = rows.setdefault(c.file, {})
            cell[c.validator] = cell.get(c.validator, True) and c.ok
            targets.setdefault(c.file, r.job.target)
        findings.extend(f for f in r.findings if f.severity == "error")
        if not r.checks:
            for path in r.job.files.values():
                rows[path]["(none ran)"] = False
    validators = sorted({v for cells in rows.values() for v in cells})
    failed = [p for p, cells in rows.items() if not cells or not all(cells.values())]
    for path, target in cached_files.items():  # passed before with this very content
        rows.setdefault(path, {})
        targets.setdefault(path, target)
    title = f"validation: {len(rows)} files, {len(failed)} failed"
    if cached_files:
        title += f", {len(cached_files)} unchanged since they passed"
    table = Table(title=f"{title} ({seconds:.2f} s)")
    table.add_column("file", overflow="fold")
    table.add_column("target")
    for v in validators:
        table.add_column(v)
    table.add_column("result")
    for path in sorted(rows):
        cells = rows[path]
        if not verbose and path not in failed:
            continue
        table.add_row(
            Text(_shown(path)),
            targets[path],
            *[("ok" if cells[v] else "FAIL") if v in cells else "-" for v in validators],
            "[bold red]FAIL[/bold red]"
            if path in failed
            else ("[green]ok (cached)[/green]" if path in cached_files else "[green]ok[/green]"),
        )
    if verbose or failed:
        out.print(table)
    else:
        out.print(table.title + ": all passed")
    from swaygen.sourcemap import origin_of, render_origin

    for f in findings:
        where = (
            f"{f.file}:{f.line}" + (f":{f.column}" if f.column else "") if f.line else str(f.file)
        )
        err.print(f"{where}: error: [{f.validator}] {f.message}", markup=False)
        span = origin_of(Path(f.file), f.line) if f.line else None
        if span is not None:
            err.print(render_origin(span), markup=False)
    return EXIT_INVALID if failed else EXIT_OK


def _record_split_jobs(shard, specs, results, options: dict[str, str]) -> None:
    """For `merge`: each split job (target and files) -> its key as the whole job (a full
    build's cache key) and whether this shard's part of it passed. Merge marks the whole job
    passed when every shard with a part of it passed it under the same key."""
    from swaygen.cache import BuildCache
    from swaygen.shard import job_id, record_validation
    from swaygen.validate.runner import validators_for

    found = {}
    for spec, r in zip(specs, results, strict=True):
        if spec.part is None:
            continue
        checks = [v.identity() for v in validators_for(spec.target, options)]
        key = BuildCache.job_key(spec.target, spec.entries, spec.files, checks)
        found[job_id(spec.target, spec.files.values())] = {"key": key, "ok": r.ok}
    record_validation(shard.out_dir, options, found)


def _shown(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


@main.command()
@click.option("--markdown", is_flag=True, help="Print the README's target table.")
def targets(markdown) -> None:
    """List the targets and the files each variant produces."""
    from swaygen.targets import REGISTRY, markdown_table

    if markdown:
        click.echo(markdown_table(), nl=False)
        return

    table = Table(title="targets")
    table.add_column("name")
    table.add_column("files per variant")
    table.add_column("description")
    for t in REGISTRY:
        table.add_row(t.name, t.describe_files(), t.description)
    out.print(table)


@main.command()
@click.argument("file", type=click.Path(path_type=Path, exists=True, dir_okay=False))
@click.option(
    "--variant",
    "variant_filter",
    default=None,
    help="Show the IR of this variant.",
    callback=_check_variant_filter,
)
@_include_option
def explain(file, variant_filter, include) -> None:
    """Show FILE's effects: variants, interface (uniforms, attributes, channels) and IR."""
    from swaygen.explain import explain_file

    click.echo(explain_file(file, variant_filter, include))


if __name__ == "__main__":
    main()
