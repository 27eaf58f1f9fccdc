"""NumPy evaluation of a field's update pass (swaygen.ir.field): the reference the emitted
passes are compared to, frame by frame, in float64."""

from __future__ import annotations

import numpy as np

from swaygen.ir.evaluate import evaluate
from swaygen.ir.field import ORIGIN, PREV, PREV_ORIGIN, TEXEL, Field
from swaygen.ir.nodes import Node


def texels(size: int) -> np.ndarray:
    """Every texel's index (i, j) as floats, (size * size, 2), row j major (row 0 first: the
    order a render target reads back in)."""
    j, i = np.mgrid[0:size, 0:size]
    return np.stack([i.ravel(), j.ravel()], 1).astype(np.float64)


def window_origin(f: Field, focus_xz) -> np.ndarray:
    """The window's first cell for a focus: floor(focus.xz / texel_size) - size / 2, in
    double precision (what the engine computes on the CPU each frame)."""
    scale = f.size / f.extent
    return np.floor(np.asarray(focus_xz, np.float64) * scale) - f.size // 2


def first_prev_origin(f: Field, origin: np.ndarray) -> np.ndarray:
    """The previous origin to pass on the first frame: `size` cells away, so every texel's
    cell is new and takes `init`."""
    return np.asarray(origin, np.float64) + f.size


def step(
    f: Field,
    node: Node,
    state: np.ndarray,
    origin: np.ndarray,
    prev_origin: np.ndarray,
    values: dict,
) -> np.ndarray:
    """One frame: the new state (size * size, components) from the previous one. `node` is the
    variant's specialised pass (ir.field.pass_node, ir.specialize); `values` the params and
    inputs by name (arrays as (count, 4))."""
    n = f.size * f.size
    uni = dict(values)
    uni[PREV] = np.asarray(state, np.float64).reshape(n, f.type.size)
    uni[TEXEL] = texels(f.size)
    uni[ORIGIN] = np.asarray(origin, np.float64)
    uni[PREV_ORIGIN] = np.asarray(prev_origin, np.float64)
    return evaluate(node, uni, {"world": np.zeros((n, 3))}).reshape(n, f.type.size)
