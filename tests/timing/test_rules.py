"""One or more tests per rule of the P55C model (`pentsim.timing.options.RULES`).

Each test is the smallest sequence that shows its rule, with the expected pipes, partners,
stall reasons and clocks worked out by hand from docs/timing-rules.md (§n: its section map)
in a comment. A test is named `test_<rule with . as _>__<what>` so that
`test_every_rule_has_a_test` can check that no rule in RULES is left without one. Where the
model disagrees with the documented rule the test keeps the documented expectation and is
marked xfail(strict).

Conventions (see tests/timing/__init__.py): `r[i]` is the Issue of the i-th executed
instruction; ESI, EBX, EDI point into the zeroed, page-aligned buffer `buf`; unless a test
is about them, caches and branch prediction are switched off (`QUIET`), which is the warm,
predicted state the reference's clock counts assume (§0).
"""

from __future__ import annotations

import sys

import pytest

from pentsim.timing import RULES, Options
from tests.timing import (
    CACHES,
    QUIET,
    agi_register,
    assert_alone,
    assert_pair,
    body_line,
    build,
    only_stall,
    run,
)

# ---------------------------------------------------------------------------------------
# pair.classes: UV / PU / PV / NP [§2.2; A00 §10.1, §28.1; IDB; GPBB Table 20.1/20.2]
# ---------------------------------------------------------------------------------------

# (instruction, class, cleanup) per §2.2 / §8.1. The cleanup keeps the stack balanced so
# that the function still returns; it comes after the pair under test.
CLASS_TABLE = [
    ("mov eax, ebx", "UV", ""), ("mov eax, [esi]", "UV", ""), ("mov [esi], eax", "UV", ""),
    ("mov eax, 5", "UV", ""), ("mov dword ptr [esi], 5", "UV", ""),
    ("push eax", "UV", "add esp, 4"), ("push 5", "UV", "add esp, 4"),
    ("pop eax", "UV", "sub esp, 4"), ("lea eax, [ebx+4*ecx]", "UV", ""),
    ("inc eax", "UV", ""), ("dec dword ptr [esi]", "UV", ""), ("add eax, ebx", "UV", ""),
    ("sub eax, 7", "UV", ""), ("and eax, [esi]", "UV", ""), ("or [esi], eax", "UV", ""),
    ("xor dword ptr [esi], 3", "UV", ""), ("cmp eax, ebx", "UV", ""),
    ("cmp eax, [esi]", "UV", ""), ("test ecx, ecx", "UV", ""), ("test [esi], ebx", "UV", ""),
    ("test eax, 12345h", "UV", ""), ("test al, 1", "UV", ""),  # TEST acc,imm (A8/A9)
    ("adc eax, ebx", "PU", ""), ("sbb eax, 1", "PU", ""), ("adc eax, [esi]", "PU", ""),
    ("shl eax, 3", "PU", ""), ("shr eax, 1", "PU", ""), ("sar dword ptr [esi], 2", "PU", ""),
    ("rol eax, 1", "PU", ""), ("ror eax, 1", "PU", ""), ("rcl eax, 1", "PU", ""),
    ("rcr eax, 1", "PU", ""),
    ("test edx, 256", "NP", ""), ("test dword ptr [esi], 8000h", "NP", ""),
    ("neg eax", "NP", ""), ("not eax", "NP", ""), ("mul ebx", "NP", ""),
    ("imul eax, ebx", "NP", ""), ("shl eax, cl", "NP", ""), ("rol eax, 3", "NP", ""),
    ("rcl eax, 3", "NP", ""), ("movzx eax, bl", "NP", ""), ("movsx eax, bl", "NP", ""),
    ("cdq", "NP", ""), ("xchg eax, ebx", "NP", ""),
    ("push dword ptr [esi]", "NP", "add esp, 4"), ("pop dword ptr [esi]", "NP", "sub esp, 4"),
    ("setne al", "NP", ""), ("clc", "NP", ""), ("cld", "NP", ""), ("shld eax, ebx, 3", "NP", ""),
    ("emms", "NP", ""),  # the one MMX instruction that does not pair [§6]
]


@pytest.mark.parametrize("instr, cls, cleanup", CLASS_TABLE, ids=[c[0] for c in CLASS_TABLE])
def test_pair_classes__first_of_a_pair(instr: str, cls: str, cleanup: str):
    # `X / NOP`: UV and PU instructions pair in U with a following NOP (which has no
    # register, flag or memory effect); NP instructions never pair [§2.2].
    r = run(f"    {instr}\n    nop\n    {cleanup}")
    if cls in ("UV", "PU"):
        assert_pair(r, 0)
    else:
        assert_alone(r, 0, "NP")


@pytest.mark.parametrize("instr, cls, cleanup", CLASS_TABLE, ids=[c[0] for c in CLASS_TABLE])
def test_pair_classes__second_of_a_pair(instr: str, cls: str, cleanup: str):
    # `NOP / X`: only UV instructions may go in V; PU pairs only in U, NP never [§2.2].
    r = run(f"    nop\n    {instr}\n    {cleanup}")
    if cls == "UV":
        assert_pair(r, 0)
    elif cls == "PU":
        assert_alone(r, 0, "only in U")
    else:
        assert_alone(r, 0, "NP")


def test_pair_classes__branches_pair_only_in_v():
    # PV [§2.2, §5.1]: `CMP EAX,2 / JA L` pairs with the Jcc in V; `NOP / JMP L` and
    # `NOP / CALL s` too. After the NP CDQ a JMP starts a slot in U and runs alone: the
    # instruction at its target starts the next slot, in U, one clock later.
    r = run("    cmp eax, 2\n    ja l1\nl1: nop\n    jmp l2\nl2: nop\n    call s\n",
            tail="s: ret")
    assert_pair(r, 0)  # cmp / ja
    assert_pair(r, 2)  # nop / jmp
    assert_pair(r, 4)  # nop / call
    r = run("    cdq\n    jmp l1\nl1: nop\n    nop")
    assert r[1].pipe == "U" and r[1].partner is None
    assert "branch" in r[1].unpaired.lower()
    assert r[2].pipe == "U" and r.gap(1, 2) == 1  # predicted JMP: 1 clock [§5.1]


def test_pair_classes__test_immediate_pairs_only_with_the_accumulator():
    # TEST quirk [§2.2, A00 §26.14]: TEST EAX,imm pairs, TEST EDX,imm and TEST m,imm do not.
    assert_pair(run("    nop\n    test eax, 256"), 0)
    assert_alone(run("    nop\n    test edx, 256"), 0, "NP")
    assert_alone(run("    nop\n    test dword ptr [esi], 8000h"), 0, "NP")


def test_pair_classes__short_accumulator_store_counts_as_writing_eax():
    # MOV [mem],accum quirk [§2.2, A00 §26.13]: `MOV [mydata],EAX` (A3, no base/index) is
    # treated as writing EAX, so `MOV EBX,EAX` after it is RAW EAX; the ModRM form
    # `MOV [ESI],EAX` has no such effect and pairs.
    r = run("    mov [mydata], eax\n    mov ebx, eax")
    assert r[0].instr.encoding[0] == 0xA3
    assert_alone(r, 0, "RAW", "EAX")
    assert_pair(run("    mov [esi], eax\n    mov ebx, eax"), 0)


# ---------------------------------------------------------------------------------------
# pair.deps: RAW/WAW, partial registers, flags, ESP [§2.3 rules 2-6; A00 §10.1; IDB]
# ---------------------------------------------------------------------------------------

def test_pair_deps__raw_and_waw_block_war_does_not():
    # Rule 2 [§2.3]: RAW and WAW block pairing, WAR is allowed; reads of the same register
    # never conflict. The reason names the register and the line of the next instruction.
    r = run("    mov eax, ebx\n    mov ecx, eax")
    assert_alone(r, 0, "RAW EAX", f"next instruction (line {body_line(1)}) reads EAX")
    assert_alone(run("    mov eax, 1\n    mov eax, 2"), 0, "WAW EAX")
    assert_pair(run("    mov ebx, eax\n    mov eax, 2"), 0)  # WAR
    assert_pair(run("    mov ebx, eax\n    inc eax"), 0)  # WAR
    assert_pair(run("    mov ebx, eax\n    mov ecx, eax"), 0)  # read / read


def test_pair_deps__partial_register_is_the_whole_register():
    # Rule 3 [§2.3]: AL and AH are both EAX: `MOV AL,BL / MOV AH,0` is WAW EAX, and a write
    # of AL followed by a read of EAX is RAW EAX.
    assert_alone(run("    mov al, bl\n    mov ah, 0"), 0, "EAX")
    assert_alone(run("    mov al, bl\n    add ecx, eax"), 0, "RAW EAX")


def test_pair_deps__flag_writers_pair_and_flags_feed_jcc():
    # Rules 4-5 [§2.3]: two flag writers pair (`SHR EAX,4 / INC EBX`, `ADD / SUB`); a flag
    # writer pairs with the Jcc that reads its flags (`CMP EAX,2 / JA L`).
    assert_pair(run("    shr eax, 4\n    inc ebx"), 0)
    assert_pair(run("    add eax, 1\n    sub ecx, 1"), 0)
    assert_pair(run("    cmp eax, 2\n    ja l1\nl1: nop"), 0)


def test_pair_deps__implicit_flag_read_is_raw():
    # Rule 5 [§2.3, IDB]: "an ALU op in U cannot pair with ADC/SBB in V" because ADC reads
    # the flags ADD writes. ADC is PU anyway, so the class rule is switched off to show that
    # the flag dependency alone blocks the pair; `MOV / ADC` (no flags written) then pairs.
    r = run("    add eax, 1\n    adc ebx, 0", also={"pair.classes"})
    assert_alone(r, 0, "RAW", "flags")
    assert_pair(run("    mov eax, 1\n    adc ebx, 0", also={"pair.classes"}), 0)


def test_pair_deps__push_pop_call_esp_exceptions():
    # Rule 6 [§2.3, A00 §10.1, IDB]: PUSH+PUSH, PUSH+CALL and POP+POP pair although both
    # change ESP. Only these: PUSH+POP is RAW ESP, and an explicit ESP user after a PUSH
    # contends on ESP [GPBB ch.21].
    assert_pair(run("    push eax\n    push ebx\n    add esp, 8"), 0)
    assert_pair(run("    push eax\n    call s\n    add esp, 4", tail="s: ret"), 0)
    assert_pair(run("    pop eax\n    pop ebx\n    sub esp, 8"), 0)
    assert_alone(run("    push eax\n    pop ebx"), 0, "ESP")
    assert_alone(run("    push ebx\n    mov eax, [esp+4]\n    pop ebx"), 0, "RAW ESP")


def test_pair_deps__mmx_registers():
    # §6 "Register dependencies": the same RAW/WAW rules hold for MMn registers.
    assert_alone(run("    paddb mm0, mm1\n    paddb mm2, mm0"), 0, "RAW MM0")
    assert_alone(run("    movq mm0, mm1\n    movq mm0, mm2"), 0, "WAW MM0")
    assert_pair(run("    paddb mm0, mm1\n    paddb mm1, mm2"), 0)  # WAR


# ---------------------------------------------------------------------------------------
# pair.disp_imm [§2.3 rule 8; A00 §10.1; IDB; GPBB Table 20.1]
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("instr", ["cmp byte ptr [ebx+8], 1", "mov dword ptr [mydata], 0",
                                   "mov dword ptr [ebx+8], 0"])
def test_pair_disp_imm__u_only_on_p55c(instr: str):
    # Displacement and immediate: PMMX U only. In V (`NOP / X`) it does not pair, with the
    # reason "displacement"; in U (`X / NOP`) it pairs. MOV m,imm is included (86Box omits
    # it, §10.2 #12).
    assert_alone(run(f"    nop\n    {instr}"), 0, "displacement")
    assert_pair(run(f"    {instr}\n    nop"), 0)


def test_pair_disp_imm__displacement_or_immediate_alone_pairs():
    # `CMP BYTE PTR [EBX],1` (no displacement) and `CMP BYTE PTR [EBX+8],AL` (no immediate)
    # pair in V [§2.3 rule 8].
    assert_pair(run("    nop\n    cmp byte ptr [ebx], 1"), 0)
    assert_pair(run("    nop\n    cmp byte ptr [ebx+8], al"), 0)


# ---------------------------------------------------------------------------------------
# pair.imm32 [docs/timing-rules.md#pair.imm32; P54C-M 18, 66-69; A00 §10.1 rule 2, §12]
# ---------------------------------------------------------------------------------------

def test_pair_imm32__two_32_bit_immediates_do_not_pair_on_p54c():
    # P54C-M 18: MOV r32,imm32 copies measure 1.00 clock each, where MOV r8,imm8 pairs (16:
    # 0.50). Warm, so the first-execution rule is out of the way.
    r = run("    mov ebx, 12345678h\n    mov ecx, 12345678h", cpu="p54c", warm=True)
    assert_alone(r, 0, "two 32-bit immediates")


@pytest.mark.parametrize("u, v", [("mov ebx, eax", "mov eax, 2"),  # A00 §10.1 rule 2
                                  ("cmp dword ptr [ebx], 0", "mov eax, 0"),  # A00 §12 (W9)
                                  ("add ebx, 3", "add ecx, 3")])  # P54C-M 92: imm8 pairs
def test_pair_imm32__one_32_bit_immediate_pairs_on_p54c(u: str, v: str):
    assert_pair(run(f"    {u}\n    {v}", cpu="p54c", warm=True), 0)


def test_pair_imm32__p55c_pairs_two_32_bit_immediates():
    # No P55C evidence for the rule; Agner's PMMX pairs MOV r32,imm32 with anything [A00 §10.1].
    assert_pair(run("    mov ebx, 12345678h\n    mov ecx, 12345678h"), 0)


# ---------------------------------------------------------------------------------------
# pair.prefix [§2.3 rule 7; A00 §10.1; VT prefix]
# ---------------------------------------------------------------------------------------

def test_pair_prefix__segment_prefix_is_u_only_on_p55c():
    # PMMX: segment/REP/LOCK-prefixed instructions go only in U. `NOP / MOV EAX,ES:[ESI]`
    # does not pair; `MOV EAX,ES:[ESI] / NOP` does.
    assert_alone(run("    nop\n    mov eax, es:[esi]"), 0, "segment")
    assert_pair(run("    mov eax, es:[esi]\n    nop"), 0)


def test_pair_prefix__operand_size_and_0f_go_in_either_pipe_on_p55c():
    # PMMX: 66h- and 0Fh-prefixed instructions may go in V (Agner; §12 item 4 notes Intel's
    # narrower wording; the code follows Agner). MMX instructions carry 0Fh.
    assert_pair(run("    nop\n    mov ax, bx"), 0)
    assert_pair(run("    nop\n    paddb mm0, mm1"), 0)


# ---------------------------------------------------------------------------------------
# pair.first_time [§2.6; A00 §8; GPBB ch.20] (P54C only)
# ---------------------------------------------------------------------------------------

def test_pair_first_time__p54c_first_execution_needs_a_one_byte_first_instruction():
    # P54C, first execution (cold; caches/BTB off so nothing else differs): `MOV EBX,EAX /
    # MOV ECX,EAX` (2-byte U instruction) does not pair; `INC EBX / MOV ECX,EAX` (1 byte)
    # does. The second call (`warm`) pairs both.
    r = run("    mov ebx, eax\n    mov ecx, eax", cpu="p54c")
    assert_alone(r, 0, "first execution")
    assert_pair(run("    inc ebx\n    mov ecx, eax", cpu="p54c"), 0)
    assert_pair(run("    mov ebx, eax\n    mov ecx, eax", cpu="p54c", warm=True), 0)


def test_pair_first_time__p55c_has_no_first_time_penalty():
    # §2.6 and §12 item 3: the 2000 text exempts PMMX; the code follows it.
    assert_pair(run("    mov ebx, eax\n    mov ecx, eax"), 0)


# ---------------------------------------------------------------------------------------
# mmx.units [§6; A00 §10.1 rule 10]
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("u, v", [("psllw mm0, 2", "punpcklbw mm1, mm2"),
                                  ("packuswb mm0, mm1", "psrlq mm2, 8"),
                                  ("punpckhdq mm0, mm1", "packssdw mm2, mm3")])
def test_mmx_units__one_shifter(u: str, v: str):
    # Shifts, packs and unpacks share the one MMX shifter: two of them do not pair. The
    # reason names the shifter. (PACKUSWB is a shifter op; 86Box misses it, §10.2 #5.)
    assert_alone(run(f"    {u}\n    {v}"), 0, "shifter")


@pytest.mark.parametrize("u, v", [("pmullw mm0, mm1", "pmulhw mm2, mm3"),
                                  ("pmaddwd mm0, mm1", "pmullw mm2, mm3")])
def test_mmx_units__one_multiplier(u: str, v: str):
    assert_alone(run(f"    {u}\n    {v}"), 0, "multiplier")


@pytest.mark.parametrize("u, v", [("pmullw mm0, mm1", "psraw mm2, 1"),
                                  ("psllw mm0, 2", "pmulhw mm2, mm3"),
                                  ("psllw mm0, 2", "paddb mm1, mm2")])
def test_mmx_units__different_units_pair(u: str, v: str):
    # Only same-unit pairs are forbidden [§6]; 86Box's shared bit is a deviation (§10.2 #4).
    assert_pair(run(f"    {u}\n    {v}"), 0)


# ---------------------------------------------------------------------------------------
# mmx.external [§6; A00 §10.1, ex. 1.11/1.12]
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("u, v", [
    ("movq mm0, [esi]", "add esi, 8"),  # ex. 1.11: memory MMX + non-MMX
    ("paddb mm0, [esi]", "paddb mm1, [esi+8]"),  # ex. 1.12: two memory MMX ops
    ("movd mm0, eax", "nop"),  # GPR access + non-MMX
    ("movd eax, mm1", "nop"),
    ("nop", "movd mm0, eax"),  # an external MMX op in V
    ("paddb mm1, mm2", "movq mm0, [esi]"),
])
def test_mmx_external__u_only_and_only_with_register_mmx(u: str, v: str):
    # An MMX instruction that accesses memory or a GPR issues only in U and pairs only
    # with a following register-only MMX instruction; the reason says "U-only".
    assert_alone(run(f"    {u}\n    {v}"), 0, "U-only")


@pytest.mark.parametrize("u, v", [("movq mm0, [esi]", "paddb mm1, mm2"),
                                  ("movd mm0, eax", "paddb mm1, mm2"),
                                  ("movq [edi], mm1", "paddb mm2, mm3"),
                                  ("add ebx, 1", "paddb mm1, mm2"),
                                  ("paddb mm1, mm2", "add ebx, 1")])
def test_mmx_external__pairs_allowed(u: str, v: str):
    # External MMX op in U + register-only MMX op in V pairs; register-only MMX ops pair
    # with integer instructions in either order ("all MMX instructions except EMMS pair in
    # either pipe", §6).
    assert_pair(run(f"    {u}\n    {v}"), 0)


# ---------------------------------------------------------------------------------------
# mmx.multiply_latency [§6; A00 §28.3]
# ---------------------------------------------------------------------------------------

def test_mmx_multiply_latency__result_ready_three_clocks_after_issue():
    # PMULLW at clock 0; its result is ready at clock 3, so the dependent PADDW (RAW MM0, no
    # pair) issues at 3 instead of 1: a 2-clock "latency" stall naming MM0.
    r = run("    pmullw mm0, mm1\n    paddw mm2, mm0")
    assert r.gap(0, 1) == 3
    stall = only_stall(r[1], "latency")
    assert stall.clocks == 2 and "MM0" in stall.detail


def test_mmx_multiply_latency__pipelined_and_overlapped():
    # Throughput 1 per clock: three independent multiplies (they cannot pair: one
    # multiplier) issue at 0, 1, 2 with no stall. Two 1-clock NP instructions between a
    # multiply and its consumer hide the latency: PMULLW 0, NEG 1, NEG 2, PADDW 3, no stall.
    r = run("    pmullw mm0, mm1\n    pmullw mm2, mm3\n    pmullw mm4, mm5")
    assert [r[k].clock - r[0].clock for k in range(3)] == [0, 1, 2]
    assert not r.stalls()
    r = run("    pmullw mm0, mm1\n    neg eax\n    neg ecx\n    paddw mm2, mm0")
    assert r.gap(0, 3) == 3 and not r[3].stalls


def test_mmx_multiply_latency__other_mmx_results_next_clock():
    # Every other MMX instruction has latency 1: the RAW consumer issues the next clock.
    r = run("    paddw mm0, mm1\n    paddw mm2, mm0")
    assert r.gap(0, 1) == 1 and not r[1].stalls


# ---------------------------------------------------------------------------------------
# store.early [§6, §7; A00 §10.1, §24; GPBB ch.63]
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("store", ["movq [edi], mm0", "movd [edi], mm0", "movd eax, mm0"])
def test_store_early__mmx_store_right_after_its_producer_waits_one_clock(store: str):
    # PADDB MM0 at 0 (ready at 1); the store needs MM0 one clock earlier than a normal
    # consumer, so it issues at 2: a 1-clock "store data not ready" stall naming MM0.
    r = run(f"    paddb mm0, mm1\n    {store}")
    assert r.gap(0, 1) == 2
    stall = only_stall(r[1], "store data not ready")
    assert stall.clocks == 1 and "MM0" in stall.detail


def test_store_early__one_slot_between_hides_it():
    # PADDB 0, NEG (NP) 1, MOVQ 2: the data was ready at 1, needed by 2 - 1 = 1: no stall.
    r = run("    paddb mm0, mm1\n    neg eax\n    movq [edi], mm0")
    assert r.gap(0, 2) == 2 and not r[2].stalls


def test_store_early__multiply_result_store():
    # PMULLW ready at 3, the store needs it a clock early: MOVQ at 4, 3 clocks of stall.
    r = run("    pmullw mm0, mm1\n    movq [edi], mm0")
    assert r.gap(0, 1) == 4 and r[1].stall_clocks == 3


def test_store_early__fst_after_fmul_is_four_clocks_and_six_in_total():
    # GPBB ch.63: "from the start of FADD/FMUL to the start of an FST of its result is 4
    # clocks: `FMUL ST(0),ST(1) / FST [temp]` = 6 clocks" (FST m64 takes 2, §7).
    r = run("    fld val\n    fld val\n    fmul st(0), st(1)\n    fst qword ptr [edi]")
    assert r.gap(2, 3) == 4
    assert r.gap(2, 4) == 6  # step 4 is the RET after the FST
    assert r.stall_clocks("store data not ready") >= 1


# ---------------------------------------------------------------------------------------
# agi [§3; A00 §9; SDM 1FH; GPBB ch.19/21]
# ---------------------------------------------------------------------------------------

def test_agi__base_register_written_in_the_previous_clock():
    # `ADD EBX,4 / MOV EAX,[EBX]`: RAW EBX (no pair), then 1 AGI clock: ADD 0, MOV 2.
    r = run("    add ebx, 4\n    mov eax, [ebx]")
    assert r.gap(0, 1) == 2
    assert agi_register(r[1]) == "EBX" and r[1].stall_clocks == 1


def test_agi__writer_in_the_v_pipe():
    # MOV ECX,EDX / ADD EBX,4 pair at 0 (the writer in V); MOV EAX,[EBX] at 1 + 1 AGI.
    r = run("    mov ecx, edx\n    add ebx, 4\n    mov eax, [ebx]")
    assert_pair(r, 0)
    assert r.gap(0, 2) == 2 and agi_register(r[2]) == "EBX"


def test_agi__index_register_and_lea():
    # Both base and index registers count on the Pentium [VG]; LEA gets AGIs too:
    # `INC ESI / LEA EAX,[EBX+4*ESI]` [A00 §9].
    r = run("    inc esi\n    lea eax, [ebx+4*esi]")
    assert r.gap(0, 1) == 2 and agi_register(r[1]) == "ESI"


def test_agi__no_stall_when_the_write_comes_after_the_use():
    # `MOV EAX,[EBX+4] / ADD EBX,4`: WAR, pairs, no stall [A00 §9].
    r = run("    mov eax, [ebx+4]\n    add ebx, 4")
    assert_pair(r, 0)
    assert not r.stalls()


def test_agi__only_the_immediately_preceding_clock():
    # ADD EBX 0, NEG 1 (NP, alone), MOV EAX,[EBX] 2: EBX was written two clocks before: no
    # AGI [§3 "immediately preceding clock"].
    r = run("    add ebx, 4\n    neg ecx\n    mov eax, [ebx]")
    assert r.gap(0, 2) == 2 and not r[2].stalls


def test_agi__v_pipe_agi_delays_the_whole_pair():
    # ADD EBX / MOV ECX,EDX pair at 0; MOV EDX,ESI / MOV EAX,[EBX] pair, AGI on EBX in V:
    # the pair issues at 2 (lockstep, §2.1) and is still a pair (§2.5 item 1); the stall
    # is on the V instruction, 3 instructions after the writer [GPBB ch.19].
    r = run("    add ebx, 4\n    mov ecx, edx\n    mov edx, esi\n    mov eax, [ebx]")
    assert_pair(r, 0)
    assert_pair(r, 2)
    assert r.gap(0, 2) == 2
    assert agi_register(r[3]) == "EBX" and not r[2].stalls


def test_agi__and_writes_test_does_not():
    # GPBB ch.19/21: `AND EBX,EBX` counts as a write of EBX (AGI); `TEST EBX,EBX` does not.
    assert run("    and ebx, ebx\n    mov eax, [ebx]").gap(0, 1) == 2
    r = run("    test ebx, ebx\n    mov eax, [ebx]")
    assert_pair(r, 0)
    assert not r.stalls()


def test_agi__esp_explicit_write_before_implicit_users():
    # PUSH/POP/CALL/RET get an AGI when ESP was changed by MOV/ADD/SUB in the preceding
    # clock: `ADD ESP,4 / POP ESI` and `SUB ESP,4 / PUSH EAX` (RAW ESP, then 1 clock).
    r = run("    add esp, 4\n    pop esi\n    sub esp, 8")
    assert r.gap(0, 1) == 2 and agi_register(r[1]) == "ESP"
    r = run("    sub esp, 4\n    push eax\n    add esp, 8")
    assert r.gap(0, 1) == 2 and agi_register(r[1]) == "ESP"


def test_agi__esp_after_mov_esp_ebp_before_ret():
    # `MOV ESP,EBP / RET`: AGI [A00 §9]. MOV EBP,ESP 0, NEG 1, MOV ESP,EBP 2, RET 4.
    r = run("    mov ebp, esp\n    neg eax\n    mov esp, ebp")
    assert r.gap(2, 3) == 2 and agi_register(r[3]) == "ESP"


def test_agi__no_agi_after_push_pop_call_and_plain_ret():
    # ESP changed by PUSH/POP/CALL/RET is predicted: no AGI for the next ESP user [A00 §9].
    # PUSH EBX 0, MOV EAX,[ESP+4] 1 (RAW ESP: no pair, but no stall).
    r = run("    push ebx\n    mov eax, [esp+4]\n    pop ebx")
    assert r.gap(0, 1) == 1 and not r[1].stalls
    # POP EAX / POP ESI pair, no stall.
    r = run("    pop eax\n    pop esi\n    sub esp, 8")
    assert_pair(r, 0)
    assert not r[0].stalls and not r[1].stalls
    # `CALL L1 / L1: MOV EAX,[ESP+8]`: no stall.
    r = run("    call l1\n    jmp done\nl1: mov eax, [esp+8]\n    ret\ndone: nop")
    assert r[1].instr.text.startswith("mov eax") and not r[1].stalls
    # `RET / POP EAX`: no stall. PUSH EBX / CALL S pair, RET, then POP EAX.
    r = run("    push ebx\n    call s\n    pop eax", tail="s: ret")
    assert r[3].instr.text == "pop eax" and not r[3].stalls


def test_agi__ret_imm_changes_esp_unpredicted():
    # `RET 8 / POP EAX`: AGI, only RET imm [A00 §9]. PUSH/PUSH, PUSH/CALL, RET 8, POP EAX.
    r = run("    push ebx\n    push ebx\n    push ebx\n    call s\n    pop eax",
            tail="s: ret 8")
    assert r[4].instr.text.startswith("ret") and r[5].instr.text == "pop eax"
    assert agi_register(r[5]) == "ESP"


def test_agi__non_esp_register_written_by_pop():
    # Only ESP is predicted: POP ESI writes ESI like any instruction, so `POP ESI /
    # MOV EAX,[ESI]` (RAW ESI) has an AGI. ESI gets the pushed buffer address.
    r = run("    push esi\n    pop esi\n    mov eax, [esi]")
    assert r.gap(1, 2) == 2 and agi_register(r[2]) == "ESI"


def test_agi__none_after_a_string_instructions_own_pointer_step():
    # LODSB steps ESI itself; the next LODSB reads it without an AGI: 2 clocks apart, as
    # Agner's LODS 2 (A00 §28.1) and the P54C measurement (LODSB 2.1, docs/data/) say.
    r = run("    lodsb\n    lodsb\n    lodsb")
    assert r.gap(0, 1) == 2 and r.gap(1, 2) == 2 and not r.body_stalls("AGI")


def test_agi__absorbed_when_the_slot_is_late_anyway():
    # "The address has to wait 1 extra clock" only if its slot would issue in the clock right
    # after the writer [§3]: P54C `ADD EBX,4 / MOV AX,[EBX]` (66h: a decode clock, 1 here
    # because nothing before it hides it): MOV AX issues 2 after ADD with a prefix-decode
    # stall and no AGI. The same without the prefix: an AGI (MOV EAX,[EBX] 2 after ADD).
    r = run("    neg ecx\n    neg edx\n    add ebx, 4\n    mov ax, [ebx]", cpu="p54c", warm=True)
    assert r.gap(2, 3) == 2 and [s.reason for s in r[3].stalls] == ["prefix decode"]
    r = run("    neg ecx\n    neg edx\n    add ebx, 4\n    mov eax, [ebx]", cpu="p54c",
            warm=True)
    assert r.gap(2, 3) == 2 and only_stall(r[3], "AGI")


# ---------------------------------------------------------------------------------------
# imperfect.rm_rmw [§2.5; A00 §10.2 rule 4; GPBB ch.20]
# ---------------------------------------------------------------------------------------

U_OF = {"reg": "add eax, ebx", "mov": "mov eax, [esi]", "rm": "add eax, [esi]",
        "rmw": "add [esi], eax"}
V_OF = {"reg": "add ecx, edx", "mov": "mov ecx, [esi+8]", "rm": "add ecx, [esi+8]",
        "rmw": "add [esi+8], ecx"}
# The table of §2.5: U class x V class; MOV counts with reg-only. [esi] and [esi+8] are in
# different banks and dwords, so no other imperfection applies.
MATRIX = {("reg", "reg"): 1, ("reg", "rm"): 2, ("reg", "rmw"): 3,
          ("rm", "reg"): 2, ("rm", "rm"): 2, ("rm", "rmw"): 3,
          ("rmw", "reg"): 3, ("rmw", "rm"): 4, ("rmw", "rmw"): 5,
          ("mov", "rm"): 2, ("rm", "mov"): 2, ("mov", "rmw"): 3, ("rmw", "mov"): 3}


@pytest.mark.parametrize("u, v", list(MATRIX), ids=[f"{u}-{v}" for u, v in MATRIX])
def test_imperfect_rm_rmw__pair_clocks(u: str, v: str):
    # The pair issues at 0 and the NOP after it issues MATRIX[u, v] clocks later.
    r = run(f"    {U_OF[u]}\n    {V_OF[v]}\n    nop")
    assert_pair(r, 0)
    assert r.gap(0, 2) == MATRIX[u, v]
    assert not r.stalls()


def test_imperfect_rm_rmw__and_m_and_m_is_five():
    # GPBB ch.20: two paired memory-destination ANDs take 5 cycles.
    r = run("    and [esi], eax\n    and [esi+8], ecx\n    nop")
    assert_pair(r, 0)
    assert r.gap(0, 2) == 5


# ---------------------------------------------------------------------------------------
# imperfect.bank [§2.5 items 2-3; A00 §10.2; VT bank]
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("u, v, clocks", [
    ("mov al, [esi]", "mov bl, [esi+1]", 2),  # same dword (ESI dword-aligned)
    ("mov al, [esi+3]", "mov bl, [esi+4]", 1),  # adjacent dwords
    ("mov eax, [esi]", "mov ebx, [esi+32]", 2),  # bank conflict: 32 bytes apart
    ("mov eax, [esi]", "mov ebx, [esi+4]", 1),
    ("mov eax, [esi]", "mov ebx, [esi+36]", 1),  # banks 0 and 1
    ("mov [esi], eax", "mov [esi+64], ebx", 2),  # two stores, same bank
])
def test_imperfect_bank__same_dword_or_bank_costs_a_clock(u: str, v: str, clocks: int):
    # The pair still pairs and takes one clock more ("bank conflict", +1) when the two
    # accesses share a dword or address bits 2-4. NEG (NP, 1 clock) before it and NOP after
    # it: the NOP issues 1 + `clocks` after the NEG, wherever the model books the clock.
    r = run(f"    neg ecx\n    {u}\n    {v}\n    nop")
    assert_pair(r, 1)
    assert r.gap(0, 3) == 1 + clocks
    assert r.stall_clocks("bank conflict") == clocks - 1


def test_imperfect_bank__rep_movs_reads_the_next_element_while_writing_this_one():
    # A00 §26.3: REP MOVS pays a clock per iteration when (ESI + size - EDI) is divisible
    # by 32. EDI = ESI + 4, 4 dwords: the reads of elements 1-3 meet the writes of 0-2 in a
    # bank: 3 clocks. EDI = ESI + 8: none. (EDI's lines are read first: stores hit.)
    for edi, conflicts in ((4, 3), (8, 0)):
        r = run(f"    lea edi, [esi+{edi}]\n    mov ecx, 4\n    neg edx\n    rep movsd",
                warm=True)
        assert r.stall_clocks("bank conflict") == conflicts


# ---------------------------------------------------------------------------------------
# misaligned [§1, §4; A00 §6; GPBB ch.19]
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("access, clocks, misaligned", [
    ("mov eax, [esi+1]", 1, True), ("mov eax, [esi+4]", 1, False),
    ("mov [esi+2], eax", 1, True), ("mov al, [esi+3]", 1, False),
    # words via MOVZX (3 clocks, 0Fh is free on the P55C) to keep 66h decode out of it:
    ("movzx eax, word ptr [esi+2]", 3, False),  # word: addr MOD 4 < 3 is fine
    ("movzx eax, word ptr [esi+3]", 3, True),
    ("movq mm0, [esi+4]", 1, True), ("movq mm0, [esi+8]", 1, False),  # qword needs 8
    ("fld qword ptr [esi+4]", 1, True),
])
def test_misaligned__costs_three_clocks(access: str, clocks: int, misaligned: bool):
    # NEG 0, the access (`clocks` long), NEG: a misaligned access costs 3 extra clocks
    # (">=3", A00 §6; GPBB: "three cycles"; the model takes 3).
    r = run(f"    neg ecx\n    {access}\n    neg edx")
    assert r.gap(0, 2) == 1 + clocks + (3 if misaligned else 0)
    assert r.stall_clocks("misaligned") == (3 if misaligned else 0)


def test_misaligned__both_halves_of_a_pair_overlap():
    # §2.5 item 5 [A00 §10.2]: "If both halves pay extra for cache misses, misalignment or
    # mispredicts, the pair takes longer than either alone but less than the sum": two
    # misaligned loads in one pair cost more than 3 and less than 6 extra clocks.
    r = run("    neg ecx\n    mov eax, [esi+1]\n    mov ebx, [esi+9]\n    nop")
    assert_pair(r, 1)
    assert 3 < r.gap(0, 3) - 2 < 6


# ---------------------------------------------------------------------------------------
# decode.prefix (P55C) [§2.4; A00 §12; VT prefix_pen]
# ---------------------------------------------------------------------------------------

def _decode_delta(prefixed: str, plain: str, **kw) -> int:
    """Extra clocks of `prefixed` over `plain` between two NP NEGs (FIFO empty: a 1-clock
    instruction ahead of it cannot hide any decode time)."""
    a = run(f"    neg ecx\n    {prefixed}\n    neg edx", **kw)
    b = run(f"    neg ecx\n    {plain}\n    neg edx", **kw)
    return a.gap(0, 2) - b.gap(0, 2)


def test_decode_prefix__66h_costs_two_clocks():
    # PMMX: 66h +2 decode clocks [§2.4]; the instruction waits with "prefix decode".
    assert _decode_delta("mov ax, bx", "mov eax, ebx") == 2
    r = run("    neg ecx\n    mov ax, bx\n    neg edx")
    assert only_stall(r[1], "prefix decode").clocks == 2


def test_decode_prefix__segment_prefix_costs_one_clock():
    assert _decode_delta("mov eax, es:[esi]", "mov eax, [esi]") == 1


def test_decode_prefix__each_further_prefix_costs_one_more():
    # 66h + ES: 2 + 1 [§2.4 "More than one prefix: +1 clock each"].
    assert _decode_delta("mov ax, es:[esi]", "mov eax, [esi]") == 3


def test_decode_prefix__0f_is_free_on_p55c():
    # MOVZX (0F B6) costs its 3 clocks and nothing for the 0Fh; eight register MMX ops
    # (all 0Fh) issue as four pairs in four consecutive clocks.
    r = run("    neg ecx\n    movzx eax, bl\n    neg edx")
    assert r.gap(0, 2) == 4 and not r.stalls()
    mmx = "\n".join(f"    {op} mm{2 * k}, mm{2 * k + 1}" for op in ("paddb", "psubb")
                    for k in range(4))
    r = run(mmx)
    assert [r[k].clock - r[0].clock for k in range(8)] == [0, 0, 1, 1, 2, 2, 3, 3]
    assert not r.stalls()


def test_decode_prefix__segment_prefixed_first_decodes_with_the_next():
    # §2.4: "Two instructions are decoded per clock if the first has no prefix (or only a
    # segment/REP prefix) and the second has none." So a stream of (ES:-prefixed, plain)
    # pairs decodes one pair per 1 + 1 clocks: the pairs issue 2 clocks apart.
    pair = "    mov eax, es:[esi]\n    mov ecx, edx\n"
    r = run(pair * 4)
    for k in (0, 2, 4, 6):
        assert_pair(r, k)
    assert [r.gap(k, k + 2) for k in (0, 2, 4)] == [2, 2, 2]


def test_decode_prefix__hidden_behind_a_long_instruction():
    # The FIFO fills while MUL (9 clocks, NP) executes, so the 66h decode of the next
    # instruction is over before MUL finishes: MOV AX,BX issues at 9 with no stall [§2.4].
    r = run("    mul ebx\n    mov ax, bx")
    assert r.gap(0, 1) == 9 and not r[1].stalls


# ---------------------------------------------------------------------------------------
# decode.long (P55C) [§2.3 rule 8, §2.4; A00 §10.1 rule 8, §12]
# ---------------------------------------------------------------------------------------

def _mmx_load_pairs(address: str) -> str:
    return "".join(f"    paddb mm{2 * k}, qword ptr {address}\n    paddb mm{2 * k + 1}, "
                   f"mm{2 * k + 1}\n" for k in range(3))


def test_decode_long__over_seven_bytes_decodes_alone():
    # Three (MMX load in U, register MMX op in V) pairs. With the 7-byte `[buf+EBX]` form the
    # decoder delivers a pair per clock: pairs 1 clock apart. With the 8-byte
    # `[buf+EBX*4+ESI]` form no two instructions decode together, so one instruction per
    # clock: pairs 2 clocks apart. (EBX = ESI = 0 so both address buf.)
    zero = {"ebx": 0, "esi": 0}
    short = run(_mmx_load_pairs("[buf+ebx]"), regs=zero)
    assert short[0].instr.length == 7
    assert [short.gap(k, k + 2) for k in (0, 2)] == [1, 1]
    long = run(_mmx_load_pairs("[buf+ebx*4+esi]"), regs=zero)
    assert long[0].instr.length == 8
    for k in (0, 2, 4):
        assert_pair(long, k)
    assert [long.gap(k, k + 2) for k in (0, 2)] == [2, 2]


def test_decode_long__limits_decoding_not_pairing():
    # The rule is about the decoder: a 10-byte `MOV DWORD PTR [EBX+100h],12345678h` (U only
    # for its displacement + immediate) still pairs in U with the NOP after it.
    r = run("    mov dword ptr [ebx+100h], 12345678h\n    nop")
    assert r[0].instr.length == 10
    assert_pair(r, 0)


# ---------------------------------------------------------------------------------------
# decode.fifo (P55C) [§2.4; A00 §12]
# ---------------------------------------------------------------------------------------

def test_decode_fifo__holds_four_instructions():
    # While MUL executes (clocks 0-8) the FIFO fills with the 4 NOPs and the decoder stops
    # (full). The 66h instructions behind them can only be decoded once NOPs leave at 9,
    # and each takes 3 decode clocks, so they are not ready when the NOPs are gone: a
    # "prefix decode" stall. With an unbounded FIFO (rule off) they would all have been
    # decoded during the MUL: no stall.
    body = "    mul ebx\n" + "    nop\n" * 4 + "    mov ax, bx\n    mov cx, dx"
    r = run(body)
    assert r.stall_clocks("prefix decode") > 0
    off = run(body, also={"decode.fifo"})
    assert off.stall_clocks("prefix decode") == 0


def test_decode_fifo__emptied_by_a_mispredicted_branch():
    # Cold, branch prediction on: CMP/JE pair at 0, JE taken without a BTB entry:
    # mispredicted in V, penalty 5 [§5.1]. The FIFO is empty after it [§2.4], so the 66h
    # instruction at the target also pays its 2 decode clocks: issue at 1 + 5 + 2 = 8.
    r = run("    cmp eax, eax\n    je l1\n    nop\nl1: mov ax, bx", disabled=CACHES)
    assert r[2].instr.text == "mov ax, bx"
    assert r.gap(0, 2) == 8
    assert r[2].stall_clocks == 7
    assert {s.reason for s in r[2].stalls} == {"mispredict", "prefix decode"}


# ---------------------------------------------------------------------------------------
# branch.predict [§5; A00 §22.2; AM]
# ---------------------------------------------------------------------------------------

def test_branch_predict__taken_jcc_without_entry_mispredicts_in_v():
    # Cold: no BTB entry, static prediction not taken; the taken JE in V costs 5 more: the
    # target issues at 1 + 5 = 6, with a 5-clock "mispredict" stall naming the JE's line.
    r = run("    cmp eax, eax\n    je l1\n    nop\nl1: nop", disabled=CACHES)
    assert_pair(r, 0)
    assert r.gap(0, 2) == 6
    stall = only_stall(r[2], "mispredict")
    assert stall.clocks == 5 and str(body_line(1)) in stall.detail


def test_branch_predict__jcc_in_u_costs_four():
    # CMP 0 (alone: CDQ is NP), CDQ 1-2, JE 3 in U (alone), target at 3 + 1 + 4 = 8.
    r = run("    cmp eax, eax\n    cdq\n    je l1\n    nop\nl1: nop", disabled=CACHES)
    assert r[2].pipe == "U"
    assert r.gap(2, 3) == 5
    assert only_stall(r[3], "mispredict").clocks == 4


def test_branch_predict__not_taken_without_entry_is_predicted():
    # EAX = 0: `CMP EAX,1 / JE` falls through, which is the static prediction: no penalty.
    r = run("    cmp eax, 1\n    je l1\n    nop\nl1: nop", disabled=CACHES)
    assert r.gap(0, 2) == 1 and not r.stalls("mispredict")


def test_branch_predict__unconditional_jump_and_call_cost_four():
    # "other control transfers 4" [§5.1]: a JMP or CALL without an entry mispredicts; the
    # target issues 1 + 4 clocks after the NOP/JMP (NOP/CALL) pair.
    r = run("    nop\n    jmp l1\n    nop\nl1: nop", disabled=CACHES)
    assert r.gap(0, 2) == 5 and only_stall(r[2], "mispredict").clocks == 4
    r = run("    nop\n    call s", tail="s: nop\n    ret", disabled=CACHES)
    assert r.gap(0, 2) == 5 and only_stall(r[2], "mispredict").clocks == 4


def test_branch_predict__second_call_is_predicted():
    # warm: the first call allocated the entries (taken JE, JMP): no mispredicts.
    r = run("    cmp eax, eax\n    je l1\n    nop\nl1: jmp l2\n    nop\nl2: nop",
            disabled=CACHES, warm=True)
    assert not r.stalls("mispredict")


def test_branch_predict__return_stack_predicts_returns():
    # CALL pushes its return address on the RSB, so the RET (NP, 2 clocks) is predicted
    # even on a cold call: only the CALL (no BTB entry) mispredicts.
    r = run("    call s\n    nop", tail="s: ret", disabled=CACHES)
    assert [s.detail.split()[0] for s in r.stalls("mispredict")] == ["CALL"]


def test_branch_predict__return_stack_has_four_entries():
    # Five nested calls: the RSB keeps the last 4 return addresses, so the 4 inner RETs are
    # predicted and the outermost finds the RSB empty; cold, the BTB has no entry for it
    # either: exactly one RET mispredicts, the one in s1.
    tail = "".join(f"s{k}: call s{k + 1}\n    ret\n" for k in range(1, 5)) + "s5: ret"
    r = run("    call s1", tail=tail, disabled=CACHES)
    rets = [s for s in r.stalls("mispredict") if "RET" in s.detail]
    assert len(rets) == 1
    s1_ret = r.program.symbols["s1"].value  # the RET after `call s2` in s1
    line = next(i.loc.line for i in r.program.instructions
                if i.mnemonic == "ret" and i.address > s1_ret)
    assert f"line {line}" in rets[0].detail


def test_branch_predict__indirect_call_predicted_to_its_last_target():
    # §5.3: indirect jumps and calls are predicted to go to their last target. One CALL EDX
    # executed 4 times: with a fixed target only the first (no entry) mispredicts; with EDX
    # alternating between s1 and s2 (XOR with s1 ^ s2) every execution does.
    tail = "s1: ret\ns2: ret"
    body = ("    mov ecx, 4\ntop:\n    call edx\n    xor edx, ebx\n" + "    nop\n" * 4 +
            "    dec ecx\n    jnz top")
    sym = build(body, tail).symbols
    s1, s2 = sym["s1"].value, sym["s2"].value

    def calls_missed(toggle: int) -> int:
        r = run(body, tail=tail, disabled=CACHES, regs={"edx": s1, "ebx": toggle})
        return sum(1 for s in r.stalls("mispredict") if "CALL" in s.detail)

    assert calls_missed(0) == 1
    assert calls_missed(s1 ^ s2) == 4


ALTERNATING = """    mov ecx, 40
top:
    test ecx, 1
    jz skip
    nop
skip:
    nop
    nop
    nop
    nop
    dec ecx
    jnz top"""


def test_branch_predict__two_level_learns_an_alternating_pattern():
    # The JZ alternates (taken when ECX is even). A 4-bit local history predicts any period
    # <= 5 perfectly after about 2 periods [§5.3]: over 40 iterations (the loop body is over
    # 7 instructions, so the tight-loop effect does not apply) the JZ mispredicts only while
    # learning, i.e. none in the second half.
    r = run(ALTERNATING, disabled=CACHES)
    jz_line = body_line(3)
    late = [k for k, i in enumerate(r.issues) if k > len(r) // 2
            for s in i.stalls if s.reason == "mispredict" and f"line {jz_line}" in s.detail]
    assert late == []


def test_branch_predict__penalty_only_with_the_rule():
    # Switched off, the same cold taken JE costs nothing: the target issues at clock 1.
    r = run("    cmp eax, eax\n    je l1\n    nop\nl1: nop", disabled=QUIET)
    assert r.gap(0, 2) == 1


def test_branch_predict__jmp_to_next_instruction_never_gets_an_entry():
    # §5.3 [A00 §22.2]: "A JMP SHORT to the very next instruction never gets an entry
    # (always mispredicts)": still a 4-clock mispredict on the second call.
    r = run("    nop\n    jmp l1\nl1: nop", disabled=CACHES, warm=True)
    assert r[1].instr.length == 2
    assert only_stall(r[2], "mispredict").clocks == 4


def test_branch_predict__close_jumps_share_an_entry():
    # §5.3: two control transfers whose last bytes fall in the same aligned dword share a
    # BTB entry and keep mispredicting: `CALL P / JNC SHORT L` and `JNZ NEXT / RET`. Here
    # a taken JE (2 bytes, offsets 4-5) and an always-taken JMP (offsets 6-7) after it: the
    # last bytes share a dword, so on the second call at least one of them mispredicts.
    # (The JMP skips two NOPs: a JMP to the very next instruction never gets an entry.)
    body = "    nop\n    nop\n    cmp eax, eax\n    je l1\nl1: jmp l2\n    nop\n    nop\nl2: nop"
    program = build(body)
    je, jmp = program.instructions[3], program.instructions[4]
    assert (je.address + je.length - 1) >> 2 == (jmp.address + jmp.length - 1) >> 2
    r = run(body, disabled=CACHES, warm=True)
    assert r.stalls("mispredict")
    # One more NOP moves the JMP's last byte into the next dword: separate entries, and the
    # second call has no mispredict.
    assert not run("    nop\n" + body, disabled=CACHES, warm=True).stalls("mispredict")


# ---------------------------------------------------------------------------------------
# cache.data [§1, §4; A00 §7]
# ---------------------------------------------------------------------------------------

DCACHE_ONLY = frozenset({"cache.code", "branch.predict"})


def test_cache_data__read_miss_costs_miss_clocks():
    # Cold: the read of [ESI] misses L1 and waits `miss_clocks` (20 by default, a
    # parameter): NEG 0, MOV 1 + 20, NEG 22. A second read of the same line hits.
    r = run("    neg ecx\n    mov eax, [esi]\n    neg edx\n    mov ebx, [esi+28]",
            disabled=DCACHE_ONLY)
    assert only_stall(r[1], "D-cache miss").clocks == 20
    assert r.gap(0, 2) == 22
    assert not r[3].stalls
    r = run("    neg ecx\n    mov eax, [esi]", disabled=DCACHE_ONLY, options={"miss_clocks": 7})
    assert only_stall(r[1], "D-cache miss").clocks == 7


def test_cache_data__32_byte_lines():
    # [ESI+28] and [ESI+32] are in different 32-byte lines: both miss.
    r = run("    mov eax, [esi+28]\n    neg ecx\n    mov ebx, [esi+32]", disabled=DCACHE_ONLY)
    assert len(r.body_stalls("D-cache miss")) == 2


def test_cache_data__no_write_allocate():
    # A write miss does not bring the line in: the read of the same address after it still
    # misses [§1 "Write miss: no write-allocate"].
    r = run("    mov [esi], eax\n    neg ecx\n    mov ebx, [esi]", disabled=DCACHE_ONLY)
    assert not r[0].stalls
    assert only_stall(r[2], "D-cache miss").clocks == 20


def test_cache_data__two_misses_in_one_pair_overlap():
    # §2.5 item 5 [A00 §10.2]: a pair whose two halves both miss takes longer than either
    # alone but less than the sum: between 20 and 40 extra clocks. ([ESI] and [ESI+4100]
    # are in different lines and banks.)
    r = run("    neg ecx\n    mov eax, [esi]\n    mov ebx, [esi+4100]\n    nop",
            disabled=DCACHE_ONLY)
    assert_pair(r, 1)
    assert 20 < r.gap(0, 3) - 2 < 40


def _set_walk(ways: int) -> str:
    """Read `ways` lines 4096 bytes apart (one cache set, §4), then the first again."""
    return "".join(f"    mov eax, [esi+{4096 * k}]\n    neg ecx\n" for k in range(ways)) + \
        "    mov eax, [esi]"


def test_cache_data__four_ways_with_lru_on_p55c():
    # P55C: 16 KB, 4-way: four lines of one set fit, so the fifth read (the first line
    # again) hits; with five lines the first was evicted (LRU) and misses again.
    r = run(_set_walk(4), disabled=DCACHE_ONLY)
    assert len(r.body_stalls("D-cache miss")) == 4
    r = run(_set_walk(5), disabled=DCACHE_ONLY)
    assert len(r.body_stalls("D-cache miss")) == 6


# ---------------------------------------------------------------------------------------
# cache.code [§1; A00 §7]
# ---------------------------------------------------------------------------------------

ICACHE_ONLY = frozenset({"cache.data", "branch.predict"})


def test_cache_code__first_fetch_misses():
    # Cold: the first instruction's line is not in the code cache: it issues at
    # `miss_clocks` = 20 with an "I-cache miss" stall; the second call has no miss.
    r = run("    nop\n    nop", disabled=ICACHE_ONLY)
    assert r[0].clock == 20 and only_stall(r[0], "I-cache miss").clocks == 20
    assert not run("    nop\n    nop", disabled=ICACHE_ONLY, warm=True).stalls()


def test_cache_code__one_miss_per_line():
    # 10 x `MOV EAX,imm` (5 bytes) + RET = 51 bytes from a page-aligned f: two 32-byte
    # lines, so two I-cache misses; the first costs the full 20 (decode had nothing ahead
    # of it), the second at most 20 (decode may run ahead of issue).
    r = run("    mov eax, 12345678h\n" * 10, disabled=ICACHE_ONLY)
    assert r.program.symbols["f"].value % 32 == 0
    misses = r.stalls("I-cache miss")
    assert len(misses) == 2
    assert misses[0].clocks == 20 and 0 < misses[1].clocks <= 20


# ---------------------------------------------------------------------------------------
# write_buffers [§1, §4; A00 §7; GPBB ch.20]
# ---------------------------------------------------------------------------------------

def _stores(n: int) -> str:
    # Different lines (36 bytes apart) and banks 0, 1, 2, ... so pairs have no conflict.
    return "".join(f"    mov [edi+{36 * k}], eax\n" for k in range(n))


def test_write_buffers__four_write_misses_then_wait():
    # P55C, cold data cache: every store misses and takes a write buffer for
    # `write_clocks` = 23. Stores 1/2 pair at 0, 3/4 at 1, the fifth finds all 4 buffers
    # busy until 0 + 23: it issues at 23 ("write buffers full", 21 clocks).
    r = run(_stores(5), disabled=DCACHE_ONLY)
    assert_pair(r, 0)
    assert_pair(r, 2)
    assert r.gap(0, 4) == 23
    assert only_stall(r[4], "write buffers full").clocks == 21
    assert not run(_stores(4), disabled=DCACHE_ONLY).body_stalls()


def test_write_buffers__busy_time_is_a_parameter():
    r = run(_stores(5), disabled=DCACHE_ONLY, options={"write_clocks": 10})
    assert r.gap(0, 4) == 10


# ---------------------------------------------------------------------------------------
# x87.latency [§7, §8.2; A00 §24, §28.2; GPBB ch.63]
# ---------------------------------------------------------------------------------------

LOAD3 = "    fld val\n    fld val\n    fld val\n"


def test_x87_latency__fadd_latency_three_pipelined():
    # Dependent: the second FADD reads the first's ST(0): 3 clocks apart ("latency" 2).
    # Independent (results in ST(1) and ST(2)): one per clock.
    r = run(LOAD3 + "    fadd st, st(1)\n    fadd st, st(1)")
    assert r.gap(3, 4) == 3 and only_stall(r[4], "latency").clocks == 2
    r = run(LOAD3 + "    fadd st(1), st\n    fadd st(2), st")
    assert r.gap(3, 4) == 1 and not r[4].stalls


def test_x87_latency__fmul_not_in_the_clock_after_an_fmul():
    # Two independent FMULs: the second waits one clock ("FPU busy") [§7].
    r = run(LOAD3 + "    fmul st(1), st\n    fmul st(2), st")
    assert r.gap(3, 4) == 2
    assert only_stall(r[4], "FPU busy").clocks == 1


def test_x87_latency__fdiv_overlaps_integer_but_only_two_clocks_of_fp():
    # FDIV (64-bit precision: 39 clocks): an integer instruction issues the next clock; an
    # independent FP instruction only in the last 2 clocks: at 39 - 2 = 37.
    r = run(LOAD3 + "    fdiv st(1), st\n    neg eax")
    assert r.gap(3, 4) == 1
    r = run(LOAD3 + "    fdiv st(1), st\n    fadd st(2), st")
    assert r.gap(3, 4) == 37


def test_x87_latency__fdiv_follows_precision_control():
    # §7: FDIV 19/33/39 clocks for 24/53/64-bit precision (CW bits 8-9). With cw24 loaded
    # the next FP instruction can start at 19 - 2 = 17 after the FDIV.
    r = run("    fldcw cw24\n" + LOAD3 + "    fdiv st(1), st\n    fadd st(2), st")
    assert r.gap(4, 5) == 17


def test_x87_latency__a_divide_waits_for_the_previous_divide():
    # Two independent FDIVs (64-bit precision): the second starts in the last clock of the
    # first, at 38, not at 37 like other FP instructions (P54C measurements: FDIV32 T 18 =
    # L - 1, FDIV64 32 = 33 - 1, FSQRT 69 = 70 - 1).
    r = run(LOAD3 + "    fdiv st(1), st\n    fdiv st(2), st")
    assert r.gap(3, 4) == 38 and r.stall_clocks("FPU busy") == 37
    assert "divider" in r[4].stalls[-1].detail


def test_x87_latency__zero_dividend_and_radicand_finish_early():
    # P54C measurements (docs/data/, lines 587, 594): FDIV with a zero dividend takes 6
    # clocks, FSQRT of zero 4. FLDZ 0-1, FLD 2, FDIV ST(1),ST at 3 (0 / 1.5): the FADD that
    # reads its result issues at 3 + 6; FSQRT of that zero at t, the next FSQRT at t + 4.
    r = run("    fldz\n    fld val\n    fdiv st(1), st\n    fadd st, st(1)")
    assert r.gap(2, 3) == 6
    r = run("    fldz\n    fsqrt\n    fsqrt")
    assert r.gap(1, 2) == 4
    r = run("    fld val\n    fsqrt\n    fsqrt")  # non-zero: 70
    assert r.gap(1, 2) == 70


# FSIN/FCOS by argument (x87.latency) [docs/timing-rules.md#x87.latency, finding 17; A00
# §28.2; P54C-M 600-622]: clocks by the argument x = k pi/2 + r. Each is timed by the
# FSIN/FCOS after it, which reads its result, so the gap is the first one's clocks.
_REAL4 = {"0.125": "3E000000h", "0.5": "3F000000h"}


@pytest.mark.parametrize("load, clocks", [
    ("fldz", 16),  # zero finishes early (P54C-M 600)
    ("0.125", 65),  # |x| <= pi/4, |r| < 1/4: Agner's minimum
    ("0.5", 65 + 18),  # |r| >= 1/4: 18 more
    ("fldpi", 65 + 7),  # reduced (pi = 2 pi/2 + a hair): 7 more
    ("fld1", 65 + 7 + 18),  # reduced to 1 - pi/2 = -0.57: both
])
@pytest.mark.parametrize("op", ["fsin", "fcos"])
def test_x87_trig__clocks_follow_the_argument(op: str, load: str, clocks: int):
    if load in _REAL4:
        load = f"mov dword ptr [buf], {_REAL4[load]}\n    fld dword ptr [buf]"
    if op == "fcos" and clocks == 16:
        clocks = 18  # FCOS of zero (P54C-M 613)
    body = f"    {load}\n    {op}\n    {op}"
    for cpu in ("p55c", "p54c"):
        r = run(body, cpu=cpu)
        first = next(i for i in range(len(r.timeline.issues)) if r[i].instr.mnemonic == op)
        assert r.gap(first, first + 1) == clocks, cpu


def test_x87_trig__last_two_clocks_overlap_integer_instructions():
    # Agner's i-ov 2 [A00 §28.2]: the NEG after an FSIN of 0.125 (65 clocks) issues at 63.
    r = run("    mov dword ptr [buf], 3E000000h\n    fld dword ptr [buf]\n    fsin\n"
            "    neg eax")
    assert r.gap(2, 3) == 63


def test_x87_latency__fdiv_does_not_overlap_integer_multiply():
    # §7 [A00 §28.2, GPBB ch.63]: FDIV's trailing clocks overlap integer instructions, but
    # not integer MUL/IMUL (they use the FP multiplier): IMUL waits for the FDIV (39).
    r = run(LOAD3 + "    fdiv st(1), st\n    imul eax, ebx")
    assert r.gap(3, 4) >= 38


def test_x87_latency__fnstsw_wait_filled_by_integer_instructions():
    # §7 [A00 §26.7, §28.2 note q]: FNSTSW = 2 + a 4-clock wait after any FP instruction,
    # which integer instructions can fill. FLD, then four 1-clock NEGs: the wait is over,
    # FNSTSW takes 2.
    r = run("    fld val\n" + "    neg eax\n" * 4 + "    fnstsw ax\n    neg ecx")
    assert r.gap(5, 6) == 2


def test_x87_latency__fixed_costs():
    # §7/§8.2, each between two integer NEGs or timed to the next one: FILD 3 of which the
    # last 2 overlap (next integer at +1), FISTP 6 (no overlap), FLDCW 8 (A00; a
    # parameter, 7 per GPBB/MAME), FNSTCW 2, FST m64 2.
    assert run("    fild dword ptr [esi]\n    neg eax").gap(0, 1) == 1
    assert run("    fld val\n    neg ecx\n    fistp dword ptr [edi]\n    neg eax").gap(2, 3) == 6
    assert run("    fldcw cw64\n    neg eax").gap(0, 1) == 8
    assert run("    fldcw cw64\n    neg eax", options={"fldcw_clocks": 7}).gap(0, 1) == 7
    assert run("    fnstcw word ptr [edi]\n    neg eax").gap(0, 1) == 2
    assert run("    fld val\n    neg ecx\n    fst qword ptr [edi]\n    neg eax").gap(2, 3) == 2


def test_x87_latency__fild_result_after_three_clocks():
    # FILD latency 3: the FADD that reads its result issues 3 clocks after it.
    r = run("    fld val\n    fild dword ptr [esi]\n    fadd st, st(1)")
    assert r.gap(1, 2) == 3


# ---------------------------------------------------------------------------------------
# x87.fxch [§7; A00 §24; GPBB ch.63]
# ---------------------------------------------------------------------------------------

def test_x87_fxch__pairs_after_fld_and_is_free():
    # FLD / FXCH pair (FXCH in V) and cost the FLD's 1 clock when an FP instruction follows.
    r = run("    fld val\n    fld val\n    fxch st(1)\n    fadd st, st(1)")
    assert_pair(r, 1)
    assert r.gap(1, 3) == 1


@pytest.mark.parametrize("u", ["fadd st, st(1)", "fsub st, st(1)", "fmul st, st(1)",
                               "fdiv st, st(1)", "fcom st(1)", "fchs", "fabs", "fld val"])
def test_x87_fxch__partners(u: str):
    # The FX instructions FLD, FADD, FSUB, FMUL, FDIV, FCOM, FCHS, FABS pair with FXCH.
    r = run(f"    fld val\n    fld val\n    {u}\n    fxch st(1)\n    fld val")
    assert_pair(r, 2)


@pytest.mark.parametrize("u", ["fild dword ptr [esi]", "fst st(2)", "fistp dword ptr [edi]"])
def test_x87_fxch__other_fp_instructions_do_not_pair(u: str):
    r = run(f"    fld val\n    fld val\n    {u}\n    fxch st(1)\n    fld val")
    assert_alone(r, 2, "FXCH")


def test_x87_fxch__unpaired_fxch_takes_a_clock():
    # After an integer instruction FXCH cannot pair: it takes 1 clock [A00 FMUL example,
    # "clock 10 (not paired)"]: FXCH 3, NEG ECX 4.
    r = run("    fld val\n    fld val\n    neg eax\n    fxch st(1)\n    neg ecx")
    assert r[3].partner is None and r.gap(3, 4) == 1


def test_x87_fxch__imperfect_when_not_followed_by_fp():
    # FADD / FXCH pair at 2. Followed by an FP instruction: the next issues at 3; followed by
    # an integer one the pair is imperfect and costs an extra clock: at 4 [§2.5 item 6].
    r = run("    fld val\n    fld val\n    fadd st, st(1)\n    fxch st(1)\n    fld val")
    assert r.gap(2, 4) == 1
    r = run("    fld val\n    fld val\n    fadd st, st(1)\n    fxch st(1)\n    neg eax")
    assert_pair(r, 2)
    assert r.gap(2, 4) == 2


def test_x87_fxch__never_waits_for_the_registers_it_swaps_when_alone():
    # FXCH is a register rename done at decode: it never waits for a value [§7; A00 §24
    # "FXCH ... never stalls"]. FLD 0, FLD 1, FMUL 2 (result at 5), NEG 3, FXCH 4 (alone,
    # ST(0) still pending: no wait), NEG ECX 5.
    r = run("    fld val\n    fld val\n    fmul st, st(1)\n    neg eax\n    fxch st(1)\n"
            "    neg ecx")
    assert r.gap(3, 4) == 1 and not r[4].stalls
    assert r.gap(4, 5) == 1


def test_x87_fxch__never_waits_for_the_registers_it_swaps_when_paired():
    # FLD 0, FADD [m] 1 (result at 4), FLD 2, FADD [m] 3 + FXCH ST(1) paired at 3 although both
    # registers it swaps are pending (A00 §24's three-chain example pairs every FXCH so).
    r = run("    fld val\n    fadd val\n    fld val\n    fadd val\n    fxch st(1)\n"
            "    fadd val")
    assert_pair(r, 3)
    assert r.gap(2, 3) == 1 and not r[3].stalls and not r[4].stalls


def test_x87_fxch__swaps_the_pending_results():
    # FMUL ST(0) at 2 (result at 5), FXCH ST(1) paired: the pending result moves to ST(1).
    # FADD ST(2),ST(0) then reads the old ST(1) (ready) and issues at 3, not 5.
    r = run(LOAD3 + "    fmul st, st(2)\n    fxch st(1)\n    fadd st(2), st")
    assert_pair(r, 3)
    assert r.gap(3, 5) == 1


# ---------------------------------------------------------------------------------------
# transition.mmx_fp [§6; A00 §27.4]
# ---------------------------------------------------------------------------------------

def test_transition_mmx_fp__first_fp_after_emms_costs_58():
    # EMMS 0 (1 clock), FLD 1 + 58 = 59 with a 58-clock "transition" stall.
    r = run("    paddb mm0, mm1\n    emms\n    fld val")
    assert r.gap(1, 2) == 59
    assert only_stall(r[2], "transition").clocks == 58


def test_transition_mmx_fp__first_mmx_after_fp_costs_38():
    # FLD 0, FSTP ST(0) 1, PADDB 2 + 38 = 40.
    r = run("    fld val\n    fstp st(0)\n    paddb mm0, mm1")
    assert r.gap(1, 2) == 39
    assert only_stall(r[2], "transition").clocks == 38


def test_transition_mmx_fp__no_penalty_for_mmx_after_emms_or_mmx_after_mmx():
    # "No penalty for MMX after EMMS on PMMX" [§6].
    r = run("    paddb mm0, mm1\n    emms\n    paddb mm2, mm3")
    assert not r.stalls("transition")


# ---------------------------------------------------------------------------------------

def test_every_rule_has_a_test():
    names = [n for n in dir(sys.modules[__name__]) if n.startswith("test_")]
    missing = [rule for rule in RULES
               if not any(n.startswith(f"test_{rule.replace('.', '_')}__") for n in names)]
    assert missing == []


def test_options_reject_unknown_rules():
    # `--no RULE` with a typo is the user's error, with a suggestion.
    from pentsim.masm.errors import PentsimError
    with pytest.raises(PentsimError, match="unknown timing rule agy"):
        Options(disabled=frozenset({"agy"}))


def test_x87_trig__arguments_outside_the_rule_take_the_table_class():
    # NaN, infinity and |x| >= 2**63 (FSIN/FCOS leave them, C2 set) get no note: the table's
    # 65. The sign does not matter: -pi is reduced like pi; -0 is a zero; a denormal is small.
    from pentsim.timing.operands import TRIG_REDUCED, ZERO, trig_note
    pi = 0x4000_C90FDAA22168C235
    assert trig_note(pi) == trig_note(pi | 1 << 79) == TRIG_REDUCED
    assert trig_note(1 << 79) == ZERO and trig_note(1) == 0
    assert trig_note(0x7FFF_C000000000000000) == trig_note(0x7FFF_8000000000000000) == 0
    assert trig_note((16383 + 63) << 64 | 1 << 63) == 0  # 2**63
    assert trig_note((16383 + 62) << 64 | 1 << 63) & TRIG_REDUCED  # 2**62 is reduced
