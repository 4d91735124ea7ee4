"""`python -m paper_figures [--out DIR] [--only NAME] [--fast] [--all] [--jobs N]
[--no-cache] [--cache-dir DIR] [--no-figures] [--update-readme]`: regenerate every figure,
the CSVs, claims.json and the reproduction report.

The pipeline: the runs, the figures drawn from them, the studies (``--all``), then the
claims and the report. Each call goes to a process pool (``--jobs``, default one per core)
as soon as what it takes is in; each result is kept in an on-disk cache keyed by the code,
the parameters, the backend and the dependencies' versions
(:class:`paper_figures.parallel.RunCache`; ``--no-cache`` bypasses it), and a progress bar
shows on a terminal."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

GROUPS = ("fig1", "robot", "theory", "animation")


def parse(argv):
    parser = argparse.ArgumentParser(prog="python -m paper_figures", description=__doc__)
    add = parser.add_argument
    add("--out", type=Path, default=Path("paper_figures_output"),
        help="output folder (default: ./paper_figures_output)")
    add("--only", choices=GROUPS, action="append", help="make only these groups (repeatable)")
    add("--fast", action="store_true", help="shorter horizons (for tests)")
    add("--all", action="store_true", help="also run the studies (convergence in T, remedies, "
        "other reconstructions; about two minutes)")
    add("--jobs", type=int, default=None,
        help="worker processes (default: one per core; 1: serial, here)")
    add("--no-cache", action="store_true",
        help="compute every run, neither reading nor writing the cache")
    add("--cache-dir", type=Path, default=None,
        help="the run cache (default: $ZH_CACHE_DIR or ~/.cache/zhanghuang-tracking)")
    add("--no-figures", action="store_true", help="compute everything and write the CSVs, "
        "the tables, claims.json and the report, but draw no figure, GIF or 3-D replay")
    add("--update-readme", action="store_true", help="only rewrite the marked blocks of "
        "README.md and docs/*.md from paper_figures/gallery/claims.json, and exit")
    args = parser.parse_args(argv)
    if args.jobs is not None and args.jobs < 1:
        parser.error(f"--jobs must be a positive number of processes, got {args.jobs}")
    return args


def main(argv=None):
    args = parse(argv)
    from .parallel import RunCache, Runner, SerialExecutor, default_executor, start_pool_early
    if args.no_cache and not args.update_readme and args.jobs != 1:
        start_pool_early()    # every run will be computed: the workers' imports start now
    from .readme import GALLERY_JSON, update_documents
    if args.update_readme:
        print(f"the marked blocks of {len(update_documents())} documents (README.md, "
              f"docs/*.md) rewritten from {GALLERY_JSON}")
        return 0
    import matplotlib
    matplotlib.use("Agg")      # this process draws too (the studies' figures, --jobs 1)
    from robot.codegen import cache_root

    from . import (animation, fig1_robot, fig2_position_error, fig3_direction_error,
                   fig_controls, fig_hold_modes, fig_long_horizon, fig_theorem32_robot,
                   report, robot_runs, theory_figures)
    from .style import files_of
    out, wanted, t0, draw = args.out, args.only or GROUPS, time.perf_counter(), not args.no_figures
    out.mkdir(parents=True, exist_ok=True)
    t_final, long_too = (2.0, False) if args.fast else (10.0, args.all)
    executor = SerialExecutor() if args.jobs == 1 else default_executor(args.jobs)
    cache = None if args.no_cache else RunCache(args.cache_dir or cache_root())
    with Runner(executor, cache, desc="runs and figures") as run:
        # the runs (--only animation: the held runs and, with --all, the long ones)
        full = "robot" in wanted
        robot = robot_runs.plan(run, t_final, variants=full, sweep_periods=full,
                                theorem32=full, report_runs=full, mechanism=full,
                                long_runs=t_final >= 10.0 and (full or long_too)) \
            if full or "animation" in wanted else None
        theory = theory_figures.plan(run, args.fast) if "theory" in wanted else None
        # the figures, each drawn once what it shows is in
        drawn = [run.submit(files_of, fig1_robot.make)] if "fig1" in wanted and draw else []
        if "robot" in wanted:
            drawn += [run.submit(files_of, fig.make, robot.results)
                      for fig in (fig2_position_error, fig3_direction_error, fig_controls,
                                  fig_hold_modes, fig_theorem32_robot, fig_long_horizon)
                      if draw]
            run.submit(robot_runs.write_csvs, robot.results, out, here=True)
        if theory is not None and draw:
            drawn.append(run.submit(files_of, theory_figures.draw, theory))
        if "animation" in wanted and draw:
            model = robot.controller.model
            drawn.append(run.submit(files_of, animation.make, robot.runs["torque"], model,
                                    n_frames=100, name="arm_catching", replay=True))
            if long_too:
                drawn.append(run.submit(files_of, animation.make,
                                        robot.long[robot_runs.LONG_RUNS[0]], model,
                                        n_frames=300, name="arm_catching_long"))
    for task in drawn:
        for name, data in task.result().items():
            (out / name).write_bytes(data)
    print(f"runs ({len(run.tasks)} calls, {'cached where unchanged' if cache else 'no cache'}), "
          f"figures and the CSVs: {time.perf_counter() - t0:.1f} s")
    studies = None
    if args.all and not args.fast:
        from .beyond import compute_studies, write_studies
        t1 = time.perf_counter()
        print("studies (--all):")
        studies = compute_studies(executor=executor)
        files = write_studies(studies, out, figures=draw)
        print(f"studies done ({time.perf_counter() - t1:.1f} s); {', '.join(files)} written")
    robot_data = robot.results.result() if "robot" in wanted else None
    theory_data = theory.result() if theory is not None else None
    if robot_data or theory_data or studies:
        now, kept = report.write_claims(out, theory_data, robot_data, studies, args.fast)
        print(f"claims.json and {out / 'report.md'} ({now} claims measured now, {kept} kept "
              f"from {GALLERY_JSON.name})")
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
