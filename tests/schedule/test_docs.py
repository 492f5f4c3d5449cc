"""docs/schedule.md shows real output: its report, scheduled text and diff are what the
commands print today (paths aside)."""

from __future__ import annotations

import os
from pathlib import Path

from pentsim.cli import main

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs/schedule.md").read_text()


def _shown(out: str, skip: tuple[str, ...] = ()) -> list[str]:
    return [line for line in out.splitlines()
            if line.strip() and not line.startswith(skip)]


def test_the_page_shows_what_the_commands_print(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    out_dir = os.path.relpath(tmp_path / "sched", ROOT) + "/"
    assert main(["schedule", "asm/article/zbuf_part2.asm", "--region", "zbuf_section2",
                 "--warm", "--rename", "--out", out_dir]) == 0
    report = capsys.readouterr().out
    for line in _shown(report, skip=("wrote",)):
        assert line in DOC, line
    section = (tmp_path / "sched/zbuf_section2.inc").read_text().splitlines()[34:82]
    for line in section:
        if line.strip():
            assert line in DOC, line
    assert main(["diff", "asm/article/zbuf_part2.asm", out_dir + "zbuf_part2.asm",
                 "--warm"]) == 0
    for line in _shown(capsys.readouterr().out, skip=("A:", "B:")):
        assert line in DOC, line
