"""`swaygen preview`: the options of a preview, and its progress and results printed; what
is drawn and written is swaygen.preview's."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import click

from swaygen.cli.options import Command, check_variant_filter, include_option, mesh_option, show
from swaygen.console import err, out, shown_path
from swaygen.diagnostics import Diagnostic
from swaygen.exit_codes import EXIT_BAD_INPUT, EXIT_INVALID


def _size(_ctx, _param, value: str) -> tuple[int, int]:
    w, sep, h = value.lower().partition("x")
    try:
        size = (int(w), int(h))
    except ValueError:
        size = (0, 0)
    if not sep or not (16 <= size[0] <= 4096 and 16 <= size[1] <= 4096):
        raise click.BadParameter(f"{value!r}: give WIDTHxHEIGHT, each 16..4096 (e.g. 320x240)")
    return size


def _pairs(value: str | None, what: str) -> dict[str, str]:
    out = {}
    for part in filter(None, (p.strip() for p in (value or "").split(","))):
        key, sep, val = part.partition("=")
        if not sep:
            raise click.BadParameter(f"{part!r}: expected KEY=VALUE ({what})")
        out[key.strip()] = val.strip()
    return out


_CAMERA_KEYS = ("az", "el", "dist", "fov", "x", "y")


class _FiniteFloat(click.ParamType):
    """A float that is a number: nan and inf are refused (a NaN time or wind strength would
    draw nothing, or a blank GIF, without a word)."""

    name = "float"

    def convert(self, value, param, ctx):
        number = _finite(value)
        if number is None:
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return number


FINITE = _FiniteFloat()


def _number(key: str, val: str) -> float:
    """KEY=VAL's value: a finite float, else a usage error that says which it is not."""
    number = _finite(val)
    if number is None:
        try:
            float(val)
            what = "a finite number"  # nan, inf
        except ValueError:
            what = "a number"
        raise click.BadParameter(f"{key}={val!r} is not {what}")
    return number


def _finite(value: object) -> float | None:
    """`value` as a finite float, else None."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    return number if math.isfinite(number) else None


def _camera(_ctx, _param, value: str | None) -> dict[str, float]:
    items = _pairs(value, "az=DEG,el=DEG,dist=M,fov=DEG,x=M,y=M")
    out = {}
    for key, val in items.items():
        if key not in _CAMERA_KEYS:
            raise click.BadParameter(f"unknown camera key {key!r}: use {', '.join(_CAMERA_KEYS)}")
        out[key] = _number(key, val)
    if out.get("dist", 1) <= 0 or not 1 <= out.get("fov", 45) <= 170:
        raise click.BadParameter("dist must be > 0 and fov in [1, 170] degrees")
    return out


def _params(_ctx, _param, values: tuple[str, ...]) -> dict[str, float]:
    out = {}
    for item in values:
        for key, val in _pairs(item, "NAME=VALUE").items():
            out[key] = _number(key, val)
    return out


def _shot_times(_ctx, _param, value: str | None) -> list[float] | None:
    if value is None:
        return None
    times = [_finite(x) for x in value.split(",") if x.strip()]
    if None in times:
        raise click.BadParameter(f"{value!r}: give hit times in seconds, e.g. 0.5,1.8")
    return times


@click.command(cls=Command)
@click.argument("source", type=click.Path(path_type=Path))
@click.option(
    "--variant",
    "variant_filter",
    default=None,
    callback=check_variant_filter,
    help="Preview this variant (a glob or axis=value terms, as for build; one that selects no "
    "variant is an error). Default: the discard variant with the fewest player slots that "
    "hold --players (then the fewest shot slots that hold --shots); where none holds them, the "
    "one with the most slots.",
)
@click.option(
    "-o",
    "--out",
    "out_path",
    type=click.Path(path_type=Path),
    default=None,
    help="FILE.gif (animation) or FILE.png (contact sheet only); for a folder SOURCE, a "
    "folder that gets <effect>.gif each. Default: <effect>.gif here (previews/ for a folder).",
)
@click.option(
    "--frames",
    type=click.IntRange(1, 2000),
    default=48,
    show_default=True,
    help="Frames in the clip.",
)
@click.option(
    "--fps",
    type=click.FloatRange(1, 100),
    default=16.0,
    show_default=True,
    help="Frames a second (GIF delays are in 10 ms steps).",
)
@click.option(
    "--size", default="320x240", show_default=True, callback=_size, help="WIDTHxHEIGHT per cell."
)
@click.option(
    "--start", type=FINITE, default=0.0, show_default=True, help="Time of the first frame (s)."
)
@click.option(
    "--scene",
    type=click.Choice(["grass", "bush", "cloth", "flag", "tent", "meadow"]),
    default=None,
    help="The built-in scene. Default: meadow for effects with a field (its update pass run "
    "on the CPU each frame), cloth for effects with shots, grass for players or plant channels "
    "(phase, bend_stiffness), tent otherwise.",
)
@click.option(
    "--camera",
    default=None,
    callback=_camera,
    help="az=DEG,el=DEG,dist=M,fov=DEG,x=M,y=M (azimuth, elevation, distance, field of view, "
    "target); unset keys keep the scene's.",
)
@click.option(
    "--grid",
    default=None,
    help="Side-by-side cells: PARAM=v1,v2,... (e.g. stiffness=0.5,1,4) or `variants` (every "
    "variant --variant selects), each labelled.",
)
@click.option(
    "--param",
    "params",
    multiple=True,
    callback=_params,
    help="Set a parameter, NAME=VALUE (repeatable; within its declared range).",
)
@click.option(
    "--players",
    type=click.IntRange(0, 64),
    default=None,
    help="Walkers crossing the scene (default 2, the meadow's 3; 0: none). N picks the variant "
    "(see --variant); at most the variant's slots and the scene's lanes walk (grass 4, bush 1, "
    "meadow 3: a player on a bridge, then one who stops and one who turns; the others 0), and "
    "a note says so when fewer than N do.",
)
@click.option(
    "--shots",
    default=None,
    callback=_shot_times,
    help="Hit times in seconds after --start, e.g. 0.5,1.8 (default: at 20 % and 55 % of "
    "the clip; '' for none).",
)
@click.option(
    "--wind", type=FINITE, default=1.0, show_default=True, help="Times the scene's wind strength."
)
@click.option(
    "--wind-turn",
    type=FINITE,
    default=60.0,
    show_default=True,
    help="Degrees the wind turns over the clip.",
)
@click.option("--no-markers", is_flag=True, help="Do not draw the walkers.")
@click.option(
    "--sheet",
    type=click.Path(path_type=Path, dir_okay=False),
    default=None,
    help="Also write a PNG contact sheet (8 frames, labelled with their time) to this file.",
)
@mesh_option(
    "Draw this glTF mesh (.glb / .gltf, its channels as painted, e.g. by `swaygen paint`) "
    "instead of the scene's own meshes; the scene (--scene) still gives the wind, walkers and "
    "shots.",
    dest="mesh",
)
@include_option
def preview(
    source,
    variant_filter,
    out_path,
    frames,
    fps,
    size,
    start,
    scene,
    camera,
    grid,
    params,
    players,
    shots,
    wind,
    wind_turn,
    no_markers,
    sheet,
    mesh,
    include,
) -> None:
    """Render an animated GIF of SOURCE's effect(s) on a built-in scene, with the emitted
    GLSL ES 3.00 vertex shader itself on the software GPU (Mesa llvmpipe via moderngl).

    The scenario: wind that turns and gusts, walkers crossing the grass (drawn as markers),
    shots hitting the cloth. Exit 2 on bad input, 1 when no OpenGL context can be opened.
    """
    from swaygen.preview import NoGPU, PreviewError, Scenario
    from swaygen.preview.plan import UsageError, effects_of, output_paths, write

    try:
        effects = effects_of(source, variant_filter, list(include), show)
        paths = output_paths(source, effects, out_path, sheet)
    except UsageError as exc:
        if exc.option:
            raise click.BadParameter(str(exc), param_hint=exc.option) from None
        raise click.UsageError(str(exc)) from None
    scenario = Scenario(
        frames=frames,
        fps=fps,
        start=start,
        wind=wind,
        turn=wind_turn,
        players=players,
        shots=shots,
        markers=not no_markers,
        params=params,
    )
    from swaygen.preview.render import open_context

    try:
        ctx = open_context()
    except NoGPU as exc:
        # as `verify` does: a missing tool, like a missing validator, is exit 1
        err.print(f"error: cannot open the software GPU: {exc}", style="bold red", markup=False)
        sys.exit(EXIT_INVALID)
    for ce, path in zip(effects, paths, strict=True):
        t0 = time.perf_counter()
        try:
            result = _render(ce, scenario, size, scene, camera, grid, ctx, mesh)
        except PreviewError as exc:
            err.print(f"error: {exc}", style="bold red", markup=False)
            sys.exit(EXIT_BAD_INPUT)
        for note in result.notes:
            show(Diagnostic(note, severity="note"))
        seconds = time.perf_counter() - t0
        try:
            write(result, path, sheet, fps)
        except OSError as exc:
            err.print(
                f"error: cannot write {shown_path(path)}: {exc.strerror or exc}",
                style="bold red",
                markup=False,
            )
            sys.exit(EXIT_BAD_INPUT)
        what = ", ".join(c.label for c in result.cells)
        out.print(
            f"{shown_path(path)}: {ce.name} on {result.scene.name} ({what}), {frames} frame(s) "
            f"{size[0]}x{size[1]} in {seconds:.1f} s",
            markup=False,
        )
    ctx.release()


def _render(ce, scenario, size, scene, camera, grid, ctx, mesh=None):
    """`render`, with a progress bar on a terminal."""
    from swaygen.preview import render

    if not err.is_terminal:
        return render(ce, scenario, size, scene, camera, grid, ctx=ctx, mesh=mesh)
    from rich.progress import Progress

    with Progress(console=err.console(), transient=True) as bar:  # (rich's own Console)
        task = bar.add_task(f"rendering {ce.name}", total=scenario.frames)
        return render(
            ce,
            scenario,
            size,
            scene,
            camera,
            grid,
            ctx=ctx,
            progress=lambda done, total: bar.update(task, completed=done, total=total),
            mesh=mesh,
        )
