"""`python -m paper_figures [--out DIR] [--only NAME] [--fast] [--all] [--jobs N]
[--no-cache] [--cache-dir DIR] [--update-readme]`: regenerate every figure, the CSVs,
claims.json and the reproduction report.

The independent runs go to a process pool (``--jobs``, default one per core), each result
is kept in an on-disk cache keyed by the code, the parameters, the backend and the
dependencies' versions (:class:`paper_figures.parallel.RunCache`; ``--no-cache`` bypasses it),
and a progress bar shows on a terminal."""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import matplotlib

FIGURES = ("fig1", "robot", "theory", "animation")
#: the animation's GIFs: (run it animates, number of frames, file name); the second with --all
ANIMATIONS = (("robot:torque", 100, "arm_catching"),
              ("robot:long:Q held", 300, "arm_catching_long"))
#: rough relative cost of the job kinds (measured once), to start the longest first
COST = {"theorem32": 5.0, "continuous": 5.0, "theorem31": 3.0, "long": 1.5, "sweep": 0.9,
        "choice": 0.5, "torque": 0.4, "grasp": 0.4, "symbolic": 0.6, "acceleration": 0.1}


def _merge_previous(measurements, previous_path):
    """Claims not measured in this run keep their values from ``previous_path`` (the
    committed gallery's claims.json), in registry order."""
    from .claims.registry import from_json
    from .claims import claim_ids
    previous = from_json(previous_path) if Path(previous_path).exists() else {}
    return {i: measurements.get(i, previous.get(i)) for i in claim_ids()
            if i in measurements or i in previous}


def _files(draw) -> dict:
    """Run ``draw(folder)`` in a fresh folder and return what it wrote, ``{name: bytes}``:
    a figure job's result is its files, so the run cache can keep it like any other."""
    import tempfile
    matplotlib.use("Agg")
    with tempfile.TemporaryDirectory(prefix="zh-figures-") as folder:
        draw(Path(folder))
        return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir())}


def _draw(module: str, blob: bytes, **kwargs) -> dict:
    """Draw one figure module's figures from pickled data (a job of the second stage: the
    data may hold closures, so it travels as cloudpickle bytes)."""
    import importlib
    import pickle
    return _files(lambda folder: importlib.import_module(module).make(pickle.loads(blob),
                                                                      folder, **kwargs))


def _animate(result, model, n_frames: int, name: str) -> dict:
    from .animation import make
    # the main animation gets its 3-D replay beside the GIF
    replay = name == ANIMATIONS[0][2]
    return _files(lambda folder: make(result, model, folder, n_frames, name, replay))


def _draw_theory(blob: bytes) -> dict:
    import pickle

    from .theory_figures import make
    return _files(lambda folder: make(folder, data=pickle.loads(blob)))


def _draw_fig1() -> dict:
    from . import fig1_robot
    return _files(fig1_robot.make)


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
    parser.add_argument("--jobs", type=int, default=None,
                        help="worker processes (default: one per core; 1: serial, here)")
    parser.add_argument("--no-cache", action="store_true",
                        help="compute every run, neither reading nor writing the cache")
    parser.add_argument("--cache-dir", type=Path, default=None,
                        help="the run cache (default: $ZH_CACHE_DIR or "
                             "~/.cache/zhanghuang-tracking)")
    parser.add_argument("--update-readme", action="store_true",
                        help="only rewrite the marked blocks of README.md and docs/*.md "
                             "from paper_figures/gallery/claims.json, and exit")
    args = parser.parse_args(argv)
    if args.no_cache and not args.update_readme and args.jobs != 1:
        # every run will be computed, by workers forked from a fresh forkserver
        # (paper_figures.parallel.pool_context): started now, it imports the packages while this
        # process imports the figures (with a cache it starts only if a run is missing)
        from .parallel import start_pool_early
        start_pool_early()
    from .readme import GALLERY_JSON, update_documents
    if args.update_readme:
        docs = update_documents()
        print(f"the marked blocks of {len(docs)} documents (README.md, docs/*.md) "
              f"rewritten from {GALLERY_JSON}")
        return 0
    matplotlib.use("Agg")
    from .claims.registry import evaluate, to_json
    from . import (fig2_position_error, fig3_direction_error, fig_controls,
                   fig_hold_modes, fig_long_horizon, fig_theorem32_robot, report, robot_runs,
                   theory_figures)
    from .claims import CLAIMS, Results
    from .parallel import Job, RunCache, SerialExecutor, default_executor, run_jobs
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    wanted = args.only or FIGURES
    if args.jobs is not None and args.jobs < 1:
        parser.error(f"--jobs must be a positive number of processes, got {args.jobs}")
    executor = SerialExecutor() if args.jobs == 1 else default_executor(args.jobs)
    from robot.codegen import cache_root
    cache = None if args.no_cache else RunCache(args.cache_dir or cache_root())
    t0 = time.perf_counter()
    theory_data = robot_data = studies = None
    t_final = 2.0 if args.fast else 10.0
    import cloudpickle
    todo = (robot_runs.jobs(t_final) if "robot" in wanted else []) + \
        (theory_figures.jobs(args.fast) if "theory" in wanted else [])
    animations = [a for a in ANIMATIONS[:2 if args.all and not args.fast else 1]
                  if "animation" in wanted]
    if animations and "robot" not in wanted:       # --only animation: just the runs it needs
        todo += [j for j in robot_runs.jobs(t_final)
                 if j.name in {run for run, _, _ in animations}]
    # longest first (the pool starts jobs in order): a shorter makespan on few cores
    todo.sort(key=lambda j: -COST.get(j.name.split(":")[1], 1.0))
    if "fig1" in wanted:
        todo.append(Job("draw:fig1", _draw_fig1))
    theory_names = {j.name for j in todo if j.name.startswith("theory:")}
    # the robot group's figures wait for all its runs (not for the animation's alone)
    robot_names = {j.name for j in todo if j.name.startswith("robot:")} \
        if "robot" in wanted else set()
    ctrl = next((j.args[0] for j in todo if j.name == "robot:torque"), None)
    held = {"robot:torque", "robot:acceleration"}
    made = {}

    def then(name, res):
        """Start what a finished job unblocks: ΔD per period once both held runs are in,
        each group's figures once its runs are in, an animation once its run is in."""
        new = [Job(f"draw:animation:{file}", _animate, (res[name], ctrl.model, n, file))
               for run, n, file in animations if run == name]
        if robot_names and name in held and held <= res.keys() and "budgets" not in made:
            made["budgets"] = True
            new += robot_runs.budget_jobs(ctrl, {h: res[f"robot:{h}"] for h in
                                                 ("torque", "acceleration")})
        if name in theory_names and theory_names <= res.keys() and "theory" not in made:
            made["theory"] = theory_figures.assemble(res)
            new.append(Job("draw:theory", _draw_theory, (cloudpickle.dumps(made["theory"]),)))
        if name in robot_names and robot_names <= res.keys() and "robot" not in made:
            data = made["robot"] = robot_runs.assemble(ctrl, t_final, res, {})
            blob = cloudpickle.dumps(data)
            new += [Job(f"draw:{fig.__name__}", _draw, (fig.__name__, blob))
                    for fig in (fig2_position_error, fig3_direction_error, fig_controls,
                                fig_hold_modes, fig_theorem32_robot, fig_long_horizon)]
            for key, file in (("torque", "simulation.csv"),
                              ("acceleration", "simulation_hold_acceleration.csv"),
                              ("continuous", "simulation_continuous.csv")):
                data.runs[key].write_csv(out / file)
        return new

    results = run_jobs(todo, executor, cache, desc="runs and figures", then=then)
    for name, files in results.items():             # the figures' files, drawn or cached
        if name.startswith("draw:"):
            for file, data in files.items():
                (out / file).write_bytes(data)
    theory_data = made.get("theory")
    if "robot" in wanted:
        robot_data = dataclasses.replace(made["robot"], budgets={
            h: results[f"robot:budget:{h}"] for h in ("torque", "acceleration")})
    print(f"runs ({len(results)} jobs, {'cached where unchanged' if cache else 'no cache'}), "
          f"figures and the CSVs: {time.perf_counter() - t0:.1f} s")
    if args.all and not args.fast:
        from .beyond import compute_studies
        t1 = time.perf_counter()
        print("studies (--all):")
        studies = compute_studies(executor=executor)
        from . import comparison
        comparison.make(studies["comparison"], out)
        imported = studies[f"comparison_{comparison.IMPORTED_ARM}"]
        comparison.make(imported, out, f"comparison_{comparison.IMPORTED_ARM}")
        comparison.write_table(studies["comparison"], out / "comparison.md", imported)
        from .beyond import imperfection_table
        (out / "imperfections.md").write_text(
            "# The paper's law under imperfections (Q held, T = 0.05 s, 10 s)\n\n"
            + "\n".join(imperfection_table(studies["degradation"]["imperfections"])) + "\n",
            encoding="utf-8")
        from .beyond import robustness_table
        rb = studies["robustness"]
        (out / "robustness.md").write_text(
            "# Every imperfection on five laws (Q held, T = 0.05 s, 10 s)\n\n"
            f"A: the worst ‖p* − p‖ over the last 2 s below {rb['bound']:g} m (the package's "
            f"Fig. 2 bound); R: at most {rb['factor']:g} × the same law's nominal run; a run "
            "that stops fails both.\n\n"
            + "\n".join(robustness_table(rb)) + "\n", encoding="utf-8")
        from .claims.reproducibility import DOCUMENTS, load_record, round_document
        tables = load_record(part="documents")
        for name in DOCUMENTS:        # each number with the digits its spread supports
            path = out / name
            path.write_text(round_document(path.read_text(encoding="utf-8"),
                                           tables.get(name)), encoding="utf-8")
        print(f"studies done ({time.perf_counter() - t1:.1f} s); comparison.png, "
              f"comparison.md, imperfections.md and robustness.md written")
    groups = {g for g, d in (("theory", theory_data), ("robot", robot_data), ("all", studies))
              if d is not None}
    if groups:
        measured = evaluate(CLAIMS, Results(theory_data, robot_data, studies), groups)
        # a --fast run measures other horizons: it never borrows the gallery's values
        merged = measured if args.fast else _merge_previous(measured, GALLERY_JSON)
        # each value's kind and tolerance, measured (python -m
        # paper_figures.claims.reproducibility), and what computed it
        from .claims.reproducibility import annotate, environment, load_record
        merged = annotate(merged, {} if args.fast else load_record())
        to_json(merged, out / "claims.json", environment=environment())
        path = report.write_report(out / "report.md", merged)
        print(f"claims.json and {path} ({len(measured)} claims measured now, "
              f"{len(merged) - len(measured)} kept from {GALLERY_JSON.name})")
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
