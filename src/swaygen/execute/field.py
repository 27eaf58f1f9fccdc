"""Run a field's emitted GLSL ES 3.00 update pass on Mesa (moderngl, llvmpipe) frame after
frame, ping-ponging two RGBA32F textures as an engine does, and read every frame's state back.

Driven from the pass's files and the values an engine would pass: the rule's params and inputs
by name, and each frame's window origin and previous origin (swaygen.ir.field_eval's
window_origin and first_prev_origin say how an engine computes them).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from swaygen.execute.gpu import gl_context, write_uniform

STATE = "sway_state"


def run_glsl_pass(
    vertex_src: str,
    fragment_src: str,
    size: int,
    frames: Iterable[dict],
    initial: np.ndarray | None = None,
) -> np.ndarray:
    """The state after each frame, (frames, size * size, 4) float32, row j major. Each frame
    is a dict of uniform values by declared name (`sway_origin` and `sway_prev_origin`
    included); `initial` (size * size, 4) is the texture's content before the first frame
    (zeros by default: the first frame resets every texel anyway)."""
    ctx = gl_context()
    with ctx:
        return _run(ctx, vertex_src, fragment_src, size, list(frames), initial)


def _run(ctx, vertex_src, fragment_src, size, frames, initial) -> np.ndarray:
    import moderngl

    prog = ctx.program(vertex_shader=vertex_src, fragment_shader=fragment_src)
    data = np.zeros((size * size, 4), "f4") if initial is None else np.asarray(initial, "f4")
    textures = [ctx.texture((size, size), 4, data.tobytes(), dtype="f4") for _ in range(2)]
    for t in textures:
        t.filter = (moderngl.NEAREST, moderngl.NEAREST)
        t.repeat_x = t.repeat_y = False
    fbos = [ctx.framebuffer(color_attachments=[t]) for t in textures]
    vao = ctx.vertex_array(prog, [])
    if STATE in prog:
        prog[STATE].value = 0
    out = np.empty((len(frames), size * size, 4), np.float32)
    try:
        for k, values in enumerate(frames):
            src, dst = k % 2, (k + 1) % 2
            for name, value in values.items():
                write_uniform(prog, name, value)
            textures[src].use(0)
            fbos[dst].use()
            ctx.viewport = (0, 0, size, size)
            vao.render(moderngl.TRIANGLES, vertices=3)
            raw = fbos[dst].read(components=4, dtype="f4")
            out[k] = np.frombuffer(raw, np.float32).reshape(size * size, 4)
    finally:
        for obj in (vao, *fbos, *textures, prog):
            obj.release()
    return out
