"""The Examples of the package's docstrings run, and say what they print."""
import doctest
import importlib
import pkgutil

import pytest

import paper_figures
import robot
import theory


def _modules_with_examples():
    out = []
    for package in (theory, robot, paper_figures):
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            if info.name.endswith("__main__"):
                continue
            spec = importlib.util.find_spec(info.name)
            if spec.origin and spec.origin.endswith(".py"):
                with open(spec.origin, encoding="utf-8") as fh:
                    if ">>> " in fh.read():
                        out.append(info.name)
    return out


MODULES = _modules_with_examples()


def test_the_core_modules_have_examples():
    """The laws, the run, the arm and Section 3's theorems show their use, checked here."""
    assert {"robot.law", "robot.simulate", "robot.kinematics", "robot.dynamics", "robot.model",
            "robot.targets", "theory.laws", "theory.counterexamples", "theory.system",
            "theory.hurwitz", "theory.error_dynamics"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name} has no example that doctest finds"
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} fail"
