import os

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


def pytest_collection_modifyitems(config, items):
    """Groups for pytest-xdist's ``--dist loadgroup`` (see pyproject.toml): the tests of one
    file stay on one worker, so that its module-scoped fixtures are built once. The
    notebook runs of tests/test_notebooks.py are one group too, so that only one Jupyter
    kernel runs at a time (with one kernel per worker, notebook 05 once took ten minutes
    instead of twenty seconds in the full suite)."""
    import pytest
    for item in items:
        item.add_marker(pytest.mark.xdist_group(item.module.__name__))
