"""Validator plugins: the checks a target's files go through, with one contract.

A `Validator` is told, once per run, every job of the targets that list it (`plan`), and
submits work to the run: on the thread pool (processes), or on its own thread (Mesa's GL
context; naga's worker process). Every piece of work yields the same type, a list of
(job index, CheckResult), so the runner needs no knowledge of any validator.

Validators are shared instances: two targets that list the same one (GLSL ES 1.00 and 3.00 list
one glslang batch) get one plan over both targets' jobs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from .model import STAGES, CheckResult, ValidationJob

if TYPE_CHECKING:  # imported where used: the targets import this module, and a no-change
    # build (which validates nothing) should not pay for concurrent.futures and logging
    from concurrent.futures import Future, ThreadPoolExecutor

    from .glslang import GlslUnit

Checks = list[tuple[int, CheckResult]]  # what every piece of work yields

# What reports a finding (Finding.validator, a diagnostic's `tool`) -> who that is, for SARIF's
# rule descriptions: each validator lists the tools its findings name (`Validator.tools`).
GLSLANG = {"glslang": "glslangValidator, the Khronos reference compiler, on an emitted file"}
SPIRV_VAL = {
    "spirv-val": "spirv-val (SPIRV-Tools) on the SPIR-V compiled from an emitted HLSL file"
}
MESA = {"mesa": "Mesa's GLSL compiler and linker (moderngl) on an emitted GLSL ES file"}
NAGA = {"naga": "naga (in wgpu-native) on an emitted WGSL file"}


@dataclass(frozen=True)
class Work:
    """One job as a validator sees it: its index in the run, and its files' texts."""

    index: int
    job: ValidationJob
    texts: dict[str, str]  # file key ('module' | 'vertex' | 'fragment') -> text


@dataclass(frozen=True)
class Slot:
    jobs: frozenset[int]  # the jobs whose checks this slot yields
    future: Future[Checks]


@dataclass
class Run:
    """What validators submit work to during one `validate_jobs` call."""

    tmp: Path
    pool: ThreadPoolExecutor
    slots: list[Slot] = field(default_factory=list)

    def submit(self, jobs: Sequence[int], fn: Callable[..., Checks], *args: Any) -> None:
        """Run fn(*args) on the thread pool (for work that waits on processes)."""
        self.future(jobs, self.pool.submit(fn, *args))

    def submit_job(self, index: int, fn: Callable[..., list[CheckResult]], *args: Any) -> None:
        """Run fn(*args) on the thread pool; its checks belong to job `index`."""
        self.submit([index], lambda: [(index, c) for c in fn(*args)])

    def future(self, jobs: Sequence[int], future: Future[Checks]) -> None:
        self.slots.append(Slot(frozenset(jobs), future))

    def cancel(self) -> None:
        """Drop the work that has not started (on every validator's thread, not only the
        pool's): what is running finishes, the rest never runs."""
        for slot in self.slots:
            slot.future.cancel()
        self.pool.shutdown(wait=False, cancel_futures=True)

    def done(self, index: int, checks: list[CheckResult]) -> None:
        from concurrent.futures import Future

        future: Future[Checks] = Future()
        future.set_result([(index, c) for c in checks])
        self.future([index], future)


class Validator:
    """Base class of a validator plugin."""

    name: str = ""  # unique: check_toolchain() reports by it
    tools: ClassVar[dict[str, str]] = {}  # the tools its findings name -> their description

    def prepare(self) -> str:
        """Find and start what the validator needs; returns a description (name, version).
        Raises ValidatorUnavailable: a missing validator is an error, never a skip."""
        raise NotImplementedError

    def start(self) -> None:
        """Begin the set-up for a run. Default: prepare(). A validator whose set-up is slow
        may start it in the background and raise ValidatorUnavailable from its work."""
        self.prepare()

    def plan(self, work: list[Work], run: Run) -> None:
        raise NotImplementedError

    def identity(self) -> str:
        """What decides its verdicts besides the files (for the validation cache)."""
        return self.name

    def warm_up(self) -> Callable[[int | None], None] | None:
        """What `build` may start while it generates code, when the validators will run
        (worker processes, a device): a function of the build's --jobs, the same function for
        validators that share it (it is called once), or None."""
        return None

    def __repr__(self) -> str:
        return f"<validator {self.name}>"


class ProjectValidator:
    """A check of a target's project files (`Target.project_files`, in its project folder
    under the output folder), run by `build` and `validate` beside the file validators."""

    name: str = ""
    tools: ClassVar[dict[str, str]] = {}  # the tools its findings name -> their description

    def start(
        self, out_dir: Path, folder: Path, show: Callable[..., None], cache
    ) -> Callable[[], int]:
        """Begin the check of `folder` (it may run in a thread while the shaders are
        validated); the function returned waits for it, shows what it found through `show`
        (a diagnostic at a time) and returns the exit status. `cache`: a build's BuildCache
        (what passed before), or None. A check that cannot run says so, never silent."""
        raise NotImplementedError


def save_results(cache, show: Callable[..., None]) -> None:
    """Save a cache's validation results; one warning if that fails (they stand, and are
    checked again next time)."""
    from swaygen.console import shown_path
    from swaygen.diagnostics import Diagnostic

    try:
        cache.save_merged()
    except OSError as exc:
        show(
            Diagnostic(
                f"cannot write {shown_path(cache.path)}: {exc.strerror or exc}", severity="warning"
            )
        )


def warm_glslang(jobs: int | None) -> None:
    """Start glslang's and SPIRV-Tools' worker processes in the background (workers.py)."""
    from . import workers

    workers.start_early(jobs)


def warm_naga(jobs: int | None) -> None:
    """Start naga's worker, so that its device opens while swaygen generates code."""
    from . import naga

    naga.start_early()


# --- the shared validators ------------------------------------------------------------------


class GlslangGlsl(Validator):
    """glslang over GLSL ES, each file compiled alone: from its library in the workers, or one
    glslangValidator batch for the run (`submit_glsl`). No `-l` link of each pair: Mesa links every pair, and catches every interface
    mismatch that `glslang -l` does and more (tests/test_validate.py pins them)."""

    name = "glslang-glsl"
    tools = GLSLANG

    def warm_up(self):
        return warm_glslang

    def prepare(self) -> str:
        return glslang_description()

    def plan(self, work: list[Work], run: Run) -> None:
        from .glslang import GlslUnit

        units: list[GlslUnit] = []
        owners: list[int] = []
        for w in work:
            for stage in STAGES:
                units.append(GlslUnit(stage, w.texts[stage], Path(w.job.files[stage])))
                owners.append(w.index)
        submit_glsl(run, units, owners, run.tmp / "glsl")


def glslang_description() -> str:
    """What compiles GLSL ES (the validators' descriptions): the library, or the CLI."""
    from . import tools, workers

    tool = tools.find_tool(tools.GLSLANG)  # also where the libraries are not usable
    native = workers.native_tools()
    if native is not None:
        return f"glslang {native.glslang_version} from its library in {native.glslang_lib}"
    return f"glslangValidator {tool.version} ({tool.path})"


def submit_glsl(run: Run, units: list[GlslUnit], owners: list[int], directory: Path) -> None:
    """Compile GLSL units on their own (`glslang.compile_glsl`), unit i's check belonging to
    job owners[i]: one CLI batch, or as many pieces as there are library workers. Units of
    the same stage whose texts differ only in comments (`texts.blind`, glslang's "c") are
    compiled once, and the others get that check under their own file name; the checks come
    in the units' order (one slot waits for every piece)."""
    from . import glslang, texts, workers
    from .executor import all_of

    if not units:
        return
    firsts: dict[tuple[str, str], int] = {}
    first_of = [
        firsts.setdefault((u.stage, texts.blind(u.text, "c") if texts.ENABLED else str(i)), i)
        for i, u in enumerate(units)
    ]
    distinct = sorted(set(first_of))
    texts.RUNS["glslang units", "given"] += len(units)
    texts.RUNS["glslang units", "planned"] += len(distinct)
    native = workers.native_tools()
    pieces = 1 if native is None else min(native.limit, len(distinct))
    size = -(-len(distinct) // pieces)
    futures = []
    for first in range(0, len(distinct), size):
        part = [units[i] for i in distinct[first : first + size]]
        futures.append(run.pool.submit(glslang.compile_glsl, part, directory, first))

    def in_order(results: list[list[CheckResult]]) -> Checks:
        check = dict(zip(distinct, (c for part in results for c in part), strict=True))
        return [
            (owner, texts.renamed(check[f], {units[f].source: u.source}) if f != i else check[i])
            for i, (f, u, owner) in enumerate(zip(first_of, units, owners, strict=True))
        ]

    run.future(owners, all_of(futures, in_order))


class MesaGlsl(Validator):
    """Mesa's GLSL compiler and linker, in-process on its GL thread."""

    name = "mesa"
    tools = MESA

    def prepare(self) -> str:
        from . import mesa

        return mesa.ensure_context()

    def plan(self, work: list[Work], run: Run) -> None:
        from . import mesa

        for w in work:
            files = [Path(w.job.files[s]) for s in STAGES]
            future = mesa.submit_pair(*files, *(w.texts[s] for s in STAGES))
            run.future([w.index], _as_checks(future, w.index))


class NagaWgsl(Validator):
    """naga inside wgpu-native, in its worker process (one request for the whole run)."""

    name = "naga"
    tools = NAGA

    def warm_up(self):
        return warm_naga

    def start(self) -> None:
        from . import naga

        naga.worker().start()  # the device opens while the other validators run

    def prepare(self) -> str:
        from . import naga

        return naga.worker().ready()

    def plan(self, work: list[Work], run: Run) -> None:
        from . import naga

        modules = [(Path(w.job.files["module"]), w.texts["module"], w.job.entries) for w in work]
        indices = [w.index for w in work]
        future = naga.worker().submit(modules)
        run.future(indices, _zip_checks(future, indices))


@dataclass(frozen=True)
class HlslProgram:
    """One HLSL program (its vertex and fragment entry points), and how to report on it."""

    text: str
    entries: dict[str, str]  # stage -> entry point
    workdir: Path  # private folder: glslang writes <stage>.spv into it
    report_as: Path  # the file findings name (for unity: the .shader)
    files: dict[str, Path]  # message source name -> file (unity: the #line tags)
    include_dirs: tuple[Path, ...]
    label: str  # prefix for spirv-val messages, which have no source position


class GlslangHlsl(Validator):
    """glslang's HLSL front end to SPIR-V (both stages in one program), then spirv-val: from
    their libraries in worker processes (`workers.py`), or the CLIs where the environment
    names them or the program has an `#include`."""

    name = "glslang-hlsl"
    tools = {**GLSLANG, **SPIRV_VAL}

    def warm_up(self):
        return warm_glslang

    def prepare(self) -> str:
        from . import tools, workers

        glslang = tools.find_tool(tools.GLSLANG)  # for programs with #include, and overrides
        native = workers.native_tools()
        if native is not None:
            return native.description + f"; glslangValidator {glslang.version} for #include"
        spirv_val = tools.find_tool(tools.SPIRV_VAL)
        return f"glslangValidator {glslang.version}, spirv-val {spirv_val.version}"

    def plan(self, work: list[Work], run: Run) -> None:
        for w in work:
            source = Path(w.job.files["module"])
            entries = {s: w.job.entries[s] for s in STAGES if w.job.entries.get(s)}
            workdir = run.tmp / f"hlsl{w.index}"
            program = HlslProgram(
                w.texts["module"], entries, workdir, source, {}, (source.parent,), ""
            )
            run.submit_job(w.index, compile_hlsl_program, program)


def compile_hlsl_program(program: HlslProgram) -> list[CheckResult]:
    """glslang to SPIR-V (all stages in one process), then spirv-val on each stage's module
    (only when the compile succeeded).

    glslang runs SPIRV-Tools' HLSL legalization passes (inlining, scalar replacement, dead
    code and CFG clean-up) on every HLSL compile unless told `-Od`: ~90 % of the compile
    (23 of 25 ms for a shipped program). They exist to turn HLSL that is not yet valid Vulkan
    SPIR-V (resources in locals, structs or arguments) into valid SPIR-V, and do not make valid
    SPIR-V invalid. So the program is first compiled without them; only when that fails (the
    compile, or spirv-val on a stage) is it compiled again with them, as glslangValidator does
    by default, and that run is the verdict. The front end's diagnostics are the same either
    way (a front-end failure goes straight to the per-entry compiles); a program that passes
    costs only the quick compile."""
    quick = _hlsl_program_checks(program, legalize=False)
    if quick is not None and all(check.ok for check in quick) and not _needs_legalizing(quick):
        return quick
    legalized = None if quick is None else _hlsl_program_checks(program, legalize=True)
    if legalized is None:
        # The front end failed. A failed multi-stage run can lose its messages (glslang even
        # crashes on some broken inputs): compile each entry on its own for exact diagnostics.
        return _hlsl_per_entry(program)
    return legalized


def _needs_legalizing(checks: list[CheckResult]) -> bool:
    """glslangValidator -Od warns when the HLSL needs legalizing (an opaque type stored or
    passed); the libraries' C API does not pass the warning on, and spirv-val then decides."""
    return any(LEGALIZE_WARNING in f.message for check in checks for f in check.findings)


LEGALIZE_WARNING = "need to transform to legalize"


def _hlsl_program_checks(program: HlslProgram, legalize: bool) -> list[CheckResult] | None:
    """The compile's check and each stage's spirv-val check; None if the compile failed."""
    from . import glslang, spirv

    glslang_tool, spirv_tool = _hlsl_tools(program.text)
    workdir = program.workdir / ("legalized" if legalize else "quick")
    compiled, outputs = glslang.compile_hlsl_program(
        glslang_tool,
        program.text,
        program.entries,
        workdir,
        report_as=program.report_as,
        files=program.files,
        include_dirs=program.include_dirs,
        legalize=legalize,
    )
    if not compiled.ok:
        return None
    return [compiled] + [
        spirv.validate_spirv(
            spirv_tool, outputs[stage], program.report_as, f"entry '{entry}'{program.label}"
        )
        for stage, entry in program.entries.items()
    ]


def _hlsl_per_entry(program: HlslProgram) -> list[CheckResult]:
    from . import glslang, spirv, tools

    glslang_tool, spirv_tool = _hlsl_tools(program.text)
    source = program.workdir / "source.hlsl"
    if isinstance(glslang_tool, tools.Tool):
        program.workdir.mkdir(parents=True, exist_ok=True)
        source.write_text(program.text, "utf-8")
    results: list[CheckResult] = []
    for stage, entry in program.entries.items():
        spv = program.workdir / f"entry-{stage}.spv"
        compiled = glslang.compile_hlsl(
            glslang_tool,
            source,
            entry,
            stage,
            spv,
            report_as=program.report_as,
            files=program.files,
            include_dirs=program.include_dirs,
            text=program.text,
        )
        results.append(compiled)
        if compiled.ok:
            label = f"entry '{entry}'{program.label}"
            results.append(spirv.validate_spirv(spirv_tool, spv, program.report_as, label))
    return results


def _hlsl_tools(text: str) -> tuple[Any, Any]:
    """(glslang, spirv-val): the libraries' workers, or the CLIs (see GlslangHlsl)."""
    from . import tools, workers

    native = workers.native_tools()
    if native is not None and not workers.has_include(text):
        return native, native
    return tools.find_tool(tools.GLSLANG), tools.find_tool(tools.SPIRV_VAL)


def _zip_checks(future: Future[list[CheckResult]], indices: list[int]) -> Future[Checks]:
    """A future of one check per job, as a future of the common result type."""
    return _derived(future, lambda checks: list(zip(indices, checks, strict=True)))


def _as_checks(future: Future[CheckResult], index: int) -> Future[Checks]:
    """A future of one check, as a future of the common result type."""
    return _derived(future, lambda check: [(index, check)])


def _derived(future: Future[Any], convert: Callable[[Any], Checks]) -> Future[Checks]:
    """A future of convert(future's result); cancelling it (Run.cancel) cancels `future`,
    if that has not started."""
    from concurrent.futures import Future

    out: Future[Checks] = Future()

    def copy(done: Future[Any]) -> None:
        if done.cancelled():
            out.cancel()
            return
        if not out.set_running_or_notify_cancel():  # cancelled: nobody waits for it
            return
        exc = done.exception()
        if exc is not None:
            out.set_exception(exc)
        else:
            out.set_result(convert(done.result()))

    future.add_done_callback(copy)
    out.add_done_callback(lambda f: f.cancelled() and future.cancel())
    return out


GLSLANG_GLSL = GlslangGlsl()
MESA = MesaGlsl()
NAGA = NagaWgsl()
GLSLANG_HLSL = GlslangHlsl()
