"""Renaming: which values may move to another register, and to which."""

from __future__ import annotations

from pentsim.masm import assemble_text
from pentsim.schedule.access import access, lanes_of
from pentsim.schedule.liveness import local_after as after_each
from pentsim.schedule.liveness import mask
from pentsim.schedule.rename import code_part, free_registers, rename_text, renamed, webs

HEAD = ".586\n.MMX\n.MODEL FLAT\n.DATA\nq DQ 0\nr DQ 0\nx DD 0\n.CODE\nf PROC\n"


def block(*lines: str):
    text = HEAD + "".join(f"    {line}\n" for line in lines) + "    ret\nf ENDP\nEND\n"
    instrs = assemble_text(text).instructions[:len(lines)]
    return instrs, [access(i) for i in instrs]


def test_a_reused_register_forms_a_second_web():
    _, acc = block("movq mm0, q", "paddd mm0, r", "movq q, mm0",
                   "movq mm0, r", "paddd mm0, q", "movq r, mm0")
    found = webs(acc, live_out=0)
    assert [(w.register, w.positions) for w in found] == [("mm0", (3, 4, 5))]


def test_a_value_live_after_the_block_is_not_renamed():
    _, acc = block("movq mm0, q", "movq q, mm0", "movq mm0, r", "movq r, mm0")
    assert webs(acc, live_out=mask({"mm0"})) == []


def test_a_partial_or_implicit_use_stops_a_web():
    _, acc = block("mov eax, 1", "mov x, eax", "mov eax, 2", "mov bl, al")
    assert webs(acc, live_out=0) == []  # AL names EAX partially
    _, acc = block("mov ecx, 1", "mov x, ecx", "mov ecx, 2", "shl ebx, cl")
    assert webs(acc, live_out=0) == []  # CL as a shift count


def test_free_registers_are_dead_and_untouched_over_the_web():
    _, acc = block("movq mm0, q", "movq q, mm0", "movq mm1, r", "movq mm0, r",
                   "movq r, mm0", "movq q, mm1")
    live_out = 0
    (web,) = webs(acc, live_out)
    free = free_registers(web, acc, after_each(acc, live_out))
    assert "mm1" not in free  # live across the web (read at the end)
    assert "mm0" not in free and free[0] == "mm2"  # untouched registers first


def test_renamed_keeps_the_length_or_refuses():
    instrs, _ = block("mov ecx, x", "add ecx, 12345678h", "mov ebx, ecx")
    assert renamed(instrs[0], "ecx", "ebx").text == "mov ebx, dword ptr x"
    # MOV EAX, moffs32 (A1) is 5 bytes, MOV ECX, [disp32] 6: no rename either way
    assert renamed(instrs[0], "ecx", "eax") is None
    assert renamed(instrs[1], "ecx", "eax") is None  # ADD EAX, imm32 has a short form
    assert renamed(instrs[2], "ecx", "edx").text == "mov ebx, edx"


def test_rename_text_changes_the_code_not_the_comment():
    line = "MOVQ        MM2, [ESI]     ;MM2 = the old Z values"
    assert rename_text(line, "mm2", "mm5") == "MOVQ        MM5, [ESI]     ;MM2 = the old Z values"
    assert rename_text("  mov eax, [eax+4] ; eax", "eax", "ebx") == "  mov ebx, [ebx+4] ; eax"
    assert code_part("mov al, ';' ; c") == "mov al, ';' "


def test_base_registers_are_renamed_in_memory_operands():
    instrs, _ = block("mov esi, x", "mov eax, [esi+8]")
    assert renamed(instrs[1], "esi", "edi").text == "mov eax, dword ptr [edi+8]"
    assert lanes_of("edi") <= access(renamed(instrs[1], "esi", "edi")).reads
