"""`swaygen verify` for GLSL ES: the vertex shader on Mesa (moderngl), transform feedback of
gl_Position (swaygen.execute.gpu.run_glsl)."""

from __future__ import annotations

from swaygen.back.target import VerifyRunner


def _run(target: str, cv, mv: dict, values: dict, vertices: dict, programs=None) -> list:
    from swaygen.execute.gpu import run_glsl, target_named

    files = cv.files[target]
    vert, frag = files["vertex"][1], files["fragment"][1]
    named, bound = target_named(target, mv, values)  # a renamed reserved word, by its new name
    return [(files["vertex"][0], run_glsl(vert, frag, named, bound, vertices))]


RUNNER = VerifyRunner("gl", _run, textures=True)
