"""`python -m paper_figures [--out DIR] [--only NAME] [--fast]`: regenerate every figure and
the reproduction report."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import matplotlib

FIGURES = ("fig1", "robot", "theory")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m paper_figures", description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("paper_figures_output"),
                        help="output folder (default: ./paper_figures_output)")
    parser.add_argument("--only", choices=FIGURES, action="append",
                        help="make only these figure groups (repeatable)")
    parser.add_argument("--fast", action="store_true", help="shorter horizons (for tests)")
    args = parser.parse_args(argv)
    matplotlib.use("Agg")
    from . import (fig1_robot, fig2_position_error, fig3_direction_error, fig_controls,
                   fig_hold_modes, fig_long_horizon, fig_theorem32_robot, report, robot_runs,
                   theory_figures)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    wanted = args.only or FIGURES
    t0 = time.perf_counter()
    theory_data = None
    if "fig1" in wanted:
        fig1_robot.make(out)
        print(f"fig1_robot written to {out}")
    if "theory" in wanted:
        theory_data = theory_figures.make(out, fast=args.fast)
        print(f"theory figures written to {out} ({time.perf_counter() - t0:.1f} s)")
    robot_data = None
    if "robot" in wanted:
        t1 = time.perf_counter()
        robot_data = robot_runs.compute(t_final=2.0 if args.fast else 10.0)
        fig2_position_error.make(robot_data, out)
        fig3_direction_error.make(robot_data, out)
        fig_controls.make(robot_data, out)
        fig_hold_modes.make(robot_data, out)
        fig_theorem32_robot.make(robot_data, out)
        fig_long_horizon.make(robot_data, out)
        robot_data["runs"]["torque"].write_csv(out / "simulation.csv")
        robot_data["runs"]["acceleration"].write_csv(out / "simulation_hold_acceleration.csv")
        robot_data["runs"]["continuous"].write_csv(out / "simulation_continuous.csv")
        print(f"Figures 2, 3 and simulation.csv written ({time.perf_counter() - t1:.1f} s)")
    if theory_data is not None:
        rows = report.robot_rows(robot_data) if robot_data is not None else ()
        recon = report.reconstruction_rows(robot_data) if robot_data is not None else ()
        path = report.write_report(out / "report.md", theory_data, rows, recon, robot_data)
        print(f"report: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
