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
    file stay on one worker, so that its module-scoped fixtures are built once, except in
    tests/test_notebooks.py, where each notebook is a group of its own (its teacher and
    student runs, cached by a module fixture, are the suite's longest tests)."""
    import pytest
    for item in items:
        group = item.module.__name__
        if group.endswith("test_notebooks"):
            path = getattr(item, "callspec", None) and item.callspec.params.get("path")
            if path is not None:
                group += f":{path.stem[:2]}"
            elif item.name.startswith("test_fast_mode"):
                group += ":05"                  # it reads notebook 05's teacher run
        item.add_marker(pytest.mark.xdist_group(group))
