"""Liveness over a program: the cdecl RET, CALLs, internal return sites, EMMS."""

from __future__ import annotations

from pentsim.masm import assemble_text
from pentsim.schedule.access import ALL_RESOURCES, lanes_of
from pentsim.schedule.liveness import analyse, local_after, mask, names, tags_surely_empty

HEAD = ".586\n.MMX\n.MODEL FLAT\n.DATA\nx DD 0\n.CODE\n"


def live(text: str, convention="cdecl"):
    program = assemble_text(HEAD + text + "END\n")
    return program, analyse(program, convention)


def after(program, result, text: str) -> frozenset[str]:
    index = next(i.index for i in program.instructions if i.text == text)
    return result.live_out(index)


def test_cdecl_ret_keeps_results_and_callee_saved_registers():
    program, result = live("f PROC\n    mov ecx, 1\n    ret\nf ENDP\n")
    out = after(program, result, "mov ecx, 1")
    assert lanes_of("eax") | lanes_of("edx") | lanes_of("ebx") | lanes_of("esi") <= out
    assert lanes_of("edi") | lanes_of("ebp") | lanes_of("esp") <= out
    assert not out & lanes_of("ecx")  # caller-saved, not a result
    assert "DF" in out and not out & {"CF", "ZF"}
    assert {"mm0", "mm7"} <= out  # no EMMS: a caller may read the MMX registers


def test_emms_before_ret_frees_the_mmx_registers():
    program, result = live("f PROC\n    movq mm1, mm2\n    emms\n    ret\nf ENDP\n")
    assert not after(program, result, "movq mm1, mm2") & {"mm0", "mm1", "mm7"}
    assert tags_surely_empty(program)[2]  # before the RET


def test_emms_on_one_path_only_is_not_enough():
    program, result = live("f PROC\n    test eax, eax\n    je skip\n    emms\nskip:\n"
                           "    ret\nf ENDP\n")
    assert not tags_surely_empty(program)[3]
    assert "mm3" in result.live_out(0)


def test_all_convention_keeps_everything_at_ret():
    program, result = live("f PROC\n    mov ecx, 1\n    ret\nf ENDP\n", "all")
    assert result.live_out(1) == ALL_RESOURCES


def test_a_call_reads_everything():
    program, result = live("f PROC\n    mov ecx, 1\n    call g\n    ret\nf ENDP\n"
                           "g PROC\n    ret\ng ENDP\n")
    assert lanes_of("ecx") <= after(program, result, "mov ecx, 1")


def test_an_internal_callers_reads_are_live_at_the_callees_ret():
    text = ("f PROC\n    call g\n    mov x, ecx\n    ret\nf ENDP\n"
            "g PROC\n    mov ecx, 5\n    ret\ng ENDP\n")
    program, result = live(text)
    assert lanes_of("ecx") <= after(program, result, "mov ecx, 5")


def test_an_indirect_call_makes_every_ret_keep_everything():
    text = ("f PROC\n    call eax\n    ret\nf ENDP\ng PROC\n    mov ecx, 5\n    ret\n"
            "g ENDP\n")
    program, result = live(text)
    assert after(program, result, "mov ecx, 5") == ALL_RESOURCES


def test_a_loop_carries_liveness_round_the_back_edge():
    text = ("f PROC\n    mov ecx, 4\ntop:\n    add ebx, ecx\n    mov ebx, 0\n    dec ecx\n"
            "    jne top\n    ret\nf ENDP\n")
    program, result = live(text)
    assert lanes_of("ecx") <= after(program, result, "mov ebx, 0")
    assert not after(program, result, "add ebx, ecx") & lanes_of("ebx")  # overwritten next


def test_local_after_walks_one_block_backwards():
    from pentsim.schedule.access import access

    program = assemble_text(HEAD + "f PROC\n    mov eax, 1\n    mov ebx, eax\n    ret\n"
                            "f ENDP\nEND\n")
    accesses = [access(i) for i in program.instructions[:2]]
    out = local_after(accesses, mask(lanes_of("ebx")))
    assert names(out[0]) == lanes_of("eax")  # EAX is read by the second, EBX written there
    assert names(out[1]) == lanes_of("ebx")


def test_x87_code_reads_the_mmx_registers_it_shares():
    """ST(i) is physical register (TOP + i) mod 8, which MMX calls MMj: an MMX value that
    x87 code after it may read (no EMMS between) stays live."""
    program, result = live("f PROC\n    movq mm5, mm1\n    fstp dword ptr x\n    emms\n"
                           "    ret\nf ENDP\n")
    assert "mm5" in after(program, result, "movq mm5, mm1")
