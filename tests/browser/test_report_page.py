"""The HTML report in a real browser: it loads cleanly, draws every issue in its pipe,
explains a known stall on hover, and its step mode shows what `pentsim run` computes.

Expected values come from elsewhere than the page's script: box counts from the
pentsim.report/1 JSON (an instruction issues in V only as the second half of a pair, so V
boxes = paired / 2), the stall and its rule from the timing rules (an MMX store needs its
data a clock early: store.early), register values from `pentsim run --json`.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import pentsim
from pentsim.cli import main
from pentsim.timing import RULES

ROOT = Path(__file__).resolve().parents[2]
ZBUF2 = ROOT / "asm/article/zbuf_part2.asm"


def _page_file(tmp_path: Path, listing: Path, **options) -> tuple[Path, object]:
    report = pentsim.load(listing).report(**options)
    return report.save(tmp_path / f"{listing.stem}.html"), report


@pytest.mark.parametrize("listing, options", [
    ("zbuf_part2", []), ("zbuf_scanline", []), ("fast_ftol_call", ["--cpu", "p54c"]),
    ("zbuf_part34", ["--model", "count"])])
def test_page_loads_without_errors_or_network(open_page, tmp_path, listing, options):
    path = tmp_path / f"{listing}.html"
    assert main(["report", str(ROOT / f"asm/article/{listing}.asm"), "--warm", *options,
                 "--html", str(path)]) == 0
    page = open_page(path)
    for button in ("#step-fwd-clock", "#step-fwd", "#step-end", "#step-back-clock",
                   "#step-back", "#zoom-out", "#step-start"):
        page.page.click(button)
    page.page.hover("#regions tr[data-instr]")
    assert page.errors == [] and page.requests == []
    assert path.stat().st_size < 1_000_000


def _boxes(page) -> dict[str, set[int]]:
    """Every box the timeline draws, by pipe, scrolling it from end to end."""
    seen: dict[str, set[int]] = {"u": set(), "v": set()}
    width = page.evaluate("document.getElementById('timeline-inner').scrollWidth")
    step = page.evaluate("document.getElementById('timeline').clientWidth") // 2
    for left in range(0, width + step, step):
        page.evaluate(f"document.getElementById('timeline').scrollLeft = {left}")
        page.wait_for_timeout(30)
        for pipe in seen:
            seen[pipe] |= set(map(int, page.eval_on_selector_all(
                f"#timeline-inner .box.{pipe}", "els => els.map(e => e.dataset.step)")))
    return seen


def test_every_issue_is_one_box_in_its_pipe_and_only_visible_ones_are_drawn(open_page,
                                                                           tmp_path, capsys):
    assert main(["report", str(ZBUF2), "--warm", "--json"]) == 0
    whole = json.loads(capsys.readouterr().out)["regions"][0]
    v_expected = whole["paired"] // 2
    u_expected = whole["instructions"] - v_expected
    path, _ = _page_file(tmp_path, ZBUF2, warm=True)
    page = open_page(path).page
    drawn = page.eval_on_selector_all("#timeline-inner .box", "els => els.length")
    assert drawn < whole["instructions"]  # only the clocks on screen are drawn
    seen = _boxes(page)
    assert (len(seen["u"]), len(seen["v"])) == (u_expected, v_expected)
    assert not seen["u"] & seen["v"]


def test_hovering_a_store_stall_names_its_rule_and_what_it_waited_for(open_page, tmp_path):
    path, report = _page_file(tmp_path, ZBUF2, warm=True)
    issues = report.timeline.issues
    # the first MMX store of the loop: MOVQ [EDI], MM1 right after POR MM1, MM3
    store = next(i for i in issues if i.instr.text == "movq qword ptr [edi], mm1")
    writer = max(i.step for i in issues[:store.step] if i.instr.text == "por mm1, mm3")
    page = open_page(path).page
    page.evaluate("document.getElementById('timeline').scrollLeft = 0")
    page.hover(f'#timeline-inner .stall[data-step="{store.step}"]')
    tip = page.inner_text("#tip")
    assert "store data not ready" in tip and "store.early" in tip
    assert RULES["store.early"].source in tip
    assert "por mm1, mm3" in tip
    assert page.get_attribute(f'#timeline-inner .box[data-step="{writer}"]',
                              "class").split().count("dep") == 1


def test_stepping_shows_the_registers_that_run_reports(open_page, tmp_path, capsys):
    assert main(["run", str(ZBUF2), "--json"]) == 0
    final = json.loads(capsys.readouterr().out)["regs"]
    path, report = _page_file(tmp_path, ZBUF2)  # a first call, as `pentsim run` makes
    page = open_page(path).page

    def shown(reg: str) -> str:
        return page.get_attribute(f'#registers [data-reg="{reg}"] .v', "data-value") or \
            page.inner_text(f'#registers [data-reg="{reg}"] .v')

    # MM0's last writer is the loop's last PADDD MM0: stepping onto it shows the final MM0
    last = max(i.step for i in report.timeline.issues
               if i.instr.text.startswith(("movq mm0,", "paddd mm0,")))
    assert report.timeline.issues[last].instr.text.startswith("paddd mm0,")
    page.evaluate("n => { for (let i = 0; i < n; i++) "
                  "document.getElementById('step-fwd').click(); }", last)
    before = shown("mm0")
    page.click("#step-fwd")
    assert int(shown("mm0"), 16) == int(final["mm0"], 16) != int(before, 16)
    assert "changed" in page.get_attribute('#registers [data-reg="mm0"] .v', "class")
    page.click("#step-end")
    for n in range(8):
        assert int(shown(f"mm{n}"), 16) == int(final[f"mm{n}"], 16), f"mm{n}"
    for reg in ("eax", "ebx", "ecx", "edx", "esi", "edi", "esp"):
        assert int(shown(reg), 16) == int(final[reg], 16), reg
    page.select_option("#mm-lanes", "b")
    lanes = page.inner_text('#registers [data-reg="mm0"] .v').split()
    assert len(lanes) == 8 and "".join(lanes) == final["mm0"][2:]


def test_diff_page_marks_the_pairs_gained_and_lost(open_page, tmp_path):
    from pentsim.report.html import diff_page, pair_changes
    from pentsim.timing import Options

    program = pentsim.load(ZBUF2)
    a = program.report(warm=True, steps=False)
    b = program.report(warm=True, steps=False,
                       options=Options(disabled=frozenset({"mmx.external"})))
    path = tmp_path / "diff.html"
    path.write_text(diff_page(a, b))
    page = open_page(path)
    gained = set(pair_changes(a.timeline, b.timeline)["gained"])
    seen = set(map(int, page.page.eval_on_selector_all(
        '#timeline-inner .box.gained[data-track="1"]', "els => els.map(e => e.dataset.step)")))
    assert seen and seen <= gained
    assert page.errors == [] and page.requests == []


def test_the_notebook_view_runs_inside_its_iframe(browser, tmp_path):
    report = pentsim.load(ZBUF2).report(warm=True)
    path = tmp_path / "cell.html"
    path.write_text(f"<!DOCTYPE html><html><body>{report._repr_html_()}</body></html>")
    page = browser.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(path.as_uri())
    frame = page.frame_locator("iframe")
    frame.locator("#timeline-inner .box").first.wait_for()
    frame.locator("#step-fwd").click()
    assert frame.locator("#position").inner_text().startswith("step 1/145")
    assert errors == []
    page.close()
