"""Headless Chromium for the page tests, driven by Playwright.

The browser is Debian's `chromium` package (`apt-get install chromium`), never one that
Playwright downloads: it is launched by `executable_path`. Without it (or without the
`playwright` package) the tests skip and say why, unless PENTSIM_REQUIRE_BROWSER=1 (which
`.ci/run` sets): then a missing browser is a failure, so CI cannot pass by skipping them.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.browser.chromium import browser_context, chromium_path


def _missing(why: str):
    if os.environ.get("PENTSIM_REQUIRE_BROWSER") == "1":
        pytest.fail(f"{why}, and PENTSIM_REQUIRE_BROWSER=1 says the browser tests must run")
    pytest.skip(f"{why}: apt-get install chromium, pip install playwright (see README)")


@pytest.fixture(scope="session")
def browser():
    """A persistent Chromium context with a fresh profile; no network but file://."""
    path = chromium_path()
    if path is None:
        _missing("no chromium binary on PATH")
    try:
        import playwright  # noqa: F401
    except ImportError:
        _missing("the playwright package is not installed")
    with browser_context(path) as context:
        yield context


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
