"""Hand-checked cases of the x87 forms beyond arithmetic: remainders, FSCALE, FXTRACT,
FXAM, packed BCD and the constants.

Why: the oracle tests (tests/oracle/test_x87_oracle.py) say these agree with the host CPU
on many thousands of inputs; these say what each rule is, one case at a time, with the
working in the comments, so a failure names the rule and the tests run on any host. The
constants are checked against Python's decimal module, which computes them independently.
"""

from __future__ import annotations

from decimal import Decimal, getcontext

import pytest

from pentsim.isa import f80
from pentsim.isa.f80 import C0, C1, C2, C3, DE, IE, INDEFINITE, ONE, PE, ZE, ZERO

NEAREST, DOWN, UP, CHOP = 0x037F, 0x077F, 0x0B7F, 0x0F7F
NEG = f80.SIGN_BIT
INF = 0x7FFF_8000_0000_0000_0000
QNAN = 0x7FFF_C000_0000_0000_0001


def value(x: float) -> int:
    return f80.from_float(x)


# --- FPREM and FPREM1 --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("fn", "a", "b", "expected", "cc"),
    [
        # 7 = 3 * 2 + 1: Q = 3 = 011b -> C0 = Q2 = 0, C3 = Q1 = 1, C1 = Q0 = 1
        (f80.prem, 7.0, 2.0, 1.0, C3 | C1),
        # FPREM1 rounds 3.5 to 4 = 100b: remainder 7 - 8 = -1, C0 = 1
        (f80.prem1, 7.0, 2.0, -1.0, C0),
        # -7 rem 2: the remainder takes the dividend's sign
        (f80.prem, -7.0, 2.0, -1.0, C3 | C1),
        # 7.5 / 2 = 3.75: FPREM keeps 3 (rem 1.5), FPREM1 takes 4 (rem -0.5)
        (f80.prem, 7.5, 2.0, 1.5, C3 | C1),
        (f80.prem1, 7.5, 2.0, -0.5, C0),
        # a tie: 5 / 2 = 2.5 goes to the even 2 (10b): remainder +1, C3 = 1
        (f80.prem1, 5.0, 2.0, 1.0, C3),
        # an exact multiple: remainder +0 with the dividend's sign, Q = 4 = 100b
        (f80.prem, 8.0, 2.0, 0.0, C0),
        (f80.prem, -8.0, 2.0, -0.0, C0),
        # |a| < |b|: Q = 0, a itself
        (f80.prem, 0.25, 3.0, 0.25, 0),
    ],
)
def test_remainders(fn, a: float, b: float, expected: float, cc: int) -> None:
    assert fn(value(a), value(b)) == (value(expected), cc)


def test_partial_remainder_reduces_by_a_multiple_of_32_exponents() -> None:
    # a = 2**100, b = 3: D = 100 - 1 = 99 >= 64, N = 32 + 99 % 32 = 35, so the CPU subtracts
    # 3 * 2**64 * trunc(2**100 / (3 * 2**64)) = 3 * 2**64 * 22906492245 and sets C2.
    a, b = f80.from_int(1)[0] + (100 << 64), value(3.0)
    q = 2**100 // (3 * 2**64)
    rest = 2**100 - 3 * 2**64 * q
    result, flags = f80.prem(a, b)
    assert flags == C2
    assert result == f80.from_int(rest >> 64)[0] + (64 << 64)  # rest is a multiple of 2**64
    assert rest < 3 * 2**64  # the remainder of that step: the next FPREM goes on from there


@pytest.mark.parametrize(
    ("a", "b", "expected", "flags"),
    [
        (INF, ONE, INDEFINITE, IE),  # infinite dividend
        (ONE, ZERO, INDEFINITE, IE),  # zero divisor
        (value(-0.0), ONE, value(-0.0), 0),  # a zero dividend is returned
        (ONE, INF, ONE, 0),  # an infinite divisor leaves a, Q = 0
        (0x0000_8000_0000_0000_0001, INF, 0x0001_8000_0000_0000_0001, DE),  # re-encoded
        (QNAN, ONE, QNAN, 0),
    ],
)
def test_remainder_special_operands(a: int, b: int, expected: int, flags: int) -> None:
    assert f80.prem(a, b) == (expected, flags)


# --- FSCALE, FXTRACT, FXAM ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("a", "b", "cw", "expected", "flags"),
    [
        (value(3.0), value(2.9), NEAREST, value(12.0), 0),  # trunc(2.9) = 2
        (value(3.0), value(-2.9), NEAREST, value(0.75), 0),  # trunc(-2.9) = -2
        (value(3.0), value(0.5), NEAREST, value(3.0), 0),  # trunc(0.5) = 0
        (value(-0.0), INF, NEAREST, INDEFINITE, IE),  # 0 * 2**inf
        (value(5.0), INF | NEG, NEAREST, ZERO, 0),  # 5 * 2**-inf = +0
        (value(-5.0), INF, NEAREST, INF | NEG, 0),
        # 1.5 * 2**-16446 lies between the denormals 1 and 2 (times 2**-16445), at 0.75: it
        # rounds to 1 under nearest, with UE and PE, and to 0 under chop
        (value(1.5), f80.from_int(-16446)[0], NEAREST, 1, f80.UE | PE | C1),
        (value(1.5), f80.from_int(-16446)[0], CHOP, 0, f80.UE | PE),
        # 2**16384 overflows: infinity under nearest, the largest finite value under chop
        (ONE, f80.from_int(16384)[0], NEAREST, INF, f80.OE | PE | C1),
        (ONE, f80.from_int(16384)[0], CHOP, 0x7FFE_FFFF_FFFF_FFFF_FFFF, f80.OE | PE),
        # PC does not apply: 1 + 2**-63 keeps its 64 bits at PC = 24
        (ONE + 1, ONE, 0x007F, 0x4000_8000_0000_0000_0001, 0),
    ],
)
def test_scale(a: int, b: int, cw: int, expected: int, flags: int) -> None:
    assert f80.scale(a, b, cw) == (expected, flags)


@pytest.mark.parametrize(
    ("a", "exponent", "significand", "flags"),
    [
        (value(10.0), value(3.0), value(1.25), 0),  # 10 = 1.25 * 2**3
        (value(-0.375), value(-2.0), value(-1.5), 0),
        (value(-0.0), INF | NEG, value(-0.0), ZE),  # zero: -inf and the zero, ZE
        (INF | NEG, INF, INF | NEG, 0),
        # the denormal 2**-16445 is 1.0 * 2**-16445: normalised, with DE
        (0x0000_0000_0000_0000_0001, f80.from_int(-16445)[0], ONE, DE),
    ],
)
def test_extract(a: int, exponent: int, significand: int, flags: int) -> None:
    assert f80.extract(a) == (exponent, significand, flags)


@pytest.mark.parametrize(
    ("a", "cc"),
    [
        (ZERO | NEG, C3 | C1),
        (ONE, C2),
        (INF | NEG, C2 | C0 | C1),
        (QNAN, C0),
        (0x7FFF_8000_0000_0000_0001, C0),  # an SNaN is a NaN too, and raises nothing
        (0x0000_0000_0000_0000_0001, C3 | C2),  # denormal
        (0x0000_8000_0000_0000_0000, C3 | C2),  # pseudo-denormal: a denormal to FXAM
        (0x3FFF_4000_0000_0000_0000, 0),  # unnormal: unsupported
    ],
)
def test_examine(a: int, cc: int) -> None:
    assert f80.examine(a) == cc


# --- packed BCD --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("bcd", "expected"),
    [
        (0x12345, f80.from_int(12345)[0]),
        (0x80 << 72 | 0x99, f80.from_int(-99)[0]),
        (0x80 << 72, ZERO | NEG),  # -0
        (0x7F << 72 | 0x1, ONE),  # only bit 79 of the sign byte counts
        (0xFF, f80.from_int(165)[0]),  # nibbles above 9 weigh as they are: 15 * 10 + 15
        (int("9" * 18, 16), f80.from_int(10**18 - 1)[0]),
    ],
)
def test_from_bcd(bcd: int, expected: int) -> None:
    assert f80.from_bcd(bcd) == (expected, 0)


@pytest.mark.parametrize(
    ("x", "cw", "expected", "flags"),
    [
        (value(2.5), NEAREST, 0x2, PE),
        (value(-2.5), DOWN, 0x80 << 72 | 0x3, PE | C1),
        (value(-0.3), NEAREST, 0x80 << 72, PE),  # rounded to zero, the sign stays
        (value(1e17), NEAREST, 0x1 << 68, 0),
        (f80.from_int(10**18 - 1)[0], NEAREST, int("9" * 18, 16), 0),
        (f80.from_int(10**18)[0], NEAREST, f80.BCD_INDEFINITE, IE),  # 19 digits
        (0x0000_0000_0000_0000_0001, NEAREST, 0, PE),  # no DE, as FIST
        (QNAN, NEAREST, f80.BCD_INDEFINITE, IE),
    ],
)
def test_to_bcd(x: int, cw: int, expected: int, flags: int) -> None:
    assert f80.to_bcd(x, cw) == (expected, flags)


# --- constants ---------------------------------------------------------------------------------


def _exact_constants() -> dict[str, Decimal]:
    getcontext().prec = 60
    ln2, ln10 = Decimal(2).ln(), Decimal(10).ln()
    pi = Decimal(0)
    for k in range(50):  # Bailey-Borwein-Plouffe: each term adds more than a digit
        pi += (Decimal(4) / (8 * k + 1) - Decimal(2) / (8 * k + 4) - Decimal(1) / (8 * k + 5)
               - Decimal(1) / (8 * k + 6)) / Decimal(16) ** k
    return {"pi": pi, "l2t": ln10 / ln2, "l2e": 1 / ln2, "lg2": ln2 / ln10, "ln2": ln2}


def _round_decimal(x: Decimal, rc: int) -> int:
    """x > 0 rounded to a 64-bit significand under RC, from 60 digits (x is irrational,
    so it is never a tie, and 60 digits leave no doubt on which side it lies)."""
    exp = 0
    while x >= 2:
        x, exp = x / 2, exp + 1
    while x < 1:
        x, exp = x * 2, exp - 1
    scaled = x * 2**63
    low = int(scaled)
    up = {0: scaled - low > Decimal(0.5), 1: False, 2: True, 3: False}[rc]
    sig = low + up
    if sig >> 64:
        sig, exp = sig >> 1, exp + 1
    return (exp + 16383) << 64 | sig


@pytest.mark.parametrize("name", ["pi", "l2t", "l2e", "lg2", "ln2"])
@pytest.mark.parametrize("rc", range(4))
def test_constants_round_the_exact_value(name: str, rc: int) -> None:
    expected = _round_decimal(_exact_constants()[name], rc)
    assert f80.constant(name, 0x007F | rc << 10) == (expected, 0)
