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


# Rooms that hold rules and data: no OpenGL, no pygame window (audio may use the mixer, input key constants).
GL_FREE = ("game.chart", "game.play", "game.audio", "game.input", "game.dancer", "game.clock", "game.plays",
           "game.stages", "game.numeric", "game.paths")
# ... and none of them reaches up into the renderer, the screens or the app.
ABOVE = ("game.render", "game.screens", "game.app", "game.sdl", "game.tracker_check", "game.bench", "game.cli")


def external_imports(path: Path) -> set[str]:
    """Every absolute import outside ``game`` a module makes, plus ``pygame.display`` uses (``pygame.x`` names)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            out.add(node.module)
            out.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "pygame":
            out.add(f"pygame.{node.attr}")
    return {name for name in out if not name.startswith("game")}


def test_the_game_package_has_no_import_cycle() -> None:
    assert cycles(import_graph()) == []


def test_rules_and_data_import_no_gl_and_no_window() -> None:
    bad = {}
    for name, path in modules().items():
        if name.startswith(GL_FREE):
            found = {m for m in external_imports(path)
                     if m.split(".")[0] in ("OpenGL", "moderngl") or m.startswith(("pygame.display", "pygame.font",
                                                                                    "pygame.event", "pygame.image"))}
            if found:
                bad[name] = sorted(found)
    assert not bad, bad


def test_rules_and_data_never_import_the_rooms_above() -> None:
    graph = import_graph()
    up = {name: sorted(t for t in targets if t.startswith(ABOVE))
          for name, targets in graph.items() if name.startswith(GL_FREE)}
    assert not {k: v for k, v in up.items() if v}, up
