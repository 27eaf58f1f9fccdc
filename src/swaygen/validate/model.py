"""Data types shared by the validators: jobs in, findings and results out."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

STAGES = ("vertex", "fragment")


class ValidatorUnavailable(Exception):
    """A validator is missing or broken; the message says which one and how to fix it."""


@dataclass(frozen=True)
class ValidationJob:
    """One generated shader (or vertex+fragment pair) to validate.

    files: the target's file keys (its `outputs`): {'module': Path}, or {'vertex': Path,
    'fragment': Path} for targets with one file per stage.
    entries: stage -> entry point, for targets whose files name them (hlsl, wgsl); others
    find their entry points in the file (unity's #pragma lines, godot's stage functions).
    part: for a target that `validates_keyword_parts`, only the keyword combinations a shard
    validates (a swaygen.project.shard.KeywordPart; None: every combination).
    """

    target: str
    files: dict[str, Path]
    entries: dict[str, str] = field(default_factory=dict)
    label: str = ""
    part: object | None = None


@dataclass(frozen=True)
class Finding:
    """One message from a validator, attributed to a source file (and line, when known).

    Lines and columns are 1-based. For the unity target, lines are lines of the .shader file.
    """

    validator: str
    file: Path
    line: int | None
    column: int | None
    severity: str  # 'error' | 'warning'
    message: str

    def __str__(self) -> str:
        where = str(self.file)
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        return f"{where}: {self.severity}: {self.message} [{self.validator}]"


@dataclass
class CheckResult:
    """One run of one validator over one file (or pair: then `file` is the vertex shader)."""

    validator: str
    file: Path
    ok: bool
    findings: list[Finding]
    seconds: float


@dataclass
class JobResult:
    job: ValidationJob
    checks: list[CheckResult]

    @property
    def ok(self) -> bool:
        """True when at least one check ran and every check passed."""
        return bool(self.checks) and all(check.ok for check in self.checks)

    @property
    def findings(self) -> list[Finding]:
        """All findings of all checks, in check order, without repeats.

        Several checks see the same error (e.g. an HLSL parse error is reported once per
        entry point); a repeat is
        a finding with the same file, position, severity and message as an earlier one.
        """
        seen: set[tuple[object, ...]] = set()
        unique: list[Finding] = []
        for check in self.checks:
            for f in check.findings:
                key = (f.file, f.line, f.column, f.severity, f.message)
                if key not in seen:
                    seen.add(key)
                    unique.append(f)
        return unique
