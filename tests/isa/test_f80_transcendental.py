"""FSIN, FCOS, FSINCOS, FPTAN, F2XM1, FPATAN, FYL2X and FYL2XP1 are correctly rounded.

Why: f80 defines each transcendental as its exact value rounded once under RC (the host's
microcode is no oracle for the last bits, see f80's docstring). This checks that definition
against tests/isa/decimal_reference.py, which computes the same functions another way
(decimal arithmetic, other series) and rounds with its own routine, on thousands of random
and edge-case operands per form (tests/isa/transcendental_forms.py) under every RC. Cases
the reference cannot decide (an exact or nearly exact result) are not skipped: they are
generated apart and checked by the rule that decides them (an exact product rounded once;
sin x just below x for a tiny x ...). Special operands follow the table in the
test_special_operands tests; the host agrees with it (tests/oracle/test_x87_transcendental.py).
"""

from __future__ import annotations

import random
from collections.abc import Callable
from fractions import Fraction

import pytest

from pentsim.isa import f80
from pentsim.isa.f80 import C1, C2, DE, IE, INDEFINITE, ONE, PE, UE, ZE, ZERO
from tests.isa import decimal_reference as ref
from tests.isa import transcendental_forms as forms
from tests.isa.transcendental_forms import ROUNDING, cw_of, ext, number

CASES = 1_500
SEED = 0x387
NEG = f80.SIGN_BIT
INF = 0x7FFF_8000_0000_0000_0000
QNAN = 0x7FFF_C000_0000_0000_0001
SNAN = 0x7FFF_8000_0000_0000_0001
UNNORMAL = 0x3FFF_4000_0000_0000_0000


@pytest.mark.parametrize("form", forms.FORMS, ids=lambda form: form.name)
def test_matches_the_decimal_reference(form: forms.TranscendentalForm) -> None:
    """CASES operands per form from its mix (random, and the edges: near multiples of pi/2,
    just below 2**63, near +-1, near x = 1, overflowing and denormal products ...), each
    under one RC in turn."""
    found = forms.mismatches(form, CASES, SEED)
    assert not found, f"{len(found)} mismatches:\n" + "\n".join(found[:10])


def _check(got: tuple[int, int], want: tuple[int, int], what: str) -> None:
    assert (got[0], got[1] & ROUNDING) == (want[0], want[1] & ROUNDING), (
        f"{what}: f80 {got[0]:#x} flags {got[1] & ROUNDING:#x}, "
        f"reference {want[0]:#x} flags {want[1] & ROUNDING:#x}")


# --- results the reference cannot decide, by the rule that does ------------------------------


def _nudged(x: Fraction, rc: int, towards: int) -> tuple[int, int]:
    """x moved by a relative 2**-300 (up or down in magnitude): for these functions the
    exact value lies that close to x, or closer, on that side, and no rounding boundary
    lies between."""
    return ref.round_exact(x * (1 + towards * Fraction(1, 2**300)), rc)


TINY = (ext(0, -200, 1 << 63), ext(1, -16000, 0xC000_0000_0000_0000),
        ext(0, -16382, 1 << 63), 0x0000_0000_0000_0000_1234, 0x8000_4000_0000_0000_0001)


@pytest.mark.parametrize("rc", range(4))
@pytest.mark.parametrize("a", TINY, ids=hex)
def test_tiny_arguments(a: int, rc: int) -> None:
    """sin x is just below x in magnitude, tan x just above, cos x just below 1, and so is
    atan2(x, 1) just below x: each rounds as that side of x (or 1) does, with DE for a
    denormal x and UE for a tiny inexact result."""
    cw, x = cw_of(rc), ref.value_of(a)
    denormal = DE if a >> 64 & 0x7FFF == 0 else 0
    _check(f80.sin(a, cw), _with(_nudged(x, rc, -1), denormal), "fsin")
    _check(f80.ptan(a, cw)[::2], _with(_nudged(x, rc, +1), denormal), "fptan")
    _check(f80.cos(a, cw), _with(_nudged(Fraction(1), rc, -1), denormal), "fcos")
    _check(f80.patan(ONE, a, cw), _with(_nudged(x, rc, -1), denormal), "fpatan")


def _with(result: tuple[int, int], flags: int) -> tuple[int, int]:
    return result[0], result[1] | flags


@pytest.mark.parametrize("rc", range(4))
def test_exact_results_are_rounded_once(rc: int) -> None:
    """x a power of two: y * log2 x = y * k exactly (FYL2X; FYL2XP1 with 1 + x = 2**k), no
    PE unless that product must be rounded; F2XM1(+-1) = 1 and -0.5 exactly."""
    rng, cw = random.Random(f"{SEED}:exact:{rc}"), cw_of(rc)
    for _ in range(200):
        k = rng.randrange(-16445, 16384)
        y = number(rng, -16382, 16384)
        x = ext(0, k, 1 << 63) if k >= -16382 else 1 << (k + 16445)
        product = ref.value_of(y) * k
        want = ref.round_exact(product, rc) if k else ((y & NEG), 0)
        denormal = DE if k < -16382 else 0  # x = 2**k is a denormal operand
        _check(f80.yl2x(x, y, cw), _with(want, denormal), f"fyl2x x=2**{k} y={y:#x}")
    for x, k in ((0xBFFE_8000_0000_0000_0000, -1), (0xBFFE_C000_0000_0000_0000, -2),
                 (ONE, 1), (0x4000_C000_0000_0000_0000, 2)):  # -0.5, -0.75, 1, 3
        y = number(rng, -100, 100)
        _check(f80.yl2xp1(x, y, cw), ref.round_exact(ref.value_of(y) * k, rc), "fyl2xp1")
    assert f80.f2xm1(ONE, cw) == (ONE, 0)
    assert f80.f2xm1(ONE | NEG, cw) == (0xBFFE_8000_0000_0000_0000, 0)


# --- special operands ---------------------------------------------------------------------------

PI_NEAREST = 0x4000_C90F_DAA2_2168_C235  # pi rounds up to ...C235 (C1)
HALF_PI = PI_NEAREST - (1 << 64)
QUARTER_PI = PI_NEAREST - (2 << 64)
TWO_63 = ext(0, 63, 1 << 63)

Unary = Callable[[int, int], tuple]


@pytest.mark.parametrize(
    ("fn", "a", "expected"),
    [
        (f80.sin, ZERO | NEG, (ZERO | NEG, 0)),
        (f80.sin, INF, (INDEFINITE, IE)),
        (f80.sin, SNAN, (QNAN | 1 << 62, IE)),
        (f80.sin, UNNORMAL, (INDEFINITE, IE)),
        (f80.sin, TWO_63 | NEG, (TWO_63 | NEG, C2)),  # out of range: unchanged, C2
        (f80.cos, ZERO | NEG, (ONE, 0)),
        (f80.cos, TWO_63, (TWO_63, C2)),
        (f80.ptan, ZERO | NEG, (ZERO | NEG, ONE, 0)),
        (f80.ptan, TWO_63, (TWO_63, None, C2)),  # nothing pushed
        (f80.ptan, QNAN, (QNAN, QNAN, 0)),  # the NaN, twice
        (f80.ptan, INF | NEG, (INDEFINITE, INDEFINITE, IE)),
        (f80.sincos, ZERO, (ZERO, ONE, 0)),
        (f80.sincos, TWO_63, (TWO_63, None, C2)),
        (f80.f2xm1, ZERO | NEG, (ZERO | NEG, 0)),
        (f80.f2xm1, INF, (INF, 0)),
        (f80.f2xm1, INF | NEG, (ONE | NEG, 0)),  # 2**-inf - 1 = -1
        (f80.f2xm1, ext(0, 1, 1 << 63), (ext(0, 1, 1 << 63), PE)),  # 2: out of range
    ],
)
def test_special_operands_unary(fn: Unary, a: int, expected: tuple) -> None:
    assert fn(a, cw_of(0)) == expected


TWO = ext(0, 1, 1 << 63)


@pytest.mark.parametrize(
    ("fn", "x", "y", "expected"),
    [
        (f80.patan, ZERO, ZERO | NEG, (ZERO | NEG, 0)),  # atan2(-0, +0) = -0
        (f80.patan, ZERO | NEG, ZERO, (PI_NEAREST, PE | C1)),  # atan2(+0, -0) = pi
        (f80.patan, ZERO, ONE, (HALF_PI, PE | C1)),  # atan2(1, 0) = pi/2
        (f80.patan, INF, INF | NEG, (QUARTER_PI | NEG, PE | C1)),  # -pi/4
        (f80.patan, INF | NEG, ONE, (PI_NEAREST, PE | C1)),  # atan2(1, -inf) = pi
        (f80.patan, INF, ONE | NEG, (ZERO | NEG, 0)),
        (f80.patan, ONE, 0x0000_0000_0000_0000_0001, (1, DE | UE | PE | C1)),
        (f80.yl2x, ZERO | NEG, ONE, (INF | NEG, ZE)),  # log2(0) = -inf, ZE
        (f80.yl2x, ZERO, ZERO, (INDEFINITE, IE)),  # 0 * -inf
        (f80.yl2x, ZERO, INF, (INF | NEG, 0)),
        (f80.yl2x, ONE | NEG, ONE, (INDEFINITE, IE)),  # x < 0
        (f80.yl2x, ONE, INF, (INDEFINITE, IE)),  # inf * log2(1) = inf * 0
        (f80.yl2x, ONE, ONE | NEG, (ZERO | NEG, 0)),
        (f80.yl2x, INF, ONE | NEG, (INF | NEG, 0)),
        (f80.yl2x, INF, ZERO, (INDEFINITE, IE)),
        (f80.yl2x, TWO, 0x0000_0000_0000_0000_1234, (0x1234, DE)),  # exact: no UE, no PE
        (f80.yl2xp1, ZERO | NEG, ONE, (ZERO | NEG, 0)),  # log2(1 - 0) = -0
        (f80.yl2xp1, ZERO, INF, (INDEFINITE, IE)),
        (f80.yl2xp1, ONE | NEG, ONE, (INF | NEG, ZE)),  # x = -1: log2(0)
        (f80.yl2xp1, TWO | NEG, ONE, (INDEFINITE, IE)),  # x < -1
        (f80.yl2xp1, INF | NEG, ONE, (INDEFINITE, IE)),
        (f80.yl2xp1, QNAN, UNNORMAL, (INDEFINITE, IE)),  # an unsupported operand beats a NaN
    ],
)
def test_special_operands_binary(fn, x: int, y: int, expected: tuple) -> None:
    assert fn(x, y, cw_of(0)) == expected
