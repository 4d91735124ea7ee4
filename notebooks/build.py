"""Build the student and the teacher versions of the course from the notebooks here.

    python notebooks/build.py --out course            # course/student and course/teacher
    python notebooks/build.py --out course --execute  # the same, run top to bottom

The notebooks in this folder are the one source. An exercise is four cells: the prompt
(markdown, ``### Exercise N``), the student's cell (tag ``student``: ``answer = None``),
the worked solution (tag ``solution``: a ``#### Solution`` markdown cell and the code that
sets ``answer``), and the check (untagged: ``check("NN.k", answer)``). The student version
drops the ``solution`` cells; the teacher version drops the ``student`` cells and keeps
the solutions visible. Both are written without outputs unless ``--execute``, each with
the files its lessons import: ``checks.py`` and, for the teacher, ``exercises.py`` (the
right answers); for the student, the sealed ``answer_key.json`` and ``registry.json``
instead (the student's folder is the hand-out of ``python notebooks/handout.py``).
"""
from __future__ import annotations

import argparse
import contextlib
import copy
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
VERSIONS = ("student", "teacher")
#: the tags each version removes: the student's drops the solutions and the teacher's
#: notes (a cell that would give an exercise's answer away, such as a worked follow-up)
DROP = {"student": ("solution", "teacher"), "teacher": ("student",)}


def notebooks(folder: Path = HERE) -> list[Path]:
    """The lessons, in order (``01_…ipynb`` … ``06_…ipynb``)."""
    return sorted(folder.glob("[0-9][0-9]_*.ipynb"))


def version_of(nb, version: str):
    """A copy of the notebook ``nb`` (nbformat node) as ``version`` sees it, outputs cleared."""
    if version not in VERSIONS:
        raise ValueError(f"version must be one of {VERSIONS}, got {version!r}")
    out = copy.deepcopy(nb)
    out.cells = [c for c in out.cells
                 if not set(DROP[version]) & set(c.metadata.get("tags", []))]
    for c in out.cells:
        c.metadata.pop("jupyter", None)          # no collapsed or hidden cells
        if c.cell_type == "code":
            c.outputs, c.execution_count = [], None
    out.metadata["course_version"] = version
    return out


@contextlib.contextmanager
def kernel():
    """A kernel manager for one fresh kernel, and the environment to start it with;
    shuts the kernel down on exit.

    The kernel talks over IPC sockets in a folder of its own, not over TCP ports on
    localhost: with TCP, a new kernel can be given a port that a kernel just shut down (or
    another process) was using, and a run of the test suite hung now and then with the
    kernel idle and the client still waiting for a reply. The kernel manager is the
    asynchronous one: with the synchronous one, nbclient waits on the kernel's output
    channel with no time limit, and a cell that loops without printing never times out.
    The kernel plots inline whatever the caller's shell exports (``MPLBACKEND=Agg`` is
    common in CI and would leave every plotting cell without an image).
    """
    import os
    import tempfile

    from jupyter_client.manager import AsyncKernelManager
    from jupyter_core.utils import run_sync

    env = dict(os.environ, MPLBACKEND=INLINE_BACKEND)
    with tempfile.TemporaryDirectory(prefix="zh-kernel-") as sockets:
        km = AsyncKernelManager(kernel_name="python3", transport="ipc",
                                ip=str(Path(sockets) / "kernel"))
        try:
            yield km, env
        finally:
            # nbclient shuts down only the kernels it started itself
            if km.has_kernel:
                run_sync(km.shutdown_kernel)(now=True)


#: the longest a cell may run (s): the slowest cell of the six lessons took 4.9 s here
CELL_TIMEOUT = 120
#: how long one wait on a kernel channel lasts before it looks again (s)
POLL_SLICE = 0.25


def _sliced(inner):
    """A channel's ``get_msg`` (``inner``) that waits in slices of :data:`POLL_SLICE` up to the same
    deadline. A single long wait can miss the socket's wake-up (zmq's descriptor signals
    edges, and a message that lands as the wait is being armed goes unnoticed): the wait
    then ends only at its timeout, where the message is found and the run goes on as if
    nothing happened. Lesson 02's check cell was seen to wait the whole per-cell limit
    (600 s, then 40 s with a limit of 40 s) in about one run in four under load; each
    slice's end looks again."""
    import time
    from queue import Empty

    async def get_msg(timeout=None, **kw):
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = POLL_SLICE if deadline is None else \
                min(POLL_SLICE, max(0.0, deadline - time.monotonic()))
            try:
                return await inner(timeout=left, **kw)
            except Empty:
                if deadline is not None and time.monotonic() >= deadline:
                    raise
    return get_msg


def client(nb, km, **kw):
    """An ``nbclient.NotebookClient`` for ``nb`` on the kernel manager ``km`` whose
    channel waits are sliced (:func:`_sliced`); ``kw`` as nbclient takes them.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.
    km : jupyter_client.AsyncKernelManager
        From :func:`kernel`.
    **kw
        NotebookClient's options (``timeout``, ``allow_errors``, ``resources``, …).

    Returns
    -------
    nbclient.NotebookClient
    """
    import nbclient

    class Client(nbclient.NotebookClient):
        async def async_start_new_kernel_client(self):
            kc = await super().async_start_new_kernel_client()
            for channel in (kc.shell_channel, kc.iopub_channel):
                channel.get_msg = _sliced(channel.get_msg)
            return kc
    return Client(nb, km=km, kernel_name="python3", **kw)


def execute(nb, folder: Path, timeout: int = CELL_TIMEOUT):
    """Run ``nb`` top to bottom in a fresh kernel (:func:`kernel`) with ``folder`` as its
    working directory; raises if a plotting cell shows no figure, or if a cell runs
    longer than ``timeout`` seconds."""
    with kernel() as (km, env):
        client(nb, km, timeout=timeout, resources={"metadata": {"path": str(folder)}}
               ).execute(env=env)
    missing = cells_without_figures(nb)
    if missing:
        raise RuntimeError(f"{nb.metadata.get('title', 'notebook')}: the plotting cells "
                           f"{missing} produced no figure")
    return nb


#: the backend the course's kernels plot with
INLINE_BACKEND = "module://matplotlib_inline.backend_inline"
#: a code cell that makes a figure contains one of these
_PLOTTING = ("plt.subplots(", "plt.figure(", "plt.show(")


def cells_without_figures(nb) -> list:
    """The indices of the code cells that make a figure but have no image among their
    outputs (what an executed notebook shows when the kernel's backend draws nowhere).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An executed notebook.

    Returns
    -------
    list of int
    """
    out = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code" or not any(s in cell.source for s in _PLOTTING):
            continue
        shown = any(k.startswith("image/") or k == "application/vnd.jupyter.widget-view+json"
                    for o in cell.get("outputs", []) for k in o.get("data", {}))
        if not shown:
            out.append(i)
    return out


def build(out: Path, versions=VERSIONS, run: bool = False, source: Path = HERE) -> list[Path]:
    """Write each version's notebooks under ``out/<version>/``, with the files they need
    (:func:`handout.support_files`: the student's is the hand-out, without the answers)."""
    import nbformat

    from notebooks import handout
    written = []
    for version in versions:
        folder = Path(out) / version
        handout.support_files(folder, version)
        for path in notebooks(source):
            nb = version_of(nbformat.read(path, as_version=4), version)
            if run:
                execute(nb, folder)
            nbformat.write(nb, folder / path.name)
            written.append(folder / path.name)
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python notebooks/build.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--version", choices=VERSIONS + ("both",), default="both")
    parser.add_argument("--execute", action="store_true",
                        help="run each notebook top to bottom and keep the outputs")
    args = parser.parse_args(argv)
    versions = VERSIONS if args.version == "both" else (args.version,)
    for path in build(args.out, versions, args.execute):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
