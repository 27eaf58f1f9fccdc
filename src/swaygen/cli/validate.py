"""`swaygen validate`: validate the files the manifests under a folder name."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from swaygen.cli.options import (
    Command,
    format_option,
    jobs_option,
    show,
    start_report,
    target_option_values,
    target_options,
)
from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.project.messages import shown_file


@click.command(cls=Command)
@click.argument("directory", default="out", type=click.Path(path_type=Path))
@jobs_option
@target_options
@click.option("-q", "--quiet", is_flag=True, help="List only the files that failed.")
@format_option
def validate(directory, jobs, quiet, report_format, report_file, **rest) -> None:
    """Validate every file named by the manifests under DIRECTORY (default: out/)."""
    from swaygen.project.manifests import load_manifests

    start_report(report_format, report_file)
    if not directory.is_dir():
        raise SwayError([Diagnostic(f"no such directory: {directory}")])
    skipped: list[Path] = []
    manifests = load_manifests(directory, skipped)
    for other in skipped:
        show(
            Diagnostic(
                f"{shown_file(other)} is not a swaygen manifest (no `generator: swaygen ...`): "
                "left out",
                severity="note",
            )
        )
    if not manifests:
        raise SwayError(
            [Diagnostic(f"no manifest.json under {directory}; run `swaygen build` first")]
        )
    from swaygen.project.validation import run_validation

    sys.exit(run_validation(manifests, jobs, not quiet, target_option_values(rest), show))
