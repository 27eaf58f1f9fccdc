"""`swaygen verify`: run the emitted code on the software GPUs against the IR evaluator."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from swaygen.cli.options import (
    Command,
    check_targets,
    check_variant_filter,
    include_option,
    mesh_option,
    report_sway_error,
)
from swaygen.console import err, out


@click.command(cls=Command)
@click.argument("sources", nargs=-1, type=click.Path(path_type=Path))
@click.option(
    "-t",
    "--target",
    "targets",
    multiple=True,
    callback=check_targets,
    help="Run only this target (repeatable; default: every target verify runs).",
)
@click.option(
    "--variant",
    "variant_filter",
    default=None,
    help="Only variants whose name matches this glob, or axis=value terms (as for build; one "
    "that selects no variant is an error).",
    callback=check_variant_filter,
)
@include_option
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
@click.option(
    "--seed",
    type=click.IntRange(0, 2**32 - 1),
    default=0,
    show_default=True,
    help="Seed of the random cases (0 to 2**32 - 1).",
)
@mesh_option(
    "Run on this glTF mesh's own vertices (.glb / .gltf, its channels as painted, e.g. "
    "by `swaygen paint`) instead of random ones, and check the effect on it: no NaN, nothing "
    "moves where the looseness is 0, and a bend_blade effect's blades keep their length.",
)
def verify(sources, targets, variant_filter, include, cases, vertex_count, seed, mesh_path) -> None:
    """Run every target's emitted code on the software GPUs against the IR evaluator.

    For each variant of each effect in SOURCES (files or folders; default: spec/): random
    vertices, parameters within their declared ranges, wind, time, players and shots within
    the documented input ranges; each target's displaced world positions are compared with the
    IR's (float64), vertex by vertex, against an error bound derived from the measured accuracy
    of the software GPU's builtins (see docs/verify-serve-preview.md). Prints, per target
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
            report_sway_error,
            mesh_path,
        )
    )
