"""The x87 transcendentals computed with Python's decimal module, and rounded to extended.

Why: f80 defines FSIN … FYL2XP1 as the exact value rounded once, and no host CPU computes
that (their microcode rounds differently), so the check must come from somewhere else. This
module is that somewhere: other formulas (Taylor series on decimal numbers, decimal's own
correctly rounded exp and ln), another arithmetic (decimal, 80 significant digits while
working) and its own rounding of the result to 64 bits under RC, with the x87's flags. It
shares nothing with pentsim/isa/elementary.py or f80's rounding.

Each function returns a Decimal within `RELATIVE_ERROR` of the exact value. `round_extended`
rounds such a value and refuses (raises `Ambiguous`) when that error could change the
result, so a comparison against it can never pass by luck.
"""

from __future__ import annotations

import functools
from decimal import Context, Decimal, localcontext
from fractions import Fraction

WORKING_DIGITS = 80
# far above what 80 working digits leave: series of at most some 60 terms, each rounded at
# the 80th digit, and pi and ln 2 to more digits than that
RELATIVE_ERROR = Fraction(1, 10**60)

_CTX = Context(prec=WORKING_DIGITS, Emin=-10**8, Emax=10**8)


class Ambiguous(ArithmeticError):
    """The reference value lies too close to a rounding boundary to decide the result."""


# --- exact operands ---------------------------------------------------------------------------


def value_of(bits: int) -> Fraction:
    """The exact value of a finite 80-bit encoding (denormals and pseudo-denormals too)."""
    sign = -1 if bits >> 79 & 1 else 1
    biased = bits >> 64 & 0x7FFF
    sig = bits & ((1 << 64) - 1)
    exp = max(biased, 1) - 16383 - 63
    return sign * Fraction(sig) * Fraction(2) ** exp


def _dec(x: Fraction) -> Decimal:
    with localcontext(_CTX):
        return Decimal(x.numerator) / Decimal(x.denominator)


# --- the functions ----------------------------------------------------------------------------


@functools.cache
def _pi() -> Decimal:
    """pi to about WORKING_DIGITS + 40 digits, by the Gauss-Legendre iteration."""
    with localcontext(Context(prec=WORKING_DIGITS + 40)):
        a, b, t, p = Decimal(1), Decimal(1) / Decimal(2).sqrt(), Decimal(1) / 4, Decimal(1)
        for _ in range(12):  # each step doubles the correct digits: 2**12 > 120
            a, b, t, p = (a + b) / 2, (a * b).sqrt(), t - p * ((a - b) / 2) ** 2, 2 * p
        return (a + b) ** 2 / (4 * t)


def _taylor_sin_cos(r: Decimal) -> tuple[Decimal, Decimal]:
    """sin r and cos r for |r| <= 1 by their Taylor series."""
    with localcontext(_CTX):
        r2 = r * r
        s, c = r, Decimal(1)
        term_s, term_c, n = r, Decimal(1), 0
        while True:
            n += 1
            term_s = -term_s * r2 / ((2 * n) * (2 * n + 1))
            term_c = -term_c * r2 / ((2 * n - 1) * (2 * n))
            if term_c == 0 or abs(term_c) < Decimal(10) ** (-WORKING_DIGITS - 5):
                if term_s == 0 or abs(term_s) < abs(r) * Decimal(10) ** (-WORKING_DIGITS - 5):
                    return s + term_s, c + term_c
            s += term_s
            c += term_c


def sin_cos(x: Fraction) -> tuple[Decimal, Decimal]:
    """sin x and cos x for |x| < 2**64: x - k pi/2 with 120-digit pi, which leaves the
    reduced argument an absolute error below 1e-100 (k < 2**63), relative 1e-78 even if it
    were as small as 1e-22 (a 64-bit x comes no closer to a multiple of pi/2 than about
    that), then the series and the quadrant."""
    with localcontext(Context(prec=WORKING_DIGITS + 40)):
        half_pi = _pi() / 2
        xd = Decimal(x.numerator) / Decimal(x.denominator)
        k = int((xd / half_pi).to_integral_value())
        r = xd - k * half_pi
    s, c = _taylor_sin_cos(r)
    ms, mc = s.copy_negate(), c.copy_negate()  # exact (unary minus would round to 28 digits)
    return [(s, c), (c, ms), (ms, mc), (mc, s)][k % 4]


def tan(x: Fraction) -> Decimal:
    s, c = sin_cos(x)
    with localcontext(_CTX):
        return s / c


def _atan_small(t: Decimal) -> Decimal:
    """atan t for |t| <= 1: halve the angle until |t| < 0.1, then the Taylor series."""
    with localcontext(_CTX):
        doublings = 0
        while abs(t) > Decimal("0.1"):
            t = t / (1 + (1 + t * t).sqrt())
            doublings += 1
        t2, term, total, n = t * t, t, t, 0
        while True:
            n += 1
            term = -term * t2
            step = term / (2 * n + 1)
            if step == 0 or abs(step) < abs(t) * Decimal(10) ** (-WORKING_DIGITS - 5):
                return total * 2**doublings
            total += step


def atan2(y: Fraction, x: Fraction) -> Decimal:
    """The angle of (x, y) in -pi..pi, for x and y not both zero."""
    pi = _pi()
    with localcontext(_CTX):
        if x == 0:
            return pi / 2 if y > 0 else -pi / 2
        if abs(y) <= abs(x):
            angle = _atan_small(_dec(abs(y) / abs(x)))
        else:
            angle = pi / 2 - _atan_small(_dec(abs(x) / abs(y)))
        if x < 0:
            angle = pi - angle
        return angle if y >= 0 else -angle


def exp2m1(x: Fraction) -> Decimal:
    """2**x - 1 = expm1(x ln 2) by the series of expm1 (no cancellation for a tiny x)."""
    with localcontext(_CTX):
        t = _dec(x) * Decimal(2).ln()
        term, total, n = t, t, 1
        while True:
            n += 1
            term = term * t / n
            if term == 0 or abs(term) < abs(total) * Decimal(10) ** (-WORKING_DIGITS - 5):
                return total
            total += term


def log2(x: Fraction) -> Decimal:
    """log2 x for x > 0, with decimal's correctly rounded ln. x itself is rounded to 80
    digits, which moves ln x by 1e-80 at most; where ln x is small enough for that to
    matter (x near 1), x is exact in 80 digits."""
    with localcontext(_CTX):
        return _dec(x).ln() / Decimal(2).ln()


def log2_1p(x: Fraction) -> Decimal:
    """log2(1 + x) for x > -1: 2 atanh(x / (2 + x)) / ln 2 by the atanh series, which keeps
    its relative precision for a tiny x (1 + x itself may need thousands of digits)."""
    if abs(x) > Fraction(1, 2):
        return log2(1 + x)
    with localcontext(_CTX):
        s = _dec(x / (2 + x))
        s2, term, total, n = s * s, s, s, 0
        while True:
            n += 1
            term = term * s2
            step = term / (2 * n + 1)
            if step == 0 or abs(step) < abs(s) * Decimal(10) ** (-WORKING_DIGITS - 5):
                return 2 * total / Decimal(2).ln()
            total += step


# --- rounding to extended -----------------------------------------------------------------------

IE, DE, ZE, OE, UE, PE, C1 = 0x1, 0x2, 0x4, 0x8, 0x10, 0x20, 0x200
_EMIN, _EMAX = -16382, 16383


def _floor_log2(n: int, d: int) -> int:
    """floor(log2(n / d)) for positive integers."""
    e = n.bit_length() - d.bit_length()
    below = n < d << e if e >= 0 else n << -e < d
    return e - 1 if below else e


def _on_grid(n: int, d: int, quantum_exp: int, rc: int, negative: bool) -> tuple[int, bool, bool]:
    """n / d rounded under RC to a multiple of 2**quantum_exp: (multiple, inexact, up)."""
    num, den = (n << -quantum_exp, d) if quantum_exp <= 0 else (n, d << quantum_exp)
    low, rest = divmod(num, den)
    if rest == 0:
        return low, False, False
    if rc == 0:
        up = 2 * rest > den or (2 * rest == den and low & 1 == 1)
    else:
        up = {1: negative, 2: not negative, 3: False}[rc]
    return low + up, True, up


def round_exact(v: Fraction, rc: int) -> tuple[int, int]:
    """An exact nonzero value rounded to extended under RC: (encoding, PE UE OE C1).

    Tininess is judged after rounding to 64 bits with an unbounded exponent (as the x87
    does); a tiny result is then rounded again on the denormal grid, 2**-16445.
    """
    negative = v < 0
    n, d = abs(v.numerator), v.denominator
    quantum = _floor_log2(n, d) - 63
    count, inexact, up = _on_grid(n, d, quantum, rc, negative)
    top = quantum + count.bit_length() - 1  # exponent of the rounded value's leading bit
    sign = int(negative) << 79
    if top > _EMAX:
        if rc == 0 or rc == (1 if negative else 2):
            return sign | 0x7FFF << 64 | 1 << 63, OE | PE | C1
        return sign | 0x7FFE << 64 | (1 << 64) - 1, OE | PE
    tiny = top < _EMIN
    if tiny:
        quantum = _EMIN - 63
        count, inexact, up = _on_grid(n, d, quantum, rc, negative)
    flags = (PE if inexact else 0) | (C1 if up else 0) | (UE if tiny and inexact else 0)
    if count == 0:
        return sign, flags
    if count >> 64:  # the rounding carried into a new binade
        count, quantum = count >> 1, quantum + 1
    if count >> 63 == 0:  # a denormal (on the denormal grid, below 2**63 units)
        return sign | count, flags
    return sign | (quantum + 63 + 16383) << 64 | count, flags


def round_extended(approx: Decimal, rc: int) -> tuple[int, int]:
    """A reference value (within RELATIVE_ERROR of an irrational exact value) rounded under
    RC: (encoding, flags, with PE). Raises Ambiguous if the two ends of the error interval
    round differently."""
    v = Fraction(approx)
    if v == 0:
        raise Ambiguous("the reference value is 0")
    low, high = v * (1 - RELATIVE_ERROR), v * (1 + RELATIVE_ERROR)
    results = {round_exact(end, rc) for end in (low, high)}
    if len(results) != 1:
        raise Ambiguous(f"{float(v)!r} is too close to a rounding boundary")
    return results.pop()
