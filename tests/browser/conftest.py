"""Headless Chromium for the page tests, driven by Playwright.

The browser is Debian's `chromium` package (`apt-get install chromium`), never one that
Playwright downloads: it is launched by `executable_path`. Without it (or without the
`playwright` package) the tests skip and say why, unless PENTSIM_REQUIRE_BROWSER=1 (which
`.ci/run` sets): then a missing browser is a failure, so CI cannot pass by skipping them.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


def _chromium() -> str | None:
    for name in (os.environ.get("PENTSIM_CHROMIUM"), "chromium", "chromium-browser"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def _missing(why: str):
    if os.environ.get("PENTSIM_REQUIRE_BROWSER") == "1":
        pytest.fail(f"{why}, and PENTSIM_REQUIRE_BROWSER=1 says the browser tests must run")
    pytest.skip(f"{why}: apt-get install chromium, pip install playwright (see README)")


@pytest.fixture(scope="session")
def browser(tmp_path_factory):
    """A persistent Chromium context with a fresh profile; no network but file://."""
    path = _chromium()
    if path is None:
        _missing("no chromium binary on PATH")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("the playwright package is not installed")
    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=path,
            headless=True, args=ARGS, viewport={"width": 1500, "height": 950})
        yield context
        context.close()


class Page:
    """A loaded report page with the console errors and the non-file requests it made."""

    def __init__(self, context, path: Path):
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page = context.new_page()
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error"
                     else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: None if r.url.startswith(("file:", "data:",
                                                                     "about:"))
                     else self.requests.append(r.url))
        self.page.goto(path.as_uri())
        self.page.wait_for_selector("#timeline-inner .box")

    def close(self) -> None:
        self.page.close()


@pytest.fixture
def open_page(browser):
    opened: list[Page] = []

    def open_(path: Path) -> Page:
        opened.append(Page(browser, path))
        return opened[-1]

    yield open_
    for p in opened:
        p.close()
