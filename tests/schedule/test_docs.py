"""docs/schedule.md shows real output: its report, scheduled text and diff are what the
commands print today (`tools/schedule_docs.py` regenerates them)."""

from __future__ import annotations

from tools.schedule_docs import DOC, outputs, update


def test_the_page_shows_what_the_commands_print():
    text = DOC.read_text()
    blocks = outputs()
    assert set(blocks) == {"report", "section", "diff"}
    assert update(text, blocks) == text, "run: python3 -m tools.schedule_docs"
    assert "wrote sched/zbuf_part2.asm" in blocks["report"]
