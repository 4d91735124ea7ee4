"""Mutation testing of the functions that turn a run into a claim's value:
``python tests/mutate.py [--jobs N] [--only NAME] [--out FILE]``.

Each mutant changes one operator, name or number inside one target function (a comparison
turned (< ↔ ≤, > ↔ ≥, == ↔ !=, in ↔ not in), an arithmetic operator swapped, max ↔ min,
argmax ↔ argmin, any ↔ all, and ↔ or, a `not` dropped, a number moved); the file is written
into a scratch copy of the package and the target's own test files run there (pytest -x). A
mutant the tests fail on is killed; one they pass is a survivor, listed with its place so that
it can be read and either tested or explained (``docs/testing.md``).

Not mutmut: mutmut 3 found no test covering the mutated code in this repository's flat
layout (three top-level packages, no src/), so the score here is this script's; its rules are
the usual mutation operators, a subset of mutmut's.
"""
from __future__ import annotations

import argparse
import ast
import concurrent.futures as cf
import copy
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: (file, functions, the test files that check them)
TARGETS = [
    ("robot/studies/metrics.py",
     ["late_direction_error", "time_to_grasp", "kept_fraction", "accuracy", "approach"],
     ["tests/test_measures.py"]),
    ("robot/studies/mechanism.py", ["excursions"], ["tests/test_measures.py"]),
    ("robot/studies/robustness.py", ["losses"], ["tests/test_measures.py"]),
    ("robot/studies/degradation.py", ["tracking_lost"], ["tests/test_measures.py"]),
    ("paper_figures/claims/paper.py",
     ["constant_error_deviation", "bound_ratio", "_feedforward_decay", "_approach",
      "_late_max", "_excursions"], ["tests/test_measures.py"]),
    ("paper_figures/claims/reproducibility.py",
     ["_integer_near", "classify", "number_digits", "round_numbers", "first_differing_digit",
      "disagreement", "compare", "annotate", "document_digits", "round_document"],
     ["tests/test_reproducibility.py"]),
    ("robot/law.py", ["position_law", "direction_drift", "gripper_law"],
     ["tests/test_law.py"]),
    ("robot/controller.py", ["compiles_its_law", "papers_rules", "_changed_rules"],
     ["tests/test_variants.py", "tests/test_compiled_law.py"]),
    ("robot/studies/alternatives.py", ["gains", "acceleration", "_blend", "_ik_rates"],
     ["tests/test_alternatives.py"]),
    ("paper_figures/claims/registry.py",
     ["verdict", "supported_digits", "significant_digits", "shorten", "shorten_against",
      "format_against"], ["tests/test_reproducibility.py", "tests/test_claims.py"]),
]

COMPARE = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt,
           ast.Eq: ast.NotEq, ast.NotEq: ast.Eq, ast.In: ast.NotIn, ast.NotIn: ast.In,
           ast.Is: ast.IsNot, ast.IsNot: ast.Is}
BINOP = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult,
         ast.FloorDiv: ast.Div, ast.Pow: ast.Mult}
NAMES = {"max": "min", "min": "max", "argmax": "argmin", "argmin": "argmax", "any": "all",
         "all": "any", "nonzero": "flatnonzero"}


def _sites(func: ast.AST):
    """Every (node path, description, mutate) inside ``func``; ``mutate(node)`` changes
    the node in place. Docstrings and f-string texts are left alone."""
    doc = func.body[0] if func.body and isinstance(func.body[0], ast.Expr) and \
        isinstance(getattr(func.body[0], "value", None), ast.Constant) else None
    for node in ast.walk(func):
        if node is doc:
            continue
        line = getattr(node, "lineno", None)
        if isinstance(node, ast.Compare):
            for i, op in enumerate(node.ops):
                if type(op) in COMPARE:
                    new = COMPARE[type(op)]
                    yield node, line, f"{type(op).__name__} → {new.__name__}", \
                        lambda n, i=i, new=new: n.ops.__setitem__(i, new())
        elif isinstance(node, ast.BinOp) and type(node.op) in BINOP:
            new = BINOP[type(node.op)]
            yield node, line, f"{type(node.op).__name__} → {new.__name__}", \
                lambda n, new=new: setattr(n, "op", new())
        elif isinstance(node, ast.BoolOp):
            new = ast.Or if isinstance(node.op, ast.And) else ast.And
            yield node, line, f"{type(node.op).__name__} → {new.__name__}", \
                lambda n, new=new: setattr(n, "op", new())
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.Not, ast.USub)):
            yield node, line, f"drop {type(node.op).__name__}", None       # handled below
        elif isinstance(node, ast.Name) and node.id in NAMES:
            yield node, line, f"{node.id} → {NAMES[node.id]}", \
                lambda n: setattr(n, "id", NAMES[n.id])
        elif isinstance(node, ast.Attribute) and node.attr in NAMES:
            yield node, line, f".{node.attr} → .{NAMES[node.attr]}", \
                lambda n: setattr(n, "attr", NAMES[n.attr])
        elif isinstance(node, ast.Constant) and type(node.value) in (int, float) \
                and not isinstance(node.value, bool):
            v = node.value
            new = v + 1 if isinstance(v, int) else (v * 1.5 if v else 1.0)
            yield node, line, f"{v!r} → {new!r}", lambda n, new=new: setattr(n, "value", new)
        elif isinstance(node, ast.Constant) and isinstance(node.value, bool):
            yield node, line, f"{node.value} → {not node.value}", \
                lambda n: setattr(n, "value", not n.value)


class _DropUnary(ast.NodeTransformer):
    def __init__(self, target):
        self.target = target

    def visit_UnaryOp(self, node):
        self.generic_visit(node)
        return node.operand if node is self.target else node


def mutants(path: Path, functions):
    """``(function, line, description, source)`` for every mutant of ``functions`` in
    ``path`` (the module re-written by :func:`ast.unparse`, one change each)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    defs = {n.name: n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef,
                                                                   ast.AsyncFunctionDef))}
    for name in functions:
        func = defs[name]
        inside_fstring = {id(n) for j in ast.walk(func) if isinstance(j, ast.JoinedStr)
                          for n in ast.walk(j)}
        for k, (node, line, what, change) in enumerate(list(_sites(func))):
            if id(node) in inside_fstring and not isinstance(node, ast.FormattedValue):
                if isinstance(node, ast.Constant):
                    continue
            twin = copy.deepcopy(tree)
            tdefs = {n.name: n for n in ast.walk(twin) if isinstance(n, (ast.FunctionDef,
                                                                         ast.AsyncFunctionDef))}
            tnode = list(_sites(tdefs[name]))[k][0]
            if change is None:
                _DropUnary(tnode).visit(twin)
            else:
                change(tnode)
            yield name, line, what, ast.unparse(twin)


def _run(job):
    """Write one mutant into a worker's scratch copy and run its tests there."""
    work, rel, source, tests, timeout = job
    target = Path(work) / rel
    original = target.read_text(encoding="utf-8")
    target.write_text(source, encoding="utf-8")
    try:
        done = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-n", "0", "-p",
                               "no:cacheprovider", "-m", "not slow", *tests], cwd=work,
                              env={**os.environ, "PYTHONPATH": work, "MPLBACKEND": "Agg"},
                              capture_output=True, text=True, timeout=timeout)
        return "killed" if done.returncode != 0 else "survived"
    except subprocess.TimeoutExpired:
        return "killed (time-out)"
    finally:
        target.write_text(original, encoding="utf-8")


def _scratch(n):
    folders = []
    for i in range(n):
        d = Path(tempfile.mkdtemp(prefix=f"zh-mutate-{i}-"))
        for part in ("theory", "robot", "paper_figures", "tests", "notebooks", "docs",
                     "README.md", "pyproject.toml"):
            src = ROOT / part
            (shutil.copytree(src, d / part, ignore=shutil.ignore_patterns("__pycache__"))
             if src.is_dir() else shutil.copy2(src, d / part))
        folders.append(str(d))
    return folders


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--only", action="append", help="only these functions (repeatable)")
    parser.add_argument("--out", type=Path, default=None, help="write the results as JSON")
    parser.add_argument("--timeout", type=float, default=300.0)
    args = parser.parse_args(argv)
    folders = _scratch(args.jobs)
    try:
        todo = []
        for rel, functions, tests in TARGETS:
            chosen = [f for f in functions if not args.only or f in args.only]
            for name, line, what, source in mutants(ROOT / rel, chosen):
                todo.append((rel, name, line, what, source, tests))
        print(f"{len(todo)} mutants in {len({(t[0], t[1]) for t in todo})} functions",
              flush=True)
        for rel, _, tests in TARGETS:      # the re-written, unmutated file must pass
            plain = ast.unparse(ast.parse((ROOT / rel).read_text(encoding="utf-8")))
            if _run((folders[0], rel, plain, tests, args.timeout)) != "survived":
                raise SystemExit(f"{rel} as re-written by ast.unparse fails its own tests "
                                 f"{tests}: fix that first")
        t0 = time.perf_counter()
        results = [None] * len(todo)
        with cf.ThreadPoolExecutor(args.jobs) as pool:
            futures = {}
            free = list(folders)
            pending = list(enumerate(todo))
            while pending or futures:
                while pending and free:
                    i, (rel, name, line, what, source, tests) = pending.pop(0)
                    work = free.pop()
                    futures[pool.submit(_run, (work, rel, source, tests, args.timeout))] = \
                        (i, work)
                done, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
                for fut in done:
                    i, work = futures.pop(fut)
                    free.append(work)
                    results[i] = fut.result()
        rows = [dict(file=t[0], function=t[1], line=t[2], change=t[3], outcome=r)
                for t, r in zip(todo, results)]
        killed = sum(r["outcome"].startswith("killed") for r in rows)
        print(f"killed {killed} of {len(rows)} ({100 * killed / max(1, len(rows)):.1f} %) in "
              f"{time.perf_counter() - t0:.0f} s")
        for r in rows:
            if r["outcome"] == "survived":
                print(f"  survived: {r['file']}:{r['line']} {r['function']}: {r['change']}")
        if args.out:
            args.out.write_text(json.dumps(rows, indent=1, ensure_ascii=False) + "\n",
                                encoding="utf-8")
        return 0
    finally:
        for d in folders:
            shutil.rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
