"""`schedule_listing` end to end: a hand-made block with a known better order, the
article's Z-buffer section #2, a reordering it must refuse, and the check that refuses a
wrong schedule."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

import pentsim.schedule.deps as deps
from pentsim.masm import assemble
from pentsim.report.data import summarize
from pentsim.schedule import rewrite
from pentsim.schedule.blocks import find_blocks
from pentsim.schedule.rewrite import BlockChange
from pentsim.schedule.scheduler import ScheduleRefused, Settings, schedule_listing
from pentsim.schedule.verify import verify
from pentsim.timing import Options
from pentsim.workload import Workload

ROOT = Path(__file__).resolve().parents[2]
ZBUF = ROOT / "asm/article/zbuf_part2.asm"


def section2_by_hand() -> int:
    """Section #2's warm clocks over its 4 groups as derived by hand from the timing rules
    in zbuf_part2.expect.toml (not by the model)."""
    expect = tomllib.loads(ZBUF.with_suffix(".expect.toml").read_text())
    run = next(r for r in expect["runs"] if r.get("warm"))
    return run["regions"]["zbuf_section2"]["clocks"]

WARM = Settings(warm=True)

PAIRS = """.586
.MODEL FLAT
.CODE
pairs PROC
; PMMX-BEGIN body
    mov  eax, 1         ; MOV r,imm: UV
    add  eax, 2         ; reads EAX: cannot pair with the MOV before it
    mov  ebx, 3
    add  ebx, 4         ; reads EBX
; PMMX-END
    ret
pairs ENDP
END
"""


def _write(tmp_path: Path, text: str, name: str = "t.asm") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def region_clocks(timeline, name: str) -> int:
    return summarize(timeline, name).clocks


def test_the_obvious_better_order_of_two_dependent_pairs(tmp_path):
    """Expected clocks by the pairing rules (timing reference §2.2, [A00 §10.1]), warm:
    MOV r,imm and ADD r,imm are UV (pair in either pipe) and two instructions pair unless
    the second reads or writes a register the first writes (rules 2 and 3).

    As written: MOV EAX,1 issues alone (ADD EAX,2 reads EAX), then ADD EAX,2 + MOV EBX,3
    pair, then ADD EBX,4 issues alone (RET never pairs): the region is issue slots 0, 1,
    2, and RET issues at clock 3, so the region takes 3 clocks and the run 5 (RET: 2).
    Better: MOV EAX,1 + MOV EBX,3, then ADD EAX,2 + ADD EBX,4: 2 clocks, the run 4."""
    s = schedule_listing(_write(tmp_path, PAIRS), Workload(), WARM)
    assert (region_clocks(s.before, "body"), region_clocks(s.after, "body")) == (3, 2)
    assert (s.before.end, s.after.end) == (5, 4)
    assert s.verdict.ok
    text = s.texts[str(tmp_path / "t.asm")]
    body = [line.split(";")[0].split() for line in text.splitlines()[5:9]]
    assert [b[0] + " " + b[1] for b in body][:2] in (["mov eax,", "mov ebx,"],
                                                    ["mov ebx,", "mov eax,"])
    assert "; moved from line" in text
    assert "reads EAX: cannot pair with the MOV before it" in text  # comments travel


def test_zbuf_section2_gets_faster_and_stays_correct(tmp_path):
    """Section #2 takes the clocks derived by hand in zbuf_part2.expect.toml as written
    (116 over 4 groups); the schedule must take fewer, pass its check, and be text that
    pentsim assembles back into the program that was timed."""
    s = schedule_listing(ZBUF, Workload(), Settings(warm=True, region="zbuf_section2"))
    before, after = region_clocks(s.before, "zbuf_section2"), region_clocks(s.after,
                                                                            "zbuf_section2")
    assert before == section2_by_hand() and after < before
    assert s.verdict.ok and s.verdict.compared >= 8
    assert [Path(p).name for p in s.texts] == ["zbuf_section2.inc"]  # only the fragment
    main = rewrite.write_tree(s.program, s.texts, tmp_path)
    program = assemble(main)
    assert [i.encoding for i in program.instructions] == \
        [i.encoding for i in s.scheduled.instructions]
    timeline, _ = Workload().time(program, Options(), warm=True)
    assert region_clocks(timeline, "zbuf_section2") == after


def test_renaming_frees_zbuf_section2_further():
    plain = schedule_listing(ZBUF, Workload(), Settings(warm=True, region="zbuf_section2"))
    renamed = schedule_listing(ZBUF, Workload(), Settings(warm=True, region="zbuf_section2",
                                                          rename=True))
    assert region_clocks(renamed.after, "zbuf_section2") < \
        region_clocks(plain.after, "zbuf_section2")
    assert renamed.verdict.ok
    names = {(r.old, r.new) for c in renamed.changes for r in c.renames}
    assert names and all(new in {f"mm{i}" for i in range(5, 8)} for _, new in names)
    text = next(iter(renamed.texts.values()))
    assert "; renamed MM" in text


ALIAS = """.586
.MODEL FLAT
.DATA
src   DD 5
dst   DD 0, 0, 0, 0
offs  DD 0
.CODE
alias PROC
    mov  ebx, OFFSET src
    mov  esi, OFFSET dst
    mov  edi, offs
    and  edi, 4
    add  edi, OFFSET dst    ; EDI = dst or dst+4: [EDI] is [ESI] when offs AND 4 = 0
; PMMX-BEGIN body
    mov  eax, [ebx]
    add  eax, 1
    mov  [esi], eax
    mov  ecx, {load}
    add  ecx, ecx
    mov  [esi+12], ecx
; PMMX-END
    ret
alias ENDP
END
"""


def _body_lines(text: str) -> list[str]:
    lines = text.splitlines()
    start = lines.index("; PMMX-BEGIN body") + 1
    return [line.split(";")[0].strip() for line in lines[start:start + 6]]


def test_a_load_that_may_alias_a_store_keeps_its_order(tmp_path):
    """[EDI] may be [ESI] (here it is, for some inputs): the load stays after the store,
    though moving it up would pair better, as the disjoint twin shows."""
    path = _write(tmp_path, ALIAS.format(load="[edi]"))
    s = schedule_listing(path, Workload(), WARM)
    text = s.texts.get(str(path), path.read_text())
    body = _body_lines(text)
    assert body.index("mov  ecx, [edi]") > body.index("mov  [esi], eax")
    twin = _write(tmp_path, ALIAS.format(load="[esi+8]"), "twin.asm")
    t = schedule_listing(twin, Workload(), WARM)
    body = _body_lines(t.texts[str(twin)])
    assert body.index("mov  ecx, [esi+8]") < body.index("mov  [esi], eax")
    assert region_clocks(t.after, "body") < region_clocks(t.before, "body")


def test_the_aliasing_reorder_would_really_be_wrong(tmp_path):
    """Swap the store and the load by hand: with offs = 0 ([EDI] = [ESI]) the result
    changes, and the check sees it."""
    path = _write(tmp_path, ALIAS.format(load="[edi]"))
    program = assemble(path)
    block = next(b for b in find_blocks(program) if b.regions == ("body",))
    swapped = BlockChange((block,), (0, 1, 3, 2, 4, 5), (),
                          tuple(program.instructions[block.start:block.end]), (0, 0))
    bad = rewrite.apply(program, [swapped])
    verdict = verify(program, bad, Workload(memory={"offs": bytes(4)}), trials=8)
    assert not verdict.ok and verdict.mismatches
    assert any("dst" in d for m in verdict.mismatches for d in m.differences)


def test_a_wrong_dependence_analysis_is_refused(tmp_path, monkeypatch):
    """A mutant that calls every pair of accesses disjoint lets the scheduler move the
    load above the store; the random-input check catches it and nothing is returned."""
    path = _write(tmp_path, ALIAS.format(load="[edi]"))
    monkeypatch.setattr(deps, "may_alias", lambda *a: False)
    with pytest.raises(ScheduleRefused) as caught:
        schedule_listing(path, Workload(), WARM)
    assert "different state" in caught.value.message
    assert caught.value.schedule is not None and caught.value.schedule.changes


def test_blocks_stop_at_region_markers_files_and_equates(tmp_path):
    inc = _write(tmp_path, "    mov ecx, 7\n    mov edx, 8\n", "part.inc")
    text = """.586
.MODEL FLAT
.DATA
x DD 0
.CODE
f PROC
    mov eax, 1
    add eax, 2
K = 3
    mov ebx, K
; PMMX-BEGIN r
    add ebx, 4
    mov x, ebx
; PMMX-END
INCLUDE part.inc
    ret
f ENDP
END
"""
    program = assemble(_write(tmp_path, text))
    assert inc.exists()
    runs = [[i.text for i in program.instructions[b.start:b.end]] for b in find_blocks(program)]
    assert runs == [["mov eax, 1", "add eax, 2"], ["mov ebx, 3"],
                    ["add ebx, 4", "mov dword ptr x, ebx"], ["mov ecx, 7", "mov edx, 8"],
                    ["ret"]]


def test_nothing_to_gain_leaves_the_listing_alone(tmp_path):
    path = _write(tmp_path, PAIRS.replace("    add  eax, 2", "    mov  ecx, 2")
                  .replace("    mov  ebx, 3\n", "").replace("add  ebx, 4", "mov  ebx, 4"))
    s = schedule_listing(path, Workload(), WARM)
    assert not s.changes and not s.texts and s.verdict is None
