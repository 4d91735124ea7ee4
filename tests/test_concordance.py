"""Every code target and test named in the concordance (docs/concordance.md) exists."""
import importlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _rows():
    table = (ROOT / "docs" / "concordance.md").read_text(encoding="utf-8")
    return [line for line in table.splitlines() if line.startswith("| ") and "`" in line]


def _resolve(dotted):
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ModuleNotFoundError:
            continue
        for attr in parts[cut:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(dotted)


def test_concordance_has_rows():
    assert len(_rows()) >= 10


def test_every_code_target_imports():
    for row in _rows():
        code = row.split("|")[2]
        for target in re.findall(r"`([\w.]+)`", code):
            assert _resolve(target) is not None, target


def test_every_named_test_exists():
    for row in _rows():
        cell = row.split("|")[3]
        for path, name in re.findall(r"`(tests/[\w/]+\.py)::(\w+)`", cell):
            source = (ROOT / path).read_text(encoding="utf-8")
            assert f"def {name}(" in source, f"{path}::{name}"


def test_readme_example_runs(capsys):
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    code = text.split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "True"                       # Theorem 3.3 holds
    assert out[2].startswith("ok ")               # Theorem 3.1 run finished
    assert float(out[2].split()[1]) < 1e-8        # and the error never moved
