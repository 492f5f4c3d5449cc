"""The cycle reports: reason codes, the pentsim.report/1 JSON, warm vs cold, regions, and the
summary arithmetic (pairing %, CPI, clocks issuing 2/1/0).

The reports are what a user reads and what regression checks compare, so their numbers are
checked against hand counts on small listings: a region's clocks run from the issue of its
first instruction to the issue of the first instruction after it (issue 4, "Deliver" 4);
pairing % is paired instructions / instructions; clocks = slots issuing 2 + 1 + 0.
"""

from __future__ import annotations

import copy
import json

import pytest

from pentsim.cli import main
from pentsim.report.data import WHOLE_RUN, summaries, summarize
from pentsim.report.schema import SCHEMA, report_json, validate
from pentsim.report.text import summary_text, table_text, timeline_text
from tests.timing import CACHES, body_line, buffer_regs, build, listing, run

# ---------------------------------------------------------------------------------------
# reason codes
# ---------------------------------------------------------------------------------------

REASONS_BODY = """    add ebx, 4
    mov eax, [ebx]
    movq mm0, [esi]
    add esi, 8
    neg ecx
    psllw mm1, 2
    punpcklbw mm2, mm3
    paddb mm4, mm5
    movq [edi], mm4"""


def _row(summary, text: str):
    return next(r for r in summary.rows if r.instr.text.startswith(text))


def test_rows_carry_a_reason_for_every_stall_and_every_failure_to_pair():
    # ADD EBX / MOV EAX,[EBX]: RAW EBX (alone) and AGI EBX (waited 1). MOVQ MM0,[ESI] /
    # ADD ESI: U-only. NEG (NP) puts PSLLW in U; PSLLW / PUNPCKLBW: shifter. PUNPCKLBW /
    # PADDB MM4 pair; MOVQ [EDI],MM4 right after it waits 1 for its data.
    s = summarize(run(REASONS_BODY).timeline)
    assert _row(s, "add ebx").reasons == {
        f"alone: RAW EBX: the next instruction (line {body_line(1)}) reads EBX, which this one "
        "writes": 1}
    assert _row(s, "mov eax").reasons[
        f"waited 1: AGI: EBX forms this one's address, which line {body_line(0)} (ADD) wrote "
        "in the clock before"] == 1
    assert any("U-only" in k for k in _row(s, "movq mm0").reasons)
    assert any("shifter" in k for k in _row(s, "psllw").reasons)
    store = _row(s, "movq qword ptr [edi]")
    assert (f"waited 1: store data not ready: stores MM4, which line {body_line(7)} (PADDB) "
            "writes; a store needs its data a clock early") in store.reasons
    assert store.stall_clocks == 1
    assert s.stalls == {"AGI": 1, "store data not ready": 1}
    # The text table shows the same reasons.
    table = table_text(s)
    assert "AGI: EBX forms" in table and "shifter" in table and "stores MM4" in table


def test_cold_run_reasons_for_misses_and_mispredicts():
    # Cold, every rule on: the first instruction waits for its code line ("I-cache miss"),
    # the read of [ESI] misses ("D-cache miss"), the taken JE has no BTB entry
    # ("mispredict").
    r = run("    mov eax, [esi]\n    cmp eax, eax\n    je l1\n    nop\nl1: nop", disabled=())
    s = summarize(r.timeline)
    assert {"I-cache miss", "D-cache miss", "mispredict"} <= set(s.stalls)
    assert any("mispredict: JE at line" in k for k in _row(s, "nop").reasons)
    # the missed read is named by symbol, as a fault names it
    buf = r.program.symbols["buf"].value
    assert f"waited 20: D-cache miss: read at buf ({buf:#010x}) missed the data cache" in \
        _row(s, "mov eax").reasons


# ---------------------------------------------------------------------------------------
# JSON
# ---------------------------------------------------------------------------------------

def _doc(body: str = REASONS_BODY, warm: bool = False) -> dict:
    r = run(body, warm=warm)
    return json.loads(json.dumps(report_json(r.timeline, warm)))


def test_json_validates_and_has_the_documented_fields():
    doc = _doc()
    assert validate(doc) == []
    assert doc["schema"] == SCHEMA == "pentsim.report/1"
    assert (doc["cpu"], doc["model"], doc["warm"]) == ("p55c", "full", False)
    whole = doc["regions"][0]
    assert whole["name"] == WHOLE_RUN
    # 9 instructions + RET, each executed once: one row each.
    assert whole["instructions"] == 10 and len(whole["rows"]) == 10
    row = whole["rows"][0]
    assert (row["line"], row["text"], row["pipe"], row["executions"]) == \
        (body_line(0), "add ebx, 4", "U", 1)


def test_json_partner_is_the_partner_line():
    # PUNPCKLBW (U) / PADDB MM4 (V) pair: each row's partner is the other's line; an
    # unpaired row has partner null.
    doc = _doc()
    rows = {r["text"].split(",")[0]: r for r in doc["regions"][0]["rows"]}
    assert rows["paddb mm4"]["pipe"] == "V"
    assert rows["paddb mm4"]["partner"] == body_line(6)
    assert rows["punpcklbw mm2"]["partner"] == body_line(7)
    assert rows["add ebx"]["partner"] is None


BROKEN = {
    "top-level field missing": lambda d: d.pop("cpu"),
    "wrong schema": lambda d: d.update(schema="pentsim.report/0"),
    "warm not a bool": lambda d: d.update(warm="no"),
    "region field missing": lambda d: d["regions"][0].pop("clocks"),
    "int field as a string": lambda d: d["regions"][0].update(instructions="10"),
    "bool where an int belongs": lambda d: d["regions"][0].update(executions=True),
    "unknown field": lambda d: d["regions"][0].update(extra=1),
    "row pipe not U or V": lambda d: d["regions"][0]["rows"][0].update(pipe="W"),
    "row field missing": lambda d: d["regions"][0]["rows"][0].pop("issue"),
    "partner not int or null": lambda d: d["regions"][0]["rows"][0].update(partner="12"),
}


@pytest.mark.parametrize("how", list(BROKEN))
def test_validate_rejects_broken_documents(how: str):
    doc = copy.deepcopy(_doc())
    BROKEN[how](doc)
    assert validate(doc) != []


NOT_OBJECTS = {
    "document not an object": lambda d: [],
    "region not an object": lambda d: d["regions"].append([]) or d,
    "row not an object": lambda d: d["regions"][0]["rows"].append("row") or d,
}


@pytest.mark.parametrize("how", list(NOT_OBJECTS))
def test_validate_reports_non_objects(how: str):
    doc = NOT_OBJECTS[how](copy.deepcopy(_doc()))
    assert validate(doc) != []


def test_cli_json_validates_and_says_warm(tmp_path, capsys):
    path = tmp_path / "t.asm"
    path.write_text(listing(REASONS_BODY))
    sets = [a for reg, value in buffer_regs(build(REASONS_BODY)).items()
            for a in ("--set", f"{reg}={value}")]
    assert main(["report", str(path), "--json", "--warm", *sets]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert validate(doc) == [] and doc["warm"] is True
    assert main(["report", str(path), "--json", "--no", "agi", *sets]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["warm"] is False and "AGI" not in doc["regions"][0]["stalls"]


# ---------------------------------------------------------------------------------------
# warm vs cold
# ---------------------------------------------------------------------------------------

WARM_BODY = """    mov eax, [esi]
    mov ebx, [esi+64]
    cmp eax, eax
    je l1
    nop
l1: call s
    mov [edi], eax"""


def test_second_call_has_none_of_the_first_calls_misses():
    # Cold: code lines, data lines, the taken JE and the CALL all miss. On the second call
    # (`warm`) the same lines are cached and the branches are in the BTB: none of those
    # stall reasons remain. (The store's line is never allocated: no write-allocate, so it
    # goes to a write buffer both times, which does not stall a single store.)
    kinds = {"I-cache miss", "D-cache miss", "mispredict"}
    cold = run(WARM_BODY, tail="s: ret", disabled=())
    warm = run(WARM_BODY, tail="s: ret", disabled=(), warm=True)
    assert kinds <= set(cold.timeline.stall_totals())
    assert not kinds & set(warm.timeline.stall_totals())
    assert warm.end < cold.end


# ---------------------------------------------------------------------------------------
# regions
# ---------------------------------------------------------------------------------------

def _region(body: str, name: str, **kw):
    r = run(body, **kw)
    return next(s for s in summaries(r.timeline) if s.name == name), r


def test_region_clocks_run_from_its_first_issue_to_the_next_instruction():
    # NEG ECX 0 | NEG EDX 1, MUL 2-10 | NEG ESI 11: the region is 11 - 1 = 10 clocks, two
    # instructions, none paired.
    body = ("    neg ecx\n; PMMX-BEGIN r\n    neg edx\n    mul ebx\n; PMMX-END\n"
            "    neg esi")
    s, r = _region(body, "r")
    assert (s.executions, s.instructions, s.clocks, s.paired) == (1, 2, 10, 0)
    assert r.gap(1, 3) == 10


def test_region_includes_the_waits_of_the_next_instruction():
    # NEG 0 | ADD EBX,4 1 | MOV EAX,[EBX] 3 (AGI): the MOV waits for the region's EBX, so the
    # AGI clock is inside the region: 2 clocks, AGI 1.
    s, _ = _region("    neg ecx\n; PMMX-BEGIN r\n    add ebx, 4\n; PMMX-END\n"
                   "    mov eax, [ebx]", "r")
    assert s.clocks == 2 and s.stalls == {"AGI": 1}


def test_region_includes_the_stalls_that_delay_its_first_instruction():
    # ADD EBX,4 0 | MOV EAX,[EBX] 2 (AGI) | NEG 3: the region that starts with the stalled MOV
    # starts where the MOV began to wait (1): 2 clocks, AGI 1 (README, JSON section).
    s, _ = _region("    add ebx, 4\n; PMMX-BEGIN r\n    mov eax, [ebx]\n; PMMX-END\n"
                   "    neg ecx", "r")
    assert s.clocks == 2 and s.stalls == {"AGI": 1}


def test_one_pair_region_with_a_bank_conflict_counts_the_conflict():
    # Issue 9 defect 2: NEG 0 | MOV EAX,[ESI] + MOV EBX,[ESI+32] paired at 2 (same bank, +1,
    # §2.5 item 3) | NEG 3. The region is the pair: 2 clocks (not 1), CPI 1.0.
    s, r = _region("    neg ecx\n; PMMX-BEGIN r\n    mov eax, [esi]\n    mov ebx, [esi+32]\n"
                   "; PMMX-END\n    neg edx", "r")
    assert r[1].partner == 2 and r[1].clock == 2
    assert (s.clocks, s.cpi, s.stalls) == (2, 1.0, {"bank conflict": 1})


def test_region_excludes_the_next_instructions_own_stalls():
    # NEG 0 | NEG EDX 1 | MOV EAX,[ESI+1] 5 (misaligned, 3): the misalignment is the MOV's
    # own cost, not the region's: the region is 1 clock with no stalls.
    s, r = _region("    neg ecx\n; PMMX-BEGIN r\n    neg edx\n; PMMX-END\n"
                   "    mov eax, [esi+1]", "r")
    assert r[2].stalls[0].reason == "misaligned"
    assert s.clocks == 1 and not s.stalls


def test_region_executions_in_a_loop():
    # MOV ECX,3 0; per iteration NEG EDX t, NEG ESI t+1, DEC/JNZ pair t+2 (predicted: branch
    # prediction is off): the region (two NEGs) runs 3 times, 2 clocks each.
    body = ("    mov ecx, 3\ntop:\n; PMMX-BEGIN loop\n    neg edx\n    neg esi\n; PMMX-END\n"
            "    dec ecx\n    jnz top")
    s, r = _region(body, "loop")
    assert (s.executions, s.instructions, s.clocks) == (3, 6, 6)
    text = summary_text(s)
    assert "3 executions, 2.0 clocks each" in text
    whole = summarize(r.timeline)
    dec = _row(whole, "dec ecx")
    assert (dec.executions, dec.u, dec.v, dec.paired) == (3, 3, 0, 3)
    assert _row(whole, "jne top").v == 3


# ---------------------------------------------------------------------------------------
# summary arithmetic
# ---------------------------------------------------------------------------------------

def test_pairing_percent_is_paired_instructions_over_instructions():
    # MOV/MOV pair, NEG alone, MOV/MOV pair, NEG alone, RET alone: 4 of 7 paired.
    r = run("    mov eax, 1\n    mov ebx, 2\n    neg ecx\n    mov edx, 3\n    mov esi, 4\n"
            "    neg edi")
    s = summarize(r.timeline)
    assert (s.instructions, s.paired) == (7, 4)
    assert s.pairing_pct == pytest.approx(100 * 4 / 7)
    doc = report_json(r.timeline, False)
    assert doc["regions"][0]["pairing_pct"] == round(100 * 4 / 7, 3)


def test_clocks_are_slots_issuing_two_one_and_none():
    # MOV/MOV pair 0 (issuing 2); MUL ECX 1-9 (1, then 8 empty); ADD EBX 10 (1); AGI 11
    # (empty); MOV EAX,[EBX] 12 (1); RET 13-14 (1, then 1 empty): end 15 = 1 + 4 + 10.
    r = run("    mov eax, 1\n    mov ecx, 2\n    mul ecx\n    add ebx, 4\n    mov eax, [ebx]")
    s = summarize(r.timeline)
    assert s.clocks == r.end == 15
    assert (s.slots_2, s.slots_1, s.slots_0) == (1, 4, 10)
    assert s.clocks == s.slots_2 + s.slots_1 + s.slots_0
    assert s.cpi == pytest.approx(15 / 6) and s.ipc == pytest.approx(6 / 15)
    assert "clocks issuing 2: 1   1: 4   0: 10" in summary_text(s)


def test_timeline_text_shows_both_lanes_and_the_stalls():
    r = run("    mov eax, 1\n    mov ecx, 2\n    add ebx, 4\n    mov eax, [ebx]")
    text = timeline_text(r.timeline)
    lines = text.splitlines()
    pair = next(line for line in lines if "mov eax, 1" in line)
    assert "mov ecx, 2" in pair  # V lane on the same line
    assert any("AGI: EBX forms this one's address, which line" in line and "(1)" in line
               for line in lines)
    assert lines[-1].split() == [str(r.end), "(end)"]


def test_mispredict_reason_in_a_cold_report():
    # Row reason for a mispredicted branch names it: "waited 5: mispredict: JE at line N …".
    r = run("    cmp eax, eax\n    je l1\n    nop\nl1: nop", disabled=CACHES)
    s = summarize(r.timeline)
    assert f"waited 5: mispredict: JE at line {body_line(1)} was mispredicted" in \
        _row(s, "nop").reasons
