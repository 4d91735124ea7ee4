"""The main command writes the figures and a report whose numbers come from the runs."""
import re

import numpy as np
from types import SimpleNamespace

from paper_figures.__main__ import main


def test_main_command_writes_figures_and_report(tmp_path):
    assert main(["--out", str(tmp_path), "--fast"]) == 0
    for name in ("fig1_robot", "fig2_position_error", "fig3_direction_error",
                 "controls_and_joint_speeds", "hold_modes", "theorem32_robot",
                 "theory_counterexamples", "theory_error_dynamics"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
        pdf = (tmp_path / f"{name}.pdf").read_bytes()
        assert pdf.startswith(b"%PDF") and b"CreationDate" not in pdf
    report = (tmp_path / "report.md").read_text()
    # the Theorem 3.2 rows report inf ‖e‖ / a of the independent solve (a = 2 l2 = 1.2 m on the
    # two-link arm, 2l = 1 m on the robot) and the construction's own infimum in the detail
    ratio = float(re.search(r"inf ‖y − y\*‖ / a in an independent solve: \*\*([0-9.]+)\*\*",
                            report).group(1))
    assert abs(ratio - 1.0) < 1e-8
    own = float(re.search(r"the construction's own infimum ([0-9.]+) m; the full law \(3\.8\)",
                          report).group(1))
    assert abs(own - 1.2) < 1e-9
    ratio = float(re.search(r"p\* = p\(θ̃ \+ Δ\): \*\*([0-9.]+)\*\*", report).group(1))
    assert abs(ratio - 1.0) < 1e-8
    # every table row has as many cells as its header (no stray "|" inside a cell)
    for table in re.findall(r"((?:^\|.*\n)+)", report, flags=re.M):
        rows = table.splitlines()
        cells = [len(re.split(r"(?<!\\)\|", r)) for r in rows]
        assert len(set(cells)) == 1, rows[0]
    # claims.json holds what the report shows
    from paper_figures.claims.registry import from_json
    ms = from_json(tmp_path / "claims.json")
    assert ms["theorem32_two_link"].verdict == "holds" and ms["fig3_torque"].value is None
    # --no-figures (the runs now from the session's cache): the same CSVs and claims, and
    # no figure, GIF or 3-D replay
    bare = tmp_path / "bare"
    assert main(["--out", str(bare), "--fast", "--no-figures"]) == 0
    drawn = {p.suffix for p in tmp_path.iterdir()} & {".png", ".pdf", ".gif", ".html"}
    assert drawn and not {p.suffix for p in bare.iterdir()} & drawn
    for name in ("simulation.csv", "report.md"):
        assert (bare / name).read_bytes() == (tmp_path / name).read_bytes(), name
    assert from_json(bare / "claims.json") == ms


def test_simulation_csv_columns_and_determinism(tmp_path):
    from robot.results import CSV_COLUMNS
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        assert main(["--out", str(out), "--fast", "--only", "robot"]) == 0
    text = (a / "simulation.csv").read_text()
    assert text.splitlines()[0] == ",".join(CSV_COLUMNS)
    assert len(text.splitlines()) == 1 + 41          # t = 0, 0.05, …, 2.0
    assert text == (b / "simulation.csv").read_text()
    cont = (a / "simulation_continuous.csv").read_text().splitlines()
    assert cont[0] == ",".join(CSV_COLUMNS) and len(cont) == 1 + 41


def test_long_horizon_figure(tmp_path):
    """The long-horizon figure (made only by the full run) from two short runs."""
    from paper_figures import fig_long_horizon
    from robot.controller import VelocityAccelerationController
    from robot.model import paper_robot
    from robot.simulate import simulate
    ctrl = VelocityAccelerationController(paper_robot())
    data = SimpleNamespace(long={"θ̈ held": simulate(ctrl, 0.5, hold="acceleration"),
                                 "Q held": simulate(ctrl, 0.5, hold="torque")})
    paths = fig_long_horizon.make(data, tmp_path)
    assert [p.name for p in paths] == ["long_horizon.png", "long_horizon.pdf"]
    assert fig_long_horizon.make(SimpleNamespace(long={}), tmp_path / "none") == []


def test_fig1_box_holds_everything_drawn():
    from paper_figures.fig1_robot import compute
    d = compute()
    drawn = np.vstack([d["chain"], d["p"] + d["n"], d["circle"]])
    lo, hi = d["limits"][:, 0], d["limits"][:, 1]
    assert np.all(drawn >= lo) and np.all(drawn <= hi)
    assert d["p"][0] > 4.5          # the arm at θ0 reaches beyond the circle's x range
