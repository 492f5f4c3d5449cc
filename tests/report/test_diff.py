"""`pentsim diff` and `report/diff.py`: a listing beside its scheduled version."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pentsim.cli import main
from pentsim.masm import assemble
from pentsim.masm.errors import PentsimError
from pentsim.report.diff import align, diff_listings
from pentsim.schedule.rewrite import write_tree
from pentsim.schedule.scheduler import Settings, schedule_listing
from pentsim.timing import Options
from pentsim.workload import Workload
from tests.schedule.test_scheduler import section2_by_hand

ROOT = Path(__file__).resolve().parents[2]
ZBUF = ROOT / "asm/article/zbuf_part2.asm"


@pytest.fixture(scope="module")
def scheduled(tmp_path_factory) -> Path:
    """zbuf_part2 with section #2 scheduled and renamed, written as a runnable copy."""
    s = schedule_listing(ZBUF, Workload(), Settings(warm=True, region="zbuf_section2",
                                                    rename=True))
    return write_tree(s.program, s.texts, tmp_path_factory.mktemp("sched"))


def test_alignment_follows_the_marks(scheduled):
    a, b = assemble(ZBUF), assemble(scheduled)
    matches = align(a, b)
    assert not [m for m in matches if m.a is None or m.b is None]
    assert {m.how for m in matches} >= {"moved", "renamed", "same line"}
    for m in matches:  # every instruction is matched with itself (same mnemonic, file)
        x, y = a.instructions[m.a], b.instructions[m.b]
        assert x.mnemonic == y.mnemonic and Path(x.loc.path).name == Path(y.loc.path).name


def test_diff_of_a_listing_and_its_schedule(scheduled):
    d = diff_listings(str(ZBUF), str(scheduled), Workload(), Options(), warm=True)
    whole, region = d.regions
    assert region.name == "zbuf_section2" and region.a.clocks == section2_by_hand()
    assert region.b.clocks < region.a.clocks and region.b.paired > region.a.paired
    assert region.a.instructions == region.b.instructions == 108
    assert region.gained and all(c.count_b == 4 and c.why.startswith(("in A", "A does"))
                                 for c in region.gained)
    gained = len(region.gained) - len(region.lost)
    assert 2 * gained * 4 == region.b.paired - region.a.paired  # 4 executions, 2 per pair
    stalls = dict((r, (x, y)) for r, x, y in region.stalls)
    assert stalls["store data not ready"][1] < stalls["store data not ready"][0]


def test_a_listing_against_itself_changes_nothing():
    d = diff_listings(str(ZBUF), str(ZBUF), Workload(), Options())
    for r in d.regions:
        assert r.a.clocks == r.b.clocks and not r.gained and not r.lost
    assert {m.how for m in d.matches} == {"same line"}


def test_text_and_json(scheduled, capsys):
    assert main(["diff", str(ZBUF), str(scheduled), "--warm"]) == 0
    out = capsys.readouterr().out
    assert "pairs gained" in out and "== zbuf_section2" in out
    assert f"zbuf_section2      {section2_by_hand()}" in out
    assert main(["diff", str(ZBUF), str(scheduled), "--warm", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["schema"] == "pentsim.diff/1"
    assert doc["regions"][1]["a"]["clocks"] == section2_by_hand()


def test_different_default_entries_are_a_clear_error(tmp_path, capsys):
    other = tmp_path / "other.asm"
    other.write_text(".586\n.MODEL FLAT\n.CODE\ng PROC\n    ret\ng ENDP\nEND\n")
    assert main(["diff", str(ZBUF), str(other)]) == 2
    err = capsys.readouterr().err
    assert "different entries" in err and "--entry" in err


def test_a_missing_entry_names_the_file(tmp_path):
    other = tmp_path / "other.asm"
    other.write_text(".586\n.MODEL FLAT\n.CODE\ng PROC\n    ret\ng ENDP\nEND\n")
    with pytest.raises(PentsimError, match="other.asm: unknown entry zbuf_part2"):
        diff_listings(str(ZBUF), str(other), Workload(entry="zbuf_part2"), Options())


def test_renamed_files_and_an_added_instruction(tmp_path):
    """B renames the fragment and adds two instructions to it: the files pair by their
    place, everything else matches, and the two are only in B."""
    article = ROOT / "asm/article"
    fragment = (article / "zbuf_section2.inc").read_text().replace(
        "PACKSSDW    MM4, MM2", "PACKSSDW    MM4, MM2\nNOP\nMOVQ MM7, MM4")
    (tmp_path / "other.inc").write_text(fragment)
    (tmp_path / "b.asm").write_text(ZBUF.read_text().replace("zbuf_section2.inc",
                                                              "other.inc"))
    d = diff_listings(str(ZBUF), str(tmp_path / "b.asm"), Workload(), Options(), warm=True)
    only = [m for m in d.matches if m.a is None or m.b is None]
    b = assemble(tmp_path / "b.asm")
    assert sorted(b.instructions[m.b].text for m in only) == ["movq mm7, mm4", "nop"]
    region = d.regions[1]
    assert region.b.instructions - region.a.instructions == 2 * 4


def test_html_writes_the_two_timelines_with_the_pairs_gained_and_lost(scheduled, tmp_path,
                                                                      capsys):
    """`--html`: one page holding both runs; its pair changes agree with the text diff's
    count of paired instructions (two per pair)."""
    import re

    out = tmp_path / "diff.html"
    assert main(["diff", str(ZBUF), str(scheduled), "--warm", "--html", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    page = out.read_text()
    blob = json.loads(re.search(r'<script type="application/json" id="data">(.*?)</script>',
                                page, re.S).group(1))
    whole = diff_listings(str(ZBUF), str(scheduled), Workload(), Options(), warm=True).regions[0]
    net = len(blob["pairs"]["gained"]) - len(blob["pairs"]["lost"])
    assert net > 0 and 2 * net == whole.b.paired - whole.a.paired
    assert "http://" not in page and "https://" not in page
