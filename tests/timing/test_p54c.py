"""The P54C configuration (`Options(cpu="p54c")`, the Pentium without MMX).

It exists so that the many published P5 examples (Abrash's Black Book, Agner's PPlain
figures) can check the rules the two CPUs share, and it applies the documented differences:
every prefix (and 0Fh, except on near Jcc) costs a decode clock and makes the instruction
U-only; a pair forms on first execution only after a 1-byte instruction; 8 KB 2-way caches;
2 write buffers; the P5 BTB (2-bit counters, new entries strongly taken, state 0 = no entry,
no return stack) with Jcc mispredict totals 4 (U) / 5 (V). Sources: §1, §2.3 rule 7, §2.4,
§2.6, §5.1-5.2 (docs/timing-rules.md#section-map); A00 §8, §12, §22.1; GPBB ch.19-21.

Unless a test is about first execution, it times the second call (`warm=True`), because
on the P54C the first execution of most pairs cannot pair at all (§2.6). Caches and branch
prediction are off (`QUIET`) unless the test is about them.
"""

from __future__ import annotations

import pytest

from pentsim.masm.errors import PentsimError
from pentsim.timing import Options, P55CModel
from tests.timing import (
    CACHES,
    Run,
    assert_alone,
    assert_pair,
    body_line,
    build,
    only_stall,
    run,
)

DCACHE_ONLY = frozenset({"cache.code", "branch.predict"})


def p5(body: str, **kw) -> Run:
    kw.setdefault("warm", True)
    return run(body, cpu="p54c", **kw)


# ---------------------------------------------------------------------------------------
# prefixes: U only, +1 decode clock each, 0Fh free only on near Jcc
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("instr", ["mov ax, bx", "mov eax, es:[esi]"])
def test_prefixed_instructions_pair_only_in_u(instr: str):
    # §2.3 rule 7 / IDB: on the P5 a prefixed instruction goes only in U (66h included, unlike
    # the P55C); in U it pairs with a following NOP.
    assert_alone(p5(f"    nop\n    {instr}"), 0, "prefix")
    assert_pair(p5(f"    {instr}\n    nop"), 0)


def _gap(body: str, **kw) -> int:
    return p5(f"    neg ecx\n    {body}\n    neg edx", **kw).gap(0, 2)


@pytest.mark.parametrize("prefixed, plain", [("mov ax, bx", "mov eax, ebx"),
                                             ("mov eax, es:[esi]", "mov eax, [esi]")])
def test_each_prefix_costs_one_decode_clock(prefixed: str, plain: str):
    # §2.4: PPlain, 1 clock per prefix; after a 1-clock NEG nothing hides it.
    assert _gap(prefixed) - _gap(plain) == 1


def test_0f_costs_a_clock_except_on_near_jcc():
    # MOVZX (0F B6, 3 clocks) after a 1-clock NEG: 1 + 1 + 3 on the P54C, 1 + 3 on the P55C.
    assert _gap("movzx eax, bl") == 5
    assert run("    neg ecx\n    movzx eax, bl\n    neg edx").gap(0, 2) == 4


def test_near_jcc_pairs_in_v_with_its_0f_free():
    # `CMP EAX,1 / JNE far` with a near (0F 85) JNE: pairs in V, and no decode clock for the
    # 0Fh: the target issues 1 clock later (predicted: prediction is off).
    skipped = "    mov eax, 12345678h\n" * 30
    r = p5(f"    cmp eax, 1\n    jne far_l\n{skipped}far_l: nop")
    assert r[1].instr.encoding[:2] == b"\x0f\x85"
    assert_pair(r, 0)
    assert r.gap(0, 2) == 1 and not r[2].stalls


def test_0f_of_setnz_is_hidden_by_a_two_clock_instruction():
    # A00 §12: in `CMP DWORD PTR [EBX],0 / MOV EAX,0 / SETNZ AL` the 0Fh of SETNZ is decoded
    # during the 2nd clock of the CMP: no decode stall. After the 1-clock `TEST ECX,ECX /
    # MOV EAX,0` pair it costs its clock: SETNZ waits 1 ("prefix decode").
    r = p5("    cmp dword ptr [ebx], 0\n    mov eax, 0\n    setnz al")
    assert_pair(r, 0)
    assert r.gap(0, 2) == 2 and not r[2].stalls
    r = p5("    test ecx, ecx\n    mov eax, 0\n    setnz al")
    assert_pair(r, 0)
    assert r.gap(0, 2) == 2 and only_stall(r[2], "prefix decode").clocks == 1


def test_prefix_hidden_after_a_multi_clock_instruction():
    # §2.4 / §12 item 5 (shadowing): an N-clock instruction hides N-1 prefixes that follow:
    # after the 2-clock `ADD EAX,[ESI]` the 66h of `MOV AX,BX` is free; after the 1-clock
    # `ADD EAX,EBX` it costs 1.
    r = p5("    add eax, [esi]\n    mov cx, bx")
    assert r.gap(0, 1) == 2 and not r[1].stalls
    r = p5("    add eax, ebx\n    mov cx, bx")
    assert r.gap(0, 1) == 2 and only_stall(r[1], "prefix decode").clocks == 1
    r = p5("    mul ebx\n    mov cx, bx")
    assert r.gap(0, 1) == 9 and not r[1].stalls


# ---------------------------------------------------------------------------------------
# first execution [§2.6; A00 §8; GPBB ch.20; MS rule 7]
# ---------------------------------------------------------------------------------------

def test_first_execution_pairs_only_after_a_one_byte_instruction():
    cold = {"warm": False}
    assert_alone(p5("    mov ebx, eax\n    mov ecx, eax", **cold), 0, "first execution")
    for one_byte, cleanup in (("inc ebx", ""), ("push eax", "add esp, 4"),
                              ("pop ebx", "sub esp, 4"), ("nop", "")):
        r = p5(f"    {one_byte}\n    mov ecx, edx\n    {cleanup}", **cold)
        assert r[0].instr.length == 1
        assert_pair(r, 0)
    assert_pair(p5("    mov ebx, eax\n    mov ecx, eax"), 0)  # second execution


def test_first_execution_within_one_call_counts_per_instruction():
    # A loop: the first iteration runs `MOV EBX,EAX / MOV EDX,EAX` unpaired, the second
    # pairs them (the instruction lengths are now marked).
    body = "    mov ecx, 2\ntop:\n    mov ebx, eax\n    mov edx, eax\n    dec ecx\n    jnz top"
    r = p5(body, warm=False)
    first, second = r.step_of("mov ebx"), r.step_of("mov ebx", 1)
    assert r[first].partner is None
    assert r[second].partner == second + 1


# ---------------------------------------------------------------------------------------
# caches: 8 KB 2-way; 2 write buffers [§1; A00 §7; GPBB ch.19]
# ---------------------------------------------------------------------------------------

def _set_walk(lines: int) -> str:
    """Read `lines` lines 4096 bytes apart (one set on both CPUs), then the first again."""
    return "".join(f"    mov eax, [esi+{4096 * k}]\n    neg ecx\n" for k in range(lines)) + \
        "    mov eax, [esi]"


@pytest.mark.parametrize("lines, cpu, misses", [(2, "p54c", 2), (3, "p54c", 4),
                                                (3, "p55c", 3)])
def test_data_cache_is_two_way(lines: int, cpu: str, misses: int):
    # P54C 2-way: two lines of a set stay (the re-read hits), a third evicts the first (the
    # re-read misses). P55C 4-way keeps three. Cold call; the final RET's stack read is
    # not counted.
    r = run(_set_walk(lines), cpu=cpu, disabled=DCACHE_ONLY)
    assert len(r.body_stalls("D-cache miss")) == misses


def test_cache_size_and_ways_per_cpu():
    # The geometry itself: P54C 8 KB 2-way (128 sets), P55C 16 KB 4-way (128 sets).
    program = build("    nop")
    for cpu, ways in (("p54c", 2), ("p55c", 4)):
        model = P55CModel(program, Options(cpu=cpu))
        for cache in (model.dcache, model.icache):
            assert (cache.ways, cache.sets) == (ways, 128)


def test_two_write_buffers():
    # Cold data cache, first execution (no pairs: the stores are 3 bytes): stores at 0 and 1
    # take the 2 buffers for `write_clocks` (set to 23 here) each; the third, due at 2,
    # waits until 0 + 23.
    body = "".join(f"    mov [edi+{36 * k}], eax\n" for k in range(3))
    r = run(body, cpu="p54c", disabled=DCACHE_ONLY, options={"write_clocks": 23})
    assert r.gap(0, 1) == 1 and r.gap(0, 2) == 23
    assert only_stall(r[2], "write buffers full").clocks == 21


# ---------------------------------------------------------------------------------------
# P5 BTB and mispredict costs [§5.1-5.2; A00 §22.1; GPBB ch.19/21]
# ---------------------------------------------------------------------------------------

def test_mispredicted_jcc_totals_four_in_u_and_five_in_v():
    # Abrash measured 4 cycles in U and 5 in V for a mispredicted Jcc (penalty 3 / 4, A00).
    # Cold, taken Jcc without a BTB entry (predicted not taken). In V: `DEC EAX / JNZ`
    # (EAX = 0 -> -1: taken), DEC being 1 byte so that it pairs on first execution.
    r = p5("    dec eax\n    jnz l1\n    nop\nl1: nop", warm=False, disabled=CACHES)
    assert r[1].pipe == "V"
    assert r.gap(0, 2) == 5 and only_stall(r[2], "mispredict").clocks == 4
    r = p5("    cmp eax, eax\n    cdq\n    je l1\n    nop\nl1: nop", warm=False,
           disabled=CACHES)
    assert r[2].pipe == "U"
    assert r.gap(2, 3) == 4 and only_stall(r[3], "mispredict").clocks == 3


def test_mispredicted_jmp_totals_three():
    # GPBB ch.19/21 (§5.1, §12 item 2): a mispredicted JMP or CALL on the P5 takes 3 clocks
    # in total: the target issues 3 clocks after the NOP/JMP pair.
    r = p5("    nop\n    jmp l1\n    nop\nl1: nop", warm=False, disabled=CACHES)
    assert r.gap(0, 2) == 3


def test_no_return_stack():
    # No RSB on the P5: a RET is predicted through the BTB, so on a cold call it mispredicts
    # (the P55C's return stack predicts it). RETN is 2 clocks predicted, 5 mispredicted
    # (A00 §28.1): penalty 3.
    rets = [s for s in p5("    call s", tail="s: ret", warm=False, disabled=CACHES)
            .stalls("mispredict") if "RET" in s.detail]
    assert [s.clocks for s in rets] == [3]
    assert not [s for s in run("    call s", tail="s: ret", disabled=CACHES)
                .stalls("mispredict") if "RET" in s.detail]


def _pattern_loop(jump: str, iterations: int = 40) -> str:
    """A loop of > 4 pairs whose inner `jump` depends on ECX mod 4; the inner branch jumps
    over one NOP."""
    return (f"    mov ecx, {iterations}\ntop:\n    test ecx, 3\n    {jump} skip\n    nop\n"
            "skip:\n" + "    nop\n" * 6 + "    dec ecx\n    jnz top")


def _mispredicts_per_period(r: Run, line: int, skip: int = 8) -> float:
    """Mispredicts of the branch on `line` per 4 executions, after the first `skip`."""
    steps = [k for k, i in enumerate(r.issues) if i.instr.loc.line == line][skip:]
    missed = sum(1 for k in steps for s in r[k + 1].stalls
                 if s.reason == "mispredict" and f"line {line}" in s.detail)
    return 4 * missed / len(steps)


def test_p5_btb_mispredicts_mostly_not_taken_branches_three_times_per_period():
    # §5.2: state 0 = no entry, a taken branch enters in state 3. Pattern T N N N (JZ taken
    # when ECX mod 4 = 0): T mispredicts (no entry) -> 3; N mispredicts -> 2; N mispredicts
    # -> 1; N right -> 0 = entry gone. 3 mispredicts every 4 executions.
    r = p5(_pattern_loop("jz"), warm=False, disabled=CACHES)
    assert _mispredicts_per_period(r, body_line(3)) == 3


def test_p5_btb_mispredicts_mostly_taken_branches_once_per_period():
    # Pattern N T T T (JNZ): N mispredicts (3 -> 2), T right (2 -> 3), T, T right: 1 in 4,
    # "a branch that is usually not taken mispredicts about 3x as often" as this one.
    r = p5(_pattern_loop("jnz"), warm=False, disabled=CACHES)
    assert _mispredicts_per_period(r, body_line(3)) == 1


def test_p5_btb_alternating_branch_mispredicts_half():
    # §5.2: "Alternating taken/not-taken gives 50% mispredicts": from state 3, N wrong (2),
    # T right (3), N wrong, ... The JZ on `TEST ECX,1` alternates.
    body = _pattern_loop("jz").replace("test ecx, 3", "test ecx, 1")
    r = p5(body, warm=False, disabled=CACHES)
    assert _mispredicts_per_period(r, body_line(3)) == 2


# ---------------------------------------------------------------------------------------
# shared rules, checked with the P5 examples the reference quotes
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("body, step, register", [
    ("add ebx, 4\nmov eax, [ebx]", 1, "EBX"),  # A00 §9
    ("add esp, 4\npop esi\nsub esp, 8", 1, "ESP"),
    ("mov ebp, esp\nneg eax\nmov esp, ebp", 3, "ESP"),  # MOV ESP,EBP / RET
    ("inc esi\nlea eax, [ebx+4*esi]", 1, "ESI"),
    ("and ebx, ebx\nmov eax, [ebx]", 1, "EBX"),  # GPBB ch.19: AND counts as a write
    ("push ebx\npush ebx\npush ebx\ncall s\npop eax", 5, "ESP"),  # RET 8 / POP EAX
])
def test_agi_examples_on_the_p5(body: str, step: int, register: str):
    r = p5(body, tail="s: ret 8")
    stall = only_stall(r[step], "AGI")
    assert stall.clocks == 1 and stall.detail.startswith(f"{register} forms this one's address")


@pytest.mark.parametrize("body", ["mov eax, [ebx+4]\nadd ebx, 4", "test ebx, ebx\nmov eax, [ebx]",
                                  "pop eax\npop esi\nsub esp, 8"])
def test_no_agi_examples_on_the_p5(body: str):
    # A00 §9, GPBB ch.19 (`TEST EBX,EBX` does not write EBX): pairs, no stall.
    r = p5(body)
    assert_pair(r, 0)
    assert not r[0].stalls and not r[1].stalls


@pytest.mark.parametrize("body", ["push eax\npush ebx\nadd esp, 8",
                                  "push eax\ncall s\nadd esp, 4", "pop eax\npop ebx\nsub esp, 8"])
def test_push_pop_pairs_even_on_first_execution(body: str):
    # §2.3 rule 6, IDB "pairs of pushes or pops"; PUSH/POP are 1 byte, so the first-time
    # rule allows the pair on the very first execution.
    assert_pair(p5(body, warm=False, tail="s: ret"), 0)


def test_abrash_and_m_and_m_is_five_and_test_eax_imm_pairs():
    # GPBB ch.20: two paired memory-destination ANDs take 5 cycles; GPBB Table 20.1: TEST
    # EAX,imm is pairable.
    r = p5("    and [esi], eax\n    and [esi+8], ecx\n    nop")
    assert_pair(r, 0)
    assert r.gap(0, 2) == 5
    assert_pair(p5("    nop\n    test eax, 256"), 0)


def test_abrash_misaligned_dword_costs_three():
    # GPBB ch.19: `mov ebx,3 ... mov eax,[ebx]` (a dword at an address = 3 mod 4): 3 cycles.
    base = build("    nop").symbols["buf"].value
    r = p5("    neg ecx\n    mov eax, [ebx]\n    neg edx", regs={"ebx": base + 3})
    assert r.gap(0, 2) == 5 and only_stall(r[1], "misaligned").clocks == 3


def test_classes_and_dependencies_are_shared():
    # A few micro-checks (§11) on the P5: RAW, WAR, partial register, flags + Jcc, ADC only
    # in U.
    assert_alone(p5("    mov eax, ebx\n    mov ecx, eax"), 0, "RAW EAX")
    assert_pair(p5("    mov ebx, eax\n    mov eax, 2"), 0)
    assert_alone(p5("    mov al, bl\n    mov ah, 0"), 0, "EAX")
    assert_pair(p5("    cmp eax, 2\n    ja l1\nl1: nop"), 0)
    assert_alone(p5("    nop\n    adc eax, 0"), 0, "only in U")


def test_no_mmx_on_the_p54c():
    with pytest.raises(PentsimError, match="P54C has no MMX"):
        run("    paddb mm0, mm1", cpu="p54c")
