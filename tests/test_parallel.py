"""paper_figures.parallel: a pipeline's calls on any executor, a cache that cannot go stale;
the main command's --jobs and --no-cache."""

import concurrent.futures as cf
import os
import shutil
from pathlib import Path
from typing import NamedTuple

import pytest

from paper_figures.__main__ import main
from robot.controller import VelocityAccelerationController
from robot.studies.metrics import sweep
from robot.model import paper_robot
from paper_figures.parallel import RunCache, Runner, SerialExecutor, code_fingerprint, pmap

CTRL = VelocityAccelerationController(paper_robot())
COUNTER = Path(os.environ.get("PYTEST_TMP_COUNTER", "/tmp")) / "zh_parallel_calls"


def counted(x, scale=1.0):
    """A job that leaves a trace of each call (to see when the cache answered instead)."""
    with open(COUNTER, "a") as fh:
        fh.write(f"{x}\n")
    return {"x": x, "y": x * scale}


def calls():
    return COUNTER.read_text().split() if COUNTER.exists() else []


@pytest.fixture(autouse=True)
def fresh_counter():
    COUNTER.unlink(missing_ok=True)
    yield
    COUNTER.unlink(missing_ok=True)


def add(a, b):
    """A call that takes two others' results."""
    with open(COUNTER, "a") as fh:
        fh.write(f"add:{a['x']}+{b['x']}\n")
    return {"x": a["x"] + b["x"], "y": a["y"] + b["y"]}


def run_all(executor, calls_, cache=None):
    """Run ``[(func, args, kwargs)]`` on one runner; their results, in order."""
    with Runner(executor, cache) as run:
        tasks = [run.submit(f, *a, **k) for f, a, k in calls_]
    return [t.result() for t in tasks]


def test_results_come_back_in_call_order_on_every_executor():
    todo = [(counted, (i,), {"scale": 2.0}) for i in range(5)]
    serial = run_all(SerialExecutor(), todo)
    with cf.ProcessPoolExecutor(2) as pool:
        parallel = run_all(pool, todo)
    assert serial == parallel == [{"x": i, "y": 2.0 * i} for i in range(5)]
    assert pmap(counted, [3, 1, 2], SerialExecutor()) == [{"x": v, "y": v} for v in (3, 1, 2)]


def test_a_result_before_the_run_and_a_task_nobody_runs_are_refused():
    run = Runner(SerialExecutor())
    task = run.submit(counted, 1)
    with pytest.raises(RuntimeError, match="has not run"):
        task.result()
    orphan = Runner(SerialExecutor()).submit(counted, 2)       # another runner's, never run
    run.submit(add, task, orphan)
    with pytest.raises(RuntimeError, match="never run"):
        run.run()


def test_cache_answers_unchanged_calls_and_only_those(tmp_path):
    cache = RunCache(tmp_path / "c", fingerprint="code-A")
    todo = [(counted, (1,), {}), (counted, (2,), {})]
    first = run_all(SerialExecutor(), todo, cache)
    assert sorted(calls()) == ["1", "2"]
    again = run_all(SerialExecutor(), todo, cache)
    assert again == first and sorted(calls()) == ["1", "2"]          # nothing recomputed
    # a changed parameter is another key
    run_all(SerialExecutor(), [(counted, (1,), {"scale": 3.0})], cache)
    assert sorted(calls()) == ["1", "1", "2"]
    # changed code (another fingerprint) recomputes everything
    run_all(SerialExecutor(), todo, RunCache(tmp_path / "c", fingerprint="code-B"))
    assert sorted(calls()) == ["1", "1", "1", "2", "2"]
    # a call marked not cacheable always runs, and one run here is never cached
    run_all(SerialExecutor(), [(counted, (1,), {"cacheable": False})], cache)
    run_all(SerialExecutor(), [(counted, (1,), {"here": True})], cache)
    assert calls().count("1") == 5


def test_keys_see_the_backend_and_the_model(tmp_path):
    cache = RunCache(tmp_path, fingerprint="x")
    base = cache.key(counted, (CTRL,), {})
    other_backend = VelocityAccelerationController(paper_robot(), backend="numpy")
    other_model = VelocityAccelerationController(paper_robot(density=301.0))
    keys = {base, cache.key(counted, (other_backend,), {}),
            cache.key(counted, (other_model,), {})}
    assert len(keys) == 3
    assert cache.key(counted, (VelocityAccelerationController(paper_robot()),), {}) == base


def test_fingerprint_changes_with_any_source_file(tmp_path):
    root = Path(__file__).resolve().parents[1]
    for pkg in ("theory", "robot", "paper_figures"):
        shutil.copytree(root / pkg, tmp_path / pkg,
                        ignore=shutil.ignore_patterns("__pycache__", "gallery"))
    before = code_fingerprint(tmp_path)
    assert before == code_fingerprint(tmp_path)
    target = tmp_path / "robot" / "controller.py"
    target.write_text(target.read_text() + "\n# a comment changes the key too\n")
    assert code_fingerprint(tmp_path) != before
    (tmp_path / "robot" / "arms" / "ur5_robot.urdf").write_text("<robot/>")
    assert len({before, code_fingerprint(tmp_path)}) == 2


def test_sweep_on_a_dask_cluster_equals_the_serial_sweep():
    distributed = pytest.importorskip("distributed")
    serial = sweep(CTRL, "period", [0.05, 0.025], t_final=4.0)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        # any executor's map is a map-like callable
        remote = sweep(CTRL, "period", [0.05, 0.025], t_final=4.0,
                       mapper=client.get_executor().map)
    assert remote == serial


def test_progress_is_quiet_when_not_a_terminal(capsys):
    run_all(SerialExecutor(), [(counted, (1,), {})])
    assert capsys.readouterr().err == ""


@pytest.mark.slow
def test_serial_and_parallel_main_give_identical_csvs(tmp_path):
    common = ["--fast", "--only", "robot", "--no-cache", "--no-figures"]
    assert main(["--out", str(tmp_path / "s"), "--jobs", "1"] + common) == 0
    assert main(["--out", str(tmp_path / "p"), "--jobs", "2"] + common) == 0
    for name in ("simulation.csv", "simulation_hold_acceleration.csv",
                 "simulation_continuous.csv", "claims.json"):
        assert (tmp_path / "s" / name).read_bytes() == (tmp_path / "p" / name).read_bytes()


def test_main_reuses_the_cache_and_no_cache_bypasses_it(tmp_path, capsys):
    cache = tmp_path / "cache"
    args = ["--fast", "--only", "robot", "--jobs", "1", "--cache-dir", str(cache)]
    main(["--out", str(tmp_path / "a")] + args)
    entries = sorted(p.name for p in cache.iterdir())
    assert entries
    main(["--out", str(tmp_path / "b")] + args)
    assert sorted(p.name for p in cache.iterdir()) == entries        # all answered
    assert (tmp_path / "a" / "simulation.csv").read_bytes() == \
        (tmp_path / "b" / "simulation.csv").read_bytes()
    # the figures too come from the cache (a figure job's result is its files), the same bytes
    figures = sorted(p.name for p in (tmp_path / "a").glob("*.png"))
    assert len(figures) >= 5
    assert sorted(p.name for p in (tmp_path / "b").glob("*.png")) == figures
    for name in figures:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    shutil.rmtree(cache)
    # --no-cache neither reads nor writes it (fig1: a cached call, and the cheapest group)
    main(["--out", str(tmp_path / "c"), "--no-cache", "--fast", "--only", "fig1",
          "--jobs", "1", "--cache-dir", str(cache)])
    assert (tmp_path / "c" / "fig1_robot.png").exists() and not cache.exists()
    with pytest.raises(SystemExit):
        main(["--out", str(tmp_path / "d"), "--jobs", "0"])


@pytest.mark.parametrize("pool", [False, True], ids=["serial", "pool"])
def test_a_call_on_others_results_runs_once_they_are_in_also_from_the_cache(tmp_path, pool):
    cache = RunCache(tmp_path, fingerprint="f")
    executor = cf.ProcessPoolExecutor(2) if pool else SerialExecutor()

    def once(x):
        with Runner(executor, cache) as run:
            total = run.submit(add, run.submit(counted, x), run.submit(counted, 2))
            here = run.submit(add, total, total, here=True)      # in this process
        return total.result(), here.result()

    with executor:
        for _ in range(2):           # the second time every result comes from the cache
            assert once(1) == ({"x": 3, "y": 3.0}, {"x": 6, "y": 6.0})
        # another input gives the dependent call another key: it runs again
        assert once(5)[0] == {"x": 7, "y": 7.0}
    # the call run here runs every time; each cached call once
    assert sorted(calls()) == sorted(["1", "2", "add:1+2", "add:3+3", "add:3+3",
                                      "5", "add:5+2", "add:7+7"])


def gather(a, scale):
    """A step that gathers another call's result (run here, never cached)."""
    return {"x": a["x"] * scale, "y": 0.0}


def test_a_step_run_here_enters_a_key_as_its_call_and_is_not_pickled_on_a_rerun(tmp_path):
    """A cached call on a step run here (``here=True``) is keyed by that step's call: on a
    rerun it comes from the cache without the gathered value being pickled, and another
    argument or another input of the step gives it another key."""
    cache = RunCache(tmp_path, fingerprint="f")

    def once(x, scale):
        with Runner(SerialExecutor(), cache) as run:
            step = run.submit(gather, run.submit(counted, x), scale, here=True)
            out = run.submit(add, step, step)
        return out.result()["x"], step

    assert once(1, 2.0)[0] == 4
    x, step = once(1, 2.0)                  # every cached call from the cache
    assert x == 4 and step._blob is None    # the gathered value was never pickled
    assert once(1, 3.0)[0] == 6             # another argument of the step: computed again
    assert once(2, 2.0)[0] == 8             # another input of the step: computed again
    assert calls() == ["1", "add:2.0+2.0", "add:3.0+3.0", "2", "add:4.0+4.0"]


class Pair(NamedTuple):
    first: object
    second: object


def first_plus_second(pair):
    return pair.first["x"] + pair.second


def first_plus_second_of(d):
    return d["first"]["x"] + d["second"]


def test_tasks_inside_named_tuples_and_dicts_are_their_results():
    """A task nested in a named tuple (or a dict) stands for its result there; a named
    tuple without one reaches the call as it is."""
    with cf.ProcessPoolExecutor(2) as pool, Runner(pool) as run:
        inner = run.submit(counted, 4)
        nested = run.submit(first_plus_second, Pair(inner, 1))
        as_is = run.submit(first_plus_second, Pair({"x": 2}, 3))
        in_dict = run.submit(first_plus_second_of, {"first": inner, "second": 1})
    assert (nested.result(), as_is.result(), in_dict.result()) == (5, 5, 5)


_HELD_LOCK = '''
import threading, time
lock = threading.Lock()
held = threading.Event()

def hold():
    lock.acquire()
    held.set()
    time.sleep(120)

def needs_the_lock():
    with lock:
        return 1
'''

_POOL_SCRIPT = '''
import sys, threading
import concurrent.futures as cf
import multiprocessing as mp
import held_lock
from paper_figures.parallel import Runner, default_executor

if __name__ == "__main__":
    threading.Thread(target=held_lock.hold, daemon=True).start()
    held_lock.held.wait()            # another thread holds a lock while the pool starts
    executor = (cf.ProcessPoolExecutor(2, mp_context=mp.get_context("fork"))
                if sys.argv[1] == "fork" else default_executor(2))
    with Runner(executor) as run:
        task = run.submit(held_lock.needs_the_lock)
    print(task.result(), flush=True)
'''


# the forking pool's hang is waited out (6 s): in the full run, not the quick set
@pytest.mark.parametrize("start", ["package", pytest.param("fork", marks=pytest.mark.slow)])
def test_the_pools_workers_do_not_inherit_another_threads_lock(tmp_path, start):
    """The pool starts its workers from a fresh forkserver (paper_figures.parallel.pool_context):
    a lock that another thread of the parent holds (as Jupyter's ZMQ threads hold theirs in
    a kernel, or in a test run that started one) is free in the worker, and the job runs.
    A pool that forks the parent itself copies the lock held and never finishes the job
    (the hang this fixes): that variant is stopped after 6 s (the package's pool finishes
    the same job in about 2 s here)."""
    import subprocess
    import sys
    if start == "package":
        from paper_figures.parallel import pool_context
        if pool_context().get_start_method() != "forkserver":
            pytest.skip("no forkserver on this platform")
    (tmp_path / "held_lock.py").write_text(_HELD_LOCK)
    (tmp_path / "run_pool.py").write_text(_POOL_SCRIPT)
    import os
    import signal
    proc = subprocess.Popen([sys.executable, str(tmp_path / "run_pool.py"), start],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=6 if start == "fork" else 120)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)          # the script and its pool's workers
        proc.communicate()
        assert start == "fork", "the package's pool hung on a lock held by another thread"
        return
    assert start == "package", "the forking pool did finish: the test shows nothing"
    assert proc.returncode == 0 and stdout.strip() == "1", stderr


def test_jobs_defined_in_main_reach_forkserver_workers(tmp_path):
    """A job whose function and argument class live in ``__main__`` (a notebook, the main
    command) runs in the pool: jobs travel as cloudpickle bytes, by value."""
    import subprocess
    import sys
    script = ('''
from dataclasses import dataclass
from paper_figures.parallel import default_executor, pmap

@dataclass
class Scale:
    k: float

def apply(x, s):
    return s.k * x

if __name__ == "__main__":
    print(sorted(pmap(apply, range(3), default_executor(2), s=Scale(2.0))))
''')
    # run with -c, as a notebook's cells run: __main__ has no file a worker could import,
    # so only the jobs' own bytes can carry Scale and apply there
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    assert out.returncode == 0 and out.stdout.strip() == "[0.0, 2.0, 4.0]", out.stderr


def test_fingerprint_changes_with_the_default_integrator(monkeypatch):
    """A run cached on one integrator is not served to a run on the other."""
    monkeypatch.delenv("ZH_INTEGRATOR", raising=False)
    fortran = code_fingerprint()
    monkeypatch.setenv("ZH_INTEGRATOR", "DOP853")
    assert code_fingerprint() != fortran
    monkeypatch.setenv("ZH_INTEGRATOR", "DOP853-Fortran")
    assert code_fingerprint() == fortran
