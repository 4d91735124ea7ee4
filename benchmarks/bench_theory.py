"""Timings of the symbolic Theorem 3.3 checks and the counter-example runs.

Run: python benchmarks/bench_theory.py   (prints a table; nothing is asserted)

Both paths of ``verify_tracking_law`` in the same run: the fraction-free check (the default
for the corrected (3.8), :mod:`theory.fraction_free`) and the substitution path (the old
one), with the goals of the speed issue beside them. The substitution path is skipped
where it is known to take minutes.
"""
import time

from theory import untrackable_target
from theory.examples import ALL_EXAMPLES, generic_system
from theory.laws import damped_law

GAINS = {1: (2,), 2: (3, 5), 3: (6, 11, 6)}


GOALS = {(1, 1, 1): 1, (1, 1, 2): 1, (1, 1, 3): 1, (2, 1, 3): 1, (2, 2, 2): 1, (2, 2, 3): 1,
         (3, 2, 2): None, (3, 3, 2): 5, (3, 3, 3): 5, (4, 2, 2): 60}
SUBSTITUTION_UP_TO = {(3, 3, 3), (4, 2, 2)}       # minutes by substitution: not timed


def main():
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
        t1 = time.perf_counter()
        ex.system.verify_tracking_law(ex.gains, method="substitution")
        t_sub = time.perf_counter() - t1
        t1 = time.perf_counter()
        law = damped_law(ex.system, ex.gains, {1: (1.5,), 2: (2.5, 1.2), 3: (6, 11, 6)}[
            ex.system.order])
        cx = untrackable_target(ex.system, law, ex.x0, ex.y0, 20.0, ex.parameter_values)
        t2 = time.perf_counter()
        print(f"{name:28s} {t1 - t0 - t_sub:18.2f} {t_sub:17.2f} {t2 - t1:22.2f}  "
              f"nfev={cx.integration.nfev}")


if __name__ == "__main__":
    main()
