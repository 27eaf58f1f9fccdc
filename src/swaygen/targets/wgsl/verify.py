"""`swaygen verify` for WGSL: the module's sway_displacement in a compute entry, through wgpu
(naga, llvmpipe; swaygen.execute.gpu.run_wgsl)."""

from __future__ import annotations

from swaygen.back.target import VerifyRunner


def _run(target: str, cv, mv: dict, values: dict, vertices: dict, programs=None) -> list:
    from swaygen.execute.gpu import run_wgsl

    files = cv.files[target]
    return [(files["module"][0], run_wgsl(files["module"][1], mv, values, vertices))]


RUNNER = VerifyRunner("wgpu", _run, textures=True)
