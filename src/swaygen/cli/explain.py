"""`swaygen explain`: an effect's variants, interface and IR."""

from __future__ import annotations

from pathlib import Path

import click

from swaygen.cli.options import Command, check_variant_filter, include_option


@click.command(cls=Command)
@click.argument("file", type=click.Path(path_type=Path, exists=True, dir_okay=False))
@click.option(
    "--variant",
    "variant_filter",
    default=None,
    help="Also show the IR of the variants this selects: a glob or axis=value terms, as for "
    "build (one that selects no variant is an error).",
    callback=check_variant_filter,
)
@include_option
def explain(file, variant_filter, include) -> None:
    """Show FILE's effects: variants, interface (uniforms, attributes, channels), each variant's
    cost (SPIR-V instructions after optimisation, see docs/cli.md) and IR."""
    from swaygen.explain import explain_file

    click.echo(explain_file(file, variant_filter, include))
