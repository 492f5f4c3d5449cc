"""`pentsim schedule` on the command line: the report, where the text goes, fragments,
refusals and mistakes."""

from __future__ import annotations

import shutil
from pathlib import Path

import pentsim.schedule.deps as deps
from pentsim.cli import main
from pentsim.masm import assemble
from tests.schedule.test_scheduler import ALIAS, PAIRS

ROOT = Path(__file__).resolve().parents[2]
ARTICLE = ROOT / "asm/article"


def test_report_shows_before_and_after_per_region(capsys, tmp_path):
    path = tmp_path / "pairs.asm"
    path.write_text(PAIRS)
    assert main(["schedule", str(path), "--warm"]) == 0
    out = capsys.readouterr().out
    assert "before" in out and "after" in out and "body" in out
    assert "block pairs.asm:6-9 (body): 4 instructions, 2 moved" in out
    assert "check: 32 random inputs end in the same state" in out
    assert "nothing written" in out and path.read_text() == PAIRS


def test_out_file_writes_the_scheduled_listing(tmp_path, capsys):
    path = tmp_path / "pairs.asm"
    path.write_text(PAIRS)
    out = tmp_path / "new.asm"
    assert main(["schedule", str(path), "--warm", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    assert "; moved from line" in out.read_text()
    assert len(assemble(out).instructions) == len(assemble(path).instructions)


def test_a_fragment_schedules_its_own_lines_and_out_writes_the_fragment(tmp_path, capsys):
    """FILE.inc: the listing beside it that INCLUDEs it runs; --out writes the fragment,
    which then works in place of the original beside that listing."""
    folder = tmp_path / "article"
    shutil.copytree(ARTICLE, folder)
    fragment = folder / "zbuf_section2.inc"
    new = tmp_path / "section2.inc"
    assert main(["schedule", str(fragment), "--warm", "--rename", "--out", str(new)]) == 0
    out = capsys.readouterr().out
    assert "zbuf_section2.inc" in out and "(scheduled zbuf_section2.inc)" in out
    assert "; moved from line" in new.read_text()
    shutil.copy(new, fragment)
    assert main(["report", str(folder / "zbuf_part2.asm"), "--warm"]) == 0
    report = capsys.readouterr().out
    assert "zbuf_section2 (4 executions," in report


def test_out_directory_writes_a_runnable_copy(tmp_path, capsys):
    target = tmp_path / "out"
    assert main(["schedule", str(ARTICLE / "zbuf_part2.asm"), "--warm", "--out",
                 str(target) + "/"]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in target.iterdir()) == ["zbuf_part2.asm", "zbuf_section2.inc"]
    assert main(["report", str(target / "zbuf_part2.asm")]) == 0


def test_out_file_with_two_changed_files_asks_for_a_directory(tmp_path, capsys):
    code = main(["schedule", str(ARTICLE / "zbuf_part2.asm"), "--warm", "--out",
                 str(tmp_path / "one.asm")])
    assert code == 2
    err = capsys.readouterr().err
    assert "changes 2 files" in err and "directory" in err


def test_a_refused_schedule_exits_1_and_writes_nothing(tmp_path, capsys, monkeypatch):
    path = tmp_path / "alias.asm"
    path.write_text(ALIAS.format(load="[edi]"))
    out = tmp_path / "new.asm"
    monkeypatch.setattr(deps, "may_alias", lambda *a: False)
    assert main(["schedule", str(path), "--warm", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "not written" in captured.err and "different state" in captured.err
    assert not out.exists()


def test_a_fragment_nobody_includes_is_a_clear_error(tmp_path, capsys):
    lonely = tmp_path / "lonely.inc"
    lonely.write_text("    nop\n")
    assert main(["schedule", str(lonely)]) == 2
    assert "no .asm file beside it INCLUDEs it" in capsys.readouterr().err


def test_an_unknown_region_is_a_clear_error(capsys):
    assert main(["schedule", str(ARTICLE / "zbuf_part2.asm"), "--region", "zbuf_sectoin2"]) == 2
    err = capsys.readouterr().err
    assert "no region named zbuf_sectoin2" in err and "did you mean zbuf_section2" in err
