"""Every MMX form through pentsim's interpreter, against the host CPU.

Why: test_mmx_oracle.py checks `mmx_ops` on its own. This test runs each `mmx_host` form as
assembled code (operand plumbing, memory operands, MOVD/MOVQ in every direction, the x87
aliasing) and compares it with the host, in two ways (see interp_harness):

- values: 2,000 cases from `mmx_host.inputs`, in a simulated loop, one Machine.call per form;
- aliasing: 2,000 cases, one call each, from random x87 states. All eight physical
  registers, the FSW (TOP = 0) and the tags are compared with FNSAVE on the host.

`tools/sweep_interp.py` runs the same checks with 100,000 cases per form.
"""

from __future__ import annotations

import pytest

from pentsim.exec import compile as compiled
from tests.oracle import interp_harness as interp
from tests.oracle.jit import IS_X86_64, SKIP_REASON
from tests.oracle.mmx_host import FORMS, MmxForm, inputs

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)

CASES = 2_000
SEED = 0x55C1


@pytest.mark.parametrize("form", FORMS, ids=lambda form: form.text)
def test_values_match_host(form: MmxForm) -> None:
    a, b = inputs(form, CASES, SEED)
    comparison = interp.mmx_values(form, a, b)
    assert comparison.cases == CASES
    assert not comparison.failures, comparison.report()


@pytest.mark.parametrize("form", FORMS, ids=lambda form: form.text)
def test_aliasing_matches_host(form: MmxForm) -> None:
    comparison = interp.mmx_aliasing(form, CASES, SEED)
    assert comparison.cases == CASES
    assert not comparison.failures, comparison.report()


def test_aliasing_check_sees_a_lost_exponent(monkeypatch: pytest.MonkeyPatch) -> None:
    """An MMX op that left R0's old sign/exponent in place would be caught."""
    build = compiled.BUILDERS["mmx"]

    def forgetful(instr, row, ctx):
        op = build(instr, row, ctx)

        def run() -> int:
            nxt = op()
            ctx.state.sexp[0] = 0x3FFF
            return nxt
        return run

    monkeypatch.setitem(compiled.BUILDERS, "mmx", forgetful)
    form = next(form for form in FORMS if form.text == "paddw mm0, mm1")
    comparison = interp.mmx_aliasing(form, 50, SEED)
    assert comparison.failures == 50
    assert "R0" in comparison.examples[0].fields
