"""`swaygen serve`: the playground in the browser."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from swaygen.cli.options import Command, include_option, mesh_option
from swaygen.cli.signals import Terminated
from swaygen.console import err, out, shown_path
from swaygen.exit_codes import EXIT_BAD_INPUT


@click.command(cls=Command)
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
@mesh_option(
    "Draw this glTF mesh (.glb / .gltf, its channels as painted, e.g. by `swaygen paint`) "
    "instead of the page's grass patch and cloth: its scene choice `mesh`, with the same wind, "
    "walkers and shots.",
)
@include_option
def serve(sources, port, no_open, include, mesh_path) -> None:
    """A playground in the browser: edit an effect and watch it move, rebuilt on every edit.

    Serves, on 127.0.0.1 only, a page with each effect source of SOURCES (files or folders;
    default: spec/) in an editor, a live preview of the emitted GLSL ES 3.00 (WebGL2) and WGSL
    (WebGPU, where the browser has it) on a grass patch, a hanging cloth or your mesh (--mesh), a slider for
    every parameter (range and default from the manifest) and the diagnostics at
    their lines. Each pause in typing rebuilds in memory: nothing is written to out/, and the
    source file changes only when you press Save (only if it compiles; it keeps its owner,
    mode and hard links).
    Every URL holds a random token (open the printed URL); requests without it, or not
    addressed to 127.0.0.1 or localhost, are refused. Ctrl-C stops it.
    Exit 2 on bad input (no source, a port in use).
    """
    from swaygen.paint.gltf import GltfError
    from swaygen.project.sources import discover_sources
    from swaygen.serve import Playground
    from swaygen.serve import serve as run_server

    found = discover_sources(list(sources) or None)
    try:
        playground = Playground(found, list(include), mesh_path)
    except GltfError as exc:
        err.print(f"error: {exc}", style="bold red", markup=False)
        sys.exit(EXIT_BAD_INPUT)

    def started(url: str) -> None:
        names = ", ".join(shown_path(p) for p in found)
        drawn = f", drawing {shown_path(mesh_path)}" if mesh_path is not None else ""
        out.print(f"swaygen playground at {url} ({names}{drawn}); Ctrl-C stops it", markup=False)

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
        if isinstance(exc, Terminated):
            raise  # ends with status 143, as every command does on SIGTERM
        out.print("stopped")
