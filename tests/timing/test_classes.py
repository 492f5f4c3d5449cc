"""Every form of the instruction table has a timing class, and the data-dependent ones follow
their sources (docs/timing-rules.md; A00 = Agner Fog §28.1/§28.2, A97 = his 1997 text,
P54C-M = the measured P54C table in docs/data/)."""

from __future__ import annotations

import pytest

from pentsim.isa.mnemonics import FAMILY
from pentsim.latency.bench import example
from pentsim.latency.forms import table_forms
from pentsim.masm import assemble_text
from pentsim.masm.errors import PentsimError
from pentsim.timing import Options
from pentsim.timing.classes import timing_class
from pentsim.timing.static import static_info
from tests.timing import run

# Forms iced can encode that the assembler rejects on purpose, with its reason.
REJECTED = {"BSWAP r16": "BSWAP of a 16-bit register is undefined"}


def test_every_form_of_the_instruction_table_has_a_timing_class():
    forms = table_forms()
    assert len(forms) > 700
    rejected, classes = {}, 0
    for form in forms:
        line = example(form)
        try:
            program = assemble_text(f".586\n.MMX\n.MODEL FLAT\n.CODE\nf PROC\n{line}\nf ENDP\n"
                                    "END\n")
        except PentsimError as e:
            rejected[str(form)] = e.message.splitlines()[0]
            continue
        for cpu in ("p55c", "p54c") if FAMILY[form.mnemonic] != "mmx" else ("p55c",):
            tc = static_info(program.instructions[0], Options(cpu=cpu)).tc
            assert tc.clocks > 0 and tc.pairing in ("UV", "PU", "PV", "NP"), form
            assert tc.source, form
        classes += 1
    assert rejected == REJECTED
    assert classes == len(forms) - len(REJECTED)


@pytest.mark.parametrize("op, n, clocks", [("lodsb", 3, 7 + 3 * 3), ("stosd", 4, 10 + 4),
                                           ("movsb", 2, 12 + 2), ("scasw", 0, 9),
                                           ("cmpsd", 5, 8 + 4 * 5)])
def test_rep_string_clocks_follow_the_iterations(op: str, n: int, clocks: int):
    # A00 §28.1: REP LODS 7+3n, REP STOS 10+n, REP MOVS 12+n, REP SCAS 9+4n, REP CMPS
    # 8+4n, n counted from the run. ESI/EDI point 1 KB apart (no bank conflicts); REPE on
    # zeroed buffers runs all n iterations.
    prefix = "repe" if op.startswith(("scas", "cmps")) else "rep"
    r = run(f"    lea edi, [esi+1024]\n    mov ecx, {n}\n    xor eax, eax\n    {prefix} {op}\n"
            "    neg edx", warm=True)
    k = r.step_of(prefix)
    assert r.gap(k, k + 1) == clocks


@pytest.mark.parametrize("value, op, clocks", [(1, "bsf", 11), (0x80, "bsf", 11 + 2 * 7),
                                               (0x80000000, "bsr", 11), (1, "bsr", 11 + 62),
                                               (0, "bsf", 6), (0, "bsr", 7)])
def test_bitscan_clocks_follow_the_bits_scanned(value: int, op: str, clocks: int):
    # A97: BSF/BSR take about 11 + 2n clocks for n bits scanned (A00: 7-73, 73 = 11 + 2*31);
    # a zero source: BSF 6, BSR 7 (P54C-M lines 313-317).
    r = run(f"    mov ebx, {value}\n    neg ecx\n    {op} eax, ebx\n    neg edx")
    k = r.step_of(op)
    assert r.gap(k, k + 1) == clocks


def test_cpuid_clocks_follow_the_leaf():
    # P54C-M lines 556-557: MOV EAX,leaf + CPUID take 15 clocks for leaf 0, 17 for leaf 1
    # (CPUID overwrites EAX, so the benchmark sets it each time): CPUID 14 and 16, inside
    # Agner's 13-16 (A00 §28.1).
    for leaf, clocks in ((0, 14), (1, 16)):
        r = run(f"    mov eax, {leaf}\n    neg ecx\n    cpuid\n    neg edx")
        assert r.gap(2, 3) == clocks


def test_p54c_differences_are_the_descriptions():
    # RDTSC in user mode: PMMX 13 (A00 §28.1 note j), P54C 12 measured; LAHF/SAHF: A00 2,
    # P54C 3 measured.
    program = assemble_text(".586\n.MODEL FLAT\n.CODE\nf PROC\nrdtsc\nlahf\nsahf\nf ENDP\nEND\n")
    for cpu, expected in (("p55c", (13, 2, 2)), ("p54c", (12, 3, 3))):
        got = tuple(static_info(i, Options(cpu=cpu)).tc.clocks for i in program.instructions)
        assert got == expected
    assert "P54C-M" in static_info(program.instructions[0], Options(cpu="p54c")).tc.source
    assert timing_class(program.instructions[0]).clocks == 13


def test_pusha_takes_nine_when_sp_is_divisible_by_four():
    # A00 §28.1: PUSHA/POPA 5-9, 9 if SP is divisible by 4 (16-bit). ESP is 4-aligned in the
    # harness; SUB ESP,2 first makes it not.
    for setup, clocks in (("", 9), ("    sub esp, 2\n", 5)):
        r = run(f"{setup}    neg ecx\n    pusha\n    neg edx\n    popa\n    neg eax\n"
                + ("    add esp, 2" if setup else ""))
        k = r.step_of("pusha")
        assert r.gap(k, k + 1) == clocks
        assert r.gap(k + 2, k + 3) == clocks
