"""Elementary functions of exact binary values, to any precision, with a proven error bound.

Why: the x87 transcendentals (FSIN, FCOS, FSINCOS, FPTAN, FPATAN, F2XM1, FYL2X, FYL2XP1)
are microcode, and Intel and AMD differ in their last bits, so no host CPU is an oracle for
them. pentsim defines each as the exact mathematical value rounded once; `f80` does the
rounding, this module supplies the values. Every function takes exact operands (magnitudes
`m * 2**e` with integer m) and a precision `bits`, and returns an `Approx(m, e, err)`:
|true value - m * 2**e| <= err * 2**e, with m at least `bits` bits long. `f80` asks again
with more bits until both ends of that interval round alike (Ziv's strategy), so what it
returns is always the correctly rounded value.

Everything is Python integers: fixed-point numbers v * 2**-f, power series whose terms are
truncated, and pi and ln 2 from arctangent series. Each function's error bound is counted in
units of its last place, in the comments beside the code; the bounds are generous, which
costs at most an occasional second pass at twice the precision.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import NamedTuple


class Approx(NamedTuple):
    """A nonnegative value known to within err units: |true - m * 2**e| <= err * 2**e."""

    m: int
    e: int
    err: int


# --- pi and ln 2 ---------------------------------------------------------------------------


def _atan_inv(n: int, f: int) -> int:
    """atan(1/n) * 2**f for an integer n >= 2, within f + 2 units (one per truncation)."""
    power, n2 = (1 << f) // n, n * n
    total, k, sign = 0, 1, 1
    while power:
        total += sign * (power // k)
        power //= n2
        k += 2
        sign = -sign
    return total


@functools.cache
def _pi_block(f: int) -> int:
    """pi * 2**f within 2 units, for f a multiple of 64 (so the cache stays small)."""
    guard = 16 + f.bit_length()
    g = f + guard
    # Machin: pi = 16 atan(1/5) - 4 atan(1/239): at most 20 * (g + 2) units of 2**-g off
    return (16 * _atan_inv(5, g) - 4 * _atan_inv(239, g)) >> guard


@functools.cache
def _ln2_block(f: int) -> int:
    """ln 2 * 2**f within 2 units, for f a multiple of 64."""
    guard = 16 + f.bit_length()
    g = f + guard
    # ln 2 = 2 atanh(1/3) = 2 * sum 1 / ((2k+1) 3**(2k+1)): at most 2 * (g + 2) units off
    power, total, k = (1 << g) // 3, 0, 1
    while power:
        total += power // k
        power //= 9
        k += 2
    return (2 * total) >> guard


def pi_fixed(f: int) -> int:
    """pi * 2**f within 4 units (f >= 0)."""
    block = (f // 64 + 1) * 64
    return _pi_block(block) >> (block - f)


def ln2_fixed(f: int) -> int:
    """ln 2 * 2**f within 4 units (f >= 0)."""
    block = (f // 64 + 1) * 64
    return _ln2_block(block) >> (block - f)


# --- power series in fixed point -------------------------------------------------------------


def _ratio_series(t: int, f: int, ratio: Callable[[int], int]) -> tuple[int, int]:
    """sum_{n>=0} c_n with c_0 = 1, c_n = c_{n-1} * t / ratio(n), at 2**-f; (sum, err).

    t is exact, |t| < 2**f, and ratio(n) >= 2: a term's error e_n <= e_{n-1} / 2 + 1.5 (one
    unit per truncation), so every term is within 3 units, the tail after the first zero
    term (terms at least halve) within 3 more, and the sum within 3 * terms + 6. Magnitudes
    are truncated toward zero and the sign kept aside, so the loop ends for negative t too.
    """
    negative, t = t < 0, abs(t)
    term = total = 1 << f
    n = 0
    while term:
        n += 1
        term = (term * t >> f) // ratio(n)
        total += -term if negative and n & 1 else term
    return total, 3 * n + 6


def _odd_series(u: int, f: int, alternating: bool) -> tuple[int, int]:
    """sum_{n>=0} (+-u)**n / (2n+1) at 2**-f, for exact 0 <= u <= 2**f / 32; (sum, err).

    u**n is truncated once per power (its error stays below 2 units because u < 1/32), and
    once more by the division: each term within 3 units, the tail within 2, the sum within
    3 * terms + 2.
    """
    power = total = 1 << f
    n = 0
    while power:
        n += 1
        power = power * u >> f
        term = power // (2 * n + 1)
        total += -term if alternating and n & 1 else term
    return total, 3 * n + 2


# --- sine, cosine, tangent -------------------------------------------------------------------


def _square(r: int, g: int, f: int, r_err: int) -> tuple[int, int]:
    """(r * 2**-g)**2 at 2**-f, for r < 2**f and g >= f; its error in units of 2**-f.

    r's error of r_err units (of 2**-g) moves the square by at most 2 * r_err units of
    2**-f (as r * 2**-g < 1 and 2**(f - g) <= 1), plus one for the truncation.
    """
    return r * r >> (2 * g - f), 2 * r_err + 2


def _sin_cos_reduced(r: int, g: int, f: int, r_err: int) -> tuple[Approx, Approx]:
    """|sin| and cos of r * 2**-g, for 0 < r * 2**-g <= 0.8 and r an f-bit number.

    sin r = r * S(r**2), S(u) = sum (-u)**n / (2n+1)!, cos r = C(r**2) = sum (-u)**n / (2n)!.
    S and C change by at most one unit per unit of u (|S'|, |C'| <= 1/2), so their error is
    the series' own plus u's. r * S is within S_err + r_err + 1 units of 2**-g (r, S < 2**f).
    """
    u, u_err = _square(r, g, f, r_err)
    s, s_err = _ratio_series(-u, f, lambda n: 2 * n * (2 * n + 1))
    c, c_err = _ratio_series(-u, f, lambda n: (2 * n - 1) * 2 * n)
    sin = Approx(r * s >> f, -g, s_err + u_err + r_err + 1)
    return sin, Approx(c, -f, c_err + u_err)


def _reduce(xm: int, xe: int, f: int) -> tuple[int, int, int, int]:
    """x = xm * 2**xe, 2**-2 <= x < 2**64, as x = k * pi/2 + r with |r| <= pi/4 (plus a
    hair); returns (k mod 4, sign of r, |r| as an f-bit r * 2**-g): r within 2 units.

    With pi/2 known to 4 units of 2**-g, r = x - k * pi/2 is within 4k < 2**66 units. The
    precision rises until r has f + 70 bits there, so after dropping to f bits its error is
    at most 2 units: x may lie very close to a multiple of pi/2, but never on one (pi is
    irrational), so this ends.
    """
    g = f + 80
    while True:
        x = xm << (xe + g)  # exact, as xe >= -66 and g >= 80
        half_pi = pi_fixed(g - 1)
        k = (2 * x + half_pi) // (2 * half_pi)
        r = x - k * half_pi
        length = abs(r).bit_length()
        if length >= f + 70:
            drop = length - f
            return k & 3, int(r < 0), abs(r) >> drop, g - drop
        g += f + 80 - length


def nearest_half_pi(xm: int, xe: int) -> tuple[int, float]:
    """x = xm * 2**xe, 0 < x < 2**64, as k * pi/2 + r with k the nearest integer: (k, |r|).

    r is computed within 2**-73, so k is the nearest integer whenever x lies farther than
    that from an odd multiple of pi/4 (FLDPI's value / 4, the 80-bit number nearest pi/4,
    lies about 2**-66 above it). |r| is a float: the timing model only compares it with 1/4
    to class FSIN/FCOS arguments (pentsim/timing/operands.py).
    """
    if xm.bit_length() + xe <= -2:  # x < 1/4 < pi/4
        return 0, math.ldexp(xm, xe)
    g = 140  # pi/2 within 4 units of 2**-139; k < 2**64, so r within 2**-73
    x = xm << (xe + g)  # exact: xe >= -66 here
    half_pi = pi_fixed(g - 1)
    k = (2 * x + half_pi) // (2 * half_pi)
    return k, abs(x - k * half_pi) / (1 << g)


def _as_fixed(xm: int, xe: int, f: int) -> tuple[int, int]:
    """xm * 2**xe as an f-bit r * 2**-g, exactly (xm has at most f bits)."""
    shift = f - xm.bit_length()
    return xm << shift, shift - xe


Signed = tuple[int, Approx]  # (sign bit, magnitude)


def sin_cos(xm: int, xe: int, bits: int) -> tuple[Signed, Signed]:
    """sin x and cos x for x = xm * 2**xe, 0 < x < 2**64, as (sign, |value|) each."""
    f = max(bits, xm.bit_length()) + 24  # at least x's own bits
    if xm.bit_length() + xe <= -2:  # x < 1/4: no reduction needed
        quadrant, negative = 0, 0
        r, g = _as_fixed(xm, xe, f)
        r_err = 0
    else:
        quadrant, negative, r, g = _reduce(xm, xe, f)
        r_err = 2
    sin, cos = _sin_cos_reduced(r, g, f, r_err)
    # x = k pi/2 + r: sin x is sin r, cos r, -sin r, -cos r for k = 0, 1, 2, 3 (mod 4)
    sin_r, cos_r = (negative, sin), (0, cos)
    minus_sin, minus_cos = (1 - negative, sin), (1, cos)
    return {0: (sin_r, cos_r), 1: (cos_r, minus_sin), 2: (minus_sin, minus_cos),
            3: (minus_cos, sin_r)}[quadrant]


def tan(xm: int, xe: int, bits: int) -> Signed:
    """tan x for x = xm * 2**xe, 0 < x < 2**64, as (sign, |value|)."""
    (s_sign, s), (c_sign, c) = sin_cos(xm, xe, bits + 8)
    return s_sign ^ c_sign, quotient(s, c, bits)


def quotient(a: Approx, b: Approx, bits: int) -> Approx:
    """a / b, for b.m > 2 * b.err: with a in [A - Ea, A + Ea] and b in [B - Eb, B + Eb],
    |a/b - A/B| <= (Ea * B + A * Eb) / (B * (B - Eb)); one more unit for the truncation."""
    big_a, big_b = a.m, b.m
    shift = bits + 2 + big_b.bit_length() - big_a.bit_length()
    q = (big_a << shift) // big_b if shift >= 0 else (big_a >> -shift) // big_b
    num = (a.err * big_b + big_a * b.err) << max(shift, 0)
    den = big_b * (big_b - b.err) << max(-shift, 0)
    err = -(-num // den) + 1 + (shift < 0)  # a right shift of A loses up to one unit more
    return Approx(q, a.e - b.e - shift, err)


# --- arctangent -------------------------------------------------------------------------------


def _atan_reduced(t: int, g: int, f: int, t_err: int) -> Approx:
    """atan of t * 2**-g (0 < t * 2**-g <= 1, t an f-bit number, g >= f), at 2**-g.

    Above 1/8 the argument is halved up to three times with atan t = 2 atan(t / (1 +
    sqrt(1 + t*t))), which moves an error by at most half, plus 2 units for the root and
    the division. Then atan t = t * T(t**2), T(u) = sum (-u)**n / (2n+1), |T'| <= 1/3.
    The halvings double the final error each.
    """
    halvings = 0
    while t << 3 > 1 << g:
        root = math.isqrt((1 << 2 * g) + t * t)
        t = (t << g) // ((1 << g) + root)
        t_err = t_err + 3
        halvings += 1
    u, u_err = _square(t, g, f, t_err)
    series, s_err = _odd_series(u, f, alternating=True)
    value = t * series >> f
    err = s_err + u_err + t_err + 1
    return Approx(value << halvings, -g, (err << halvings) + 1)


def _ratio_fixed(num: int, den: int, f: int) -> tuple[int, int]:
    """num / den (positive integers) as an f-bit t * 2**-g, within one unit."""
    shift = f + den.bit_length() - num.bit_length()
    t = (num << shift) // den if shift >= 0 else (num >> -shift) // den
    return t, shift


def atan2(ym: int, ye: int, x_negative: bool, xm: int, xe: int, bits: int) -> Approx:
    """|atan2(y, x)| for y = ym * 2**ye > 0 and |x| = xm * 2**xe > 0; `x_negative` says
    x < 0 (then the angle is pi - atan(y/|x|)).

    For x > 0 and y <= x the result is atan(y/x), possibly tiny, computed relative to its
    size. Otherwise it lies between pi/4 and pi and is computed at 2**-f: pi/2 - atan(x/y)
    for y > x, and pi minus the angle for x < 0 (pi and pi/2 within 4 units each).
    """
    f = bits + 24
    y_scaled, x_scaled = ym << max(ye - xe, 0), xm << max(xe - ye, 0)
    if y_scaled <= x_scaled:
        t, g = _ratio_fixed(y_scaled, x_scaled, f)
        small = _atan_reduced(t, g, f, 1)  # g >= f, as y / x <= 1
        if not x_negative:
            return small
        angle = _shift_to(small, f)
        return Approx(pi_fixed(f) - angle.m, -f, angle.err + 4)
    t, g = _ratio_fixed(x_scaled, y_scaled, f)
    small = _shift_to(_atan_reduced(t, g, f, 1), f)
    half_pi = pi_fixed(f - 1)
    if not x_negative:
        return Approx(half_pi - small.m, -f, small.err + 4)
    return Approx(half_pi + small.m, -f, small.err + 4)


def _shift_to(a: Approx, f: int) -> Approx:
    """a at 2**-f (a.e <= -f), one unit more of error for the truncation."""
    drop = -f - a.e
    return Approx(a.m >> drop, -f, (a.err >> drop) + 2)


# --- 2**x - 1 ---------------------------------------------------------------------------------


def exp2m1(xm: int, xe: int, negative: bool, bits: int) -> Approx:
    """|2**x - 1| for x = (-1)**negative * xm * 2**xe, 0 < |x| <= 1; the sign is x's.

    2**x - 1 = expm1(t) with t = x ln 2, and expm1(t) = t * E(t), E(t) = sum t**n / (n+1)!.
    |t| (an f-bit number t * 2**-g, g >= f as |t| < 1) is within 3 units: ln 2's 4 units of
    2**-(f+2) times xm < 2**64, then the drop to f bits. E needs t at 2**-f (0 for a tiny
    t: E is then 1), moves by at most one unit per unit of t (|E'| <= 1 for |t| < 1), and
    lies between 0.7 and 1.5, so t * E is within E_err + 4 + 1.5 * 3 + 1 units of 2**-g.
    """
    f = bits + 24
    product = xm * ln2_fixed(f + 2)
    drop = max(product.bit_length() - f, 0)
    t, g = product >> drop, f + 2 - xe - drop
    t_abs = t >> (g - f)
    e, e_err = _ratio_series(-t_abs if negative else t_abs, f, lambda n: n + 1)
    return Approx(t * e >> f, -g, e_err + 10)


# --- logarithm --------------------------------------------------------------------------------


def log2(m: int, e: int, bits: int) -> Signed:
    """log2 of m * 2**e (m > 0, any size, not a power of two: then log2 is an integer,
    which the caller has exactly) as (sign, |value|).

    x = m' * 2**k with m' in [sqrt(1/2), sqrt(2)), log2 x = k + 2 atanh(s) / ln 2 with
    s = (m' - 1) / (m' + 1), |s| <= 0.172, and atanh s = s * A(s**2), A(u) = sum u**n /
    (2n+1), |A'| <= 1/2. For k = 0 the value (possibly tiny: x near 1) is computed relative
    to its size; otherwise |value| >= 1/2 and it is computed at 2**-f.
    """
    b = m.bit_length() - 1
    k = b + e
    if m == 1 << b:
        raise ValueError("log2 of a power of two is exact: no approximation needed")
    top = 1 << b  # m' = m / top in [1, 2)
    if m * m > top * top * 2:  # m' > sqrt(2): use m' / 2
        top <<= 1
        k += 1
    f = bits + 24
    diff = m - top
    s, g = _ratio_fixed(abs(diff), m + top, f)  # |s| * 2**g within one unit
    u, u_err = _square(s, g, f, 1)
    series, a_err = _odd_series(u, f, alternating=False)
    atanh = s * series >> f  # within a_err + u_err + 2 units of 2**-g
    ln2 = ln2_fixed(f + 2)
    # 2 atanh / ln 2: the error scales by 2 / ln 2 < 3, ln 2's own 4 units add < 6 more
    value = (atanh << (f + 3)) // ln2
    err = 3 * (a_err + u_err + 2) + 7
    sign = int(diff < 0)
    if k == 0:
        return sign, Approx(value, -g, err)
    fraction = _shift_to(Approx(value, -g, err), f)
    whole = abs(k) << f
    if (k < 0) == bool(sign):
        return int(k < 0), Approx(whole + fraction.m, -f, fraction.err)
    return int(k < 0), Approx(whole - fraction.m, -f, fraction.err)
