"""paper_figures.parallel: jobs on any executor, a cache that cannot go stale; the main command's
--jobs and --no-cache."""

import concurrent.futures as cf
import os
import shutil
from pathlib import Path

import pytest

from paper_figures.__main__ import main
from robot.controller import VelocityAccelerationController
from robot.studies.metrics import sweep
from robot.model import paper_robot
from paper_figures.parallel import Job, RunCache, SerialExecutor, code_fingerprint, pmap, run_jobs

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


def test_results_come_back_in_job_order_on_every_executor():
    jobs = [Job(f"j{i}", counted, (i,), {"scale": 2.0}) for i in range(5)]
    serial = run_jobs(jobs, SerialExecutor())
    with cf.ProcessPoolExecutor(2) as pool:
        parallel = run_jobs(jobs, pool)
    assert list(serial) == [f"j{i}" for i in range(5)]
    assert serial == parallel == {f"j{i}": {"x": i, "y": 2.0 * i} for i in range(5)}
    assert pmap(counted, [3, 1, 2], SerialExecutor()) == [{"x": v, "y": v} for v in (3, 1, 2)]
    with pytest.raises(ValueError, match="job names must be unique"):
        run_jobs([jobs[0], jobs[0]], SerialExecutor())


def test_cache_answers_unchanged_jobs_and_only_those(tmp_path):
    cache = RunCache(tmp_path / "c", fingerprint="code-A")
    jobs = [Job("a", counted, (1,)), Job("b", counted, (2,))]
    first = run_jobs(jobs, SerialExecutor(), cache)
    assert sorted(calls()) == ["1", "2"]
    again = run_jobs(jobs, SerialExecutor(), cache)
    assert again == first and sorted(calls()) == ["1", "2"]          # nothing recomputed
    # a changed parameter is another key
    run_jobs([Job("a", counted, (1,), {"scale": 3.0})], SerialExecutor(), cache)
    assert sorted(calls()) == ["1", "1", "2"]
    # changed code (another fingerprint) recomputes everything
    run_jobs(jobs, SerialExecutor(), RunCache(tmp_path / "c", fingerprint="code-B"))
    assert sorted(calls()) == ["1", "1", "1", "2", "2"]
    # a job marked not cacheable always runs
    run_jobs([Job("a", counted, (1,), cacheable=False)], SerialExecutor(), cache)
    assert calls().count("1") == 4


def test_keys_see_the_backend_and_the_model(tmp_path):
    cache = RunCache(tmp_path, fingerprint="x")
    base = cache.key(Job("r", counted, (CTRL,)))
    other_backend = VelocityAccelerationController(paper_robot(), backend="numpy")
    other_model = VelocityAccelerationController(paper_robot(density=301.0))
    keys = {base, cache.key(Job("r", counted, (other_backend,))),
            cache.key(Job("r", counted, (other_model,)))}
    assert len(keys) == 3
    assert cache.key(Job("r", counted, (VelocityAccelerationController(paper_robot()),))) == base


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
    run_jobs([Job("a", counted, (1,))], SerialExecutor())
    assert capsys.readouterr().err == ""


@pytest.mark.slow
def test_serial_and_parallel_main_give_identical_csvs(tmp_path):
    common = ["--fast", "--only", "robot", "--no-cache"]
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
    main(["--out", str(tmp_path / "c"), "--no-cache", "--fast", "--only", "robot",
          "--jobs", "1", "--cache-dir", str(cache)])
    assert not cache.exists()
    with pytest.raises(SystemExit):
        main(["--out", str(tmp_path / "d"), "--jobs", "0"])


def test_then_starts_dependent_jobs_once_also_from_the_cache(tmp_path):
    cache = RunCache(tmp_path, fingerprint="f")

    def then(name, results):
        if {"a", "b"} <= results.keys() and "c" not in results and name in ("a", "b"):
            return [Job("c", counted, (results["a"]["x"] + results["b"]["x"],))]
        return []

    for _ in range(2):           # the second time every result comes from the cache
        out = run_jobs([Job("a", counted, (1,)), Job("b", counted, (2,))], SerialExecutor(),
                       cache, then=then)
        assert out["c"] == {"x": 3, "y": 3}
    assert sorted(calls()) == ["1", "2", "3"]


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
from paper_figures.parallel import Job, default_executor, run_jobs

if __name__ == "__main__":
    threading.Thread(target=held_lock.hold, daemon=True).start()
    held_lock.held.wait()            # another thread holds a lock while the pool starts
    executor = (cf.ProcessPoolExecutor(2, mp_context=mp.get_context("fork"))
                if sys.argv[1] == "fork" else default_executor(2))
    print(run_jobs([Job("a", held_lock.needs_the_lock)], executor)["a"], flush=True)
'''


@pytest.mark.parametrize("start", ["package", "fork"])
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
from paper_figures.parallel import Job, default_executor, run_jobs

@dataclass
class Scale:
    k: float

def apply(s, x):
    return s.k * x

if __name__ == "__main__":
    jobs = [Job(f"j{i}", apply, (Scale(2.0), i)) for i in range(3)]
    print(sorted(run_jobs(jobs, default_executor(2)).values()))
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
