"""The reasons a report gives read as a teacher would say them: both instructions named,
`file:line` once INCLUDEd files are involved, the summary's codes on every row, and data
addresses by symbol."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest

import pentsim
from pentsim.masm import assemble_text
from pentsim.report.data import summaries, summarize
from pentsim.report.text import table_text
from pentsim.timing import Options, time_call
from pentsim.timing.timeline import STALL_RULES

ROOT = Path(__file__).resolve().parents[2]
ARTICLE = sorted((ROOT / "asm" / "article").glob("*.asm"))
# Stall codes whose cause is another instruction, which the detail must then name.
NAMES_ITS_CAUSE = {"latency", "store data not ready", "AGI", "mispredict", "bank conflict"}


def _timed(path: Path, warm: bool):
    program = pentsim.load(path)
    args = [0x40200000] if path.stem == "fast_ftol" else []
    return program, time_call(program, warm=warm, args=args)[0]


def _one_file(body: str, **kw):
    text = (".586\n.MMX\n.MODEL FLAT\n.DATA\nx0 DD 8 DUP(0)\nq DQ 0\n.CODE\nf PROC\n" + body +
            "\n    ret\nf ENDP\nEND\n")
    program = assemble_text(text, "t.asm")
    return summarize(time_call(program, **kw)[0])


def _row(summary, text: str):
    return next(r for r in summary.rows if r.instr.text.startswith(text))


def test_a_dependency_is_told_on_the_writers_row_with_the_readers_line():
    s = _one_file("    mov eax, 1\n    add eax, eax", warm=True)
    assert _row(s, "mov eax").reasons == {
        "alone: RAW EAX: the next instruction (line 10) reads EAX, which this one writes": 1}


@pytest.mark.parametrize("path", ARTICLE, ids=lambda p: p.name)
@pytest.mark.parametrize("warm", [False, True])
def test_every_reason_names_the_other_instruction(path, warm):
    program, timeline = _timed(path, warm)
    many = len(set(program.files)) > 1
    place = r"[\w.]+\.(?:asm|inc):\d+" if many else r"line \d+"
    seen = 0
    for s in summaries(timeline):
        for row in s.rows:
            for reason in row.reasons:
                seen += 1
                if reason.startswith("alone: "):
                    assert re.search(rf"next instruction \({place}", reason), reason
                else:
                    code = re.match(r"waited \d+: ([^:]+): ", reason).group(1)
                    assert code in STALL_RULES, reason
                    if code in NAMES_ITS_CAUSE:
                        assert re.search(place, reason), reason
                if not many:
                    assert not re.search(r"\.(?:asm|inc):\d+", reason), reason
    assert seen


@pytest.mark.parametrize("path", ARTICLE, ids=lambda p: p.name)
def test_rows_and_summary_speak_of_the_same_stalls(path):
    _, timeline = _timed(path, warm=False)
    whole = summaries(timeline)[0]
    per_code: Counter = Counter()
    for row in whole.rows:
        for reason, n in row.reasons.items():
            m = re.match(r"waited (\d+): ([^:]+): ", reason)
            if m:
                per_code[m.group(2)] += int(m.group(1)) * n
    # each row counts its last executions' stall clocks under the summary's own codes
    assert set(per_code) == set(whole.stalls)


def test_included_code_is_placed_by_file_and_line():
    program, timeline = _timed(ROOT / "asm/article/zbuf_part2.asm", warm=True)
    region = next(s for s in summaries(timeline) if s.name == "zbuf_section2")
    store = _row(region, "movq qword ptr [edi], mm1")
    assert ("waited 1: store data not ready: stores MM1, which zbuf_section2.inc:53 (POR) "
            "writes; a store needs its data a clock early") in store.reasons
    table = table_text(summaries(timeline)[0])
    # the partner column too: push esi (zbuf_section2.inc:35) pairs with line 36 of that file
    push = next(line for line in table.splitlines() if "push esi" in line)
    assert "zbuf_section2.inc:36" in push


def test_a_cache_miss_names_the_symbol_and_offset():
    s = _one_file("    mov eax, dword ptr x0+16")
    miss = [r for r in _row(s, "mov eax").reasons if "D-cache miss" in r]
    assert len(miss) == 1 and re.search(r"read at x0\+0x10 \(0x[0-9a-f]{8}\) missed", miss[0])


def test_a_misaligned_access_names_the_symbol_and_offset():
    s = _one_file("    mov eax, dword ptr x0+2", warm=True)
    (reason,) = [r for r in _row(s, "mov eax").reasons if r.startswith("waited")]
    assert re.fullmatch(r"waited 3: misaligned: 4-byte access at x0\+0x2 \(0x[0-9a-f]{8}\) is "
                        r"misaligned", reason), reason


def test_an_agi_names_the_register_and_its_writer():
    s = _one_file("    mov esi, OFFSET x0\n    mov eax, [esi]", warm=True,
                  options=Options(disabled=frozenset({"cache.data"})))
    assert "waited 1: AGI: ESI forms this one's address, which line 9 (MOV) wrote in the " \
           "clock before" in _row(s, "mov eax").reasons
