"""Every python block of the README and of the pages of docs/ runs, and says what its
comments say."""

import contextlib
import io
import re

import numpy as np
import pytest

from paper_figures.readme import documents

BLOCKS = [(path.name, code) for path in documents()
          for code in re.findall(r"```python\n(.*?)```", path.read_text(encoding="utf-8"),
                                 flags=re.S)]


def run_block(code):
    ns = {"__name__": "readme_example"}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "<README>", "exec"), ns)
    return ns, out.getvalue()


def test_the_readme_has_its_examples():
    assert len(BLOCKS) >= 4


@pytest.mark.parametrize("doc, code", BLOCKS,
                         ids=[f"{doc}-block{i}" for i, (doc, _) in enumerate(BLOCKS)])
def test_readme_block(doc, code):
    ns, printed = run_block(code)
    if "untrackable_target" in ns:            # Using theory/
        assert printed.splitlines()[0] == "True"
        assert ns["cx"].status == "ok" and ns["cx"].max_deviation < 1e-8
    if "from_urdf" in ns:                     # a real arm from its URDF
        assert ns["arm"].dof == 7 and len(ns["arm"].notes) == 2
        assert "prismatic" in ns["arm"].notes[0] and "[ok] reach" in printed
        assert ns["run"].status == "ok"
    if "heavier" in ns:                       # a plant the law does not know
        assert float(printed.strip()) > 0 and np.isfinite(float(printed.strip()))
    if "loop" in ns:                          # python-control
        assert float(printed.strip()) <= 1e-8 * np.abs(ns["x"]).max()
        assert {"theta1", "px", "ex", "d_a", "Q1"} <= set(ns["df"].columns)
