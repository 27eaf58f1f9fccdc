"""Running emitted code on the software GPUs against the IR evaluator: the engine of
`swaygen verify` (engine.py, with its error bound in accuracy.py) and of the test suite's
execution checks (gpu.py: GLSL ES, WGSL and Godot on Mesa / wgpu; hlsl.py: HLSL, Unity and URP
through glslang and SPIR-V)."""
