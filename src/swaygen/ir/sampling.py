"""Texture sampling in NumPy, as the GPU does it at level 0 (the evaluator's `sample` node).

OpenGL ES 3.0 section 3.8.10 / WebGPU's sampling: the texel grid's centres are at
(i + 0.5) / size; `nearest` takes the texel the coordinate falls in, `linear` blends the four
around it with weights from the fraction of `uv * size - 0.5`; `repeat` wraps the texel index
modulo the size, `clamp` clamps it to the edge, `mirror` mirrors every other repetition.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swaygen.ir.effect import Sampler


@dataclass(frozen=True)
class TextureData:
    """A bound texture: texels (height, width, 4) in float64, row 0 at v = 0, and its sampler
    state (`Sampler.filter`, `Sampler.wrap`)."""

    texels: np.ndarray
    filter: str = "linear"
    wrap: str = "repeat"

    @property
    def size(self) -> tuple[int, int]:
        """(width, height)"""
        return self.texels.shape[1], self.texels.shape[0]


def default_texture(sampler: Sampler) -> TextureData:
    """What an engine binds when no texture is given: one texel of the default's colour."""
    texels = np.asarray(sampler.rgba, dtype=np.float64).reshape(1, 1, 4)
    return TextureData(texels, sampler.filter, sampler.wrap)


def bound(texels: np.ndarray, sampler: Sampler) -> TextureData:
    """`texels` (height, width, 4) bound with a texture parameter's sampler state."""
    return TextureData(np.asarray(texels, dtype=np.float64), sampler.filter, sampler.wrap)


def wrap_index(i: np.ndarray, n: int, wrap: str) -> np.ndarray:
    """Texel indices (any integers) wrapped into [0, n)."""
    if wrap == "repeat":
        return np.mod(i, n)
    if wrap == "clamp":
        return np.clip(i, 0, n - 1)
    m = np.mod(i, 2 * n)  # mirror: 0 .. n-1, then n-1 .. 0
    return np.where(m < n, m, 2 * n - 1 - m)


def sample(texture: TextureData, uv: np.ndarray) -> np.ndarray:
    """The texture at each uv (n, 2): (n, 4)."""
    w, h = texture.size
    t = texture.texels
    x = np.asarray(uv[:, 0], dtype=np.float64) * w
    y = np.asarray(uv[:, 1], dtype=np.float64) * h
    if texture.filter == "nearest":
        i = wrap_index(np.floor(x).astype(np.int64), w, texture.wrap)
        j = wrap_index(np.floor(y).astype(np.int64), h, texture.wrap)
        return t[j, i]
    x0, y0 = np.floor(x - 0.5), np.floor(y - 0.5)
    a = (x - 0.5 - x0)[:, None]
    b = (y - 0.5 - y0)[:, None]
    i0 = wrap_index(x0.astype(np.int64), w, texture.wrap)
    i1 = wrap_index(x0.astype(np.int64) + 1, w, texture.wrap)
    j0 = wrap_index(y0.astype(np.int64), h, texture.wrap)
    j1 = wrap_index(y0.astype(np.int64) + 1, h, texture.wrap)
    top = t[j0, i0] * (1 - a) + t[j0, i1] * a
    bottom = t[j1, i0] * (1 - a) + t[j1, i1] * a
    return top * (1 - b) + bottom * b


def texel_step(texture: TextureData) -> float:
    """The largest difference of one component between neighbouring texels (across the wrap
    too): how far a sample moves per texel of uv, the error bounds' slope."""
    t = texture.texels
    steps = [0.0]
    for axis in (0, 1):
        if t.shape[axis] > 1:
            steps.append(float(np.max(np.abs(t - np.roll(t, 1, axis=axis)))))
    return max(steps)
