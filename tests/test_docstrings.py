"""Numpydoc docstrings of the public functions and of the public methods of the public
classes (the modules of the site's API reference).

As python-control's docstring test does: every parameter in a function's signature must be
documented in its Parameters section (not merely a heading; ``self`` excepted), and a
function that returns something has a Returns (or Yields) section. A method without a
docstring of its own inherits the one of the class it overrides (as Sphinx shows it).
Every public function and method meets this; a new one joins the rule as it lands.
"""
import importlib
import inspect
from pathlib import Path

import pytest

numpydoc = pytest.importorskip("numpydoc.docscrape")

from notebooks import build_site  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

def _public_functions():
    for modules in build_site.API_MODULES.values():
        for name in modules:
            module = importlib.import_module(name)
            public = getattr(module, "__all__", None) or [
                n for n in vars(module) if not n.startswith("_")]
            for attr in public:
                obj = getattr(module, attr, None)
                if inspect.isfunction(obj) and obj.__module__ == name:
                    yield f"{name}.{attr}", obj
                if inspect.isclass(obj) and obj.__module__ == name:
                    for method, func in vars(obj).items():
                        if not method.startswith("_") and inspect.isfunction(func):
                            yield f"{name}.{attr}.{method}", getattr(obj, method)


def problems(func) -> list[str]:
    """What the numpydoc docstring of ``func`` lacks (empty when complete)."""
    doc = numpydoc.FunctionDoc(func, doc=inspect.getdoc(func) or "")
    documented = set()
    for param in doc["Parameters"]:
        for part in param.name.split(","):
            documented.add(part.strip().lstrip("*"))
    out = []
    for p in inspect.signature(func).parameters.values():
        if p.name not in documented and p.name != "self":
            out.append(f"parameter {p.name!r} not documented")
    returns_none = inspect.signature(func).return_annotation in (None, "None")
    if not returns_none and not doc["Returns"] and not doc["Yields"]:
        out.append("no Returns section")
    return out


def test_public_functions_and_methods_are_documented():
    seen, undocumented = 0, []
    for name, func in _public_functions():
        seen += 1
        missing = problems(func)
        if missing:
            undocumented.append(f"{name}: {'; '.join(missing)}")
    assert seen > 150
    assert not undocumented, "document these (numpydoc Parameters/Returns):\n" + "\n".join(
        undocumented)


def test_the_rule_catches_a_missing_parameter_and_a_missing_returns():
    def complete(a, b=1):
        """Add.

        Parameters
        ----------
        a, b : float

        Returns
        -------
        float
        """
        return a + b

    def heading_only(a, b):
        """Add.

        Parameters
        ----------
        a : float
        """
        return a + b

    assert problems(complete) == []
    assert problems(heading_only) == ["parameter 'b' not documented", "no Returns section"]
