"""A field's update pass executed against its NumPy evaluation, frame after frame.

Two comparisons over the same frames (an engine's: each frame's params, inputs and window
origins):

  step       each GPU frame against one NumPy step from the GPU's own previous state (float32
             values, so exact inputs): the rounding of one evaluation, bounded node by node by
             swaygen.verify.accuracy's forward error analysis (the same rule and measured
             builtin figures `swaygen verify` uses; across a comparison or select whose
             operands are within their error bounds the bound takes the whole jump). The check:
             every texel of every frame within its bound.
  free       the GPU's states against a NumPy run from the same start that never sees them
             (float64 throughout): how far the two drift. Not bounded: a texel at the body's
             edge may be inside in one run and outside in the other (a jump of up to the rate
             limit), which the damped spring then carries for a while; reported, not checked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swaygen.ir.evaluate import evaluate_with_error
from swaygen.ir.field import ORIGIN, PREV, PREV_ORIGIN, TEXEL, Field
from swaygen.ir.field_eval import step, texels
from swaygen.ir.nodes import Node
from swaygen.verify.accuracy import rule_for

OWN_VALUES = {"sway_origin": ORIGIN, "sway_prev_origin": PREV_ORIGIN}


@dataclass(frozen=True)
class FieldAgreement:
    frames: int
    step_max: float  # the largest |GPU - NumPy step| over texels, components and frames
    step_ratio: float  # the largest |GPU - NumPy step| / its bound (<= 1: within the bound)
    bound_median: float  # the median bound over texels, components and frames
    bound_max: float  # the largest finite bound
    free_max: tuple[float, ...]  # the largest |GPU - free NumPy run|, per component
    free_final: tuple[float, ...]  # the same at the last frame
    state_max: float  # the largest |state| the NumPy run reached


def _ir_values(f: Field, frame: dict) -> dict:
    return {OWN_VALUES.get(k, k): v for k, v in frame.items()}


def step_with_bound(f: Field, node: Node, state: np.ndarray, frame: dict):
    """One NumPy step from `state` (float32 values: exact) and its float32 error bound."""
    n = f.size * f.size
    uni = _ir_values(f, frame)
    uni[PREV] = np.asarray(state, np.float64).reshape(n, f.type.size)
    uni[TEXEL] = texels(f.size)
    return evaluate_with_error(node, uni, {"world": np.zeros((n, 3))}, rule_for({}))


def agreement(f: Field, node: Node, gpu: np.ndarray, frames: list[dict]) -> FieldAgreement:
    """`gpu`: (frames, texels, 4) from swaygen.execute.field.run_glsl_pass over `frames`."""
    n, c = f.size * f.size, f.type.size
    prev32 = np.zeros((n, c))
    free = np.zeros((n, c))
    step_max = ratio = state_max = 0.0
    free_max = np.zeros(c)
    bounds = []
    for k, frame in enumerate(frames):
        got = gpu[k][:, :c].astype(np.float64)
        want, bound = step_with_bound(f, node, prev32, frame)
        diff = np.abs(got - want)
        step_max = max(step_max, float(diff.max()))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(diff == 0, 0.0, diff / bound)
        ratio = max(ratio, float(r.max()))
        bounds.append(bound.ravel())
        uni = _ir_values(f, frame)
        free = step(f, node, free, uni[ORIGIN], uni[PREV_ORIGIN], uni)
        free_max = np.maximum(free_max, np.abs(got - free).max(0))
        state_max = max(state_max, float(np.abs(free).max()))
        prev32 = got
    allb = np.concatenate(bounds)
    finite = allb[np.isfinite(allb)]
    return FieldAgreement(
        len(frames), step_max, ratio, float(np.median(allb)), float(finite.max()),
        tuple(float(x) for x in free_max),
        tuple(float(x) for x in np.abs(gpu[-1][:, :c] - free).max(0)), state_max,
    )  # fmt: skip
