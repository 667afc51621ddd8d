"""Headless Chromium for the explorer's end-to-end tests: Debian's chromium with flags that keep it offline and software-rendered."""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def chromium_path() -> str | None:
    """The system Chromium (apt install chromium), or None."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


def wait_until(cond: Callable[[], object], timeout_s: float = 30.0, what: str = "condition") -> object:
    """Poll ``cond`` until it is truthy; raise AssertionError naming ``what`` on timeout."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = cond()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
