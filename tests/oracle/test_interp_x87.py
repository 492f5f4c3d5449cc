"""x87 forms through pentsim's interpreter, against the host CPU.

Why: test_x87_oracle.py checks `f80` on its own. This test runs assembled code: loads and
stores of every size, the arithmetic in every operand form (st,st(1); st(1),st; m32; m64;
popping), the compares, FXCH and the constants. That is where the stack, TOP, the tags,
C1 and the status word are handled (see interp_harness). Each form gets 2,000 cases in one
simulated loop, with FLDCW per case cycling through the four rounding modes and the
precisions 24/53/64 (and the reserved 01). Results are compared bit for bit, and so are
the FSW bits `x87_host` compares, plus TOP, SF, ES and B (and C0/C2/C3 for compares).
`tools/sweep_interp.py` runs the same with 100,000 cases per form.
"""

from __future__ import annotations

import dataclasses

import pytest

from pentsim.exec import compile as compiled
from tests.oracle import interp_harness as interp
from tests.oracle import x87_host
from tests.oracle.jit import IS_X86_64, SKIP_REASON

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)

CASES = 2_000
SEED = 0x8087
FORMS = {form.name: form for form in interp.X87_FORMS}


@pytest.mark.parametrize("form", interp.X87_FORMS, ids=lambda form: form.name)
def test_matches_host(form: interp.X87Form) -> None:
    comparison = interp.x87_compare(form, CASES, SEED)
    assert not comparison.failures, comparison.report()


def test_every_x87_host_snippet_is_run() -> None:
    assert set(x87_host.SNIPPETS) <= set(FORMS)


def test_comparison_sees_a_missing_pop(monkeypatch: pytest.MonkeyPatch) -> None:
    """A popping form that left its operand on the stack would be caught."""
    build = compiled.BUILDERS["farith"]

    def no_pop(instr, row, ctx):
        op = build(instr, row, ctx)
        if not row.extra["pop"]:
            return op

        def run() -> int:
            nxt = op()
            st = ctx.state
            st.top = (st.top - 1) & 7
            st.tags[st.top] = 0
            return nxt
        return run

    monkeypatch.setitem(compiled.BUILDERS, "farith", no_pop)
    comparison = interp.x87_compare(FORMS["faddp"], 64, SEED)
    assert comparison.failures == 64


QNAN = 0xFFFF_C000_0000_0000_0000  # the indefinite
SNAN = 0x7FFF_A000_0000_0000_0000
UNNORMAL = 0x3FFF_4000_0000_0000_0000  # integer bit clear: an unsupported encoding


def _fixed(name: str, st0: int, source: int) -> interp.X87Form:
    """`name` with one fixed pair of operands, under every control word."""
    return dataclasses.replace(FORMS[name], inputs=lambda rng, n: ([st0] * n, [source] * n))


# Two rules for m32/m64 sources that this test found pentsim breaking (fixed since): the
# source is widened without FLD's quieting, so the NaN rules see it as it is, and its DE
# counts only if neither operand is a NaN or an unsupported encoding.


@pytest.mark.parametrize(("name", "st0", "source"), [
    ("fadd_m32", QNAN, 0x7F80_0001),  # the QNaN beats the SNaN: ST(0), not 0x7fff_c00001...
    ("fmul_m64", SNAN, 0x7FF0_0000_0000_0001),  # two SNaNs: the larger significand, ST(0)
])
def test_nan_choice_with_a_memory_source(name: str, st0: int, source: int) -> None:
    comparison = interp.x87_compare(_fixed(name, st0, source), 16, SEED)
    assert not comparison.failures, comparison.report()


@pytest.mark.parametrize(("name", "st0", "source"), [
    ("fadd_m32", QNAN, 0x0000_0001),  # nothing raised
    ("fcom_m64", UNNORMAL, 0x0000_0000_0000_0001),  # IE, and no DE
])
def test_no_denormal_exception_beside_a_nan(name: str, st0: int, source: int) -> None:
    comparison = interp.x87_compare(_fixed(name, st0, source), 16, SEED)
    assert not comparison.failures, comparison.report()
