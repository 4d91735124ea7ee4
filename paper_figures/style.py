"""One style for every figure of the package (a context, never a global change on import)."""
import contextlib

import matplotlib

PAPER_STYLE = {
    "figure.figsize": (6.4, 4.0),
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "lines.linewidth": 1.6,
    "legend.frameon": False,
    "svg.hashsalt": "zhang-huang-1985",
    "pdf.compression": 6,
}


@contextlib.contextmanager
def paper_style():
    """Matplotlib rc context with the package's figure style."""
    with matplotlib.rc_context(PAPER_STYLE):
        yield


def save(fig, out_dir, name):
    """Write ``name``.png and ``name``.pdf (PDF without a creation date, so reruns match)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in ("png", "pdf"):
        path = out_dir / f"{name}.{ext}"
        meta = {"CreationDate": None} if ext == "pdf" else {"Software": None}
        fig.savefig(path, metadata=meta, bbox_inches="tight")
        paths.append(path)
    return paths


def make_figure(plot, data, out_dir, name):
    """Draw ``plot(data)`` in the package style, save it as ``name`` and close it."""
    import matplotlib.pyplot as plt
    with paper_style():
        fig = plot(data)
        paths = save(fig, out_dir, name)
        plt.close(fig)
    return paths


def files_of(draw, *args, **kwargs) -> dict:
    """Run ``draw(*args, folder, **kwargs)`` in a fresh folder and return what it wrote,
    ``{name: bytes}``: a figure's result is its files, so the run cache keeps it like any
    other result."""
    import tempfile
    from pathlib import Path
    matplotlib.use("Agg")
    with tempfile.TemporaryDirectory(prefix="zh-figures-") as folder:
        draw(*args, Path(folder), **kwargs)
        return {p.name: p.read_bytes() for p in sorted(Path(folder).iterdir())}
