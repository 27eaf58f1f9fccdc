"""`swaygen verify` for GLSL ES: the vertex shader on Mesa (moderngl), transform feedback of
gl_Position (swaygen.verify.gpu.run_glsl)."""

from __future__ import annotations

from swaygen.back.target import VerifyRunner


def _run(target: str, cv, mv: dict, values: dict, vertices: dict, programs=None) -> list:
    from swaygen.verify.gpu import run_glsl

    files = cv.files[target]
    vert, frag = files["vertex"][1], files["fragment"][1]
    return [(files["vertex"][0], run_glsl(vert, frag, mv, values, vertices))]


RUNNER = VerifyRunner("gl", _run)
