"""`swaygen merge`: combine the output folders of `swaygen build --shard K/N`."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import click

from swaygen.cli.options import Command, out_option, show
from swaygen.console import out, shown_path
from swaygen.exit_codes import EXIT_OK


@click.command(cls=Command)
@click.argument(
    "shards", nargs=-1, required=True, metavar="SHARD_DIR...", type=click.Path(path_type=Path)
)
@out_option("The folder to write (it must not exist, or be empty).")
def merge(shards, out_dir) -> None:
    """Combine the output folders of `swaygen build --shard K/N` (all N of them, any order)
    into OUT: exactly what one full build writes, manifests, swaygen-unity/ and
    .swaygen-cache.json included, so a later `swaygen build -o OUT` does nothing.

    Compiles nothing and reads no source; run it in the checkout the shards were built from.
    Refuses (exit 2, nothing written) shards that are missing, given twice, of different
    builds (sources, options, swaygen version) or overlapping. Where the shards were
    validated, the Unity C# files it writes are compiled (mcs), as a build does.
    """
    from swaygen.project.merge import merge as run_merge

    t0 = time.perf_counter()
    result = run_merge(list(shards), out_dir)
    out.print(
        f"merged {len(shards)} shard(s): {result.effects} effect(s), {result.variants} "
        f"variant(s), {result.files} file(s) into {shown_path(out_dir)}",
        markup=False,
    )
    status = EXIT_OK
    if result.validated:  # its cache records the compile, as a full build's does
        from swaygen.project.cache import BuildCache
        from swaygen.project.validation import check_project_files

        status = check_project_files(out_dir, show, BuildCache.load(out_dir))
    out.print(f"total {time.perf_counter() - t0:.2f} s")
    sys.exit(status)
