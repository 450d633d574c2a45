"""The shape of ``src/sla_sea``: no import cycle, no god module, no long function.

The import graph is built from the AST, function-level imports and imports
under ``if TYPE_CHECKING:`` included: an import inside a function is still a
dependency (it only runs later), and a type-level import is a design
dependency (a module that names another's types knows it) even though it
never runs.
A package's ``__init__`` runs before its submodules, but that is an edge only
when a submodule imports a name from it (a package that re-exports its
submodules is not a cycle). The
root ``sla_sea/__init__`` is the public facade: it imports the API's modules
and always runs first, so it is not a node (no module imports from it but
``__version__``, which :func:`test_nothing_imports_the_facade` checks).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PACKAGE = SRC / "sla_sea"
ALLOW_LIST = Path(__file__).with_name("size_allowlist.txt")

MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 80


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


FACADE = "sla_sea"


def _modules() -> dict[str, Path]:
    found = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
    del found[FACADE]
    return found


def _imported(tree: ast.AST, module: str, is_package: bool, modules: set[str]) -> set[str]:
    """Every module name an import statement of ``tree`` names (TYPE_CHECKING included)."""
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".") if is_package else module.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                prefix = ".".join([*base, node.module] if node.module else base)
            else:
                prefix = node.module or ""
            # `from pkg import mod` loads pkg.mod; `from pkg import name` needs pkg's __init__.
            for a in node.names:
                sub = f"{prefix}.{a.name}"
                found.add(sub if sub in modules else prefix)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports (at any level, TYPE_CHECKING included)."""
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(), str(path))
        edges: set[str] = set()
        for target in _imported(tree, name, path.name == "__init__.py", set(modules)):
            parts = target.split(".")
            # The longest prefix that is a module of ours: `import a.b.c` loads a.b.c.
            for i in range(len(parts), 0, -1):
                candidate = ".".join(parts[:i])
                if candidate in modules:
                    if candidate != name:
                        edges.add(candidate)
                    break
        graph[name] = edges
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` (its modules in order), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_find_cycle_finds_a_known_cycle() -> None:
    """The detector itself: a -> b -> c -> a is found, a DAG is not."""
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_graph_sees_function_and_type_level_imports() -> None:
    """An import inside a function and one under ``TYPE_CHECKING`` are both edges."""
    graph = import_graph()
    # cli/check.py imports the renderers' registry inside a function.
    assert "sla_sea.render" in graph["sla_sea.cli.check"]
    # render/protocol.py names nothing but Outcome at run time; outcome.py names
    # Report only for mypy, and that is an edge too.
    assert "sla_sea.analysis.report" in graph["sla_sea.outcome"]


def test_nothing_imports_the_facade() -> None:
    """Modules import each other, never the API facade (which imports them)."""
    offenders = []
    modules = _modules()
    for name, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module == FACADE and not node.level:
                names = {a.name for a in node.names if f"{FACADE}.{a.name}" not in modules}
                if names - {"__version__"}:
                    offenders.append(f"{name}: {sorted(names)}")
    assert not offenders, offenders


def test_no_import_cycle() -> None:
    cycle = find_cycle(import_graph())
    assert cycle is None, " -> ".join(cycle or ())


def _reach(graph: dict[str, set[str]], start: str) -> set[str]:
    seen: set[str] = set()
    todo = [start]
    while todo:
        for nxt in graph[todo.pop()] - seen:
            seen.add(nxt)
            todo.append(nxt)
    return seen


def test_report_is_data() -> None:
    """``Report`` reaches nothing that draws, renders or runs a command, at any level."""
    reached = _reach(import_graph(), "sla_sea.analysis.report")
    assert not {
        m for m in reached if m.startswith(("sla_sea.pictures", "sla_sea.render", "sla_sea.cli"))
    }


def test_renderers_know_no_command_line() -> None:
    """No renderer imports the CLI: exit codes live below both (``sla_sea.outcome``)."""
    graph = import_graph()
    offenders = {
        f"{m} -> {e}"
        for m, edges in graph.items()
        if m.startswith("sla_sea.render")
        for e in edges
        if e.startswith("sla_sea.cli")
    }
    assert not offenders, sorted(offenders)


#: Modules that may sit directly in ``src/sla_sea`` (besides ``__init__`` and ``__main__``):
#: the base layer, the input façade and the application layer. Everything else
#: belongs to the package of its pipeline stage.
MAX_LOOSE = 10


def test_the_tree_shows_the_pipeline() -> None:
    loose = sorted(p.stem for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert len(loose) <= MAX_LOOSE, loose


def _allow_list() -> dict[str, str]:
    entries: dict[str, str] = {}
    for raw in ALLOW_LIST.read_text().splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        key, sep, reason = line.partition(" ")
        assert sep and reason.strip(), f"allow-list entry without a reason: {line!r}"
        entries[key] = reason.strip()
    return entries


def _sizes() -> tuple[dict[str, int], dict[str, int]]:
    files: dict[str, int] = {}
    functions: dict[str, int] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        text = path.read_text()
        files[rel] = len(text.splitlines())
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                assert node.end_lineno is not None
                functions[f"{rel}::{node.name}"] = node.end_lineno - node.lineno + 1
    return files, functions


def test_sizes_are_measured() -> None:
    """The measure: this file's own ``_sizes`` is counted with its decorator-free length."""
    files, functions = _sizes()
    assert files["sla_sea/__init__.py"] == len((PACKAGE / "__init__.py").read_text().splitlines())
    assert "sla_sea/app.py::load_inputs" in functions


def test_no_file_or_function_too_long() -> None:
    allowed = _allow_list()
    files, functions = _sizes()
    too_long = [
        f"{f}: {n} lines" for f, n in files.items() if n > MAX_FILE_LINES and f not in allowed
    ]
    too_long += [
        f"{f}: {n} lines"
        for f, n in functions.items()
        if n > MAX_FUNCTION_LINES and f not in allowed and f.split("::")[0] not in allowed
    ]
    assert not too_long, (
        "over the limits (split it, or allow-list it with a reason):\n" + "\n".join(too_long)
    )


def test_allow_list_is_not_stale() -> None:
    """Every allow-listed file or function exists and is still over its limit."""
    files, functions = _sizes()
    stale = [
        k
        for k in _allow_list()
        if not (files.get(k, 0) > MAX_FILE_LINES or functions.get(k, 0) > MAX_FUNCTION_LINES)
        and not (
            k in files
            and any(n > MAX_FUNCTION_LINES for f, n in functions.items() if f.startswith(k + "::"))
        )
    ]
    assert not stale, f"no longer over the limit, drop from {ALLOW_LIST.name}: {stale}"


def _architecture_rows() -> list[tuple[str, str]]:
    """(first cell, whole row) of every table row of docs/architecture.md."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    rows = [line for line in text.splitlines() if line.startswith("| ") and "---" not in line]
    return [(row.split("|")[1], row) for row in rows]


def test_every_module_has_a_row_in_the_architecture_page() -> None:
    """Each module under src/sla_sea is named in a row of docs/architecture.md: by its
    path, by a glob (`render/html*.py`), or in a row of its package that lists it
    (`allocator/` had eight modules, `importers/ospgroups.py` one, that no row named)."""
    import fnmatch

    rows = _architecture_rows()
    missing = []
    for f in sorted(PACKAGE.rglob("*.py")):
        rel = f.relative_to(PACKAGE).as_posix()
        if f.name == "__init__.py" and f.parent != PACKAGE:
            continue  # a package is its folder's rows
        folder = f.parent.relative_to(PACKAGE).as_posix()
        pkg, name = (f"{folder}/", f.stem) if f.parent != PACKAGE else ("", f.stem)
        found = False
        for first, row in rows:
            tokens = re.findall(r"`([^`]+)`", first)
            if any(t == rel or fnmatch.fnmatch(rel, t) for t in tokens):
                found = True
            elif pkg and any(t.startswith(pkg) for t in tokens):
                found = found or f"`{name}.py`" in row or f"`{name}`" in row
            elif not pkg:
                found = found or f"`{name}.py`" in first or f"{name}.py`" in first
        if not found:
            missing.append(rel)
    assert missing == []


def test_where_to_change_names_files_that_exist() -> None:
    """Every file the "Where do I change X?" table names exists (placeholders aside)."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    table = text.split("## Where do I change X?", 1)[1].split("\n## ", 1)[0]
    named = set(re.findall(r"`([\w/]+\.(?:py|md))`", table))
    absent = [
        n
        for n in sorted(named)
        if not any((base / n).exists() for base in (PACKAGE, ROOT))
        and not list(PACKAGE.rglob(n))
    ]
    assert absent == []
