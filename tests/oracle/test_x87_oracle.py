"""pentsim.isa.f80 against the host CPU's x87 unit, bit for bit, flag for flag.

Why: the expected values come only from the host CPU (tests/oracle/x87_host.py), so an error
in our reading of the Intel rules cannot hide on both sides of a comparison. Every op in
`x87_host.CASES` runs under every control word in `x87_host.CONTROL_WORDS` (the four RC
values crossed with PC = 24, 53, 64 and the reserved 01): for the ops PC applies to, that
checks that it does, for the others that it does not. Each (op, CW) pair is one native call
over 2,000 inputs from a fixed seed; FLDPI, which has no operands, runs once per CW.
`tools/sweep_x87.py` runs the same comparison with 100,000 cases per op.
"""

from __future__ import annotations

import pytest

from pentsim.isa import f80
from tests.oracle import x87_host as host
from tests.oracle.jit import IS_X86_64, SKIP_REASON

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)

SEED = 0x8087
CASES_PER_CW = 2_000


@pytest.mark.parametrize("cw", host.CONTROL_WORDS, ids=lambda cw: f"cw{cw:04x}")
@pytest.mark.parametrize("case", host.CASES, ids=lambda case: case.op)
def test_matches_host(case: host.OracleCase, cw: int) -> None:
    found = host.mismatches(case, cw, CASES_PER_CW, SEED)
    assert not found, f"{len(found)} mismatches, the first ones:\n" + "\n".join(found[:10])


def test_every_snippet_is_compared() -> None:
    assert sorted(case.op for case in host.CASES) == sorted(host.SNIPPETS)


@pytest.mark.parametrize(
    ("cw", "value", "expected", "status"),
    [
        (0x037F, 2.5, 2, f80.PE),
        (0x037F, 3.5, 4, f80.PE | f80.C1),
        (0x0F7F, 3.5, 3, f80.PE),
        (0x0F7F, -3.5, 0xFFFF_FFFD, f80.PE),
        (0x037F, 1e10, 0x8000_0000, f80.IE),
        (0x0F7F, -1e10, 0x8000_0000, f80.IE),
    ],
)
def test_documented_fistp_facts(cw: int, value: float, expected: int, status: int) -> None:
    """oracles.md section 5 (FLD m32, then FISTP m32), on the host and in f80."""
    single = f80.to_f32(f80.from_float(value), 0x037F)[0]  # all six values are exact singles
    loaded, _ = host.run("fld_m32", [cw], [single])
    results, sws = host.run("fistp_m32", [cw], loaded)
    assert (results[0], sws[0] & host.ARITH_FLAGS) == (expected, status)
    assert f80.to_int(loaded[0], cw, 32) == (expected, status)
