"""Hand-checked edge cases of pentsim.isa.f80, from the Intel definitions.

Why: the oracle tests say f80 agrees with the host CPU; these say what the rules are, one
at a time, with every expected encoding worked out by hand (comments show the working), so
a failure names the rule that broke and the tests run on any host. The property tests at the
end check the extended arithmetic at PC=53 against Python's own IEEE doubles.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pentsim.isa import f80
from pentsim.isa.f80 import C0, C1, C2, C3, DE, IE, INDEFINITE, OE, ONE, PE, UE, ZE, ZERO

NEAREST, DOWN, UP, CHOP = 0x037F, 0x077F, 0x0B7F, 0x0F7F  # RC 00/01/10/11 at PC=64
SINGLE, DOUBLE = 0x007F, 0x027F  # PC=24 and PC=53, nearest

NEG_ZERO = 0x8000_0000_0000_0000_0000
TWO = 0x4000_8000_0000_0000_0000
THREE = 0x4000_C000_0000_0000_0000
HALF = 0x3FFE_8000_0000_0000_0000
INF = 0x7FFF_8000_0000_0000_0000
NEG_INF = 0xFFFF_8000_0000_0000_0000
MAX = 0x7FFE_FFFF_FFFF_FFFF_FFFF  # (2 - 2**-63) * 2**16383
MIN_NORMAL = 0x0001_8000_0000_0000_0000  # 2**-16382
MIN_DENORMAL = 0x0000_0000_0000_0000_0001  # 2**-16445
QNAN = 0x7FFF_C000_0000_0000_0001
SNAN = 0x7FFF_8000_0000_0000_0001


BinaryOp = Callable[[int, int, int], tuple[int, int]]


def neg(a: int) -> int:
    return a ^ f80.SIGN_BIT


# --- loads -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (0, ZERO),
        (1, ONE),
        (-2, neg(TWO)),
        (3, THREE),
        (-32768, 0xC00E_8000_0000_0000_0000),  # -2**15: exponent 15 + 16383 = 0x400E
        (-(1 << 63), 0xC03E_8000_0000_0000_0000),  # -2**63: exponent 63 + 16383 = 0x403E
        ((1 << 63) - 1, 0x403D_FFFF_FFFF_FFFF_FFFE),  # 63 ones: exponent 62, sig shifted up one
    ],
)
def test_from_int_is_exact(value: int, expected: int) -> None:
    assert f80.from_int(value) == (expected, 0)


def test_from_int_rejects_more_than_64_bits() -> None:
    with pytest.raises(ValueError):
        f80.from_int(1 << 63)


@pytest.mark.parametrize(
    ("bits", "expected", "flags"),
    [
        (0x3F80_0000, ONE, 0),
        (0xBF80_0000, neg(ONE), 0),
        (0x8000_0000, NEG_ZERO, 0),
        (0x7F80_0000, INF, 0),
        # 2**-149, the smallest single denormal: exponent -149 + 16383 = 16234 = 0x3F6A.
        (0x0000_0001, 0x3F6A_8000_0000_0000_0000, DE),
        # An SNaN's 23-bit fraction lands in bits 62..40, and bit 62 (quiet) is set.
        (0x7F80_0001, 0x7FFF_C000_0100_0000_0000, IE),
        (0xFFC0_0000, INDEFINITE, 0),
    ],
)
def test_from_f32(bits: int, expected: int, flags: int) -> None:
    assert f80.from_f32(bits) == (expected, flags)


@pytest.mark.parametrize(
    ("bits", "expected", "flags"),
    [
        (0x3FF0_0000_0000_0000, ONE, 0),
        (0x4008_0000_0000_0000, THREE, 0),
        # 2**-1074: exponent -1074 + 16383 = 15309 = 0x3BCD.
        (0x0000_0000_0000_0001, 0x3BCD_8000_0000_0000_0000, DE),
        # The 52-bit fraction lands in bits 62..11.
        (0x7FF0_0000_0000_0001, 0x7FFF_C000_0000_0000_0800, IE),
    ],
)
def test_from_f64(bits: int, expected: int, flags: int) -> None:
    assert f80.from_f64(bits) == (expected, flags)


# --- rounding of arithmetic results ----------------------------------------------------------


@pytest.mark.parametrize(
    ("cw", "expected", "flags"),
    [
        # 1/3 = 1.0101…b * 2**-2; the bits after any cut are 0101… or 1010…
        (NEAREST, 0x3FFD_AAAA_AAAA_AAAA_AAAB, PE | C1),  # 64th bit 0, then 1010…: up
        (CHOP, 0x3FFD_AAAA_AAAA_AAAA_AAAA, PE),
        (DOWN, 0x3FFD_AAAA_AAAA_AAAA_AAAA, PE),
        (UP, 0x3FFD_AAAA_AAAA_AAAA_AAAB, PE | C1),
        (SINGLE, 0x3FFD_AAAA_AB00_0000_0000, PE | C1),  # 24 bits, then 1010…: up
        (DOUBLE, 0x3FFD_AAAA_AAAA_AAAA_A800, PE),  # 53 bits end in 1, then 0101…: down
    ],
)
def test_one_third_under_each_rc_and_pc(cw: int, expected: int, flags: int) -> None:
    assert f80.div(ONE, THREE, cw) == (expected, flags)


def test_negative_rounding_up_in_magnitude_sets_c1() -> None:
    # -1/3 under round-down moves away from zero: the magnitude grows, so C1 = 1.
    assert f80.div(neg(ONE), THREE, DOWN) == (0xBFFD_AAAA_AAAA_AAAA_AAAB, PE | C1)
    assert f80.div(neg(ONE), THREE, UP) == (0xBFFD_AAAA_AAAA_AAAA_AAAA, PE)


def test_exact_results_raise_nothing() -> None:
    assert f80.add(ONE, ONE, NEAREST) == (TWO, 0)
    assert f80.mul(TWO, HALF, SINGLE) == (ONE, 0)
    assert f80.sub(THREE, ONE, DOWN) == (TWO, 0)


def test_pc_rounds_even_an_exact_sum() -> None:
    # 1 + 2**-63 is exact at 64 bits; at 24 bits it is 1 plus a sliver: PE, rounded to 1.
    tiny = 0x3FC0_8000_0000_0000_0000  # 2**-63
    assert f80.add(ONE, tiny, NEAREST) == (0x3FFF_8000_0000_0000_0001, 0)
    assert f80.add(ONE, tiny, SINGLE) == (ONE, PE)
    assert f80.add(ONE, tiny, SINGLE | 0x0800) == (0x3FFF_8000_0100_0000_0000, PE | C1)  # up


def test_ties_go_to_even() -> None:
    # 1 + 2**-64 lies halfway between 1 and 1 + 2**-63: nearest-even keeps 1.
    # 1.5 * 2**-63 = 3 * 2**-64 after 1 + 2**-63 lies halfway again: rounds up to even.
    half_ulp = 0x3FBF_8000_0000_0000_0000  # 2**-64
    assert f80.add(ONE, half_ulp, NEAREST) == (ONE, PE)
    assert f80.add(0x3FFF_8000_0000_0000_0001, half_ulp, NEAREST) == (
        0x3FFF_8000_0000_0000_0002,
        PE | C1,
    )


# --- zeros, infinities, invalid operations ---------------------------------------------------


@pytest.mark.parametrize(
    ("a", "b", "cw", "expected"),
    [
        (ONE, ONE, NEAREST, ZERO),  # x - x = +0 ...
        (ONE, ONE, UP, ZERO),
        (ONE, ONE, CHOP, ZERO),
        (ONE, ONE, DOWN, NEG_ZERO),  # ... except under round-down
        (ZERO, NEG_ZERO, NEAREST, ZERO),  # (+0) - (-0) = +0 + +0
        (NEG_ZERO, ZERO, NEAREST, NEG_ZERO),  # (-0) - (+0) = -0 + -0
        (ZERO, ZERO, NEAREST, ZERO),  # (+0) - (+0): opposite signs, +0 ...
        (ZERO, ZERO, DOWN, NEG_ZERO),  # ... or -0 under round-down
    ],
)
def test_sign_of_zero_differences(a: int, b: int, cw: int, expected: int) -> None:
    assert f80.sub(a, b, cw) == (expected, 0)


def test_signs_of_zero_products_and_roots() -> None:
    assert f80.mul(neg(ONE), ZERO, NEAREST) == (NEG_ZERO, 0)
    assert f80.div(ZERO, neg(THREE), NEAREST) == (NEG_ZERO, 0)
    assert f80.sqrt(NEG_ZERO, NEAREST) == (NEG_ZERO, 0)


@pytest.mark.parametrize(
    ("op", "a", "b", "expected", "flags"),
    [
        (f80.div, ONE, ZERO, INF, ZE),
        (f80.div, ONE, NEG_ZERO, NEG_INF, ZE),
        (f80.div, INF, ZERO, INF, 0),  # an infinite dividend: no division by zero
        (f80.div, ZERO, ZERO, INDEFINITE, IE),
        (f80.div, INF, INF, INDEFINITE, IE),
        (f80.div, ONE, INF, ZERO, 0),
        (f80.mul, ZERO, INF, INDEFINITE, IE),
        (f80.mul, neg(TWO), INF, NEG_INF, 0),
        (f80.add, INF, NEG_INF, INDEFINITE, IE),
        (f80.add, INF, INF, INF, 0),
        (f80.sub, INF, INF, INDEFINITE, IE),
        (f80.sub, ONE, INF, NEG_INF, 0),
    ],
)
def test_special_operands(op: BinaryOp, a: int, b: int, expected: int, flags: int) -> None:
    assert op(a, b, NEAREST) == (expected, flags)


def test_square_roots() -> None:
    four = 0x4001_8000_0000_0000_0000
    assert f80.sqrt(four, NEAREST) == (TWO, 0)
    # sqrt(2) = 1.6A09E667F3BCC908B2FB…h; as 1.63 bits: B504F333F9DE6484 | 597D…, the next
    # bit is 0, so nearest rounds down (inexact) and up-rounding adds one.
    assert f80.sqrt(TWO, NEAREST) == (0x3FFF_B504_F333_F9DE_6484, PE)
    assert f80.sqrt(TWO, UP) == (0x3FFF_B504_F333_F9DE_6485, PE | C1)
    assert f80.sqrt(neg(ONE), NEAREST) == (INDEFINITE, IE)
    assert f80.sqrt(NEG_INF, NEAREST) == (INDEFINITE, IE)
    assert f80.sqrt(INF, NEAREST) == (INF, 0)


# --- overflow and underflow (masked responses) -----------------------------------------------


@pytest.mark.parametrize(
    ("cw", "expected", "flags"),
    [
        (NEAREST, INF, OE | PE | C1),
        (UP, INF, OE | PE | C1),
        (DOWN, MAX, OE | PE),  # positive: round-down stops at the largest finite value
        (CHOP, MAX, OE | PE),
        (0x0C7F, 0x7FFE_FFFF_FF00_0000_0000, OE | PE),  # PC=24: the largest 24-bit value
    ],
)
def test_overflow(cw: int, expected: int, flags: int) -> None:
    assert f80.mul(MAX, TWO, cw) == (expected, flags)


def test_negative_overflow_under_round_up_stops_at_minus_max() -> None:
    assert f80.mul(neg(MAX), TWO, UP) == (neg(MAX), OE | PE)
    assert f80.mul(neg(MAX), TWO, DOWN) == (NEG_INF, OE | PE | C1)


def test_exact_denormal_results_do_not_underflow() -> None:
    # 2**-16382 / 2 = 2**-16383: denormal significand 0x4000…, exact, so neither UE nor PE.
    assert f80.div(MIN_NORMAL, TWO, NEAREST) == (0x0000_4000_0000_0000_0000, 0)
    # 0.75 * 2**-16382 = 2**-16383 + 2**-16384.
    three_quarters = 0x3FFE_C000_0000_0000_0000
    assert f80.mul(MIN_NORMAL, three_quarters, NEAREST) == (0x0000_6000_0000_0000_0000, 0)


@pytest.mark.parametrize(
    ("cw", "expected", "flags"),
    [
        # 2**-16446 is half the smallest denormal: a tie between 0 and 2**-16445.
        (NEAREST, ZERO, DE | UE | PE),  # to even: 0
        (UP, MIN_DENORMAL, DE | UE | PE | C1),
        (DOWN, ZERO, DE | UE | PE),
    ],
)
def test_underflow_of_half_the_smallest_denormal(cw: int, expected: int, flags: int) -> None:
    assert f80.mul(MIN_DENORMAL, HALF, cw) == (expected, flags)  # DE: the operand is denormal


def test_tininess_is_judged_after_rounding() -> None:
    # (2 - 2**-62) * 2**-1 times (1 + 2**-63) * 2**-16382 is (2 - 2**-125) * 2**-16383, that
    # is 2**-16382 - 2**-16508: below the smallest normal, but closer to it than half a
    # 64-bit ulp (2**-16447), so it rounds to 2**-16382 and is not tiny: PE and C1, no UE.
    a = 0x3FFE_FFFF_FFFF_FFFF_FFFE
    b = 0x0001_8000_0000_0000_0001
    assert f80.mul(a, b, NEAREST) == (MIN_NORMAL, PE | C1)
    assert f80.mul(a, b, SINGLE) == (MIN_NORMAL, PE | C1)
    # Chopped at 64 bits it stays below 2**-16382: tiny, so it is denormalized (the grid is
    # now 2**-16445) and, being inexact, underflows.
    assert f80.mul(a, b, CHOP) == (0x0000_7FFF_FFFF_FFFF_FFFF, UE | PE)


def test_overflow_is_judged_after_rounding() -> None:
    half_ulp_of_max = 0x7FBE_8000_0000_0000_0000  # 2**16319: the ulp of MAX is 2**16320
    assert f80.add(MAX, half_ulp_of_max, NEAREST) == (INF, OE | PE | C1)  # a tie, MAX is odd
    assert f80.add(MAX, half_ulp_of_max, CHOP) == (MAX, PE)  # chopping stays in range


# --- FRNDINT and FIST ------------------------------------------------------------------------

HALVES = {  # value -> encoding
    0.5: 0x3FFE_8000_0000_0000_0000,
    2.5: 0x4000_A000_0000_0000_0000,
    3.5: 0x4000_E000_0000_0000_0000,
}


@pytest.mark.parametrize(
    ("value", "cw", "expected", "flags"),
    [
        (2.5, NEAREST, TWO, PE),  # tie to even
        (3.5, NEAREST, 0x4001_8000_0000_0000_0000, PE | C1),  # 4
        (-2.5, NEAREST, neg(TWO), PE),
        (-2.5, DOWN, neg(THREE), PE | C1),
        (2.5, UP, THREE, PE | C1),
        (3.5, CHOP, THREE, PE),
        (0.5, NEAREST, ZERO, PE),  # a tie between 0 and 1
        (-0.5, NEAREST, NEG_ZERO, PE),  # the sign survives
        (-0.5, UP, NEG_ZERO, PE),
        (0.5, UP, ONE, PE | C1),
    ],
)
def test_rndint(value: float, cw: int, expected: int, flags: int) -> None:
    encoding = HALVES[abs(value)] | (f80.SIGN_BIT if value < 0 else 0)
    assert f80.rndint(encoding, cw) == (expected, flags)


def test_rndint_ignores_pc() -> None:
    # 2**24 + 1 needs 25 bits; PC=24 must not touch it, and integers raise nothing.
    value = f80.from_int((1 << 24) + 1)[0]
    assert f80.rndint(value, SINGLE) == (value, 0)


@pytest.mark.parametrize(
    ("value", "cw", "bits", "expected", "flags"),
    [
        (2.5, NEAREST, 32, 2, PE),  # oracles.md section 5
        (3.5, NEAREST, 32, 4, PE | C1),
        (3.5, CHOP, 32, 3, PE),
        (-3.5, CHOP, 32, 0xFFFF_FFFD, PE),  # -3 in two's complement
        (-2.5, DOWN, 32, 0xFFFF_FFFD, PE | C1),
        (1e10, NEAREST, 32, 0x8000_0000, IE),  # out of range: the integer indefinite
        (40000.0, NEAREST, 16, 0x8000, IE),
        (32767.5, NEAREST, 16, 0x8000, IE),  # rounds to 32768, one too many
        (-32768.5, NEAREST, 16, 0x8000, PE),  # rounds to -32768 (even): in range, inexact
        (-32768.5, DOWN, 16, 0x8000, IE),  # rounds to -32769
        (math.inf, NEAREST, 64, 0x8000_0000_0000_0000, IE),
        (math.nan, NEAREST, 64, 0x8000_0000_0000_0000, IE),
        (-(2.0**63), NEAREST, 64, 0x8000_0000_0000_0000, 0),  # the one exact -2**63
        (2.0**63, NEAREST, 64, 0x8000_0000_0000_0000, IE),
    ],
)
def test_to_int(value: float, cw: int, bits: int, expected: int, flags: int) -> None:
    assert f80.to_int(f80.from_float(value), cw, bits) == (expected, flags)


def test_to_int_ignores_pc() -> None:
    value = f80.from_int((1 << 24) + 1)[0]
    assert f80.to_int(value, SINGLE, 32) == ((1 << 24) + 1, 0)


# --- FST m32 / m64 ---------------------------------------------------------------------------


def test_to_f32_and_f64_round_under_rc() -> None:
    third = f80.div(ONE, THREE, NEAREST)[0]
    # 1/3 as a single: 1.0101…b with 24 bits AAAAAA and then 1010…: up to AAAAAB.
    assert f80.to_f32(third, NEAREST) == (0x3EAA_AAAB, PE | C1)
    assert f80.to_f32(third, CHOP) == (0x3EAA_AAAA, PE)
    # As a double: 1.5555555555555h then 0101…: down.
    assert f80.to_f64(third, NEAREST) == (0x3FD5_5555_5555_5555, PE)
    assert f80.to_f64(ONE, NEAREST) == (0x3FF0_0000_0000_0000, 0)


def test_to_f32_rounds_to_single_whatever_pc_says() -> None:
    # 1 + 2**-25 is exact at PC=24 in a register, but a single has 24 bits: a tie, to even.
    value = 0x3FFF_8000_0040_0000_0000
    assert f80.to_f32(value, SINGLE) == (0x3F80_0000, PE)
    assert f80.to_f32(value, SINGLE | 0x0800) == (0x3F80_0001, PE | C1)


@pytest.mark.parametrize(
    ("value", "cw", "expected", "flags"),
    [
        (2.0**-150, NEAREST, 0x0000_0000, UE | PE),  # half the smallest denormal: tie to 0
        (2.0**-150, UP, 0x0000_0001, UE | PE | C1),
        (3 * 2.0**-150, NEAREST, 0x0000_0002, UE | PE | C1),  # 1.5 ulps: tie to even 2
        (2.0**-149, NEAREST, 0x0000_0001, 0),  # exact denormal: no UE
        (2.0**128, NEAREST, 0x7F80_0000, OE | PE | C1),
        (2.0**128, CHOP, 0x7F7F_FFFF, OE | PE),
        (-(2.0**128), UP, 0xFF7F_FFFF, OE | PE),
        (math.inf, NEAREST, 0x7F80_0000, 0),
        (-0.0, NEAREST, 0x8000_0000, 0),
    ],
)
def test_to_f32_edges(value: float, cw: int, expected: int, flags: int) -> None:
    assert f80.to_f32(f80.from_float(value), cw) == (expected, flags)


def test_nans_stored_to_single_keep_their_top_payload_bits() -> None:
    assert f80.to_f32(QNAN, NEAREST) == (0x7FC0_0000, 0)  # payload bit 0 is below bit 40
    assert f80.to_f32(0x7FFF_8000_0100_0000_0000, NEAREST) == (0x7FC0_0001, IE)  # SNaN
    assert f80.to_f64(SNAN, NEAREST) == (0x7FF8_0000_0000_0000, IE)
    assert f80.to_f32(0x3FFF_0000_0000_0000_0000, NEAREST) == (0xFFC0_0000, IE)  # unnormal


# --- NaNs and the encodings the 387 rejects --------------------------------------------------


def test_nan_propagation() -> None:
    assert f80.add(SNAN, ONE, NEAREST) == (0x7FFF_C000_0000_0000_0001, IE)  # quieted
    assert f80.add(ONE, QNAN, NEAREST) == (QNAN, 0)
    bigger = 0x7FFF_C000_0000_0000_0002
    assert f80.mul(QNAN, neg(bigger), NEAREST) == (neg(bigger), 0)  # larger significand
    assert f80.sub(neg(bigger), QNAN, NEAREST) == (neg(bigger), 0)  # FSUB keeps NaN signs
    assert f80.div(SNAN, QNAN, NEAREST) == (QNAN, IE)  # the QNaN beats the SNaN
    assert f80.sqrt(SNAN, NEAREST) == (0x7FFF_C000_0000_0000_0001, IE)


@pytest.mark.parametrize(
    "encoding",
    [
        0x3FFF_0000_0000_0000_0001,  # unnormal: integer bit clear, exponent nonzero
        0x7FFF_0000_0000_0000_0000,  # pseudo-infinity
        0x7FFF_4000_0000_0000_0000,  # pseudo-NaN
    ],
)
def test_unsupported_encodings_are_invalid(encoding: int) -> None:
    assert f80.add(encoding, ONE, NEAREST) == (INDEFINITE, IE)
    assert f80.sqrt(encoding, NEAREST) == (INDEFINITE, IE)
    assert f80.to_int(encoding, NEAREST, 16) == (0x8000, IE)
    assert f80.compare(encoding, ONE, quiet=True) == (C3 | C2 | C0, IE)


def test_pseudo_denormal_is_a_denormal_operand_worth_its_significand() -> None:
    pseudo = 0x0000_8000_0000_0000_0000  # exponent 0 with the integer bit: 2**-16382
    assert f80.add(pseudo, ZERO, NEAREST) == (MIN_NORMAL, DE)
    assert f80.compare(pseudo, MIN_NORMAL) == (C3, DE)


def test_denormal_operands_raise_de() -> None:
    assert f80.add(MIN_DENORMAL, MIN_DENORMAL, NEAREST) == (0x0000_0000_0000_0000_0002, DE)
    assert f80.div(MIN_DENORMAL, ZERO, NEAREST) == (INF, ZE)  # ZE wins over DE


# --- compares, sign operations, constants ----------------------------------------------------


@pytest.mark.parametrize(
    ("a", "b", "cc", "flags"),
    [
        (TWO, ONE, 0, 0),
        (ONE, TWO, C0, 0),
        (ONE, ONE, C3, 0),
        (ZERO, NEG_ZERO, C3, 0),  # +0 = -0
        (NEG_INF, MAX, C0, 0),
        (QNAN, ONE, C3 | C2 | C0, IE),  # FCOM: any NaN is invalid
        (MIN_DENORMAL, ZERO, 0, DE),
    ],
)
def test_compare(a: int, b: int, cc: int, flags: int) -> None:
    assert f80.compare(a, b) == (cc, flags)


def test_fucom_is_quiet_for_qnans_only() -> None:
    assert f80.compare(QNAN, ONE, quiet=True) == (C3 | C2 | C0, 0)
    assert f80.compare(ONE, SNAN, quiet=True) == (C3 | C2 | C0, IE)


def test_ftst() -> None:
    assert f80.test(neg(ONE)) == (C0, 0)
    assert f80.test(NEG_ZERO) == (C3, 0)
    assert f80.test(QNAN) == (C3 | C2 | C0, IE)


def test_chs_and_abs_touch_only_the_sign() -> None:
    assert f80.chs(ONE) == (neg(ONE), 0)
    assert f80.chs(SNAN) == (neg(SNAN), 0)  # no quieting, no IE
    assert f80.abs_(neg(SNAN)) == (SNAN, 0)
    assert f80.abs_(NEG_ZERO) == (ZERO, 0)


@pytest.mark.parametrize(
    ("cw", "expected"),
    [
        # pi = 1.921FB54442D18469898C…h * 2; as 1.63 bits C90FDAA22168C234 | C4C6…: the
        # next bit is 1, so nearest and up round up, down and chop do not.
        (NEAREST, 0x4000_C90F_DAA2_2168_C235),
        (UP, 0x4000_C90F_DAA2_2168_C235),
        (DOWN, 0x4000_C90F_DAA2_2168_C234),
        (CHOP, 0x4000_C90F_DAA2_2168_C234),
        (SINGLE, 0x4000_C90F_DAA2_2168_C235),  # PC does not apply
    ],
)
def test_pi(cw: int, expected: int) -> None:
    assert f80.pi(cw) == (expected, 0)


def test_constants() -> None:
    assert ONE == f80.from_int(1)[0]
    assert INDEFINITE == 0xFFFF_C000_0000_0000_0000
    assert f80.to_float(ONE) == 1.0
    assert f80.from_float(-0.0) == NEG_ZERO


# --- properties against Python's IEEE doubles ------------------------------------------------
# With PC=53 and nearest rounding, the x87 computes exactly the IEEE double result as long as
# nothing overflows or underflows the double range; magnitudes in [1e-100, 1e100] make sure.

moderate = st.floats(min_value=1e-100, max_value=1e100) | st.floats(
    min_value=-1e100, max_value=-1e-100
)


def _bits(x: float) -> int:
    return int.from_bytes(struct.pack("<d", x), "little")


def _via_x87(op: Callable[..., tuple[int, int]], *xs: float) -> int:
    result, _ = op(*(f80.from_float(x) for x in xs), DOUBLE)
    return f80.to_f64(result, NEAREST)[0]


@given(moderate, moderate)
def test_double_precision_matches_ieee_doubles(x: float, y: float) -> None:
    assert _via_x87(f80.add, x, y) == _bits(x + y)
    assert _via_x87(f80.sub, x, y) == _bits(x - y)
    assert _via_x87(f80.mul, x, y) == _bits(x * y)
    assert _via_x87(f80.div, x, y) == _bits(x / y)
    assert _via_x87(f80.sqrt, abs(x)) == _bits(math.sqrt(abs(x)))


@given(st.floats(allow_nan=False))
def test_doubles_round_trip(x: float) -> None:
    assert _bits(f80.to_float(f80.from_float(x))) == _bits(x)
    assert f80.to_f64(f80.from_float(x), NEAREST) == (_bits(x), 0)


@given(st.integers(min_value=-(1 << 63), max_value=(1 << 63) - 1))
def test_int64_round_trip(value: int) -> None:
    assert f80.to_int(f80.from_int(value)[0], NEAREST, 64) == (value % (1 << 64), 0)
