"""Numpydoc docstrings of the public functions and of the public methods of the public
classes (the modules of the site's API reference).

As python-control's docstring test does: every parameter in a function's signature must be
documented in its Parameters section (not merely a heading; ``self`` excepted), and a
function that returns something has a Returns (or Yields) section. A method without a
docstring of its own inherits the one of the class it overrides (as Sphinx shows it).
A parameter that keeps one meaning across a module is documented once, in the module's
conventions (a paragraph that begins "Conventions", then a definition list of ``name``
terms), and its functions need not repeat it. Every public function and method meets
this; a new one joins the rule as it lands.
"""
import importlib
import inspect
import re
from pathlib import Path

import pytest

numpydoc = pytest.importorskip("numpydoc.docscrape")

from notebooks import build_site  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

def conventions(module) -> set:
    """The names the module's docstring documents once for all its functions: the
    ````name```` terms of the definition list after the line that begins "Conventions"."""
    doc = inspect.getdoc(module) or ""
    if "\nConventions" not in "\n" + doc:
        return set()
    tail = ("\n" + doc).split("\nConventions", 1)[1]
    return set(re.findall(r"^``(\w+)``$", tail, flags=re.M))


def _public_functions():
    for package in build_site.API_PACKAGES:
        for name in build_site.api_modules(package):
            module = importlib.import_module(name)
            for attr in module.__all__:        # an API module declares it (build_site)
                obj = getattr(module, attr, None)
                known = conventions(module)
                if inspect.isfunction(obj) and obj.__module__ == name:
                    yield f"{name}.{attr}", obj, known
                if inspect.isclass(obj) and obj.__module__ == name:
                    for method, func in vars(obj).items():
                        if not method.startswith("_") and inspect.isfunction(func):
                            yield (f"{name}.{attr}.{method}", getattr(obj, method),
                                   known | _inherited_conventions(obj, method, func))


def _inherited_conventions(cls, method, func) -> set:
    """For a method without a docstring of its own: the conventions of the module of the
    class whose docstring it inherits (where that docstring's names are documented)."""
    if func.__doc__ is not None:
        return set()
    for base in cls.__mro__[1:]:
        if getattr(vars(base).get(method), "__doc__", None):
            return conventions(importlib.import_module(base.__module__))
    return set()


def problems(func, known=frozenset()) -> list[str]:
    """What the numpydoc docstring of ``func`` lacks (empty when complete); ``known``: the
    names its module's conventions document."""
    doc = numpydoc.FunctionDoc(func, doc=inspect.getdoc(func) or "")
    documented = set(known)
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
    for name, func, known in _public_functions():
        seen += 1
        missing = problems(func, known)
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
    # a name the module's conventions document needs no entry of its own
    assert problems(heading_only, {"b"}) == ["no Returns section"]


def test_the_conventions_are_read_from_the_module_docstring():
    import types

    import robot.kinematics
    assert {"model", "theta", "dtheta", "phi", "frames"} <= conventions(robot.kinematics)
    planted = types.ModuleType("planted", "Summary.\n\n``q`` is not a convention.\n\n"
                                           "Conventions:\n\n``theta``\n    Angles.\n")
    assert conventions(planted) == {"theta"}
    assert conventions(types.ModuleType("bare", "No such paragraph.\n\n``theta``\n")) == set()
