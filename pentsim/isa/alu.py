"""Integer ALU semantics of the P55C: results and EFLAGS, bit-exact, as pure functions on ints.

Why this shape: the interpreter evaluates EFLAGS lazily. After a flag-setting instruction it
keeps the operands and the result, and turns them into flag bits only when an instruction
reads EFLAGS. So every flag-setting operation comes as two functions:

* a result function such as ``add(a, b, size)``, called once per simulated instruction and
  kept to one or two expressions;
* a flags function ``flags_<op>(a, b, result, size, cf)``, the same signature for every op,
  returning the status bits the op writes. It runs only when flags are read.

`FLAG_RULES` maps each mnemonic to a `FlagRule` (flags function, bits written, bits left
undefined), so materialising EFLAGS is always

    eflags = (eflags & ~rule.writes) | rule.flags(a, b, result, size, cf)

Conventions:

* ``size`` is the operand size in bits: 8, 16 or 32.
* Operands and results are unsigned ints already masked to ``size``; `to_signed` gives the
  signed view.
* ``cf`` is CF before the instruction (0 or 1). ADC, SBB, RCL and RCR read it; the others
  ignore it.
* For shifts and rotates, ``b`` is the count operand as the instruction saw it (CL or imm8).
  The functions mask it to 5 bits themselves. A masked count of 0 writes no flags, so the
  interpreter must not record such an instruction (`FlagRule.counted`).
* CMP and TEST keep no result: record ``sub``/``and_`` of the operands under the rule
  ``"cmp"``/``"test"``. NOT writes no flags. DIV and IDIV have no rule (see below).

Undefined flags: where the SDM leaves a flag undefined, pentsim uses the op's own formula
for the defined case, applied anyway. Where no such formula exists, the flag is cleared.
The oracle tests compare defined flags only, and `FlagRule.undefined_for` says which those are.

==========================  ==========================  ===================================
op                          undefined                   pentsim's value
==========================  ==========================  ===================================
and, or, xor, test          AF                          0
shl/sal, shr, sar, count≥1  AF                          0
shl/sal, shr, sar, count≥2  OF                          the count-1 formula: SHL MSB(r)^CF,
                                                        SHR MSB(a), SAR 0
shl/sal, shr, count≥size    CF (8/16-bit only)          last bit shifted out of an unbounded
                                                        register: bit 0 / MSB at count=size,
                                                        0 beyond
rol, ror, rcl, rcr, count≥2 OF                          the count-1 formula on the result:
                                                        ROL/RCL MSB(r)^CF, ROR/RCR the XOR
                                                        of the two top bits of r
shld, shrd, count≥1         AF                          0
shld, shrd, count≥2         OF                          MSB(a)^MSB(r), as for count 1
shld, shrd, 16-bit,         result and all six flags    the result is shifted out of the
masked count 17..31                                     32-bit pair dest:src (SHLD) or
                                                        src:dest (SHRD) with zeros filled in;
                                                        CF = 0; SF, ZF, PF from that result,
                                                        OF = MSB(a)^MSB(r). Real chips
                                                        disagree; the oracle excludes these.
mul, imul (all forms)       SF, ZF, AF, PF              SF, ZF, PF from the low half of the
                                                        product (AL/AX/EAX, or the
                                                        destination); AF = 0
div, idiv                   CF, OF, SF, ZF, AF, PF      left unchanged (no FlagRule)
bt, bts, btr, btc           OF, SF, AF, PF              left unchanged (ZF is defined
                                                        unchanged)
bsf, bsr                    CF, OF, SF, AF, PF; the     flags unchanged; the destination
                            destination if the source   unchanged (as Intel and AMD chips
                            is 0                        both leave it)
aaa, aas                    OF, SF, ZF, PF              SF, ZF, PF of the result AL; OF = 0
daa, das                    OF                          0
aam, aad                    OF, AF, CF                  0
==========================  ==========================  ===================================

These are choices, not measurements: no one has checked them against a P55C, and modern
chips differ among themselves (an AMD EPYC host sets AF after shifts, computes OF after
multi-bit SHR/SHLD/SHRD differently, and keeps or varies SF/ZF/AF/PF after MUL). A listing
that reads an undefined flag is wrong, so the value only needs to be deterministic.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

CF = 0x001
PF = 0x004
AF = 0x010
ZF = 0x040
SF = 0x080
DF = 0x400
OF = 0x800
STATUS = CF | PF | AF | ZF | SF | OF

FlagsFn = Callable[[int, int, int, int, int], int]

# Indexed by a bit width: _MASK[n] = 2**n - 1 (up to 64, for double-width products), and
# _SIGN[n] = the sign bit of an n-bit value. List lookups are cheaper than 1 << n per call.
_MASK = [(1 << n) - 1 for n in range(65)]
_SIGN = [0] + [1 << (n - 1) for n in range(1, 65)]
# _WIDE_NEGATIVE[n]: the smallest 2n-bit pattern of a product that fits in n signed bits.
_WIDE_NEGATIVE = [0] + [(1 << 2 * n) - (1 << (n - 1)) for n in range(1, 33)]
# PF for each low byte: set when the byte has an even number of one bits.
_PF = tuple(0 if bin(i).count("1") & 1 else PF for i in range(256))


class DivideError(ArithmeticError):
    """#DE: DIV or IDIV with a zero divisor, or a quotient that does not fit the destination."""


def to_signed(value: int, size: int) -> int:
    """The two's-complement value of the `size`-bit unsigned `value`."""
    return (value ^ _SIGN[size]) - _SIGN[size]


# ---------------------------------------------------------------------------------------------
# Result functions: (operands..., size[, cf]) -> result masked to size.


def add(a: int, b: int, size: int) -> int:
    return (a + b) & _MASK[size]


def adc(a: int, b: int, size: int, cf: int) -> int:
    return (a + b + cf) & _MASK[size]


def sub(a: int, b: int, size: int) -> int:
    return (a - b) & _MASK[size]


def sbb(a: int, b: int, size: int, cf: int) -> int:
    return (a - b - cf) & _MASK[size]


def and_(a: int, b: int, size: int) -> int:
    return a & b


def or_(a: int, b: int, size: int) -> int:
    return a | b


def xor(a: int, b: int, size: int) -> int:
    return a ^ b


def inc(a: int, size: int) -> int:
    return (a + 1) & _MASK[size]


def dec(a: int, size: int) -> int:
    return (a - 1) & _MASK[size]


def neg(a: int, size: int) -> int:
    return -a & _MASK[size]


def not_(a: int, size: int) -> int:
    return a ^ _MASK[size]


def shl(a: int, count: int, size: int) -> int:
    return (a << (count & 31)) & _MASK[size]


sal = shl


def shr(a: int, count: int, size: int) -> int:
    return a >> (count & 31)


def sar(a: int, count: int, size: int) -> int:
    return (((a ^ _SIGN[size]) - _SIGN[size]) >> (count & 31)) & _MASK[size]


def rol(a: int, count: int, size: int) -> int:
    n = count & (size - 1)  # the 5-bit mask, then mod size
    return ((a << n) | (a >> (size - n))) & _MASK[size]


def ror(a: int, count: int, size: int) -> int:
    n = count & (size - 1)
    return ((a >> n) | (a << (size - n))) & _MASK[size]


def rcl(a: int, count: int, size: int, cf: int) -> int:
    n = (count & 31) % (size + 1)  # rotates through size + 1 bits: CF:a
    v = cf << size | a
    return ((v << n) | (v >> (size + 1 - n))) & _MASK[size]


def rcr(a: int, count: int, size: int, cf: int) -> int:
    n = (count & 31) % (size + 1)
    v = cf << size | a
    return ((v >> n) | (v << (size + 1 - n))) & _MASK[size]


def shld(dest: int, src: int, count: int, size: int) -> int:
    return ((dest << size | src) << (count & 31) >> size) & _MASK[size]


def shrd(dest: int, src: int, count: int, size: int) -> int:
    return ((src << size | dest) >> (count & 31)) & _MASK[size]


def mul(a: int, b: int, size: int) -> int:
    """Unsigned a*b, 2*size bits wide: AX for 8-bit, DX:AX for 16, EDX:EAX for 32."""
    return a * b


def imul_wide(a: int, b: int, size: int) -> int:
    """One-operand IMUL: the signed product as a 2*size-bit unsigned value (AX/DX:AX/EDX:EAX)."""
    s = _SIGN[size]
    return (((a ^ s) - s) * ((b ^ s) - s)) & _MASK[2 * size]


def imul(a: int, b: int, size: int) -> int:
    """Two- and three-operand IMUL: the product truncated to size (the same bits signed or not).

    For the three-operand form, `b` is the immediate sign-extended and masked to size.
    """
    return (a * b) & _MASK[size]


def div(dividend: int, divisor: int, size: int) -> tuple[int, int]:
    """Unsigned DIV of the 2*size-bit dividend (AX/DX:AX/EDX:EAX): (quotient, remainder)."""
    if divisor == 0:
        raise DivideError("divide by zero")
    quotient, remainder = divmod(dividend, divisor)
    if quotient >> size:
        raise DivideError(f"quotient {quotient:#x} does not fit in {size} bits")
    return quotient, remainder


def idiv(dividend: int, divisor: int, size: int) -> tuple[int, int]:
    """Signed IDIV, truncating toward zero: (quotient, remainder) as unsigned size-bit values.

    The remainder takes the sign of the dividend. A quotient of -2**(size-1) is allowed.
    """
    n = to_signed(dividend, 2 * size)
    d = to_signed(divisor, size)
    if d == 0:
        raise DivideError("divide by zero")
    quotient = abs(n) // abs(d)
    if (n < 0) != (d < 0):
        quotient = -quotient
    if not -_SIGN[size] <= quotient < _SIGN[size]:
        raise DivideError(f"quotient {quotient} does not fit in signed {size} bits")
    return quotient & _MASK[size], (n - quotient * d) & _MASK[size]


def cbw(al: int) -> int:
    """AX = AL sign-extended."""
    return ((al ^ 0x80) - 0x80) & 0xFFFF


def cwde(ax: int) -> int:
    """EAX = AX sign-extended."""
    return ((ax ^ 0x8000) - 0x8000) & 0xFFFFFFFF


def cwd(ax: int) -> int:
    """DX = the sign of AX replicated (DX:AX = AX sign-extended)."""
    return 0xFFFF if ax & 0x8000 else 0


def cdq(eax: int) -> int:
    """EDX = the sign of EAX replicated (EDX:EAX = EAX sign-extended)."""
    return 0xFFFFFFFF if eax & 0x80000000 else 0


def movzx(value: int, from_size: int) -> int:
    return value & _MASK[from_size]


def movsx(value: int, from_size: int, to_size: int) -> int:
    return (((value & _MASK[from_size]) ^ _SIGN[from_size]) - _SIGN[from_size]) & _MASK[to_size]


def bswap(a: int) -> int:
    """The four bytes of a 32-bit value in reverse order."""
    return int.from_bytes(a.to_bytes(4, "little"), "big")


def bsf(a: int) -> int:
    """The index of the lowest set bit of a non-zero value."""
    return (a & -a).bit_length() - 1


def bsr(a: int) -> int:
    """The index of the highest set bit of a non-zero value."""
    return a.bit_length() - 1


def bit_offset(offset: int, size: int, in_register: bool) -> tuple[int, int]:
    """BT/BTS/BTR/BTC's bit operand as (byte displacement from the operand's address, bit
    within the operand).

    With a register destination, or an immediate bit offset, the offset is taken modulo the
    operand size. With a memory destination and a register offset, the offset is a signed
    `size`-bit number that can reach any bit of memory: the CPU addresses the operand-sized
    word (offset >> log2(size)) words away (Intel SDM Vol. 2, "BT", operand size 16/32).
    """
    if in_register:
        return 0, offset & (size - 1)
    signed = to_signed(offset & _MASK[size], size)
    return (signed >> (size.bit_length() - 1)) * (size // 8), signed & (size - 1)


# The BCD adjustments: (AX, EFLAGS) -> (new AX, the six status flags). Intel SDM Vol. 2
# pseudo-code; the host (AMD Zen 4) agrees on every defined bit. Undefined bits take the
# values named in the table at the top of this module.


def aaa(ax: int, eflags: int) -> tuple[int, int]:
    adjust = (ax & 0xF) > 9 or eflags & AF
    if adjust:
        ax = (ax + 0x106) & 0xFFFF
    ax &= 0xFF0F
    return ax, _szp(ax & 0xFF, 8) | (AF | CF if adjust else 0)


def aas(ax: int, eflags: int) -> tuple[int, int]:
    adjust = (ax & 0xF) > 9 or eflags & AF
    if adjust:
        ax = (ax - 6) & 0xFFFF
        ax = (ax - 0x100) & 0xFFFF
    ax &= 0xFF0F
    return ax, _szp(ax & 0xFF, 8) | (AF | CF if adjust else 0)


def daa(ax: int, eflags: int) -> tuple[int, int]:
    al, cf, flags = ax & 0xFF, eflags & CF, 0
    if (al & 0xF) > 9 or eflags & AF:
        flags |= AF | (CF if cf or al + 6 > 0xFF else 0)
        new = (al + 6) & 0xFF
    else:
        new = al
    if al > 0x99 or cf:
        new = (new + 0x60) & 0xFF
        flags |= CF
    else:
        flags &= ~CF
    return (ax & 0xFF00) | new, flags | _szp(new, 8)


def das(ax: int, eflags: int) -> tuple[int, int]:
    al, cf, flags = ax & 0xFF, eflags & CF, 0
    if (al & 0xF) > 9 or eflags & AF:
        flags |= AF | (CF if cf or al < 6 else 0)
        new = (al - 6) & 0xFF
    else:
        new = al
    if al > 0x99 or cf:
        new = (new - 0x60) & 0xFF
        flags |= CF
    return (ax & 0xFF00) | new, flags | _szp(new, 8)


def aam(ax: int, base: int) -> tuple[int, int]:
    """AH = AL / base, AL = AL mod base; a base of 0 is #DE."""
    if base == 0:
        raise DivideError("AAM with base 0")
    al = ax & 0xFF
    q, r = divmod(al, base)
    return q << 8 | r, _szp(r, 8)


def aad(ax: int, base: int) -> tuple[int, int]:
    """AL = AL + AH * base (mod 256), AH = 0."""
    al = (ax + (ax >> 8) * base) & 0xFF
    return al, _szp(al, 8)


# ---------------------------------------------------------------------------------------------
# Flags functions: (a, b, result, size, cf) -> the status bits the op writes.
#
# Written for CPython's speed: a 32-bit value is a two-digit int, so each bitwise operation on
# one allocates a new int, while a comparison allocates nothing and an operation with a small
# result (r & 0xFF) returns a cached one. So signs are comparisons with the sign bit s
# (x >= s), AF comes from the low nibbles, and each flag is one `if`. This halves the cost.


def flags_add(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    s = _SIGN[size]
    f = _PF[r & 0xFF]
    if r < a:
        f |= CF
    if (a & 0xF) + (b & 0xF) > 0xF:
        f |= AF
    if not r:
        f |= ZF
    if r >= s:
        f |= SF
        if a < s and b < s:
            f |= OF
    elif a >= s and b >= s:
        f |= OF
    return f


def flags_adc(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    s = _SIGN[size]
    f = _PF[r & 0xFF]
    if r < a or (cf and r == a):
        f |= CF
    if (a & 0xF) + (b & 0xF) + cf > 0xF:
        f |= AF
    if not r:
        f |= ZF
    if r >= s:
        f |= SF
        if a < s and b < s:
            f |= OF
    elif a >= s and b >= s:
        f |= OF
    return f


def flags_sub(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """SUB and CMP."""
    s = _SIGN[size]
    f = _PF[r & 0xFF]
    if a < b:
        f |= CF
    if (a & 0xF) < (b & 0xF):
        f |= AF
    if not r:
        f |= ZF
    if r >= s:
        f |= SF
        if a < s <= b:
            f |= OF
    elif b < s <= a:
        f |= OF
    return f


def flags_sbb(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    s = _SIGN[size]
    f = _PF[r & 0xFF]
    if a < b or (cf and a == b):
        f |= CF
    if (a & 0xF) < (b & 0xF) + cf:
        f |= AF
    if not r:
        f |= ZF
    if r >= s:
        f |= SF
        if a < s <= b:
            f |= OF
    elif b < s <= a:
        f |= OF
    return f


def flags_logic(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """AND, OR, XOR, TEST: CF = OF = 0, AF (undefined) = 0."""
    f = _PF[r & 0xFF]
    if not r:
        f |= ZF
    if r >= _SIGN[size]:
        f |= SF
    return f


def flags_inc(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """INC (`b` unused). CF is not written."""
    s = _SIGN[size]
    f = _PF[r & 0xFF]
    if not r & 0xF:
        f |= AF
    if not r:
        f |= ZF
    if r >= s:
        f |= SF | OF if r == s else SF
    return f


def flags_dec(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """DEC (`b` unused). CF is not written."""
    s = _SIGN[size]
    f = _PF[r & 0xFF]
    if r & 0xF == 0xF:
        f |= AF
    if not r:
        f |= ZF
    if r >= s:
        f |= SF
    elif a == s:
        f |= OF
    return f


def flags_neg(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """NEG (`b` unused): the flags of 0 - a."""
    s = _SIGN[size]
    f = _PF[r & 0xFF]
    if a:
        f |= CF
    if a & 0xF:
        f |= AF
    if not r:
        f |= ZF
    if r >= s:
        f |= SF | OF if a == s else SF
    return f


def _szp(r: int, size: int) -> int:
    """SF, ZF and PF of a result: for the shifts, where they are the minority of the work."""
    f = _PF[r & 0xFF]
    if not r:
        f |= ZF
    if r >= _SIGN[size]:
        f |= SF
    return f


def flags_shl(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    c = b & 31
    carry = c <= size and (a >> (size - c)) & 1 == 1  # the last bit shifted out
    f = _szp(r, size)
    if carry:
        f |= CF
    if (r >= _SIGN[size]) != carry:
        f |= OF
    return f


def flags_shr(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    f = _szp(r, size) | ((a >> ((b & 31) - 1)) & 1)
    if a >= _SIGN[size]:
        f |= OF
    return f


def flags_sar(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    c = b & 31
    f = _szp(r, size)
    if a >= _SIGN[size] if c > size else (a >> (c - 1)) & 1:  # past the size: the sign
        f |= CF
    return f


def flags_rol(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    f = r & 1
    if (r >= _SIGN[size]) != f:
        f |= OF
    return f


def flags_ror(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """CF = MSB(r); OF = the XOR of the two top bits of r."""
    if r >= _SIGN[size]:
        return CF if r & _SIGN[size - 1] else CF | OF
    return OF if r & _SIGN[size - 1] else 0


def flags_rcl(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    n = (b & 31) % (size + 1)
    f = (a >> (size - n)) & 1 if n else cf
    if (r >= _SIGN[size]) != f:
        f |= OF
    return f


def flags_rcr(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    n = (b & 31) % (size + 1)
    f = (a >> (n - 1)) & 1 if n else cf
    if (r >= _SIGN[size]) != (r & _SIGN[size - 1] != 0):
        f |= OF
    return f


def flags_shld(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """SHLD: `a` is the destination before the shift, `b` the count (the source is not needed)."""
    c = b & 31
    f = _szp(r, size)
    if c <= size and (a >> (size - c)) & 1:
        f |= CF
    if (a >= _SIGN[size]) != (r >= _SIGN[size]):
        f |= OF
    return f


def flags_shrd(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """SHRD: `a` is the destination before the shift, `b` the count (the source is not needed)."""
    f = _szp(r, size) | ((a >> ((b & 31) - 1)) & 1)
    if (a >= _SIGN[size]) != (r >= _SIGN[size]):
        f |= OF
    return f


def flags_mul(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """MUL: `r` is the double-width product; CF = OF = its high half is non-zero."""
    lo = r & _MASK[size]
    f = _szp(lo, size)
    if r > lo:
        f |= CF | OF
    return f


def flags_imul_wide(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """One-operand IMUL: `r` is the double-width product; CF = OF = it is not the low half
    sign-extended, i.e. it lies between +2**(size-1) and -2**(size-1) - 1."""
    f = _szp(r & _MASK[size], size)
    if _SIGN[size] <= r < _WIDE_NEGATIVE[size]:
        f |= CF | OF
    return f


def flags_imul(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """Two- and three-operand IMUL: CF = OF = the truncated `r` is not the signed product."""
    s = _SIGN[size]
    f = _szp(r, size)
    if ((a ^ s) - s) * ((b ^ s) - s) != (r ^ s) - s:
        f |= CF | OF
    return f


def flags_bt(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """BT, BTS, BTR, BTC: bit 0 of `r` is the selected bit before the instruction; it
    becomes CF (only that bit, so the rule never writes outside CF)."""
    return r & CF


def flags_bitscan(a: int, b: int, r: int, size: int, cf: int = 0) -> int:
    """BSF, BSR: ZF says the source `a` was zero."""
    return 0 if a else ZF


# The flags_<op> names for ops that share a function.
flags_and = flags_or = flags_xor = flags_test = flags_logic
flags_cmp = flags_sub
flags_sal = flags_shl


@dataclass(frozen=True, slots=True)
class FlagRule:
    """How one mnemonic sets EFLAGS.

    `flags` returns the bits in `writes` and no others. `undefined` is the subset of `writes`
    that the SDM leaves undefined (pentsim's values: module docstring).

    `counted` marks shifts and rotates, whose flags depend on the masked count: 0 writes no
    flags at all, 1 defines OF, and `undefined` holds the set for counts of 2 or more.
    `undefined_at_size` and `undefined_past_size` are bits that also become undefined when
    the masked count is >= size or > size (reachable only for 8- and 16-bit operands).
    """

    flags: FlagsFn
    writes: int
    undefined: int = 0
    counted: bool = False
    undefined_at_size: int = 0
    undefined_past_size: int = 0

    def writes_for(self, count: int) -> int:
        """The bits written by this op with this count operand (ignored unless counted)."""
        return 0 if self.counted and not count & 31 else self.writes

    def undefined_for(self, size: int, count: int = 2) -> int:
        """The bits left undefined by this op at this size and count (count ignored unless
        counted)."""
        if not self.counted:
            return self.undefined
        c = count & 31
        if c == 0:
            return 0
        bits = self.undefined if c > 1 else self.undefined & ~OF
        if c >= size:
            bits |= self.undefined_at_size
        if c > size:
            bits |= self.undefined_past_size
        return bits


_ARITH = FlagRule(flags_sub, STATUS)
_LOGIC = FlagRule(flags_logic, STATUS, AF)
_SHL = FlagRule(flags_shl, STATUS, AF | OF, counted=True, undefined_at_size=CF)
_MUL_UNDEFINED = SF | ZF | AF | PF

FLAG_RULES: dict[str, FlagRule] = {
    "add": FlagRule(flags_add, STATUS),
    "adc": FlagRule(flags_adc, STATUS),
    "sub": _ARITH,
    "cmp": _ARITH,
    "sbb": FlagRule(flags_sbb, STATUS),
    "and": _LOGIC,
    "or": _LOGIC,
    "xor": _LOGIC,
    "test": _LOGIC,
    "inc": FlagRule(flags_inc, STATUS & ~CF),
    "dec": FlagRule(flags_dec, STATUS & ~CF),
    "neg": FlagRule(flags_neg, STATUS),
    "shl": _SHL,
    "sal": _SHL,
    "shr": FlagRule(flags_shr, STATUS, AF | OF, counted=True, undefined_at_size=CF),
    "sar": FlagRule(flags_sar, STATUS, AF | OF, counted=True),
    "rol": FlagRule(flags_rol, CF | OF, OF, counted=True),
    "ror": FlagRule(flags_ror, CF | OF, OF, counted=True),
    "rcl": FlagRule(flags_rcl, CF | OF, OF, counted=True),
    "rcr": FlagRule(flags_rcr, CF | OF, OF, counted=True),
    "shld": FlagRule(flags_shld, STATUS, AF | OF, counted=True, undefined_past_size=STATUS),
    "shrd": FlagRule(flags_shrd, STATUS, AF | OF, counted=True, undefined_past_size=STATUS),
    "mul": FlagRule(flags_mul, STATUS, _MUL_UNDEFINED),
    "imul_wide": FlagRule(flags_imul_wide, STATUS, _MUL_UNDEFINED),
    "imul": FlagRule(flags_imul, STATUS, _MUL_UNDEFINED),
    "bt": FlagRule(flags_bt, CF),
    "bsf": FlagRule(flags_bitscan, ZF),
}

# DIV and IDIV leave all six status flags undefined; pentsim leaves them unchanged.
DIV_UNDEFINED = STATUS


# ---------------------------------------------------------------------------------------------
# Conditions (Jcc, SETcc, CMOVcc): the 4-bit condition number and one predicate per number.

CONDITION_CODES: dict[str, int] = {
    "o": 0, "no": 1,
    "b": 2, "c": 2, "nae": 2,
    "ae": 3, "nb": 3, "nc": 3,
    "e": 4, "z": 4,
    "ne": 5, "nz": 5,
    "be": 6, "na": 6,
    "a": 7, "nbe": 7,
    "s": 8, "ns": 9,
    "p": 10, "pe": 10,
    "np": 11, "po": 11,
    "l": 12, "nge": 12,
    "ge": 13, "nl": 13,
    "le": 14, "ng": 14,
    "g": 15, "nle": 15,
}  # fmt: skip

# (f >> 7 ^ f >> 11) & 1 is SF != OF.
CONDITION_TESTS: tuple[Callable[[int], bool], ...] = (
    lambda f: f & OF != 0,
    lambda f: f & OF == 0,
    lambda f: f & CF != 0,
    lambda f: f & CF == 0,
    lambda f: f & ZF != 0,
    lambda f: f & ZF == 0,
    lambda f: f & (CF | ZF) != 0,
    lambda f: f & (CF | ZF) == 0,
    lambda f: f & SF != 0,
    lambda f: f & SF == 0,
    lambda f: f & PF != 0,
    lambda f: f & PF == 0,
    lambda f: (f >> 7 ^ f >> 11) & 1 != 0,
    lambda f: (f >> 7 ^ f >> 11) & 1 == 0,
    lambda f: f & ZF != 0 or (f >> 7 ^ f >> 11) & 1 != 0,
    lambda f: f & ZF == 0 and (f >> 7 ^ f >> 11) & 1 == 0,
)


def condition(cc: str, eflags: int) -> bool:
    """Whether condition `cc` ("ge", "nz", ...; any alias, lower case) holds for `eflags`.

    On a hot path, resolve once with ``CONDITION_TESTS[CONDITION_CODES[cc]]`` instead.
    """
    return CONDITION_TESTS[CONDITION_CODES[cc]](eflags)
