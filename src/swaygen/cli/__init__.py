"""Command line: swaygen build | merge | package | validate | verify | preview | serve | targets
| explain | cmake-dir | paint.

Exit codes: 0 ok, 1 validation failed (or a validator is missing), 2 bad input or usage,
3 internal error (a bug in swaygen: please report it), 130 / 143 stopped by Ctrl-C / SIGTERM,
141 the output was closed; the names are in swaygen.exit_codes.

This module is the group (`main`, the console script): how every command ends (errors, bugs,
stop signals, a closed stdout) and the commands it registers. Each command is a module of its
own here, which imports the shared `options` (common options, diagnostics shown) and `signals`
(stop signals, closed output), and never this module.
"""

from __future__ import annotations

import os
import sys

import click

from swaygen.cli import (
    build,
    cmake_dir,
    explain,
    merge,
    package,
    paint,
    preview,
    serve,
    targets,
    validate,
    verify,
)
from swaygen.cli.limits import ensure_open_files, os_limit_message
from swaygen.cli.options import Command, finish_report, report_of, report_sway_error
from swaygen.cli.signals import (
    StopSignals,
    closed_output,
    exit_on_stop,
    quiet_on_closed_output,
    stopped,
)
from swaygen.console import err
from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.exit_codes import (
    EXIT_BAD_INPUT,
    EXIT_CLOSED_OUTPUT,
    EXIT_INTERNAL,
    EXIT_INVALID,
    EXIT_OK,
)
from swaygen.version import __version__


class _Group(click.Group):
    """Turns user errors into diagnostics and bugs into a short report request; a closed
    stdout and SIGTERM end a command as described in `quiet_on_closed_output` and
    `StopSignals`."""

    command_class = Command  # (the commands are made apart, with cls=Command, and added)

    def main(self, args=None, *rest, **kwargs):
        # the program itself (its own arguments, sys.argv, and click exits at the end): only
        # then do the signals stay ignored afterwards; a caller of main() keeps its handlers
        program = args is None and kwargs.get("standalone_mode", True)
        for name in ("stdout", "stderr"):  # None where the fd was closed (`swaygen ... >&-`)
            if getattr(sys, name) is None:
                setattr(sys, name, open(os.devnull, "w"))  # the process's own, kept open
        with StopSignals(program=program):
            return super().main(args, *rest, **kwargs)

    def make_context(self, *args, **kwargs) -> click.Context:  # where --help prints
        with exit_on_stop(), quiet_on_closed_output():
            return super().make_context(*args, **kwargs)

    def invoke(self, ctx: click.Context):
        status = EXIT_OK
        with exit_on_stop(), quiet_on_closed_output():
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
                finish_report(ctx, status)

    def _invoke(self, ctx: click.Context):
        try:
            problem = ensure_open_files()
            if problem is not None:
                raise SwayError([Diagnostic(problem)])
            return super().invoke(ctx)
        except SwayError as exc:
            report_sway_error(exc)
            sys.exit(EXIT_BAD_INPUT)
        except (click.exceptions.Exit, click.ClickException, click.Abort, SystemExit):
            raise
        except KeyboardInterrupt as exc:  # here too, so that the report has the status
            stopped(exc)
        except Exception as exc:
            if isinstance(exc, BrokenPipeError) and closed_output():
                sys.exit(EXIT_CLOSED_OUTPUT)
            limit = os_limit_message(exc)
            if limit is not None:  # the system's limit, not a bug: one line, no trace
                report = report_of(ctx)
                if report is not None:
                    report.add(Diagnostic(limit))
                sys.stderr.write(f"error: {limit}\n")
                sys.exit(EXIT_BAD_INPUT)
            message = "internal error (a bug in swaygen, not in your sources)"
            report = report_of(ctx)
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


for _command in (
    build.build,
    merge.merge,
    package.package,
    validate.validate,
    cmake_dir.cmake_dir,
    verify.verify,
    serve.serve,
    targets.targets,
    explain.explain,
    preview.preview,
    paint.paint,
):
    main.add_command(_command)
