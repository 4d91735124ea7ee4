"""Timings of the symbolic Theorem 3.3 checks and the counter-example runs.

Run: python benchmarks/bench_theory.py   (prints a table; nothing is asserted)
"""
import time

from theory import untrackable_target
from theory.examples import ALL_EXAMPLES, generic_system
from theory.laws import damped_law

GAINS = {1: (2,), 2: (3, 5), 3: (6, 11, 6)}


def main():
    print(f"{'generic check (n, m, l)':28s} {'build+law+verify [s]':>22s}")
    for case in [(1, 1, 1), (1, 1, 2), (1, 1, 3), (2, 1, 3), (2, 2, 2), (2, 2, 3), (3, 2, 2),
                 (3, 3, 2)]:
        t0 = time.perf_counter()
        sys = generic_system(*case)
        ok = sys.verify_tracking_law(GAINS[case[2]]).holds
        print(f"{str(case):28s} {time.perf_counter() - t0:22.2f}  holds={ok}")
    print(f"\n{'worked example':28s} {'verify [s]':>12s} {'Thm 3.1 run 20 s [s]':>22s}")
    for name, mk in ALL_EXAMPLES.items():
        ex = mk()
        t0 = time.perf_counter()
        ex.system.verify_tracking_law(ex.gains)
        t1 = time.perf_counter()
        law = damped_law(ex.system, ex.gains, {1: (1.5,), 2: (2.5, 1.2), 3: (6, 11, 6)}[
            ex.system.order])
        cx = untrackable_target(ex.system, law, ex.x0, ex.y0, 20.0, ex.parameter_values)
        t2 = time.perf_counter()
        print(f"{name:28s} {t1 - t0:12.2f} {t2 - t1:22.2f}  nfev={cx.integration.nfev}")


if __name__ == "__main__":
    main()
