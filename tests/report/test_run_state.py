"""`pentsim run`'s register display marks what the call changed, x87 included."""

from __future__ import annotations

from pentsim.masm import assemble_text
from pentsim.report.state import state_text

HEAD = ".586\n.MMX\n.MODEL FLAT\n.DATA\nx REAL4 1.5\nq DQ 5\n.CODE\nf PROC\n"
TAIL = "    ret\nf ENDP\nEND\n"


def _rows(body: str) -> dict[str, str]:
    """The ST(i) rows of the display, by name: '* st0    …' (changed) or '  st0    …'."""
    text = state_text(assemble_text(HEAD + body + TAIL, "t.asm").run())
    return {line[2:].split()[0]: line for line in text.splitlines()
            if line[2:].startswith("st")}


def test_mmx_code_with_emms_leaves_the_x87_registers_unchanged():
    rows = _rows("    movq mm0, q\n    paddd mm0, mm0\n    movq mm2, mm0\n    emms\n")
    for j in range(8):
        assert rows[f"st{j}"] == f"  st{j}    empty"  # empty, and not marked as changed
    text = state_text(assemble_text(HEAD + "    movq mm0, q\n    emms\n" + TAIL, "t.asm").run())
    assert "(x87 stack: TOP 0, all empty)" in text
    assert "* mm0" in text  # the MMX register itself did change


def test_a_value_left_on_the_stack_is_marked_with_top():
    rows = _rows("    fld x\n")
    assert rows["st0"].startswith("* st0") and "1.5" in rows["st0"]
    assert all(rows[f"st{j}"] == f"  st{j}    empty" for j in range(1, 8))
    text = state_text(assemble_text(HEAD + "    fld x\n" + TAIL, "t.asm").run())
    assert "(x87 stack: TOP 7, 1 of 8 hold values)" in text
