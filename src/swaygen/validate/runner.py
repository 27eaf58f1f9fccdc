"""run_jobs: every job through its target's validator plugins, in parallel.

The runner knows no validator and no target: the caller passes the targets (the registry, for
`swaygen.validate_jobs`), and each job's target names its validators; each validator plans its share of the jobs onto the run (the thread pool for
processes, or its own thread), and every piece of work yields (job, check)
pairs. Checks appear in each JobResult in a fixed order (validators in order of first use, then
submission order), whatever order they finish in.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import as_completed
from pathlib import Path
from typing import Protocol

from swaygen.bounded import MAX_EMITTED_BYTES, read_regular
from swaygen.scratch import temporary_directory
from swaygen.stopping import held

from . import glslang
from .executor import Executor
from .model import CheckResult, JobResult, ValidationJob
from .plugin import Run, Slot, Validator, Work
from .shared import plan_distinct

Progress = Callable[[int, int], None]

DEFAULT_OPTIONS: dict[str, str] = {}


class ValidatedTarget(Protocol):
    """What the runner needs of a target (`swaygen.back.target.Target` is one)."""

    name: str
    comments: str  # its files' comment syntax (`texts.SYNTAXES`): which comments are blind

    def validators(self, options: dict[str, str]) -> list[Validator]: ...

    def job_problem(self, files: Mapping[str, str], entries: Mapping[str, str]) -> str | None: ...


class Targets(Protocol):
    """The targets jobs name, by name (`swaygen.targets.REGISTRY` is one)."""

    def __contains__(self, name: object) -> bool: ...

    def __getitem__(self, name: str) -> ValidatedTarget: ...

    def __iter__(self) -> Iterator[ValidatedTarget]: ...

    def names(self) -> tuple[str, ...]: ...


def run_jobs(
    targets: Targets,
    jobs: Sequence[ValidationJob],
    jobs_n: int | None = None,
    progress: Progress | None = None,
    options: Mapping[str, str] | None = None,
) -> list[JobResult]:
    """Validate every job with the real compilers; results are in the order of `jobs`.

    targets: each job's target by name (it names the job's validators).

    jobs_n: worker threads for the validator processes (default: usable CPU count).
    progress(done, total): called in the calling thread each time a job's checks have all
    finished (done jobs out of len(jobs)).
    options: validator options, passed to each target (e.g. {"godot_engine": "off"}).
    Raises ValidatorUnavailable (before running anything) if a needed validator is missing,
    ValueError for a malformed job.
    """
    jobs = list(jobs)
    for job in jobs:
        _check_job(targets, job)
    if not jobs:
        return []
    opts = dict(options or {})
    plans = _assign(targets, jobs, opts)
    for validator in plans:
        validator.start()  # most fail fast, before any work starts (naga: from its work)
    workers = max(1, jobs_n or usable_cpus())
    with held():  # a stop signal between its mkdir and its finalizer would leave the folder
        scratch = temporary_directory("swaygen-validate-")
    with scratch as tmp, Executor(workers, thread_name_prefix="swaygen-validate") as pool:
        run = Run(Path(tmp), pool)
        try:
            readable = _read_inputs(jobs, run)
            syntax = {t: getattr(targets[t], "comments", "") for t in {j.target for j in jobs}}
            for validator, indices in plans.items():
                work = [readable[i] for i in indices if i in readable]
                if work:  # each distinct text once (shared.py)
                    plan_distinct(validator, work, run, syntax.__getitem__)
            return _collect(run, jobs, progress)
        except BaseException:
            # Interrupted (Ctrl-C, SIGTERM) or failed: leaving the pool would otherwise wait
            # for every queued check (a Godot engine call checks 4 shaders) before the
            # temporary folder goes.
            run.cancel()
            raise


def prepare_all(
    targets: Iterable[ValidatedTarget], options: Mapping[str, str] | None = None
) -> dict[str, str]:
    """Find and start every validator of every target; name -> description.
    Raises ValidatorUnavailable."""
    found: dict[str, str] = {}
    seen: set[int] = set()
    for target in targets:
        for v in target.validators(dict(options or {})):
            if id(v) not in seen:
                seen.add(id(v))
                found[v.name] = v.prepare()
    return found


# --- planning -------------------------------------------------------------------------------


def _check_job(targets: Targets, job: ValidationJob) -> None:
    name = job.label or str(job.files)
    if job.target not in targets:
        known = ", ".join(targets.names())
        raise ValueError(f"{name}: unknown target {job.target!r} (one of {known})")
    problem = targets[job.target].job_problem(job.files, job.entries)
    if problem:
        raise ValueError(f"{name}: {problem}")


def _assign(
    targets: Targets, jobs: list[ValidationJob], options: dict[str, str]
) -> dict[Validator, list[int]]:
    """Each validator -> the jobs it checks, in order of first use."""
    plans: dict[Validator, list[int]] = {}
    per_target: dict[str, list[Validator]] = {}
    for index, job in enumerate(jobs):
        if job.target not in per_target:
            per_target[job.target] = targets[job.target].validators(options)
        for v in per_target[job.target]:
            plans.setdefault(v, []).append(index)
    return plans


def _read_inputs(jobs: list[ValidationJob], run: Run) -> dict[int, Work]:
    """Read every job's files once; an unreadable one becomes a failed 'input' check."""
    readable: dict[int, Work] = {}
    for index, job in enumerate(jobs):
        texts: dict[str, str] = {}
        failed: list[CheckResult] = []
        for key, path in job.files.items():
            try:
                texts[key] = read_regular(path, MAX_EMITTED_BYTES).decode("utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                reason = getattr(exc, "strerror", None) or exc
                failed.append(glslang.failure("input", Path(path), f"cannot read source: {reason}"))
        if failed:
            run.done(index, failed)
        else:
            readable[index] = Work(index, job, texts)
    return readable


# --- running --------------------------------------------------------------------------------


def _collect(run: Run, jobs: list[ValidationJob], progress: Progress | None) -> list[JobResult]:
    """Wait for every slot; progress(done, total) counts jobs whose checks have all finished."""
    pending = {index: 0 for index in range(len(jobs))}
    for slot in run.slots:
        for index in slot.jobs:
            pending[index] += 1
    jobs_done = sum(1 for count in pending.values() if count == 0)
    by_future = {id(slot.future): slot for slot in run.slots}

    def finished(slot: Slot) -> None:
        nonlocal jobs_done
        for index in slot.jobs:
            pending[index] -= 1
            if pending[index] == 0:
                jobs_done += 1
                if progress is not None:
                    progress(jobs_done, len(jobs))

    for future in as_completed([s.future for s in run.slots]):
        finished(by_future[id(future)])
    results = [JobResult(job, []) for job in jobs]
    for slot in run.slots:
        for job_index, check in slot.future.result():
            results[job_index].checks.append(check)
    return results


def usable_cpus() -> int:
    """The CPUs this process may run on (its affinity), or the machine's count off Linux."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1
