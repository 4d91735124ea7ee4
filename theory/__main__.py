"""``python -m theory``: the theorem demos on a worked example or on a system from a file.

    python -m theory demo NAME [--out DIR] [--t-final T]
    python -m theory check FILE [--law FILE] [--out DIR]

Each run: Theorem 3.3 verified symbolically for the corrected law (3.8); the Theorem 3.1
target built for a law without y*^(l) (the file's ``--law``, or by default the damped
transpose-Jacobian law :func:`theory.laws.damped_law`, which keeps x bounded where (3.8)
with y*^(l) dropped can escape in finite time) and confirmed in a separate solve (Radau)
in which the Theorem 3.3 law tracks the same target; Theorem 3.2 when the system has a
shift Δ. A summary is printed; with
``--out`` a CSV of each run and a figure of ‖e(t)‖ are written.

Exit status: 0 everything ran and held; 1 a theorem check failed (it should not);
2 bad input (the message names the field and what was expected); 3 a numeric run
stopped (singular, diverged, …; the message gives the status and the time).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

__all__ = ["main", "run_theorems"]


class _Stop(Exception):
    def __init__(self, code, message):
        super().__init__(message)
        self.code, self.message = code, message


def _write(out, name, t, columns, labels):
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.csv"
    np.savetxt(path, np.column_stack([t] + columns), delimiter=",",
               header=",".join(["t"] + labels), comments="", fmt="%.17g")
    return path


def run_theorems(system, parameter_values, gains, x0, y0, t_final, shift=None, law=None,
                 out: Path | None = None, print_=print, known_bound=None) -> int:
    """The three theorem demos on ``system``; returns the exit status (see the module)."""
    from theory import confirm_untrackable, untrackable_target, workspace_untrackable_target
    from theory.laws import damped_law

    ok = True
    check = system.verify_tracking_law(gains)
    print_(f"Theorem 3.3, law (3.8) corrected, gains {tuple(gains)}: "
           f"{'holds' if check.holds else 'FAILS'} (residual of the error equation "
           f"{'identically 0' if check.holds else check.residual.T})")
    ok &= check.holds
    full = system.tracking_law(gains)
    weak = damped_law(system, gains, gains) if law is None else law
    name = "the damped law without y*^(l)" if law is None else "the file's law"
    cx = untrackable_target(system, weak, x0, y0, t_final, parameter_values)
    if not cx.ok:
        raise _Stop(3, f"Theorem 3.1 run with {name} stopped: {cx.status}: "
                       f"{cx.integration.message}")
    cf = confirm_untrackable(system, cx, weak, full, parameter_values=parameter_values)
    e0 = float(np.linalg.norm(cx.expected_error))
    final = float(np.linalg.norm(cf.with_feedforward.error[-1]))
    holds31 = cx.relative_deviation < 1e-6 and cf.max_deviation < 1e-6 * max(1.0, e0)
    print_(f"Theorem 3.1, {name}: the error stays at ‖g(x0) − y0‖ = {e0:.6g} for "
           f"{t_final:g} s (max deviation {cx.max_deviation:.2g}; separate Radau solve "
           f"{cf.max_deviation:.2g}): {'holds' if holds31 else 'FAILS'}; the Theorem 3.3 "
           f"law on the same target ends at ‖e‖ = {final:.2g}")
    ok &= holds31
    if out is not None:
        m = cx.output.shape[1]
        _write(out, "theorem31", cx.t, [cx.target[:, 0, :], cx.output, cx.error],
               [f"ystar{i + 1}" for i in range(m)] + [f"y{i + 1}" for i in range(m)]
               + [f"e{i + 1}" for i in range(m)])
        _write(out, "theorem31_with_feedforward", cf.with_feedforward.t,
               [cf.with_feedforward.error], [f"e{i + 1}" for i in range(m)])
    ws = None
    if shift is not None:
        ws = workspace_untrackable_target(system, weak, shift, x0, t_final, parameter_values,
                                          known_bound=known_bound)
        if not ws.ok:
            raise _Stop(3, f"Theorem 3.2 run stopped: {ws.status}: {ws.integration.message}")
        bound = "" if known_bound is None else (
            f"; ≥ a = {known_bound:g}: {'holds' if ws.bound_holds else 'FAILS'}")
        print_(f"Theorem 3.2, shift Δ = {np.round(shift, 6).tolist()}: inf ‖e‖ = "
               f"{ws.infimum:.6g} over {t_final:g} s (‖e‖ = ‖g(x̃ + Δ) − g(x̃)‖ to "
               f"{np.max(np.abs(np.linalg.norm(ws.error, axis=1) - ws.separation)):.2g})"
               f"{bound}")
        ok &= ws.bound_holds is not False
        if out is not None:
            _write(out, "theorem32", ws.t, [ws.error, ws.separation[:, None]],
                   [f"e{i + 1}" for i in range(ws.error.shape[1])] + ["separation"])
    if out is not None:
        _figure(out, cx, cf, ws)
        print_(f"files written to {out}")
    return 0 if ok else 1


def _figure(out, cx, cf, ws):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(cx.t, np.linalg.norm(cx.error, axis=1), label="Theorem 3.1: law without y*^(l)")
    ax.plot(cf.with_feedforward.t, np.linalg.norm(cf.with_feedforward.error, axis=1),
            label="Theorem 3.3 law, same target")
    if ws is not None:
        ax.plot(ws.t, np.linalg.norm(ws.error, axis=1), label="Theorem 3.2: shifted target")
    ax.set(xlabel="t", ylabel="‖e‖ = ‖y − y*‖", yscale="symlog")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "errors.png", dpi=120)
    plt.close(fig)


def _demo(args):
    from theory.examples import ALL_EXAMPLES
    if args.name not in ALL_EXAMPLES:
        raise _Stop(2, f"NAME: expected one of {sorted(ALL_EXAMPLES)}, got {args.name!r}")
    ex = ALL_EXAMPLES[args.name]()
    print(f"{args.name}: {ex.description}")
    return run_theorems(ex.system, ex.parameter_values, ex.gains, ex.x0, ex.y0, args.t_final,
                        ex.shift, out=args.out, known_bound=ex.workspace_bound)


def _check(args):
    from theory.systemfile import load_law_file, load_system_file
    sf = load_system_file(args.file)
    law = load_law_file(args.law, sf) if args.law else None
    print(f"{sf.system!r} from {args.file}")
    return run_theorems(sf.system, sf.parameter_values, sf.gains, sf.x0, sf.y0, sf.t_final,
                        sf.shift, law=law, out=args.out)


def main(argv=None) -> int:
    from theory.errors import TrackingError
    parser = argparse.ArgumentParser(prog="python -m theory", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="a worked example (pendulum, two_link_arm, …)")
    demo.add_argument("name")
    demo.add_argument("--out", type=Path, default=None, help="write CSVs and a figure here")
    demo.add_argument("--t-final", type=float, default=10.0, help="horizon (default 10)")
    chk = sub.add_parser("check", help="a system from a TOML file (see theory/systemfile.py)")
    chk.add_argument("file", type=Path)
    chk.add_argument("--law", type=Path, default=None, help="a law file: law = [...]")
    chk.add_argument("--out", type=Path, default=None, help="write CSVs and a figure here")
    args = parser.parse_args(argv)
    try:
        return _demo(args) if args.command == "demo" else _check(args)
    except _Stop as stop:
        print(f"error: {stop.message}", file=sys.stderr)
        return stop.code
    except (TrackingError, ValueError, TypeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
