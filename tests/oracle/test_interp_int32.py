"""The rest of the P5 integer set through pentsim's interpreter, against the host CPU running
the same 32-bit code (tests/oracle/jit32.py); the forms and their inputs are in
tests/oracle/int32_forms.py (tools/sweep_interp runs them with 100,000 cases each).
"""

from __future__ import annotations

import pytest

from tests.oracle.int32_forms import FORMS, check
from tests.oracle.jit32 import IS_X86_64, SKIP_REASON

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)


@pytest.mark.parametrize("form", FORMS, ids=[f[0] for f in FORMS])
def test_form_against_the_host(form):
    result = check(form)
    assert result.failures == 0, result.report()
