"""Integer forms through pentsim's interpreter, against the host CPU.

Why: test_int_oracle.py checks `alu` on its own. This test runs assembled code: every
`int_host` form and size, memory-operand forms of each family, AH/CH/DH forms, and chains
in which one lazy EFLAGS record meets the next (see interp_harness). Each form gets at least
2,000 cases, one Machine.call each. EAX, ECX and EDX are compared in full, and EFLAGS on
the bits the instruction defines. `tools/sweep_interp.py` runs the same with 100,000 cases.
"""

from __future__ import annotations

import pytest

from tests.oracle import int_host
from tests.oracle import interp_harness as interp
from tests.oracle.jit import IS_X86_64, SKIP_REASON

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)

CASES = 2_000
SEED = 0x486


@pytest.mark.parametrize("form", interp.INT_FORMS, ids=lambda form: form.text)
def test_matches_host(form: interp.IntForm) -> None:
    comparison = interp.int_compare(form, form.inputs(CASES, SEED))
    assert comparison.cases >= CASES
    assert not comparison.failures, comparison.report()


def test_forms_are_distinct() -> None:
    texts = [form.text for form in interp.INT_FORMS]
    assert len(texts) == len(set(texts))


def test_every_int_host_form_is_run() -> None:
    texts = {form.text for form in interp.INT_FORMS}
    for spec in int_host.SPECS.values():
        assert {spec.snippet(size) for size in spec.sizes} <= texts


def test_high_byte_forms_use_bits_15_to_8() -> None:
    """The AH/CH/DH forms really assemble to high-byte registers."""
    for form in interp.HIGH_BYTE_FORMS:
        operands = interp.machine(form.text).program.instructions[0].operands
        assert any(getattr(op, "reg", None) and op.reg.shift == 8 for op in operands), form.text


def test_comparison_sees_a_wrong_instruction() -> None:
    wrong = interp.IntForm("sub eax, ecx", "add eax, ecx", int_host.SPECS["add"], 32)
    assert interp.int_compare(wrong, wrong.inputs(CASES, SEED)).failures > CASES // 2
