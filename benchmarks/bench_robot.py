"""Per-call times of the robot's kinematics and dynamics, and the paper scenario's wall time.

Run: python benchmarks/bench_robot.py [--main-command]   (prints numbers; nothing is asserted)
``--main-command`` also times ``python -m paper_figures`` serial and uncached against the
default (parallel, empty cache) and a rerun (cache warm), in the same invocation, and
prints the ratios (the machine's speed varies 2–2.5× between days; ratios do not).
Pinocchio's times for the same robot (from the exported URDF) are printed when it is
installed. "cold" is a fresh process's first run, including the one-off generation of
robot.codegen's code (reported separately); "warm" is the same run again.
"""
import subprocess
import sys
import time

import numpy as np

from robot import dynamics as d
from robot import kinematics as k
from robot.codegen import compiled_dynamics, compiled_kinematics
from robot.controller import VelocityAccelerationController
from robot.model import paper_robot
from robot.simulate import simulate


def per_call(fn, n=300):
    fn()
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n * 1e6


def main():
    m = paper_robot()
    th, dth, Q = np.random.default_rng(0).normal(size=(3, 6))
    # cold first: nothing generated yet in this process (the controller triggers it)
    t0 = time.perf_counter()
    ctrl = VelocityAccelerationController(m)
    r = simulate(ctrl, 10.0, hold="torque")
    cold = time.perf_counter() - t0
    gen = compiled_dynamics(m)
    kin = compiled_kinematics(m)
    warm = np.inf
    for _ in range(3):                 # best of three: the machine's noise is ±0.1 s
        t0 = time.perf_counter()
        r = simulate(ctrl, 10.0, hold="torque")
        warm = min(warm, time.perf_counter() - t0)
    rows = [("A (mass matrix)", lambda: d.mass_matrix(m, th)),
            ("B (bias forces, RNEA)", lambda: d.bias_forces(m, th, dth)),
            ("J", lambda: k.jacobian(m, th)),
            ("h1", lambda: k.h1(m, th, dth)),
            ("forward dynamics", lambda: d.forward_dynamics(m, th, dth, Q)),
            ("frames, J, h1 (numpy)", lambda: k.h1(m, th, dth, f := k.forward(m, th))
             + k.jacobian(m, th, f)[:, 0]),
            ("frames, J, h1, generated", lambda: kin.frames(th, dth)),
            ("A and B, generated code", lambda: gen.mass_and_bias(th, dth)),
            ("forward dynamics, generated", lambda: gen.forward_dynamics(th, dth, Q))]
    pin_times = {}
    try:
        import pinocchio as pin
        text = subprocess.run([sys.executable, "-m", "robot", "urdf"], capture_output=True,
                              text=True, check=True).stdout
        full = pin.buildModelFromXML(text)
        red = pin.buildReducedModel(full, [full.getJointId(f"phi{i}") for i in (1, 2, 3)],
                                    pin.neutral(full))
        data = red.createData()
        pin_times = {"A (mass matrix)": lambda: pin.crba(red, data, th),
                     "B (bias forces, RNEA)": lambda: pin.rnea(red, data, th, dth, 0 * dth),
                     "forward dynamics": lambda: pin.aba(red, data, th, dth, Q)}
        pin_times["forward dynamics, generated"] = pin_times["forward dynamics"]
    except ImportError:
        pass
    print(f"{'quantity':30s} {'this package [µs]':>18s} {'Pinocchio [µs]':>16s}")
    for name, fn in rows:
        pt = f"{per_call(pin_times[name]):16.1f}" if name in pin_times else f"{'—':>16s}"
        print(f"{name:30s} {per_call(fn):18.1f} {pt}")
    print(f"\ncode generation (once per arm and process): {gen.generation_seconds:.2f} s, "
          f"{gen.n_lines} lines")
    s = r.settings
    print(f"paper scenario, 10 s simulated, Q held, {s.method} rtol = atol = {s.rtol:g}, "
          f"first step {s.first_step} s:")
    print(f"  cold {cold:6.2f} s wall (generation included), warm (best of 3) {warm:6.2f} s wall, "
          f"{r.nfev} dynamics evaluations, reached t = {r.t[-1]:g} s ({r.status})")
    try:                               # the optional compiled extra: pip install -e ".[fast]"
        t0 = time.perf_counter()
        fast_ctrl = VelocityAccelerationController(m, backend="llvm")
        r = simulate(fast_ctrl, 10.0, hold="torque")
        cold_llvm = time.perf_counter() - t0
        warm_llvm = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            r = simulate(fast_ctrl, 10.0, hold="torque")
            warm_llvm = min(warm_llvm, time.perf_counter() - t0)
        fast = compiled_dynamics(m, "llvm")
        us = per_call(lambda: fast.forward_dynamics_unchecked(th, dth, Q))
        print(f"  llvm backend (symengine): cold {cold_llvm:6.2f} s wall (LLVM compilation "
              f"{fast.generation_seconds:.2f} s included), warm (best of 5) {warm_llvm:6.3f} s; "
              f"forward dynamics {us:.1f} µs a call; reached t = {r.t[-1]:g} s ({r.status})")
    except ImportError as exc:
        print(f"  llvm backend: not installed ({exc})")
    loop_table(m, bool(pin_times))
    c = VelocityAccelerationController(m, backend="numpy")
    t0 = time.perf_counter()
    r = simulate(c, 10.0)
    print(f"  numpy reference dynamics and kinematics: {time.perf_counter() - t0:.2f} s; "
          f"θ̈ held (no integrator), generated: ", end="")
    t0 = time.perf_counter()
    r = simulate(ctrl, 10.0, hold="acceleration")
    print(f"{time.perf_counter() - t0:.3f} s")
    if "--main-command" in sys.argv:
        main_command()


def loop_table(m, with_pinocchio):
    """The paper's 10-s scenario (Q held, T = 0.05 s) on each backend, law and plant: warm
    best of 5, and the ratio to the same loop on Pinocchio (its kinematics and dynamics)."""
    rows = {}
    for name in ("generated", "llvm") + (("pinocchio",) if with_pinocchio else ()):
        try:
            c = VelocityAccelerationController(m, backend=name)
        except ImportError:
            continue
        simulate(c, 0.5)
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            r = simulate(c, 10.0)
            best = min(best, time.perf_counter() - t0)
        rows[name] = (best, r)
    ref = rows.get("pinocchio", (np.nan,))[0]
    print(f"\npaper scenario, 10 s, Q held, T = 0.05 s (warm, best of 5):\n"
          f"  {'implementation':46s} {'wall [s]':>9s} {'ratio to Pinocchio':>19s} "
          f"{'evaluations':>12s} {'‖p* − p‖(10 s)':>15s}")
    labels = {"generated": "the package, generated pure-Python code",
              "llvm": "the package, optional LLVM extra",
              "pinocchio": "the same law and loop on Pinocchio (backend)"}
    for name, (wall, r) in rows.items():
        print(f"  {labels[name]:46s} {wall:9.3f} {wall / ref:18.2f}× {r.nfev:12d} "
              f"{r.err[-1]:15.6f}")


def _timed(args, env=None):
    import os
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "paper_figures"] + args, check=True,
                   capture_output=True, env=dict(os.environ, **(env or {})))
    return time.perf_counter() - t0


def main_command():
    """python -m paper_figures: serial uncached, default (parallel) with an empty cache, and
    a rerun, in one invocation."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        serial = _timed(["--out", f"{tmp}/s", "--jobs", "1", "--no-cache"])
        fresh = _timed(["--out", f"{tmp}/p", "--cache-dir", f"{tmp}/cache"])
        rerun = _timed(["--out", f"{tmp}/p", "--cache-dir", f"{tmp}/cache"])
    print(f"\npython -m paper_figures (wall, fresh processes):\n"
          f"  serial, no cache          {serial:6.1f} s\n"
          f"  parallel, empty cache     {fresh:6.1f} s  ({fresh / serial:.0%} of serial)\n"
          f"  rerun, cache warm         {rerun:6.1f} s  ({rerun / serial:.0%} of serial)")


if __name__ == "__main__":
    main()
