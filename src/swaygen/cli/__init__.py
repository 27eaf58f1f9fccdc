"""Command line: swaygen build | merge | validate | verify | preview | serve | targets | explain.

Exit codes: 0 ok, 1 validation failed (or a validator is missing), 2 bad input or usage,
3 internal error (a bug in swaygen: please report it), 130 / 143 stopped by Ctrl-C / SIGTERM,
141 the output was closed; the names are in swaygen.exit_codes.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from signal import SIGINT, SIGTERM
from typing import NoReturn

import click

from swaygen import __version__
from swaygen.console import err, out, shown_path
from swaygen.diagnostics import Diagnostic, FileLine, SwayError
from swaygen.exit_codes import (
    EXIT_BAD_INPUT,
    EXIT_CLOSED_OUTPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_INVALID,
    EXIT_OK,
    EXIT_TERMINATED,
)
from swaygen.stopping import stop

_STALE = "stale: a build would change, add or remove this file (run `swaygen build`)"


def _file_option(_ctx, param, value: Path | None) -> Path | None:
    """A FILE option given as '' (click makes it '.') or as a folder is a usage error, not a
    crash when it is written."""
    if value is not None and value.name in ("", ".", ".."):
        raise click.BadParameter(f"{str(value)!r} is not a file name: name a file")
    return value


def _out_folder(value: str) -> Path:
    if not value.strip():
        raise click.BadParameter("the output folder is empty: name a folder (e.g. `-o out`)")
    return Path(value)


def _show(d: Diagnostic, sources: dict[str, str] | None = None) -> None:
    """Print one diagnostic on stderr, and keep it for the --format json/sarif document."""
    text = d.render(sources)
    head, _, rest = text.partition("\n")
    style = {"error": "bold red", "warning": "yellow"}.get(d.severity, "yellow")
    err.print(head, style=style, markup=False)
    if rest:
        err.print(rest, markup=False)
    report = _report_of(click.get_current_context(silent=True))
    if report is not None:
        report.add(d)


def _report_sway_error(exc: SwayError) -> None:
    for d in exc.diagnostics:
        _show(d, exc.sources)


# --- --format json|sarif: the Report of a command (in its context's meta) -------------------

_REPORT = "swaygen.report"  # ctx.meta key: (Report, format, output file or None)

_format_options = [
    click.option(
        "--format",
        "report_format",
        type=click.Choice(["text", "json", "sarif"]),
        default="text",
        show_default=True,
        help="Also write every diagnostic as one document for CI: json (an array, one object "
        "per diagnostic) or sarif (SARIF 2.1.0, for code-scanning annotations). It goes to "
        "stdout, and the human output moves to stderr; or to --format-output FILE.",
    ),
    click.option(
        "--format-output",
        "report_file",
        type=click.Path(path_type=Path, dir_okay=False),
        default=None,
        callback=_file_option,
        help="Write the --format document to FILE instead of stdout (written whole, even when "
        "the build fails).",
    ),
]


def _format_option(command):
    for option in reversed(_format_options):
        command = option(command)
    return command


def _start_report(report_format: str, report_file: Path | None) -> None:
    """From here on, diagnostics are kept for the document; with the document on stdout,
    what the command prints on stdout goes to stderr."""
    if report_format == "text":
        if report_file is not None:
            raise click.UsageError("--format-output needs --format json or --format sarif")
        return
    from swaygen.report import Report

    ctx = click.get_current_context()
    ctx.meta[_REPORT] = (Report(), report_format, report_file)
    if report_file is None:
        out.stderr = True


def _report_of(ctx: click.Context | None):
    entry = ctx.meta.get(_REPORT) if ctx is not None else None
    return entry[0] if entry else None


def _finish_report(ctx: click.Context, status: int) -> None:
    """Write the document (if --format asked for one) for a command ending with `status`."""
    entry = ctx.meta.pop(_REPORT, None)
    if entry is None:  # (only a report sends stdout to stderr: nothing to undo)
        return
    out.stderr = False
    report, report_format, report_file = entry
    document = report.document(report_format, status)
    if report_file is None:
        click.echo(document, nl=False)
        return
    from swaygen.fileio import write_if_changed

    try:
        write_if_changed(report_file, document.encode("utf-8"))
    except OSError as exc:
        err.print(
            f"error: cannot write {shown_path(report_file)}: {exc.strerror or exc}",
            style="bold red",
            markup=False,
        )
        sys.exit(max(status, EXIT_BAD_INPUT))


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread as Ctrl-C raises KeyboardInterrupt."""


class _StopSignals:
    """While the command line runs, SIGINT and SIGTERM raise in the main thread
    (KeyboardInterrupt, _Terminated), so that the command unwinds: temporary folders removed,
    child processes ended and waited for, staged output discarded. (SIGTERM's default would end
    the process at once, leaving all of them.) After the first, both are ignored: the cleanup
    takes seconds at most, and a second Ctrl-C, or the second copy `timeout` sends (to the
    command, then to its process group), would cut it short. They stay ignored when the
    program ends, for the same reason: its exit handlers end the validators' processes.
    Installed by the command line only, and undone when it is called with arguments (a test's
    CliRunner): a program using the API keeps its own handlers."""

    def __init__(self, program: bool) -> None:
        self.program = program
        self.previous: dict[int, object] = {}

    def __enter__(self) -> None:
        try:
            # a signal ignored when the program started (`cmd &` in a script, `trap '' INT`)
            # stays ignored, as Python itself leaves it
            self.previous = {
                s: signal.signal(s, self._raise)
                for s in (SIGINT, SIGTERM)
                if signal.getsignal(s) is not signal.SIG_IGN
            }
        except ValueError:  # not the main thread
            self.previous = {}

    def _raise(self, signum: int, _frame) -> None:
        for s in self.previous:
            signal.signal(s, signal.SIG_IGN)
        stop(_Terminated if signum == SIGTERM else KeyboardInterrupt)

    def __exit__(self, *exc: object) -> None:
        for s, handler in self.previous.items():
            signal.signal(s, signal.SIG_IGN if self.program else handler)


def _closed_output() -> bool:
    """Whether stdout or stderr is a pipe (or socket) whose reader has gone (`| head`); those
    are pointed at /dev/null, so that nothing more, not even the exit's flush, fails."""
    import os
    import select

    if not hasattr(select, "poll"):  # Windows: a broken pipe there is taken as closed
        closed = [1]
    else:
        closed = _hung_up()
    for fd in closed:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)
    return bool(closed)


def _hung_up() -> list[int]:
    """Of stdout and stderr, those whose reader has gone (poll's POLLERR or POLLHUP)."""
    import select

    closed = []
    for fd in (1, 2):
        poll = select.poll()
        try:
            poll.register(fd, 0)  # POLLERR and POLLHUP are reported whatever is asked
            events = poll.poll(0)
        except (OSError, ValueError):
            continue
        if events and events[0][1] & (select.POLLERR | select.POLLHUP):
            closed.append(fd)
    return closed


@contextmanager
def _exit_on_stop():
    """Ctrl-C or SIGTERM anywhere in the command, its report and its context included (not
    only in the command's body), ends it with its own status and one line, not click's
    `Aborted!` and status 1."""
    try:
        yield
    except KeyboardInterrupt as exc:
        _stopped(exc)


def _stopped(exc: KeyboardInterrupt) -> NoReturn:
    """Say how the command was stopped, in one line, and exit with that status."""
    terminated = isinstance(exc, _Terminated)
    err.print("terminated" if terminated else "interrupted", markup=False)
    sys.exit(EXIT_TERMINATED if terminated else EXIT_INTERRUPTED)


@contextmanager
def _quiet_on_closed_output():
    """A write to a closed stdout ends the command quietly, the standard way (see the Python
    docs' note on SIGPIPE): status EXIT_CLOSED_OUTPUT, no traceback. Any other broken pipe is
    left to the caller (an internal error)."""
    try:
        try:
            yield
        finally:
            sys.stdout.flush()  # here, where a failure can be handled, not at the exit's flush
    except BrokenPipeError:
        if not _closed_output():
            raise
        sys.exit(EXIT_CLOSED_OUTPUT)


class _Group(click.Group):
    """Turns user errors into diagnostics and bugs into a short report request; a closed
    stdout and SIGTERM end a command as described in `_quiet_on_closed_output` and
    `_StopSignals`."""

    def main(self, args=None, *rest, **kwargs):
        # the program itself (its own arguments, sys.argv, and click exits at the end): only
        # then do the signals stay ignored afterwards; a caller of main() keeps its handlers
        program = args is None and kwargs.get("standalone_mode", True)
        for name in ("stdout", "stderr"):  # None where the fd was closed (`swaygen ... >&-`)
            if getattr(sys, name) is None:
                setattr(sys, name, open(os.devnull, "w"))  # the process's own, kept open
        with _StopSignals(program=program):
            return super().main(args, *rest, **kwargs)

    def make_context(self, *args, **kwargs) -> click.Context:  # where --help prints
        with _exit_on_stop(), _quiet_on_closed_output():
            return super().make_context(*args, **kwargs)

    def invoke(self, ctx: click.Context):
        status = EXIT_OK
        with _exit_on_stop(), _quiet_on_closed_output():
            try:
                return self._invoke(ctx)
            except SystemExit as exc:
                code = exc.code
                status = (
                    EXIT_OK if code is None else code if isinstance(code, int) else EXIT_INVALID
                )
                raise
            except (click.exceptions.Exit, click.ClickException) as exc:
                status = exc.exit_code
                raise
            finally:
                _finish_report(ctx, status)

    def _invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except SwayError as exc:
            _report_sway_error(exc)
            sys.exit(EXIT_BAD_INPUT)
        except (click.exceptions.Exit, click.ClickException, click.Abort, SystemExit):
            raise
        except KeyboardInterrupt as exc:  # here too, so that the report has the status
            _stopped(exc)
        except Exception as exc:
            if isinstance(exc, BrokenPipeError) and _closed_output():
                sys.exit(EXIT_CLOSED_OUTPUT)
            message = "internal error (a bug in swaygen, not in your sources)"
            report = _report_of(ctx)
            if report is not None:
                report.add(Diagnostic(message, hint="please report it with the trace printed"))
            err.print(
                f"swaygen: {message}. Please report it with the trace below.",
                style="bold red",
                markup=False,
            )
            import traceback  # only here: it is not free to import

            err.print(traceback.format_exc(), markup=False)
            sys.exit(EXIT_INTERNAL)


_TARGET_OPTIONS = object()  # where `_target_options` puts the targets' options


def _target_options(command):
    """The validator options the registered targets declare, as options of `command`; their
    values reach the command as one `options` dict. They are made when the command's options
    are first needed (`_Command`), so `swaygen --help` does not import the targets."""
    command.__dict__.setdefault("__click_params__", []).append(_TARGET_OPTIONS)
    return command


def _made_target_options() -> list[click.Parameter]:
    from swaygen.targets import REGISTRY

    return [
        click.Option(
            [opt.flag, opt.key],
            type=click.Choice(opt.choices),
            default=opt.default,
            show_default=True,
            help=opt.help,
        )
        for target in REGISTRY
        for opt in target.options
    ]


class _Command(click.Command):
    """A command whose `_target_options` placeholder becomes the options on first use."""

    @property  # type: ignore[override]
    def params(self) -> list[click.Parameter]:
        params = self.__dict__["_params"]
        if _TARGET_OPTIONS in params:
            i = params.index(_TARGET_OPTIONS)
            params[i : i + 1] = _made_target_options()
        return params

    @params.setter
    def params(self, value: list[click.Parameter]) -> None:
        self.__dict__["_params"] = value


_Group.command_class = _Command  # every `@main.command()`


def _options(kwargs: dict) -> dict[str, str]:
    from swaygen.targets import REGISTRY

    return {o.key: kwargs.pop(o.key) for t in REGISTRY for o in t.options if o.key in kwargs}


def _bad_parameter(exc: SwayError) -> click.BadParameter:
    d = exc.diagnostics[0]
    return click.BadParameter(d.message + (f"; {d.hint}" if d.hint else ""))


def _check_variant_filter(
    ctx: click.Context, param: click.Parameter, value: str | None
) -> str | None:
    """A malformed `--variant` is one usage error, before any source is compiled. (What it
    must match is known only from the sources: see variant_filter.no_match.)"""
    from swaygen.variant_filter import filter_terms

    try:
        filter_terms(value)
    except SwayError as exc:
        raise _bad_parameter(exc) from None
    return value


def _check_targets(
    ctx: click.Context, param: click.Parameter, value: tuple[str, ...]
) -> tuple[str, ...]:
    """An unknown `-t` is one usage error (with a did-you-mean), before anything starts."""
    from swaygen.targets import normalize_targets

    try:
        normalize_targets(list(value))
    except SwayError as exc:
        raise _bad_parameter(exc) from None
    return value


def _check_shard(
    ctx: click.Context, param: click.Parameter, value: str | None
) -> tuple[int, int] | None:
    if value is None:
        return None
    from swaygen.shard import parse_shard  # only here: a build without --shard never needs it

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

    Effects are written in the .sway language; swaygen emits Cg/HLSL, Unity ShaderLab
    (built-in pipeline and URP, with a C# driver), GLSL ES 1.00, GLSL ES 3.00, WGSL, Godot
    shaders and three.js material chunks for every variant (`swaygen targets` lists them), a
    manifest.json per effect, and validates every file with real compilers (glslang,
    spirv-val, Mesa, naga, Godot, node, mcs where installed); `verify` runs
    the emitted code on software GPUs against the effect's own evaluation, `preview`
    draws an effect's emitted shaders moving on a built-in scene (an animated GIF), and
    `serve` is a live playground in the browser.
    """


@main.command()
@click.argument("sources", nargs=-1, type=click.Path(path_type=Path))
@_out_option("Output folder; each effect goes to OUT/<effect>/.")
@click.option(
    "-t",
    "--target",
    "targets",
    multiple=True,
    callback=_check_targets,
    help="Emit only this target (repeatable). See `swaygen targets`.",
)
@click.option(
    "--variant",
    "variant_filter",
    default=None,
    help="Only variants whose name matches this glob (e.g. '*_blend_*'), or axis=value terms "
    "(e.g. 'alpha=blend,players=4'). One that selects no variant is an error (exit 2) naming "
    "the axes, sizes or variants there are.",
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
    callback=_file_option,
    help="Also write a Make/Ninja depfile to FILE: every output depends on the sources, their "
    "imports and swaygen's own files (for CMake's DEPFILE and Ninja's `depfile =`). Written "
    "once every source built (with --list too: the outputs a build would write).",
)
@_format_option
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
    report_format,
    report_file,
    depfile,
    shard,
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
    from swaygen.build import build as run_build

    if list_only and report_format != "text" and report_file is None:
        raise click.UsageError("--list prints the file list on stdout: give --format-output FILE")
    if depfile is not None and check:
        raise click.UsageError("--depfile does not go with --check, which writes nothing")
    if check and list_only:
        raise click.UsageError(
            "--check and --list do not go together: --check compares OUT with a build, "
            "--list prints what a build would write"
        )
    _start_report(report_format, report_file)
    will_validate = not (no_validate or check or list_only)
    if will_validate:
        from swaygen.cache import CACHE_FILE

        if no_cache or not (Path(out_dir) / CACHE_FILE).is_file():
            # Nothing cached: the validators will run, so their worker processes start (and
            # naga's device, ~0.5 s, opens) during codegen.
            from swaygen.validate import workers

            if not targets or set(targets) != {"wgsl"}:  # every other target uses glslang
                workers.start_early(jobs)
            if not targets or "wgsl" in targets:
                from swaygen.validate import naga

                naga.start_early()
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
        waiting=lambda: err.print(
            f"waiting for another build of {shown_path(Path(out_dir))} to finish", markup=False
        ),
    )
    depfile_error = _write_depfile(depfile, result)
    if list_only:  # for build systems: the outputs, nothing else on stdout
        for path in sorted(dict.fromkeys(result.outputs)):
            out.print(shown_path(path), markup=False, highlight=False, soft_wrap=True)
        for failure in result.failures:
            _report_sway_error(failure.error)
        sys.exit(EXIT_BAD_INPUT if result.failures or depfile_error else EXIT_OK)
    for note in result.notes:
        _show(Diagnostic(note, severity="warning"))
    for warning in result.warnings:
        _report_sway_error(warning)
    for failure in result.failures:
        _report_sway_error(failure.error)
    status = EXIT_OK
    if check:
        report = _report_of(click.get_current_context())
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
        out.print(
            f"{failed}built {len(result.manifests)} effect(s), {result.variant_count} "
            f"variant(s), {result.file_count} file(s) ({len(result.written)} written, "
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
            from swaygen.validate.report import run_validation, start_unity_scripts

            cache = None if no_cache or result.cache_error else BuildCache.load(out_dir)
            options = _options(rest)
            scripts = start_unity_scripts(out_dir, _show, cache)  # mcs runs during validation
            status = run_validation(
                result.manifests, jobs, verbose, options, _show, cache, result.shard
            )
            status = max(status, scripts())
    if result.cache_error:
        _show(Diagnostic(result.cache_error))
        status = max(status, EXIT_BAD_INPUT)
    if depfile_error:
        status = max(status, EXIT_BAD_INPUT)
    if result.failures:
        names = ", ".join(f.path for f in result.failures)
        err.print(
            f"{len(result.failures)} source(s) failed: {names}", style="bold red", markup=False
        )
        status = max(status, EXIT_BAD_INPUT)
    out.print(f"total {time.perf_counter() - t0:.2f} s")
    sys.exit(status)


def _write_depfile(path: Path | None, result) -> bool:
    """Write the depfile (before validation: it names what was written, whatever validators
    say of it). Not after a failed source: the step fails, so the build tool reruns it anyway,
    and the previous depfile stays as it was. Returns True on an error (one line printed)."""
    if path is None or result.failures:
        return False
    from swaygen import depfile

    try:
        depfile.write(path, result.outputs, result.deps)
    except OSError as exc:
        reason = exc.strerror or exc
        if isinstance(exc, FileExistsError) and exc.filename:  # a file where a folder must be
            reason = f"{shown_path(Path(exc.filename))} is not a folder"
        _show(Diagnostic(f"cannot write {shown_path(path)}: {reason}"))
        return True
    except SwayError as exc:
        _report_sway_error(exc)
        return True
    return False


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
        f"variant(s), {result.files} file(s) into {shown_path(out_dir)}",
        markup=False,
    )
    status = EXIT_OK
    if result.validated:  # its cache records the compile, as a full build's does
        from swaygen.cache import BuildCache
        from swaygen.validate.report import check_unity_scripts

        status = check_unity_scripts(out_dir, _show, BuildCache.load(out_dir))
    out.print(f"total {time.perf_counter() - t0:.2f} s")
    sys.exit(status)


@main.command()
@click.argument("directory", default="out", type=click.Path(path_type=Path))
@_jobs_option
@_target_options
@click.option("-q", "--quiet", is_flag=True, help="List only the files that failed.")
@_format_option
def validate(directory, jobs, quiet, report_format, report_file, **rest) -> None:
    """Validate every file named by the manifests under DIRECTORY (default: out/)."""
    from swaygen.build import load_manifests

    _start_report(report_format, report_file)
    if not directory.is_dir():
        raise SwayError([Diagnostic(f"no such directory: {directory}")])
    manifests = load_manifests(directory)
    if not manifests:
        raise SwayError(
            [Diagnostic(f"no manifest.json under {directory}; run `swaygen build` first")]
        )
    from swaygen.validate.report import run_validation

    sys.exit(run_validation(manifests, jobs, not quiet, _options(rest), _show))


@main.command("cmake-dir")
def cmake_dir() -> None:
    """Print the folder of swaygen's CMake package (swaygenConfig.cmake): configure with
    `-Dswaygen_DIR="$(swaygen cmake-dir)"`, then `find_package(swaygen CONFIG REQUIRED)` and
    `swaygen_add_effects(TARGET ... SOURCES ...)`."""
    from swaygen.resources import PACKAGE_DIR

    click.echo(PACKAGE_DIR / "cmake")


@main.command()
@click.argument("sources", nargs=-1, type=click.Path(path_type=Path))
@click.option(
    "-t",
    "--target",
    "targets",
    multiple=True,
    callback=_check_targets,
    help="Run only this target (repeatable; default: every target verify runs).",
)
@click.option(
    "--variant",
    "variant_filter",
    default=None,
    help="Only variants whose name matches this glob, or axis=value terms (as for build; one "
    "that selects no variant is an error).",
    callback=_check_variant_filter,
)
@_include_option
@click.option(
    "--cases",
    type=click.IntRange(1, 100),
    default=2,
    show_default=True,
    help="Random cases (uniforms and vertices) per variant.",
)
@click.option(
    "--vertices",
    "vertex_count",
    type=click.IntRange(1, 65536),
    default=256,
    show_default=True,
    help="Random vertices per case.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random cases.")
def verify(sources, targets, variant_filter, include, cases, vertex_count, seed) -> None:
    """Run every target's emitted code on the software GPUs against the IR evaluator.

    For each variant of each effect in SOURCES (files or folders; default: spec/): random
    vertices, parameters within their declared ranges, wind, time, players and shots within
    the documented input ranges; each target's displaced world positions are compared with the
    IR's (float64), vertex by vertex, against an error bound derived from the measured accuracy
    of the software GPU's builtins (see README, "Checking the emitted code"). Prints, per target
    and variant, the max abs and relative error, the worst vertex and the error over its bound.
    Exit 1 if any target exceeds its bound, 2 on bad input.
    """
    from swaygen.verify.report import run_verify

    sys.exit(
        run_verify(
            out.console(),
            err.console(),
            list(sources) or None,
            list(targets) or None,
            variant_filter,
            list(include),
            cases,
            vertex_count,
            seed,
            _report_sway_error,
        )
    )


@main.command()
@click.argument("sources", nargs=-1, type=click.Path(path_type=Path))
@click.option(
    "--port",
    type=click.IntRange(0, 65535),
    default=8470,
    show_default=True,
    help="Port on 127.0.0.1 (0: any free port).",
)
@click.option(
    "--no-open",
    is_flag=True,
    help="Do not open the page in a web browser (on Linux it opens only where a display is).",
)
@_include_option
def serve(sources, port, no_open, include) -> None:
    """A playground in the browser: edit an effect and watch it move, rebuilt on every edit.

    Serves, on 127.0.0.1 only, a page with each effect source of SOURCES (files or folders;
    default: spec/) in an editor, a live preview of the emitted GLSL ES 3.00 (WebGL2) and WGSL
    (WebGPU, where the browser has it) on a grass patch or a hanging cloth, a slider for
    every parameter (range and default from the manifest) and the diagnostics at
    their lines. Each pause in typing rebuilds in memory: nothing is written to out/, and the
    source file changes only when you press Save (written atomically, and only if it compiles).
    Requests that are not addressed to 127.0.0.1 or localhost are refused. Ctrl-C stops it.
    Exit 2 on bad input (no source, a port in use).
    """
    from swaygen.build import discover_sources
    from swaygen.serve import Playground
    from swaygen.serve import serve as run_server

    found = discover_sources(list(sources) or None)
    playground = Playground(found, list(include))

    def started(url: str) -> None:
        names = ", ".join(shown_path(p) for p in found)
        out.print(f"swaygen playground at {url} ({names}); Ctrl-C stops it", markup=False)

    try:
        run_server(playground, port, not no_open, started)
    except OSError as exc:
        err.print(
            f"error: cannot listen on 127.0.0.1:{port}: {exc.strerror or exc}",
            style="bold red",
            markup=False,
        )
        err.print("hint: pick another port with --port N (0: any free port)", markup=False)
        sys.exit(EXIT_BAD_INPUT)
    except KeyboardInterrupt as exc:
        if isinstance(exc, _Terminated):
            raise  # ends with status 143, as every command does on SIGTERM
        out.print("stopped")


@main.command()
@click.option("--markdown", is_flag=True, help="Print the README's target table.")
def targets(markdown) -> None:
    """List the targets and the files each variant produces."""
    from swaygen.targets import REGISTRY, markdown_table

    if markdown:
        click.echo(markdown_table(), nl=False)
        return

    from rich.table import Table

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
    help="Also show the IR of the variants this selects: a glob or axis=value terms, as for "
    "build (one that selects no variant is an error).",
    callback=_check_variant_filter,
)
@_include_option
def explain(file, variant_filter, include) -> None:
    """Show FILE's effects: variants, interface (uniforms, attributes, channels) and IR."""
    from swaygen.explain import explain_file

    click.echo(explain_file(file, variant_filter, include))


def _size(_ctx, _param, value: str) -> tuple[int, int]:
    w, sep, h = value.lower().partition("x")
    try:
        size = (int(w), int(h))
    except ValueError:
        size = (0, 0)
    if not sep or not (16 <= size[0] <= 4096 and 16 <= size[1] <= 4096):
        raise click.BadParameter(f"{value!r}: give WIDTHxHEIGHT, each 16..4096 (e.g. 320x240)")
    return size


def _pairs(value: str | None, what: str) -> dict[str, str]:
    out = {}
    for part in filter(None, (p.strip() for p in (value or "").split(","))):
        key, sep, val = part.partition("=")
        if not sep:
            raise click.BadParameter(f"{part!r}: expected KEY=VALUE ({what})")
        out[key.strip()] = val.strip()
    return out


_CAMERA_KEYS = ("az", "el", "dist", "fov", "x", "y")


def _camera(_ctx, _param, value: str | None) -> dict[str, float]:
    items = _pairs(value, "az=DEG,el=DEG,dist=M,fov=DEG,x=M,y=M")
    out = {}
    for key, val in items.items():
        if key not in _CAMERA_KEYS:
            raise click.BadParameter(f"unknown camera key {key!r}: use {', '.join(_CAMERA_KEYS)}")
        try:
            out[key] = float(val)
        except ValueError:
            raise click.BadParameter(f"{key}={val!r} is not a number") from None
    if out.get("dist", 1) <= 0 or not 1 <= out.get("fov", 45) <= 170:
        raise click.BadParameter("dist must be > 0 and fov in [1, 170] degrees")
    return out


def _params(_ctx, _param, values: tuple[str, ...]) -> dict[str, float]:
    out = {}
    for item in values:
        for key, val in _pairs(item, "NAME=VALUE").items():
            try:
                out[key] = float(val)
            except ValueError:
                raise click.BadParameter(f"{key}={val!r} is not a number") from None
    return out


def _shot_times(_ctx, _param, value: str | None) -> list[float] | None:
    if value is None:
        return None
    try:
        return [float(x) for x in value.split(",") if x.strip()]
    except ValueError:
        raise click.BadParameter(f"{value!r}: give hit times in seconds, e.g. 0.5,1.8") from None


@main.command()
@click.argument("source", type=click.Path(path_type=Path))
@click.option(
    "--variant",
    "variant_filter",
    default=None,
    callback=_check_variant_filter,
    help="Preview this variant (a glob or axis=value terms, as for build; one that selects no "
    "variant is an error). Default: the discard variant with the fewest player slots that "
    "hold --players (then the fewest shot slots that hold --shots); where none holds them, the "
    "one with the most slots.",
)
@click.option(
    "-o",
    "--out",
    "out_path",
    type=click.Path(path_type=Path),
    default=None,
    help="FILE.gif (animation) or FILE.png (contact sheet only); for a folder SOURCE, a "
    "folder that gets <effect>.gif each. Default: <effect>.gif here (previews/ for a folder).",
)
@click.option(
    "--frames",
    type=click.IntRange(1, 2000),
    default=48,
    show_default=True,
    help="Frames in the clip.",
)
@click.option(
    "--fps",
    type=click.FloatRange(1, 100),
    default=16.0,
    show_default=True,
    help="Frames a second (GIF delays are in 10 ms steps).",
)
@click.option(
    "--size", default="320x240", show_default=True, callback=_size, help="WIDTHxHEIGHT per cell."
)
@click.option(
    "--start", type=float, default=0.0, show_default=True, help="Time of the first frame (s)."
)
@click.option(
    "--scene",
    type=click.Choice(["grass", "bush", "cloth", "flag", "tent"]),
    default=None,
    help="The built-in scene. Default: cloth for effects with shots, grass for players or "
    "plant channels (phase, bend_stiffness), tent otherwise.",
)
@click.option(
    "--camera",
    default=None,
    callback=_camera,
    help="az=DEG,el=DEG,dist=M,fov=DEG,x=M,y=M (azimuth, elevation, distance, field of view, "
    "target); unset keys keep the scene's.",
)
@click.option(
    "--grid",
    default=None,
    help="Side-by-side cells: PARAM=v1,v2,... (e.g. stiffness=0.5,1,4) or `variants` (every "
    "variant --variant selects), each labelled.",
)
@click.option(
    "--param",
    "params",
    multiple=True,
    callback=_params,
    help="Set a parameter, NAME=VALUE (repeatable; within its declared range).",
)
@click.option(
    "--players",
    type=click.IntRange(0, 64),
    default=None,
    help="Walkers crossing the scene (default 2; 0: none). N picks the variant (see --variant); "
    "at most the variant's slots and the scene's lanes walk (grass 4, bush 1, the others 0), "
    "and a note says so when fewer than N do.",
)
@click.option(
    "--shots",
    default=None,
    callback=_shot_times,
    help="Hit times in seconds after --start, e.g. 0.5,1.8 (default: at 20 % and 55 % of "
    "the clip; '' for none).",
)
@click.option(
    "--wind", type=float, default=1.0, show_default=True, help="Times the scene's wind strength."
)
@click.option(
    "--wind-turn",
    type=float,
    default=60.0,
    show_default=True,
    help="Degrees the wind turns over the clip.",
)
@click.option("--no-markers", is_flag=True, help="Do not draw the walkers.")
@click.option(
    "--sheet",
    type=click.Path(path_type=Path, dir_okay=False),
    default=None,
    help="Also write a PNG contact sheet (8 frames, labelled with their time) to this file.",
)
@_include_option
def preview(
    source,
    variant_filter,
    out_path,
    frames,
    fps,
    size,
    start,
    scene,
    camera,
    grid,
    params,
    players,
    shots,
    wind,
    wind_turn,
    no_markers,
    sheet,
    include,
) -> None:
    """Render an animated GIF of SOURCE's effect(s) on a built-in scene, with the emitted
    GLSL ES 3.00 vertex shader itself on the software GPU (Mesa llvmpipe via moderngl).

    The scenario: wind that turns and gusts, walkers crossing the grass (drawn as markers),
    shots hitting the cloth. Exit 2 on bad input, 1 when no OpenGL context can be opened.
    """
    from swaygen.build import discover_sources
    from swaygen.compiler import compile_file
    from swaygen.preview import NoGPU, PreviewError, Scenario, media, render

    folder = source.is_dir()
    sources = discover_sources([source])
    effects = []
    for path in sources:
        effects.extend(
            compile_file(
                path, targets=["glsl300es"], variant_filter=variant_filter, include=list(include)
            )
        )
    if variant_filter:  # as build does: an error if nothing matches, else skip what does not
        from swaygen.variant_filter import no_match

        if not any(ce.variants for ce in effects):
            raise SwayError([no_match(variant_filter, [ce.effect for ce in effects])])
        for ce in effects:
            if not ce.variants:
                _show(Diagnostic(f"effect {ce.name}: no variant matches; skipped", severity="note"))
        effects = [ce for ce in effects if ce.variants]
    if not effects:
        raise click.UsageError(f"{source} defines no effect")
    many = folder or len(effects) > 1
    if out_path is not None and not str(out_path).strip():
        raise click.BadParameter("the output path is empty", param_hint="-o")
    if many:
        outdir = out_path or Path("previews")
        if outdir.suffix.lower() in (".gif", ".png") or outdir.is_file():
            raise click.UsageError(
                f"{source} has {len(effects)} effect(s): -o names a folder (each gets <effect>.gif)"
            )
        if sheet is not None:
            raise click.UsageError(
                "--sheet needs one effect: for a folder, use -o FILE.png per effect"
            )
        targets = [outdir / f"{ce.name}.gif" for ce in effects]
    else:
        targets = [out_path or Path(f"{effects[0].name}.gif")]
    for target in targets:
        if target.suffix.lower() not in (".gif", ".png"):
            raise click.UsageError(
                f"{target}: write .gif (the animation) or .png (a contact sheet); other formats "
                "(MP4) need a video encoder that swaygen's dependencies do not include"
            )
    scenario = Scenario(
        frames=frames,
        fps=fps,
        start=start,
        wind=wind,
        turn=wind_turn,
        players=players,
        shots=shots,
        markers=not no_markers,
        params=params,
    )
    from swaygen.preview.render import open_context

    try:
        ctx = open_context()
    except NoGPU as exc:
        # as `verify` does: a missing tool, like a missing validator, is exit 1
        err.print(f"error: cannot open the software GPU: {exc}", style="bold red", markup=False)
        sys.exit(EXIT_INVALID)
    for ce, target in zip(effects, targets, strict=True):
        t0 = time.perf_counter()
        try:
            if err.is_terminal:
                from rich.progress import Progress

                with Progress(console=err, transient=True) as bar:
                    task = bar.add_task(f"rendering {ce.name}", total=frames)
                    result = render(
                        ce,
                        scenario,
                        size,
                        scene,
                        camera,
                        grid,
                        ctx=ctx,
                        progress=lambda done, total, task=task: bar.update(
                            task, completed=done, total=total
                        ),
                    )
            else:
                result = render(ce, scenario, size, scene, camera, grid, ctx=ctx)
        except PreviewError as exc:
            err.print(f"error: {exc}", style="bold red", markup=False)
            sys.exit(EXIT_BAD_INPUT)
        for note in result.notes:
            _show(Diagnostic(note, severity="note"))
        seconds = time.perf_counter() - t0
        try:
            if target.suffix.lower() == ".png":
                media.write(target, media.sheet_bytes(result.frames, result.times))
            else:
                media.write(target, media.gif_bytes(result.frames, fps))
            if sheet is not None:
                media.write(sheet, media.sheet_bytes(result.frames, result.times))
        except OSError as exc:
            err.print(
                f"error: cannot write {shown_path(target)}: {exc.strerror or exc}",
                style="bold red",
                markup=False,
            )
            sys.exit(EXIT_BAD_INPUT)
        what = ", ".join(c.label for c in result.cells)
        out.print(
            f"{shown_path(target)}: {ce.name} on {result.scene.name} ({what}), {frames} frame(s) "
            f"{size[0]}x{size[1]} in {seconds:.1f} s",
            markup=False,
        )
    ctx.release()


if __name__ == "__main__":
    main()
