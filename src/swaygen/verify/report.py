"""`swaygen verify` on the command line: compile the sources, run swaygen.verify.engine with a
progress bar, print a row per target and variant, and return the exit status."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from rich.console import Console
from rich.progress import Progress
from rich.table import Table
from rich.text import Text

from swaygen.diagnostics import Diagnostic, SwayError
from swaygen.exit_codes import EXIT_BAD_INPUT, EXIT_INVALID, EXIT_OK


def run_verify(
    out: Console,
    err: Console,
    sources: list[Path] | None,
    targets: list[str] | None,
    variant_filter: str | None,
    include: list[Path],
    cases: int,
    vertex_count: int,
    seed: int,
    report_error: Callable[[SwayError], None],
    mesh_path: Path | None = None,
) -> int:
    from swaygen.compiler import compile_program
    from swaygen.front.loader import load_program
    from swaygen.front.roots import project_roots
    from swaygen.project.sources import discover_sources
    from swaygen.targets import normalize_targets
    from swaygen.validate.model import ValidatorUnavailable
    from swaygen.variant_filter import no_match
    from swaygen.verify.engine import runner, split_runnable, verify_effect

    t0 = time.perf_counter()
    mesh = None
    if mesh_path is not None:
        from swaygen.paint.gltf import GltfError
        from swaygen.paint.vertices import read_mesh

        try:
            mesh = read_mesh(mesh_path)
        except GltfError as exc:
            report_error(SwayError([Diagnostic(str(exc))]))
            return EXIT_BAD_INPUT
        if not mesh.has_color:
            err.print(
                f"note: {mesh_path.name} has no COLOR_0: every colour channel reads 0 "
                "(`swaygen paint` writes them)",
                markup=False,
            )
    chosen = normalize_targets(targets)  # SwayError on an unknown target: exit 2
    run, not_run = split_runnable(chosen)
    for target, why in not_run.items():
        err.print(f"note: {target} is not run by verify: {why}", markup=False)
    paths = discover_sources(sources)
    roots = project_roots(paths, include)
    effects, status = [], EXIT_OK
    for path in paths:
        try:
            program = load_program(path, roots=roots)
            effects += compile_program(program, run, variant_filter)
        except SwayError as exc:
            report_error(exc)
            status = EXIT_BAD_INPUT
    total = sum(len([t for t in run if t in cv.files]) for ce in effects for cv in ce.variants)
    if status == EXIT_OK and variant_filter and not any(ce.variants for ce in effects):
        report_error(SwayError([no_match(variant_filter, [ce.effect for ce in effects])]))
        return EXIT_BAD_INPUT
    if status == EXIT_OK and not total:
        report_error(SwayError([Diagnostic("nothing to verify: no variant to run")]))
        return EXIT_BAD_INPUT
    for target in run:
        note = runner(target).note
        if note is not None:
            err.print(f"note: {note()}", markup=False)
    problem = _gpu_problem(run)
    if problem:
        err.print(f"error: cannot open the software GPU: {problem}", style="bold red", markup=False)
        return EXIT_INVALID
    rows = []
    try:
        with Progress(console=err, transient=True, disable=not err.is_terminal) as progress:
            task = progress.add_task("verifying", total=total)

            def step(what: str) -> None:
                progress.update(task, advance=1, description=what)

            for ce in effects:
                rows += verify_effect(ce, run, cases, vertex_count, seed, step, mesh)
    except ValidatorUnavailable as exc:
        err.print(f"error: validator unavailable: {exc}", style="bold red", markup=False)
        return EXIT_INVALID
    failed = [r for r in rows if not r.ok]
    each = (
        f"{len(mesh.position)} vertices of {mesh_path.name}" if mesh else f"{vertex_count} vertices"
    )
    table = Table(
        title=f"verify: {len(rows)} target x variant rows, {len(failed)} failed, "
        f"{cases} case(s) x {each} each ({time.perf_counter() - t0:.1f} s)"
    )
    for column in ("variant", "target", "max abs", "max rel", "err/bound", "unbounded", "result"):
        right = column.startswith(("max", "err", "unb"))
        table.add_column(column, justify="right" if right else "left")
    table.add_column("worst vertex", overflow="fold")
    for r in rows:
        table.add_row(
            r.variant,
            r.target,
            f"{r.max_abs:.2e}",
            f"{r.max_rel:.2e}",
            f"{r.ratio:.3f}",
            str(r.unbounded),
            Text("not run", style="yellow")
            if r.skipped
            else Text("ok", style="green")
            if r.ok
            else Text("FAIL", style="bold red"),
            Text(r.skipped or r.worst),
        )
    out.print(table)
    for r in failed:
        err.print(
            f"error: {r.variant} {r.target}: the GPU is {r.ratio:.3g} times the error bound "
            f"away from the IR ({r.worst})",
            style="bold red",
            markup=False,
        )
    if mesh is not None:
        failed += _mesh_checks(out, err, effects, mesh, mesh_path, cases, seed)
    return max(status, EXIT_INVALID if failed else EXIT_OK)


def _mesh_checks(out, err, effects, mesh, mesh_path: Path, cases: int, seed: int) -> list:
    """The IR on the mesh's own vertices (swaygen.verify.mesh): a row per variant; returns
    the failed ones."""
    from swaygen.verify.mesh import STILL, STRETCH, check_mesh

    rows = [r for ce in effects for r in check_mesh(ce, mesh, cases, seed)]
    failed = [r for r in rows if not r.ok]
    table = Table(title=f"verify --mesh {mesh_path.name}: {len(rows)} variant rows, "
                  f"{len(failed)} failed (the IR, float64)")  # fmt: skip
    columns = ("variant", "vertices", "not finite", "looseness 0", "moved there (m)", "stretch")
    for column in (*columns, "result"):
        table.add_column(column, justify="left" if column in ("variant", "result") else "right")
    for r in rows:
        table.add_row(
            r.variant,
            str(r.vertices),
            str(r.not_finite),
            f"{r.still} ({', '.join(r.loose_channels) or 'no looseness channel'})",
            f"{r.moved:.2e}",
            f"{100 * r.stretch:+.2f} %" if r.keeps_length and r.stretch > -1 else "-",
            Text("ok", style="green") if r.ok else Text("FAIL", style="bold red"),
        )
    out.print(table)
    for r in failed:
        why = []
        if r.not_finite:
            why.append(f"{r.not_finite} vertices displaced to NaN or infinity")
        if r.moved > STILL:
            why.append(f"vertices painted with looseness 0 move up to {r.moved:.3g} m")
        if r.keeps_length and r.stretch > STRETCH:
            why.append(
                f"vertices end up {100 * r.stretch:.1f} % further from their root than their "
                f"height (bend_blade keeps a blade's length within {100 * STRETCH:.0f} %: is "
                "its `xi` painted in proportion to the height, and `len` the blade's?)"
            )
        err.print(f"error: {r.variant} on {mesh_path.name}: {'; '.join(why)}",
                  style="bold red", markup=False)  # fmt: skip
    return failed


def _gpu_problem(targets: list[str]) -> str | None:
    """Why Mesa (moderngl over EGL) or wgpu cannot be opened, or None."""
    from swaygen.execute.gpu import gl_context, wgpu_device

    try:
        from swaygen.verify.engine import runner

        devices = {runner(t).device for t in targets}
        if "gl" in devices:
            gl_context()
        if "wgpu" in devices:
            wgpu_device()
    except Exception as exc:  # each library has its own errors; the message is what matters
        return f"{type(exc).__name__}: {exc}"
    return None
