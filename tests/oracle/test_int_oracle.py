"""Differential tests: `pentsim.isa.alu` against the host CPU, for every integer form.

Each (form, size) in `int_host.SPECS` runs a fixed-seed batch of at least `CASES` cases in a
single native call: the full grid of boundary operands (and counts 0..33, 63, 64, 255 for
shifts and rotates, each with CF clear and set), then random ones. Registers and the flags
the SDM defines are compared. DIV/IDIV faults cannot go to the host (SIGFPE would kill the
run), so the #DE rule is checked against the SDM's definition here, and only the cases that
rule lets through are run natively.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np
import pytest

from pentsim.isa import alu
from tests.oracle import int_host
from tests.oracle.jit import IS_X86_64, SKIP_REASON

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)

CASES = 2000
SEED = 20240601

FORMS = [(spec, size) for spec in int_host.SPECS.values() for size in spec.sizes]


def _report(result: int_host.Result) -> str:
    lines = [f"{result.failures} of {result.cases} cases differ, for example:"]
    return "\n".join(lines + [f"  {m}" for m in result.examples])


@pytest.mark.parametrize(
    ("spec", "size"), FORMS, ids=[f"{spec.name}-{size}" for spec, size in FORMS]
)
def test_matches_host(spec: int_host.OpSpec, size: int) -> None:
    result = int_host.check_random(spec, size, CASES, SEED)
    assert result.cases >= CASES
    assert result.failures == 0, _report(result)


def test_every_flag_rule_is_checked() -> None:
    assert set(alu.FLAG_RULES) <= set(int_host.SPECS)


def test_every_condition_is_checked() -> None:
    for cc in alu.CONDITION_CODES:
        assert {f"set{cc}", f"j{cc}"} <= set(int_host.SPECS)


def test_harness_catches_a_wrong_model() -> None:
    sub = int_host.SPECS["sub"]
    wrong = dataclasses.replace(sub, model=int_host.binary("sub", alu.add))
    assert int_host.check_random(wrong, 32, CASES, SEED).failures > 0


def _quotient_fits(dividend: int, divisor: int, size: int, signed: bool) -> bool:
    """The SDM's #DE rule, written out independently of alu: no fault iff the divisor is
    non-zero and the quotient (truncated toward zero for IDIV) fits the destination."""
    if signed:
        n, d = alu.to_signed(dividend, 2 * size), alu.to_signed(divisor, size)
        return d != 0 and -(2 ** (size - 1)) <= int(Fraction(n, d)) <= 2 ** (size - 1) - 1
    return divisor != 0 and dividend // divisor <= 2**size - 1


def _near_the_limit(rng: np.random.Generator, size: int, signed: bool, n: int):
    """Dividend/divisor pairs, about half of them faulting: uniform dividends, zero divisors,
    and quotients just inside and just outside the destination's range."""
    divisors = int_host.operands(rng, n, size).tolist()
    dividends = []
    limits = (-(2 ** (size - 1)), 2 ** (size - 1) - 1) if signed else (0, 2**size - 1)
    for i, d in enumerate(divisors):
        if i % 3 == 0:
            dividends.append(int(rng.integers(0, 2**63)) % 2 ** (2 * size))
            continue
        dv = alu.to_signed(d, size) if signed else d
        q = limits[i % 2] + int(rng.integers(-2, 3))
        r = int(rng.integers(0, abs(dv))) if dv else 0
        dividends.append((q * dv + (r if q * dv >= 0 else -r)) % 2 ** (2 * size))
    return dividends, divisors


@pytest.mark.parametrize("size", int_host.ALL)
@pytest.mark.parametrize("name", ["div", "idiv"])
def test_divide_error_follows_the_sdm_rule(name: str, size: int) -> None:
    signed = name == "idiv"
    fn = alu.idiv if signed else alu.div
    rng = np.random.default_rng([SEED, size, signed])
    dividends, divisors = _near_the_limit(rng, size, signed, CASES)
    valid = ([], [])
    for dividend, divisor in zip(dividends, divisors, strict=True):
        if _quotient_fits(dividend, divisor, size, signed):
            valid[0].append(dividend)
            valid[1].append(divisor)
        else:
            with pytest.raises(alu.DivideError):
                fn(dividend, divisor, size)
    assert CASES // 4 < len(valid[0]) < CASES * 3 // 4  # both outcomes well covered
    inputs = int_host.divide_case(rng, size, *valid)
    result = int_host.check(int_host.SPECS[name], size, inputs)
    assert result.failures == 0, _report(result)
