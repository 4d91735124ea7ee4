"""A small client of Chromium's DevTools protocol over ``--remote-debugging-pipe`` (JSON
messages separated by NUL bytes on file descriptors 3 and 4): enough for the tests to
open a page, log every request it makes, click, evaluate JavaScript and take
screenshots, with no package beyond the standard library."""
from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time

#: WebGL in software (SwiftShader): a headless machine without a GPU still draws
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu-sandbox", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run",
         "--disable-quic", "--remote-debugging-pipe")


def chromium() -> str | None:
    """The Chromium executable, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


def require_chromium() -> str:
    """The Chromium executable; a test without one is skipped, or fails with ``CI=true``
    (``.ci/run`` installs it)."""
    import pytest
    exe = chromium()
    if exe is None:
        if os.environ.get("CI") == "true":
            pytest.fail("CI=true but no Chromium: .ci/run installs Debian's chromium")
        pytest.skip("no headless Chromium on this machine (apt-get install chromium)")
    return exe


class Browser:
    """One headless Chromium with one page; ``requests`` lists every URL the page asked for.
    Use as a context manager."""

    def __init__(self, width=1000, height=700):
        exe = require_chromium()          # skipped without one, failed with CI=true
        self._profile = tempfile.mkdtemp(prefix="zh-chromium-")
        import fcntl

        def high(fd):            # above 4, so that moving one to 3 or 4 clobbers nothing
            moved = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
            os.close(fd)
            return moved
        to_browser_r, self._to_browser = map(high, os.pipe())
        self._from_browser, from_browser_w = map(high, os.pipe())
        # the browser reads commands on fd 3 and writes replies on fd 4 (dup2 makes them
        # inheritable; every other descriptor of ours closes on exec)
        self._proc = subprocess.Popen(
            [exe, *FLAGS, f"--user-data-dir={self._profile}",
             f"--window-size={width},{height}", "about:blank"],
            close_fds=False, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            preexec_fn=lambda: (os.dup2(to_browser_r, 3), os.dup2(from_browser_w, 4)))
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buffer, self._next_id, self.events, self.requests = b"", 0, [], []
        target = self.send("Target.createTarget", url="about:blank")["targetId"]
        self._session = self.send("Target.attachToTarget", targetId=target,
                                  flatten=True)["sessionId"]
        for domain in ("Page", "Network", "Runtime"):
            self.send(f"{domain}.enable", session=True)
        self.send("Emulation.setDeviceMetricsOverride", session=True, width=width,
                  height=height, deviceScaleFactor=1, mobile=False)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        try:
            self.send("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self._proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
        for fd in (self._to_browser, self._from_browser):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self._profile, ignore_errors=True)

    # -- the protocol -----------------------------------------------------------------------

    def _read(self, timeout):
        import select
        while b"\0" not in self._buffer:
            ready, _, _ = select.select([self._from_browser], [], [], timeout)
            if not ready:
                raise TimeoutError("no message from Chromium")
            chunk = os.read(self._from_browser, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the pipe")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def send(self, method, session=False, timeout=30, **params):
        """Send a command; returns its result (events met on the way are kept)."""
        self._next_id += 1
        msg = {"id": self._next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = self._session
        os.write(self._to_browser, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read(max(0.1, deadline - time.monotonic()))
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self._event(reply)

    def _event(self, msg):
        self.events.append(msg)
        if msg.get("method") == "Network.requestWillBeSent":
            self.requests.append(msg["params"]["request"]["url"])

    def pump(self, seconds):
        """Read events for ``seconds`` (the page goes on running meanwhile)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                self._event(self._read(max(0.05, end - time.monotonic())))
            except TimeoutError:
                return

    # -- what the tests use -----------------------------------------------------------------

    def open(self, url, settle=3.0):
        """Navigate to ``url`` and let the page run for ``settle`` seconds."""
        self.send("Page.navigate", session=True, url=url)
        self.pump(settle)

    def load(self, url, timeout=30.0):
        """Navigate to ``url`` and return once this navigation's load event has fired (the
        page's scripts, stylesheets and images are in; what its scripts do afterwards is
        the caller's to wait for)."""
        self.send("Page.setLifecycleEventsEnabled", session=True, enabled=True)
        start = len(self.events)
        loader = self.send("Page.navigate", session=True, url=url).get("loaderId")
        deadline = time.monotonic() + timeout

        def loaded():
            return any(e.get("method") == "Page.lifecycleEvent"
                       and e["params"].get("name") == "load"
                       and e["params"].get("loaderId") == loader for e in self.events[start:])
        while not loaded():
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"{url} did not load within {timeout} s")
            self._event(self._read(left))

    def evaluate(self, expression):
        res = self.send("Runtime.evaluate", session=True, expression=expression,
                        returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in res:
            raise RuntimeError(f"{expression[:60]}: {res['exceptionDetails']}")
        return res["result"].get("value")

    def wait_for(self, expression, timeout=30.0):
        """Evaluate ``expression`` every 0.1 s (the page running meanwhile) until it is
        truthy, and return its value; TimeoutError after ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        while not (value := self.evaluate(expression)):
            if time.monotonic() > deadline:
                raise TimeoutError(f"not within {timeout} s: {expression[:80]}")
            self.pump(0.1)
        return value

    def click(self, x, y):
        for kind in ("mouseMoved", "mousePressed", "mouseReleased"):
            self.send("Input.dispatchMouseEvent", session=True, type=kind, x=x, y=y,
                      button="left", clickCount=1)

    def screenshot(self):
        """The page as an RGB numpy array."""
        import io

        import numpy as np
        from PIL import Image
        data = self.send("Page.captureScreenshot", session=True, format="png")["data"]
        return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB"))
