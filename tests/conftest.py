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
