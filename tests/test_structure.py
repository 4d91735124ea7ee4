"""The packages' import graph: no module imports itself back, the core of robot/ never
imports its studies wing (robot/studies/), and no module imports another's private name.

Every import is counted, the ones inside functions too (a lazy import hides a cycle
from the interpreter, not from the reader)."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("theory", "robot", "paper_figures")


def package_sources(package: str) -> dict[str, str]:
    """Dotted module name → source, for every module of ``package`` and its subpackages
    (a package's ``__init__`` under the package's own name)."""
    out = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path.read_text(encoding="utf-8")
    return out


def _is_package(name, sources):
    return any(other.startswith(name + ".") for other in sources)


def imports(sources: dict[str, str]):
    """(importer, imported module, names) for every ``from … import`` and ``import`` of
    the given modules that lands on one of them (relative imports resolved)."""
    for name, source in sources.items():
        here = name if _is_package(name, sources) else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = here.split(".")
                    base = base[:len(base) - (node.level - 1)]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                names = [a.name for a in node.names]
                if module in sources and _is_package(module, sources):
                    # from package import submodule, …: each a module of its own
                    subs = [n for n in names if f"{module}.{n}" in sources]
                    for n in subs:
                        yield name, f"{module}.{n}", []
                    names = [n for n in names if n not in subs]
                    if names:
                        yield name, module, names
                elif module in sources:
                    yield name, module, names
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name in sources:
                        yield name, a.name, []


def import_graph(sources: dict[str, str]) -> dict[str, set[str]]:
    """Module → the modules it imports (a package's ``__init__`` and ``__main__`` left out:
    they only gather)."""
    graph = {m: set() for m in sources}
    for src, dst, _ in imports(sources):
        graph[src].add(dst)
    leaves = {m for m in sources if _is_package(m, sources) or m.endswith("__main__")}
    return {m: edges - leaves - {m} for m, edges in graph.items() if m not in leaves}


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


def upward_imports(sources, core="robot", wing="robot.studies"):
    """(importer, imported) where a module of the core imports one of the wing."""
    return sorted((src, dst) for src, dst, _ in imports(sources)
                  if not (src == wing or src.startswith(wing + "."))
                  and (dst == wing or dst.startswith(wing + ".")) and src.startswith(core))


def private_imports(sources):
    """(importer, module, name) for every private name one module imports from another."""
    return sorted((src, dst, n) for src, dst, names in imports(sources) for n in names
                  if n.startswith("_") and not n.startswith("__") and src != dst)


def test_the_checks_find_planted_faults():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None
    planted = {"robot": "", "robot.core": "from .studies.wing import helper\n",
               "robot.studies": "", "robot.studies.wing": "from ..core import _secret\n",
               "robot.other": "def f():\n    from robot.studies import wing\n"}
    assert upward_imports(planted) == [("robot.core", "robot.studies.wing"),
                                       ("robot.other", "robot.studies.wing")]
    assert private_imports(planted) == [("robot.studies.wing", "robot.core", "_secret")]
    assert find_cycle(import_graph(planted)) == ["robot.core", "robot.studies.wing",
                                                  "robot.core"]


@pytest.mark.parametrize("package", ["theory", "robot"])
def test_no_import_cycle(package):
    graph = import_graph(package_sources(package))
    assert graph, f"no modules found in {package}"
    assert find_cycle(graph) is None, f"import cycle in {package}: {find_cycle(graph)}"


def test_the_core_never_imports_the_studies():
    sources = package_sources("robot")
    assert any(m.startswith("robot.studies.") for m in sources)
    assert upward_imports(sources) == []


def test_no_private_name_crosses_a_module():
    sources = {}
    for package in PACKAGES:          # across packages too (paper_figures → robot, …)
        sources.update(package_sources(package))
    assert private_imports(sources) == []


def test_error_dynamics_does_not_import_the_symbolic_laws():
    assert "theory.laws" not in import_graph(package_sources("theory"))["theory.error_dynamics"]


def test_theory_graph_sees_the_lazy_imports():
    # system.py delegates to laws and proofs inside methods: they must count
    assert {"theory.laws", "theory.proofs"} <= \
        import_graph(package_sources("theory"))["theory.system"]
