"""Timings of the symbolic Theorem 3.3 checks and the counter-example runs.

Run: python benchmarks/bench_theory.py [--slow]   (prints tables; nothing is asserted)

Both paths of ``verify_tracking_law`` in the same run: the fraction-free check (the default
for the corrected (3.8), :mod:`theory.fraction_free`) and the substitution path (the old
one), with the goals of the speed issue beside them. The substitution path is skipped
where it is known to take minutes.
"""
import argparse
import time

from theory import untrackable_target
from theory.examples import ALL_EXAMPLES, generic_system, planar_arm
from theory.identity_test import identity_test
from theory.laws import damped_law

from robot.model import paper_robot
from robot.tracking_system import sub_arm, symbolic_arm_system

GAINS = {1: (2,), 2: (3, 5), 3: (6, 11, 6)}


GOALS = {(1, 1, 1): 1, (1, 1, 2): 1, (1, 1, 3): 1, (2, 1, 3): 1, (2, 2, 2): 1, (2, 2, 3): 1,
         (3, 2, 2): None, (3, 3, 2): 5, (3, 3, 3): 5, (4, 2, 2): 60}
SUBSTITUTION_UP_TO = {(3, 3, 3), (4, 2, 2)}       # minutes by substitution: not timed
SLOW_SUBSTITUTION = {"planar_arm", "spatial_arm"}  # minutes (3.6 min for the planar arm)
ARM_GOAL = 2.0                                     # s, the three-link arms
REACH = (2, 3, 4, 5)                               # planar arms of n links, real dynamics
IDENTITY_UP_TO = 4                                 # 3 min at n = 5
PAPER_JOINTS = (3,)                                # the paper's arm cut after joint k
PAPER_JOINTS_SLOW = (4,)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slow", action="store_true",
                        help="also time the substitution path where it takes minutes")
    args = parser.parse_args(argv)
    print(f"{'generic check (n, m, l)':24s} {'build [s]':>10s} {'fraction-free [s]':>18s} "
          f"{'substitution [s]':>17s} {'goal [s]':>9s}")
    for case, goal in GOALS.items():
        t0 = time.perf_counter()
        sys = generic_system(*case)
        build = time.perf_counter() - t0
        gains = GAINS[case[2]]
        t0 = time.perf_counter()
        ff = sys.verify_tracking_law(gains, method="fraction_free")
        t_ff = time.perf_counter() - t0
        if case in SUBSTITUTION_UP_TO:
            sub = "skipped"
        else:
            t0 = time.perf_counter()
            ok = sys.verify_tracking_law(gains, method="substitution").holds
            sub = f"{time.perf_counter() - t0:.2f}" + ("" if ok else " FAILS")
        print(f"{str(case):24s} {build:10.2f} {t_ff:18.2f} {sub:>17s} "
              f"{'—' if goal is None else goal:>9}  holds={ff.holds}")
    print(f"\n{'worked example':28s} {'fraction-free [s]':>18s} {'substitution [s]':>17s} "
          f"{'Thm 3.1 run 20 s [s]':>22s}")
    for name, mk in ALL_EXAMPLES.items():
        ex = mk()
        t0 = time.perf_counter()
        ex.system.verify_tracking_law(ex.gains)
        t_ff = time.perf_counter() - t0
        if name in SLOW_SUBSTITUTION and not args.slow:
            t_sub = "skipped"
        else:
            t1 = time.perf_counter()
            ex.system.verify_tracking_law(ex.gains, method="substitution")
            t_sub = f"{time.perf_counter() - t1:.2f}"
        t1 = time.perf_counter()
        law = damped_law(ex.system, ex.gains, {1: (1.5,), 2: (2.5, 1.2), 3: (6, 11, 6)}[
            ex.system.order])
        cx = untrackable_target(ex.system, law, ex.x0, ex.y0, 20.0, ex.parameter_values)
        t2 = time.perf_counter()
        print(f"{name:28s} {t_ff:18.2f} {t_sub:>17s} {t2 - t1:22.2f}  "
              f"nfev={cx.integration.nfev}")
    print(f"\nplanar arm, real dynamics (4.1): how far the check reaches (goal at n = 3: "
          f"{ARM_GOAL} s)")
    print(f"{'n':>3s} {'build [s]':>10s} {'fraction-free [s]':>18s} "
          f"{'identity test [s]':>18s} {'degree bound':>13s} {'failure prob.':>14s}")
    for n in REACH:
        t0 = time.perf_counter()
        ex = planar_arm(n)
        t1 = time.perf_counter()
        proof = ex.system.verify_tracking_law(ex.gains)
        t2 = time.perf_counter()
        if n > IDENTITY_UP_TO and not args.slow:
            print(f"{n:3d} {t1 - t0:10.2f} {t2 - t1:18.2f} {'skipped':>18s}  holds={proof.holds}")
            continue
        test = identity_test(ex.system, ex.gains)
        t3 = time.perf_counter()
        print(f"{n:3d} {t1 - t0:10.2f} {t2 - t1:18.2f} {t3 - t2:18.2f} {test.degree_bound:13d} "
              f"{test.failure_probability:14.1e}  holds={proof.holds and test.holds}")
    print("\nthe paper's arm cut after joint k (rigid links, full inertias; robot.codegen's "
          "programs)")
    print(f"{'k':>3s} {'build [s]':>10s} {'fraction-free [s]':>18s}")
    for k in PAPER_JOINTS + (PAPER_JOINTS_SLOW if args.slow else ()):
        t0 = time.perf_counter()
        system = symbolic_arm_system(sub_arm(paper_robot(), k))
        t1 = time.perf_counter()
        proof = system.verify_tracking_law((3, 2))
        t2 = time.perf_counter()
        print(f"{k:3d} {t1 - t0:10.2f} {t2 - t1:18.2f}  holds={proof.holds}")


if __name__ == "__main__":
    main()
