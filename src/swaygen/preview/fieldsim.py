"""A field's update pass run on the CPU for a preview: the IR's own NumPy evaluation
(swaygen.ir.field_eval), once a frame, from the per-frame inputs a driver passes.

    sim = FieldSim(effect, variant)
    state, origin = sim.step("trample", values)  # values: params and inputs by uniform name

What the engine does each frame (docs/language.md, Fields), done here in float64: the window
origin from the focus, `floor(focus.xz / texel) - size / 2`; on the first frame a previous
origin `size` cells away, so every texel takes `init`; then one step of the variant's pass
(all its slots: unused players and shots out of reach, as the drivers leave them). The
vertex stage then samples the state as a nearest, repeat RGBA32F texture at the cell's texel,
and the preview binds it so, with `NAME_origin`: the emitted `field_at` reads it unchanged.
"""

from __future__ import annotations

import numpy as np

from swaygen.ir import field_eval
from swaygen.ir.evaluate import evaluate
from swaygen.ir.field import pass_node
from swaygen.ir.specialize import specialize


class FieldSim:
    """Every field of one variant of an effect (an EffectIR and its ir.effect.Variant)."""

    def __init__(self, effect, variant) -> None:
        self.fields = {f.name: f for f in effect.fields}
        self.nodes = {
            f.name: specialize(effect, variant, pass_node(effect.graph, f)) for f in effect.fields
        }
        self.focus = {f.name: specialize(effect, variant, f.focus) for f in effect.fields}
        self.state: dict[str, np.ndarray] = {}
        self.origin: dict[str, np.ndarray] = {}

    def step(self, name: str, values: dict) -> tuple[np.ndarray, np.ndarray]:
        """One frame of field `name`: its new state (size * size, 4 components; row j major,
        as `field_eval.texels`) and this frame's window origin."""
        f = self.fields[name]
        focus = evaluate(self.focus[name], values, {"world": np.zeros((1, 3))})[0]
        origin = field_eval.window_origin(f, focus)
        if name in self.state:
            state, before = self.state[name], self.origin[name]
        else:
            state = np.zeros((f.size * f.size, f.type.size))
            before = field_eval.first_prev_origin(f, origin)
        state = field_eval.step(f, self.nodes[name], state, origin, before, values)
        self.state[name], self.origin[name] = state, origin
        return state, origin

    @staticmethod
    def texture_data(f, state: np.ndarray) -> np.ndarray:
        """The state as a (size, size, 4) float32 image, row j = texel row j (a float or vec2
        field fills r, rg; the rest 0, as the pass's RGBA32F target holds it)."""
        rgba = np.zeros((f.size * f.size, 4), np.float32)
        rgba[:, : state.shape[1]] = state
        return rgba.reshape(f.size, f.size, 4)
