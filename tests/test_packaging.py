"""The distribution: its declared lower bounds against the oldest versions the suite ran
on, its data folders against setuptools' list of packages, and the wheel: built, unpacked
away from the checkout, and the commands run from it."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.version import Version

if sys.version_info >= (3, 11):
    import tomllib
else:                                    # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def _pins(text: str) -> dict:
    pins = {}
    for line in text.splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, _, version = line.partition("==")
            pins[name.strip().lower()] = Version(version.strip())
    return pins


def _lower_bounds(dependencies) -> dict:
    """``{name: the version of its >= bound}`` of every requirement without a marker (one
    with a marker, tomli for Python < 3.11, is for a Python the oldest run was not on)."""
    out = {}
    for text in dependencies:
        req = Requirement(text)
        if req.marker is not None:
            continue
        bounds = [Version(s.version) for s in req.specifier if s.operator == ">="]
        if len(bounds) != 1:
            raise ValueError(f"{text!r}: expected one >= bound")
        out[req.name.lower()] = bounds[0]
    return out


def _disagreements(bounds: dict, pins: dict) -> list:
    """What the constraints file says that the bounds do not: a dependency without a pin,
    a pin for no dependency, a pin that is not a release of its bound's series (the bound
    1.24 takes 1.24.x, the bound 0.10.1 only 0.10.1.x)."""
    bad = [f"{n}: no pin" for n in bounds if n not in pins]
    bad += [f"{n}: pinned but not a dependency" for n in pins if n not in bounds]
    for name in set(bounds) & set(pins):
        low, pin = bounds[name].release, pins[name].release
        if pin[:len(low)] != low:
            bad.append(f"{name}: bound {bounds[name]}, pinned {pins[name]}")
    return bad


def test_the_oldest_versions_run_are_the_declared_lower_bounds():
    pins = _pins((ROOT / "tests" / "minimum_versions.txt").read_text(encoding="utf-8"))
    assert _disagreements(_lower_bounds(PROJECT["project"]["dependencies"]), pins) == []


def test_a_moved_bound_or_a_missing_pin_is_named():
    pins = _pins("numpy==1.24.4\ncontrol==0.10.1\n# a comment\nscipy==1.10.1  # trailing\n")
    assert _disagreements(_lower_bounds(["numpy>=1.24", "control>=0.10.1", "scipy>=1.10"]),
                          pins) == []
    assert _disagreements(_lower_bounds(["numpy>=1.25", "control>=0.10.1", "scipy>=1.10"]),
                          pins) == ["numpy: bound 1.25, pinned 1.24.4"]
    assert _disagreements(_lower_bounds(["numpy>=1.24", "control>=0.10", "scipy>=1.10"]),
                          pins) == []             # 0.10.1 is a release of the 0.10 series
    assert _disagreements(_lower_bounds(["numpy>=1.24", "control>=0.10.2", "scipy>=1.10"]),
                          pins) == ["control: bound 0.10.2, pinned 0.10.1"]
    assert _disagreements(_lower_bounds(["numpy>=1.24", "control>=0.10.1"]), pins) == [
        "scipy: pinned but not a dependency"]
    assert _disagreements(_lower_bounds(["numpy>=1.24", "control>=0.10.1", "scipy>=1.10",
                                         "tqdm>=4.60", "tomli>=1; python_version < '3.11'"]),
                          pins) == ["tqdm: no pin"]
    with pytest.raises(ValueError, match="one >= bound"):
        _lower_bounds(["numpy"])


def _data_folders_not_listed(files, packages) -> list:
    """The folders inside a listed package that hold files but are not listed themselves
    (setuptools warns about each: "Package … is absent from the `packages` configuration")."""
    listed = set(packages)
    missing = set()
    for f in files:
        parts = Path(f).parts[:-1]
        for k in range(2, len(parts) + 1):
            if ".".join(parts[:k - 1]) in listed and ".".join(parts[:k]) not in listed:
                missing.add(".".join(parts[:k]))
    return sorted(missing)


def _tracked(*paths) -> list:
    """The files git tracks under ``paths`` (the repository's root by default)."""
    done = subprocess.run(["git", "ls-files", "-z", *paths], cwd=ROOT, capture_output=True,
                          text=True)
    if done.returncode != 0 or not done.stdout:          # pragma: no cover
        pytest.skip("not a git checkout")
    return [f for f in done.stdout.split("\0") if f]


def test_every_folder_of_a_package_is_listed():
    packages = PROJECT["tool"]["setuptools"]["packages"]
    files = _tracked(*{p.split(".")[0] for p in packages})
    assert _data_folders_not_listed(files, packages) == []
    assert _data_folders_not_listed(files, [p for p in packages if p != "robot.arms"]) == [
        "robot.arms"]


def _run(args, cwd, env):
    done = subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, f"{args}: {done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    return done.stdout


@pytest.mark.slow
def test_the_wheel_holds_what_the_commands_read(tmp_path):
    """The wheel built from the tracked files, unpacked away from the checkout: the arms'
    URDFs, the system files, the committed claims the report keeps and the lessons are in
    it, and the commands run from it."""
    import os
    import shutil
    src = tmp_path / "src"
    for f in _tracked():
        if (ROOT / f).is_file():
            (src / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / f, src / f)
    _run(["-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp_path / "wheel"), str(src)],
         tmp_path, None)
    wheel, = (tmp_path / "wheel").glob("*.whl")
    site = tmp_path / "site"
    _run(["-m", "pip", "install", "-q", "--no-deps", "--target", str(site), str(wheel)],
         tmp_path, None)
    env = dict(os.environ, PYTHONPATH=str(site), ZH_CACHE_DIR=str(tmp_path / "cache"),
               MPLBACKEND="Agg")
    run = tmp_path / "run"
    run.mkdir()
    where = _run(["-c", "import robot, theory, paper_figures, notebooks\n"
                  "from robot.arms import panda, ur5\n"
                  "print(ur5().dof, panda().dof)\n"
                  "print(*(m.__file__ for m in (robot, theory, paper_figures, notebooks)))"],
                 run, env).split("\n")
    assert where[0] == "6 7"
    assert all(path.startswith(str(site)) for path in where[1].split())
    out = _run(["-m", "theory", "check", str(site / "theory" / "files" / "pendulum.toml")],
               run, env)
    assert "holds" in out
    # the theory's claims measured, the others kept from the committed claims.json and
    # annotated from reproducibility.json: both have to be in the wheel
    out = _run(["-m", "paper_figures", "--only", "theory", "--no-figures", "--out",
                str(run / "out")], run, env)
    now, kept = map(int, re.search(r"\((\d+) claims measured now, (\d+) kept", out).groups())
    assert now > 0 and kept > 0 and (run / "out" / "report.md").exists()
    _run(["-m", "notebooks.build", "--out", str(run / "course"), "--version", "student"], run,
         env)
    assert len(list((run / "course").rglob("*.ipynb"))) == 6
