"""Independent runs in parallel, and an on-disk cache of their results that cannot go stale.

* :func:`run_jobs` runs named :class:`Job` s on any ``concurrent.futures.Executor``: the
  local process pool of :func:`default_executor` (one worker per core), a
  :class:`SerialExecutor` (in this process, in order), or a distributed engine's executor
  (dask.distributed's ``Client(...).get_executor()``). Results travel back as
  cloudpickle bytes, so results holding closures (a counter-example's dense target) can
  cross process boundaries too.
* :class:`RunCache` keeps each result on disk under a key made of the job's function,
  its arguments (pickled: a parameter, a backend or a model that differs gives another
  key), and a fingerprint of the code: every source file of ``theory``, ``robot`` and
  ``paper_figures``, the shipped URDFs, and the versions of Python and of the numerical
  dependencies. Any change to any of them changes every key.
"""
from __future__ import annotations

import atexit
import concurrent.futures as cf
import hashlib
import os
import pickle
import platform
import sys
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Callable

import cloudpickle

__all__ = ["Job", "SerialExecutor", "default_executor", "run_jobs", "pmap", "RunCache",
           "code_fingerprint", "pool_context", "start_pool_early", "PRELOAD"]

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("theory", "robot", "paper_figures")
DEPENDENCIES = ("numpy", "scipy", "sympy", "control", "symengine", "pin", "cloudpickle")

_IN_WORKER = False
_POOL: cf.Executor | None = None


@dataclass(frozen=True)
class Job:
    """``func(*args, **kwargs)`` under a name; ``func`` must be importable by name.
    ``cacheable=False``: always run (a job whose effect is a file, such as a figure)."""

    name: str
    func: Callable
    args: tuple = ()
    kwargs: dict = field(default_factory=dict)
    cacheable: bool = True


class SerialExecutor(cf.Executor):
    """Runs each submitted call at once, in this process (``--jobs 1``)."""

    def submit(self, fn, /, *args, **kwargs):
        """Run ``fn(*args, **kwargs)`` now and return a finished future holding its result
        (or the exception it raised).

        Parameters
        ----------
        fn : callable
            The function.
        *args
            Its positional arguments.
        **kwargs
            Its keyword arguments.

        Returns
        -------
        concurrent.futures.Future
            Already done.
        """
        future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:       # the caller sees it from future.result()
            future.set_exception(exc)
        return future


def _mark_worker():
    global _IN_WORKER
    _IN_WORKER = True
    # Ctrl-C, or a Jupyter kernel's interrupt and shutdown, reach the whole process group:
    # the parent stops the pool, and a worker that took the signal itself would only
    # print a KeyboardInterrupt traceback ("Process ForkServerProcess-1: ...")
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)


#: what the pool's workers import before the first job (the forkserver loads them once)
PRELOAD = ("theory", "robot", "paper_figures")


def pool_context():
    """The start method of the pool's workers: ``"forkserver"`` where the platform has it,
    else the platform's default.

    Forking this process would copy every thread's locks in whatever state they are in: a
    process that holds Jupyter's ZMQ threads (a notebook kernel, a test that ran one) can
    give a worker a lock that is never released, and the pool then waits forever (seen in
    the test suite). The forkserver is a fresh, single-threaded process that has imported
    :data:`PRELOAD`; workers are forked from it, so they start clean and without paying
    for the imports again.

    Returns
    -------
    multiprocessing.context.BaseContext
    """
    import multiprocessing as mp
    if "forkserver" not in mp.get_all_start_methods():
        return mp.get_context()
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(list(PRELOAD))
    return ctx


def start_pool_early() -> None:
    """Start the forkserver now (it imports :data:`PRELOAD` while this process goes on),
    so that the first pool's workers are ready sooner; a no-op where there is none."""
    if pool_context().get_start_method() == "forkserver":
        from multiprocessing import forkserver
        forkserver.ensure_running()


def default_executor(jobs: int | None = None) -> cf.Executor:
    """The local process pool (``jobs`` workers, default one per core), shared by the calls
    of this process; a :class:`SerialExecutor` for ``jobs=1`` or inside a worker.

    Parameters
    ----------
    jobs : int, optional
        Worker processes (default one per core; 1: serial).

    Returns
    -------
    concurrent.futures.Executor
    """
    global _POOL
    jobs = jobs or os.cpu_count() or 1
    if jobs == 1 or _IN_WORKER:
        return SerialExecutor()
    if _POOL is None or getattr(_POOL, "_max_workers", None) != jobs:
        if _POOL is not None:
            _POOL.shutdown()
        _POOL = cf.ProcessPoolExecutor(max_workers=jobs, initializer=_mark_worker,
                                       mp_context=pool_context())
        atexit.register(_POOL.shutdown)        # before the interpreter tears modules down
    return _POOL


def _call(blob: bytes) -> bytes:
    """Run a job sent as cloudpickle bytes ``(func, args, kwargs)`` and return its result
    as cloudpickle bytes: functions and classes defined in ``__main__`` (a script, a
    notebook, the main command) travel by value, so a worker that did not import them
    (the forkserver's) can still run them."""
    func, args, kwargs = cloudpickle.loads(blob)
    return cloudpickle.dumps(func(*args, **kwargs))


def code_fingerprint(root: Path = ROOT, packages=PACKAGES) -> str:
    """sha256 of every source file of ``packages``, the URDFs they ship, the versions
    of Python and of :data:`DEPENDENCIES` (absent ones count as absent), the default
    backend (:func:`robot.backends.default_backend`), the default integrator of a
    held-Q period (:func:`robot.simulate.period_settings`, ``ZH_INTEGRATOR``) and the law's
    implementation (:func:`robot.controller.law_choice`, ``ZH_LAW``).

    Parameters
    ----------
    root : pathlib.Path
        The repository folder holding ``packages``.
    packages : tuple of str
        The packages whose source files count.

    Returns
    -------
    str
        A hex digest; any edit of a counted file or a version change changes it.
    """
    h = hashlib.sha256()
    for pkg in packages:
        for path in sorted((root / pkg).rglob("*")):
            if path.suffix in (".py", ".urdf") and "__pycache__" not in path.parts:
                h.update(str(path.relative_to(root)).encode())
                h.update(path.read_bytes())
    h.update(f"{sys.version}|{platform.machine()}".encode())
    from robot.backends import default_backend   # what backend=None means on this machine
    h.update(f"default backend={default_backend()}".encode())
    from robot.paper import PERIOD
    from robot.simulate import period_settings  # what settings=None integrates with
    h.update(f"default integrator={period_settings(PERIOD).method}".encode())
    from robot.controller import law_choice      # the law's implementation (ZH_LAW)
    h.update(f"law={law_choice()}".encode())
    for dep in DEPENDENCIES:
        try:
            version = metadata.version(dep)
        except metadata.PackageNotFoundError:
            version = "absent"
        h.update(f"{dep}={version}".encode())
    return h.hexdigest()


class RunCache:
    """Results on disk, ``directory/<key>.pkl``; see the module docstring for the key."""

    def __init__(self, directory, fingerprint: str | None = None):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.fingerprint = fingerprint or code_fingerprint()

    def key(self, job: Job) -> str:
        """The cache key of ``job``: sha256 of the fingerprint, the function's import name
        and its arguments.

        Parameters
        ----------
        job : Job
            The job.

        Returns
        -------
        str
            A hex digest.
        """
        func = f"{job.func.__module__}.{job.func.__qualname__}"
        payload = pickle.dumps((self.fingerprint, func, job.args, sorted(job.kwargs.items())),
                               protocol=4)
        return hashlib.sha256(payload).hexdigest()

    def get(self, key) -> bytes | None:
        """The stored result under ``key``, or None.

        Parameters
        ----------
        key : str
            A key of :meth:`key`.

        Returns
        -------
        bytes or None
            The pickled result.
        """
        path = self.directory / f"{key}.pkl"
        return path.read_bytes() if path.exists() else None

    def put(self, key, blob: bytes) -> None:
        """Store ``blob`` under ``key``, atomically (no half-written entry).

        Parameters
        ----------
        key : str
            A key of :meth:`key`.
        blob : bytes
            The pickled result.
        """
        tmp = self.directory / f"{key}.tmp{os.getpid()}"
        tmp.write_bytes(blob)
        tmp.replace(self.directory / f"{key}.pkl")     # atomic: no half-written entry


def run_jobs(jobs, executor: cf.Executor | None = None, cache: RunCache | None = None,
             progress: bool | None = None, desc: str = "runs", then=None) -> dict:
    """``{job.name: result}`` for ``jobs``, computed on ``executor`` (default
    :func:`default_executor`), taken from ``cache`` where present and stored there after.

    ``then(name, results)``, if given, is called as each job finishes (``results``: every
    result so far) and returns further jobs to schedule at once: a job that needs the
    results of others starts as soon as they are in, while the rest still run.
    ``progress``: a tqdm bar (None: only when stderr is a terminal).

    Parameters
    ----------
    jobs : iterable of Job
        The jobs, each with a unique name.
    executor : concurrent.futures.Executor, optional
        Where they run.
    cache : RunCache, optional
        The on-disk cache (None: no cache).
    progress : bool, optional
        Show a tqdm bar (None: only when stderr is a terminal).
    desc : str
        The progress bar's label.
    then : callable, optional
        ``then(name, results)`` → further jobs, called as each job finishes.

    Returns
    -------
    dict
        ``{job name: result}`` of every job run, the scheduled ones included.
    """
    executor = executor or default_executor()
    results, pending, names, keys = {}, {}, [], {}
    bar = None
    if not _IN_WORKER and (progress or (progress is None and sys.stderr.isatty())):
        from tqdm import tqdm
        bar = tqdm(total=0, desc=desc, unit="job", leave=False)
    ready = []                       # finished (from the cache) but not yet reported

    def schedule(batch):
        batch = list(batch)
        new = [j.name for j in batch]
        if len(set(new)) != len(new) or set(new) & set(names):
            raise ValueError(f"job names must be unique, got {names + new}")
        names.extend(new)
        if bar is not None:
            bar.total += len(batch)
            bar.refresh()
        for job in batch:
            if cache is not None and job.cacheable:
                keys[job.name] = cache.key(job)
            blob = cache.get(keys[job.name]) if job.name in keys else None
            if blob is not None:
                results[job.name] = pickle.loads(blob)
                ready.append(job.name)
            else:
                blob = cloudpickle.dumps((job.func, job.args, job.kwargs))
                pending[executor.submit(_call, blob)] = job.name

    def finished(name):
        if bar is not None:
            bar.update(1)
        if then is not None:
            schedule(then(name, results))

    try:
        schedule(jobs)
        while ready or pending:
            while ready:
                finished(ready.pop(0))
            if not pending:
                break
            done, _ = cf.wait(list(pending), return_when=cf.FIRST_COMPLETED)
            for future in done:
                name = pending.pop(future)
                blob = future.result()
                results[name] = pickle.loads(blob)
                if name in keys:
                    cache.put(keys[name], blob)
                finished(name)
    finally:
        if bar is not None:
            bar.close()
    return {name: results[name] for name in names}


def pmap(func, items, executor: cf.Executor | None = None, progress: bool | None = None,
         **kwargs) -> list:
    """``[func(item, **kwargs) for item in items]`` on ``executor`` (default
    :func:`default_executor`), in order; a progress bar on a terminal for more than one item
    (``progress``: as :func:`run_jobs`).

    Parameters
    ----------
    func : callable
        An importable, picklable function.
    items : iterable
        Its first arguments.
    executor : concurrent.futures.Executor, optional
        Where the calls go.
    progress : bool, optional
        Show a progress bar (None: only on a terminal).
    **kwargs
        The same keyword arguments for every call.

    Returns
    -------
    list
        The results, in the order of ``items``.
    """
    jobs = [Job(str(i), func, (item,), kwargs) for i, item in enumerate(items)]
    if len(jobs) < 2:
        progress = False
    name = getattr(func, "func", func).__name__           # a functools.partial's too
    out = run_jobs(jobs, executor, progress=progress, desc=name.strip("_"))
    return [out[str(i)] for i in range(len(jobs))]
