"""The HTML report's page and data: self-contained, says how the run was timed, names the
instruction each stall waited for, bounds its register record, and cites rules from data.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

import pentsim
from pentsim.cli import main
from pentsim.report.html import ASSETS, diff_page, page_data, pair_changes
from pentsim.timing import RULES, STALL_RULES, Options
from tests.timing import buffer_regs, build

ROOT = Path(__file__).resolve().parents[2]
ZBUF2 = ROOT / "asm/article/zbuf_part2.asm"


def _blob(page: str) -> dict:
    text = re.search(r'<script type="application/json" id="data">(.*?)</script>', page,
                     re.S).group(1)
    return json.loads(text)


def test_cli_writes_one_self_contained_page_that_says_how_it_was_timed(tmp_path, capsys):
    out = tmp_path / "out.html"
    assert main(["report", str(ZBUF2), "--warm", "--model", "pairing", "--no", "agi",
                 "--html", str(out)]) == 0
    assert str(out) in capsys.readouterr().out
    page = out.read_text()
    assert "<script src" not in page and "<link" not in page
    assert not re.search(r"(src|href)=[\"']?(https?:)?//", page)  # no network, no CDN
    run = _blob(page)["run"]
    assert (run["cpu"], run["model"], run["warm"], run["disabled"]) == \
        ("p55c", "pairing", True, ["agi"])


def test_cli_html_to_a_missing_directory_is_a_clear_error(tmp_path, capsys):
    assert main(["report", str(ZBUF2), "--html", str(tmp_path / "no" / "x.html")]) == 2
    assert "cannot write" in capsys.readouterr().err


@pytest.mark.parametrize("listing", ["zbuf_part2", "zbuf_scanline", "zbuf_part34"])
@pytest.mark.parametrize("warm", [False, True])
def test_the_waited_on_instruction_is_the_writer_the_model_names(listing, warm):
    # The model's detail says "stores MM1, which zbuf_section2.inc:53 (POR) writes" from its
    # own register bookkeeping; the page finds the writer by searching the trace backwards.
    # They must agree.
    report = pentsim.load(ROOT / f"asm/article/{listing}.asm").report(warm=warm, steps=False)
    data = page_data(report)
    checked = 0
    for issue in data["issues"]:
        for _code, _, detail, waited in issue[5]:
            named = re.search(r"which (?:line |[\w.]+:)(\d+) \(", data["strings"][detail])
            if named:
                assert waited >= 0, data["strings"][detail]
                assert data["instrs"][data["issues"][waited][0]][2] == int(named.group(1))
                checked += 1
    assert checked >= (15 if listing == "zbuf_part2" else 1)


def test_agi_and_mispredict_wait_on_the_writer_and_the_branch():
    program = build("add ebx, 4\nmov eax, [ebx]\ncmp eax, eax\nje l1\nnop\nl1: nop")
    report = program.report(regs=buffer_regs(program), args=(0, 0, 0, 0),
                            options=Options(disabled=frozenset({"cache.code", "cache.data"})))
    issues = page_data(report)["issues"]
    stalls = {s[0]: (k, s[3]) for k, issue in enumerate(issues) for s in issue[5]}
    assert stalls["AGI"] == (1, 0)  # MOV EAX,[EBX] waits for ADD EBX
    assert stalls["mispredict"][1] == 3  # the instruction after the JE waits for it


def test_the_register_record_is_bounded():
    report = pentsim.load(ROOT / "asm/article/zbuf_part2.asm").report(step_limit=50)
    states = page_data(report)["states"]
    assert len(states["changes"]) == 50 and states["executed"] == 145


def test_rule_words_come_from_the_data_not_the_page_code():
    code = (ASSETS / "report.js").read_text() + (ASSETS / "report.html").read_text()
    for name, rule in RULES.items():
        assert f'"{name}"' not in code and rule.summary not in code and rule.source not in code
    for reason in STALL_RULES:
        assert f'"{reason}"' not in code
    data = page_data(pentsim.load(ZBUF2).report(warm=True, steps=False))
    assert data["rules"]["store.early"] == {"summary": RULES["store.early"].summary,
                                            "source": RULES["store.early"].source}
    assert data["codes"]["store data not ready"]["rules"] == ["store.early"]


def test_diff_marks_pairs_gained_and_lost():
    program = pentsim.load(ZBUF2)
    a = program.report(warm=True, steps=False)
    b = program.report(warm=True, steps=False,
                       options=Options(disabled=frozenset({"pair.deps", "mmx.external"})))
    changes = pair_changes(a.timeline, b.timeline)
    pairs_a = a.summaries[0].paired // 2
    pairs_b = b.summaries[0].paired // 2
    assert pairs_b > pairs_a and changes["gained"]
    assert len(changes["gained"]) - len(changes["lost"]) == pairs_b - pairs_a
    assert all(b.timeline.issues[k].partner == k + 1 for k in changes["gained"])
    same = pair_changes(a.timeline, a.timeline)
    assert same == {"gained": [], "lost": []}
    blob = _blob(diff_page(a, b))
    assert blob["pairs"] == changes and blob["b"]["run"]["disabled"] == ["mmx.external",
                                                                          "pair.deps"]


def test_notebook_view_is_the_page_in_an_iframe():
    report = pentsim.load(ZBUF2).report(warm=True)
    view = report._repr_html_()
    assert view.startswith("<iframe srcdoc=") and "&lt;script" in view
    assert "== (whole run)" in str(report)


def test_source_text_cannot_end_the_data_script(tmp_path):
    listing = tmp_path / "t.asm"
    listing.write_text(".586\n.MODEL FLAT\n.CODE\nf PROC ; </script><!-- <b>\n    ret\n"
                       "f ENDP\nEND f\n")
    page = pentsim.load(listing).report().html()
    data = _blob(page)
    assert data["files"][0]["lines"][3] == "f PROC ; </script><!-- <b>"
