"""The pipeline package's module-level imports form no cycle (each room has one job)."""

import ast
from pathlib import Path

import pipeline

PKG = Path(pipeline.__file__).parent


def _module_imports(path: Path) -> set[str]:
    """pipeline.* modules imported at module level (not inside functions) by ``path``."""
    tree = ast.parse(path.read_text())
    out: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("pipeline.")}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "pipeline":
                out |= {f"pipeline.{a.name}" for a in node.names
                        if (PKG / f"{a.name}.py").exists()}
            elif node.module.startswith("pipeline."):
                out.add(node.module)
    return out


def _graph() -> dict[str, set[str]]:
    mods = {f"pipeline.{p.stem}": p for p in PKG.glob("*.py") if p.stem != "__init__"}
    return {m: _module_imports(p) & set(mods) for m, p in mods.items()}


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state and (found := visit(n)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_pipeline_has_no_import_cycle():
    assert _cycle(_graph()) is None, " -> ".join(_cycle(_graph()) or [])


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None
