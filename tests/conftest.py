import os

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("ci", max_examples=25, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", max_examples=100, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

# the main command's run cache: one fresh folder per test session, so tests never read
# (or fill) a user's ~/.cache/zhanghuang-tracking
if "ZH_CACHE_DIR" not in os.environ:
    import tempfile
    os.environ["ZH_CACHE_DIR"] = tempfile.mkdtemp(prefix="zh-test-cache-")


#: test files that run the course's notebooks: one xdist group, so one kernel at a time and
#: one set of executed notebooks (the ``executed`` fixture) for all of them
COURSE_FILES = {"test_notebooks", "test_site"}


def pytest_collection_modifyitems(config, items):
    """Groups for pytest-xdist's ``--dist loadgroup`` (see pyproject.toml): the tests of one
    file stay on one worker, so that its module-scoped fixtures are built once. The
    notebook runs of tests/test_notebooks.py are one group too, so that only one Jupyter
    kernel runs at a time (with one kernel per worker, notebook 05 once took ten minutes
    instead of twenty seconds in the full suite)."""
    import pytest
    group = {}
    for item in items:
        name = item.module.__name__.rsplit(".", 1)[-1]
        group[item] = "course" if name in COURSE_FILES else name
        item.add_marker(pytest.mark.xdist_group(group[item]))
        # the course's notebook runs and site builds take minutes: not in the quick set
        if SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)
    # the longest groups first (pyproject.toml keeps this order: --no-loadscope-reorder),
    # so that the last group a worker starts is a short one
    rank = {g: i for i, g in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(group[item], len(rank)))


#: the groups that take longest (measured: the course's notebooks and sites about 200 s,
#: the registry recomputed 80 s, the synthetic class and the Gradescope kit 75 s), in order
LONGEST_FIRST = ("course", "test_claims", "test_grading", "test_claim_readings",
                 "test_reproducibility", "test_parallel", "test_claim_flips",
                 "test_course_checks", "test_symbolic_arms", "test_proofs")


#: fixtures that run every course notebook (``executed``) or build the sites on them
SLOW_FIXTURES = {"executed", "sites"}


@pytest.fixture(scope="session")
def executed(tmp_path_factory):
    """Each course notebook in each version, run once in a fresh kernel with
    ZH_NOTEBOOK_FAST=1 and MPLBACKEND=Agg exported, in a folder with the files that version
    has (the student's: the hand-out's checks, sealed answer key and registry, no
    exercises.py): ``executed(path, version)`` (shared by the notebook and site tests)."""

    import nbformat
    from notebooks import build, handout
    cache, folders = {}, {}

    def get(path, version):
        if version not in folders:
            folders[version] = tmp_path_factory.mktemp(f"course-{version}")
            handout.support_files(folders[version], version)
        folder = folders[version]
        if (path, version) not in cache:
            nb = build.version_of(nbformat.read(path, as_version=4), version)
            with pytest.MonkeyPatch.context() as mp:      # only while the kernel starts
                mp.setenv("ZH_NOTEBOOK_FAST", "1")
                # as many shells and CI setups export it: the build must plot inline anyway
                # (build.execute raises on a plotting cell without a figure)
                mp.setenv("MPLBACKEND", "Agg")
                cache[path, version] = build.execute(nb, folder)
        return cache[path, version]
    return get
