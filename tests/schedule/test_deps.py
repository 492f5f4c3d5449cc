"""The dependence graph of small blocks: each edge (or missing edge) one rule of deps.py."""

from __future__ import annotations

import pytest

from pentsim.masm import assemble_text
from pentsim.schedule.access import ALL_RESOURCES, access
from pentsim.schedule.deps import build

HEAD = (".586\n.MMX\n.MODEL FLAT\n.DATA\nx DD 0\ny DD 0\nq DQ 0\nbuf DB 32 DUP(0)\n"
        ".CODE\nf PROC\n")


def graph(*lines: str, live_out=ALL_RESOURCES):
    text = HEAD + "".join(f"    {line}\n" for line in lines) + "    ret\nf ENDP\nEND\n"
    instrs = assemble_text(text).instructions[:len(lines)]
    return build([access(i) for i in instrs], frozenset(live_out), terminated=False)


def edge(g, i, j) -> str | None:
    return g.why.get((i, j))


def test_raw_war_waw_on_a_register():
    g = graph("mov eax, 1", "mov ebx, eax", "mov eax, 2")
    assert edge(g, 0, 1) == "RAW EAX"
    assert edge(g, 1, 2) == "WAR EAX"
    assert edge(g, 0, 2) == "WAW EAX"


def test_al_and_ah_are_independent_but_eax_depends_on_both():
    g = graph("mov al, 1", "mov ah, 2", "mov ebx, eax")
    assert edge(g, 0, 1) is None
    assert edge(g, 0, 2) == "RAW EAX" and edge(g, 1, 2) == "RAW EAX"


def test_a_byte_write_after_a_dword_write_keeps_its_order():
    """MOV AL merges into EAX: the upper lanes come from the first write, so the two may
    not swap (a model where AL is all of EAX would let them)."""
    g = graph("mov eax, 12345678h", "mov al, 1", "mov ebx, eax")
    assert edge(g, 0, 1) is not None


def test_dead_flag_writes_may_swap_but_not_enter_a_live_range():
    # the two ADDs' flags are dead (the CMP overwrites them); JE-like readers are
    # modelled by SETE, which reads ZF from the CMP
    g = graph("add eax, 1", "add ebx, 1", "cmp ecx, edx", "sete dl", "add esi, 1",
              live_out=ALL_RESOURCES - {"CF", "PF", "AF", "ZF", "SF", "OF"})
    assert edge(g, 0, 1) is None  # both dead: either order
    assert (edge(g, 0, 2) or "").startswith("WAW")  # not past the CMP, whose ZF is read
    assert edge(g, 2, 3) == "RAW ZF"
    assert (edge(g, 3, 4) or "").startswith("WAR")  # not between CMP and SETE


def test_live_out_flags_keep_the_last_writer_last():
    g = graph("add eax, 1", "add ebx, 1")
    assert (edge(g, 0, 1) or "").startswith("WAW")
    free = graph("add eax, 1", "add ebx, 1",
                 live_out=ALL_RESOURCES - {"CF", "PF", "AF", "ZF", "SF", "OF"})
    assert edge(free, 0, 1) is None


@pytest.mark.parametrize("store, load, depends", [
    ("mov [esi], eax", "mov ebx, [edi]", True),  # may alias: unknown pointers
    ("mov [esi], eax", "mov ebx, [esi+4]", False),  # same base, disjoint bytes
    ("mov [esi], eax", "mov ebx, [esi+3]", True),  # same base, bytes 3 overlap
    ("mov [esi+8], eax", "mov ebx, [esi+4]", False),
    ("mov word ptr [esi+6], ax", "mov ebx, [esi+4]", True),
    ("mov x, eax", "mov ebx, y", False),  # two variables
    ("mov x, eax", "mov bl, byte ptr x+3", True),  # the same variable
    ("mov x, eax", "mov ebx, [esi]", True),  # a constant address and a pointer
    ("mov [esi+ecx*4], eax", "mov ebx, [esi+ecx*4+4]", False),
    ("mov [esi+ecx*4], eax", "mov ebx, [esi+edx*4+4]", True),
    ("mov [esp+4], eax", "mov ebx, [esp+8]", True),  # the stack keeps its order
    ("push eax", "mov ebx, x", True),
])
def test_memory_dependences(store, load, depends):
    g = graph(store, load)
    assert (edge(g, 0, 1) is not None) == depends, g.why


def test_two_loads_never_depend():
    assert edge(graph("mov eax, [esi]", "mov ebx, [edi]"), 0, 1) is None


def test_a_write_to_the_base_between_makes_accesses_unknown():
    g = graph("mov [esi], eax", "add esi, 8", "mov ebx, [esi+4]")
    assert edge(g, 0, 2) == "memory"
    assert edge(g, 1, 2) == "RAW ESI"


def test_mmx_instructions_commute_x87_and_emms_do_not():
    g = graph("paddw mm0, mm1", "psubw mm2, mm3", "emms", "fld1", "fld1")
    assert edge(g, 0, 1) is None
    assert edge(g, 1, 2) == "x87/MMX state" and edge(g, 0, 2) == "x87/MMX state"
    assert edge(g, 3, 4) is not None  # x87 keeps its order (and shares the MMx registers)
    g2 = graph("fld1", "movq mm0, mm1")
    assert edge(g2, 0, 1) is not None
    g3 = graph("fnstcw word ptr x", "movq mm0, mm1")  # no register in common: the state
    assert edge(g3, 0, 1) == "x87/MMX state"


def test_a_terminated_block_keeps_its_branch_last():
    text = HEAD + "l:  mov eax, 1\n    mov ebx, 2\n    jmp l\nf ENDP\nEND\n"
    instrs = assemble_text(text).instructions
    g = build([access(i) for i in instrs], ALL_RESOURCES, terminated=True)
    assert g.why[(0, 2)] == g.why[(1, 2)] == "the control transfer stays last"
    assert g.legal((1, 0, 2)) and not g.legal((0, 2, 1))
