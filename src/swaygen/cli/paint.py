"""`swaygen paint`: bake an effect's vertex channels into a glTF mesh from its geometry."""

from __future__ import annotations

from pathlib import Path

import click

from swaygen.cli.options import Command, include_option
from swaygen.console import err, out


@click.command(cls=Command)
@click.argument("mesh", type=click.Path(path_type=Path, exists=True, dir_okay=False))
@click.option(
    "--effect",
    "source",
    required=True,
    type=click.Path(path_type=Path, exists=True, dir_okay=False),
    help="The effect source whose channels to paint (every effect in it: they must agree on "
    "where each channel is bound).",
)
@click.option(
    "--preset",
    type=click.Choice(["grass", "bush", "tree", "cloth", "flag"]),
    default="grass",
    show_default=True,
    help="What the mesh is: plants bend from their roots (a tree's trunk stays stiffer than "
    "grass), cloth hangs from its highest row, a flag from its pole.",
)
@click.option(
    "-o",
    "--output",
    "output",
    required=True,
    type=click.Path(path_type=Path, dir_okay=False),
    help="The painted file: .glb, or .gltf with its .bin beside it. Never the input itself.",
)
@click.option(
    "--seed",
    type=click.IntRange(0, 2**32 - 1),
    default=0,
    show_default=True,
    help="Seed of the per-plant values (phase, stiffness variation).",
)
@click.option(
    "--overwrite",
    is_flag=True,
    help="Replace channels the mesh already has (default: keep an existing COLOR_0 or "
    "TEXCOORD set as it is, and say so).",
)
@include_option
def paint(mesh, source, preset, output, seed, overwrite, include) -> None:
    """Write SOURCE's vertex channels into MESH (glTF 2.0: .glb or .gltf), computed from the
    geometry: looseness from the height above each plant's root (or the distance from where a
    cloth is pinned), flutter on free edges and tips, a phase and a stiffness variation per
    plant. Everything else in the file is kept as it was. The rules: docs/paint.md.
    """
    from swaygen.compiler import check_file
    from swaygen.diagnostics import Diagnostic, SwayError
    from swaygen.paint import bindings_of, paint_file
    from swaygen.paint.gltf import GltfError

    if output.resolve() == mesh.resolve():
        raise click.BadParameter("write the painted mesh to a new file", param_hint="-o")
    if output.suffix.lower() not in (".glb", ".gltf"):
        raise click.BadParameter(f"{output.name}: name a .glb or .gltf file", param_hint="-o")
    effects = check_file(source, include=include)
    if not effects:
        raise SwayError(
            [Diagnostic(f"{source} has no effect: nothing says which channels to paint")]
        )
    channels = {}
    for effect in effects:
        for c in effect.channels:
            seen = channels.setdefault(c.name, c)
            if (seen.attribute, seen.components) != (c.attribute, c.components):
                raise SwayError([Diagnostic(
                    f"effects in {source} bind channel `{c.name}` differently "
                    f"({seen.source} and {c.source}): paint one effect's file"
                )])  # fmt: skip
    try:
        bindings = bindings_of(list(channels.values()))
        report = paint_file(mesh, bindings, output, preset, seed, overwrite)
    except (GltfError, ValueError) as exc:
        raise SwayError([Diagnostic(str(exc))]) from exc
    for line in report.kept:
        err.print(f"warning: kept {line}: the mesh has it already (--overwrite replaces it)",
                  markup=False)  # fmt: skip
    written = ", ".join(f"{b.name} ({b.written})" for b in bindings if b.name in report.painted)
    out.print(
        f"painted {mesh.name}: {report.meshes} mesh(es), {report.vertices} vertices, "
        f"{report.plants} plant(s) ({preset})\n  channels: {written or 'none (every one kept)'}"
        f"\n  written to {output}",
        markup=False,
        highlight=False,
    )
