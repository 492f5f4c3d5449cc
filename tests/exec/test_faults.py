"""Faults are errors with a place, not crashes; x87-after-MMX is computed wrong and warned."""

from __future__ import annotations

import struct

import pytest

from pentsim.cli import main
from pentsim.exec import ExecFault, MemoryFault, StepLimit
from pentsim.masm import assemble_text
from pentsim.masm.errors import PentsimError

HEAD = ".586\n.MMX\n.MODEL FLAT\n.DATA\nbuf DW 4 DUP(0)\nval REAL4 1.5\nout DD 0\n.CODE\n"


def _program(body: str):
    return assemble_text(HEAD + "f PROC\n" + body + "\n    ret\nf ENDP\nEND f\n", "t.asm")


def test_divide_by_zero_is_de_with_the_place():
    with pytest.raises(ExecFault) as e:
        _program("    mov eax, 10\n    xor ecx, ecx\n    div ecx").run()
    text = e.value.render()
    assert "#DE" in text and "divide by zero" in text
    assert text.startswith("t.asm:12:5: div ecx (at 0x00401007, f+0x7): fault: #DE")


def test_quotient_overflow_is_de():
    with pytest.raises(ExecFault, match="#DE"):
        _program("    mov edx, 1\n    mov ecx, 1\n    div ecx").run()


def test_out_of_region_write_names_the_nearest_symbol():
    program = assemble_text(".DATA\nfirst DD 0\nlast DW 4 DUP(0)\n.CODE\nf PROC\n"
                            "    mov esi, OFFSET last\n    mov word ptr [esi+8], 1\n    ret\n"
                            "f ENDP\nEND f\n", "t.asm")
    with pytest.raises(MemoryFault) as e:
        program.run()
    assert e.value.address == program.symbols["last"].value + 8
    text = e.value.render()
    assert text.startswith("t.asm:7:5: mov word ptr [esi+8], 1")
    assert "write of 2 byte(s)" in text and "(nearest: last+0x8, 0x0 past the end of _DATA)" in text


def test_write_to_code_is_a_fault():
    with pytest.raises(MemoryFault, match="self-modifying"):
        _program("    mov eax, OFFSET f\n    mov byte ptr [eax], 90h").run()


def test_unknown_entry_suggests():
    with pytest.raises(PentsimError, match="unknown entry g") as e:
        _program("nop").run("g")
    assert "f" in e.value.hint


def test_step_limit():
    with pytest.raises(StepLimit, match="after 100 steps"):
        _program("top:\n    jmp top").run(max_steps=100)


def test_jump_outside_code():
    with pytest.raises(ExecFault, match="not the start of an instruction"):
        _program("    mov eax, 12345678h\n    jmp eax").run()


def test_x87_stack_overflow_sets_ie_sf_c1_and_warns():
    run = _program("\n".join(["    fld1"] * 9)).run()
    sw = run.regs["fpu_sw"]
    assert sw & 0x1 and sw & 0x40 and sw & 0x200  # IE, SF, C1 = overflow (SDM 8.5.1.1)
    assert any("overflow" in w for w in run.warnings)
    assert run.st_float(0) != run.st_float(0)  # the indefinite QNaN was loaded


def test_x87_stack_underflow_sets_ie_sf_clears_c1():
    run = _program("    fstp dword ptr out").run()
    sw = run.regs["fpu_sw"]
    assert sw & 0x1 and sw & 0x40 and not sw & 0x200
    assert run.memory("out") == struct.pack("<I", 0xFFC00000)  # indefinite as REAL4


def test_x87_after_mmx_without_emms_computes_garbage_and_warns():
    body = "    pxor mm0, mm0\n    fld val\n    fstp out"
    run = _program(body).run()
    assert run.memory("out") == struct.pack("<I", 0xFFC00000)  # not 1.5: the stack was full
    (warning,) = [w for w in run.warnings if "EMMS" in w]
    assert warning.startswith("t.asm:11:5: fld dword ptr val runs after MMX code (from "
                              "t.asm:10:5: pxor mm0, mm0)")
    clean = _program(body.replace("fld", "emms\n    fld")).run()
    assert clean.memory("out") == struct.pack("<f", 1.5) and not clean.warnings


def test_cli_fault_is_a_message_with_exit_2(tmp_path, capsys):
    path = tmp_path / "bad.asm"
    path.write_text(HEAD + "f PROC\n    xor ecx, ecx\n    div ecx\n    ret\nf ENDP\nEND f\n")
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert "fault: #DE" in err and "Traceback" not in err


def test_trace_records_mmx_x87_transitions_and_branches():
    run = _program("    pxor mm0, mm0\n    emms\n    fld val\n    fstp out\n    movd mm1, eax\n"
                   "    emms\n    mov ecx, 2\nagain:\n    dec ecx\n    jnz again").run(trace=True)
    steps = [r.instr.mnemonic for r in run.trace]
    first_fld, first_movd = steps.index("fld"), steps.index("movd")
    assert run.trace.transitions() == [(first_fld, "mmx", "x87"), (first_movd, "x87", "mmx")]
    jumps = [r.taken for r in run.trace if r.instr.mnemonic == "jne"]
    assert jumps == [True, False]
    (fstp,) = [r for r in run.trace if r.instr.mnemonic == "fstp"]
    assert [(a.size, a.write) for a in fstp.accesses] == [(4, True)]
