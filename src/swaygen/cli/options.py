"""What the commands share: their common options (and the checks behind them), the targets'
own validator options, and how diagnostics are shown (stderr, and the --format document).

Each command's module imports this one; this one imports no command and not the group.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from swaygen.console import err, out, shown_path
from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.exit_codes import EXIT_BAD_INPUT

# --- diagnostics -------------------------------------------------------------------------------


def show(d: Diagnostic, sources: dict[str, str] | None = None) -> None:
    """Print one diagnostic on stderr, and keep it for the --format json/sarif document."""
    text = d.render(sources)
    head, _, rest = text.partition("\n")
    style = {"error": "bold red", "warning": "yellow"}.get(d.severity, "yellow")
    err.print(head, style=style, markup=False)
    if rest:
        err.print(rest, markup=False)
    report = report_of(click.get_current_context(silent=True))
    if report is not None:
        report.add(d)


def report_sway_error(exc: SwayError) -> None:
    for d in exc.diagnostics:
        show(d, exc.sources)


# --- --format json|sarif: the Report of a command (in its context's meta) -------------------

REPORT = "swaygen.report"  # ctx.meta key: (Report, format, output file or None)
# ctx.meta key: (the files a build read, the files it wrote): --format-output replaces none
PROTECTED = "swaygen.protected"


def file_option(_ctx, param, value: Path | None) -> Path | None:
    """A FILE option given as '' (click makes it '.') or as a folder is a usage error, not a
    crash when it is written."""
    if value is not None and value.name in ("", ".", ".."):
        raise click.BadParameter(f"{str(value)!r} is not a file name: name a file")
    return value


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
        callback=file_option,
        help="Write the --format document to FILE instead of stdout (written whole, even when "
        "the build fails).",
    ),
]


def format_option(command):
    for option in reversed(_format_options):
        command = option(command)
    return command


def start_report(report_format: str, report_file: Path | None) -> None:
    """From here on, diagnostics are kept for the document; with the document on stdout,
    what the command prints on stdout goes to stderr."""
    if report_format == "text":
        if report_file is not None:
            raise click.UsageError("--format-output needs --format json or --format sarif")
        return
    from swaygen.report import Report

    ctx = click.get_current_context()
    ctx.meta[REPORT] = (Report(), report_format, report_file)
    if report_file is None:
        out.stderr = True


def report_of(ctx: click.Context | None):
    entry = ctx.meta.get(REPORT) if ctx is not None else None
    return entry[0] if entry else None


def finish_report(ctx: click.Context, status: int) -> None:
    """Write the document (if --format asked for one) for a command ending with `status`."""
    entry = ctx.meta.pop(REPORT, None)
    if entry is None:  # (only a report sends stdout to stderr: nothing to undo)
        return
    out.stderr = False
    report, report_format, report_file = entry
    document = report.document(report_format, status)
    if report_file is None:
        click.echo(document, nl=False)
        return
    from swaygen.project import side_files

    why = side_files.outputs_clash(
        "--format-output", report_file, *ctx.meta.get(PROTECTED, ((), ()))
    )
    if why:
        err.print(f"error: {why}", style="bold red", markup=False)
        sys.exit(max(status, EXIT_BAD_INPUT))
    sys.stdout.flush()  # what the command printed comes first, where both reach one stream
    try:
        side_files.write(report_file, document.encode("utf-8"))
    except OSError as exc:
        err.print(
            f"error: cannot write {shown_path(report_file)}: {exc.strerror or exc}",
            style="bold red",
            markup=False,
        )
        sys.exit(max(status, EXIT_BAD_INPUT))


# --- the targets' own options ----------------------------------------------------------------

_TARGET_OPTIONS = object()  # where `target_options` puts the targets' options


def target_options(command):
    """The validator options the registered targets declare, as options of `command`; their
    values reach the command as one `options` dict. They are made when the command's options
    are first needed (`Command`), so `swaygen --help` does not import the targets."""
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


class Command(click.Command):
    """A command whose `target_options` placeholder becomes the options on first use."""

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


def target_option_values(kwargs: dict) -> dict[str, str]:
    """The targets' options (`target_options`), taken out of a command's keyword arguments."""
    from swaygen.targets import REGISTRY

    return {o.key: kwargs.pop(o.key) for t in REGISTRY for o in t.options if o.key in kwargs}


# --- checks of the shared options ------------------------------------------------------------


def bad_parameter(exc: SwayError) -> click.BadParameter:
    d = exc.diagnostics[0]
    return click.BadParameter(d.message + (f"; {d.hint}" if d.hint else ""))


def check_variant_filter(ctx: click.Context, param: click.Parameter, value: str | None):
    """A malformed `--variant` is one usage error, before any source is compiled; the command
    gets it parsed (a VariantFilter, or None). (What it must match is known only from the
    sources: see variant_filter.no_match.)"""
    from swaygen.variant_filter import parse_filter

    try:
        return parse_filter(value)
    except SwayError as exc:
        raise bad_parameter(exc) from None


def check_targets(ctx: click.Context, param: click.Parameter, value: tuple[str, ...]):
    """An unknown `-t` is one usage error (with a did-you-mean), before anything starts; the
    command gets them normalised (a TargetList, or the empty tuple)."""
    from swaygen.targets import normalize_targets

    try:
        return normalize_targets(value) if value else value
    except SwayError as exc:
        raise bad_parameter(exc) from None


def _out_folder(value: str) -> Path:
    if not value.strip():
        raise click.BadParameter("the output folder is empty: name a folder (e.g. `-o out`)")
    return Path(value)


def out_option(help: str):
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


include_option = click.option(
    "-I",
    "--include",
    "include",
    multiple=True,
    type=click.Path(path_type=Path, exists=True, file_okay=False),
    help='A folder `import "..."` may read besides the sources\' own folders (repeatable).',
)


def mesh_option(help_text: str, dest: str = "mesh_path"):
    """`--mesh FILE.glb`: a user's painted glTF mesh (verify, preview, serve); `help_text`
    says what the command does with it."""
    return click.option(
        "--mesh",
        dest,
        type=click.Path(path_type=Path, exists=True, dir_okay=False),
        default=None,
        help=help_text,
    )


jobs_option = click.option(
    "-j",
    "--jobs",
    type=click.IntRange(1, 256),
    default=None,
    help="Parallel validator processes (default: the core count).",
)
