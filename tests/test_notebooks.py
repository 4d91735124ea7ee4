"""The course notebooks: stored without outputs, and each runs top to bottom in a fresh
kernel (with ZH_NOTEBOOK_FAST=1, which shortens the long horizons)."""
from pathlib import Path

import nbformat
import pytest

nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = sorted((Path(__file__).parent.parent / "notebooks").glob("*.ipynb"))


def test_there_are_five_lessons():
    assert [p.name[:2] for p in NOTEBOOKS] == ["01", "02", "03", "04", "05"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_stored_without_outputs_and_with_exercises(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(c.outputs == [] and c.execution_count is None for c in code), \
        "strip the outputs before committing (see README, Notebooks)"
    exercises = [c for c in nb.cells if c.cell_type == "markdown"
                 and c.source.startswith("### Exercise")]
    solutions = [c for c in code if "solution" in c.metadata.get("tags", [])]
    assert 2 <= len(exercises) <= 4 and len(solutions) == len(exercises)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_runs_top_to_bottom(path, monkeypatch):
    monkeypatch.setenv("ZH_NOTEBOOK_FAST", "1")
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()          # raises CellExecutionError on the first failing cell
