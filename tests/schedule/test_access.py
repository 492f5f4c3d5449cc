"""What `access()` says an instruction reads, writes and surely overwrites, against the
Intel SDM's description of each form (Vol. 2), one form per case."""

from __future__ import annotations

import pytest

from pentsim.masm import assemble_text
from pentsim.schedule.access import access, lanes_of

HEAD = ".586\n.MMX\n.MODEL FLAT\n.DATA\nx DD 0\nq DQ 0\nw DW 0\n.CODE\nf PROC\n"


def one(line: str):
    program = assemble_text(HEAD + f"    {line}\n    ret\nf ENDP\nEND\n")
    return access(program.instructions[0])


EAX, EDX, ECX = lanes_of("eax"), lanes_of("edx"), lanes_of("ecx")
AL, AH, AX = frozenset({"eax.0"}), frozenset({"eax.1"}), frozenset({"eax.0", "eax.1"})
STATUS = frozenset({"CF", "PF", "AF", "ZF", "SF", "OF"})


def test_byte_registers_are_their_own_lanes():
    a = one("mov al, ah")
    assert a.reads == AH and a.writes == AL and a.kills == AL
    assert a.fixed == {"eax"} and not a.named  # AL/AH cannot be renamed as EAX


def test_a_16_bit_write_keeps_the_upper_half():
    a = one("mov ax, 1")
    assert a.kills == AX and "eax.2" not in a.writes


def test_a_32_bit_write_overwrites_every_lane():
    a = one("mov eax, x")
    assert a.kills == EAX and a.named == {"eax"}
    assert [(m.disp, m.size, m.read, m.write) for m in a.memory] == [(0x400000, 4, True, False)]


@pytest.mark.parametrize("line, reads, kills", [
    ("mul cl", AL | {"ecx.0"}, AX),  # AX = AL * r/m8
    ("mul cx", AX | {"ecx.0", "ecx.1"}, AX | {"edx.0", "edx.1"}),  # DX:AX = AX * r/m16
    ("mul ecx", EAX | ECX, EAX | EDX),
    ("div cl", AX | {"ecx.0"}, AX),  # AL = AX / r/m8, AH = remainder
    ("div ecx", EAX | EDX | ECX, EAX | EDX),
    ("cbw", AL, AX), ("cwde", AX, EAX), ("cwd", AX, frozenset({"edx.0", "edx.1"})),
    ("cdq", EAX, EDX),
])
def test_implicit_accumulator_forms(line, reads, kills):
    a = one(line)
    assert a.reads - STATUS == reads
    assert a.kills - STATUS == kills


def test_add_writes_all_six_status_flags_inc_keeps_cf():
    assert one("add eax, 1").kills >= STATUS
    inc = one("inc eax")
    assert "CF" not in inc.writes and inc.kills >= STATUS - {"CF"}


def test_adc_reads_cf_and_jcc_reads_its_condition():
    assert "CF" in one("adc eax, 1").reads
    program = assemble_text(HEAD + "l:  jle l\n    ret\nf ENDP\nEND\n")
    a = access(program.instructions[0])
    assert {"ZF", "SF", "OF"} <= a.reads and a.terminator


def test_shift_by_cl_may_keep_the_flags():
    """A masked count of 0 changes no flag (SDM SAL/SAR/SHL/SHR), so SHL r, CL may pass
    the old flags through: it reads them, and kills none."""
    a = one("shl eax, cl")
    assert STATUS - {"AF"} <= a.reads and not a.kills & STATUS
    assert "ecx.0" in a.reads and "ecx" in a.fixed


def test_shift_by_a_constant_writes_its_flags_and_by_zero_none():
    assert one("shl eax, 3").kills >= {"CF", "ZF", "SF"}
    assert not one("shl eax, 0").writes & STATUS


def test_three_operand_imul_does_not_read_its_destination():
    a = one("imul eax, ecx, 5")
    assert not a.reads & EAX and a.kills >= EAX


def test_push_and_pop_use_the_stack_in_order():
    push, pop = one("push eax"), one("pop ecx")
    assert push.memory[0].ordered and push.memory[0].write
    assert pop.memory[0].ordered and pop.memory[0].read and pop.kills >= ECX
    assert "esp" in push.fixed and "esp" in pop.fixed


def test_esp_and_ebp_based_operands_are_ordered():
    assert one("mov eax, [ebp+8]").memory[0].ordered
    assert one("mov eax, [esp+4]").memory[0].ordered
    assert not one("mov eax, [esi+4]").memory[0].ordered


def test_lea_reads_its_address_registers_but_no_memory():
    a = one("lea eax, [esi+ecx*4+8]")
    assert not a.memory and lanes_of("esi") | ECX <= a.reads


def test_mmx_and_x87_state_classes():
    assert one("paddw mm0, mm1").fp == "mmx"
    assert one("emms").fp == "x87"
    assert one("fld dword ptr x").fp == "x87"
    assert one("mov eax, 1").fp is None


def test_x87_memory_forms_read_or_write():
    assert one("fadd dword ptr x").memory[0].read and not one("fadd dword ptr x").memory[0].write
    assert one("fstp dword ptr x").memory[0].write
    assert one("fnstsw ax").kills == AX


def test_movq_store_and_mmx_register_resources():
    a = one("movq q, mm3")
    assert a.reads == {"mm3"} and a.memory[0].write and a.memory[0].size == 8
    b = one("movq mm2, q")
    assert b.kills == {"mm2"} and b.named == {"mm2"}
