"""pentsim's MMX semantics against the host CPU, every instruction and operand form.

The expected values come only from the host CPU (tests/oracle/mmx_host.py). Each form gets
2,000 cases (40% uniform, 60% edge values) from a fixed seed, in one native call per form.
`tools/sweep_mmx.py` runs the same comparison with 100,000 cases per form.
"""

from __future__ import annotations

import pytest

from pentsim.isa.mmx_ops import MMX_OPS, MMX_SHIFTS
from tests.oracle.jit import IS_X86_64, SKIP_REASON, assemble64
from tests.oracle.mmx_host import FORMS, SHIFT_IMMEDIATES, MmxForm, compare, inputs

CASES = 2_000
SEED = 0x55C

needs_host = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)


@needs_host
@pytest.mark.parametrize("form", FORMS, ids=lambda form: form.text)
def test_form_matches_host(form: MmxForm) -> None:
    a, b = inputs(form, CASES, SEED)
    comparison = compare(form, a, b)
    assert not comparison.mismatches, comparison.report()


def test_every_op_has_every_form() -> None:
    texts = {form.text for form in FORMS}
    for mnemonic in MMX_OPS:
        assert f"{mnemonic} mm0, mm1" in texts
        assert f"{mnemonic} mm0, qword ptr [rdi+8]" in texts
    for mnemonic in MMX_SHIFTS:
        assert {f"{mnemonic} mm0, {imm}" for imm in SHIFT_IMMEDIATES} <= texts
    assert {form.operands for form in FORMS if form.mnemonic == "movd"} == {
        "mm, r32", "r32, mm", "mm, m32", "m32, mm"}


def test_keystone_assembles_each_form_as_written() -> None:
    """The oracle is only as good as the encoding: decode each instruction independently."""
    from iced_x86 import Decoder, Formatter, FormatterSyntax

    formatter = Formatter(FormatterSyntax.INTEL)
    for form in FORMS:
        code = assemble64(form.text)
        decoded = list(Decoder(64, code))
        assert len(decoded) == 1 and decoded[0].len == len(code), form.text
        assert formatter.format_mnemonic(decoded[0]) == form.mnemonic, form.text
        if form.imm is not None:
            assert decoded[0].immediate8 == form.imm, form.text
