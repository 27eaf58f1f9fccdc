"""`swaygen targets`: the targets and the files each variant produces."""

from __future__ import annotations

import click

from swaygen.cli.options import Command
from swaygen.console import out


@click.command(cls=Command)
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
