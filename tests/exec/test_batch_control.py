"""Lanes that go different ways: divergent loops and branches, indirect jumps, a lane that
faults while the others finish, step limits, and random programs; each batch against the
scalar engine lane by lane (tests/exec/lanes_check.py). And a mutant of one lane operation
makes these comparisons fail.
"""

from __future__ import annotations

import random

import numpy as np
import pytest

from pentsim.exec import lane_compile, lane_mmx
from pentsim.exec.batch import Batch
from pentsim.masm import assemble_text
from pentsim.masm.errors import PentsimError
from tests.exec.lanes_check import Lane, run_both

HEAD = ".586\n.MMX\n.MODEL FLAT\n.DATA\n"


def _program(data: str, code: str):
    return assemble_text(HEAD + data + "\n.CODE\n" + code + "\nEND\n", "lanes.asm")


def _check(program, entry, lanes, **kw):
    outcome = run_both(program, entry, lanes, **kw)
    assert not outcome.differences, outcome.report()
    return outcome


LOOPS = _program("buf DD 64 DUP(0)", """
f PROC
    mov ecx, [esp+4]
    xor eax, eax
    mov esi, OFFSET buf
outer:
    mov edx, ecx
    and edx, 3
    inc edx
inner:
    add eax, edx
    mov [esi], eax
    add esi, 4
    dec edx
    jnz inner
    sub esi, 4
    dec ecx
    jnz outer
    ret
f ENDP
""")


def test_loops_of_different_trip_counts():
    lanes = [Lane(args=[n]) for n in [1, 2, 3, 7, 1, 12, 5, 5, 9, 2, 4, 11]]
    outcome = _check(LOOPS, "f", lanes)
    assert len(set(outcome.result.steps.tolist())) > 5
    assert outcome.batch.divergences > 0


BRANCHES = _program("table DD case0, case1, case2, case3\nout DD 4 DUP(0)", """
helper PROC
    imul eax, eax, 3
    test eax, 4
    jz helper_even
    xor eax, 55h
helper_even:
    ret
helper ENDP
f PROC
    mov eax, [esp+4]
    mov ebx, eax
    cmp eax, 10
    jl small
    call helper
    jmp joined
small:
    neg eax
    cmp eax, -5
    jg joined
    call helper
joined:
    mov ecx, ebx
    and ecx, 3
    jmp DWORD PTR table[ecx*4]
case0:
    add eax, 100
    jmp done
case1:
    call helper
case2:
    shl eax, 2
    jmp done
case3:
    mov edx, OFFSET helper
    call edx
done:
    mov out, eax
    mov out+4, ebx
    ret
f ENDP
""")


def test_data_dependent_branches_calls_and_indirect_jumps():
    lanes = [Lane(args=[v]) for v in range(-12, 20)]
    outcome = _check(BRANCHES, "f", lanes)
    assert outcome.batch.divergences > 3 and outcome.batch.scalar_steps == 0


READ = _program("buf DD 1, 2, 3, 4", """
f PROC
    mov esi, [esp+4]
    mov eax, [esi]
    movq mm0, [esi]
    paddw mm0, mm0
    movq [esi], mm0
    emms
    ret
f ENDP
g PROC
    mov eax, [esp+4]
    xor edx, edx
    mov ecx, [esp+8]
    div ecx
    ret
g ENDP
h PROC
    push DWORD PTR [esp+4]
    ret
h ENDP
""")


def test_a_lane_that_faults_while_the_others_finish():
    buf = READ.symbols["buf"].value
    pointers = [buf, buf + 8, buf + 12, buf + 4, buf, 0x12345678, buf + 8, buf]
    outcome = _check(READ, "f", [Lane(args=[p]) for p in pointers])
    faults = outcome.result.faults
    assert set(faults) == {2, 5}  # buf+12: the qword runs past the end; 0x12345678: nowhere
    assert "[lane 5]" in faults[5].render() and "read of 4 byte(s)" in faults[5].render()
    assert "movq" in faults[2].render() and faults[2].lane == 2
    with pytest.raises(type(faults[2]), match=r"\[lane 2\]"):
        outcome.result.raise_first()


def test_divide_error_and_a_bad_return_in_one_lane():
    _check(READ, "g", [Lane(args=[a, b]) for a, b in [(7, 2), (9, 0), (100, 7), (5, 0)]])
    code = READ.symbols["f"].value
    _check(READ, "h", [Lane(args=[a]) for a in [code, code + 1, code, 0xFFFFFFF0]])


@pytest.mark.parametrize("limit", [0, 1, 30, 57, 58, 140, 1000])
def test_max_steps_per_lane(limit):
    lanes = [Lane(args=[n]) for n in [1, 2, 3, 7, 1, 12, 5, 9]]
    outcome = _check(LOOPS, "f", lanes, max_steps=limit)
    if limit == 58:  # one lane takes exactly 58 steps: it returns, as in the scalar engine
        assert 58 in outcome.result.steps.tolist()


# ---- random programs -----------------------------------------------------------------------

_R32 = ("eax", "ebx", "edx", "edi")
_R8 = ("al", "bl", "dl", "ah", "bh", "dh")
_R16 = ("ax", "bx", "dx", "di")
_ALU = ("add", "sub", "and", "or", "xor", "cmp", "adc", "sbb", "test")
_SHIFT = ("shl", "shr", "sar", "rol", "ror", "rcl", "rcr")
_MMX = ("paddw", "psubusb", "pmulhw", "pmaddwd", "packssdw", "punpcklbw", "pcmpgtw", "pand",
        "pxor", "paddsw", "punpckhdq", "pmullw", "packuswb", "psubd")
_CC = ("e", "ne", "b", "ae", "l", "ge", "le", "g", "s", "ns", "a", "be", "o", "p")


def _instruction(rng: random.Random, labels: list[str]) -> list[str]:
    r, r2 = rng.choice(_R32), rng.choice(_R32)
    pick = rng.randrange(16)
    if pick == 0:
        return [f"{rng.choice(_ALU)} {r}, {r2}"]
    if pick == 1:
        return [f"{rng.choice(_ALU)} {rng.choice(_R8)}, {rng.randrange(256)}"]
    if pick == 2:
        return [f"{rng.choice(_ALU)} {rng.choice(_R16)}, {rng.choice(_R16)}"]
    if pick == 3:
        return [f"{rng.choice(('inc', 'dec', 'neg', 'not'))} {rng.choice(_R32 + _R8)}"]
    if pick == 4:
        count = rng.choice(("1", str(rng.randrange(32)), "cl"))
        return [f"mov ecx, {r2}" if count == "cl" else "nop",
                f"{rng.choice(_SHIFT)} {rng.choice(_R32 + _R16)}, {count}"]
    if pick == 5:
        return ["mov esi, " + r, "and esi, 0F8h", f"mov {r2}, DWORD PTR buf[esi]"]
    if pick == 6:
        op = rng.choice(_ALU[:5])
        return ["mov esi, " + r, "and esi, 0FCh", f"{op} DWORD PTR buf[esi], {r2}"]
    if pick == 7:
        mm, mm2 = rng.randrange(4), rng.randrange(4)
        return [f"movd mm{mm}, {r}", f"{rng.choice(_MMX)} mm{mm2}, mm{mm}",
                f"movd {r2}, mm{mm2}"]
    if pick == 8:
        mm, op = rng.randrange(4), rng.choice(_MMX)
        size = "DWORD" if op.startswith("punpckl") else "QWORD"  # PUNPCKL* read m32
        return ["mov esi, " + r, "and esi, 0F8h", f"{op} mm{mm}, {size} PTR buf[esi]",
                f"psrlw mm{mm}, {rng.randrange(20)}", f"movq QWORD PTR buf[esi], mm{mm}"]
    if pick == 9:
        return [f"imul {r}, {r2}", f"movzx {r2}, {rng.choice(_R8)}"]
    if pick == 10:
        return [f"set{rng.choice(_CC)} {rng.choice(_R8)}", f"movsx {r}, {rng.choice(_R16)}"]
    if pick == 11:  # a forward branch over a block: divergence and reconvergence
        label = f"skip{len(labels)}"
        labels.append(label)
        body = _instruction(rng, labels) + _instruction(rng, labels)
        return [f"cmp {r}, {rng.randrange(-50, 50)}", f"j{rng.choice(_CC)} {label}",
                *body, f"{label}:"]
    if pick == 12:  # a loop with a data-dependent trip count
        label = f"loop{len(labels)}"
        labels.append(label)
        return [f"mov ecx, {r}", "and ecx, 7", "inc ecx", f"{label}:",
                f"add {r2}, ecx", f"rol {r2}, 3", "dec ecx", f"jnz {label}"]
    if pick == 13:
        return [f"push {r}", f"lea {r2}, [{r}+{r2}*4+7]", f"pop {r}", "call mix"]
    if pick == 14:  # x87 (lane by lane): an integer through the FPU
        return ["emms", "mov esi, " + r, "and esi, 0F8h", "fild DWORD PTR buf[esi]",
                "fadd st, st", "fistp DWORD PTR buf[esi+4]"]
    return ["mov ecx, " + r, "or ecx, 1", "xor edx, edx", "mov eax, " + r2, "div ecx"]


def random_program(seed: int, length: int = 24):
    rng = random.Random(seed)
    labels: list[str] = []
    body = [line for _ in range(length) for line in _instruction(rng, labels)]
    code = ("mix PROC\n    xor eax, 9E3779B9h\n    ror eax, 5\n    ret\nmix ENDP\nf PROC\n"
            + "".join(f"    {line}\n" if not line.endswith(":") else f"{line}\n"
                      for line in body) + "    emms\n    ret\nf ENDP")
    return _program("buf DB 264 DUP(0)", code)


@pytest.mark.parametrize("seed", range(24))
def test_random_program(seed):
    program = random_program(seed)
    rng = np.random.default_rng(seed)
    lanes = [Lane(regs={r: int(v) for r, v in zip(_R32 + ("ecx", "esi"),
                                                  rng.integers(0, 1 << 32, 6))},
                  memory={"buf": rng.bytes(264)}) for _ in range(40)]
    for k in range(0, 40, 5):  # some lanes agree on everything: groups of several lanes
        lanes[k + 1] = lanes[k]
    _check(program, "f", lanes)
    _check(program, "f", lanes, max_steps=40 + seed)


# ---- the comparison can fail -----------------------------------------------------------------

def test_a_mutant_mmx_operation_is_caught(monkeypatch):
    """PADDW computed as PADDSW (saturating) in the lane code only."""
    program = _program("buf DQ 7FFF000180000001h, 00017FFF0001FFFFh", """
f PROC
    movq mm0, buf
    paddw mm0, buf+8
    movq buf, mm0
    emms
    ret
f ENDP""")
    lanes = [Lane(memory={"buf": bytes(np.random.default_rng(k).bytes(16))}) for k in range(16)]
    assert not run_both(program, "f", lanes).differences
    monkeypatch.setitem(lane_mmx.LANE_OPS, "paddw", lane_mmx.LANE_OPS["paddsw"])
    outcome = run_both(program, "f", lanes)
    assert any("memory _DATA" in d for d in outcome.differences)
    assert any("mant" in d for d in outcome.differences)


def test_a_mutant_integer_operation_is_caught(monkeypatch):
    """32-bit ADD as SUB in the lane code only: the random programs see it."""
    program = random_program(3)
    rng = np.random.default_rng(3)
    lanes = [Lane(regs={r: int(v) for r, v in zip(_R32, rng.integers(0, 1 << 32, 4))},
                  memory={"buf": rng.bytes(264)}) for _ in range(16)]
    assert not run_both(program, "f", lanes).differences
    from pentsim.isa import alu

    monkeypatch.setitem(lane_compile._UFUNC_32, alu.add, np.subtract)
    assert run_both(program, "f", lanes).differences


# ---- the API -----------------------------------------------------------------------------------

def test_batch_memory_and_registers():
    b = Batch(READ, 3)
    b.write("buf", np.arange(4, dtype=np.uint32))
    b.write_lanes("buf", np.array([[9], [8], [7]], np.uint32))
    assert b.read("buf", dtype=np.uint32).tolist() == [[9, 1, 2, 3], [8, 1, 2, 3], [7, 1, 2, 3]]
    b.set_register("ah", [1, 2, 3])
    b.set_register("eflags", 0x801)
    assert [b.cpu_state(k).gpr[0] for k in range(3)] == [0x100, 0x200, 0x300]
    assert b.cpu_state(2).eflags() == 0x803
    with pytest.raises(PentsimError, match="one row per lane"):
        b.write_lanes("buf", np.zeros((2, 1), np.uint32))
    with pytest.raises(PentsimError, match="do not fit"):
        b.write("buf", bytes(17))
    with pytest.raises(PentsimError, match="cannot set"):
        b.set_register("st0", 1)
    with pytest.raises(PentsimError, match="at least one lane"):
        Batch(READ, 0)


def test_rows_without_a_lane_template_run_lane_by_lane():
    """FWAIT is a `nop` row and RCL a `shift_cf` row, kinds with templates, but neither
    mnemonic is one the templates were written for: the scalar path runs them."""
    from pentsim.exec.lane_compile import BUILDERS, LANE_MNEMONICS
    from pentsim.isa.table import TABLE

    assert all(TABLE[m].kind in BUILDERS for m in LANE_MNEMONICS)
    program = _program("", "f PROC\n    fwait\n    rcl eax, 3\n    add eax, 1\n    ret\nf ENDP")
    outcome = _check(program, "f", [Lane(regs={"eax": v, "eflags": f})
                                    for v, f in [(1, 2), (0x80000000, 3), (5, 0x803)]])
    assert outcome.batch.scalar_steps == 2 * 3
