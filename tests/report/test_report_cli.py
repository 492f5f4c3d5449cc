"""`pentsim report` on every runnable listing prints summary, table and timeline; JSON validates."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pentsim.cli import main
from pentsim.report.schema import validate

ROOT = Path(__file__).resolve().parents[2]
# Every runnable listing but passes.asm, whose texture tables only the render harness
# fills (its cycles are reported by tools/clocks_per_pixel.py), with the arguments it takes.
LISTINGS = {
    "asm/article/fast_ftol.asm": ["--arg", "0x40200000"],
    "asm/article/fast_ftol_call.asm": [],
    "asm/article/zbuf_part1.asm": [],
    "asm/article/zbuf_part2.asm": [],
    "asm/article/zbuf_part34.asm": [],
    "asm/article/zbuf_scanline.asm": [],
    "asm/kernels/c_ftol.asm": ["--arg", "0x40600000"],
    "asm/kernels/perspective_setup.asm": [],
    "asm/kernels/first/perspective_setup.asm": [],
    "asm/kernels/zbuf_part2_tuned.asm": [],
}


@pytest.mark.parametrize("path", sorted(LISTINGS))
def test_text_report_has_summary_table_and_timeline(path, capsys):
    assert main(["report", str(ROOT / path), "--timeline", *LISTINGS[path]]) == 0
    out = capsys.readouterr().out
    assert "== (whole run)" in out and "CPI" in out and "pairing" in out
    assert "instruction" in out and "pipe" in out  # the per-instruction table's header
    assert "U/V timeline:" in out and "(end)" in out


@pytest.mark.parametrize("path", sorted(LISTINGS))
@pytest.mark.parametrize("mode", [[], ["--warm"], ["--cpu", "p55c", "--model", "pairing"]])
def test_json_report_validates(path, mode, capsys):
    assert main(["report", str(ROOT / path), "--json", *mode, *LISTINGS[path]]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert validate(doc) == []
    assert doc["warm"] == ("--warm" in mode)


def test_missing_arguments_get_a_hint(capsys):
    assert main(["report", str(ROOT / "asm/article/fast_ftol.asm")]) == 2
    err = capsys.readouterr().err
    assert "fault: read of 4 byte(s) at 0x00f00000" in err and "--arg" in err
