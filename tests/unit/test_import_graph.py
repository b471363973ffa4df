"""The import graph of ``game``: every import counts, at module level, inside functions and under TYPE_CHECKING."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# The modules a play is built, run and shown with: none of them may sit on an import cycle.
PLAY_FLOW = ("game.clock", "game.plays", "game.play", "game.screens.gameplay", "game.screens.replays",
             "game.screens.options", "game.screens.calibration", "game.screens.results",
             "game.screens.song_select", "game.screens.track_view")


def modules(root: Path = ROOT) -> dict[str, Path]:
    """Every module of the ``game`` package by dotted name."""
    out = {}
    for path in sorted((root / "game").rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """Module -> the ``game`` modules it imports anywhere in its text."""
    mods = modules(root)

    def known(name: str) -> str | None:
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, set[str]] = {name: set() for name in mods}
    for name, path in mods.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*parts, base] if base else parts)
                targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in mods else base for alias in node.names]
            for target in targets:
                found = known(target) if target.split(".")[0] == "game" else None
                if found is not None and found != name:
                    graph[name].add(found)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (each holds an import cycle)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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


def test_the_checker_sees_imports_inside_functions_and_type_checking(tmp_path: Path) -> None:
    (tmp_path / "game" / "sub").mkdir(parents=True)
    (tmp_path / "game" / "__init__.py").write_text("")
    (tmp_path / "game" / "sub" / "__init__.py").write_text("")
    (tmp_path / "game" / "a.py").write_text("def f():\n    from game.sub import b\n")
    (tmp_path / "game" / "sub" / "b.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..a import f\n")
    graph = import_graph(tmp_path)
    assert graph["game.a"] == {"game.sub.b"} and graph["game.sub.b"] == {"game.a"}
    assert cycles(graph) == [["game.a", "game.sub.b"]]


def test_no_import_cycle_runs_through_the_play_flow() -> None:
    """Building, running and showing a play (clock, plays, play rules, the play screens) is cycle-free."""
    on_cycles = [c for c in cycles(import_graph()) if any(m.startswith(PLAY_FLOW) for m in c)]
    assert not on_cycles, on_cycles
