"""`swaygen cmake-dir`: the folder of swaygen's CMake package."""

from __future__ import annotations

import click

from swaygen.cli.options import Command


@click.command("cmake-dir", cls=Command)
def cmake_dir() -> None:
    """Print the folder of swaygen's CMake package (swaygenConfig.cmake): configure with
    `-Dswaygen_DIR="$(swaygen cmake-dir)"`, then `find_package(swaygen CONFIG REQUIRED)` and
    `swaygen_add_effects(TARGET ... SOURCES ...)`."""
    from swaygen.resources import PACKAGE_DIR

    click.echo(PACKAGE_DIR / "cmake")
