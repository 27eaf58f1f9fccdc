"""What a build did: `BuildResult` (and `SourceFailure`, one source that failed)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from swaygen.diagnostics import SwayError

if TYPE_CHECKING:
    from swaygen.compiler import CompiledEffect
    from swaygen.project.shard import ShardPlan


@dataclass
class SourceFailure:
    path: str
    error: SwayError


@dataclass
class BuildResult:
    manifests: list[tuple[Path, dict]] = field(default_factory=list)  # one per effect built
    # the content hash of those manifest files on disk, where the build knows it without reading
    manifest_digests: dict[Path, str] = field(default_factory=dict)
    failures: list[SourceFailure] = field(default_factory=list)
    warnings: list[SwayError] = field(default_factory=list)  # per source, never fatal
    written: list[Path] = field(default_factory=list)  # files whose content changed
    unchanged: list[Path] = field(default_factory=list)
    removed: list[Path] = field(default_factory=list)
    stale: list[Path] = field(default_factory=list)  # --check: what a build would change
    outputs: list[Path] = field(default_factory=list)  # every file the build writes or keeps
    # every file read to make them, as the cache records it (absolute path as reached, `<std>`)
    deps: list[str] = field(default_factory=list)
    cached_sources: list[str] = field(default_factory=list)  # not even parsed
    notes: list[str] = field(default_factory=list)  # one-line warnings about the build itself
    cache_error: str | None = None  # the cache could not be written (the outputs were)
    codegen_seconds: float = 0.0
    write_seconds: float = 0.0
    compiled: list[CompiledEffect] = field(default_factory=list)  # for API users
    shard: ShardPlan | None = None  # --shard: the split, for validating this shard's part

    def __repr__(self) -> str:
        # the dataclass's own would print every compiled file's text (megabytes)
        return (
            f"BuildResult({len(self.manifests)} effect(s), {self.variant_count} variant(s), "
            f"{len(self.written)} written, {len(self.unchanged)} unchanged, "
            f"{len(self.removed)} removed, {len(self.failures)} failed)"
        )

    @property
    def file_count(self) -> int:
        return len(self.written) + len(self.unchanged)

    @property
    def variant_count(self) -> int:
        return sum(len(m["variants"]) for _p, m in self.manifests)

    @property
    def targetless_variant_count(self) -> int:
        """Variants of the manifests that none of the build's targets wrote: an effect with a
        field built only for targets that generate no update pass for it (each of them says
        why in a warning at the effect and in the variant's `omitted`). `variant_count` counts
        them too (a --variant filter did match them); the summary says how many are empty."""
        return sum(1 for _p, m in self.manifests for v in m["variants"] if not v["targets"])
