"""The transcendental forms as the tests and tools/sweep_x87 check them: operand mixes, the
decimal reference of each, and how f80 is called.

Why here: tests/isa/test_f80_transcendental.py (a few thousand cases in CI) and
tools/sweep_x87.py (100,000 per form, and the measurement against the host) must check the
same thing. The operands avoid what the reference cannot decide (exact results, arguments
so small that sin x is x to 60 digits); the tests check those by their own rules.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction

from pentsim.isa import f80
from tests.isa import decimal_reference as ref

BIAS = 16383
ROUNDING = f80.IE | f80.DE | f80.ZE | f80.OE | f80.UE | f80.PE | f80.C1 | f80.C2


def cw_of(rc: int) -> int:
    return 0x007F | rc << 10  # PC = 24: the transcendentals must ignore it


def ext(sign: int, exp: int, sig: int) -> int:
    return sign << 79 | (exp + BIAS) << 64 | sig


def _sig(rng: random.Random) -> int:
    """A normal significand that is not a short dyadic (so y/x and log2 x stay irrational
    or at least far from every rounding boundary): the low bit is set."""
    return 1 << 63 | rng.getrandbits(63) | 1


def number(rng: random.Random, lo: int, hi: int, sign: int | None = None) -> int:
    s = rng.getrandbits(1) if sign is None else sign
    return ext(s, rng.randrange(lo, hi), _sig(rng))


def _near_half_pi_multiple(rng: random.Random) -> int:
    """The 64-bit value nearest k * pi/2 (k up to 2**62), moved by a few units: where the
    argument reduction loses the most bits."""
    k = rng.getrandbits(rng.randrange(1, 63)) or 1
    with ref.localcontext(ref.Context(prec=150)):
        target = Fraction(ref._pi() * k / 2)
    bits, _ = ref.round_exact(target, 0)
    return (bits + rng.randrange(-3, 4)) | rng.getrandbits(1) << 79


def trig_operands(rng: random.Random, n: int) -> list[int]:
    out = []
    for _ in range(n):
        kind = rng.randrange(6)
        if kind == 0:
            out.append(_near_half_pi_multiple(rng))
        elif kind == 1:  # just below the 2**63 limit
            out.append(ext(rng.getrandbits(1), 62, (1 << 64) - 1 - rng.getrandbits(20)))
        elif kind == 2:  # small: where sin x is close to x (but not too close to decide)
            out.append(number(rng, -60, -10))
        else:
            out.append(number(rng, -10, 63))
    return out



def f2xm1_operands(rng: random.Random, n: int) -> list[int]:
    out = []
    for _ in range(n):
        kind = rng.randrange(4)
        if kind == 0:  # just inside +-1
            out.append(ext(rng.getrandbits(1), -1, (1 << 64) - 1 - rng.getrandbits(30)))
        elif kind == 1:  # tiny, down to the denormal range
            out.append(number(rng, -16300, -60))
        else:
            out.append(number(rng, -64, 0))
    return out


def atan_operands(rng: random.Random, n: int) -> list[tuple[int, int]]:
    out = []
    for _ in range(n):
        kind = rng.randrange(5)
        x_exp = rng.randrange(-60, 60)
        if kind == 0:  # |y| and |x| nearly equal: angles near +-pi/4, +-3pi/4
            y_exp = x_exp
        elif kind == 1:  # a tiny ratio (the angle close to 0 or pi) or a huge one (pi/2)
            y_exp = x_exp + rng.choice((-1, 1)) * rng.randrange(30, 200)
        elif kind == 2:  # results in the denormal range
            y_exp, x_exp = rng.randrange(-16445, -16300), rng.randrange(0, 80)
        else:
            y_exp = x_exp + rng.randrange(-70, 70)
        out.append((ext(rng.getrandbits(1), x_exp, _sig(rng)),
                    ext(rng.getrandbits(1), max(y_exp, -16382), _sig(rng))))
    return out


def log_operands(rng: random.Random, n: int) -> list[tuple[int, int]]:
    """(x, y) for FYL2X: x anywhere (near 1 too), y anywhere, and products that overflow or
    land in the denormal range."""
    out = []
    for _ in range(n):
        kind = rng.randrange(5)
        y = number(rng, -60, 60)
        if kind == 0:  # x = 1 +- a little: log2 x tiny
            x = ext(0, 0, 1 << 63 | rng.getrandbits(rng.randrange(2, 63)) | 1)
            if rng.getrandbits(1):
                x = ext(0, -1, (1 << 64) - 1 - rng.getrandbits(rng.randrange(2, 63)))
        elif kind == 1:  # overflow, or a denormal result (a tiny y, log2 x below 1)
            if rng.getrandbits(1):
                x, y = number(rng, 2, 16000, sign=0), number(rng, 16370, 16384)
            else:
                near_one = 1 << 63 | rng.getrandbits(63) >> rng.randrange(1, 60) | 1
                x, y = ext(0, 0, near_one), number(rng, -16382, -16370)
        else:
            x = number(rng, -16382, 16384, sign=0) if kind == 2 else number(rng, -60, 60, 0)
        out.append((x, y))
    return out


def log1p_operands(rng: random.Random, n: int) -> list[tuple[int, int]]:
    """(x, y) for FYL2XP1: x inside Intel's range, tiny x, and x beyond the range (> -1)."""
    out = []
    for _ in range(n):
        kind = rng.randrange(4)
        if kind == 0:
            x = number(rng, -16300, -64)
        elif kind == 1:  # beyond |x| < 1 - sqrt(2)/2, where pentsim (and the host) go on
            x = number(rng, -1, 40, sign=0) if rng.getrandbits(1) else number(rng, -2, 0, 1)
        else:
            x = number(rng, -64, -2)
        out.append((x, number(rng, -60, 60)))
    return out



Operands = list[tuple[int, ...]]


@dataclass(frozen=True)
class TranscendentalForm:
    """One form: its operands (as the snippet's A and B: ST(0), ST(1)), the exact values of
    its results by the decimal reference, and its f80 call giving (results, flags). The
    results are in the order `x87_host`'s snippet stores them (FPTAN: 1.0, then tan;
    FSINCOS: cos, then sin)."""

    name: str
    operands: Callable[[random.Random, int], Operands]
    reference: Callable[..., list[Decimal]]
    model: Callable[..., tuple[list[int], int]]
    plain: tuple[tuple[int, int], ...]  # exponent ranges of plain random operands (A, B)
    computed: tuple[int, ...] = (0,)  # which results are computed (FPTAN's 1.0 is not)

    def plain_operands(self, rng: random.Random, n: int) -> Operands:
        """Random operands with uniformly random exponents in `plain` and random signs
        (positive where the function needs it), for measuring the host without the edges."""
        positive = self.name == "fyl2x"
        return [tuple(number(rng, lo, hi, 0 if positive and k == 0 else None)
                      for k, (lo, hi) in enumerate(self.plain)) for _ in range(n)]


def _unary(fn: Callable[[int, int], tuple[int, int]]) -> Callable[..., tuple[list[int], int]]:
    def model(a: int, cw: int) -> tuple[list[int], int]:
        value, flags = fn(a, cw)
        return [value], flags
    return model


def _pushing(fn) -> Callable[..., tuple[list[int], int]]:
    def model(a: int, cw: int) -> tuple[list[int], int]:
        first, pushed, flags = fn(a, cw)
        return [pushed, first], flags
    return model


def _binary(fn) -> Callable[..., tuple[list[int], int]]:
    def model(x: int, y: int, cw: int) -> tuple[list[int], int]:
        value, flags = fn(x, y, cw)
        return [value], flags
    return model


def _one(rng: random.Random, n: int, gen) -> Operands:
    return [(a,) for a in gen(rng, n)]


def _product(log: Callable[[Fraction], Decimal]) -> Callable[..., list[Decimal]]:
    def reference(x: int, y: int) -> list[Decimal]:
        with ref.localcontext(ref._CTX):
            return [log(ref.value_of(x)) * ref._dec(ref.value_of(y))]
    return reference


def _sin_cos(a: int) -> tuple[Decimal, Decimal]:
    return ref.sin_cos(ref.value_of(a))


_TRIG_PLAIN = ((-20, 2),)  # 2**-20 <= |x| < 4: the sweep's mix has the large ones
_PAIR_PLAIN = ((-60, 60), (-60, 60))

FORMS: tuple[TranscendentalForm, ...] = (
    TranscendentalForm("fsin", lambda rng, n: _one(rng, n, trig_operands),
                       lambda a: [_sin_cos(a)[0]], _unary(f80.sin), _TRIG_PLAIN),
    TranscendentalForm("fcos", lambda rng, n: _one(rng, n, trig_operands),
                       lambda a: [_sin_cos(a)[1]], _unary(f80.cos), _TRIG_PLAIN),
    TranscendentalForm("fsincos", lambda rng, n: _one(rng, n, trig_operands),
                       lambda a: [_sin_cos(a)[1], _sin_cos(a)[0]], _pushing(f80.sincos),
                       _TRIG_PLAIN, (0, 1)),
    TranscendentalForm("fptan", lambda rng, n: _one(rng, n, trig_operands),
                       lambda a: [Decimal(1), ref.tan(ref.value_of(a))], _pushing(f80.ptan),
                       _TRIG_PLAIN, (1,)),
    TranscendentalForm("f2xm1", lambda rng, n: _one(rng, n, f2xm1_operands),
                       lambda a: [ref.exp2m1(ref.value_of(a))], _unary(f80.f2xm1),
                       ((-64, 0),)),
    TranscendentalForm("fpatan", atan_operands,
                       lambda x, y: [ref.atan2(ref.value_of(y), ref.value_of(x))],
                       _binary(f80.patan), _PAIR_PLAIN),
    TranscendentalForm("fyl2x", log_operands, _product(ref.log2), _binary(f80.yl2x),
                       _PAIR_PLAIN),
    TranscendentalForm("fyl2xp1", log1p_operands, _product(ref.log2_1p), _binary(f80.yl2xp1),
                       ((-64, -2), (-60, 60))),  # |x| < 1/4: inside Intel's range
)


def expected(form: TranscendentalForm, operands: tuple[int, ...], rc: int) -> tuple[list[int],
                                                                                    int]:
    """The reference's results and flags: each exact value rounded under RC, flags ORed,
    and C1 that of the last result (FSINCOS: the sine's, FPTAN: the tangent's), with DE
    for a denormal operand."""
    results, flags, c1 = [], 0, 0
    for value in form.reference(*operands):
        if value == 1 and form.name == "fptan":
            results.append(f80.ONE)
            continue
        bits, value_flags = ref.round_extended(value, rc)
        results.append(bits)
        flags |= value_flags
        c1 = value_flags & f80.C1
    if any(a >> 64 & 0x7FFF == 0 and a & ((1 << 64) - 1) for a in operands):
        flags |= f80.DE
    return results, (flags & ~f80.C1) | c1


def mismatches(form: TranscendentalForm, n: int, seed: int) -> list[str]:
    """n operands of `form`, each under one RC in turn, f80 against the reference."""
    rng = random.Random(f"{seed}:{form.name}")
    found = []
    for i, operands in enumerate(form.operands(rng, n)):
        rc = i % 4
        want = expected(form, operands, rc)
        got_results, got_flags = form.model(*operands, cw_of(rc))
        if (got_results, got_flags & ROUNDING) != (want[0], want[1] & ROUNDING):
            found.append(f"{form.name} rc={rc} {[hex(a) for a in operands]}: "
                         f"f80 {[hex(r) for r in got_results]} flags {got_flags & ROUNDING:#x}"
                         f", reference {[hex(r) for r in want[0]]} flags {want[1]:#x}")
    return found
