"""What `swaygen preview` draws, and where: the effects of a source (a file, or every source
under a folder) with the variants a `--variant` filter selects, the file each one is written
to, and the writing of a rendered clip (an animated GIF, or a PNG contact sheet).

    effects = effects_of(Path("spec/thesis"), None, [], show)
    for ce, path in zip(effects, output_paths(Path("spec/thesis"), effects, None, None)):
        write(render(ce, Scenario()), path, None, fps=16)

The command line (swaygen.cli.preview) parses the options, calls these and `render`, and
prints; `UsageError` is its usage error (exit 2 with the command's usage line).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from swaygen.diagnostics import Diagnostic, SwayError

from . import TARGET, PreviewError, Result, media

FORMATS = (".gif", ".png", ".mp4")  # the animation, a contact sheet, a video (H.264)


class UsageError(PreviewError):
    """Options that do not fit the sources; `option` names the option at fault, where the
    message is about one."""

    def __init__(self, message: str, option: str | None = None) -> None:
        super().__init__(message)
        self.option = option


def effects_of(
    source: Path,
    variant_filter: str | None,
    include: list[Path],
    show: Callable[[Diagnostic], None],
) -> list:
    """The compiled effects (glsl300es only) of SOURCE, a file or a folder of sources, each
    with the variants `variant_filter` selects. As build does, a filter that selects no
    variant of any effect is an error, and an effect it selects none of is skipped (a note
    through `show`). No effect at all is a UsageError."""
    from swaygen.compiler import compile_file
    from swaygen.project.sources import discover_sources

    effects = []
    for path in discover_sources([source]):
        effects.extend(
            compile_file(path, targets=[TARGET], variant_filter=variant_filter, include=include)
        )
    if variant_filter:  # as build does: an error if nothing matches, else skip what does not
        from swaygen.variant_filter import no_match

        if not any(ce.variants for ce in effects):
            raise SwayError([no_match(variant_filter, [ce.effect for ce in effects])])
        for ce in effects:
            if not ce.variants:
                show(Diagnostic(f"effect {ce.name}: no variant matches; skipped", severity="note"))
        effects = [ce for ce in effects if ce.variants]
    if not effects:
        raise UsageError(f"{source} defines no effect")
    return effects


def output_paths(
    source: Path, effects: list, out_path: Path | None, sheet: Path | None
) -> list[Path]:
    """The file each of `effects` (of SOURCE) is written to: for one effect of a file,
    OUT_PATH (default <effect>.gif here); for a folder, or a file of several effects, the
    folder OUT_PATH (default previews/) with <effect>.gif each, and then no single SHEET.
    Each must be a .gif, .mp4 or .png (a UsageError otherwise; an .mp4 without imageio-ffmpeg
    too, before anything is rendered)."""
    many = source.is_dir() or len(effects) > 1
    if out_path is not None and not str(out_path).strip():
        raise UsageError("the output path is empty", option="-o")
    if many:
        outdir = out_path or Path("previews")
        if outdir.suffix.lower() in FORMATS or outdir.is_file():
            raise UsageError(
                f"{source} has {len(effects)} effect(s): -o names a folder (each gets <effect>.gif)"
            )
        if sheet is not None:
            raise UsageError("--sheet needs one effect: for a folder, use -o FILE.png per effect")
        paths = [outdir / f"{ce.name}.gif" for ce in effects]
    else:
        paths = [out_path or Path(f"{effects[0].name}.gif")]
    for path in paths:
        if path.suffix.lower() not in FORMATS:
            raise UsageError(
                f"{path}: write .gif (the animation), .mp4 (the animation as H.264 video) or "
                ".png (a contact sheet)"
            )
        if path.suffix.lower() == ".mp4":
            import importlib.util

            if importlib.util.find_spec("imageio_ffmpeg") is None:
                raise UsageError(
                    "writing MP4 needs imageio-ffmpeg (it ships ffmpeg): "
                    "pip install 'swaygen[video]'",
                    option="-o",
                )
    return paths


def write(result: Result, path: Path, sheet: Path | None, fps: float) -> None:
    """Write a rendered clip to PATH: a contact sheet for a .png, else the animation at FPS;
    and also its contact sheet to SHEET, where given. (Atomically; OSError as it comes.)"""
    if path.suffix.lower() == ".png":
        media.write(path, media.sheet_bytes(result.frames, result.times))
    elif path.suffix.lower() == ".mp4":
        try:
            media.write(path, media.mp4_bytes(result.frames, fps))
        except media.NoEncoder as exc:
            raise UsageError(str(exc), "-o") from exc
    else:
        media.write(path, media.gif_bytes(result.frames, fps))
    if sheet is not None:
        media.write(sheet, media.sheet_bytes(result.frames, result.times))
