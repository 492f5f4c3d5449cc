"""Exact x87 arithmetic on 80-bit extended-precision values held in Python ints.

Why: the article's code (fast_ftol, perspective setup, FISTP under a changed control word)
depends on the exact bits the x87 produces, including how the control word's rounding and
precision fields act and which status flags come up. A float64 model gets those wrong, so
every operation here computes its exact result with Python big ints and hands it to one
rounding routine, `_round`, which applies the rounding control (RC), the precision (PC or
the destination format) and the exponent range, and reports PE, UE, OE and C1.

The interpreter keeps the register stack, TOP, tags, CW and SW; these functions only map
operands and a control word to `(result, flags)`, where flags use the real FSW bit positions
(`IE` … `PE`, `C0` … `C3`) so the caller can OR them into the status word.

Scope, on purpose:
- Only the masked responses are modelled: the simulator always behaves as if every
  exception is masked (the article's code keeps the default masks), so an exception raises
  its flag and the default result (QNaN indefinite, infinity, the largest finite value, a
  denormal) is delivered. The ES summary bit, the stack fault and TOP are the caller's.
- Encodings the 387 and later reject (unnormals, pseudo-infinities, pseudo-NaNs) are invalid
  operands: IE and the indefinite. Pseudo-denormals (exponent 0, integer bit set) are
  accepted, as the Pentium does: denormal operands (DE) worth sig * 2**-16445.
- PC = 01 is reserved; it is treated as 64-bit precision (so does the host CPU).
- C1 is returned set when a rounded result's magnitude was rounded up, which is how the CPU
  reports it; C0, C2 and C3 by the compares, FXAM, FPREM/FPREM1 (the quotient bits and
  "incomplete") and the out-of-range trigonometric operands (C2), where they are defined.

Where Intel's text leaves a choice, the behaviour is the one the host-CPU oracle shows
(tests/oracle/test_x87_oracle.py): tininess is judged after rounding; on a tie between two
NaN significands the positive NaN wins; IE (sqrt of a negative) and ZE hide DE; FST, FIST
and FBSTP raise no DE; the constants raise nothing, not even PE; FPREM's partial reduction
(exponents 64 or more apart) goes down by 32 * (D // 32 - 1) exponents at a time; FBLD
weighs a nibble above 9 as its value.

The transcendentals (FSIN, FCOS, FSINCOS, FPTAN, FPATAN, F2XM1, FYL2X, FYL2XP1) are
microcode on every x87, and Intel and AMD differ in their last bits, so no host CPU is an
oracle for them. pentsim defines each as its exact mathematical value rounded once to 64
bits under RC (the CPU applies RC to them and ignores PC), with the flags that rounding
gives (PE, UE, OE, C1; FSINCOS's C1 is the sine's). `pentsim/isa/elementary.py` computes
the values with Python integers to a proven error bound, and `_correctly_rounded` raises the
precision until the rounding is certain, so the result is deterministic and never differs
from the correctly rounded one; tests/isa/test_f80_transcendental.py checks that against
an independent 60-digit decimal computation. Domains are the P5's: FSIN, FCOS, FSINCOS and
FPTAN set C2 and leave |x| >= 2**63 as it is; FPTAN pushes 1.0; F2XM1 takes -1..+1 (outside
it, where Intel leaves the result undefined, pentsim leaves the operand and raises PE, as
the host does); FYL2XP1, documented for |x| < 1 - sqrt(2)/2, is computed for every x > -1
(as the host does), x = -1 is log2(0) and x < -1 invalid. Special operands (zeros,
infinities, NaNs, unsupported encodings, denormals) behave exactly as on the host
(tests/oracle/test_x87_transcendental.py).

Measured against the host (an AMD EPYC; `python -m tools.sweep_x87`, 100,000 operands per
form, every RC in turn): the share of results bit-equal to pentsim's, and the largest
difference. On plain random operands (|x| from 2**-20 to 4 for the trigonometric forms,
exponents within +-60 for the others, |x| < 1/4 for FYL2XP1): FSIN 98.7 % (at most 76 ulps
apart), FCOS 98.8 % (2,440 ulps, where cos x is near 0), FSINCOS 98.8 % of both results (152
ulps), FPTAN 95.5 % (17,900 ulps, near the poles), F2XM1 97.4 %, FPATAN 98.3 %, FYL2X
97.9 %, FYL2XP1 97.0 % (these four never more than 1 ulp apart); with the status flags
compared too, 0.2 to 1 point fewer. On the sweep's edge-seeking operands (arguments near
multiples of pi/2 and up to 2**63) the trigonometric forms agree on only 22 to 31 % of
results and differ by up to 6e22 ulps: the host reduces the argument with a 66-bit pi, as
Intel documents for its own x87 (FSIN of FLDPI's value gives exactly -2**-64, that value
minus the 66-bit pi, where the exact sine is -5.0166e-20), so its error grows with |x| and
near multiples of pi/2; the other four stay within one ulp there too (97.4 to 98.6 %
equal). The host also raises PE on some exact results (F2XM1 of +-1, FYL2X of a power of
two), rounds FPTAN of a denormal as if tan x were below x, and returns a number for FYL2XP1
of x < -1; pentsim does not.
"""

from __future__ import annotations

import enum
import math
import struct
from collections.abc import Callable
from typing import NamedTuple

from pentsim.isa import elementary
from pentsim.isa.elementary import Approx, Signed

IE, DE, ZE, OE, UE, PE = 0x1, 0x2, 0x4, 0x8, 0x10, 0x20
C0, C1, C2, C3 = 0x100, 0x200, 0x400, 0x4000

RC_NEAREST, RC_DOWN, RC_UP, RC_ZERO = 0, 1, 2, 3

SIGN_BIT = 1 << 79
INT_BIT = 1 << 63
QUIET_BIT = 1 << 62
SIG_MASK = (1 << 64) - 1
EXP_MAX = 0x7FFF
BIAS = 16383

ONE = 0x3FFF_8000_0000_0000_0000
HALF = 0x3FFE_8000_0000_0000_0000
ZERO = 0
INDEFINITE = 0xFFFF_C000_0000_0000_0000

_UNORDERED = C3 | C2 | C0


class _Kind(enum.Enum):
    """What an 80-bit encoding means to an arithmetic instruction."""

    ZERO = enum.auto()
    FINITE = enum.auto()  # normal, denormal or pseudo-denormal
    INF = enum.auto()
    QNAN = enum.auto()
    SNAN = enum.auto()
    INVALID = enum.auto()  # unnormal, pseudo-infinity, pseudo-NaN


class _Operand(NamedTuple):
    """A decoded operand: for FINITE its value is (-1)**sign * sig * 2**exp, exactly."""

    kind: _Kind
    sign: int
    sig: int
    exp: int
    denormal: bool


class _Format(NamedTuple):
    """Where a result is rounded to: significand bits and the exponent range of normals."""

    precision: int
    emin: int  # exponent of the smallest normal, as in 1.f * 2**emin
    emax: int


class _Rounded(NamedTuple):
    """A rounded result: (-1)**sign * sig * 2**exp, or an infinity; flags PE, UE, OE, C1."""

    sign: int
    sig: int
    exp: int
    inf: bool
    flags: int


_EXT_EMIN = 1 - BIAS
_EXT = _Format(64, _EXT_EMIN, BIAS)
# PC field -> the extended exponent range with 24, 53 or 64 bits (01 is reserved: 64).
_EXT_BY_PC = {
    pc: _EXT._replace(precision=bits) for pc, bits in ((0, 24), (1, 64), (2, 53), (3, 64))
}
_F32 = _Format(24, -126, 127)
_F64 = _Format(53, -1022, 1023)
_NANS = (_Kind.QNAN, _Kind.SNAN)


# --- decoding ------------------------------------------------------------------------------


def _decode(a: int) -> _Operand:
    """Classify an 80-bit encoding and, for numbers, give its exact value."""
    sign = a >> 79 & 1
    biased = a >> 64 & EXP_MAX
    sig = a & SIG_MASK
    if biased == EXP_MAX:
        if not sig & INT_BIT:
            kind = _Kind.INVALID
        elif sig == INT_BIT:
            kind = _Kind.INF
        else:
            kind = _Kind.QNAN if sig & QUIET_BIT else _Kind.SNAN
        return _Operand(kind, sign, sig, 0, False)
    if biased == 0:
        if sig == 0:
            return _Operand(_Kind.ZERO, sign, 0, 0, False)
        return _Operand(_Kind.FINITE, sign, sig, _EXT_EMIN - 63, True)
    if not sig & INT_BIT:
        return _Operand(_Kind.INVALID, sign, sig, 0, False)
    return _Operand(_Kind.FINITE, sign, sig, biased - BIAS - 63, False)


def _rc(cw: int) -> int:
    return cw >> 10 & 3


# --- the one rounding routine ------------------------------------------------------------


def _chop(sign: int, sig: int, shift: int, rc: int) -> tuple[int, bool, bool]:
    """Drop the low `shift` bits of `sig` under rounding control `rc`.

    Returns (kept bits, inexact, rounded up in magnitude).
    """
    if shift <= 0:
        return sig, False, False
    kept = sig >> shift
    rest = sig & ((1 << shift) - 1)
    if rest == 0:
        return kept, False, False
    half = 1 << (shift - 1)
    if rc == RC_NEAREST:
        up = rest > half or (rest == half and kept & 1 == 1)
    elif rc == RC_DOWN:
        up = sign == 1
    elif rc == RC_UP:
        up = sign == 0
    else:
        up = False
    return kept + up, True, up


def _round(sign: int, sig: int, exp: int, fmt: _Format, rc: int) -> _Rounded:
    """Round the exact value (-1)**sign * sig * 2**exp (sig > 0) into `fmt` under `rc`.

    Callers with an inexact quotient or root pass it with enough extra bits and the sticky
    bit ORed into the lowest one, so the rounding sees the true value's position.
    As on the x87 with masked exceptions:
    - tininess is judged after rounding to `fmt.precision` bits with an unbounded exponent;
      a tiny result is then denormalized (rounded at the fixed weight of the smallest
      denormal), and UE is raised only if that lost bits;
    - an overflow gives infinity or the largest finite value, whichever RC points to.
    """
    p = fmt.precision
    shift = sig.bit_length() - p
    kept, inexact, up = _chop(sign, sig, shift, rc)
    top = exp + max(shift, 0) + kept.bit_length() - 1  # exponent of the leading bit
    if top < fmt.emin:
        shift = fmt.emin - p + 1 - exp
        kept, inexact, up = _chop(sign, sig, shift, rc)
        flags = (UE | PE if inexact else 0) | (C1 if up else 0)
        return _Rounded(sign, kept, exp + max(shift, 0), False, flags)
    if top > fmt.emax:
        to_inf = rc == RC_NEAREST or rc == (RC_DOWN if sign else RC_UP)
        if to_inf:
            return _Rounded(sign, 0, 0, True, OE | PE | C1)
        return _Rounded(sign, (1 << p) - 1, fmt.emax - p + 1, False, OE | PE)
    if kept >> p:  # rounding carried out: 2**p, keep it as p bits
        kept >>= 1
        shift += 1
    flags = (PE if inexact else 0) | (C1 if up else 0)
    return _Rounded(sign, kept, exp + max(shift, 0), False, flags)


# --- encoding ------------------------------------------------------------------------------


def _pack80(r: _Rounded) -> int:
    """Encode a rounded (or exact, at most 64-bit) value as an 80-bit extended value."""
    sign = r.sign << 79
    if r.inf:
        return sign | EXP_MAX << 64 | INT_BIT
    if r.sig == 0:
        return sign
    n = r.sig.bit_length()
    top = r.exp + n - 1
    if top >= _EXT_EMIN:
        return sign | (top + BIAS) << 64 | r.sig << (64 - n)
    return sign | r.sig << (r.exp - (_EXT_EMIN - 63))


def _exact80(sign: int, sig: int, exp: int) -> int:
    """Encode a value known to fit the extended format exactly."""
    return _pack80(_Rounded(sign, sig, exp, False, 0))


def _pack_ieee(r: _Rounded, fmt: _Format) -> int:
    """Encode a value rounded to `fmt` as IEEE single or double (hidden integer bit)."""
    p = fmt.precision
    exp_bits = (fmt.emax + 1).bit_length()
    sign = r.sign << (exp_bits + p - 1)
    if r.inf:
        return sign | ((1 << exp_bits) - 1) << (p - 1)
    if r.sig == 0:
        return sign
    n = r.sig.bit_length()
    top = r.exp + n - 1
    if top >= fmt.emin:
        return sign | (top + fmt.emax) << (p - 1) | (r.sig << (p - n)) - (1 << (p - 1))
    return sign | r.sig << (r.exp - (fmt.emin - p + 1))


def _decode_ieee(bits: int, fmt: _Format) -> tuple[int, int]:
    """FLD m32/m64: widen an IEEE single or double to extended, exactly."""
    p = fmt.precision
    exp_bits = (fmt.emax + 1).bit_length()
    sign = bits >> (exp_bits + p - 1) & 1
    biased = bits >> (p - 1) & ((1 << exp_bits) - 1)
    frac = bits & ((1 << (p - 1)) - 1)
    if biased == (1 << exp_bits) - 1:
        sig = INT_BIT | frac << (64 - p)
        if frac and not sig & QUIET_BIT:
            return sign << 79 | EXP_MAX << 64 | sig | QUIET_BIT, IE
        return sign << 79 | EXP_MAX << 64 | sig, 0
    if biased == 0:
        return _exact80(sign, frac, fmt.emin - p + 1), DE if frac else 0
    return _exact80(sign, frac | 1 << (p - 1), biased - fmt.emax - p + 1), 0


# --- NaNs and the shared operand checks ----------------------------------------------------


def _quiet(a: int) -> int:
    return a | QUIET_BIT


def _propagate(a: int, b: int) -> int:
    """The NaN an arithmetic op returns, quieted: of two NaNs the larger significand.

    Comparing the raw significands also gives the documented "a QNaN beats an SNaN", since
    only the QNaN has bit 62 set. On a tie the positive one wins (the host CPU's choice;
    Intel's table of NaN rules leaves the tie open).
    """
    a_nan = _decode(a).kind in _NANS
    b_nan = _decode(b).kind in _NANS
    if a_nan and b_nan:
        a_sig, b_sig = a & SIG_MASK, b & SIG_MASK
        return _quiet(a & b if a_sig == b_sig else a if a_sig > b_sig else b)
    return _quiet(a if a_nan else b)


def _special(a: int, x: _Operand, b: int, y: _Operand) -> tuple[int, int] | None:
    """Results for invalid encodings and NaNs, which every arithmetic op handles alike."""
    if _Kind.INVALID in (x.kind, y.kind):
        return INDEFINITE, IE
    if x.kind in _NANS or y.kind in _NANS:
        return _propagate(a, b), IE if _Kind.SNAN in (x.kind, y.kind) else 0
    return None


def _denormal(*ops: _Operand) -> int:
    return DE if any(op.denormal for op in ops) else 0


def _finish(sign: int, sig: int, exp: int, cw: int, flags: int) -> tuple[int, int]:
    """Round an exact nonzero arithmetic result under CW's RC and PC and encode it."""
    r = _round(sign, sig, exp, _EXT_BY_PC[cw >> 8 & 3], _rc(cw))
    return _pack80(r), flags | r.flags


def _inf(sign: int) -> int:
    return sign << 79 | EXP_MAX << 64 | INT_BIT


def _extra_bits(sig: int, exp: int, sticky: bool) -> tuple[int, int]:
    """Fold a nonzero remainder into one extra low bit, so `_round` sees it as sticky."""
    return sig << 1 | sticky, exp - 1


# --- arithmetic ----------------------------------------------------------------------------


def add(a: int, b: int, cw: int) -> tuple[int, int]:
    """FADD: a + b."""
    return _add(a, b, 0, cw)


def sub(a: int, b: int, cw: int) -> tuple[int, int]:
    """FSUB: a - b (FSUBR is sub(b, a))."""
    return _add(a, b, 1, cw)


def _add(a: int, b: int, negate_b: int, cw: int) -> tuple[int, int]:
    """a + (-1)**negate_b * b (a flag, not a flipped b, so that a NaN b keeps its sign)."""
    x, y = _decode(a), _decode(b)
    special = _special(a, x, b, y)
    if special:
        return special
    y_sign = y.sign ^ negate_b
    flags = _denormal(x, y)
    if x.kind is _Kind.INF or y.kind is _Kind.INF:
        if x.kind is y.kind and x.sign != y_sign:
            return INDEFINITE, IE
        return (a if x.kind is _Kind.INF else _inf(y_sign)), flags
    exp = min(x.exp, y.exp)
    total = (-1) ** x.sign * (x.sig << (x.exp - exp)) + (-1) ** y_sign * (y.sig << (y.exp - exp))
    if total == 0:
        # Exact zero: +0, or -0 under round-down, unless both addends are zeros of one sign.
        same = x.kind is y.kind is _Kind.ZERO and x.sign == y_sign
        sign = x.sign if same else int(_rc(cw) == RC_DOWN)
        return sign << 79, flags
    return _finish(int(total < 0), abs(total), exp, cw, flags)


def mul(a: int, b: int, cw: int) -> tuple[int, int]:
    """FMUL: a * b."""
    x, y = _decode(a), _decode(b)
    special = _special(a, x, b, y)
    if special:
        return special
    sign = x.sign ^ y.sign
    flags = _denormal(x, y)
    kinds = (x.kind, y.kind)
    if _Kind.INF in kinds:
        if _Kind.ZERO in kinds:
            return INDEFINITE, IE
        return _inf(sign), flags
    if _Kind.ZERO in kinds:
        return sign << 79, flags
    return _finish(sign, x.sig * y.sig, x.exp + y.exp, cw, flags)


def div(a: int, b: int, cw: int) -> tuple[int, int]:
    """FDIV: a / b (FDIVR is div(b, a))."""
    x, y = _decode(a), _decode(b)
    special = _special(a, x, b, y)
    if special:
        return special
    sign = x.sign ^ y.sign
    if x.kind is y.kind and x.kind in (_Kind.INF, _Kind.ZERO):
        return INDEFINITE, IE
    if y.kind is _Kind.ZERO:  # ZE only for a finite dividend, and it hides DE
        return _inf(sign), ZE if x.kind is _Kind.FINITE else 0
    flags = _denormal(x, y)
    if x.kind is _Kind.INF:
        return _inf(sign), flags
    if x.kind is _Kind.ZERO or y.kind is _Kind.INF:
        return sign << 79, flags
    # Scale the dividend so the quotient has at least 66 bits: 64 kept, guard, sticky.
    scale = max(0, 66 + y.sig.bit_length() - x.sig.bit_length())
    quotient, remainder = divmod(x.sig << scale, y.sig)
    sig, exp = _extra_bits(quotient, x.exp - y.exp - scale, remainder != 0)
    return _finish(sign, sig, exp, cw, flags)


def sqrt(a: int, cw: int) -> tuple[int, int]:
    """FSQRT: the square root; -0 gives -0, anything else below zero is invalid."""
    x = _decode(a)
    special = _special(a, x, a, x)
    if special:
        return special
    if x.kind is _Kind.ZERO or (x.kind is _Kind.INF and not x.sign):
        return a, 0
    if x.sign:  # IE hides DE
        return INDEFINITE, IE
    # Make the exponent even and the radicand wide enough for a root of at least 66 bits.
    scale = max(0, 132 - x.sig.bit_length())
    scale += (x.exp - scale) & 1
    radicand = x.sig << scale
    root = math.isqrt(radicand)
    sig, exp = _extra_bits(root, (x.exp - scale) // 2, root * root != radicand)
    return _finish(0, sig, exp, cw, _denormal(x))


def rndint(a: int, cw: int) -> tuple[int, int]:
    """FRNDINT: round to an integer under RC; PC does not apply."""
    x = _decode(a)
    special = _special(a, x, a, x)
    if special:
        return special
    if x.kind is not _Kind.FINITE or x.exp >= 0:  # zeros, infinities, integers
        return a, 0
    kept, inexact, up = _chop(x.sign, x.sig, -x.exp, _rc(cw))
    flags = _denormal(x) | (PE if inexact else 0) | (C1 if up else 0)
    return _exact80(x.sign, kept, 0), flags


# --- loads and stores ----------------------------------------------------------------------


def from_int(value: int) -> tuple[int, int]:
    """FILD m16/m32/m64: every 64-bit integer is exact in extended precision."""
    if not -(1 << 63) <= value < 1 << 63:
        raise ValueError(f"FILD loads at most 64-bit integers, got {value}")
    return _exact80(int(value < 0), abs(value), 0), 0


def from_f32(bits: int) -> tuple[int, int]:
    """FLD m32: exact widening; DE for a denormal, IE and quieting for an SNaN."""
    return _decode_ieee(bits, _F32)


def from_f64(bits: int) -> tuple[int, int]:
    """FLD m64: exact widening; DE for a denormal, IE and quieting for an SNaN."""
    return _decode_ieee(bits, _F64)


def memory_operand(bits: int, size: int) -> tuple[int, bool]:
    """An m32/m64 source of FADD, FCOM … as the FPU sees it: (exact value, was denormal).

    Unlike FLD, the widening itself raises nothing and keeps an SNaN signalling: the
    arithmetic then picks the NaN and raises IE, and DE for a denormal source counts only
    when neither operand is a NaN or an unsupported encoding (host-CPU oracle,
    tests/oracle/test_interp_x87.py). `with_source_denormal` applies that rule.
    """
    fmt = _F32 if size == 4 else _F64
    value, flags = _decode_ieee(bits, fmt)
    if flags & IE:
        value &= ~QUIET_BIT  # _decode_ieee quiets an SNaN, as FLD does: undo that
    return value, bool(flags & DE)


def with_source_denormal(flags: int, a: int, b: int) -> int:
    """`flags` of an op on a and b, plus DE for a denormal memory source (see above)."""
    x, y = _decode(a), _decode(b)
    if x.kind in _NANS or y.kind in _NANS or _Kind.INVALID in (x.kind, y.kind):
        return flags
    return flags | DE if not flags & (IE | ZE) else flags


def to_f32(a: int, cw: int) -> tuple[int, int]:
    """FST/FSTP m32: round to single under RC (PC does not apply); returns the bit pattern."""
    return _to_ieee(a, cw, _F32)


def to_f64(a: int, cw: int) -> tuple[int, int]:
    """FST/FSTP m64: round to double under RC (PC does not apply); returns the bit pattern."""
    return _to_ieee(a, cw, _F64)


def _to_ieee(a: int, cw: int, fmt: _Format) -> tuple[int, int]:
    x = _decode(a)
    p = fmt.precision
    exp_bits = (fmt.emax + 1).bit_length()
    nan = ((1 << exp_bits) - 1) << (p - 1)
    if x.kind is _Kind.INVALID:
        return 1 << (exp_bits + p - 1) | nan | 1 << (p - 2), IE
    if x.kind in _NANS:
        frac = (x.sig | QUIET_BIT) >> (64 - p) & ((1 << (p - 1)) - 1)
        return x.sign << (exp_bits + p - 1) | nan | frac, IE if x.kind is _Kind.SNAN else 0
    if x.kind is _Kind.INF:
        return _pack_ieee(_Rounded(x.sign, 0, 0, True, 0), fmt), 0
    if x.kind is _Kind.ZERO:
        return x.sign << (exp_bits + p - 1), 0
    r = _round(x.sign, x.sig, x.exp, fmt, _rc(cw))
    return _pack_ieee(r, fmt), r.flags


def to_int(a: int, cw: int, bits: int) -> tuple[int, int]:
    """FIST/FISTP m16/m32/m64: round under RC; the integer indefinite and IE when it won't fit.

    Returns the two's complement bit pattern as an unsigned int of `bits` bits.
    """
    indefinite = 1 << (bits - 1)
    x = _decode(a)
    if x.kind is _Kind.ZERO:
        return 0, 0
    if x.kind is not _Kind.FINITE:
        return indefinite, IE
    if x.exp >= 0:
        value, inexact, up = x.sig << x.exp, False, False
    else:
        value, inexact, up = _chop(x.sign, x.sig, -x.exp, _rc(cw))
    signed = -value if x.sign else value
    if not -indefinite <= signed < indefinite:
        return indefinite, IE
    return signed & ((1 << bits) - 1), (PE if inexact else 0) | (C1 if up else 0)


# --- compares, sign operations, constants --------------------------------------------------


def _ordinal(x: _Operand) -> int:
    """An int that orders like the operand's value (infinities beyond every finite value)."""
    if x.kind is _Kind.INF:
        magnitude = 1 << (2 * BIAS + 64 + 1)
    elif x.kind is _Kind.ZERO:
        magnitude = 0
    else:
        magnitude = x.sig << (x.exp - (_EXT_EMIN - 63))
    return -magnitude if x.sign else magnitude


def compare(a: int, b: int, quiet: bool = False) -> tuple[int, int]:
    """FCOM (or FUCOM with quiet=True): compare a (ST(0)) with b; returns (C3|C2|C0, flags).

    a > b gives 0, a < b C0, a = b C3, unordered all three. FCOM raises IE for any NaN,
    FUCOM only for an SNaN; both for an invalid encoding.
    """
    x, y = _decode(a), _decode(b)
    kinds = (x.kind, y.kind)
    if _Kind.INVALID in kinds or _Kind.SNAN in kinds:
        return _UNORDERED, IE
    if _Kind.QNAN in kinds:
        return _UNORDERED, 0 if quiet else IE
    flags = _denormal(x, y)
    left, right = _ordinal(x), _ordinal(y)
    if left > right:
        return 0, flags
    return (C0 if left < right else C3), flags


def test(a: int) -> tuple[int, int]:
    """FTST: compare a with +0.0."""
    return compare(a, ZERO)


def chs(a: int) -> tuple[int, int]:
    """FCHS: flip the sign bit; no encoding raises anything."""
    return a ^ SIGN_BIT, 0


def abs_(a: int) -> tuple[int, int]:
    """FABS: clear the sign bit; no encoding raises anything."""
    return a & ~SIGN_BIT, 0


# The constants of FLDPI, FLDL2T, FLDL2E, FLDLG2 and FLDLN2: their first 66 bits (the
# width of the 387's constant ROM) and the exponent of the leading bit. None of them is a
# dyadic number, so a sticky bit below the 66 makes the rounding that of the exact value.
# That matters: L2E and LG2 end in binary 10, so rounding the 66 bits themselves to nearest
# would be a tie, and the host rounds LG2 up, as the exact value says (66 bits checked
# against Python's decimal in tests/isa/test_f80_p5_forms.py).
_CONSTANTS = {
    "pi": (0x3_243F_6A88_85A3_08D3, 1),  # pi
    "l2t": (0x3_5269_E12F_346E_2BF9, 1),  # log2(10)
    "l2e": (0x2_E2A8_ECA5_705F_C2EE, 0),  # log2(e)
    "lg2": (0x2_6882_6A13_EF3F_DE62, -2),  # log10(2)
    "ln2": (0x2_C5C8_5FDF_473D_E6AF, -1),  # ln(2)
}


def constant(name: str, cw: int) -> tuple[int, int]:
    """FLDPI, FLDL2T, FLDL2E, FLDLG2, FLDLN2 (`name` as in `_CONSTANTS`): the constant rounded
    to 64 bits under RC. PC does not apply, and the CPU raises nothing, not even PE."""
    sig66, top = _CONSTANTS[name]
    r = _round(0, sig66 << 1 | 1, top - 66, _EXT, _rc(cw))
    return _pack80(r), 0


def pi(cw: int) -> tuple[int, int]:
    """FLDPI (see `constant`)."""
    return constant("pi", cw)


def compare_unordered(a: int, b: int) -> tuple[int, int]:
    """FUCOM: `compare` with quiet=True (IE only for an SNaN or an invalid encoding)."""
    return compare(a, b, quiet=True)


def examine(a: int) -> int:
    """FXAM of a register that is not empty: its class in C3, C2, C0 and its sign in C1.

    Unsupported 000, NaN 001, normal 010, infinity 011, zero 100, denormal 110 (a pseudo-
    denormal too, as the host reports it); empty (101) is the interpreter's, since it knows
    the tags. FXAM raises nothing, not even for an SNaN.
    """
    x = _decode(a)
    kind = {_Kind.ZERO: C3, _Kind.INF: C2 | C0, _Kind.QNAN: C0, _Kind.SNAN: C0,
            _Kind.INVALID: 0}.get(x.kind)
    if kind is None:
        kind = C3 | C2 if x.denormal else C2
    return kind | (C1 if x.sign else 0)


# --- remainders, scaling, extraction -------------------------------------------------------


def _top_exponent(x: _Operand) -> int:
    """The exponent of a finite operand's leading bit (denormals normalised)."""
    return x.exp + x.sig.bit_length() - 1


def _quotient_bits(q: int) -> int:
    """The low three bits of a remainder's quotient, where FPREM puts them: Q2 Q1 Q0 in C0,
    C3, C1 (Intel SDM Vol. 2, FPREM)."""
    return (C0 if q & 4 else 0) | (C3 if q & 2 else 0) | (C1 if q & 1 else 0)


def _remainder(a: int, b: int, nearest: bool) -> tuple[int, int]:
    """FPREM (quotient truncated) and FPREM1 (quotient rounded to nearest even): ST(0) = a
    rem b, with C0, C1, C3 the quotient's low bits and C2 = 0 when the reduction is complete.

    When the exponents differ by D >= 64 the CPU reduces only part of the way and sets C2
    (the quotient bits are then 0): it subtracts b * 2**(D - N) times trunc(a / (b * 2**(D -
    N))), with N implementation-defined between 32 and 63. The host uses N = 32 + D mod 32,
    for FPREM1 too (measured; tests/oracle/test_x87_oracle.py). The result is always exact,
    so RC and PC do not apply.
    """
    x, y = _decode(a), _decode(b)
    special = _special(a, x, b, y)
    if special:
        return special
    if x.kind is _Kind.INF or y.kind is _Kind.ZERO:
        return INDEFINITE, IE
    flags = _denormal(x, y)
    if x.kind is _Kind.ZERO:
        return a, flags
    if y.kind is _Kind.INF:  # a itself, re-encoded: a pseudo-denormal comes back normal
        return _exact80(x.sign, x.sig, x.exp), flags
    d = _top_exponent(x) - _top_exponent(y)
    partial = d >= 64
    shift = d - (32 + d % 32) if partial else 0
    low = min(x.exp, y.exp + shift)
    dividend, divisor = x.sig << (x.exp - low), y.sig << (y.exp + shift - low)
    q, r = divmod(dividend, divisor)
    sign = x.sign
    if nearest and not partial and (2 * r > divisor or (2 * r == divisor and q & 1)):
        q, r, sign = q + 1, divisor - r, sign ^ 1
    value = _exact80(sign, r, low) if r else x.sign << 79
    if partial:
        return value, flags | C2
    return value, flags | _quotient_bits(q)


def prem(a: int, b: int) -> tuple[int, int]:
    """FPREM: the partial remainder of a / b, quotient truncated (see `_remainder`)."""
    return _remainder(a, b, nearest=False)


def prem1(a: int, b: int) -> tuple[int, int]:
    """FPREM1: the IEEE remainder of a / b, quotient rounded to nearest (see `_remainder`)."""
    return _remainder(a, b, nearest=True)


def scale(a: int, b: int, cw: int) -> tuple[int, int]:
    """FSCALE: a * 2**trunc(b), rounded under RC only where it leaves the range (PC does not
    apply: the host does not round to it, see the oracle notes)."""
    x, y = _decode(a), _decode(b)
    special = _special(a, x, b, y)
    if special:
        return special
    flags = _denormal(x, y)
    if y.kind is _Kind.INF:
        if y.sign == 0:  # times +inf: zero is invalid, anything else grows to infinity
            return (INDEFINITE, IE) if x.kind is _Kind.ZERO else (_inf(x.sign), flags)
        return (INDEFINITE, IE) if x.kind is _Kind.INF else (x.sign << 79, flags)
    if x.kind is not _Kind.FINITE:
        return a, flags
    n = 0
    if y.kind is _Kind.FINITE:
        # |n| beyond 2**17 over- or underflows any finite a, so the count can be capped
        n = y.sig << y.exp if y.exp >= 0 else y.sig >> -y.exp
        n = min(n, 1 << 17) * (-1 if y.sign else 1)
    r = _round(x.sign, x.sig, x.exp + n, _EXT, _rc(cw))
    return _pack80(r), flags | r.flags


def extract(a: int) -> tuple[int, int, int]:
    """FXTRACT: (exponent, significand, flags). The exponent replaces ST(0), and the
    significand (the same sign, exponent 0, normalised) is pushed above it.

    Zero gives -inf and the zero with ZE; infinity gives +inf and the infinity; a NaN is
    returned twice, quieted.
    """
    x = _decode(a)
    if x.kind is _Kind.INVALID:
        return INDEFINITE, INDEFINITE, IE
    if x.kind in _NANS:
        return _quiet(a), _quiet(a), IE if x.kind is _Kind.SNAN else 0
    if x.kind is _Kind.ZERO:
        return _inf(1), a, ZE
    if x.kind is _Kind.INF:
        return _inf(0), a, 0
    top = _top_exponent(x)
    significand = _exact80(x.sign, x.sig, x.exp - top)
    return from_int(top)[0], significand, _denormal(x)


# --- packed BCD ----------------------------------------------------------------------------

BCD_INDEFINITE = 0xFFFF_C000_0000_0000_0000
_BCD_DIGITS = 18


def from_bcd(bits: int) -> tuple[int, int]:
    """FBLD: 18 packed decimal digits and a sign bit (79), exactly; bits 78:72 are ignored.

    A nibble above 9 is not a digit (Intel leaves the result undefined); the host weighs it
    as it is (0xFF is 15 * 10 + 15), and so does pentsim. Even then the value stays below
    2**63, so it is exact.
    """
    value = sum((bits >> 4 * k & 0xF) * 10**k for k in range(_BCD_DIGITS))
    return _exact80(bits >> 79 & 1, value, 0), 0


def to_bcd(a: int, cw: int) -> tuple[int, int]:
    """FBSTP: round to an integer under RC and store it as 18 BCD digits and the sign.

    A NaN, an infinity, an unsupported encoding or a magnitude of 10**18 or more after
    rounding stores the BCD indefinite with IE. The sign of a zero (also of one rounded to
    zero) is kept. As FIST, FBSTP raises no DE.
    """
    x = _decode(a)
    if x.kind is _Kind.ZERO:
        return x.sign << 79, 0
    if x.kind is not _Kind.FINITE:
        return BCD_INDEFINITE, IE
    if x.exp >= 0:
        value, inexact, up = x.sig << x.exp, False, False
    else:
        value, inexact, up = _chop(x.sign, x.sig, -x.exp, _rc(cw))
    if value >= 10**_BCD_DIGITS:
        return BCD_INDEFINITE, IE
    digits = sum(int(c) << 4 * k for k, c in enumerate(reversed(str(value))))
    return x.sign << 79 | digits, (PE if inexact else 0) | (C1 if up else 0)


# --- transcendental functions ----------------------------------------------------------------
# FSIN, FCOS, FSINCOS, FPTAN, FPATAN, F2XM1, FYL2X and FYL2XP1 are the exact mathematical
# values rounded once to 64 bits under RC (the CPU applies RC to them, and not PC), with the
# flags that rounding reports: see the module docstring for why, and how far the host's
# microcode is from that.

_TRIG_LIMIT = 63  # FSIN, FCOS, FSINCOS and FPTAN take |x| < 2**63; beyond it they set C2
_MAX_BITS = 1 << 18  # far beyond what any operand needs (about 2 * 16445 bits for a denormal)


def _correctly_rounded(sign: int, approx: Callable[[int], Signed], cw: int) -> _Rounded:
    """The value (-1)**sign * approx rounded once under RC (Ziv's strategy).

    `approx(bits)` returns (sign, Approx) with at least `bits` bits; when both ends of its
    error interval round to the same result, with the same flags, so does the true value
    inside it. Until then the precision doubles.
    """
    bits, rc = 96, _rc(cw)
    while bits <= _MAX_BITS:
        inner_sign, a = approx(bits)
        if a.m > a.err:
            sign_ = sign ^ inner_sign
            low = _round(sign_, a.m - a.err, a.e, _EXT, rc)
            if low == _round(sign_, a.m + a.err, a.e, _EXT, rc):
                return low
        bits *= 2
    raise ArithmeticError("no correctly rounded result within the precision limit")


def _finish_exact(sign: int, sig: int, exp: int, cw: int, flags: int) -> tuple[int, int]:
    """Round an exact value that is not zero under RC only (the transcendentals ignore PC)."""
    r = _round(sign, sig, exp, _EXT, _rc(cw))
    return _pack80(r), flags | r.flags


def _unary_special(a: int, x: _Operand) -> tuple[int, int] | None:
    """What every transcendental does with an invalid encoding, a NaN or an infinity."""
    if x.kind is _Kind.INF:
        return INDEFINITE, IE
    return _special(a, x, a, x)


# Below 2**-40, sin x and atan x lie within x**2/3 < 2**-80 (relative) below x, tan x as
# close above it, cos x below 1. x and 1 are representable and the nearest other rounding
# boundaries (neighbours, midpoints) are 2**-65 away or more, so each of these rounds as a
# value just beside x (or 1) does: no need to resolve 2 * 16445 bits for a denormal x.
_TINY = -40


def _beside(sign: int, sig: int, exp: int, toward: int, cw: int) -> _Rounded:
    """The rounding of a value just above (toward = 1) or below (-1) sig * 2**exp."""
    return _round(sign, (sig << 80) + toward, exp - 80, _EXT, _rc(cw))


def _sine_cosine(x: _Operand, which: int, cw: int) -> _Rounded:
    """sin x (which = 0) or cos x (1), correctly rounded, for 0 < |x| < 2**63."""
    if _top_exponent(x) < _TINY:
        return _beside(x.sign, x.sig, x.exp, -1, cw) if which == 0 else _beside(0, 1, 0, -1, cw)
    return _correctly_rounded(x.sign if which == 0 else 0,
                              lambda bits: elementary.sin_cos(x.sig, x.exp, bits)[which], cw)


def _trig(a: int, cw: int, which: int) -> tuple[int, int]:
    x = _decode(a)
    special = _unary_special(a, x)
    if special:
        return special
    if x.kind is _Kind.ZERO:
        return (ONE, 0) if which else (a, 0)
    if _top_exponent(x) >= _TRIG_LIMIT:
        return a, C2
    r = _sine_cosine(x, which, cw)
    return _pack80(r), _denormal(x) | r.flags


def sin(a: int, cw: int) -> tuple[int, int]:
    """FSIN: sin a, correctly rounded; C2 and a unchanged for |a| >= 2**63."""
    return _trig(a, cw, 0)


def cos(a: int, cw: int) -> tuple[int, int]:
    """FCOS: cos a, correctly rounded; C2 and a unchanged for |a| >= 2**63."""
    return _trig(a, cw, 1)


def _pushing_trig(a: int) -> tuple[int, int | None, int] | _Operand:
    """What FSINCOS and FPTAN give without computing anything, or the decoded operand: a
    NaN or invalid result twice, (0, 1.0) for a zero (sin 0 and tan 0 keep its sign), and
    (a, None, C2) out of range (nothing pushed)."""
    x = _decode(a)
    special = _unary_special(a, x)
    if special:
        return special[0], special[0], special[1]
    if x.kind is _Kind.ZERO:
        return a, ONE, 0
    if _top_exponent(x) >= _TRIG_LIMIT:
        return a, None, C2
    return x


def sincos(a: int, cw: int) -> tuple[int, int | None, int]:
    """FSINCOS: (sin, cos, flags): sin replaces ST(0) and cos is pushed, or (a, None, C2)
    for |a| >= 2**63. C1 is the one of the sine's rounding, as on the host."""
    x = _pushing_trig(a)
    if not isinstance(x, _Operand):
        return x
    s, c = _sine_cosine(x, 0, cw), _sine_cosine(x, 1, cw)
    flags = _denormal(x) | s.flags | (c.flags & ~C1)
    return _pack80(s), _pack80(c), flags


def ptan(a: int, cw: int) -> tuple[int, int | None, int]:
    """FPTAN: (tan a, 1.0, flags): tan replaces ST(0) and 1.0 is pushed, or (a, None, C2)
    for |a| >= 2**63. A NaN or an invalid operand gives the NaN twice."""
    x = _pushing_trig(a)
    if not isinstance(x, _Operand):
        return x
    if _top_exponent(x) < _TINY:
        r = _beside(x.sign, x.sig, x.exp, 1, cw)
    else:
        r = _correctly_rounded(x.sign, lambda bits: elementary.tan(x.sig, x.exp, bits), cw)
    return _pack80(r), ONE, _denormal(x) | r.flags


def f2xm1(a: int, cw: int) -> tuple[int, int]:
    """F2XM1: 2**a - 1, correctly rounded, for -1 <= a <= 1.

    Outside that range Intel leaves the result undefined; pentsim leaves the operand as it
    is and raises PE, as the host does. 2**-inf - 1 is -1, and 2**+inf - 1 is +inf.
    """
    x = _decode(a)
    if x.kind is _Kind.INF:
        return (_inf(0) if x.sign == 0 else ONE | SIGN_BIT), 0
    special = _special(a, x, a, x)
    if special:
        return special
    if x.kind is _Kind.ZERO:
        return a, 0
    flags = _denormal(x)
    top = _top_exponent(x)
    if top > 0 or (top == 0 and x.sig & (x.sig - 1)):  # |a| > 1
        return a, flags | PE
    if top == 0:  # exactly +1 or -1: 1 and -0.5
        return (ONE, flags) if x.sign == 0 else (HALF | SIGN_BIT, flags)
    r = _correctly_rounded(x.sign, lambda bits: (0, elementary.exp2m1(
        x.sig, x.exp, bool(x.sign), bits)), cw)
    return _pack80(r), flags | r.flags


def patan(x: int, y: int, cw: int) -> tuple[int, int]:
    """FPATAN: the angle of the point (x, y) = (ST(0), ST(1)), atan2(y, x) in -pi..pi,
    which replaces ST(1) before the pop. Zeros and infinities follow IEEE atan2 (the
    angles pi/4, pi/2, 3pi/4 and pi are rounded like any other result)."""
    py, px = _decode(y), _decode(x)
    special = _special(y, py, x, px)
    if special:
        return special
    flags = _denormal(px, py)
    if py.kind is _Kind.ZERO and px.kind is not _Kind.INF:
        if px.sign == 0:
            return y, flags
        return _angle(py.sign, 4, cw, flags)
    if _Kind.INF in (px.kind, py.kind) or px.kind is _Kind.ZERO:
        quarters = _special_angle(py, px)
        if quarters == 0:
            return py.sign << 79, flags
        return _angle(py.sign, quarters, cw, flags)
    x_power_of_two = px.sig & (px.sig - 1) == 0
    if not px.sign and x_power_of_two and _top_exponent(py) - _top_exponent(px) < _TINY:
        # y / x is y itself, scaled: atan(y / x) lies just below it (see _TINY)
        r = _beside(py.sign, py.sig, py.exp - (px.exp + px.sig.bit_length() - 1), -1, cw)
    else:
        r = _correctly_rounded(py.sign, lambda bits: (0, elementary.atan2(
            py.sig, py.exp, bool(px.sign), px.sig, px.exp, bits)), cw)
    return _pack80(r), flags | r.flags


def _special_angle(py: _Operand, px: _Operand) -> int:
    """|atan2(y, x)| in quarters of pi for an infinite operand or a zero x (y not zero)."""
    if py.kind is _Kind.INF:
        if px.kind is _Kind.INF:
            return 3 if px.sign else 1
        return 2
    if px.kind is _Kind.ZERO:
        return 2
    return 4 if px.sign else 0  # x infinite, y finite


def _angle(sign: int, quarters: int, cw: int, flags: int) -> tuple[int, int]:
    """(-1)**sign * quarters * pi/4, correctly rounded (pi within 4 units)."""
    def approx(bits: int) -> Signed:
        return 0, Approx(elementary.pi_fixed(bits + 8) * quarters, -(bits + 10), 4 * quarters)
    r = _correctly_rounded(sign, approx, cw)
    return _pack80(r), flags | r.flags


def yl2x(x: int, y: int, cw: int) -> tuple[int, int]:
    """FYL2X: y * log2(x) for x = ST(0), y = ST(1); it replaces ST(1) before the pop.

    x below zero (not -0) is invalid; log2(+-0) is -inf, log2(+inf) +inf and log2(1) +0,
    and the product follows `_times_log`. A power of two gives an exact product, rounded
    once.
    """
    px, py = _decode(x), _decode(y)
    special = _special(x, px, y, py)
    if special:
        return special
    if px.kind is _Kind.ZERO:
        return _times_log(py, _Log("inf", 1), cw, 0)
    if px.sign:
        return INDEFINITE, IE
    if px.kind is _Kind.INF:
        return _times_log(py, _Log("inf"), cw, _denormal(py))
    return _times_log(py, _log2_of(px.sig, px.exp), cw, _denormal(px, py))


def yl2xp1(x: int, y: int, cw: int) -> tuple[int, int]:
    """FYL2XP1: y * log2(x + 1) for x = ST(0), y = ST(1); it replaces ST(1) before the pop.

    Intel documents it for |x| < 1 - sqrt(2)/2 only; pentsim computes it for every x > -1,
    as the host does. x = -1 is log2(0) = -inf, as in FYL2X, x < -1 is invalid, and
    log2(1 +- 0) is +-0.
    """
    px, py = _decode(x), _decode(y)
    special = _special(x, px, y, py)
    if special:
        return special
    flags = _denormal(px, py)
    if px.kind is _Kind.ZERO:
        return _times_log(py, _Log("zero", px.sign), cw, flags)
    if px.kind is _Kind.INF:
        return (INDEFINITE, IE) if px.sign else _times_log(py, _Log("inf"), cw, flags)
    # 1 + x exactly, as m * 2**ulp
    ulp = min(px.exp, 0)
    m = (1 << -ulp) + (-1 if px.sign else 1) * (px.sig << (px.exp - ulp))
    if m < 0:
        return INDEFINITE, IE
    if m == 0:
        return _times_log(py, _Log("inf", 1), cw, 0)
    return _times_log(py, _log2_of(m, ulp), cw, flags)


class _Log(NamedTuple):
    """log2 of FYL2X's or FYL2XP1's operand: an infinity or a zero (with its sign), an exact
    integer, or a value to approximate (`approx(bits)` gives (sign, Approx))."""

    kind: str  # "inf", "zero", "exact", "approx"
    sign: int = 0
    exact: int = 0
    approx: Callable[[int], Signed] | None = None


def _log2_of(m: int, e: int) -> _Log:
    """log2(m * 2**e) for m * 2**e > 0: exact when that is a power of two."""
    top = e + m.bit_length() - 1
    if m & (m - 1) == 0:
        return _Log("zero") if top == 0 else _Log("exact", int(top < 0), abs(top))
    # below 1 the logarithm is negative: the sign a zero or infinite y needs up front
    return _Log("approx", int(top < 0), approx=lambda bits: elementary.log2(m, e, bits))


def _times_log(y: _Operand, log: _Log, cw: int, flags: int) -> tuple[int, int]:
    """y * L with the rules of a product: 0 * inf is invalid, and -inf (log2 of zero) times
    a finite y that is not zero raises ZE, as a division by zero would."""
    if log.kind == "inf":
        if y.kind is _Kind.ZERO:
            return INDEFINITE, IE
        if log.sign and y.kind is _Kind.FINITE:
            return _inf(y.sign ^ 1), ZE
        return _inf(y.sign ^ log.sign), flags
    if y.kind is _Kind.INF:
        return (INDEFINITE, IE) if log.kind == "zero" else (_inf(y.sign ^ log.sign), flags)
    if y.kind is _Kind.ZERO or log.kind == "zero":
        return (y.sign ^ log.sign) << 79, flags
    if log.kind == "exact":
        return _finish_exact(y.sign ^ log.sign, y.sig * log.exact, y.exp, cw, flags)
    approx = log.approx

    def product(bits: int) -> Signed:
        sign, a = approx(bits)
        return sign, Approx(a.m * y.sig, a.e + y.exp, a.err * y.sig)
    r = _correctly_rounded(y.sign, product, cw)
    return _pack80(r), flags | r.flags


# --- conveniences --------------------------------------------------------------------------


def to_float(a: int) -> float:
    """The value as a Python float, rounded to nearest (for display and tests)."""
    bits, _ = to_f64(a, 0x037F)
    return struct.unpack("<d", bits.to_bytes(8, "little"))[0]


def exact(a: int) -> tuple[int, int, int] | None:
    """(sign, sig, exp) with the value (-1)**sign * sig * 2**exp of a zero or a finite
    encoding (denormals too); None for infinities, NaNs and invalid encodings."""
    x = _decode(a)
    return (x.sign, x.sig, x.exp) if x.kind in (_Kind.ZERO, _Kind.FINITE) else None


def from_float(x: float) -> int:
    """The extended value equal to the float x (exact; a signalling NaN comes back quiet)."""
    return from_f64(int.from_bytes(struct.pack("<d", x), "little"))[0]
