"""The import graph of `src/swaygen`: cycles, imports that go up a layer, the largest modules.

    python bench/import_graph.py [--only PREFIX ...] [--largest N]

Reads every module's source (no import is run) and takes every `import` in it, at module level,
inside functions and under `if TYPE_CHECKING:` alike (a type-only import is marked `(types)`:
it costs nothing at run time, but it is still a dependency). `from pkg import name` is an import
of the module `pkg.name` where that module exists, else of `pkg`. An import of a module's own
package (`from . import x` in `pkg/__init__.py`, `from swaygen.validate import y` in
`validate/runner.py`) counts as any other.

Prints the cycles (the strongly connected components of more than one module, with one cycle
through each; imports that run only: a cycle through a type-only import is listed apart, not
counted, since no import order depends on it), the imports from a lower layer up to a higher
one, and the largest modules with their line counts. `--only` restricts the two counts to imports made by modules under the given
prefixes (e.g. `--only swaygen.project`). Exits 1 when either count is not 0.

Layers, low to high (a module may import its own layer and those below it):
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src"

# module prefix -> layer rank; the longest matching prefix wins
LAYERS: list[tuple[str, list[str]]] = [
    (
        "base",
        [
            "swaygen.version",
            "swaygen.hashes",
            "swaygen.bounded",
            "swaygen.stdlib",
            "swaygen.diagnostics",
            "swaygen.resources",
            "swaygen.stopping",
            "swaygen.scratch",
            "swaygen.exit_codes",
            "swaygen.console",
            "swaygen.web",
        ],
    ),
    # the real compilers as plugins, and the runner that drives them: they know no IR and no
    # target (a target names its validators; swaygen.validate_jobs passes the registry in).
    # browser and npm are the tools some validators drive (headless Chromium, npm packages)
    ("validate", ["swaygen.validate", "swaygen.browser", "swaygen.npm"]),
    ("front", ["swaygen.front"]),
    ("ir", ["swaygen.ir", "swaygen.variant_filter"]),
    ("back", ["swaygen.back"]),
    # the software GPUs every verify runner shares (targets/<name>/verify.py)
    ("execute", ["swaygen.execute"]),
    ("targets", ["swaygen.targets"]),
    ("compiler", ["swaygen.compiler", "swaygen.manifest"]),
    ("project", ["swaygen.project", "swaygen.report"]),
    (
        "commands",
        ["swaygen.verify", "swaygen.preview", "swaygen.serve", "swaygen.explain", "swaygen.paint"],
    ),
    ("cli", ["swaygen.cli", "swaygen.__main__"]),
    # the package itself: its API names the compiler and the build (lazily, by name)
    ("api", ["swaygen"]),
]
__doc__ += "".join(
    f"    {rank}. {name}: {', '.join(p.removeprefix('swaygen.') for p in prefixes)}\n"
    for rank, (name, prefixes) in enumerate(LAYERS)
)


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def layer_of(module: str) -> int | None:
    best, rank = -1, None
    for r, (_name, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            # the package itself ("swaygen") names no submodule of it
            under = module.startswith(p + ".") and p != "swaygen"
            if (module == p or under) and len(p) > best:
                best, rank = len(p), r
    return rank


def _type_only_lines(tree: ast.AST) -> set[int]:
    """The line numbers of the statements under `if TYPE_CHECKING:`."""
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If):
            test = node.test
            name = test.id if isinstance(test, ast.Name) else getattr(test, "attr", None)
            if name == "TYPE_CHECKING":
                for stmt in node.body:
                    for sub in ast.walk(stmt):
                        if hasattr(sub, "lineno"):
                            lines.add(sub.lineno)
    return lines


def read_graph() -> tuple[dict[str, Path], dict[str, list[tuple[str, int, bool]]]]:
    """Modules -> their files, and module -> [(imported module, line, type only)]."""
    files = {module_name(p): p for p in sorted(SRC.rglob("*.py"))}
    edges: dict[str, list[tuple[str, int, bool]]] = {}
    for mod, path in files.items():
        tree = ast.parse(path.read_text("utf-8"), str(path))
        typed = _type_only_lines(tree)
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        found: list[tuple[str, int, bool]] = []
        for node in ast.walk(tree):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - node.level + 1]
                    origin = ".".join(base + ([node.module] if node.module else []))
                else:
                    origin = node.module or ""
                for a in node.names:
                    sub = f"{origin}.{a.name}"
                    targets.append(sub if sub in files else origin)
            for t in targets:
                # `import swaygen.a.b` imports swaygen.a.b; keep the longest known module
                while t and t not in files:
                    t = t.rpartition(".")[0]
                if t and t != mod and (t, node.lineno) not in {(f[0], f[1]) for f in found}:
                    found.append((t, node.lineno, node.lineno in typed))
        edges[mod] = found
    return files, edges


def cycles(edges: dict[str, list[tuple[str, int, bool]]], types: bool = False) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each as one cycle.
    Imports that run only count (`types`: the type-only ones too)."""
    graph = {m: sorted({t for t, _l, ty in e if types or not ty}) for m, e in edges.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    comps: list[list[str]] = []
    counter = [0]
    sys.setrecursionlimit(10000)

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, []):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [_one_cycle(c, graph) for c in sorted(comps)]


def _one_cycle(comp: list[str], graph: dict[str, list[str]]) -> list[str]:
    """A shortest cycle through the component's first module (breadth-first)."""
    members = set(comp)
    start = comp[0]
    paths = {start: [start]}
    queue = [start]
    while queue:
        v = queue.pop(0)
        for w in graph[v]:
            if w == start:
                return paths[v] + [start]
            if w in members and w not in paths:
                paths[w] = paths[v] + [w]
                queue.append(w)
    return comp


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=[], help="count imports made by these only")
    ap.add_argument("--largest", type=int, default=10, help="how many of the largest modules")
    args = ap.parse_args(argv)
    files, edges = read_graph()

    def mine(mod: str) -> bool:
        return not args.only or any(mod == p or mod.startswith(p + ".") for p in args.only)

    unplaced = sorted(m for m in files if layer_of(m) is None)
    found = [c for c in cycles(edges) if any(mine(m) for m in c)]
    print(f"import cycles: {len(found)}")
    for c in found:
        print("  " + " -> ".join(c))
    typed = [c for c in cycles(edges, types=True) if any(mine(m) for m in c) and c not in found]
    if typed:  # no import order depends on these: reported, not counted
        print(f"cycles through type-only imports (not counted): {len(typed)}")
        for c in typed:
            print("  " + " -> ".join(c))
    up = []
    for mod, imports in sorted(edges.items()):
        if not mine(mod):
            continue
        here = layer_of(mod)
        for target, line, typed in imports:
            there = layer_of(target)
            if here is not None and there is not None and there > here:
                up.append((mod, line, target, typed, here, there))
    print(f"imports up a layer: {len(up)}")
    for mod, line, target, typed, here, there in up:
        print(
            f"  {files[mod].relative_to(SRC)}:{line}: {mod} ({LAYERS[here][0]}) imports "
            f"{target} ({LAYERS[there][0]}){' (types)' if typed else ''}"
        )
    if unplaced:
        print(f"modules in no layer: {', '.join(unplaced)}")
    sizes = sorted(
        ((len(p.read_text("utf-8").splitlines()), m) for m, p in files.items()), reverse=True
    )
    total = sum(n for n, _m in sizes)
    print(f"largest modules (of {len(files)}, {total} lines):")
    for n, m in sizes[: args.largest]:
        print(f"  {n:5d}  {files[m].relative_to(SRC)}")
    return 1 if found or up else 0


if __name__ == "__main__":
    sys.exit(main())
