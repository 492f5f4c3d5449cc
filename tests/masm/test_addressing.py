"""Every 32-bit addressing form assembles to the bytes keystone gives for the same text.

The decode and code-cache rules read instruction lengths, so a memory operand encoded with a
longer form than MASM's (`[EBX+EBX]` as `[EBX*2]` plus a 32-bit displacement: 7 bytes for
an LEA that MASM assembles in 3) changes the timing. Here every combination is generated:
no base or each of the 8 bases; no index or each of the 7 index registers (ESP cannot be
one), with scales 1, 2, 4 and 8, the scale-1 index written both with and without `*1`; and
no displacement, zero, disp8 either sign at both ends of its range, and disp32 either sign.
That covers EBP needing a zero disp8, ESP needing a SIB byte, and an index without a base
needing a disp32. keystone reads the text as written (not pentsim's resolved operand), so
it is an independent judge of how MASM's spelling maps to base, index and scale.
"""

from __future__ import annotations

from functools import cache

from pentsim.isa.registers import GPR32
from pentsim.masm import assemble_text
from tests.masm.keystone_check import _ks, disassemble

INDEXES = tuple(r for r in GPR32 if r != "esp")
DISPLACEMENTS = (None, 0, 5, -5, 127, -128, 128, -129, 0x12345678, -0x12345678)


def _address(base: str | None, index: str | None, scale: int, written_scale: bool,
             disp: int | None) -> tuple[str, str]:
    """The address as MASM text and as keystone text (the same terms, keystone's numbers)."""
    terms = [base] if base else []
    if index:
        terms.append(f"{index}*{scale}" if written_scale else index)
    masm, ks = list(terms), list(terms)
    if disp is not None or not terms:
        value = disp or 0
        masm.append(f"{value}" if value >= 0 or not terms else f"{value}")
        ks.append(hex(value) if value >= 0 or not terms else f"-{hex(-value)}")
    join = lambda parts: "+".join(parts).replace("+-", "-")  # noqa: E731
    return f"[{join(masm)}]", f"[{' + '.join(ks).replace('+ -', '- ')}]"


def _combinations():
    for base in (None, *GPR32):
        for index in (None, *INDEXES):
            scales = (1, 2, 4, 8) if index else (1,)
            for scale in scales:
                spellings = (True,) if scale != 1 or base is None or index is None \
                    else (False, True)
                if index is None:
                    spellings = (False,)
                for written in spellings:
                    for disp in DISPLACEMENTS:
                        if base is None and index is None and disp is None:
                            continue  # [0] is the disp 0 case
                        yield _address(base, index, scale, written, disp)


# Each address in two instructions: LEA (no size, no segment) and a store of an immediate
# (displacement and immediate together).
TEMPLATES = ("lea eax, {}", "mov byte ptr {}, 1")


@cache
def _assembled():
    cases = [(t.format(m), t.format(k)) for m, k in _combinations() for t in TEMPLATES]
    lines = [".586", ".MODEL FLAT", ".CODE", "f PROC"] + [f"    {m}" for m, _ in cases]
    program = assemble_text("\n".join(lines + ["f ENDP", "END"]) + "\n")
    return cases, program.instructions


def test_every_combination_is_generated():
    cases, instructions = _assembled()
    bases, indexes, scales = 1 + 8, 1 + 7, 4
    forms = bases * (1 + (indexes - 1) * scales + (indexes - 1) * 1)  # *1 both spellings,
    forms -= 7  # except without a base, where an index always needs its scale written
    expected = (forms * len(DISPLACEMENTS) - 1) * len(TEMPLATES)  # `[]` alone is not one
    assert len(cases) == len(instructions) == expected
    assert len(set(cases)) == len(cases)


def test_every_addressing_form_encodes_as_keystone_does():
    cases, instructions = _assembled()
    ks = _ks()
    problems = []
    for (masm, keystone), instr in zip(cases, instructions, strict=True):
        theirs = bytes(ks.asm(keystone, instr.address)[0])
        if theirs != instr.encoding:
            problems.append(f"{masm}: pentsim {instr.encoding.hex()} "
                            f"({disassemble(instr.encoding, instr.address)}), keystone "
                            f"{theirs.hex()} ({disassemble(theirs, instr.address)})")
    assert not problems, f"{len(problems)} forms differ:\n" + "\n".join(problems[:20])


def test_base_plus_same_index_stays_base_plus_index():
    # The defect this file exists for, spelled out: 3 bytes, base EBX, index EBX.
    program = assemble_text(".586\n.MODEL FLAT\n.CODE\nlea eax, [ebx+ebx]\nEND\n")
    (instr,) = program.instructions
    assert instr.encoding == bytes.fromhex("8d041b")
    (_, mem) = instr.operands
    assert (mem.base.name, mem.index.name, mem.scale) == ("ebx", "ebx", 1)
