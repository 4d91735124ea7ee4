"""Per-call times of the robot's kinematics and dynamics, and the paper scenario's wall time.

Run: python benchmarks/bench_robot.py [--main-command]   (prints numbers; nothing is asserted)
``--main-command`` also times ``python -m paper_figures`` with ``--no-cache`` (default jobs),
with an empty cache, warm, serial and uncached, and ``--all --no-cache``, beside the time of
importing the three
packages (``python -c "import theory, robot, paper_figures"``) measured in the same
invocation (the machine's speed varies 2–2.5× between days; ratios do not). Each time is
printed against its target, and a missed target with what dominates it.
Pinocchio's times for the same robot (from the exported URDF) are printed when it is
installed, and the scenario's wall time is compared with the loop a Pinocchio user would
write (benchmarks/plain_pinocchio.py), median and spread of interleaved rounds. "cold" is
a fresh process's first run, including the one-off generation of robot.codegen's code
(reported separately); "warm" is the same run again.
"""
import subprocess
import sys
import time

import numpy as np

from robot import dynamics as d
from robot import kinematics as k
from generated_aba import compiled_forward
from robot.backends import GeneratedDynamics, held_torque_rhs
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
    ctrl = VelocityAccelerationController(m, backend="generated")      # pure Python
    r = simulate(ctrl, 10.0, hold="torque")
    cold = time.perf_counter() - t0
    gen = compiled_dynamics(m)
    checked = GeneratedDynamics(m)
    kin = compiled_kinematics(m)
    aba = compiled_forward(m)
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
            ("forward dynamics, generated", lambda: checked.forward_dynamics(th, dth, Q)),
            ("forward dynamics, generated ABA", lambda: aba.forward_dynamics_unchecked(th, dth, Q))]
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
        pin_times["forward dynamics, generated ABA"] = pin_times["forward dynamics"]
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
    print(f"  pure Python: cold {cold:6.2f} s wall (generation included), warm (best of 3) "
          f"{warm:6.2f} s wall, {r.nfev} dynamics evaluations, reached t = {r.t[-1]:g} s "
          f"({r.status})")
    try:                               # the default backend where symengine's LLVM loads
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


def loop_table(m, with_pinocchio, repeats=7):
    """The paper's 10-s scenario (Q held, T = 0.05 s) against the loop a Pinocchio user would
    write (benchmarks/plain_pinocchio.py): every implementation once per round, ``repeats``
    rounds interleaved (the machine's speed drifts; interleaving shares the drift), the
    median and the spread (min–max) of each, and the median's ratio to the plain loop's."""
    from theory.integrate import SolverSettings
    python_stepped = SolverSettings(rtol=1e-10, atol=1e-10, first_step=0.05)
    runs = {}
    for name in ("generated", "llvm") + (("pinocchio",) if with_pinocchio else ()):
        try:
            c = VelocityAccelerationController(m, backend=name)
        except ImportError:
            continue
        simulate(c, 0.5)                              # code built, caches warm
        runs[name] = (lambda c=c: simulate(c, 10.0))
        if name == "llvm":
            runs["llvm_python"] = (lambda c=c: simulate(c, 10.0, settings=python_stepped))
            runs["llvm_reference_law"] = (lambda c=c: _with_env(
                lambda: simulate(c, 10.0), ZH_LAW="reference"))
    if with_pinocchio:
        from plain_pinocchio import plain_loop
        runs = {"plain": lambda: plain_loop(m),
                "plain_fortran": lambda: plain_loop(m, method="DOP853-Fortran"), **runs}
    times = {name: [] for name in runs}
    last = {}
    for _ in range(repeats):
        for name, fn in runs.items():
            t0 = time.perf_counter()
            last[name] = fn()
            times[name].append(time.perf_counter() - t0)
    ref = np.median(times["plain"]) if "plain" in times else np.nan
    ref2 = np.median(times["plain_fortran"]) if "plain_fortran" in times else np.nan
    labels = {"plain": "the plain Pinocchio loop, SciPy's DOP853 (ref. 1)",
              "plain_fortran": "the same loop, Fortran DOP853 (ref. 2)",
              "generated": "the package, generated pure-Python code",
              "llvm": "the package, LLVM (the default backend)",
              "llvm_python": "the package, LLVM, SciPy's DOP853",
              "llvm_reference_law": "the package, LLVM, the law through numpy",
              "pinocchio": "the package's loop on its Pinocchio backend"}
    print(f"\npaper scenario, 10 s, Q held, T = 0.05 s ({repeats} interleaved rounds):\n"
          f"  {'implementation':46s} {'median [s]':>10s} {'spread [s]':>15s} "
          f"{'ratio':>7s} {'ratio':>7s} {'evals':>8s} {'‖p* − p‖(10 s)':>15s}")
    print(f"  {'':46s} {'':10s} {'':15s} {'ref. 1':>7s} {'ref. 2':>7s}")
    for name, ts in times.items():
        out = last[name]
        err, nfev = (out[0][-1], out[1]) if name.startswith("plain") else (out.err[-1], out.nfev)
        med = np.median(ts)
        print(f"  {labels[name]:46s} {med:10.3f} {min(ts):7.3f}–{max(ts):<7.3f} "
              f"{med / ref:6.2f}× {med / ref2:6.2f}× {nfev:8d} {err:15.6f}")
    targets = {"llvm": 0.7, "generated": 3.0}
    for name, goal in targets.items():
        if name in times and ref == ref:
            ratio = np.median(times[name]) / ref
            print(f"  target for {name}: ≤ {goal:g}× the plain loop (ref. 1): "
                  + ("met" if ratio <= goal else f"missed ({ratio:.2f}×)")
                  + f"; against the same loop on the Fortran DOP853 (ref. 2): "
                  f"{np.median(times[name]) / ref2:.2f}×")
    # what dominates each of the package's runs: the same run once more, its parts timed
    for name in ("generated", "llvm"):
        if name in times:
            parts = split_run(VelocityAccelerationController(m, backend=name))
            total = parts.pop("total")
            print(f"  where the {name} run's {total:.3f} s go: " + ", ".join(
                f"{what} {sec:.3f} s ({sec / total:.0%})" for what, sec in parts.items()))


def _with_env(fn, **env):
    """``fn()`` with the environment's ``env`` set, then restored."""
    import os
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        return fn()
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def split_run(controller, t_final=10.0):
    """One Q-held run with its parts timed: the law's samples, the plant's evaluations, the
    log's rows, and the rest (the integrator's own work and the loop's).

    Returns
    -------
    dict
        Seconds per part and ``"total"``.
    """
    import copy

    import robot.simulate as rs
    from robot.sampling import ControllerWrapper, WrappedLaw
    spent = {"the law's step": 0.0, "the plant": 0.0, "the log": 0.0}

    def timed(what, fn):
        def call(*args):
            t0 = time.perf_counter()
            try:
                return fn(*args)
            finally:
                spent[what] += time.perf_counter() - t0
        return call

    class TimedLaw(WrappedLaw):
        def __call__(self, k, t, theta, dtheta, phi):
            return timed("the law's step", self.inner)(k, t, theta, dtheta, phi)

    class Timed(ControllerWrapper):
        def sampled(self, period):
            return TimedLaw(self.controller.sampled(period))

    class TimedLog(rs.Log):
        def append(self, *args):
            timed("the log", super().append)(*args)

    # the plant: every call of the period's right-hand side ṡ = (θ̇, θ̈)
    plant = copy.copy(controller.dynamics)
    plant.held_torque_rhs = lambda Q: timed("the plant", held_torque_rhs(controller.dynamics, Q))
    simulate(controller, 0.5)                               # code built, caches warm
    log, rs.Log = rs.Log, TimedLog
    try:
        t0 = time.perf_counter()
        simulate(Timed(controller), t_final, plant=plant)
        total = time.perf_counter() - t0
    finally:
        rs.Log = log
    spent["the integrator and the loop"] = total - sum(spent.values())
    return {**spent, "total": total}


def _timed(args, env=None):
    import os
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "paper_figures"] + args, check=True,
                   capture_output=True, env=dict(os.environ, **(env or {})))
    return time.perf_counter() - t0


def main_command():
    """python -m paper_figures, in fresh processes of one invocation: the packages' import
    (the baseline every run pays), --no-cache with the default jobs (first with no
    compiled code on disk, then with the code the first run kept), an empty run cache, the
    rerun with the cache warm, and serial uncached; each against its target."""
    import tempfile
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import theory, robot, paper_figures"], check=True)
    imports = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        # a home of its own for the compiled code (robot.codegen.disk_cached): the first
        # run finds none and compiles in every process; the others load it
        env = {"ZH_CACHE_DIR": f"{tmp}/home"}
        first = _timed(["--out", f"{tmp}/f", "--no-cache"], env)
        no_cache = _timed(["--out", f"{tmp}/n", "--no-cache"], env)
        fresh = _timed(["--out", f"{tmp}/p", "--cache-dir", f"{tmp}/cache"], env)
        rerun = _timed(["--out", f"{tmp}/p", "--cache-dir", f"{tmp}/cache"], env)
        serial = _timed(["--out", f"{tmp}/s", "--jobs", "1", "--no-cache"], env)
        studies = _timed(["--out", f"{tmp}/a", "--all", "--no-cache"], env)

    def verdict(t, goal):
        return "met" if t <= goal else "missed"
    # what dominates: the main command's runs one by one in a fresh process (figures,
    # budgets and the animation, which wait on these runs, are left out)
    jobs = subprocess.run([sys.executable, "-c", _JOB_TIMES], check=True, capture_output=True,
                          text=True).stdout.strip().splitlines()
    print(f"\npython -m paper_figures (wall, fresh processes):\n"
          f"  import theory, robot, paper_figures  {imports:6.2f} s  (baseline)\n"
          f"  --no-cache, nothing compiled yet     {first:6.1f} s  target ≤ 12 s: "
          f"{verdict(first, 12)}\n"
          f"  --no-cache, the compiled code kept   {no_cache:6.1f} s  target ≤ 12 s: "
          f"{verdict(no_cache, 12)}\n"
          f"  empty cache, default jobs            {fresh:6.1f} s\n"
          f"  rerun, cache warm                    {rerun:6.2f} s  target ≤ 2.5 s: "
          f"{verdict(rerun, 2.5)} ({rerun - imports:.2f} s beyond the import)\n"
          f"  serial, no cache                     {serial:6.1f} s  (the parallel run is "
          f"{no_cache / serial:.0%} of it)\n"
          f"  --all --no-cache, default jobs       {studies:6.1f} s  target ≤ 90 s: "
          f"{verdict(studies, 90)}")
    print("  its runs one by one, longest first (seconds, code generation included where a "
          "run is the first of its arm):")
    for line in jobs[:8] + ["…"] + jobs[-1:]:
        print("    " + line)


#: times each run of the main command in one fresh process, longest first
_JOB_TIMES = """
import time
from paper_figures import robot_runs, theory_figures
from paper_figures.parallel import Runner, SerialExecutor
run = Runner(SerialExecutor())
planned = robot_runs.plan(run, 10.0, mechanism=False)
theory_figures.plan(run, False)
# the runs the plan names (the rest by their function and keyword arguments)
names = {id(t): f"{kind} {name}" for kind, tasks in
         (("run", planned.runs), ("choice", planned.choices), ("long", planned.long))
         for name, t in tasks.items()}
rows = []
for task in run.tasks:
    if task.here:                       # gathering steps, not runs
        continue
    t0 = time.perf_counter()
    task.func(*task.args, **task.kwargs)
    shown = ", ".join(f"{k}={v}" for k, v in task.kwargs.items())
    rows.append((time.perf_counter() - t0,
                 names.get(id(task), f"{task.func.__name__}({shown})")[:40]))
total = sum(t for t, _ in rows)
for t, name in sorted(rows, reverse=True):
    print(f"{name:40s} {t:6.2f}  {t / total:4.0%}")
print(f"{'all ' + str(len(rows)) + ' runs':40s} {total:6.2f}")
"""


if __name__ == "__main__":
    main()
