"""The check of Unity's project files (the C# driver and ShaderGUI in swaygen-unity/): mcs
compiles them against swaygen's stub UnityEngine/UnityEditor (csharp.py)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from swaygen.console import out, shown_path
from swaygen.diagnostics import Diagnostic
from swaygen.exit_codes import EXIT_INVALID, EXIT_OK
from swaygen.targets.unity import csharp
from swaygen.validate.plugin import ProjectValidator, save_results


class UnityScripts(ProjectValidator):
    """mcs over the generated C#; without mcs, one note says that this check did not run.
    With a build's cache, files that compiled before with the same mcs and stubs are not
    compiled again (mcs costs ~0.5 s: a no-change build would spend most of its time)."""

    name = "mcs"
    tools = {"mcs": "the Mono C# compiler on the emitted Unity scripts (against stub Unity APIs)"}

    def start(
        self, out_dir: Path, folder: Path, show: Callable[..., None], cache
    ) -> Callable[[], int]:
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
                save_results(cache, show)
            return EXIT_INVALID if errors else EXIT_OK

        return finish


SCRIPTS = UnityScripts()
