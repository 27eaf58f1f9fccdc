"""Validation on the command line (`swaygen build`, `validate`, `merge`): run the validators
over what the manifests name, skipping jobs the build cache saw pass, with a progress bar;
print the table of files and the findings, mapped back to the .sway source; compile the Unity
C# with mcs; return the exit status. (As verify/report.py is for `swaygen verify`.)

`show` is the command's way to print a diagnostic (and keep it for its --format document).
Imported only by a command that validates: the heavy parts are imported where they are used.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from swaygen.console import out, shown_path
from swaygen.diagnostics import Diagnostic
from swaygen.exit_codes import EXIT_INVALID, EXIT_OK

if TYPE_CHECKING:
    from swaygen.project.cache import BuildCache

Show = Callable[..., None]  # (diagnostic, sources=None): cli._show


def check_unity_scripts(out_dir: Path, show: Show, cache: BuildCache | None = None) -> int:
    """Compile the generated Unity C# (driver, ShaderGUI) with mcs against swaygen's stub
    UnityEngine/UnityEditor; without mcs, one line says that this check did not run.
    With a `cache` (a build's), files that compiled before with the same mcs and stubs are
    not compiled again (mcs costs ~0.5 s: a no-change build would spend most of its time)."""
    return start_unity_scripts(out_dir, show, cache)()


def start_unity_scripts(
    out_dir: Path, show: Show, cache: BuildCache | None = None
) -> Callable[[], int]:
    """check_unity_scripts in two halves: mcs starts now, in a thread (a build runs it while
    the shaders are validated); the function returned waits for it, prints what it found and
    returns the exit status."""
    from swaygen.project.manifests import ENGINE_FOLDER
    from swaygen.targets.unity import csharp

    folder = out_dir / ENGINE_FOLDER
    sources = sorted(folder.rglob("*.cs")) if folder.is_dir() else []
    if not sources:
        return lambda: EXIT_OK
    if csharp.find_mcs() is None:

        def missing() -> int:
            show(
                Diagnostic(
                    f"mcs not found: {shown_path(folder)} (Unity C# driver and ShaderGUI) was not "
                    "compiled (apt-get install mono-mcs)",
                    severity="note",
                )
            )
            return EXIT_OK

        return missing
    shown = f"{len(sources)} C# file(s) in {shown_path(folder)}"
    key = csharp.compile_key(folder, sources) if cache is not None else None
    if key is not None and cache.validated.get(key):

        def unchanged() -> int:
            out.print(
                f"unity scripts: {shown} unchanged since they compiled (mcs, stub Unity API)",
                markup=False,
            )
            return EXIT_OK

        return unchanged
    import tempfile
    import threading

    found: list[list[str]] = []
    failed: list[BaseException] = []

    def compile_them() -> None:
        try:
            with tempfile.TemporaryDirectory(prefix="swaygen-mcs-") as tmp:
                found.append(csharp.compile_csharp(sources, Path(tmp)))
        except BaseException as exc:  # re-raised by finish(), in the main thread
            failed.append(exc)

    # not a daemon: should validation raise, the interpreter still waits for mcs at exit, and
    # its temporary folder is removed
    thread = threading.Thread(target=compile_them, name="swaygen-mcs")
    thread.start()

    def finish() -> int:
        thread.join()
        if failed:
            raise failed[0]
        errors = found[0]
        for line in errors:
            show(csharp.error_diagnostic(line))
        out.print(
            f"unity scripts: {shown} {'failed' if errors else 'compiled'} (mcs, stub Unity API)",
            markup=False,
        )
        if key is not None and not errors:
            cache.validated[key] = True
            _save_results(cache, show)
        return EXIT_INVALID if errors else EXIT_OK

    return finish


def _save_results(cache, show: Show) -> None:
    """Save a cache's validation results; one warning if that fails (they stand, and are
    checked again next time)."""
    try:
        cache.save_merged()
    except OSError as exc:
        show(
            Diagnostic(
                f"cannot write {shown_path(cache.path)}: {exc.strerror or exc}", severity="warning"
            )
        )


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
        from swaygen.validate.runner import validators_for

        checks = {t: [v.identity() for v in validators_for(t, options)] for t in used}
        keys = {
            id(s): cache.job_key(s.target, s.entries, s.files, checks[s.target])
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
        from swaygen.validate import ValidationJob, ValidatorUnavailable, validate_jobs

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
            Text(shown_path(path)),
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
    from swaygen.validate.runner import validators_for

    found = {}
    for spec, r in zip(specs, results, strict=True):
        if spec.part is None:
            continue
        checks = [v.identity() for v in validators_for(spec.target, options)]
        key = BuildCache.job_key(spec.target, spec.entries, spec.files, checks)
        found[job_id(spec.target, spec.files.values())] = {"key": key, "ok": r.ok}
    record_validation(shard.out_dir, options, found)
