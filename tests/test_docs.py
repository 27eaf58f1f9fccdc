"""Every fenced code block in the docs is run or checked, so the docs cannot drift.

The documents are README.md, CONTRIBUTING.md, bench/README.md and docs/*.md. A block is handled
by its language (`sh` runs in a scratch folder holding a copy of spec/, `sway` compiles,
`python` runs, `json` / `yaml` parse, `js` goes through `node --check`, `cmake` configures and
builds a real project, `ninja` / `make` run, `csharp` compiles with mcs against the generated
Unity driver, `gdscript` goes through gdtoolkit's gdparse and gdlint), or by a marker on the
line before it, `<!-- doc: KIND[: why] -->`:

- `file PATH`: write the block to PATH in the scratch folder (and check it by its language);
- `output`: what the `sh` block before it prints (each shown line, in order, contiguous);
- `parse`: parse each `swaygen` command line with the CLI, without running it;
- `synopsis`: every command of a usage summary exists and has each option it shows;
- `scripts`: every `python SCRIPT` line names a script that exists and takes the options shown;
- `tree`: every path in the first column of a code-layout tree exists;
- `layout VARIANT`: an abridged `layout.wgsl` that must match the built manifest's;
- `after-setup`: a setup one-liner; the commands after the venv and pip steps run;
- `in-repo`: a read-only `sh` block run in the repository itself;
- `godot DIR`: a GDScript block run in the real Godot 4.6 (web export) as the main scene's
  script of the Godot project in DIR (its files, with project.godot as the enabled swaygen
  plugin leaves it); it must quit with 0 and no script or shader error, and what it prints is
  the output an `output` block after it shows;
- `shown`: shown, not run (counted, and the tally printed).

CONTRIBUTING.md, "Writing docs", says the same for authors.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from importlib.metadata import entry_points
from pathlib import Path

import click
import pytest
import yaml
from needs import unavailable

from swaygen.front.stdlib_reference import markdown_tables

ROOT = Path(__file__).resolve().parent.parent
DOCS = [
    ROOT / "README.md",
    ROOT / "CONTRIBUTING.md",
    ROOT / "bench" / "README.md",
    *sorted((ROOT / "docs").glob("*.md")),
]
BIN = Path(sys.executable).parent  # this environment's swaygen, cmake, ninja
ENV = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}", "NO_COLOR": "1"}

_FENCE = re.compile(r"^(\s*)```(\S*)\s*$")
_MARKER = re.compile(r"^\s*<!-- doc: ([a-z-]+)(?::? (.*?))? -->\s*$")
# What each kind of block is: "run" (executed), "checked" (parsed or compared, not executed).
RUN = {
    "sh", "sway", "python", "cmake", "ninja", "make", "csharp", "after-setup", "in-repo", "godot",
}  # fmt: skip
CHECKED = {
    "json", "yaml", "js", "output", "parse", "synopsis", "scripts", "tree", "layout", "gdscript",
}  # fmt: skip


@dataclass
class Block:
    doc: Path
    line: int  # of the opening fence, 1-based
    lang: str
    text: str
    marker: str | None
    arg: str

    @property
    def kind(self) -> str:
        if self.marker in (None, "file"):
            return self.lang
        return self.marker

    def where(self) -> str:
        return f"{self.doc.relative_to(ROOT)}:{self.line}"


def blocks(doc: Path) -> list[Block]:
    lines = doc.read_text("utf-8").split("\n")
    out, i = [], 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, lang = m.group(1), m.group(2)
        prev = next((lines[k] for k in range(i - 1, -1, -1) if lines[k].strip()), "")
        mark = _MARKER.match(prev)
        j = i + 1
        while not re.match(rf"^{indent}```\s*$", lines[j]):
            j += 1
        body = [ln[len(indent) :] if ln.startswith(indent) else ln for ln in lines[i + 1 : j]]
        out.append(
            Block(
                doc,
                i + 1,
                lang,
                "\n".join(body) + "\n",
                mark.group(1) if mark else None,
                (mark.group(2) or "") if mark else "",
            )
        )
        i = j + 1
    return out


ALL = [b for doc in DOCS for b in blocks(doc)]


def _cli() -> click.Group:
    (ep,) = entry_points(group="console_scripts", name="swaygen")
    return ep.load()


def test_every_block_is_run_or_checked_or_marked_shown():
    unknown = [b.where() for b in ALL if b.kind not in RUN | CHECKED | {"shown"}]
    assert not unknown, f"blocks with no handler (give them a language or a marker): {unknown}"
    assert all(b.arg for b in ALL if b.kind == "shown"), "say why a block is only shown"


def test_the_tally_of_run_checked_and_shown_blocks(capsys):
    run = sum(1 for b in ALL if b.kind in RUN)
    checked = sum(1 for b in ALL if b.kind in CHECKED)
    shown = [b for b in ALL if b.kind == "shown"]
    with capsys.disabled():
        print(
            f"\ndocs: {len(ALL)} blocks in {len(DOCS)} documents: {run} run, {checked} checked, "
            f"{len(shown)} shown ({', '.join(b.where() for b in shown)})"
        )
    assert run >= 10 and checked >= 10  # the extraction found the blocks
    assert len(shown) <= 6, "a shown block is a block nothing keeps true: run or check it"


# ---- generated tables, links, size ----


def test_the_standard_library_tables_are_generated_from_std_sway():
    text = (ROOT / "docs" / "language.md").read_text("utf-8")
    begin, end = "<!-- std:begin -->\n", "<!-- std:end -->"
    shown = text[text.index(begin) + len(begin) : text.index(end)]
    assert shown == markdown_tables(), (
        "regenerate it with `python -m swaygen.front.stdlib_reference`"
    )


def test_the_standard_library_table_has_every_term_and_layout():
    from swaygen.front.parser import parse
    from swaygen.resources import library_path

    path = library_path("std")
    module = parse(path.read_text("utf-8"), "<std>")
    table = markdown_tables()
    for t in module.terms:
        row = next(ln for ln in table.splitlines() if ln.startswith(f"| `{t.name}("))
        assert row.split("|")[2].strip(), f"{t.name} has no comment above it in std.sway"
    for layout in module.layouts:
        assert f"| `{layout.name}` |" in table


def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def _anchors(doc: Path) -> set[str]:
    text = re.sub(r"```.*?```", "", doc.read_text("utf-8"), flags=re.S)
    return {_slug(m.group(1)) for m in re.finditer(r"^#+ (.+)$", text, re.M)}


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_and_anchor_resolves(doc):
    text = re.sub(r"```.*?```", "", doc.read_text("utf-8"), flags=re.S)
    bad = []
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"^[a-z]+:", target):
            continue  # a URL
        path, _, anchor = target.partition("#")
        dest = (doc.parent / path).resolve() if path else doc
        if not dest.exists():
            bad.append(target)
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            bad.append(target)
    assert not bad, f"{doc.name}: broken links {bad}"


def test_the_readme_is_short_and_links_every_page():
    readme = (ROOT / "README.md").read_text("utf-8")
    assert len(readme.split("\n")) < 200
    for page in (ROOT / "docs").glob("*.md"):
        assert f"(docs/{page.name})" in readme, f"the README does not link docs/{page.name}"
    for page in ("CONTRIBUTING.md", "bench/README.md"):
        assert f"({page})" in readme
    top = readme[: readme.index("## Quick start")]
    assert re.search(r"!\[[^\]]*\]\(docs/previews/\w+\.gif\)", top), "a moving picture on top"


# ---- running the blocks ----


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    """One build of the shipped specs (no validation), for the blocks that read its files."""
    root = tmp_path_factory.mktemp("built")
    shutil.copytree(ROOT / "spec", root / "spec")
    _sh("swaygen build --no-validate", root)
    return root / "out"


def _sh(script: str, cwd: Path, timeout: int = 900) -> str:
    proc = subprocess.run(
        ["bash", "-e", "-o", "pipefail", "-c", script],
        cwd=cwd,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"exit {proc.returncode}:\n{script}\n{output}"
    return output


def _commands(text: str) -> list[list[str]]:
    """The command lines of a shell block, as argument lists (comments dropped)."""
    out = []
    for line in text.splitlines():
        words = shlex.split(line, comments=True)
        if words:
            out.append(words)
    return out


def _parse_swaygen(words: list[str]) -> None:
    """Parse one `swaygen ...` command line as the CLI would, without running it."""
    group = _cli()
    assert words[0] == "swaygen", words
    name, *rest = words[1:]
    parent = click.Context(group, info_name="swaygen")
    command = group.get_command(parent, name)
    assert command is not None, f"no command `swaygen {name}`"
    command.make_context(name, rest, parent=parent)


def _subset(shown, real, where: str) -> None:
    if isinstance(shown, dict):
        assert isinstance(real, dict), where
        for k, v in shown.items():
            assert k in real, f"{where}: no `{k}`"
            _subset(v, real[k], f"{where}.{k}")
    elif isinstance(shown, list):  # abridged: the shown items, in order, among the real ones
        assert isinstance(real, list), where
        rest = iter(enumerate(real))
        for a in shown:
            assert any(_matches(a, b) for _, b in rest), f"{where}: {a!r} is not built (in order)"
    else:
        assert shown == real, f"{where}: shown {shown!r}, built {real!r}"


def _matches(shown, real) -> bool:
    try:
        _subset(shown, real, "")
    except AssertionError:
        return False
    return True


def _grass(folder: Path) -> None:
    """spec/grass.sway, the effect the depfile snippets name: the thesis wind, renamed."""
    text = (ROOT / "spec" / "thesis" / "wind.sway").read_text("utf-8")
    (folder / "spec").mkdir(exist_ok=True)
    (folder / "spec" / "grass.sway").write_text(re.sub(r"effect \w+", "effect grass", text))


class Runner:
    """Runs one document's blocks in order, in one scratch folder."""

    def __init__(self, sandbox: Path, built: Path, monkeypatch):
        self.dir = sandbox
        self.built = built
        self.monkeypatch = monkeypatch
        self.last_output: str | None = None
        shutil.copytree(ROOT / "spec", sandbox / "spec")
        # the sample meshes, where a checkout has them (docs/verify-serve-preview.md paints one)
        shutil.copytree(ROOT / "tests" / "meshes", sandbox / "tests" / "meshes")

    def run(self, b: Block) -> None:
        if b.marker == "file":
            dest = self.dir / b.arg
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_text(b.text, "utf-8")
        getattr(self, "do_" + b.kind.replace("-", "_"))(b)

    # -- executed --
    def do_sh(self, b: Block) -> None:
        self.last_output = _sh(b.text, self.dir)

    def do_after_setup(self, b: Block) -> None:
        setup = ("python3 -m venv ", ". .venv/bin/activate", "pip install ")
        steps = [s.strip() for s in b.text.strip().split("&&")]
        rest = [s for s in steps if not s.startswith(setup)]
        assert rest and len(rest) < len(steps), f"{b.where()}: no setup steps to skip"
        self.last_output = _sh(" && ".join(rest), self.dir)

    def do_in_repo(self, b: Block) -> None:
        self.last_output = _sh(b.text, ROOT)

    def do_sway(self, b: Block) -> None:
        import swaygen
        from swaygen.front.parser import parse

        src = self.dir / b.arg if b.marker == "file" else self.dir / f"block{b.line}.sway"
        if b.marker != "file":
            src.write_text(b.text, "utf-8")
        if re.search(r"^\s*effect\s", b.text, re.M):
            effects = swaygen.compile_file(src)
            assert effects and all(e.variants for e in effects), b.where()
        else:
            parse(b.text, str(src))  # a library: what a build does with one no source imports

    def do_python(self, b: Block) -> None:
        proc = subprocess.run(
            [sys.executable, "-c", b.text],
            cwd=self.dir,
            env=ENV,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert proc.returncode == 0, f"{b.where()}:\n{proc.stderr}"
        self.last_output = proc.stdout + proc.stderr

    def do_cmake(self, b: Block) -> None:
        project = self.dir / "cmake-project"
        (project / "fx" / "lib").mkdir(parents=True)
        shutil.copy(ROOT / "spec" / "foliage.sway", project / "fx" / "grass.sway")
        shutil.copy(ROOT / "spec" / "cloth.sway", project / "fx" / "cloth.sway")
        (project / "CMakeLists.txt").write_text(
            "cmake_minimum_required(VERSION 3.20)\nproject(doc NONE)\n" + b.text
        )
        first = b.text.splitlines()[0]
        assert first.startswith("# cmake "), "the snippet's first line says how to configure it"
        _sh(first[2:], project)
        _sh("cmake --build build", project)
        assert list((project / "build" / "shaders").rglob("manifest.json"))

    def do_ninja(self, b: Block) -> None:
        folder = self.dir / "ninja-project"
        folder.mkdir()
        _grass(folder)
        (folder / "build.ninja").write_text(b.text)
        _sh("ninja", folder)
        assert "no work to do" in _sh("ninja", folder)
        assert (folder / "out" / "grass" / "manifest.json").is_file()

    def do_make(self, b: Block) -> None:
        folder = self.dir / "make-project"
        folder.mkdir()
        _grass(folder)
        (folder / "Makefile").write_text(b.text)
        _sh("make", folder)
        assert "up to date" in _sh("make", folder)
        assert (folder / "grass.d").is_file()

    def do_csharp(self, b: Block) -> None:
        from swaygen.targets.unity.csharp import compile_csharp

        driver = self.built / "swaygen-unity" / "SwaygenDriver.cs"
        body = "\n".join("        " + ln for ln in b.text.splitlines())
        snippet = self.dir / "DocSnippet.cs"
        snippet.write_text(
            "using UnityEngine;\nusing Swaygen;\n"
            "public struct DocHit { public Vector3 point; }\n"
            "public struct DocRay { public Vector3 direction; }\n"
            "public class DocSnippet : MonoBehaviour {\n"
            # Object.FindObjectOfType<T>, which the stubs leave out (swaygen's code never calls it)
            "    static T FindObjectOfType<T>() where T : Object { return null; }\n"
            "    void Example(Component player, DocHit hit, DocRay ray) {\n"
            f"{body}\n    }}\n}}\n"
        )
        if shutil.which("mcs") is None:
            unavailable("mcs (Debian mono-mcs), for the C# snippets", "not installed")
        errors = compile_csharp([driver, snippet], self.dir / "cs")
        assert not errors, f"{b.where()}: {errors}"

    def do_godot(self, b: Block) -> None:
        from needs import gd_check, run_godot_project

        from swaygen.targets.godot.package import plugin_settings
        from swaygen.targets.godot.project_run import MAIN_SCENE, PROJECT

        folder = self.dir / b.arg
        (folder / "main.gd").write_text(b.text, "utf-8")
        gd_check([folder / "main.gd"])
        files = {
            p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*"))
            if p.is_file()
        }
        cfg = (folder / "addons/swaygen/shader_globals.cfg").read_text("utf-8")
        files["project.godot"] = (PROJECT + plugin_settings(cfg)).encode()
        files["main.tscn"] = MAIN_SCENE.encode()
        run = run_godot_project(files)
        errors = [e for e in run.err if re.search(r"SCRIPT ERROR|SHADER ERROR|Parse Error", e)]
        assert run.code == 0 and not errors, f"{b.where()}: exit {run.code}\n" + "\n".join(run.err)
        self.last_output = "\n".join(run.out)

    # -- checked --
    def do_gdscript(self, b: Block) -> None:
        from needs import gd_check

        path = self.dir / b.arg if b.marker == "file" else self.dir / f"block{b.line}.gd"
        if b.marker != "file":
            path.write_text(b.text, "utf-8")
        gd_check([path])

    def do_output(self, b: Block) -> None:
        assert self.last_output is not None, f"{b.where()}: no command before the output"
        shown = [ln.rstrip() for ln in b.text.rstrip("\n").split("\n")]
        got = [ln.rstrip() for ln in self.last_output.split("\n")]
        starts = [i for i, ln in enumerate(got) if ln == shown[0]]
        assert any(got[i : i + len(shown)] == shown for i in starts), (
            f"{b.where()}: the output shown is not what the command prints:\n{self.last_output}"
        )

    def do_json(self, b: Block) -> None:
        json.loads(b.text)

    def do_layout(self, b: Block) -> None:
        text = re.sub(r",\s*\.\.\.", "", b.text).replace("[...]", "[]")
        shown = json.loads(text)
        variant = b.arg
        effect = variant.split("_")[0]
        manifest = json.loads((self.built / effect / "manifest.json").read_text())
        (entry,) = [v for v in manifest["variants"] if v["name"] == variant]
        _subset(shown, entry["layout"]["wgsl"], f"{b.where()}: layout.wgsl")

    def do_yaml(self, b: Block) -> None:
        data = yaml.safe_load(b.text)
        self.monkeypatch.chdir(self.dir)
        if isinstance(data, dict) and "repos" in data:  # a .pre-commit-config.yaml
            hooks = {
                h["id"]: h for h in yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())
            }
            for repo in data["repos"]:
                for hook in repo["hooks"]:
                    assert hook["id"] in hooks, f"{b.where()}: no hook {hook['id']}"
                    entry = shlex.split(hooks[hook["id"]]["entry"])
                    _parse_swaygen(entry + [str(a) for a in hook.get("args", [])])
            return
        runs = []

        def walk(node):
            if isinstance(node, dict):
                for k, v in node.items():
                    if k == "run" and isinstance(v, str):
                        runs.append(v)
                    walk(v)
            elif isinstance(node, list):
                for v in node:
                    walk(v)

        walk(data)
        swaygen_runs = [r for r in runs if r.lstrip().startswith("swaygen")]
        assert swaygen_runs, f"{b.where()}: a workflow with no swaygen step"
        for run in swaygen_runs:
            run = run.replace("${{ matrix.shard }}", "1").replace("$RUNNER_TEMP", "/tmp")
            for words in _commands(run):
                _parse_swaygen(words)

    def do_js(self, b: Block) -> None:
        module = self.dir / f"block{b.line}.mjs"
        module.write_text(b.text)
        if shutil.which("node") is None:
            pytest.skip("node is not installed: the JavaScript snippet is not parsed")
        _sh(f"node --check {module.name}", self.dir)
        for names, source in re.findall(r'import \{([^}]*)\} from "\./([^"]+)"', b.text):
            emitted = self.built / source.split(".")[0] / source
            text = emitted.read_text("utf-8")
            for name in (n.strip() for n in names.split(",")):
                assert re.search(rf"^export (function|const) {name}\b", text, re.M), name

    def do_parse(self, b: Block) -> None:
        self.monkeypatch.chdir(self.dir)
        commands = _commands(b.text)
        assert commands, b.where()
        for words in commands:
            _parse_swaygen(words)

    def do_synopsis(self, b: Block) -> None:
        group = _cli()
        ctx = click.Context(group, info_name="swaygen")
        command = None
        seen = set()
        for line in b.text.splitlines():
            usage = line.split("#")[0]
            if line.startswith("swaygen "):
                name = line.split()[1]
                command = group.get_command(ctx, name)
                assert command is not None, f"{b.where()}: no command `swaygen {name}`"
                seen.add(name)
            assert command is not None
            opts = {o for p in command.params for o in (*p.opts, *p.secondary_opts)}
            for flag in re.findall(r"(?<![\w-])(--?[A-Za-z][\w-]*)", usage):
                assert flag in opts, f"{b.where()}: `swaygen {command.name}` has no {flag}"
        # every command a user can run is in the summary
        public = {n for n in group.list_commands(ctx) if not group.get_command(ctx, n).hidden}
        assert public <= seen, f"{b.where()}: commands missing from the summary: {public - seen}"

    def do_scripts(self, b: Block) -> None:
        script = None
        for line in b.text.splitlines():
            words = shlex.split(line.split("#")[0])
            words = [w for w in words if not re.match(r"^[A-Z_]+=", w)]
            if words:
                assert words[0] == "python", line
                script = ROOT / words[1]
                assert script.is_file(), f"{b.where()}: no {words[1]}"
            assert script is not None
            for flag in re.findall(r"(?<![\w-])(--[a-z][\w-]*)", line):
                assert flag in script.read_text("utf-8"), f"{script.name} takes no {flag}"

    def do_tree(self, b: Block) -> None:
        for line in b.text.splitlines():
            if not line or line[0].isspace():
                continue
            for path in line.split()[0].split(";"):
                path = path.split("<")[0]  # templates/<target>/: the folder above
                assert (ROOT / path).exists(), f"{b.where()}: {path} does not exist"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_blocks_of_each_document_run(doc, tmp_path, built, monkeypatch):
    runner = Runner(tmp_path, built, monkeypatch)
    for b in blocks(doc):
        if b.kind != "shown":
            runner.run(b)


def test_the_worked_example_is_spec_thesis_touch_with_comments(tmp_path):
    import swaygen

    def example(doc: Path) -> str:
        return next(b.text for b in blocks(doc) if b.lang == "sway" and "effect touch" in b.text)

    text = example(ROOT / "README.md")
    assert text == example(ROOT / "docs" / "language.md")
    (tmp_path / "touch.sway").write_text(text)
    (shown,) = swaygen.compile_file(tmp_path / "touch.sway", targets=["wgsl"])
    (shipped,) = swaygen.compile_file(ROOT / "spec/thesis/touch.sway", targets=["wgsl"])
    assert [v.name for v in shown.variants] == [v.name for v in shipped.variants]
    strip = re.compile(r"\s*// from .*$", re.M)  # source positions differ, the code does not
    for a, b in zip(shown.variants, shipped.variants, strict=True):
        assert strip.sub("", a.files["wgsl"]["module"][0]) == strip.sub(
            "", b.files["wgsl"]["module"][0]
        )
