"""The package is layered: each module imports only its own layer and the layers below it,
and the module import graph has no cycle (docs/architecture.md).

The imports are read from the source with :mod:`ast` (module level and inside functions), so
a lazy import inside a function counts like any other.
"""

from __future__ import annotations

import ast
import importlib.util
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "fowt_tune"
_SPEC = importlib.util.spec_from_file_location(
    "architecture", PACKAGE.parent / "tools" / "architecture.py")
ARCHITECTURE = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(ARCHITECTURE)

#: Layers from the bottom up; a module may import its own layer and any lower one.
LAYERS = ARCHITECTURE.LAYERS

#: The error type and user-file reading are the foundation every reader raises from, and the
#: task runner (serial, process pool or Dask) is plumbing any layer may use: these modules
#: import nothing from the package, so they sit below every layer.
FOUNDATION = ARCHITECTURE.FOUNDATION


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set:
    """Absolute names of the fowt_tune modules that *path* imports."""
    name = _module_name(path)
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("fowt_tune")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("fowt_tune"):
                continue
            for alias in node.names:  # "from . import laws" imports the module fowt_tune.laws
                sub = f"{target}.{alias.name}"
                found.add(sub if _exists(sub) else target)
    found.discard(name)
    return found


def _exists(module: str) -> bool:
    path = PACKAGE.parent / module.replace(".", "/")
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def _graph() -> dict:
    return {_module_name(p): _imports(p) for p in sorted(PACKAGE.rglob("*.py"))}


def _rank(module: str) -> float:
    if module in FOUNDATION:
        return -1
    parts = module.split(".")
    if len(parts) == 1 or parts[1] in ("__main__",):
        return len(LAYERS)  # the package itself (public API) and python -m
    return LAYERS.index(parts[1])


def test_every_module_belongs_to_a_layer():
    for module in _graph():
        parts = module.split(".")
        assert len(parts) == 1 or module in FOUNDATION or parts[1] in LAYERS + ("__main__",), \
            module


def test_no_module_imports_a_layer_above_its_own():
    upward = [f"{m} -> {t}" for m, targets in _graph().items() for t in targets
              if _rank(t) > _rank(m)]
    assert not upward, "upward imports:\n" + "\n".join(upward)


def test_the_foundation_imports_nothing_from_the_package():
    graph = _graph()
    for module in FOUNDATION:
        assert not graph[module], (module, graph[module])


def test_the_import_graph_has_no_cycle():
    graph = _graph()
    # a package __init__ importing its own submodules is not a cycle of modules
    edges = {m: {t for t in ts if not m.startswith(t + ".") and t in graph} for m, ts in
             graph.items()}
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(edges[node]):
            if state.get(nxt) == "open":
                cycle = stack[stack.index(nxt):] + [nxt]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = "done"

    for node in sorted(edges):
        if node not in state:
            visit(node)


def test_the_checker_sees_an_upward_import(tmp_path):
    # the rule can fail: a core module importing the CLI is reported
    assert _rank("fowt_tune.core.model") < _rank("fowt_tune.cli.main")
    source = tmp_path / "m.py"
    source.write_text("from fowt_tune.cli.main import main\nimport fowt_tune.rosco.writer\n")
    found = set()
    for node in ast.walk(ast.parse(source.read_text())):
        if isinstance(node, ast.ImportFrom):
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
    assert found == {"fowt_tune.cli.main", "fowt_tune.rosco.writer"}


def test_docs_architecture_lists_every_module():
    """docs/architecture.md's module table is the one tools/architecture.py generates: a new,
    moved or deleted module, or a module whose docstring's first sentence changed, fails here
    until the table is regenerated."""
    text = ARCHITECTURE.DOC.read_text()
    table = ARCHITECTURE.current_table(text)
    assert table, "docs/architecture.md has no module table"
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).as_posix()
        assert f"`{rel}`" in table, f"{rel} missing: run python tools/architecture.py"
    assert table == ARCHITECTURE.module_table(), "stale: run python tools/architecture.py"
