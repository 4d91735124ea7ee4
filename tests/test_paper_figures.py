"""The main command writes the figures and a report whose numbers come from the runs."""
import re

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
    assert "MISMATCH" not in report
    # the Theorem 3.2 row reports the infimum, which must equal 2 l2 = 1.2
    inf = float(re.search(r"inf ‖y − y\*‖ = ([0-9.]+)", report).group(1))
    assert abs(inf - 1.2) < 1e-9
    # the robot's Theorem 3.2 row: 2l = 1 m for the reconstruction
    inf = float(re.search(r"inf ‖p\* − p‖ = ([0-9.]+)", report).group(1))
    assert abs(inf - 1.0) < 1e-9
    # every table row has four cells (no stray "|" inside a cell)
    main_table, recon = report.split("## What depends")
    rows = [ln for ln in main_table.splitlines() if ln.startswith("|")]
    assert rows and all(ln.count("|") == 5 for ln in rows)
    rows = [ln for ln in recon.splitlines() if ln.startswith("|")]
    assert len(rows) > 5 and all(ln.count("|") == 4 for ln in rows)


def test_simulation_csv_columns_and_determinism(tmp_path):
    from robot.simulate import CSV_COLUMNS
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
    data = {"long": {"θ̈ held": simulate(ctrl, 0.5, hold="acceleration"),
                     "Q held": simulate(ctrl, 0.5, hold="torque")}}
    paths = fig_long_horizon.make(data, tmp_path)
    assert [p.name for p in paths] == ["long_horizon.png", "long_horizon.pdf"]
    assert fig_long_horizon.make({"long": {}}, tmp_path / "none") == []
