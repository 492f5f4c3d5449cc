"""EFLAGS of every lane at once: numpy forms of the `isa/alu.py` flags functions.

A batch keeps EFLAGS lazy as the scalar core does: a flag-setting instruction leaves
(flags function, a, b, result, size, cf) with a, b and result as arrays over the lanes, and
the bits become real only when an instruction reads them. Then `materialise` needs the
flags function on arrays. The scalar functions branch (one `if` per flag, the fastest form
in CPython), so they cannot take arrays; `LANE_FLAGS` holds an array form for the rules
that lane code meets often, written flag by flag from the scalar function beside it and
tested against it on random and edge-case operands for every size
(tests/exec/test_lane_flags.py). Any other rule is evaluated lane by lane through the
scalar function itself (`per_lane`), so every rule works and the rare ones stay defined
in one place.

`condition(cc, eflags)` is the array form of `alu.CONDITION_TESTS`: the predicates for
conditions 0..13 are plain bitwise expressions and take arrays as they are; LE and G use
`or`/`and` and get an array spelling here.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pentsim.isa import alu

_U32 = np.uint32
CF, PF, AF, ZF, SF, OF = (_U32(f) for f in (alu.CF, alu.PF, alu.AF, alu.ZF, alu.SF, alu.OF))
# PF of each low byte, taken from the scalar flags function itself
PF_TABLE = np.array([alu.flags_logic(0, 0, r, 8) & alu.PF for r in range(256)], np.uint32)
_SIGN = {8: 0x80, 16: 0x8000, 32: 0x80000000, 64: 1 << 63}
_MASK = {8: 0xFF, 16: 0xFFFF, 32: 0xFFFFFFFF}

Flags = np.ndarray  # uint32, one EFLAGS image per lane
LaneFlagsFn = Callable[..., Flags]


def _szp(r: np.ndarray, size: int) -> Flags:
    """SF, ZF and PF of results."""
    return PF_TABLE[r & 0xFF] | ((r == 0) * ZF) | ((r >= _SIGN[size]) * SF)


def flags_add(a, b, r, size: int, cf=0) -> Flags:
    s = _SIGN[size]
    f = _szp(r, size) | (r < a) * CF | (((a & 0xF) + (b & 0xF)) > 0xF) * AF
    return f | (((r >= s) & (a < s) & (b < s)) | ((r < s) & (a >= s) & (b >= s))) * OF


def flags_adc(a, b, r, size: int, cf=0) -> Flags:
    s = _SIGN[size]
    carry = (r < a) | ((cf != 0) & (r == a))
    f = _szp(r, size) | carry * CF | (((a & 0xF) + (b & 0xF) + cf) > 0xF) * AF
    return f | (((r >= s) & (a < s) & (b < s)) | ((r < s) & (a >= s) & (b >= s))) * OF


def flags_sub(a, b, r, size: int, cf=0) -> Flags:
    s = _SIGN[size]
    f = _szp(r, size) | (a < b) * CF | ((a & 0xF) < (b & 0xF)) * AF
    return f | (((r >= s) & (a < s) & (b >= s)) | ((r < s) & (b < s) & (a >= s))) * OF


def flags_sbb(a, b, r, size: int, cf=0) -> Flags:
    s = _SIGN[size]
    borrow = (a < b) | ((cf != 0) & (a == b))
    f = _szp(r, size) | borrow * CF | ((a & 0xF) < (b & 0xF) + cf) * AF
    return f | (((r >= s) & (a < s) & (b >= s)) | ((r < s) & (b < s) & (a >= s))) * OF


def flags_logic(a, b, r, size: int, cf=0) -> Flags:
    return _szp(r, size)


def flags_inc(a, b, r, size: int, cf=0) -> Flags:
    return _szp(r, size) | ((r & 0xF) == 0) * AF | (r == _SIGN[size]) * OF


def flags_dec(a, b, r, size: int, cf=0) -> Flags:
    s = _SIGN[size]
    return _szp(r, size) | ((r & 0xF) == 0xF) * AF | ((r < s) & (a == s)) * OF


def flags_neg(a, b, r, size: int, cf=0) -> Flags:
    s = _SIGN[size]
    return (_szp(r, size) | (a != 0) * CF | ((a & 0xF) != 0) * AF
            | ((r >= s) & (a == s)) * OF)


def _bit(x, n) -> np.ndarray:
    """Bit n of x (n an array of shift counts >= 0), as uint32 0/1."""
    return ((x >> n) & 1).astype(np.uint32)


def flags_shl(a, b, r, size: int, cf=0) -> Flags:
    c = np.asarray(b & 31, np.uint32)
    inside = c <= size
    carry = (_bit(a, np.where(inside, size - c, 0)) == 1) & inside
    return _szp(r, size) | carry * CF | ((r >= _SIGN[size]) != carry) * OF


def flags_shr(a, b, r, size: int, cf=0) -> Flags:
    c = np.asarray(b & 31, np.uint32)
    return _szp(r, size) | _bit(a, c - 1) * CF | (a >= _SIGN[size]) * OF


def flags_sar(a, b, r, size: int, cf=0) -> Flags:
    c = np.asarray(b & 31, np.uint32)
    past = c > size
    carry = np.where(past, a >= _SIGN[size], _bit(a, np.where(past, 0, c - 1)) == 1)
    return _szp(r, size) | carry * CF


def flags_mul(a, b, r, size: int, cf=0) -> Flags:
    r = np.asarray(r, np.uint64)
    lo = r & np.uint64(_MASK[size])
    return _szp(lo.astype(np.uint32), size) | (r > lo) * (CF | OF)


def flags_imul(a, b, r, size: int, cf=0) -> Flags:
    s = _SIGN[size]

    def signed(x):
        return (np.asarray(x, np.int64) ^ s) - s
    wrong = signed(a) * signed(b) != signed(r)
    return _szp(r, size) | wrong * (CF | OF)


def flags_imul_wide(a, b, r, size: int, cf=0) -> Flags:
    r = np.asarray(r, np.uint64)
    lo = (r & np.uint64(_MASK[size])).astype(np.uint32)
    wide_negative = (1 << 2 * size) - (1 << (size - 1))  # alu's _WIDE_NEGATIVE[size]
    out = (r >= np.uint64(_SIGN[size])) & (r < np.uint64(wide_negative))
    return _szp(lo, size) | out * (CF | OF)


LANE_FLAGS: dict[Callable, LaneFlagsFn] = {
    alu.flags_add: flags_add, alu.flags_adc: flags_adc, alu.flags_sub: flags_sub,
    alu.flags_sbb: flags_sbb, alu.flags_logic: flags_logic, alu.flags_inc: flags_inc,
    alu.flags_dec: flags_dec, alu.flags_neg: flags_neg, alu.flags_shl: flags_shl,
    alu.flags_shr: flags_shr, alu.flags_sar: flags_sar, alu.flags_mul: flags_mul,
    alu.flags_imul: flags_imul, alu.flags_imul_wide: flags_imul_wide,
}


def per_lane(fn: Callable, a, b, r, size: int, cf) -> Flags:
    """A scalar flags function applied lane by lane (the rules without an array form)."""
    n = max(np.size(x) for x in (a, b, r, cf))
    cols = [np.broadcast_to(np.asarray(x), (n,)).tolist() for x in (a, b, r, cf)]
    return np.array([fn(x, y, z, size, c) for x, y, z, c in zip(*cols)], np.uint32)


def evaluate(fn: Callable, a, b, r, size: int, cf) -> tuple[Flags, bool]:
    """The bits `fn` writes, per lane, and whether they came lane by lane (a fallback)."""
    vector = LANE_FLAGS.get(fn)
    if vector is None:
        return per_lane(fn, a, b, r, size, cf), True
    return np.asarray(vector(a, b, r, size, cf), np.uint32), False


def _le(f: Flags) -> np.ndarray:
    return ((f & ZF) != 0) | (((f >> 7 ^ f >> 11) & 1) != 0)


def _g(f: Flags) -> np.ndarray:
    return ((f & ZF) == 0) & (((f >> 7 ^ f >> 11) & 1) == 0)


CONDITIONS: tuple[Callable[[Flags], np.ndarray], ...] = (*alu.CONDITION_TESTS[:14], _le, _g)


def condition(cc: int, eflags: Flags) -> np.ndarray:
    """Condition `cc` (0..15, `alu.CONDITION_CODES`) of every lane, as a bool array."""
    return np.asarray(CONDITIONS[cc](eflags), dtype=bool)
