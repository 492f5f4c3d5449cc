"""Every row of the micro-check table, §11 of the research notes (docs/timing-rules.md).

The table classifies a sequence as pairing or not, or as stalling or not; it is the quickest
way to see that the pairing and AGI rules are wired correctly, so each row is its own test
case and the row's text is its id. Sources of the rows: A00 §9, §10.1, §26.13-14, AE; the
MMX rows A00 §10.1 rule 10 and examples 1.11/1.12.

P55C unless the row says otherwise, caches and branch prediction off (`QUIET`: the warm,
predicted state the table assumes). The P5 half of the displacement+immediate rows runs
the P54C warm (second call), so that the first-execution rule (§2.6) does not also forbid
the pair.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import pytest

from tests.timing import Run, assert_alone, assert_pair, only_stall, run


def pairs(r: Run) -> None:
    assert_pair(r, 0)


def no_pair(*because: str) -> Callable[[Run], None]:
    return lambda r: assert_alone(r, 0, *because)


def agi_on(step: int, register: str) -> Callable[[Run], None]:
    """A 1-clock AGI on `step` naming `register`."""
    def check(r: Run) -> None:
        stall = only_stall(r[step], "AGI")
        assert stall.clocks == 1 and stall.detail.startswith(f"{register} forms this one's address")
    return check


def no_stall_on(step: int) -> Callable[[Run], None]:
    def check(r: Run) -> None:
        assert not r[step].stalls, r[step].stalls
    return check


def both(*checks: Callable[[Run], None]) -> Callable[[Run], None]:
    def check(r: Run) -> None:
        for c in checks:
            c(r)
    return check


def store_stall(r: Run) -> None:
    # PADDB 0 (MM0 ready at 1); the store needs it one clock earlier: it issues at 2.
    assert only_stall(r[1], "store data not ready").clocks == 1
    assert r.gap(0, 1) == 2


@dataclass(frozen=True)
class Row:
    number: int  # the row's position in the §11 table
    text: str  # the row as §11 writes it
    body: str
    check: Callable[[Run], None]
    tail: str = ""


ROWS = [
    Row(1, "MOV EAX, EBX / MOV ECX, EAX: no pair (RAW)", "mov eax, ebx\nmov ecx, eax",
        no_pair("RAW EAX")),
    Row(2, "MOV EAX, 1 / MOV EAX, 2: no pair (WAW)", "mov eax, 1\nmov eax, 2", no_pair("WAW EAX")),
    Row(3, "MOV EBX, EAX / MOV EAX, 2: pair (WAR)", "mov ebx, eax\nmov eax, 2", pairs),
    Row(4, "MOV EBX, EAX / MOV ECX, EAX: pair", "mov ebx, eax\nmov ecx, eax", pairs),
    Row(5, "MOV EBX, EAX / INC EAX: pair", "mov ebx, eax\ninc eax", pairs),
    Row(6, "MOV AL, BL / MOV AH, 0: no pair (partial = whole)", "mov al, bl\nmov ah, 0",
        no_pair("EAX")),
    Row(7, "SHR EAX, 4 / INC EBX: pair (both write flags)", "shr eax, 4\ninc ebx", pairs),
    Row(8, "CMP EAX, 2 / JA LabelBigger: pair", "cmp eax, 2\nja LabelBigger\nLabelBigger: nop",
        pairs),
    Row(9, "PUSH + PUSH: pair", "push eax\npush ebx\nadd esp, 8", pairs),
    Row(9, "PUSH + CALL: pair", "push eax\ncall s\nadd esp, 4", pairs, tail="s: ret"),
    Row(9, "POP + POP: pair", "pop eax\npop ebx\nsub esp, 8", pairs),
    Row(12, "CMP BYTE PTR [EBX], 1: pairable (in U)", "cmp byte ptr [ebx], 1\nnop", pairs),
    Row(12, "CMP BYTE PTR [EBX], 1: pairable (in V)", "nop\ncmp byte ptr [ebx], 1", pairs),
    Row(13, "CMP BYTE PTR [EBX+8], AL: pairable (in U)", "cmp byte ptr [ebx+8], al\nnop", pairs),
    Row(13, "CMP BYTE PTR [EBX+8], AL: pairable (in V)", "nop\ncmp byte ptr [ebx+8], al", pairs),
    Row(14, "TEST ECX,ECX: pairable (in U)", "test ecx, ecx\nnop", pairs),
    Row(14, "TEST ECX,ECX: pairable (in V)", "nop\ntest ecx, ecx", pairs),
    Row(14, "TEST [mem],EBX: pairable (in U)", "test [mydata], ebx\nnop", pairs),
    Row(14, "TEST [mem],EBX: pairable (in V)", "nop\ntest [mydata], ebx", pairs),
    Row(15, "TEST EDX,256: not pairable (in U)", "test edx, 256\nnop", no_pair("NP")),
    Row(15, "TEST EDX,256: not pairable (in V)", "nop\ntest edx, 256", no_pair("NP")),
    Row(15, "TEST DWORD PTR [EBX],8000H: not pairable (in U)", "test dword ptr [ebx], 8000h\nnop",
        no_pair("NP")),
    Row(15, "TEST DWORD PTR [EBX],8000H: not pairable (in V)", "nop\ntest dword ptr [ebx], 8000h",
        no_pair("NP")),
    Row(16, "MOV [mydata], EAX / MOV EBX, EAX: no pair (short accumulator store form)",
        "mov [mydata], eax\nmov ebx, eax", no_pair("RAW EAX")),
    # ADD 0, MOV 2 (RAW: no pair; AGI: +1).
    Row(17, "ADD EBX,4 / MOV EAX,[EBX]: AGI stall", "add ebx, 4\nmov eax, [ebx]", agi_on(1, "EBX")),
    Row(18, "MOV EAX,[EBX+4] / ADD EBX,4: no stall", "mov eax, [ebx+4]\nadd ebx, 4",
        both(pairs, no_stall_on(0), no_stall_on(1))),
    Row(19, "ADD ESP,4 / POP ESI: AGI", "add esp, 4\npop esi\nsub esp, 8", agi_on(1, "ESP")),
    Row(20, "POP EAX / POP ESI: no stall, pair", "pop eax\npop esi\nsub esp, 8",
        both(pairs, no_stall_on(0), no_stall_on(1))),
    Row(21, "MOV ESP,EBP / RET: AGI", "mov ebp, esp\nneg eax\nmov esp, ebp", agi_on(3, "ESP")),
    Row(22, "CALL L1 / L1: MOV EAX,[ESP+8]: no stall", "call L1\njmp done\nL1: mov eax, [esp+8]\n"
        "ret\ndone: nop", no_stall_on(1)),
    # PUSH/CALL pair, RET (step 2), POP EAX (step 3).
    Row(23, "RET / POP EAX: no stall", "push ebx\ncall s\npop eax", no_stall_on(3), tail="s: ret"),
    # PUSH/PUSH, PUSH/CALL, RET 8 (step 4), POP EAX (step 5).
    Row(24, "RET 8 / POP EAX: AGI", "push ebx\npush ebx\npush ebx\ncall s\npop eax",
        agi_on(5, "ESP"), tail="s: ret 8"),
    Row(25, "INC ESI / LEA EAX,[EBX+4*ESI]: AGI", "inc esi\nlea eax, [ebx+4*esi]",
        agi_on(1, "ESI")),
    Row(26, "MOVQ MM0,[ESI] followed by ADD ESI,8: no pair (memory MMX + non-MMX)",
        "movq mm0, [esi]\nadd esi, 8", no_pair("U-only")),
    Row(27, "PADDB MM0,[ESI] / PADDB MM1,[ESI+8]: no pair (two memory MMX ops)",
        "paddb mm0, [esi]\npaddb mm1, [esi+8]", no_pair("U-only")),
    Row(28, "PSLLW MM0,2 / PUNPCKLBW MM1,MM2: no pair (one shifter)",
        "psllw mm0, 2\npunpcklbw mm1, mm2", no_pair("shifter")),
    Row(29, "PMULLW MM0,MM1 / PMULHW MM2,MM3: no pair (one multiplier)",
        "pmullw mm0, mm1\npmulhw mm2, mm3", no_pair("multiplier")),
    Row(30, "PMULLW MM0,MM1 / PSRAW MM2,1: pair (different units)", "pmullw mm0, mm1\npsraw mm2, 1",
        pairs),
    Row(31, "MOVD MM0,EAX / anything: MOVD cannot pair with a non-MMX instruction",
        "movd mm0, eax\nnop", no_pair("U-only")),
    Row(31, "MOVD MM0,EAX / anything: MOVD in U only", "paddb mm1, mm2\nmovd mm0, eax",
        no_pair("U-only")),
    Row(32, "MOVQ [EDI],MM0 right after the instruction producing MM0: 1-clock store stall",
        "paddb mm0, mm1\nmovq [edi], mm0", store_stall),
]


@pytest.mark.parametrize("row", ROWS, ids=[r.text for r in ROWS])
def test_micro_check(row: Row):
    row.check(run(row.body, tail=row.tail))


# Rows 10 and 11, displacement + immediate, differ by CPU: P55C U only, P5 not pairable.
# `DS:[mydata]` stands for the row's `DS:[1000]` (address 1000 is outside pentsim's memory).
DISP_IMM = {10: "mov dword ptr ds:[mydata], 0", 11: "cmp byte ptr [ebx+8], 1"}


@pytest.mark.parametrize("instr", DISP_IMM.values())
def test_micro_check_disp_imm_p55c_u_only(instr: str):
    assert_alone(run(f"    nop\n    {instr}"), 0, "displacement")
    assert_pair(run(f"    {instr}\n    nop"), 0)


@pytest.mark.parametrize("instr", DISP_IMM.values())
def test_micro_check_disp_imm_p5_not_pairable(instr: str):
    assert_alone(run(f"    nop\n    {instr}", cpu="p54c", warm=True), 0, "displacement")
    assert_alone(run(f"    {instr}\n    nop", cpu="p54c", warm=True), 0, "displacement")


def test_every_row_of_the_table_is_here():
    # §11 has 32 rows; rows with several sequences or pipes have several cases.
    assert {r.number for r in ROWS} | set(DISP_IMM) == set(range(1, 33))
