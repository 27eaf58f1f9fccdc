"""Every program a SPIR-V target (hlsl, unity, urp) has for a variant, found through the
target's own runner (Target.verify_runner): for `swaygen verify` and the tests' execution
checks, which name the target."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from swaygen.execute.hlsl import Compiled, Probe, compile_all


def _runner(target: str):
    from swaygen.targets import REGISTRY

    runner = REGISTRY[target].verify_runner()
    if isinstance(runner, str) or runner.probes is None:
        raise ValueError(f"{target} is not run through SPIR-V")
    return runner


def target_probes(target: str, cv, variant: dict, normal: bool = False) -> list[tuple[str, Probe]]:
    """(label, probe) of every program `target` (a SPIR-V target: hlsl, unity, urp) has for
    one compiled variant (`variant`: its manifest entry)."""
    return _runner(target).probes(target, cv, variant, normal)


def target_programs(target: str, cv, variant: dict, normal: bool = False):
    """(labels, compiled programs) of target_probes, compiled in parallel."""
    probes = target_probes(target, cv, variant, normal)
    return [label for label, _ in probes], compile_all([p for _, p in probes])


def target_values(
    target: str, variant: dict, values: Mapping[str, np.ndarray], compiled: Compiled
) -> dict[str, np.ndarray]:
    """The uniform values a program of `target` reads, by its own names."""
    return _runner(target).values(target, variant, values, compiled)
