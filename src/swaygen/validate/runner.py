"""validate_jobs: plan every check of every job, run them in parallel, gather the results.

- GLSL ES: all files of all jobs in one glslangValidator batch; one `-l` link per pair; Mesa
  compile+link per pair on its GL thread.
- HLSL and Unity: one glslang process per entry point (with -V, several files would be linked
  together), then spirv-val; these run in a thread pool of jobs_n workers.
- WGSL: naga in-process, in the calling thread while the processes run.
Checks appear in each JobResult in a fixed order, whatever order they finish in.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

from . import glslang, mesa, naga, spirv, tools, unity
from .model import (
    GLSL_TARGETS,
    STAGES,
    TARGETS,
    CheckResult,
    Finding,
    JobResult,
    ValidationJob,
)

Progress = Callable[[int, int], None]
_WGSL_STAGES = (*STAGES, "compute")


@dataclass
class _Toolset:
    glslang: tools.Tool | None = None
    spirv_val: tools.Tool | None = None


@dataclass(frozen=True)
class _Slot:
    """One unit of work. Its value is a check or a list of checks of job `owner`, or, when
    owner is None (the GLSL batch), a list of (job index, check) for the jobs in `jobs`."""

    owner: int | None
    jobs: frozenset[int]
    future: Future[Any]


@dataclass
class _Plan:
    """Work for one validate_jobs call; `slots` keeps submission order for the results."""

    tmp: Path
    pool: ThreadPoolExecutor
    toolset: _Toolset
    slots: list[_Slot] = field(default_factory=list)
    inline: list[tuple[Future[Any], Callable[[], Any]]] = field(default_factory=list)

    def add(self, owner: int | None, future: Future[Any], jobs: Sequence[int] = ()) -> None:
        self.slots.append(_Slot(owner, frozenset(jobs if owner is None else [owner]), future))

    def submit(self, owner: int, fn: Callable[..., Any], *args: Any) -> None:
        self.add(owner, self.pool.submit(fn, *args))

    def later(self, owner: int, fn: Callable[[], Any]) -> None:
        """Run fn in the calling thread once all process work is submitted."""
        future: Future[Any] = Future()
        self.add(owner, future)
        self.inline.append((future, fn))

    def done(self, owner: int, value: Any) -> None:
        future: Future[Any] = Future()
        future.set_result(value)
        self.add(owner, future)


def validate_jobs(
    jobs: Sequence[ValidationJob],
    jobs_n: int | None = None,
    progress: Progress | None = None,
) -> list[JobResult]:
    """Validate every job with the real compilers; results are in the order of `jobs`.

    jobs_n: worker threads for the validator processes (default: usable CPU count).
    progress(done, total): called in the calling thread each time a job's checks have all
    finished (done jobs out of len(jobs)).
    Raises ValidatorUnavailable (before running anything) if a needed validator is missing,
    ValueError for a malformed job.
    """
    jobs = list(jobs)
    for job in jobs:
        _check_job(job)
    if not jobs:
        return []
    toolset = _prepare({job.target for job in jobs})
    workers = max(1, jobs_n or _cpu_count())
    with (
        tempfile.TemporaryDirectory(prefix="swaygen-validate-") as tmp,
        ThreadPoolExecutor(workers, thread_name_prefix="swaygen-validate") as pool,
    ):
        plan = _Plan(Path(tmp), pool, toolset)
        _plan_glsl(plan, jobs)
        for index, job in enumerate(jobs):
            _plan_job(plan, index, job)
        return _collect(plan, jobs, progress)


def check_toolchain() -> dict[str, str]:
    """Find and start every validator; name -> version/path. Raises ValidatorUnavailable."""
    glslang_tool = tools.find_tool(tools.GLSLANG)
    spirv_tool = tools.find_tool(tools.SPIRV_VAL)
    return {
        "glslangValidator": f"{glslang_tool.version} ({glslang_tool.path})",
        "spirv-val": f"{spirv_tool.version} ({spirv_tool.path})",
        "mesa": mesa.ensure_context(),
        "naga": naga.ensure_device(),
    }


# --- planning -------------------------------------------------------------------------------


def _check_job(job: ValidationJob) -> None:
    name = job.label or str(job.files)
    if job.target not in TARGETS:
        raise ValueError(f"{name}: unknown target {job.target!r} (one of {', '.join(TARGETS)})")
    wanted = set(STAGES) if job.target in GLSL_TARGETS else {"module"}
    if set(job.files) != wanted:
        raise ValueError(f"{name}: {job.target} needs files {sorted(wanted)}, got {job.files}")
    if job.target == "hlsl" and (not job.entries or not set(job.entries) <= set(STAGES)):
        raise ValueError(f"{name}: hlsl needs entries for {list(STAGES)}, got {job.entries}")
    if job.target == "wgsl" and not set(job.entries) <= set(_WGSL_STAGES):
        raise ValueError(f"{name}: wgsl entries must be among {_WGSL_STAGES}, got {job.entries}")


def _prepare(targets: set[str]) -> _Toolset:
    """Find what the targets need, before any work starts (fail fast, never skip)."""
    toolset = _Toolset()
    if targets - {"wgsl"}:
        toolset.glslang = tools.find_tool(tools.GLSLANG)
    if targets & {"hlsl", "unity"}:
        toolset.spirv_val = tools.find_tool(tools.SPIRV_VAL)
    if targets & set(GLSL_TARGETS):
        mesa.ensure_context()
    if "wgsl" in targets:
        naga.ensure_device()
    return toolset


def _plan_glsl(plan: _Plan, jobs: list[ValidationJob]) -> None:
    """One batch over every readable GLSL file; per pair a link and a Mesa program."""
    glsl_dir = plan.tmp / "glsl"
    glsl_dir.mkdir()
    staged_all: list[tuple[str, Path]] = []
    owners: list[int] = []
    pairs: list[tuple[int, list[tuple[str, Path]], list[str]]] = []
    for index, job in enumerate(jobs):
        if job.target not in GLSL_TARGETS:
            continue
        paths = [Path(job.files[stage]) for stage in STAGES]
        texts = _read_all(plan, index, paths)
        if texts is None:
            continue
        names = glslang.stage_glsl(list(zip(paths, STAGES, strict=True)), glsl_dir, len(staged_all))
        staged = list(zip(names, paths, strict=True))
        staged_all += staged
        owners += [index] * len(staged)
        pairs.append((index, staged, texts))
    if not staged_all:
        return
    tool = plan.toolset.glslang
    assert tool is not None
    plan.add(None, plan.pool.submit(_batch, tool, glsl_dir, staged_all, owners), owners)
    for index, (vertex, fragment), (vertex_text, fragment_text) in pairs:
        plan.submit(index, glslang.link_glsl_pair, tool, glsl_dir, vertex, fragment)
        plan.add(index, mesa.submit_pair(vertex[1], fragment[1], vertex_text, fragment_text))


def _batch(
    tool: tools.Tool, directory: Path, staged: list[tuple[str, Path]], owners: list[int]
) -> list[tuple[int, CheckResult]]:
    checks = glslang.compile_glsl_batch(tool, directory, staged)
    return list(zip(owners, checks, strict=True))


def _plan_job(plan: _Plan, index: int, job: ValidationJob) -> None:
    if job.target == "hlsl":
        _plan_hlsl(plan, index, job)
    elif job.target == "unity":
        _plan_unity(plan, index, job)
    elif job.target == "wgsl":
        _plan_wgsl(plan, index, job)


@dataclass(frozen=True)
class _HlslUnit:
    """One HLSL program (its vertex and fragment entry points), and how to report on it."""

    text: str
    entries: dict[str, str]  # stage -> entry point
    workdir: Path  # private folder: glslang writes <stage>.spv into it
    report_as: Path  # the file findings name (for unity: the .shader)
    files: dict[str, Path]  # message source name -> file (unity: the #line tags)
    include_dirs: tuple[Path, ...]
    label: str  # prefix for spirv-val messages, which have no source position


def _plan_hlsl(plan: _Plan, index: int, job: ValidationJob) -> None:
    source = Path(job.files["module"])
    texts = _read_all(plan, index, [source])
    if texts is None:
        return
    entries = {stage: job.entries[stage] for stage in STAGES if job.entries.get(stage)}
    workdir = plan.tmp / f"hlsl{index}"
    unit = _HlslUnit(texts[0], entries, workdir, source, {}, (source.parent,), "")
    plan.submit(index, _hlsl_task, plan.toolset, unit)


def _plan_unity(plan: _Plan, index: int, job: ValidationJob) -> None:
    shader = Path(job.files["module"])
    texts = _read_all(plan, index, [shader])
    if texts is None:
        return
    found = unity.extract_blocks(texts[0])
    problems = list(found.problems)
    for number, block in enumerate(found.programs):
        entries = unity.entries_of(block, found.includes)
        where = f"CGPROGRAM at line {block.first_line}"
        for stage in STAGES:
            if stage not in entries:
                problems.append((block.first_line, f"{where} has no '#pragma {stage} NAME'"))
        text = unity.build_source(block, found.includes, _stub_text())
        names = {unity.SHADER_TAG: shader, unity.STUB_TAG: unity.STUB_PATH}
        workdir = plan.tmp / f"unity{index}-{number}"
        unit = _HlslUnit(text, entries, workdir, shader, names, (shader.parent,), f" ({where})")
        plan.submit(index, _hlsl_task, plan.toolset, unit)
    if problems:
        findings = [Finding("shaderlab", shader, ln, None, "error", msg) for ln, msg in problems]
        plan.done(index, CheckResult("shaderlab", shader, False, findings, 0.0))


def _plan_wgsl(plan: _Plan, index: int, job: ValidationJob) -> None:
    module = Path(job.files["module"])
    texts = _read_all(plan, index, [module])
    if texts is not None:
        text = texts[0]
        plan.later(index, lambda: naga.validate_wgsl(module, text, job.entries))


def _read_all(plan: _Plan, index: int, paths: list[Path]) -> list[str] | None:
    """Read the sources; a missing/unreadable one becomes a failed 'input' check instead."""
    texts: list[str] = []
    for path in paths:
        try:
            texts.append(path.read_text("utf-8"))
        except (OSError, UnicodeDecodeError) as exc:
            plan.done(index, glslang.failure("input", path, f"cannot read source: {exc}"))
    return texts if len(texts) == len(paths) else None


@cache
def _stub_text() -> str:
    return unity.STUB_PATH.read_text("utf-8")


# --- running --------------------------------------------------------------------------------


def _hlsl_task(toolset: _Toolset, unit: _HlslUnit) -> list[CheckResult]:
    """glslang to SPIR-V (all stages in one process), then spirv-val on each stage's module
    (only when the compile succeeded)."""
    assert toolset.glslang is not None and toolset.spirv_val is not None
    compiled, outputs = glslang.compile_hlsl_program(
        toolset.glslang,
        unit.text,
        unit.entries,
        unit.workdir,
        report_as=unit.report_as,
        files=unit.files,
        include_dirs=unit.include_dirs,
    )
    if not compiled.ok:
        # A failed multi-stage run can lose its messages (glslang even crashes on some broken
        # inputs): compile each entry on its own, as before, for exact diagnostics.
        return _hlsl_per_entry(toolset, unit)
    return [compiled] + [
        spirv.validate_spirv(
            toolset.spirv_val, outputs[stage], unit.report_as, f"entry '{entry}'{unit.label}"
        )
        for stage, entry in unit.entries.items()
    ]


def _hlsl_per_entry(toolset: _Toolset, unit: _HlslUnit) -> list[CheckResult]:
    assert toolset.glslang is not None and toolset.spirv_val is not None
    source = unit.workdir / "source.hlsl"
    source.write_text(unit.text, "utf-8")
    results: list[CheckResult] = []
    for stage, entry in unit.entries.items():
        spv = unit.workdir / f"entry-{stage}.spv"
        compiled = glslang.compile_hlsl(
            toolset.glslang,
            source,
            entry,
            stage,
            spv,
            report_as=unit.report_as,
            files=unit.files,
            include_dirs=unit.include_dirs,
        )
        results.append(compiled)
        if compiled.ok:
            label = f"entry '{entry}'{unit.label}"
            results.append(spirv.validate_spirv(toolset.spirv_val, spv, unit.report_as, label))
    return results


def _collect(plan: _Plan, jobs: list[ValidationJob], progress: Progress | None) -> list[JobResult]:
    """Wait for every slot; progress(done, total) counts jobs whose checks have all finished."""
    pending = {index: 0 for index in range(len(jobs))}
    for slot in plan.slots:
        for index in slot.jobs:
            pending[index] += 1
    jobs_done = sum(1 for count in pending.values() if count == 0)
    by_future = {id(slot.future): slot for slot in plan.slots}

    def finished(slot: _Slot) -> None:
        nonlocal jobs_done
        for index in slot.jobs:
            pending[index] -= 1
            if pending[index] == 0:
                jobs_done += 1
                if progress is not None:
                    progress(jobs_done, len(jobs))

    for future, fn in plan.inline:
        future.set_result(fn())
        finished(by_future[id(future)])
    inline = {id(future) for future, _ in plan.inline}
    for future in as_completed([s.future for s in plan.slots if id(s.future) not in inline]):
        finished(by_future[id(future)])
    results = [JobResult(job, []) for job in jobs]
    for slot in plan.slots:
        for job_index, check in _owned(slot.owner, slot.future.result()):
            results[job_index].checks.append(check)
    return results


def _owned(owner: int | None, value: Any) -> list[tuple[int, CheckResult]]:
    """Normalise a slot's value: a check, a list of checks, or (job, check) pairs (owner None)."""
    if owner is None:
        return list(value)
    if isinstance(value, CheckResult):
        return [(owner, value)]
    return [(owner, check) for check in value]


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1
