"""The rooms of buzzsim import one way and no module imports itself around a circle.

The graph is read from the source (ast), every import counted, also those inside functions:
a lazy import is still a dependency. Rooms and what each may import (cosim/__init__.py):

    cosim.cli -> cosim.study -> cosim.coupling -> cosim.export -> rom -> solver

`fmu_sources` (the pythonfmu slaves) may import `cosim.coupling` (the hinge and signal laws they
run), `rom` and `solver`; `cosim.export` reads the slave scripts as files and never imports them.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("solver", "rom", "cosim", "fmu_sources")

#: room -> rooms it may import (besides itself). Longest prefix wins when a module is placed.
ALLOWED: dict[str, set[str]] = {
    "solver": set(),
    "rom": {"solver"},
    "cosim.export": {"rom", "solver"},
    "cosim.coupling": {"cosim.export", "rom", "solver"},
    "fmu_sources": {"cosim.coupling", "rom", "solver"},
    "cosim.study": {"cosim.coupling", "cosim.export", "rom", "solver"},
    "cosim.cli": {"cosim.study", "cosim.coupling", "cosim.export", "rom", "solver"},
    "cosim": {"cosim.cli"},  # cosim/__main__.py runs the CLI
}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported_modules(path: Path, known: set[str]) -> set[str]:
    """Modules of this code base that the file imports (``from a import b`` counts as a.b when
    a.b is a module, else as a)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    this = module_name(path)
    package = this if path.name == "__init__.py" else this.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            names = [f"{base}.{alias.name}" for alias in node.names] + [base]
        else:
            continue
        for name in names:
            while name and name not in known:
                name = name.rpartition(".")[0]
            if name and name != this:
                found.add(name)
    # "from a import b" adds "a" as well: keep the parent only when nothing below it was named
    return {m for m in found if not any(o.startswith(m + ".") for o in found)}


def import_graph() -> dict[str, set[str]]:
    files = [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")]
    known = {module_name(p) for p in files}
    return {module_name(p): imported_modules(p, known) for p in files}


def room_of(module: str) -> str:
    rooms = [room for room in ALLOWED if module == room or module.startswith(room + ".")]
    return max(rooms, key=len)


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), plus self-imports."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_graph_is_read_from_the_source():
    graph = import_graph()
    # a known arrow of each room, so an empty graph cannot pass the tests below
    assert "cosim.coupling.master" in graph["cosim.coupling.buzz"]
    assert "cosim.export.native_build" in graph["cosim.export.native_rom"]
    assert "solver.provenance" in graph["rom.persistence"]
    assert "cosim.coupling.hinge_dynamics" in graph["fmu_sources.buzzsim_hinge_fmu"]


def test_cycle_finder_finds_a_planted_cycle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]


def test_no_import_cycles():
    assert cycles(import_graph()) == []


def test_imports_follow_the_declared_direction():
    wrong = []
    for module, imports in sorted(import_graph().items()):
        room = room_of(module)
        for target in sorted(imports):
            other = room_of(target)
            if other != room and other not in ALLOWED[room]:
                wrong.append(f"{module} ({room}) imports {target} ({other})")
    assert wrong == []


@pytest.mark.parametrize("module", ["cosim.coupling.buzz", "cosim.export.cache"])
def test_room_of_places_modules_in_their_subpackage(module):
    assert room_of(module) == module.rsplit(".", 1)[0]
