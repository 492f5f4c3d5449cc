"""Expressions and equate chains nested far deeper than Python recurses still assemble."""

from __future__ import annotations

import pytest

from pentsim.masm import MasmError, assemble_text

HEAD = ".586\n.MODEL FLAT\n"


def _eax_after(text: str) -> int:
    return assemble_text(text, "t.asm").run().regs["eax"]


def _returning(value: str, before: str = "", after: str = "") -> str:
    return (HEAD + before + ".CODE\nf PROC\n    mov eax, " + value + "\n    ret\nf ENDP\n" +
            after + "END f\n")


@pytest.mark.parametrize("n", [200, 1500])
def test_an_equate_chain(n):
    chain = "A0 = 1\n" + "".join(f"A{i} = A{i - 1} + 1\n" for i in range(1, n))
    assert _eax_after(_returning(f"A{n - 1}", before=chain)) == n


@pytest.mark.parametrize("n", [300, 1500])
def test_a_forward_equ_chain(n):
    chain = "".join(f"B{i} EQU B{i + 1}\n" for i in range(n)) + f"B{n} EQU 5\n"
    assert _eax_after(_returning("B0", after=chain)) == 5


@pytest.mark.parametrize("n", [500, 5000])
def test_a_long_sum(n):
    assert _eax_after(_returning("+".join(["1"] * n))) == n


@pytest.mark.parametrize("n", [800, 5001])
def test_many_unary_minus_signs(n):
    assert _eax_after(_returning("-" * n + "1")) == (-1) ** n & 0xFFFFFFFF


def test_deep_parentheses_and_brackets():
    assert _eax_after(_returning("(" * 3000 + "7" + ")" * 3000)) == 7
    program = assemble_text(_returning("[" * 3000 + "esi" + "]" * 3000), "t.asm")
    assert program.instructions[0].text == "mov eax, dword ptr [esi]"


def test_an_equate_cycle_is_still_an_error_at_the_line():
    text = _returning("P", before="P EQU Q + 1\nQ EQU R\nR EQU P\n")
    with pytest.raises(MasmError, match="defined in terms of itself") as e:
        assemble_text(text, "t.asm")
    assert e.value.loc.line in (3, 4, 5)


def test_redefined_equates_keep_masm_order():
    text = _returning("X", before="X = 1\nX = X + 1\nX = X * 10\n")
    assert _eax_after(text) == 20


def test_dup_nested_too_deep_is_an_error_at_the_line():
    text = HEAD + ".DATA\nx DB " + "1 DUP(" * 1000 + "0" + ")" * 1000 + "\nEND\n"
    with pytest.raises(MasmError, match="DUP is nested more than 64 deep") as e:
        assemble_text(text, "t.asm")
    assert e.value.loc.line == 4
    assert len(e.value.render().splitlines()[1]) < 120  # a window of the line, not all of it
