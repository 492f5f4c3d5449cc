"""x87 instructions run on the host CPU and by `pentsim.isa.f80`, compared case by case.

Why: the host's x87 unit follows the same architectural rules as the Pentium's, so running
one instruction natively per input gives expected results and status flags that owe nothing
to our own arithmetic. The CI test (test_x87_oracle.py) and the long sweep
(tools/sweep_x87.py) must run the same comparison, so the snippets, the input generators and
the table of ops (`CASES`) live here and both import them.

Each op is a `Snippet` (load the operands, the instruction under test, store the result);
`run` lays the inputs out as records and makes one native call for the whole batch (see
`jit.HostFunction`).

Record layout (`STRIDE` bytes per case):

    +0   A   first operand (10-byte extended, or 2/4/8/10 bytes for integer, m32/m64 and
             BCD loads)
    +16  B   second operand (extended, or 2/4 bytes for FICOM's integer)
    +32  CW  control word loaded with FLDCW before the snippet
    +34  SW  status word stored with FNSTSW right after the instruction under test
    +48  R   result (10, 8, 4 or 2 bytes)
    +64  R2  a second result (FXTRACT, FPTAN, FSINCOS: what lies below the new top)

Every record starts with FNCLEX and FLDCW, so the status word shows only what the
instruction under test raised, and ends with FNINIT, so the stack is empty again and the
process gets its default control word back after the last record. The exception masks are
always forced on (CW |= 0x3F): an unmasked exception would kill this process with SIGFPE.
"""

from __future__ import annotations

import functools
import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from pentsim.isa import f80
from tests.oracle.jit import HostFunction

A, B, CW, SW, R, R2 = 0, 16, 32, 34, 48, 64
STRIDE = 80
EXCEPTION_MASKS = 0x3F

_LOAD_A = "fld tbyte ptr [rdi]"
_LOAD_BA = "fld tbyte ptr [rdi+16]; fld tbyte ptr [rdi]"  # ST(0) = A, ST(1) = B
_STORE_R = "fstp tbyte ptr [rdi+48]"
_STORE_R2 = "fstp tbyte ptr [rdi+64]"
_POP = "fstp st(0)"


@dataclass(frozen=True)
class Snippet:
    """One instruction under test, with the loads before it and the stores after it.

    The status word is stored between `op` and `stores`, so stores that touch C1 (every
    FSTP does) cannot hide what `op` did.
    """

    loads: str
    op: str
    stores: str
    a_bytes: int  # size of operand A in the record (0: no operand)
    b_bytes: int  # size of operand B (0, 2, 4 or 10)
    r_bytes: int  # size of the result (0: the op leaves only flags)
    r2_bytes: int = 0  # size of the second result at R2 (0 or 10)


def _binary(op: str) -> Snippet:
    return Snippet(_LOAD_BA, f"{op} st(0), st(1)", f"{_STORE_R}; {_POP}", 10, 10, 10)


def _unary(op: str) -> Snippet:
    return Snippet(_LOAD_A, op, _STORE_R, 10, 0, 10)


def _load(size: str, nbytes: int) -> Snippet:
    return Snippet("", f"{size} ptr [rdi]", _STORE_R, nbytes, 0, 10)


def _store(op: str, size: str, nbytes: int, pops: bool) -> Snippet:
    return Snippet(_LOAD_A, f"{op} {size} ptr [rdi+48]", "" if pops else _POP, 10, 0, nbytes)


def _into_st0(op: str) -> Snippet:
    """An op on ST(0) and ST(1) that leaves its result in ST(0) (FPREM, FSCALE)."""
    return Snippet(_LOAD_BA, op, f"{_STORE_R}; {_POP}", 10, 10, 10)


def _popping(op: str) -> Snippet:
    """An op on ST(0) and ST(1) that replaces ST(1) and pops (FPATAN, FYL2X, FYL2XP1)."""
    return Snippet(_LOAD_BA, op, _STORE_R, 10, 10, 10)


def _pushing(op: str) -> Snippet:
    """An op that replaces ST(0) and pushes a second value (FXTRACT, FPTAN, FSINCOS): the
    new ST(0) goes to R, the one below it to R2. When the op pushes nothing (FPTAN out of
    range), R2 receives the indefinite of an empty register, after SW has been stored."""
    return Snippet(_LOAD_A, op, f"{_STORE_R}; {_STORE_R2}", 10, 0, 10, 10)


def _int_source(op: str, size: str, nbytes: int, r_bytes: int) -> Snippet:
    """ST(0) op= the integer at B (FIDIV, FICOM …): the result, if any, stored from ST(0)."""
    stores = _STORE_R if r_bytes else ("" if op.startswith("ficomp") else _POP)
    return Snippet(_LOAD_A, f"{op} {size} ptr [rdi+16]", stores, 10, nbytes, r_bytes)


SNIPPETS: dict[str, Snippet] = {
    "fld_m32": _load("fld dword", 4),
    "fld_m64": _load("fld qword", 8),
    "fld_m80": _load("fld tbyte", 10),
    "fild_m16": _load("fild word", 2),
    "fild_m32": _load("fild dword", 4),
    "fild_m64": _load("fild qword", 8),
    "fst_m32": _store("fst", "dword", 4, pops=False),
    "fstp_m32": _store("fstp", "dword", 4, pops=True),
    "fst_m64": _store("fst", "qword", 8, pops=False),
    "fstp_m64": _store("fstp", "qword", 8, pops=True),
    "fist_m16": _store("fist", "word", 2, pops=False),
    "fist_m32": _store("fist", "dword", 4, pops=False),
    "fistp_m16": _store("fistp", "word", 2, pops=True),
    "fistp_m32": _store("fistp", "dword", 4, pops=True),
    "fistp_m64": _store("fistp", "qword", 8, pops=True),
    "fadd": _binary("fadd"),
    "fsub": _binary("fsub"),
    "fsubr": _binary("fsubr"),
    "fmul": _binary("fmul"),
    "fdiv": _binary("fdiv"),
    "fdivr": _binary("fdivr"),
    "fsqrt": _unary("fsqrt"),
    "frndint": _unary("frndint"),
    "fchs": _unary("fchs"),
    "fabs": _unary("fabs"),
    "fcom": Snippet(_LOAD_BA, "fcom st(1)", f"{_POP}; {_POP}", 10, 10, 0),
    "fucom": Snippet(_LOAD_BA, "fucom st(1)", f"{_POP}; {_POP}", 10, 10, 0),
    "ftst": Snippet(_LOAD_A, "ftst", _POP, 10, 0, 0),
    "fldpi": Snippet("", "fldpi", _STORE_R, 0, 0, 10),
    **{op: Snippet("", op, _STORE_R, 0, 0, 10) for op in ("fldl2t", "fldl2e", "fldlg2", "fldln2")},
    "fbld": _load("fbld tbyte", 10),
    "fbstp": _store("fbstp", "tbyte", 10, pops=True),
    "fprem": _into_st0("fprem"),
    "fprem1": _into_st0("fprem1"),
    "fscale": _into_st0("fscale"),
    "fxtract": _pushing("fxtract"),
    "fxam": Snippet(_LOAD_A, "fxam", _POP, 10, 0, 0),
    "fucomp": Snippet(_LOAD_BA, "fucomp st(1)", _POP, 10, 10, 0),
    "fucompp": Snippet(_LOAD_BA, "fucompp", "", 10, 10, 0),
    **{f"{op}_m{bits}": _int_source(op, size, bits // 8, 0 if "com" in op else 10)
       for op in ("fisubr", "fidiv", "fidivr", "ficom", "ficomp")
       for size, bits in (("word", 16), ("dword", 32))},
}

# The transcendentals, which the host's microcode computes to its own last bits (see
# f80's docstring): not part of `SNIPPETS`, whose every op must match bit for bit, but
# run the same way by `run` for the special-value tests and the measurement.
TRANSCENDENTAL_SNIPPETS: dict[str, Snippet] = {
    "fsin": _unary("fsin"),
    "fcos": _unary("fcos"),
    "f2xm1": _unary("f2xm1"),
    "fptan": _pushing("fptan"),
    "fsincos": _pushing("fsincos"),
    "fpatan": _popping("fpatan"),
    "fyl2x": _popping("fyl2x"),
    "fyl2xp1": _popping("fyl2xp1"),
}
ALL_SNIPPETS = SNIPPETS | TRANSCENDENTAL_SNIPPETS


@functools.cache
def host_function(name: str) -> HostFunction:
    """The native loop for one snippet, assembled on first use and kept for the process."""
    snippet = ALL_SNIPPETS[name]
    prologue = "; ".join(s for s in ("fnclex", f"fldcw word ptr [rdi+{CW}]", snippet.loads) if s)
    epilogue = "; ".join(
        s for s in ("fnstsw ax", f"mov word ptr [rdi+{SW}], ax", snippet.stores, "fninit") if s
    )
    return HostFunction(prologue, snippet.op, epilogue, STRIDE)


def _column(values: Sequence[int], nbytes: int) -> np.ndarray:
    """Little-endian bytes of each value (two's complement), as an (n, nbytes) array."""
    mask = (1 << (8 * nbytes)) - 1
    raw = b"".join((v & mask).to_bytes(nbytes, "little") for v in values)
    return np.frombuffer(raw, dtype=np.uint8).reshape(len(values), nbytes)


def _read(records: np.ndarray, offset: int, nbytes: int) -> list[int]:
    """The little-endian unsigned value at `offset` in each record."""
    raw = records[:, offset : offset + nbytes].tobytes()
    return [int.from_bytes(raw[i : i + nbytes], "little") for i in range(0, len(raw), nbytes)]


def run(
    name: str,
    cws: Sequence[int],
    a: Sequence[int] = (),
    b: Sequence[int] = (),
) -> tuple[list[int], list[int]]:
    """Run snippet `name` once per control word in `cws` and return (results, status words).

    `a` and `b` hold one operand per case where the snippet takes them: extended values as
    80-bit ints, integers as Python ints (stored in two's complement), m32/m64 as bit
    patterns. Results come back as unsigned bit patterns of the snippet's result size (0 for
    compares, which only leave flags); with a second result, as R | R2 << 80.
    """
    snippet = ALL_SNIPPETS[name]
    n = len(cws)
    records = np.zeros((n, STRIDE), dtype=np.uint8)
    records[:, CW : CW + 2] = _column([cw | EXCEPTION_MASKS for cw in cws], 2)
    for offset, nbytes, values in ((A, snippet.a_bytes, a), (B, snippet.b_bytes, b)):
        if nbytes:
            if len(values) != n:
                raise ValueError(f"{name}: need {n} operands at +{offset}, got {len(values)}")
            records[:, offset : offset + nbytes] = _column(values, nbytes)
    records = host_function(name)(records)
    results = _read(records, R, snippet.r_bytes) if snippet.r_bytes else [0] * n
    if snippet.r2_bytes:
        results = [r | r2 << 80 for r, r2 in zip(results, _read(records, R2, snippet.r2_bytes))]
    return results, _read(records, SW, 2)


# --- inputs ----------------------------------------------------------------------------------
# Generators of operand mixes for the ops above. They know the encodings but nothing of the
# arithmetic: random values of every class, plus the places where rounding, tininess,
# overflow and integer ranges have edges. Each takes a `random.Random` (fast per scalar, and
# seeded by the caller) and a count.

_SIG = (1 << 64) - 1
_TOP = 1 << 63
_QUIET = 1 << 62
_BIAS = 16383


def _ext(sign: int, biased: int, sig: int) -> int:
    return sign << 79 | biased << 64 | sig


def _edge_sig(rng: random.Random) -> int:
    """A normal significand just below 2.0 or just above 1.0, where carries and ties live."""
    small = rng.getrandbits(rng.randrange(64))
    return _SIG - small if rng.getrandbits(1) else _TOP | small


def _short_sig(rng: random.Random) -> int:
    """A normal significand with only its top 8, 24, 53 … bits random (ties, exact cases)."""
    width = rng.choice((8, 24, 25, 53, 54, 63))
    return (_TOP | rng.getrandbits(63)) >> (64 - width) << (64 - width)


def _sig(rng: random.Random) -> int:
    kind = rng.randrange(3)
    if kind == 0:
        return _TOP | rng.getrandbits(63)
    return _edge_sig(rng) if kind == 1 else _short_sig(rng)


def _denormal_sig(rng: random.Random) -> int:
    return rng.getrandbits(63) >> rng.randrange(63) or 1


def _special(rng: random.Random) -> int:
    """Zeros, infinities, NaNs and the encodings the 387 rejects or treats specially."""
    sign = rng.getrandbits(1)
    payload = rng.getrandbits(62) or 1
    choice = rng.randrange(9)
    if choice == 0:
        return _ext(sign, 0, 0)
    if choice == 1:
        return _ext(sign, 0x7FFF, _TOP)  # infinity
    if choice == 2:
        return _ext(sign, 0x7FFF, _TOP | _QUIET | payload)
    if choice == 3:
        return _ext(sign, 0x7FFF, _TOP | payload)  # signalling
    if choice == 4:
        return _ext(1, 0x7FFF, _TOP | _QUIET)  # the indefinite
    if choice == 5:
        return _ext(sign, rng.randrange(1, 0x7FFF), rng.getrandbits(63))  # unnormal
    if choice == 6:
        return _ext(sign, 0x7FFF, 0)  # pseudo-infinity
    if choice == 7:
        return _ext(sign, 0x7FFF, payload)  # pseudo-NaN
    return _ext(sign, 0, _TOP | rng.getrandbits(63))  # pseudo-denormal


def halves(rng: random.Random, n: int) -> list[int]:
    """k/2 for k in 1..80, either sign: the ties (2.5, 3.5, -2.5 …) and the integers."""
    out = []
    for _ in range(n):
        k = rng.randrange(1, 81)
        width = k.bit_length()
        out.append(_ext(rng.getrandbits(1), _BIAS + width - 2, k << (64 - width)))
    return out


# Unbiased exponents where a result meets an edge of its format: the smallest normal, the
# first denormal binades, where rounding can reach the largest finite value, and overflow.
EXT_EDGES = (-16383, -16382, -16384, -16400, -16405, -16436, -16445, -16446, 16383, 16384)
F32_EDGES = (-127, -126, -128, -140, -149, -150, -151, 127, 128)
F64_EDGES = (-1023, -1022, -1024, -1050, -1074, -1075, -1076, 1023, 1024)
INT_EDGES = (-1, 0, 14, 15, 30, 31, 62, 63, 64)  # around 0.5, 1 and the int16/32/64 limits


def edge_value(rng: random.Random, exponents: tuple[int, ...]) -> int:
    """A value whose unbiased exponent is one of `exponents`, with a significand likely to
    round across a power of two (the tininess, overflow and integer-range edges)."""
    exp = rng.choice(exponents) + rng.choice((-1, 0, 0, 0, 1))
    sig = _edge_sig(rng) if rng.getrandbits(1) else _sig(rng)
    sign = rng.getrandbits(1)
    if exp >= 1 - _BIAS:
        return _ext(sign, min(exp + _BIAS, 0x7FFE), sig)
    return _ext(sign, 0, sig >> min(1 - _BIAS - exp, 64) or 1)  # denormal: the top bits of sig


def ext_value(rng: random.Random, near: int | None = None) -> int:
    """One 80-bit operand from the whole mix; `near` asks for a biased exponent close to it."""
    sign = rng.getrandbits(1)
    kind = rng.randrange(12)
    if near is not None and kind < 8:
        return _ext(sign, min(max(near + rng.randrange(-3, 4), 1), 0x7FFE), _sig(rng))
    if kind < 3:
        return _ext(sign, rng.randrange(1, 0x7FFF), _sig(rng))
    if kind == 3:  # near 1
        return _ext(sign, _BIAS + rng.randrange(-3, 4), _sig(rng))
    if kind == 4:
        return halves(rng, 1)[0]
    if kind == 5:  # huge or tiny normals
        biased = rng.randrange(1, 80) if rng.getrandbits(1) else rng.randrange(0x7FFE - 80, 0x7FFF)
        return _ext(sign, biased, _sig(rng))
    if kind == 6:
        return _ext(sign, 0, _denormal_sig(rng))
    if kind == 7:
        return edge_value(rng, F32_EDGES + F64_EDGES)
    if kind == 8:
        return edge_value(rng, INT_EDGES)
    if kind == 9:
        return _special(rng)
    return _ext(sign, _BIAS + rng.randrange(-70, 70), _sig(rng))


def ext_values(rng: random.Random, n: int, edges: tuple[int, ...] = ()) -> list[int]:
    """n operands from the whole mix; with `edges`, every other one is an `edge_value`."""
    return [edge_value(rng, edges) if edges and i % 2 else ext_value(rng) for i in range(n)]


def ext_pairs(rng: random.Random, n: int) -> tuple[list[int], list[int]]:
    """Operand pairs for the two-operand ops: independent, related and boundary-seeking."""
    pairs = [_pair(rng) for _ in range(n)]
    return [a for a, _ in pairs], [b for _, b in pairs]


def _pair(rng: random.Random) -> tuple[int, int]:
    kind = rng.randrange(12)
    if kind < 3:
        return ext_value(rng), ext_value(rng)
    if kind == 3:  # x - x, x + -x, and near-cancellation
        x = ext_value(rng)
        return x, x ^ rng.getrandbits(1) << 79 ^ rng.getrandbits(rng.randrange(8))
    if kind == 4:  # a sum at an edge: exponents within reach, one of them at the edge
        x = edge_value(rng, EXT_EDGES) if rng.getrandbits(1) else ext_value(rng)
        exp = x >> 64 & 0x7FFF
        return x, ext_value(rng, exp - rng.randrange(0, 70))
    if kind in (5, 6):  # a product or a quotient that lands next to an edge
        return _aimed(rng, rng.choice(EXT_EDGES) + rng.choice((-1, 0, 0, 1)), kind == 5)
    if kind == 7:  # sums around the smallest normal
        sign = rng.getrandbits(1)
        big = _ext(sign, 1, _TOP | rng.getrandbits(rng.randrange(64)))
        return big, _ext(sign ^ (rng.randrange(4) > 0), 0, _denormal_sig(rng))
    if kind == 8:
        return _exact_edge(rng)
    if kind == 9:  # two NaNs, often with the same significand
        nan = _special(rng) | 0x7FFF << 64 | _TOP
        twin = nan ^ rng.getrandbits(1) << 79 ^ rng.getrandbits(1) * _QUIET
        return nan, twin if rng.getrandbits(1) else _special(rng)
    if kind == 10:
        return ext_value(rng), _special(rng)
    return halves(rng, 1)[0], halves(rng, 1)[0]


def _aimed(rng: random.Random, target: int, product: bool) -> tuple[int, int]:
    """(a, b) whose product (or quotient) is within about 2**-63 of a value t whose leading
    bit has unbiased exponent `target`, with t's significand often just below or above a
    power of two, so that rounding decides on which side of the edge the result lands."""
    t_sig = _edge_sig(rng) if rng.randrange(4) else _sig(rng)
    b_sig = _sig(rng)
    if product:  # a = t / b
        a_sig = (t_sig << 64) // b_sig
        offset = a_sig.bit_length() - 65
    else:  # a = t * b
        a_sig = t_sig * b_sig
        offset = a_sig.bit_length() - 127
    a_sig >>= a_sig.bit_length() - 64
    return _operands(rng, a_sig, b_sig, target + offset, product)


def _exact_edge(rng: random.Random) -> tuple[int, int]:
    """(a, b) whose exact product or quotient lies a hair below the smallest normal or the
    overflow threshold: closer than half an ulp at every precision, so only rounding decides.

    (2**64 - 2v) * (2**63 + v) = 2**127 - 2v**2, and (s - j) / s = 1 - j/s for s near 2**64.
    """
    target = rng.choice((1 - _BIAS, _BIAS + 1))  # the power of two the result falls short of
    if rng.getrandbits(1):
        v = rng.getrandbits(rng.randrange(1, 31)) or 1
        return _operands(rng, (1 << 64) - 2 * v, _TOP + v, target - 1, True)
    b_sig = _SIG - rng.getrandbits(rng.randrange(1, 20))
    a_sig = b_sig - (rng.getrandbits(rng.randrange(1, 4)) or 1)
    return _operands(rng, a_sig, b_sig, target, False)


def _operands(
    rng: random.Random, a_sig: int, b_sig: int, total: int, product: bool
) -> tuple[int, int]:
    """Normal operands with random signs whose unbiased exponents add up to `total` (for a
    product) or differ by it (for a quotient), both inside the extended range."""
    lo, hi = 1 - _BIAS, _BIAS
    if product:
        a_exp = rng.randrange(max(lo, total - hi), min(hi, total - lo) + 1)
        b_exp = total - a_exp
    else:
        b_exp = rng.randrange(max(lo, lo - total), min(hi, hi - total) + 1)
        a_exp = total + b_exp
    a = _ext(rng.getrandbits(1), a_exp + _BIAS, a_sig)
    return a, _ext(rng.getrandbits(1), b_exp + _BIAS, b_sig)


def ints(rng: random.Random, n: int, bits: int) -> list[int]:
    """Signed integers of every width up to `bits`, with the extremes."""
    lo, hi = -(1 << (bits - 1)), (1 << (bits - 1)) - 1
    out = []
    for _ in range(n):
        if rng.randrange(8) == 0:
            out.append(rng.choice((lo, hi, 0, -1, 1, lo + 1)))
        else:
            value = rng.getrandbits(rng.randrange(1, bits))
            out.append(-value if rng.getrandbits(1) else value)
    return out


def ieee_bits(rng: random.Random, n: int, exp_bits: int, frac_bits: int) -> list[int]:
    """Single or double bit patterns: random, denormals, zeros, infinities, QNaNs, SNaNs."""
    all_ones = (1 << exp_bits) - 1
    out = []
    for _ in range(n):
        kind = rng.randrange(6)
        frac = rng.getrandbits(frac_bits)
        if kind == 0 or kind == 1:
            biased = rng.randrange(1, all_ones)
        elif kind == 2:
            biased = 0 if rng.getrandbits(1) else all_ones  # zeros and infinities
            frac = 0
        elif kind == 3:
            biased, frac = 0, frac >> rng.randrange(frac_bits)  # denormals
        else:
            biased, frac = all_ones, frac >> rng.randrange(frac_bits)  # NaNs of both kinds
        out.append(rng.getrandbits(1) << (exp_bits + frac_bits) | biased << frac_bits | frac)
    return out


def remainder_pairs(rng: random.Random, n: int) -> tuple[list[int], list[int]]:
    """(a, b) for FPREM and FPREM1: every exponent difference from below 0 to far beyond 64
    (the partial reductions), exact multiples and halfway cases of b (zero remainders, the
    quotient bits, FPREM1's ties), denormal divisors, and the general mix."""
    pairs = []
    for _ in range(n):
        kind = rng.randrange(8)
        b = ext_value(rng)
        if kind < 2:
            pairs.append(_pair(rng))
            continue
        b_exp = b >> 64 & 0x7FFF
        if kind == 2:  # a multiple of b, or a half-multiple: remainders 0 and b/2
            q = rng.getrandbits(rng.randrange(1, 12))
            value = f80.mul(f80.from_int(2 * q + rng.getrandbits(1))[0], b, 0x037F)[0]
            pairs.append((f80.mul(value, f80.HALF, 0x037F)[0], b))
            continue
        if kind == 3:  # a denormal or tiny divisor
            b = _ext(rng.getrandbits(1), rng.choice((0, 1, 2)), _denormal_sig(rng))
            b_exp = 1
        if kind in (3, 4):  # differences of a few hundred, around every multiple of 32
            near32 = 32 * rng.randrange(1, 12) + rng.randrange(-2, 3)
            d = rng.choice((rng.randrange(-3, 70), near32))
        else:
            d = rng.randrange(-5, 300)
        a_exp = min(max(b_exp + d, 1), 0x7FFE)
        pairs.append((_ext(rng.getrandbits(1), a_exp, _sig(rng)), b))
    return [a for a, _ in pairs], [b for _, b in pairs]


def scale_pairs(rng: random.Random, n: int) -> tuple[list[int], list[int]]:
    """(a, b) for FSCALE: b small integers and fractions (trunc toward zero), counts that
    reach the ends of the range from any a, huge and infinite counts, and the mix."""
    pairs = []
    for _ in range(n):
        kind = rng.randrange(6)
        a = ext_value(rng) if rng.randrange(3) else edge_value(rng, EXT_EDGES)
        if kind == 0:
            pairs.append(_pair(rng))
            continue
        if kind == 1:  # a fraction: trunc is 0 (or -0), and signs of zero
            count = _ext(rng.getrandbits(1), _BIAS - rng.randrange(1, 70), _sig(rng))
        elif kind == 2:  # a count that takes a to the edges of the range, or past them
            target = rng.choice(EXT_EDGES) + rng.randrange(-3, 4)
            k = target - ((a >> 64 & 0x7FFF) - _BIAS)
            count = f80.from_int(k)[0] if -(1 << 62) < k < 1 << 62 else 0
            if rng.getrandbits(1):  # plus a fraction, which trunc drops
                count = f80.add(count, _ext(int(k < 0), _BIAS - 1, _sig(rng)), 0x0F7F)[0]
        elif kind == 3:
            count = f80.from_int(rng.randrange(-80, 80))[0]
        elif kind == 4:  # huge counts, infinities
            count = _ext(rng.getrandbits(1), rng.choice((0x7FFF, _BIAS + rng.randrange(14, 80))),
                         _TOP | rng.getrandbits(63) * (rng.randrange(3) > 0))
        else:
            count = _special(rng)
        pairs.append((a, count))
    return [a for a, _ in pairs], [b for _, b in pairs]


def bcd_values(rng: random.Random, n: int) -> list[int]:
    """Packed BCD operands for FBLD: valid digits of every length, nibbles above 9 (which
    the host weighs as 10..15), and sign bytes with other bits than the sign."""
    out = []
    for _ in range(n):
        length = rng.randrange(0, 19)
        invalid = rng.randrange(4) == 0
        nibbles = [rng.randrange(16 if invalid else 10) for _ in range(length)]
        value = sum(d << 4 * k for k, d in enumerate(nibbles))
        sign_byte = rng.choice((0, 0x80, rng.getrandbits(8)))
        out.append(sign_byte << 72 | value)
    return out


def bcd_stores(rng: random.Random, n: int) -> list[int]:
    """Operands for FBSTP: the integer edges (ties, halves), values around 10**18 and the
    largest that still fit, and the general mix."""
    out = []
    for _ in range(n):
        kind = rng.randrange(4)
        if kind == 0:
            limit = 10**18 + rng.randrange(-3, 3)
            value = f80.from_int(limit)[0]
            nudge = _ext(0, _BIAS - 1, _TOP)  # +-0.5 … +-1.5 steps across the limit
            for _ in range(rng.randrange(3)):
                value = f80.add(value, nudge ^ (rng.getrandbits(1) << 79), 0x037F)[0]
            out.append(value | rng.getrandbits(1) << 79)
        elif kind == 1:
            out.append(halves(rng, 1)[0])
        elif kind == 2:
            out.append(edge_value(rng, (59, 60, 0, -1, 30)))
        else:
            out.append(ext_value(rng))
    return out


# --- the comparison ----------------------------------------------------------------------------
# The CI test and tools/sweep_x87.py must run the same comparison, so the table of ops (each
# snippet with the f80 call that should match it and its input mix) lives here.

CONTROL_WORDS = tuple(0x007F | rc << 10 | pc << 8 for rc in range(4) for pc in (0, 2, 3, 1))

# The FSW bits compared: for every op IE, DE, ZE, OE, UE, PE and C1 (C1 is "rounded up" after
# a rounded result and 0 otherwise); C0, C2 and C3 only for the compares, since Intel leaves
# them undefined after the others. TOP, ES, SF and B belong to the interpreter, not to f80.
ARITH_FLAGS = f80.IE | f80.DE | f80.ZE | f80.OE | f80.UE | f80.PE | f80.C1
COMPARE_FLAGS = ARITH_FLAGS | f80.C0 | f80.C2 | f80.C3

Operands = tuple[list[int], ...]
Model = Callable[..., tuple[int, int]]  # (*operands, cw) -> (result, FSW flags)


@dataclass(frozen=True)
class OracleCase:
    """One snippet of `SNIPPETS`, the f80 call that should match it, and its inputs."""

    op: str
    model: Model
    inputs: Callable[[random.Random, int], Operands]
    flags: int = ARITH_FLAGS


def _compare(quiet: bool) -> Model:
    def model(a: int, b: int, cw: int) -> tuple[int, int]:
        cc, flags = f80.compare(a, b, quiet)
        return 0, cc | flags

    return model


def _ftst(a: int, cw: int) -> tuple[int, int]:
    cc, flags = f80.test(a)
    return 0, cc | flags


def _values(edges: tuple[int, ...] = ()) -> Callable[[random.Random, int], Operands]:
    return lambda rng, n: (ext_values(rng, n, edges),)


def _ieee(exp_bits: int, frac_bits: int) -> Callable[[random.Random, int], Operands]:
    return lambda rng, n: (ieee_bits(rng, n, exp_bits, frac_bits),)


def _stores(size: int) -> list[OracleCase]:
    to_ieee, edges = (f80.to_f32, F32_EDGES) if size == 32 else (f80.to_f64, F64_EDGES)
    return [OracleCase(f"{op}_m{size}", to_ieee, _values(edges)) for op in ("fst", "fstp")]


def _fist(op: str, bits: int) -> OracleCase:
    return OracleCase(f"{op}_m{bits}", lambda a, cw: f80.to_int(a, cw, bits), _values(INT_EDGES))


def _fild(bits: int) -> OracleCase:
    return OracleCase(
        f"fild_m{bits}", lambda a, cw: f80.from_int(a), lambda rng, n: (ints(rng, n, bits),)
    )


def _int_operand(bits: int) -> Callable[[random.Random, int], Operands]:
    """An extended ST(0) and an integer of `bits` bits (FIDIV, FICOM …)."""
    return lambda rng, n: (ext_values(rng, n), ints(rng, n, bits))


def _int_arith(op: str, bits: int) -> OracleCase:
    fn, reverse = {"fisubr": (f80.sub, True), "fidiv": (f80.div, False),
                   "fidivr": (f80.div, True)}[op]

    def model(a: int, b: int, cw: int) -> tuple[int, int]:
        m = f80.from_int(b)[0]
        return fn(m, a, cw) if reverse else fn(a, m, cw)

    return OracleCase(f"{op}_m{bits}", model, _int_operand(bits))


def _int_compare(op: str, bits: int) -> OracleCase:
    def model(a: int, b: int, cw: int) -> tuple[int, int]:
        cc, flags = f80.compare(a, f80.from_int(b)[0])
        return 0, cc | flags

    return OracleCase(f"{op}_m{bits}", model, _int_operand(bits), COMPARE_FLAGS)


def _extract(a: int, cw: int) -> tuple[int, int]:
    exponent, significand, flags = f80.extract(a)
    return significand | exponent << 80, flags


def _examine(a: int, cw: int) -> tuple[int, int]:
    return 0, f80.examine(a)


def _constant(name: str) -> OracleCase:
    return OracleCase(f"fld{name}", lambda cw: f80.constant(name, cw), lambda rng, n: ())


CASES: tuple[OracleCase, ...] = (
    OracleCase("fld_m32", lambda a, cw: f80.from_f32(a), _ieee(8, 23)),
    OracleCase("fld_m64", lambda a, cw: f80.from_f64(a), _ieee(11, 52)),
    OracleCase("fld_m80", lambda a, cw: (a, 0), _values()),  # a copy: no flags, no quieting
    _fild(16),
    _fild(32),
    _fild(64),
    *_stores(32),
    *_stores(64),
    _fist("fist", 16),
    _fist("fist", 32),
    _fist("fistp", 16),
    _fist("fistp", 32),
    _fist("fistp", 64),
    OracleCase("fadd", f80.add, ext_pairs),
    OracleCase("fsub", f80.sub, ext_pairs),
    OracleCase("fsubr", lambda a, b, cw: f80.sub(b, a, cw), ext_pairs),
    OracleCase("fmul", f80.mul, ext_pairs),
    OracleCase("fdiv", f80.div, ext_pairs),
    OracleCase("fdivr", lambda a, b, cw: f80.div(b, a, cw), ext_pairs),
    OracleCase("fsqrt", f80.sqrt, _values()),
    OracleCase("frndint", f80.rndint, _values(INT_EDGES)),
    OracleCase("fchs", lambda a, cw: f80.chs(a), _values()),
    OracleCase("fabs", lambda a, cw: f80.abs_(a), _values()),
    OracleCase("fcom", _compare(quiet=False), ext_pairs, COMPARE_FLAGS),
    OracleCase("fucom", _compare(quiet=True), ext_pairs, COMPARE_FLAGS),
    OracleCase("ftst", _ftst, _values(), COMPARE_FLAGS),
    OracleCase("fldpi", f80.pi, lambda rng, n: ()),
    *(_constant(name) for name in ("l2t", "l2e", "lg2", "ln2")),
    OracleCase("fbld", lambda a, cw: f80.from_bcd(a), lambda rng, n: (bcd_values(rng, n),)),
    OracleCase("fbstp", f80.to_bcd, lambda rng, n: (bcd_stores(rng, n),)),
    OracleCase("fprem", lambda a, b, cw: f80.prem(a, b), remainder_pairs, COMPARE_FLAGS),
    OracleCase("fprem1", lambda a, b, cw: f80.prem1(a, b), remainder_pairs, COMPARE_FLAGS),
    OracleCase("fscale", f80.scale, scale_pairs),
    OracleCase("fxtract", _extract, _values(EXT_EDGES)),
    OracleCase("fxam", _examine, _values(), COMPARE_FLAGS),
    OracleCase("fucomp", _compare(quiet=True), ext_pairs, COMPARE_FLAGS),
    OracleCase("fucompp", _compare(quiet=True), ext_pairs, COMPARE_FLAGS),
    *(_int_arith(op, bits) for op in ("fisubr", "fidiv", "fidivr") for bits in (16, 32)),
    *(_int_compare(op, bits) for op in ("ficom", "ficomp") for bits in (16, 32)),
)


def mismatches(case: OracleCase, cw: int, n: int, seed: int) -> list[str]:
    """Run `n` inputs of `case` under `cw` on the host and through f80; describe each difference."""
    rng = random.Random(f"{seed}:{case.op}:{cw:#06x}")
    operands = case.inputs(rng, n)
    count = len(operands[0]) if operands else 1
    results, status = run(case.op, [cw] * count, *operands)
    found = []
    for i, (want, sw) in enumerate(zip(results, status, strict=True)):
        args = [column[i] for column in operands]
        got, flags = case.model(*args, cw)
        if got != want or (flags ^ sw) & case.flags:
            found.append(
                f"{case.op} cw={cw:#06x} operands={[hex(x) for x in args]}: "
                f"host {want:#x} flags {sw & case.flags:#06x}, "
                f"f80 {got:#x} flags {flags & case.flags:#06x}"
            )
    return found
