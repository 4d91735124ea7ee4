"""Independent runs in parallel, and an on-disk cache of their results that cannot go stale.

* :class:`Runner` runs a pipeline's calls (:class:`Task` s, declared first, each taking
  the results of others as arguments) on any ``concurrent.futures.Executor``: the local
  process pool of :func:`default_executor` (one worker per core), a
  :class:`SerialExecutor` (in this process, in order), or a distributed engine's executor
  (dask.distributed's ``Client(...).get_executor()``). A call starts once the results it
  takes are in. Calls and results travel as cloudpickle bytes, so results holding
  closures (a counter-example's dense target) can cross process boundaries too.
  :func:`pmap` is the same for one function over many items.
* :class:`RunCache` keeps each result on disk under a key made of the call's function,
  its arguments (pickled: a parameter, a backend or a model that differs gives another
  key; a task's result by its digest), and a fingerprint of the code: every source file
  of ``theory``, ``robot`` and ``paper_figures``, the shipped URDFs, and the versions of
  Python and of the numerical dependencies. Any change to any of them changes every key.
"""
from __future__ import annotations

import atexit
import concurrent.futures as cf
import hashlib
import os
import pickle
import platform
import sys
from importlib import metadata
from pathlib import Path

import cloudpickle

__all__ = ["Runner", "Task", "SerialExecutor", "default_executor", "pmap", "RunCache",
           "code_fingerprint", "pool_context", "start_pool_early", "PRELOAD"]

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("theory", "robot", "paper_figures")
DEPENDENCIES = ("numpy", "scipy", "sympy", "control", "symengine", "pin", "cloudpickle")

_IN_WORKER = False
_POOL: cf.Executor | None = None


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


def _call_digest(salt: str, func, args, kwargs) -> str:
    """sha256 of ``salt``, the function's import name and its arguments, a :class:`Task`
    among them by its digest."""
    name = f"{func.__module__}.{func.__qualname__}"
    args, kwargs = _replace_tasks((args, sorted(kwargs.items())), lambda t: ("task", t.digest))
    return hashlib.sha256(cloudpickle.dumps((salt, name, args, kwargs), protocol=4)).hexdigest()


class RunCache:
    """Results on disk, ``directory/<key>.pkl``; see the module docstring for the key."""

    def __init__(self, directory, fingerprint: str | None = None):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.fingerprint = fingerprint or code_fingerprint()

    def key(self, func, args: tuple, kwargs: dict) -> str:
        """The cache key of the call ``func(*args, **kwargs)``: sha256 of the fingerprint,
        the function's import name and its arguments (a :class:`Task` among them counts
        by the digest of its result).

        Parameters
        ----------
        func : callable
            An importable function.
        args : tuple
            Its positional arguments.
        kwargs : dict
            Its keyword arguments.

        Returns
        -------
        str
            A hex digest.
        """
        return _call_digest(self.fingerprint, func, args, kwargs)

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


class Task:
    """One call of a pipeline, ``func(*args, **kwargs)``, declared by :meth:`Runner.submit`.
    A task among the arguments of another (at the top level or inside a list, tuple or
    dict) stands for its result: the other starts once it is in. :meth:`result` gives the
    value after :meth:`Runner.run`."""

    __slots__ = ("func", "args", "kwargs", "here", "cost", "cacheable", "done", "value",
                 "_blob", "_digest", "_inputs")

    def __init__(self, func, args, kwargs, here=False, cost=1.0, cacheable=True):
        self.func, self.args, self.kwargs = func, args, kwargs
        self.here, self.cost, self.cacheable = here, cost, cacheable
        self.done, self.value, self._blob, self._digest = False, None, None, None
        found = []
        _replace_tasks((args, kwargs), lambda t: found.append(t) or t)
        self._inputs = tuple(found)

    def inputs(self) -> tuple:
        """The tasks among this one's arguments.

        Returns
        -------
        tuple of Task
        """
        return self._inputs

    def result(self):
        """The value of the call (after :meth:`Runner.run`).

        Returns
        -------
        object
        """
        if not self.done:
            raise RuntimeError(f"the task {self.func.__qualname__} has not run: call "
                               f"Runner.run() (or leave the runner's with block) first")
        return self.value

    def finish(self, value, blob: bytes | None = None) -> None:
        """Record the call's value.

        Parameters
        ----------
        value : object
            The result.
        blob : bytes, optional
            Its cloudpickle bytes, where they are at hand (from a worker or the cache).
        """
        self.done, self.value, self._blob = True, value, blob

    @property
    def blob(self) -> bytes:
        """The value as cloudpickle bytes (pickled once, on first need)."""
        if self._blob is None:
            self._blob = cloudpickle.dumps(self.value)
        return self._blob

    @property
    def digest(self) -> str:
        """What stands for this result in another task's key: sha256 of :attr:`blob`; for a
        call run here (``here=True``, a step that gathers other results), of the call itself
        (its function and arguments, a task among them by its digest), which its value
        follows from: a rerun whose calls all come from the cache then never pickles what
        such a step gathered."""
        if self._digest is None:
            self._digest = (_call_digest("here", self.func, self.args, self.kwargs) if self.here
                            else hashlib.sha256(self.blob).hexdigest())
        return self._digest


def _walk(obj, kind, f):
    """``obj`` with every instance of ``kind`` in it (through lists, tuples, named tuples
    and dict values) replaced by ``f(instance)``; ``obj`` itself where none is."""
    if isinstance(obj, kind):
        return f(obj)
    if isinstance(obj, (list, tuple)):
        items = [_walk(x, kind, f) for x in obj]
        if all(a is b for a, b in zip(items, obj)):
            return obj
        return type(obj)(*items) if hasattr(obj, "_fields") else type(obj)(items)
    if isinstance(obj, dict):
        items = {k: _walk(v, kind, f) for k, v in obj.items()}
        return obj if all(items[k] is obj[k] for k in obj) else dict(items)
    return obj


def _replace_tasks(obj, f):
    """``obj`` with every :class:`Task` in it replaced by ``f(task)``."""
    return _walk(obj, Task, f)


class _Sent:
    """A result travelling to a worker as the bytes it already is (not pickled again)."""

    __slots__ = ("blob",)

    def __init__(self, blob):
        self.blob = blob


def _call(blob: bytes) -> bytes:
    """Run a call sent as cloudpickle bytes ``(func, args, kwargs, sent)`` and return its
    result as cloudpickle bytes (``sent``: some arguments are results sent as their bytes):
    functions and classes defined in ``__main__`` (a script, a notebook, the main command)
    travel by value, so a worker that did not import them (the forkserver's) can still run
    them."""
    func, args, kwargs, sent = cloudpickle.loads(blob)
    if sent:
        args, kwargs = _walk((args, kwargs), _Sent, lambda x: cloudpickle.loads(x.blob))
    return cloudpickle.dumps(func(*args, **kwargs))


class Runner:
    """A pipeline's calls: declared with :meth:`submit`, then run by :meth:`run` (or on
    leaving a ``with`` block). Each call goes to ``executor`` (default
    :func:`default_executor`, the local process pool; a :class:`SerialExecutor` runs them
    here, in order) as soon as the tasks it takes are in, the costliest of the ready ones
    first; its result comes from ``cache`` (a :class:`RunCache`) where the same call ran
    before, and is stored there after. ``here=True`` runs a call in this process (cheap
    steps that gather results, or write files). ``progress``: a tqdm bar (None: only when
    stderr is a terminal).

    Parameters
    ----------
    executor : concurrent.futures.Executor, optional
        Where the calls run.
    cache : RunCache, optional
        The on-disk cache (None: no cache).
    progress : bool, optional
        Show a progress bar.
    desc : str
        The bar's label.
    """

    def __init__(self, executor: cf.Executor | None = None, cache: RunCache | None = None,
                 progress: bool | None = None, desc: str = "runs"):
        self.executor = executor or default_executor()
        self.cache = cache
        self.progress = not _IN_WORKER and (progress or (progress is None
                                                         and sys.stderr.isatty()))
        self.desc = desc
        self.tasks: list[Task] = []

    def submit(self, func, *args, here=False, cost=1.0, cacheable=True, **kwargs) -> Task:
        """Declare the call ``func(*args, **kwargs)``; a task among the arguments stands for
        its result.

        Parameters
        ----------
        func : callable
            An importable function (its import name is part of the cache key).
        *args
            Its positional arguments.
        here : bool
            Run it in this process (never cached), not in the pool: a step that gathers
            other results, whose value follows from its arguments (another task's key holds
            the call, not the value).
        cost : float
            Its rough relative cost: of the ready calls, the costliest start first.
        cacheable : bool
            False: always run it (a call whose effect is a file).
        **kwargs
            Its keyword arguments.

        Returns
        -------
        Task
        """
        task = Task(func, args, kwargs, here, cost, cacheable and not here)
        self.tasks.append(task)
        return task

    def run(self) -> None:
        """Run every declared call not yet done (calls declared meanwhile, too)."""
        bar = None
        if self.progress:
            from tqdm import tqdm
            bar = tqdm(total=0, desc=self.desc, unit="call", leave=False)
        pending, keys = {}, {}          # future → task; task → its cache key
        try:
            while True:
                flying = set(pending.values())
                waiting = [t for t in self.tasks if not t.done and t not in flying]
                ready = sorted((t for t in waiting if all(i.done for i in t.inputs())),
                               key=lambda t: -t.cost)
                if bar is not None and bar.total != len(self.tasks):
                    bar.total = len(self.tasks)
                    bar.refresh()
                for task in ready:
                    self._start(task, pending, keys)
                    if task.done and bar is not None:
                        bar.update(1)
                if any(t.done for t in ready):
                    continue            # a call run here, or cached, may free others
                if not pending:
                    if waiting:
                        raise RuntimeError(f"{len(waiting)} tasks wait on tasks that never "
                                           f"run (declared on another runner?)")
                    return
                done, _ = cf.wait(list(pending), return_when=cf.FIRST_COMPLETED)
                for future in done:
                    task = pending.pop(future)
                    blob = future.result()
                    task.finish(pickle.loads(blob), blob)
                    if task in keys:
                        self.cache.put(keys[task], blob)
                    if bar is not None:
                        bar.update(1)
        finally:
            if bar is not None:
                bar.close()

    def _start(self, task, pending, keys):
        """Run ``task`` here, answer it from the cache, or send it to the executor."""
        if task.here:
            args, kwargs = _replace_tasks((task.args, task.kwargs), Task.result)
            task.finish(task.func(*args, **kwargs))
            return
        if self.cache is not None and task.cacheable:
            keys[task] = self.cache.key(task.func, task.args, task.kwargs)
            blob = self.cache.get(keys[task])
            if blob is not None:
                task.finish(pickle.loads(blob), blob)
                return
        args, kwargs = _replace_tasks((task.args, task.kwargs), lambda t: _Sent(t.blob))
        blob = cloudpickle.dumps((task.func, args, kwargs, bool(task.inputs())))
        pending[self.executor.submit(_call, blob)] = task

    def __enter__(self):
        return self

    def __exit__(self, kind, value, traceback):
        if kind is None:
            self.run()
        return False


def pmap(func, items, executor: cf.Executor | None = None, progress: bool | None = None,
         **kwargs) -> list:
    """``[func(item, **kwargs) for item in items]`` on ``executor`` (default
    :func:`default_executor`), in order; a progress bar on a terminal for more than one item
    (``progress``: as :class:`Runner`'s).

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
    items = list(items)
    name = getattr(func, "func", func).__name__           # a functools.partial's too
    runner = Runner(executor, progress=False if len(items) < 2 else progress,
                    desc=name.strip("_"))
    tasks = [runner.submit(func, item, **kwargs) for item in items]
    runner.run()
    return [t.result() for t in tasks]
