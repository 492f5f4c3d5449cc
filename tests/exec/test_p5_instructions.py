"""Instructions the host cannot check the same way, with expectations worked from the SDM.

ENTER and LEAVE store stack addresses (which differ between the host and pentsim), CPUID
and RDTSC return pentsim's fixed values by design, and BOUND and AAM 0 fault (a fault on the
host would kill the test process).
"""

from __future__ import annotations

import pytest

from pentsim.exec import Machine
from pentsim.exec.faults import ExecFault
from pentsim.exec.machine import STACK_TOP
from pentsim.masm import MasmError, assemble_text


def _machine(code: str, data: str = "") -> Machine:
    return Machine(assemble_text(f".586\n.MODEL FLAT\n.DATA\nd DD 0\n{data}\n.CODE\nf PROC\n"
                                 f"{code}\n    ret\nf ENDP\nEND f\n", "t.asm"))


def test_enter_with_nesting_copies_the_frame_pointers():
    # ENTER 8, 3 (SDM "ENTER"): push EBP; frame = ESP; push [EBP-4]; push [EBP-8]; push
    # frame; EBP = frame; ESP -= 8. Then the listing reads what ENTER pushed.
    m = _machine("    mov ebp, esp\n    sub ebp, 64\n    mov dword ptr [ebp-4], 11\n"
                 "    mov dword ptr [ebp-8], 22\n    mov ebx, ebp\n    enter 8, 3\n"
                 "    mov eax, [ebp]\n    mov ecx, [ebp-4]\n    mov edx, [ebp-8]\n"
                 "    mov esi, [ebp-12]\n    lea edi, [ebp-20]\n    sub edi, esp\n"
                 "    leave\n    sub ebx, ebp")
    m.call()
    g = m.state.gpr
    entry_esp = STACK_TOP - 4
    frame = entry_esp - 4
    assert (g[0], g[1], g[2], g[6]) == (entry_esp - 64, 11, 22, frame)
    assert g[7] == 0  # ESP = frame - 12 (three pushes) - 8
    assert g[3] == 0 and g[4] == STACK_TOP  # LEAVE restored EBP and ESP


def test_cpuid_answers_as_a_p55c():
    m = _machine("    xor eax, eax\n    cpuid\n    mov d, ebx\n    mov eax, 1\n    cpuid")
    m.call()
    assert m.read("d") == b"Genu"
    assert (m.state.gpr[0], m.state.gpr[2]) == (0x543, 0x008001BF)


def test_rdtsc_counts_its_reads():
    m = _machine("    rdtsc\n    mov ebx, eax\n    rdtsc\n    sub eax, ebx")
    m.call()
    assert (m.state.gpr[0], m.state.gpr[2]) == (1, 0)


@pytest.mark.parametrize("value, faults", [(-5, False), (5, False), (-6, True), (6, True)])
def test_bound_faults_outside_the_range(value, faults):
    m = _machine(f"    mov eax, {value}\n    bound eax, b", "b DD -5, 5")
    if faults:
        with pytest.raises(ExecFault, match=r"#BR bound range exceeded: BOUND eax"):
            m.call()
    else:
        m.call()


def test_aam_zero_is_a_divide_error():
    with pytest.raises(ExecFault, match="#DE divide error: AAM"):
        _machine("    aam 0").call()


def test_popf_setting_tf_is_a_fault():
    with pytest.raises(ExecFault, match="sets TF"):
        _machine("    push 100h\n    popfd").call()


def test_cpuid_detection_idiom_sees_the_id_bit_toggle():
    m = _machine("    pushfd\n    pop eax\n    mov ecx, eax\n    xor eax, 200000h\n"
                 "    push eax\n    popfd\n    pushfd\n    pop eax\n    xor eax, ecx")
    m.call()
    assert m.state.gpr[0] == 0x200000


@pytest.mark.parametrize("mnemonic", ["cli", "int 21h", "lds eax, d", "retf", "in al, dx",
                                      "cmove eax, ebx", "jcxz l", "fcomi st, st(1)"])
def test_excluded_instructions_say_why(mnemonic):
    with pytest.raises(MasmError, match="is not supported in flat user code"):
        _machine(f"l:\n    {mnemonic}")
