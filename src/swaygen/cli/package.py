"""`swaygen package`: each engine's package from a build's output folder."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from swaygen.cli.options import Command
from swaygen.console import out, shown_path
from swaygen.exit_codes import EXIT_INVALID


@click.command(cls=Command)
@click.argument("engines", nargs=-1, metavar="[ENGINE]...")
@click.option(
    "--from",
    "out_dir",
    default="out",
    show_default=True,
    type=click.Path(path_type=Path, file_okay=False),
    help="The build's output folder (what `swaygen build -o` wrote).",
)
@click.option(
    "-o",
    "--out",
    "dest",
    default="packages",
    show_default=True,
    type=click.Path(path_type=Path, file_okay=False),
    help="Where the packages go, each in its own folder under it.",
)
@click.option(
    "--check",
    is_flag=True,
    help="Write nothing; exit 1 if a package is missing or not what this build makes.",
)
def package(engines, out_dir, dest, check) -> None:
    """Write the engine packages of a build: the folder a game project adds to use its
    effects, with the shaders, the per-frame driver and what the engine needs to load them.

    ENGINE: unity, godot or three (default: every one the build has files for); see
    docs/packages.md for what each package holds and where it goes. Run `swaygen build` first; a package holds the effects of the build's output folder that
    have files of its targets. Files the engine or you add in a package folder are kept;
    the files of an earlier run that the build no longer makes are removed.
    """
    from swaygen.project.packaging import built_effects, write_package
    from swaygen.targets import REGISTRY

    packages = REGISTRY.packages()
    unknown = [e for e in engines if e not in packages]
    if unknown:
        raise click.BadParameter(
            f"{', '.join(unknown)} (one of {', '.join(packages)})", param_hint="ENGINE"
        )
    effects = built_effects(out_dir)
    chosen = [packages[e] for e in dict.fromkeys(engines)] or [
        p for p in packages.values() if any(e.has(t) for e in effects for t in p.targets)
    ]
    if not chosen:
        raise click.UsageError(f"the build in {shown_path(out_dir)} has files for no package")
    stale = False
    for pkg in chosen:
        change = write_package(pkg, effects, dest, check=check)
        changed = len(change.written) + len(change.removed)
        if check:
            what = (
                f"out of date: {len(change.written)} to write, {len(change.removed)} to remove"
                if changed
                else "up to date"
            )
        else:
            what = (
                f"{len(change.written)} written, {len(change.unchanged)} unchanged, "
                f"{len(change.removed)} removed"
            )
        out.print(
            f"{pkg.name}: {shown_path(change.folder)} ({len(change.effects)} effect(s)): {what}",
            markup=False,
        )
        stale = stale or changed > 0
    if check and stale:
        sys.exit(EXIT_INVALID)
