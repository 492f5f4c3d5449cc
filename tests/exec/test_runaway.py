"""Runs that get away: a PROC with no RET and endless recursion stop with a message."""

from __future__ import annotations

import pytest

from pentsim.cli import main
from pentsim.exec import ExecFault
from pentsim.masm import assemble_text
from pentsim.timing import time_call

NO_RET = ".586\n.MODEL FLAT\n.CODE\nf PROC\nnop\nf ENDP\nEND\n"
RECURSES = (".586\n.MODEL FLAT\n.CODE\nf PROC\n    call g\n    ret\nf ENDP\n"
            "g PROC\n    push eax\n    call g\n    ret\ng ENDP\nEND f\n")
PAST_THE_END = "execution ran past the end of f (no RET?)"


def test_a_proc_without_ret_is_a_fault_naming_its_last_instruction():
    with pytest.raises(ExecFault) as e:
        assemble_text(NO_RET, "t.asm").run()
    assert e.value.render().startswith(f"t.asm:5:1: nop (at 0x00400000, f): fault: "
                                       f"{PAST_THE_END}")


def test_a_proc_without_ret_is_a_fault_when_traced_and_timed():
    with pytest.raises(ExecFault, match=r"ran past the end of f \(no RET\?\)"):
        time_call(assemble_text(NO_RET, "t.asm"))


def test_a_jump_to_a_label_after_the_last_instruction_runs_past_the_end():
    text = ".586\n.MODEL FLAT\n.CODE\nf PROC\n    jmp done\n    nop\ndone:\nf ENDP\nEND\n"
    with pytest.raises(ExecFault, match="ran past the end of f"):
        assemble_text(text, "t.asm").run()


@pytest.mark.parametrize("command", ["run", "report"])
def test_the_cli_says_so_with_exit_2(tmp_path, capsys, command):
    path = tmp_path / "noret.asm"
    path.write_text(NO_RET)
    assert main([command, str(path)]) == 2
    err = capsys.readouterr().err
    assert PAST_THE_END in err and "noret.asm:5:1: nop" in err and "Traceback" not in err


def test_endless_recursion_says_the_stack_overflowed_with_depth_and_returns():
    with pytest.raises(ExecFault) as e:
        assemble_text(RECURSES, "t.asm").run()
    text = e.value.render()
    # 64 KiB of stack is 16384 words: the harness's return address, f's call to g, then
    # two words per level of g (its return address and EAX): 8191 levels, 8192 calls.
    assert text.startswith("t.asm:9:5: push eax (at 0x00400006, g): fault: the stack "
                           "overflowed (64 KiB) after 8192 nested call(s)")
    assert "newest first: g+0x6 (after the CALL at t.asm:10) x8191, f+0x5 (after the CALL " \
           "at t.asm:5)" in text
    assert "no region near it" not in text


def test_a_write_far_below_the_stack_is_still_an_ordinary_fault():
    text = (".586\n.MODEL FLAT\n.CODE\nf PROC\n    mov dword ptr [esp-100000h], 1\n    ret\n"
            "f ENDP\nEND\n")
    with pytest.raises(ExecFault) as e:
        assemble_text(text, "t.asm").run()
    assert "outside every memory region" in e.value.render()
    assert "stack overflowed" not in e.value.render()
