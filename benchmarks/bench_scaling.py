"""How the generated dynamics scale with the chain's length (prints numbers, draws a figure).

Run: python benchmarks/bench_scaling.py [--out DIR] [--sizes 6 12 24 32]

For random chains (robot.model.random_arm, the same code path as the paper's arm) of N
joints: code-generation time, program size, and per-call times of the generated mass
matrix + bias (one call gives both), the plant's forward dynamics (A, B and a solve) and
the generated articulated-body algorithm (benchmarks/generated_aba.py), pure Python and
LLVM (the plant's two candidates as medians of interleaved rounds), beside Pinocchio's
CRBA, RNEA and ABA on the same arm's URDF. The fitted slopes of log time against log N are
printed. Nothing is asserted.
"""
import argparse
import time
from pathlib import Path

import numpy as np


def per_call(fn, budget=0.3):
    fn()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < budget:
        fn()
        n += 1
    return (time.perf_counter() - t0) / n * 1e6


def interleaved(fns, rounds=7, budget=0.05):
    """Medians of per-call times (µs) of ``fns`` measured in turn, ``rounds`` times, so the
    machine's drift falls on all of them alike (the ABA against A, B and a solve)."""
    times = [[] for _ in fns]
    for _ in range(rounds):
        for t, fn in zip(times, fns):
            t.append(per_call(fn, budget))
    return [float(np.median(t)) for t in times]


def measure(N):
    import generated_aba
    from robot import codegen
    from robot.model import random_arm
    from robot.urdf import to_urdf
    m = random_arm(N, seed=N)
    rng = np.random.default_rng(N)
    th, dth, Q = rng.normal(size=(3, N))
    codegen._CACHE.clear()
    generated_aba.CACHE.clear()
    t0 = time.perf_counter()
    gen = codegen.compiled_dynamics(m, "python")
    row = {"N": N, "generation [s]": time.perf_counter() - t0, "lines": gen.n_lines,
           "A, B python [µs]": per_call(lambda: gen.mass_and_bias(th, dth))}
    t0 = time.perf_counter()
    aba = generated_aba.compiled_forward(m, "python")
    row["ABA generation [s]"] = time.perf_counter() - t0
    row["ABA lines"] = aba.n_lines
    row["FD python [µs]"], row["ABA python [µs]"] = interleaved(
        [lambda: gen.forward_dynamics_unchecked(th, dth, Q),
         lambda: aba.forward_dynamics_unchecked(th, dth, Q)])
    try:
        t0 = time.perf_counter()
        fast = codegen.compiled_dynamics(m, "llvm")
        row["LLVM compile [s]"] = time.perf_counter() - t0
        row["A, B llvm [µs]"] = per_call(lambda: fast.mass_and_bias(th, dth))
        aba_fast = generated_aba.compiled_forward(m, "llvm")
        row["FD llvm [µs]"], row["ABA llvm [µs]"] = interleaved(
            [lambda: fast.forward_dynamics_unchecked(th, dth, Q),
             lambda: aba_fast.forward_dynamics_unchecked(th, dth, Q)])
    except ImportError:
        pass
    try:
        import pinocchio as pin
        pm = pin.buildModelFromXML(to_urdf(m, gripper=False))
        pd = pm.createData()
        row["CRBA pin [µs]"] = per_call(lambda: pin.crba(pm, pd, th))
        row["RNEA pin [µs]"] = per_call(lambda: pin.nonLinearEffects(pm, pd, th, dth))
        row["ABA pin [µs]"] = per_call(lambda: pin.aba(pm, pd, th, dth, Q))
    except ImportError:
        pass
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[6, 12, 24, 32])
    ap.add_argument("--out", type=Path, default=Path("benchmarks"))
    args = ap.parse_args()
    rows = []
    for N in args.sizes:
        rows.append(measure(N))
        print(" | ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}"
                         for k, v in rows[-1].items()), flush=True)
    Ns = np.array([r["N"] for r in rows], dtype=float)
    keys = [k for k in rows[0] if k != "N"]
    if len(rows) >= 2:
        print("\nslope of log(value) against log N (2: O(N²)):")
        for k in keys:
            vals = np.array([r.get(k, np.nan) for r in rows], dtype=float)
            ok = np.isfinite(vals)
            if ok.sum() >= 2:
                print(f"  {k:20s} {np.polyfit(np.log(Ns[ok]), np.log(vals[ok]), 1)[0]:.2f}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for k in keys:
        vals = [r.get(k, np.nan) for r in rows]
        (ax2 if k.endswith("[s]") or k.endswith("lines") else ax1).loglog(Ns, vals, "o-", label=k)
    ax1.loglog(Ns, rows[0]["A, B python [µs]"] * (Ns / Ns[0]) ** 2, "k:", label="∝ N²")
    ax1.set(xlabel="joints N", ylabel="per call [µs]", title="per-call cost")
    ax2.set(xlabel="joints N", title="generation time [s] and program lines")
    for ax in (ax1, ax2):
        ax.legend(fontsize=7)
        ax.grid(True, which="both", alpha=0.3)
    args.out.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(args.out / "scaling.png", dpi=120)
    print(f"\nfigure: {args.out / 'scaling.png'}")


if __name__ == "__main__":
    main()
