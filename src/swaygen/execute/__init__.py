"""Running emitted code on the software GPUs (Mesa llvmpipe through moderngl, wgpu): the
plumbing every target's `swaygen verify` runner (targets/<name>/verify.py), `swaygen verify`
itself, preview and the tests' execution checks share.

- gpu.py: the GL context and the wgpu device, GLSL ES programs through transform feedback,
  WGSL through a compute entry, the vertex values;
- hlsl.py: HLSL through glslang (HLSL -> SPIR-V), spirv-val and wgpu, with the probe a runner
  builds around the emitted code.

A layer below the targets: it knows no target by name and never reads the registry
(swaygen.verify.programs does, for the callers that name a target).
"""
