"""Frames -> files: animated GIF and PNG contact sheets with Pillow, labelled grid cells, and
MP4 (H.264) through the ffmpeg that imageio-ffmpeg ships (the `video` extra)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

LABEL_HEIGHT = 16


def _font(size: int = 11):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)  # FreeType builds: a scalable font
    except (TypeError, OSError):
        return ImageFont.load_default()


def label(frame: np.ndarray, text: str) -> np.ndarray:
    """The frame with a strip above it holding `text`."""
    from PIL import Image, ImageDraw

    h, w, _ = frame.shape
    img = Image.new("RGB", (w, h + LABEL_HEIGHT), (24, 24, 28))
    img.paste(Image.fromarray(frame), (0, LABEL_HEIGHT))
    ImageDraw.Draw(img).text((4, 2), text, fill=(235, 235, 235), font=_font())
    return np.asarray(img)


def tile(cells: list[np.ndarray], columns: int, gap: int = 2) -> np.ndarray:
    """Equal-sized images in rows of `columns`."""
    h, w, _ = cells[0].shape
    rows = -(-len(cells) // columns)
    out = np.full((rows * h + (rows - 1) * gap, columns * w + (columns - 1) * gap, 3), 16, np.uint8)
    for i, cell in enumerate(cells):
        r, c = divmod(i, columns)
        out[r * (h + gap) : r * (h + gap) + h, c * (w + gap) : c * (w + gap) + w] = cell
    return out


def grid_columns(n: int) -> int:
    return n if n <= 4 else int(np.ceil(np.sqrt(n)))


def palette_frames(frames: list[np.ndarray], colors: int) -> tuple[list[int], list[np.ndarray]]:
    """One palette (RGB triples, flat) for the clip and each frame as indices into it."""
    from PIL import Image

    picks = [frames[0], frames[len(frames) // 2], frames[-1]]
    ref = Image.fromarray(np.concatenate(picks, axis=0)).quantize(
        colors=colors, method=Image.Quantize.MEDIANCUT
    )
    indices = [
        np.asarray(Image.fromarray(f).quantize(palette=ref, dither=Image.Dither.NONE))
        for f in frames
    ]
    return ref.getpalette() or [], indices  # at most `colors` triples


def gif_bytes(frames: list[np.ndarray], fps: float, colors: int = 64) -> bytes:
    """An animated GIF, looping. One palette for every frame (taken from the first, middle and
    last frames) and no dithering: no palette flicker, and small files. Pixels that keep their
    colour from one frame to the next are written transparent (one spare palette index, each
    frame drawn over the last; so `colors` < 256): long runs that LZW packs well, about 25 %
    smaller for grass."""
    import io

    from PIL import Image

    palette, indices = palette_frames(frames, colors)
    keep = len(palette) // 3  # the transparent index comes after the colours
    palette = [*palette, 255, 0, 255]
    images, previous = [], None
    for index in indices:
        out = index.copy()
        if previous is not None:
            out[index == previous] = keep
        previous = index
        image = Image.fromarray(out, "P")
        image.putpalette(palette)
        images.append(image)
    buf = io.BytesIO()
    images[0].save(
        buf,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=max(20, round(1000 / fps)),
        loop=0,
        transparency=keep,
        disposal=1,  # leave each frame in place: the next one draws over it
        optimize=False,
    )
    return buf.getvalue()


def sheet_bytes(frames: list[np.ndarray], times: list[float], count: int = 8) -> bytes:
    """A PNG contact sheet: `count` frames evenly spread over the clip, each labelled t = ...s."""
    import io

    from PIL import Image

    picks = np.unique(np.linspace(0, len(frames) - 1, min(count, len(frames))).round().astype(int))
    cells = [label(frames[i], f"t = {times[i]:.2f} s") for i in picks]
    buf = io.BytesIO()
    Image.fromarray(tile(cells, min(4, len(cells)))).save(buf, format="PNG", optimize=True)
    return buf.getvalue()


class NoEncoder(RuntimeError):
    """imageio-ffmpeg (and its ffmpeg) is not installed."""


def mp4_bytes(frames: list[np.ndarray], fps: float) -> bytes:
    """An MP4: H.264 (libx264, yuv420p, the format every player and site takes), frames padded
    to even sizes by repeating the last row and column, one encoder thread and no metadata so
    the same frames give the same bytes."""
    import os
    import tempfile

    try:
        import imageio_ffmpeg
    except ImportError as exc:
        raise NoEncoder(
            "writing MP4 needs imageio-ffmpeg (it ships ffmpeg): pip install 'swaygen[video]'"
        ) from exc
    h, w, _ = frames[0].shape
    pad = ((0, h % 2), (0, w % 2), (0, 0))
    fd, name = tempfile.mkstemp(suffix=".mp4")
    os.close(fd)
    try:
        writer = imageio_ffmpeg.write_frames(
            name, (w + w % 2, h + h % 2), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
            macro_block_size=1, quality=None, bitrate=None, ffmpeg_log_level="error",
            output_params=["-crf", "20", "-threads", "1", "-movflags", "+faststart",
                           "-map_metadata", "-1", "-fflags", "+bitexact", "-flags:v", "+bitexact"],
        )  # fmt: skip
        writer.send(None)
        for frame in frames:
            writer.send(np.ascontiguousarray(np.pad(frame, pad, mode="edge")))
        writer.close()
        with open(name, "rb") as f:
            return f.read()
    finally:
        os.unlink(name)


def write(path: Path, data: bytes) -> None:
    """Whole or not at all: a temp file and a rename."""
    from swaygen.project.fileio import write_if_changed

    write_if_changed(path, data)
