"""Validation on the command line (`swaygen build`, `validate`, `merge`): run the validators
over what the manifests name, skipping jobs the build cache saw pass, with a progress bar;
print the table of files and the findings, mapped back to the .sway source; run the targets'
project-file checks (Unity's C# through mcs); return the exit status. (As verify/report.py
is for `swaygen verify`.)

`show` is the command's way to print a diagnostic (and keep it for its --format document).
Imported only by a command that validates: the heavy parts are imported where they are used.

Also the API's `swaygen.validate_jobs` and `swaygen.check_toolchain`: the validation runner
(`swaygen.validate.runner`, which knows no target) with the registry's targets.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from swaygen.console import out, shown_path, terminal_safe
from swaygen.diagnostics import Diagnostic
from swaygen.exit_codes import EXIT_INVALID, EXIT_OK
from swaygen.validate.plugin import save_results as _save_results

if TYPE_CHECKING:
    from swaygen.project.cache import BuildCache
    from swaygen.validate.model import JobResult, ValidationJob

Show = Callable[..., None]  # (diagnostic, sources=None): cli._show


def validate_jobs(
    jobs: Sequence[ValidationJob],
    jobs_n: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    options: Mapping[str, str] | None = None,
) -> list[JobResult]:
    """Validate every job with its target's validators (the real compilers); results are in
    the order of `jobs`.

    jobs_n: worker threads for the validator processes (default: usable CPU count).
    progress(done, total): called in the calling thread each time a job's checks have all
    finished (done jobs out of len(jobs)).
    options: validator options, passed to each target (e.g. {"godot_engine": "off"}).
    Raises ValidatorUnavailable (before running anything) if a needed validator is missing,
    ValueError for a malformed job (an unknown target, missing stage files).
    """
    from swaygen.targets import REGISTRY
    from swaygen.validate.runner import run_jobs

    return run_jobs(REGISTRY, jobs, jobs_n, progress, options)


def check_toolchain(options: Mapping[str, str] | None = None) -> dict[str, str]:
    """Find and start every validator of every registered target; name -> description.
    Raises ValidatorUnavailable."""
    from swaygen.targets import REGISTRY
    from swaygen.validate.runner import prepare_all

    return prepare_all(REGISTRY, options)


def check_project_files(out_dir: Path, show: Show, cache: BuildCache | None = None) -> int:
    """Run every target's project-file checks (`Target.project_validators`: Unity's mcs over
    its C# driver and ShaderGUI) on the project folders under out_dir; a check that cannot run
    says so in one line. With a `cache` (a build's), what passed before is not checked again."""
    return start_project_checks(out_dir, show, cache)()


def start_project_checks(
    out_dir: Path, show: Show, cache: BuildCache | None = None
) -> Callable[[], int]:
    """check_project_files in two halves: the checks start now (a build runs them while the
    shaders are validated); the function returned waits for them, prints what they found and
    returns the exit status."""
    from swaygen.targets import REGISTRY

    started: list[Callable[[], int]] = []
    seen: set[tuple[str, str]] = set()
    for target in REGISTRY:
        if target.project_folder is None:
            continue
        for check in target.project_validators():
            if (target.project_folder, check.name) in seen:  # targets that share the folder
                continue
            seen.add((target.project_folder, check.name))
            started.append(check.start(out_dir, out_dir / target.project_folder, show, cache))

    def finish() -> int:
        return max((wait() for wait in started), default=EXIT_OK)

    return finish


def run_validation(
    manifests,
    jobs: int | None,
    verbose: bool,
    options: dict[str, str],
    show: Show,
    cache=None,
    shard=None,
) -> int:
    """Validate every file the manifests name (skipping jobs the cache has seen pass with the
    same validators); print a table and the findings, mapped back to the .sway source.
    `shard`: a --shard build's plan: validate its part only, and record for `merge` what the
    split jobs found. Returns the exit status."""
    from swaygen.project.jobs import validation_specs
    from swaygen.targets import REGISTRY

    specs = validation_specs(manifests, shard)
    used = sorted({s.target for s in specs})
    for target in used:
        for notice in REGISTRY[target].notices(options):
            show(Diagnostic(notice, severity="note"))
    keys = {}
    if cache is not None:
        checks = {t: [v.identity() for v in REGISTRY[t].validators(options)] for t in used}
        keys = {
            id(s): cache.job_key(
                s.target, s.entries, s.files, checks[s.target], REGISTRY[s.target].comments
            )
            for s in specs
            if s.part is None  # a shard's part of a job is not the job: never cached
        }
    pending = [s for s in specs if not (keys.get(id(s)) and cache.validated.get(keys[id(s)]))]
    pending_ids = {id(s) for s in pending}
    cached_files = {
        p: s.target for s in specs if id(s) not in pending_ids for p in s.files.values()
    }
    t0 = time.perf_counter()
    results = []
    if pending:
        from swaygen.validate import ValidationJob, ValidatorUnavailable

        vjobs = [ValidationJob(s.target, s.files, s.entries, s.label, s.part) for s in pending]
        try:
            if out.is_terminal:
                from rich.progress import Progress

                with Progress(console=out.console(), transient=True) as progress:
                    task = progress.add_task("validating", total=len(vjobs))
                    results = validate_jobs(
                        vjobs,
                        jobs or os.cpu_count(),
                        progress=lambda done, total: progress.update(task, completed=done),
                        options=options,
                    )
            else:
                results = validate_jobs(vjobs, jobs or os.cpu_count(), options=options)
        except ValidatorUnavailable as exc:
            show(Diagnostic(f"validator unavailable: {exc}"))
            return EXIT_INVALID
        if cache is not None:
            for spec, r in zip(pending, results, strict=True):
                if r.ok and keys.get(id(spec)):
                    cache.validated[keys[id(spec)]] = True
            _save_results(cache, show)
    seconds = time.perf_counter() - t0
    if shard is not None:
        _record_split_jobs(shard, pending, results, options)
    rows: dict[Path, dict[str, bool]] = {}
    targets: dict[Path, str] = {}
    findings = []
    for r in results:
        for path in r.job.files.values():
            rows.setdefault(path, {})
            targets[path] = r.job.target
        for c in r.checks:
            cell = rows.setdefault(c.file, {})
            cell[c.validator] = cell.get(c.validator, True) and c.ok
            targets.setdefault(c.file, r.job.target)
        findings.extend(f for f in r.findings if f.severity == "error")
        if not r.checks:
            for path in r.job.files.values():
                rows[path]["(none ran)"] = False
    validators = sorted({v for cells in rows.values() for v in cells})
    failed = [p for p, cells in rows.items() if not cells or not all(cells.values())]
    for path, target in cached_files.items():  # passed before with this very content
        rows.setdefault(path, {})
        targets.setdefault(path, target)
    title = f"validation: {len(rows)} files, {len(failed)} failed"
    if cached_files:
        title += f", {len(cached_files)} unchanged since they passed"
    title += f" ({seconds:.2f} s)"
    if verbose or failed:
        out.print(
            _validation_table(title, rows, targets, validators, failed, cached_files, verbose)
        )
    else:
        out.print(title + ": all passed")  # no table: rich.table is not even imported
    from swaygen.validate.sourcemap import finding_diagnostic

    for f in findings:
        show(*finding_diagnostic(f))
    return EXIT_INVALID if failed else EXIT_OK


def _validation_table(title, rows, targets, validators, failed, cached_files, verbose: bool):
    """The table of validated files (every file with `verbose`, else the failed ones)."""
    from rich.table import Table
    from rich.text import Text

    table = Table(title=title)
    table.add_column("file", overflow="fold")
    table.add_column("target")
    for v in validators:
        table.add_column(v)
    table.add_column("result")
    for path in sorted(rows):
        cells = rows[path]
        if not verbose and path not in failed:
            continue
        table.add_row(
            Text(terminal_safe(shown_path(path))),
            targets[path],
            *[("ok" if cells[v] else "FAIL") if v in cells else "-" for v in validators],
            "[bold red]FAIL[/bold red]"
            if path in failed
            else ("[green]ok (cached)[/green]" if path in cached_files else "[green]ok[/green]"),
        )
    return table


def _record_split_jobs(shard, specs, results, options: dict[str, str]) -> None:
    """For `merge`: each split job (target and files) -> its key as the whole job (a full
    build's cache key) and whether this shard's part of it passed. Merge marks the whole job
    passed when every shard with a part of it passed it under the same key."""
    from swaygen.project.cache import BuildCache
    from swaygen.project.shard import job_id, record_validation
    from swaygen.targets import REGISTRY

    found = {}
    for spec, r in zip(specs, results, strict=True):
        if spec.part is None:
            continue
        checks = [v.identity() for v in REGISTRY[spec.target].validators(options)]
        key = BuildCache.job_key(
            spec.target, spec.entries, spec.files, checks, REGISTRY[spec.target].comments
        )
        found[job_id(spec.target, spec.files.values())] = {"key": key, "ok": r.ok}
    record_validation(shard.out_dir, options, found)
