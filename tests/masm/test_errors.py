"""A bad listing gets file:line:col, the line, a caret and what was expected; never a traceback."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from pentsim.cli import main
from pentsim.masm import MasmError, assemble_text

ROOT = Path(__file__).resolve().parents[2]
HEAD = ".586\n.MMX\n.MODEL FLAT\n.DATA\nv DD 0\nq DQ 0\n.CODE\nf PROC\n"
TAIL = "    ret\nf ENDP\nEND\n"


def _error(body: str) -> MasmError:
    with pytest.raises(MasmError) as info:
        assemble_text(HEAD + body + TAIL, "bad.asm")
    return info.value


def test_printed_section2_names_z_in_and_suggests_z_inc(capsys):
    path = ROOT / "tests/data/zbuf_section2_z_in.asm"
    assert main(["parse", str(path)]) == 2
    err = capsys.readouterr().err
    line_no = next(n for n, text in enumerate(path.read_text().splitlines(), 1)
                   if re.match(r"\s*MOVQ\s+MM0,\s*z_in\s*$", text))
    col = path.read_text().splitlines()[line_no - 1].index("z_in") + 1
    assert f"{path}:{line_no}:{col}: error: undefined symbol z_in" in err
    assert "did you mean z_inc?" in err
    caret_line = err.splitlines()[2]
    assert caret_line.index("^") == 4 + col - 1
    assert "Traceback" not in err


def test_the_raw_printed_text_is_a_syntax_error_at_the_prose(capsys):
    path = ROOT / "tests/data/zbuf_section2_printed.asm"
    assert main(["parse", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{path}:")
    assert "error: unexpected" in err and "^" in err


def test_syntax_error_has_caret_and_expectation():
    e = _error("    mov eax,, 1\n")
    assert (e.loc.line, e.loc.column) == (9, 13)
    text = e.render()
    assert text.splitlines()[0] == "bad.asm:9:13: error: unexpected ','"
    assert text.splitlines()[2] == " " * 16 + "^"
    assert "expected an operand" in text


def test_missing_bracket_expects_bracket():
    assert "expected ']'" in _error("    mov eax, [esi\n").render()


def test_unknown_mnemonic_suggests_close_ones():
    e = _error("    movqq mm0, mm1\n")
    assert e.message == "unknown mnemonic MOVQQ"
    assert "MOVQ" in e.hint.upper()


def test_unknown_word_alone_is_not_taken_for_a_label():
    e = _error("    loop_start\n")
    assert e.message == "unknown mnemonic LOOP_START"
    assert "colon" in e.hint


def test_ambiguous_size_is_an_error():
    e = _error("    mov [esi], 1\n")
    assert e.message == "ambiguous operand size for MOV"
    assert "BYTE" in e.hint and "DWORD PTR" in e.hint


def test_register_fixes_the_size():
    program = assemble_text(HEAD + "    mov [esi], al\n    add [esi], eax\n" + TAIL)
    assert [i.operands[0].size for i in program.instructions[:2]] == [1, 4]


def test_undefined_symbol_points_at_its_use():
    e = _error("    movq mm0, qq\n")
    assert e.message == "undefined symbol qq"
    assert (e.loc.line, e.loc.column) == (9, 15)
    assert "did you mean q?" in e.hint


def test_wrong_operands_list_the_forms():
    e = _error("    movq eax, ebx\n")
    assert e.message.startswith("invalid operands for MOVQ")
    assert "MOVQ mm, mm/m64" in e.hint


def test_immediate_too_wide():
    assert _error("    mov al, 300\n").message == "immediate 300 does not fit in 8 bits"


def test_duplicate_label():
    e = _error("x:\nx:\n")
    assert e.message.startswith("x is defined twice")


def test_missing_include():
    e = _error("INCLUDE nowhere.inc\n")
    assert "cannot find" in e.message and e.loc.line == 9


def test_instruction_outside_a_segment():
    with pytest.raises(MasmError, match="inside a segment"):
        assemble_text("mov eax, 1\n")


def test_cli_missing_file_is_a_message_not_a_traceback():
    run = subprocess.run([sys.executable, "-m", "pentsim.cli", "parse", "no/such.asm"],
                         capture_output=True, text=True)
    assert run.returncode == 2
    assert "cannot find no/such.asm" in run.stderr
    assert "Traceback" not in run.stderr
