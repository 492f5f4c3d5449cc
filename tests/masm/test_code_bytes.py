"""Data in a code segment is decoded and runs like any instruction (issue 9, defect 5).

Before: `DB 66h` before `mov eax, ebx` was laid out and then skipped, so the program ran
`mov eax, ebx` and the timing model never saw the prefix. Now the CPU's view holds: the
bytes from the DB on are one instruction, `mov ax, bx` with a 66h prefix. Expected
encodings come from keystone, whole runs from unicorn executing the same bytes.
"""

from __future__ import annotations

import pytest

from pentsim.exec import Machine
from pentsim.masm import MasmError, assemble_text
from pentsim.masm.listing import to_source
from tests.masm.keystone_check import _ks
from tests.oracle.unicorn_run import assert_agrees_with_unicorn


def _program(code: str):
    return assemble_text(".586\n.MODEL FLAT\n.DATA\nbuf DB 16 DUP(0)\n.CODE\nf PROC\n"
                         f"{code}\n    ret\nf ENDP\nEND f\n", "t.asm")


LISTING = """
    mov eax, 12345678h
    mov ebx, 0ABCD0001h
    DB 66h
    mov eax, ebx
    mov edi, OFFSET buf
    mov ecx, 3
    DB 0F3h
    stosb
    DB 90h, 90h
    ALIGN 16
    DB 0Fh, 0AFh, 0C3h
"""


def test_a_prefix_byte_joins_the_instruction_after_it():
    p = _program(LISTING)
    mov = p.instructions[2]
    assert (mov.mnemonic, str(mov.operands[0]), str(mov.operands[1])) == ("mov", "ax", "bx")
    assert mov.encoding == bytes(_ks().asm("mov ax, bx", mov.address)[0]) == b"\x66\x89\xd8"
    assert mov.from_data and mov.loc.text.strip() == "DB 66h"  # the DB's line
    assert "mov eax, ebx" not in [i.text for i in p.instructions]  # taken into the DB's one


def test_rep_from_a_db_is_the_instruction_s_rep():
    p = _program(LISTING)
    stos = next(i for i in p.instructions if i.mnemonic == "stosb")
    assert stos.rep == "rep" and stos.encoding == b"\xf3\xaa"


def test_every_byte_of_code_is_an_instruction():
    p = _program(LISTING)
    addresses = [i.address for i in p.instructions]
    assert all(a.next_address == b.address for a, b in zip(p.instructions, p.instructions[1:]))
    assert addresses[0] == p.segments[1].base
    assert p.instructions[-1].next_address == p.segments[1].end
    nops = [i for i in p.instructions if i.mnemonic == "nop"]
    # DB 90h, 90h, then ALIGN 16 pads from 27 (5+5+3+5+5+2+2 bytes) to 32: 5 NOPs
    assert len(nops) == 2 + 5
    imul = p.instructions[-2]
    assert imul.text == "imul eax, ebx" and imul.from_data


def test_the_decoded_instructions_run_and_agree_with_unicorn():
    p = _program(LISTING)
    result = Machine(p, trace=True).call("f")
    assert result.steps == len(p.instructions)  # every instruction ran, the NOPs too
    assert_agrees_with_unicorn(p, "f", {}, {}, (), "DB in code")


def test_machine_sees_the_16_bit_move():
    m = Machine(_program(LISTING))
    m.call("f")
    # mov ax, bx keeps EAX's upper half: 1234h:0001h; imul eax, ebx then multiplies
    assert m.state.gpr[0] == (0x12340001 * 0xABCD0001) & 0xFFFFFFFF


def test_round_trip_writes_decoded_instructions_as_their_bytes():
    first = _program(LISTING + "\ntbl DD 90909090h")
    again = assemble_text(to_source(first))
    shape = lambda p: [(i.address, i.mnemonic, i.operands, i.encoding, i.from_data)  # noqa: E731
                       for i in p.instructions]
    assert shape(again) == shape(first)
    assert again.symbols["tbl"].kind == "data" and again.symbols["tbl"].size == 4


@pytest.mark.parametrize("code, message", [
    ("    DB 66h\nhere:\n    mov eax, ebx", "label here is inside the instruction decoded"),
    ("    DB 0B8h\n    mov ecx, 1", "decode into one that ends inside it"),
    ("    DB 0Fh, 04h", r"do not decode into an instruction"),
    ("    DB 0FAh", r"decode into cli, which pentsim does not run"),
    ("    DB 67h\n    mov eax, [ebx]", "16-bit addressing"),
    ("    DB 0F0h\n    mov eax, ebx", "do not decode into an instruction"),  # LOCK: #UD
])
def test_bytes_that_cannot_run_are_errors(code, message):
    with pytest.raises(MasmError, match=message):
        _program(code)


def test_repeated_bytes_decode_alike_and_branches_keep_their_own_targets():
    """Each window of bytes is decoded once (a DUP in code is thousands of the same
    instruction); a branch's target depends on its address, so each JMP SHORT +0 (EB 00)
    still goes to the byte after itself. Keystone gives the expected encodings."""
    p = _program("    DB 16 DUP (0EBh, 00h)\n    DB 12 DUP (1, 0C3h)")
    jumps, adds = p.instructions[:16], p.instructions[16:28]
    for j in jumps:
        assert j.mnemonic == "jmp" and j.encoding == b"\xeb\x00"
        assert j.operands[0].address == j.address + 2
    for a in adds:  # ADD EBX, EAX, twelve times
        assert a.encoding == bytes(_ks().asm("add ebx, eax", a.address)[0])
        assert (a.mnemonic, str(a.operands[0]), str(a.operands[1])) == ("add", "ebx", "eax")
    assert_agrees_with_unicorn(p, "f", {"eax": 5, "ebx": 7}, {}, [], "repeated bytes")
