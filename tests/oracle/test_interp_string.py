"""The string instructions through pentsim's interpreter against the host CPU, in 32-bit code;
the forms and their inputs are in tests/oracle/string_forms.py (tools/sweep_interp runs them
with 100,000 cases each).
"""

from __future__ import annotations

import pytest

from tests.oracle.jit32 import IS_X86_64, SKIP_REASON
from tests.oracle.string_forms import FORMS, N, check, records

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)


@pytest.mark.parametrize("op, suffix, prefix", FORMS,
                         ids=[f"{p or ''}{' ' if p else ''}{o}{s}" for o, s, p in FORMS])
def test_string_instruction_against_the_host(op, suffix, prefix):
    result = check(op, suffix, prefix)
    assert result.failures == 0, result.report()


def test_early_termination_is_exercised():
    """REPE and REPNE must stop early in a good share of cases, or the test proves little."""
    rec = records("cmps", 1, "repe", N, seed=9)
    from tests.oracle.interp32 import run_host

    done = run_host("repe cmps byte ptr [esi], byte ptr [edi]", rec)
    started = rec["regs"][:, 1]
    stopped_early = (started > 1) & (done["out"][:, 1] != 0)
    ran_out = (started > 1) & (done["out"][:, 1] == 0)
    assert stopped_early.mean() > 0.2 and ran_out.mean() > 0.2
