"""`python -m paper_figures [--out DIR] [--only NAME] [--fast] [--all] [--update-readme]`:
regenerate every figure, the CSVs, claims.json and the reproduction report."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import matplotlib

FIGURES = ("fig1", "robot", "theory")


def _merge_previous(measurements, previous_path):
    """Claims not measured in this run keep their values from ``previous_path`` (the
    committed gallery's claims.json), in registry order."""
    from theory.claims import from_json
    from .claims import claim_ids
    previous = from_json(previous_path) if Path(previous_path).exists() else {}
    return {i: measurements.get(i, previous.get(i)) for i in claim_ids()
            if i in measurements or i in previous}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m paper_figures", description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("paper_figures_output"),
                        help="output folder (default: ./paper_figures_output)")
    parser.add_argument("--only", choices=FIGURES, action="append",
                        help="make only these figure groups (repeatable)")
    parser.add_argument("--fast", action="store_true", help="shorter horizons (for tests)")
    parser.add_argument("--all", action="store_true",
                        help="also run the studies (convergence in T, remedies, other "
                             "reconstructions; about two minutes)")
    parser.add_argument("--update-readme", action="store_true",
                        help="only rewrite README.md's marked blocks from "
                             "paper_figures/gallery/claims.json, and exit")
    args = parser.parse_args(argv)
    from .readme import GALLERY_JSON, update_readme
    if args.update_readme:
        update_readme()
        print(f"README.md blocks rewritten from {GALLERY_JSON}")
        return 0
    matplotlib.use("Agg")
    from theory.claims import evaluate, to_json
    from . import (fig1_robot, fig2_position_error, fig3_direction_error, fig_controls,
                   fig_hold_modes, fig_long_horizon, fig_theorem32_robot, report, robot_runs,
                   theory_figures)
    from .claims import CLAIMS, Results
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    wanted = args.only or FIGURES
    t0 = time.perf_counter()
    theory_data = robot_data = studies = None
    if "fig1" in wanted:
        fig1_robot.make(out)
        print(f"fig1_robot written to {out}")
    if "theory" in wanted:
        theory_data = theory_figures.make(out, fast=args.fast)
        print(f"theory figures and symbolic checks ({time.perf_counter() - t0:.1f} s)")
    if "robot" in wanted:
        t1 = time.perf_counter()
        robot_data = robot_runs.compute(t_final=2.0 if args.fast else 10.0)
        for fig in (fig2_position_error, fig3_direction_error, fig_controls, fig_hold_modes,
                    fig_theorem32_robot, fig_long_horizon):
            fig.make(robot_data, out)
        for key, name in (("torque", "simulation.csv"),
                          ("acceleration", "simulation_hold_acceleration.csv"),
                          ("continuous", "simulation_continuous.csv")):
            robot_data.runs[key].write_csv(out / name)
        print(f"robot runs, Figures 2, 3 and the CSVs ({time.perf_counter() - t1:.1f} s)")
    if args.all and not args.fast:
        from .studies import compute_studies
        t1 = time.perf_counter()
        print("studies (--all):")
        studies = compute_studies()
        print(f"studies done ({time.perf_counter() - t1:.1f} s)")
    groups = {g for g, d in (("theory", theory_data), ("robot", robot_data), ("all", studies))
              if d is not None}
    if groups:
        measured = evaluate(CLAIMS, Results(theory_data, robot_data, studies), groups)
        # a --fast run measures other horizons: it never borrows the gallery's values
        merged = measured if args.fast else _merge_previous(measured, GALLERY_JSON)
        to_json(merged, out / "claims.json")
        path = report.write_report(out / "report.md", merged)
        print(f"claims.json and {path} ({len(measured)} claims measured now, "
              f"{len(merged) - len(measured)} kept from {GALLERY_JSON.name})")
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
