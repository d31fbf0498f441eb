"""glslkit's import graph: module-level and function-local imports, the circles in it, and the
imports that run back up the layers of DESIGN.md.

    python tools/import_graph.py            # layers, circles and upward imports; exit 1 if any
    python tools/import_graph.py --edges    # every edge, `a -> b (local)` for imports in functions

The layers, top to bottom (a module may import its own layer and any layer below it):
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "src" / "glslkit"

# top to bottom; a layer may import itself and anything further down
LAYERS: list[tuple[str, ...]] = [
    ("__init__", "__main__", "recipes"),  # the package face
    ("cli",),
    ("benchmarks",),  # benchmarks time the other layers' work: batch, the demos' workloads
    ("notebook", "live"),
    ("batch",),
    ("demos",),
    ("testing",),
    ("life", "pipeline"),
    ("scene",),
    ("gpu", "worker"),
    ("layout",),
    ("source",),
    ("geometry",),
    (
        "images",
        "_files",
        "_memory",
        "_resources",
        "_status",
        "_version",
        "_words",
        "glsltypes",
        "errors",
    ),
]
__doc__ = (__doc__ or "") + "\n".join("    " + ", ".join(layer) for layer in LAYERS)


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def edges() -> list[tuple[str, str, bool]]:
    """(importer, imported, inside a function) for every import between glslkit modules."""
    out = []
    for path in sorted(ROOT.rglob("*.py")):
        mod = module_name(path)
        tree = ast.parse(path.read_text())
        local_nodes: set[int] = set()
        for fn in ast.walk(tree):
            if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
                local_nodes |= {id(n) for n in ast.walk(fn) if n is not fn}
        typing_only: set[int] = set()
        for node in ast.walk(tree):  # `if TYPE_CHECKING:` blocks are not imports at run time
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                typing_only |= {id(n) for n in ast.walk(node)}
        for node in ast.walk(tree):
            if id(node) in typing_only:
                continue
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(mod, path.name == "__init__.py", node)
                names = []
                for a in node.names:  # `from . import batch` imports a module, not the package
                    candidate = f"{base}.{a.name}"
                    if (ROOT.parent / candidate.replace(".", "/")).with_suffix(".py").exists() or (
                        ROOT.parent / candidate.replace(".", "/") / "__init__.py"
                    ).exists():
                        names.append(candidate)
                targets = names if len(names) == len(node.names) else [base, *names]
            for t in targets:
                if t.startswith("glslkit") and t != mod:
                    out.append((mod, t, id(node) in local_nodes))
    return sorted(set(out))


def area(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def layer_of(module: str) -> int:
    a = area(module)
    for i, names in enumerate(LAYERS):
        if a in names:
            return i
    raise KeyError(f"{module}: in no layer of tools/import_graph.py; add its area to LAYERS")


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def report() -> tuple[list[list[str]], list[str], list[str]]:
    """(circles, upward imports, imports of cli/ from outside it)."""
    found = edges()
    graph: dict[str, set[str]] = defaultdict(set)
    for a, b, _ in found:
        graph[a].add(b)
    known = {module_name(p) for p in ROOT.rglob("*.py")}
    graph = {a: {b for b in bs if b in known} for a, bs in graph.items()}
    circles = cycles(graph)
    upward, into_cli = [], []
    for a, b, local in found:
        if b not in known or area(a) == area(b):
            continue
        where = " (in a function)" if local else ""
        if layer_of(b) < layer_of(a):
            upward.append(f"{a} -> {b}{where}")
        if area(b) == "cli" and area(a) not in ("cli", "__init__", "__main__"):
            into_cli.append(f"{a} -> {b}{where}")
    return circles, upward, into_cli


def main() -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--edges", action="store_true", help="print every edge")
    args = p.parse_args()
    if args.edges:
        for a, b, local in edges():
            print(f"{a} -> {b}{' (local)' if local else ''}")
        return 0
    circles, upward, into_cli = report()
    print("layers, top to bottom:")
    for layer in LAYERS:
        print("  " + ", ".join(layer))
    print(f"circles: {len(circles)}")
    for c in circles:
        print("  " + " <-> ".join(c))
    print(f"imports up the layers: {len(upward)}")
    for u in upward:
        print("  " + u)
    print(f"imports of cli/ from outside it: {len(into_cli)}")
    for u in into_cli:
        print("  " + u)
    return 1 if upward or into_cli else 0


if __name__ == "__main__":
    raise SystemExit(main())
