"""Find Debian's chromium and open it headless through Playwright, with a fresh profile.

Used by the browser tests and by tools/report_screenshot.py. The browser is never one that
Playwright downloads (`playwright install` is not used): it is launched by
`executable_path`, with the network features that would reach out switched off.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
VIEWPORT = {"width": 1500, "height": 950}


def chromium_path() -> str | None:
    """$PENTSIM_CHROMIUM, else chromium (Debian) or chromium-browser on PATH."""
    for name in (os.environ.get("PENTSIM_CHROMIUM"), "chromium", "chromium-browser"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


@contextmanager
def browser_context(path: str, viewport: dict = VIEWPORT) -> Iterator:
    """A persistent Playwright context on a new, empty --user-data-dir."""
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory(prefix="pentsim-chromium-") as profile, \
            sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=path, headless=True, args=ARGS, viewport=viewport)
        try:
            yield context
        finally:
            context.close()
