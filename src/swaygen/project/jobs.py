"""Validation jobs from manifests alone: one per variant and target (an effect-scoped file is
one job), before the validators load."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from swaygen.project.shard import ShardPlan


@dataclass(frozen=True)
class JobSpec:
    """One validation job (a variant's files for one target), before the validators load."""

    target: str
    files: dict[str, Path]
    entries: dict[str, str]
    label: str
    part: object | None = None  # a shard's keyword part (ValidationJob.part)


def validation_specs(
    manifests: list[tuple[Path, dict]], shard: ShardPlan | None = None
) -> list[JobSpec]:
    """One validation job per variant and target, from manifests alone. An effect-scoped
    target's files (the same for many variants) are one job: its validator compiles every
    keyword combination the files declare. For a `shard`, that job covers the keyword
    combinations of the shard's variants, or, for a target that cannot split its file, is the
    job of the effect's lead shard alone (see swaygen.project.shard)."""
    from swaygen.targets import REGISTRY

    specs = []
    seen: set[tuple] = set()
    for mpath, manifest in manifests:
        folder = mpath.parent
        effect = manifest.get("effect")
        for v in manifest["variants"]:
            for target, files in v["files"].items():
                stages = files if isinstance(files, dict) else {"module": files}
                entries = v.get("entry_points", {}).get(target, {})
                key = (target, tuple(sorted((k, str(folder / f)) for k, f in stages.items())))
                if key in seen:
                    continue
                seen.add(key)
                scoped = target in v.get("keywords", {})
                part = None
                if shard is not None and scoped:
                    if not REGISTRY[target].validates_keyword_parts:
                        if not shard.lead(effect):
                            continue
                    else:
                        part = shard.part(effect, target)
                label = manifest.get("effect", v["name"]) if scoped else v["name"]
                if part is not None:
                    label += f" (shard {shard.index}/{shard.count})"
                specs.append(
                    JobSpec(
                        target=target,
                        files={k: folder / f for k, f in stages.items()},
                        entries={k: e for k, e in entries.items() if k in ("vertex", "fragment")},
                        label=label,
                        part=part,
                    )
                )
            specs += _field_pass_specs(folder, v, seen)
    return specs


def _field_pass_specs(folder: Path, variant: dict, seen: set[tuple]) -> list[JobSpec]:
    """The update pass of each field of a variant, per target: validated as that target's
    vertex + fragment pair (or module) is."""
    out = []
    for name, per_target in variant.get("fields", {}).items():
        for target, entry in per_target.items():
            stages = entry["files"]
            key = (target, tuple(sorted((k, str(folder / f)) for k, f in stages.items())))
            if key in seen:
                continue
            seen.add(key)
            out.append(
                JobSpec(
                    target=target,
                    files={k: folder / f for k, f in stages.items()},
                    entries=dict(entry["entry_points"]),
                    label=f"{variant['name']} field {name}",
                )
            )
    return out


def validation_jobs(manifests: list[tuple[Path, dict]]):
    """The validator's jobs for every variant and target named by the manifests."""
    from swaygen.validate import ValidationJob

    return [
        ValidationJob(target=s.target, files=s.files, entries=s.entries, label=s.label, part=s.part)
        for s in validation_specs(manifests)
    ]
