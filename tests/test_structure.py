"""The package's import graph: no module of theory/ or robot/ imports itself back.

Every import is counted, the ones inside functions too (a lazy import hides a cycle
from the interpreter, not from the reader)."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def import_graph(package: str) -> dict[str, set[str]]:
    """Module → the package's modules it imports (relative and absolute imports)."""
    modules = {p.stem: p for p in (ROOT / package).glob("*.py")}
    graph = {}
    for name, path in modules.items():
        edges = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level == 1:
                    base = node.module
                elif node.level == 0 and node.module and node.module.startswith(package + "."):
                    base = node.module[len(package) + 1:]
                else:
                    continue
                if base is None:  # from . import a, b
                    edges |= {a.name for a in node.names if a.name in modules}
                else:
                    edges.add(base.split(".")[0])
        graph[name] = edges & set(modules) - {name, "__init__"}
    graph.pop("__init__", None)
    graph.pop("__main__", None)
    return graph


def find_cycle(graph):
    """One cycle as a list of modules, or None (depth-first search)."""
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        state[node] = "done"
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def test_cycle_finder_finds_a_planted_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


@pytest.mark.parametrize("package", ["theory", "robot"])
def test_no_import_cycle(package):
    graph = import_graph(package)
    assert graph, f"no modules found in {package}"
    assert find_cycle(graph) is None, f"import cycle in {package}: {find_cycle(graph)}"


def test_error_dynamics_does_not_import_the_symbolic_laws():
    assert "laws" not in import_graph("theory")["error_dynamics"]


def test_theory_graph_sees_the_lazy_imports():
    # system.py delegates to laws/proofs/counterexamples inside methods: they must count
    assert {"laws", "proofs", "counterexamples", "numeric"} <= import_graph("theory")["system"]
