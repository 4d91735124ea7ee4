"""`python -m paper_figures [--out DIR] [--only NAME] [--fast]`: regenerate every figure and
the reproduction report."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import matplotlib

FIGURES = ("fig1", "theory")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m paper_figures", description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("paper_figures_output"),
                        help="output folder (default: ./paper_figures_output)")
    parser.add_argument("--only", choices=FIGURES, action="append",
                        help="make only these figure groups (repeatable)")
    parser.add_argument("--fast", action="store_true", help="shorter horizons (for tests)")
    args = parser.parse_args(argv)
    matplotlib.use("Agg")
    from . import fig1_robot, report, theory_figures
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
    if theory_data is not None:
        path = report.write_report(out / "report.md", theory_data)
        print(f"report: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
