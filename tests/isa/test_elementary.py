"""pentsim.isa.elementary keeps the error bounds it claims.

Why: f80's transcendentals are correctly rounded only if every `Approx(m, e, err)` really
contains the exact value (Ziv's loop trusts the interval). The end results are checked in
test_f80_transcendental.py; this checks the intervals themselves, at a low precision where
a bound that is too tight would show, against the independent decimal reference.
"""

from __future__ import annotations

import random
from decimal import localcontext
from fractions import Fraction

import pytest

from pentsim.isa import elementary as el
from tests.isa import decimal_reference as ref

BITS = (20, 64, 130)
CASES = 150


def _inside(approx: el.Approx, sign: int, exact, what: str) -> None:
    """The reference value (itself within RELATIVE_ERROR) lies in the claimed interval.
    (Decimal's abs() and unary minus would round to the default 28 digits: callers pass
    copy_abs() values.)"""
    value = Fraction(exact)
    m = Fraction(approx.m) * Fraction(2) ** approx.e
    slack = abs(value) * ref.RELATIVE_ERROR
    assert abs((-1) ** sign * m - value) <= approx.err * Fraction(2) ** approx.e + slack, what
    assert approx.m > approx.err, what  # the bound leaves a usable interval


def _x(rng: random.Random, lo: int, hi: int) -> tuple[int, int]:
    """A 64-bit significand with a random exponent: (m, e) for m * 2**e."""
    return 1 << 63 | rng.getrandbits(63), rng.randrange(lo, hi) - 63


@pytest.mark.parametrize("bits", BITS)
def test_sin_cos_tan(bits: int) -> None:
    rng = random.Random(bits)
    for _ in range(CASES):
        m, e = _x(rng, -30, 63)
        x = Fraction(m) * Fraction(2) ** e
        s, c = ref.sin_cos(x)
        (s_sign, s_approx), (c_sign, c_approx) = el.sin_cos(m, e, bits)
        _inside(s_approx, s_sign, s, f"sin {m:#x}*2**{e}")
        _inside(c_approx, c_sign, c, f"cos {m:#x}*2**{e}")
        t_sign, t_approx = el.tan(m, e, bits)
        _inside(t_approx, t_sign, ref.tan(x), f"tan {m:#x}*2**{e}")


@pytest.mark.parametrize("bits", BITS)
def test_atan2_and_exp2m1(bits: int) -> None:
    rng = random.Random(bits + 1)
    for _ in range(CASES):
        (ym, ye), (xm, xe) = _x(rng, -40, 40), _x(rng, -40, 40)
        negative = bool(rng.getrandbits(1))
        y, x = Fraction(ym) * Fraction(2) ** ye, Fraction(xm) * Fraction(2) ** xe
        exact = ref.atan2(y, -x if negative else x)
        _inside(el.atan2(ym, ye, negative, xm, xe, bits), 0, exact.copy_abs(), "atan2")
        m, e = _x(rng, -60, 0)
        value = Fraction(m) * Fraction(2) ** e
        _inside(el.exp2m1(m, e, negative, bits), 0,
                ref.exp2m1(-value if negative else value).copy_abs(), "exp2m1")


@pytest.mark.parametrize("bits", BITS)
def test_log2(bits: int) -> None:
    rng = random.Random(bits + 2)
    for _ in range(CASES):
        m, e = _x(rng, -60, 60)
        if rng.getrandbits(1):  # near 1: the value is tiny and computed relative to it
            m, e = 1 << 63 | rng.getrandbits(rng.randrange(1, 63)) | 1, -63
        sign, approx = el.log2(m, e, bits)
        _inside(approx, sign, ref.log2(Fraction(m) * Fraction(2) ** e), f"log2 {m:#x}*2**{e}")
    with pytest.raises(ValueError):
        el.log2(1 << 40, 3, bits)


def test_constants() -> None:
    for f in (0, 1, 63, 64, 65, 200, 300):  # the reference's pi has some 400 bits
        with ref.localcontext(ref.Context(prec=150)):
            pi, ln2 = ref._pi(), ref.Decimal(2).ln()
        assert abs(Fraction(el.pi_fixed(f)) - Fraction(pi) * 2**f) <= 4
        assert abs(Fraction(el.ln2_fixed(f)) - Fraction(ln2) * 2**f) <= 4


def test_nearest_half_pi_against_the_decimal_reference() -> None:
    # The timing model's FSIN/FCOS classes read k (exact) and |r| from nearest_half_pi; the
    # reference reduces with a 120-digit pi. Random 64-bit x from 2**-3 to 2**63, and the
    # arguments on a boundary: FLDPI's value / 4 lies above pi/4 (k = 1), the double pi/4
    # below it (k = 0).
    rng = random.Random(7)
    cases = [_x(rng, -3, 64) for _ in range(CASES)]
    cases += [(0xC90FDAA22168C235, -64), (int(Fraction(0.7853981633974483) * 2**64), -64)]
    for m, e in cases:
        k, r = el.nearest_half_pi(m, e)
        with localcontext(ref._CTX):
            half_pi = ref._pi() / 2
            x = ref._dec(Fraction(m) * Fraction(2) ** e)
            expected_k = int((x / half_pi).to_integral_value())
            expected_r = float(abs(x - expected_k * half_pi))
        assert k == expected_k, (m, e)
        assert abs(r - expected_r) <= 2**-60 + 1e-15 * r, (m, e)
    assert el.nearest_half_pi(0xC90FDAA22168C235, -64)[0] == 1
    assert el.nearest_half_pi(int(Fraction(0.7853981633974483) * 2**64), -64)[0] == 0
