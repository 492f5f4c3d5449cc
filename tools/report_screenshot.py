"""Draw docs/report_zbuf_part2.png: the HTML cycle report of the Z-buffer section #2 listing.

    python3 -m tools.report_screenshot [--out docs/report_zbuf_part2.png]

Writes `pentsim report asm/article/zbuf_part2.asm --warm --html` to a temporary file,
opens it in headless Chromium (Debian's package, through Playwright), picks the second
execution of the zbuf_section2 loop, steps to its first MMX store and hovers that store's
stall, so the picture shows the table of one iteration, the reason and rule on hover, the
instruction waited for, and the registers of the step mode.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import pentsim
from tests.browser.chromium import browser_context, chromium_path

ROOT = Path(__file__).resolve().parents[1]
LISTING = ROOT / "asm/article/zbuf_part2.asm"
STORE = "movq qword ptr [edi], mm1"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs/report_zbuf_part2.png"))
    args = parser.parse_args()
    path = chromium_path()
    if path is None:
        raise SystemExit("no chromium on PATH: apt-get install chromium")
    os.chdir(ROOT)  # the page's title is the listing's path as given
    report = pentsim.load(LISTING.relative_to(ROOT)).report(warm=True)
    issues = report.timeline.issues
    region = next(n for n, s in enumerate(report.summaries) if s.name == "zbuf_section2")
    store = [i.step for i in issues if i.instr.text == STORE][1]  # the second iteration's
    with tempfile.TemporaryDirectory() as tmp, browser_context(path) as context:
        page_file = report.save(Path(tmp) / "zbuf_part2.html")
        page = context.new_page()
        page.goto(page_file.as_uri())
        page.evaluate("document.querySelector('details.region').open = false")
        page.select_option(f'select[data-region="{region}"]', "pick")
        page.fill(f'input[data-region="{region}"]', "2")
        page.dispatch_event(f'input[data-region="{region}"]', "change")
        page.evaluate("n => { for (let i = 0; i < n; i++) "
                      "document.getElementById('step-fwd').click(); }", store + 1)
        page.hover(f'#timeline-inner .stall[data-step="{store}"]')
        page.wait_for_timeout(100)
        page.screenshot(path=args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
