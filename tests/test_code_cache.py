"""Compiled code kept between processes (robot.codegen.disk_cached): made once, loaded after,
keyed by what decides it, and never trusted when it does not load."""
import subprocess
import sys

import numpy as np
import pytest

from robot import codegen
from robot.model import paper_robot


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ZH_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("ZH_CODE_CACHE", raising=False)
    return tmp_path / "llvm"


def _counting():
    made = []

    def make():
        made.append(1)
        return ("made", len(made))
    return make, made


def test_made_once_then_loaded(cache):
    make, made = _counting()
    model = paper_robot()
    assert codegen.disk_cached("test", model, make) == ("made", 1)
    assert codegen.disk_cached("test", model, make) == ("made", 1)      # from the file
    assert len(made) == 1 and len(list(cache.glob("test-*.pkl"))) == 1


def test_the_key_holds_the_arm_and_the_kind(cache):
    make, made = _counting()
    codegen.disk_cached("test", paper_robot(), make)
    codegen.disk_cached("other", paper_robot(), make)
    codegen.disk_cached("test", paper_robot(density=400.0), make)
    assert len(made) == 3 and len(list(cache.glob("*.pkl"))) == 3


def test_a_file_that_does_not_load_is_made_again(cache):
    make, made = _counting()
    codegen.disk_cached("test", paper_robot(), make)
    path, = cache.glob("test-*.pkl")
    path.write_bytes(b"not a pickle")
    assert codegen.disk_cached("test", paper_robot(), make) == ("made", 2)
    assert codegen.disk_cached("test", paper_robot(), make) == ("made", 2)   # rewritten


def test_it_can_be_turned_off(cache, monkeypatch):
    monkeypatch.setenv("ZH_CODE_CACHE", "0")
    make, made = _counting()
    codegen.disk_cached("test", paper_robot(), make)
    codegen.disk_cached("test", paper_robot(), make)
    assert len(made) == 2 and not cache.exists()


@pytest.mark.skipif(not __import__("robot.backends", fromlist=["x"]).llvm_available(),
                    reason="needs symengine's LLVM backend")
def test_a_second_process_loads_the_compiled_law_and_computes_the_same(tmp_path):
    """The first process compiles and writes; the second loads in well under the compile's
    time and gives the same bits."""
    code = """
import sys, numpy as np
from robot.compiled_law import compiled_law
from robot.model import paper_robot
law = compiled_law(paper_robot())
x = np.random.default_rng(0).normal(size=6 + 3 + 6 + 15 + 4)   # θ, φ, θ̇, the jets, gains
print(law.generation_seconds, *law._func(x).tolist())
"""
    env = {"ZH_CACHE_DIR": str(tmp_path), "PATH": "/usr/bin:/bin"}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, check=True).stdout.split() for _ in range(2)]
    (t1, *v1), (t2, *v2) = runs
    assert v1 == v2 and len(v1) > 20
    assert float(t2) < 0.2 < float(t1) or float(t2) < float(t1) / 5, (t1, t2)
    assert len(list((tmp_path / "llvm").glob("law-*.pkl"))) == 1
    assert np.all(np.isfinite(np.array(v1, dtype=float)))
