"""MMX data operations as pure functions on Python ints, bit-exact with the Pentium MMX.

Why this module exists: the interpreter calls one of these per simulated MMX instruction, so
they must be exact (tests/oracle/test_mmx_oracle.py checks every one against the host CPU)
and cheap (the project targets 10**6 simulated instructions/s; `tools/sweep_mmx.py --bench`
prints the cost of each).

Conventions
- A register value is an unsigned 64-bit Python int (0 <= v < 2**64), lane 0 in the low
  bits. Pass plain ints: numpy scalars would overflow inside the formulas.
- Two-operand ops are `f(dst, src)` in Intel operand order: `psubw mm0, mm1` is
  `psubw(mm0, mm1)` and computes mm0 - mm1 per lane.
- Shifts are `f(dst, count)`, where `count` is the whole unsigned 64-bit count from an mm
  register or m64, or an imm8 (0..255). The CPU does not mask the count: any count of at
  least the lane width gives 0 (logical) or copies of the sign bit (arithmetic).

Technique: SWAR (SIMD within a register). Adds, subtracts, saturation, compares, unpacks and
shifts work on the whole int at once, with masks that keep carries, borrows and shifted bits
inside their lanes (the section comments below give each trick). A per-lane flag held in the
top bit of each lane becomes a lane mask by `(flags >> (width - 1)) * lane_max`, which cannot
carry across lanes because each lane holds 0 or 1 before the multiply. Multiplies and packs
need each lane as a number, and unpacking all of them with one `struct` call is faster in
CPython than shifting them out one by one. Families that differ only in lane width come from
one factory, so each trick is written once.
"""

from __future__ import annotations

import struct
from collections.abc import Callable

M64 = (1 << 64) - 1
M32 = (1 << 32) - 1

MmxOp = Callable[[int, int], int]

_S16X8 = struct.Struct("<8h")  # dst | src << 64 as 8 signed words, dst first
_U16X8 = struct.Struct("<8H")
_S32X4 = struct.Struct("<4i")
_S16X4 = struct.Struct("<4h")


def _named(op: MmxOp, name: str, doc: str) -> MmxOp:
    """Give a factory-made op its mnemonic, so tracebacks and benchmarks name it."""
    op.__name__ = op.__qualname__ = name
    op.__doc__ = doc
    return op


def _lane_constants(width: int) -> tuple[int, int, int, int]:
    """(ones, high, low, lane_max) for lanes of `width` bits.

    ones: 1 in every lane; high: every lane's top bit; low: every lane's other bits (also
    the largest positive value in every lane); lane_max: all ones in a single lane.
    """
    ones = M64 // ((1 << width) - 1)
    high = ones << (width - 1)
    return ones, high, M64 ^ high, (1 << width) - 1


# --- add and subtract ---------------------------------------------------------------------
#
# Every add starts from `partial = (dst & low) + (src & low)`: with the top bits cleared no
# carry leaves a lane, and the top bit of each lane of `partial` is the carry into that
# lane's top bit. The wrapped sum is `partial ^ ((dst ^ src) & high)`.
# Every subtract starts from `partial = (dst | high) - (src & low)`: setting dst's top bits
# stops borrows at the lane border, and the top bit of each lane of `partial` is 1 when there
# is NO borrow into the lane's top bit. The wrapped difference is
# `partial ^ ((dst ^ src ^ high) & high)`.
# The saturating ops and compares repeat these one-liners instead of calling a helper,
# because in CPython a call costs about as much as the formula.


def _make_padd(width: int, name: str) -> MmxOp:
    _, high, low, _ = _lane_constants(width)

    def op(dst: int, src: int) -> int:
        return ((dst & low) + (src & low)) ^ ((dst ^ src) & high)

    return _named(op, name, f"Add {width}-bit lanes, wrapping around.")


def _make_psub(width: int, name: str) -> MmxOp:
    _, high, low, _ = _lane_constants(width)

    def op(dst: int, src: int) -> int:
        return ((dst | high) - (src & low)) ^ ((dst ^ src ^ high) & high)

    return _named(op, name, f"Subtract {width}-bit lanes (dst - src), wrapping around.")


def _make_paddus(width: int, name: str) -> MmxOp:
    _, high, low, lane_max = _lane_constants(width)
    shift = width - 1

    def op(dst: int, src: int) -> int:
        partial = (dst & low) + (src & low)
        carry = ((dst & src) | ((dst | src) & partial)) & high  # majority of 3 top-bit inputs
        return (partial ^ ((dst ^ src) & high)) | (carry >> shift) * lane_max

    return _named(op, name, f"Add unsigned {width}-bit lanes; a lane that carries out clamps "
                            f"to {lane_max:#x}.")


def _make_psubus(width: int, name: str) -> MmxOp:
    _, high, low, lane_max = _lane_constants(width)
    shift = width - 1

    def op(dst: int, src: int) -> int:
        partial = (dst | high) - (src & low)
        borrow = ((src & ~dst) | ~(dst ^ src | partial)) & high
        return (partial ^ ((dst ^ src ^ high) & high)) & ~((borrow >> shift) * lane_max)

    return _named(op, name, f"Subtract unsigned {width}-bit lanes (dst - src); a lane that "
                            "borrows (src > dst) clamps to 0. A lane borrows when src's top bit "
                            "beats dst's, or they tie and the low bits borrow.")


def _make_padds(width: int, name: str) -> MmxOp:
    _, high, low, lane_max = _lane_constants(width)
    shift = width - 1

    def op(dst: int, src: int) -> int:
        partial = (dst & low) + (src & low)
        total = partial ^ ((dst ^ src) & high)
        overflow = ~(dst ^ src) & (dst ^ partial) & high
        if not overflow:
            return total
        clamp = (overflow >> shift) * lane_max
        limit = low + ((dst & high) >> shift)  # max positive, + 1 (= min negative) if dst < 0
        return (total & ~clamp) | (limit & clamp)

    return _named(op, name, f"Add signed {width}-bit lanes with saturation. A lane overflows "
                            "when dst and src have the same sign and the carry into the top bit "
                            "differs from it; it then saturates towards dst's sign.")


def _make_psubs(width: int, name: str) -> MmxOp:
    _, high, low, lane_max = _lane_constants(width)
    shift = width - 1

    def op(dst: int, src: int) -> int:
        partial = (dst | high) - (src & low)
        diff = partial ^ ((dst ^ src ^ high) & high)
        overflow = (dst ^ src) & (dst ^ partial) & high
        if not overflow:
            return diff
        clamp = (overflow >> shift) * lane_max
        limit = low + ((dst & high) >> shift)  # max positive, + 1 (= min negative) if dst < 0
        return (diff & ~clamp) | (limit & clamp)

    return _named(op, name, f"Subtract signed {width}-bit lanes (dst - src) with saturation. "
                            "A lane overflows when dst and src differ in sign and the "
                            "difference's sign is not dst's; it then saturates towards dst's "
                            "sign.")


paddb = _make_padd(8, "paddb")
paddw = _make_padd(16, "paddw")
paddd = _make_padd(32, "paddd")
psubb = _make_psub(8, "psubb")
psubw = _make_psub(16, "psubw")
psubd = _make_psub(32, "psubd")
paddsb = _make_padds(8, "paddsb")
paddsw = _make_padds(16, "paddsw")
paddusb = _make_paddus(8, "paddusb")
paddusw = _make_paddus(16, "paddusw")
psubsb = _make_psubs(8, "psubsb")
psubsw = _make_psubs(16, "psubsw")
psubusb = _make_psubus(8, "psubusb")
psubusw = _make_psubus(16, "psubusw")


# --- compares -----------------------------------------------------------------------------


def _make_pcmpeq(width: int, name: str) -> MmxOp:
    _, high, low, lane_max = _lane_constants(width)
    shift = width - 1

    def op(dst: int, src: int) -> int:
        diff = dst ^ src
        nonzero = (((diff & low) + low) | diff) & high  # top bit set in every lane != 0
        return ((nonzero >> shift) * lane_max) ^ M64

    return _named(op, name, f"All ones in each {width}-bit lane where dst == src, else 0.")


def _make_pcmpgt(width: int, name: str) -> MmxOp:
    _, high, low, lane_max = _lane_constants(width)
    shift = width - 1

    def op(dst: int, src: int) -> int:
        # dst > src when src < 0 <= dst, or when the signs agree and dst's low bits are the
        # larger, i.e. src - dst borrows from the top bit (its `partial` top bit is 0).
        partial = (src | high) - (dst & low)
        greater = ((src & ~dst) | ~(dst ^ src | partial)) & high
        return (greater >> shift) * lane_max

    return _named(op, name, f"All ones in each {width}-bit lane where dst > src as signed "
                            "integers, else 0.")


pcmpeqb = _make_pcmpeq(8, "pcmpeqb")
pcmpeqw = _make_pcmpeq(16, "pcmpeqw")
pcmpeqd = _make_pcmpeq(32, "pcmpeqd")
pcmpgtb = _make_pcmpgt(8, "pcmpgtb")
pcmpgtw = _make_pcmpgt(16, "pcmpgtw")
pcmpgtd = _make_pcmpgt(32, "pcmpgtd")


# --- logic --------------------------------------------------------------------------------


def pand(dst: int, src: int) -> int:
    """dst AND src."""
    return dst & src


def pandn(dst: int, src: int) -> int:
    """(NOT dst) AND src: it is the destination that is inverted."""
    return src & ~dst


def por(dst: int, src: int) -> int:
    """dst OR src."""
    return dst | src


def pxor(dst: int, src: int) -> int:
    """dst XOR src."""
    return dst ^ src


# --- multiplies ---------------------------------------------------------------------------


def pmullw(dst: int, src: int) -> int:
    """Low 16 bits of each word product (the same for signed and unsigned words)."""
    a0, a1, a2, a3, b0, b1, b2, b3 = _U16X8.unpack((dst | src << 64).to_bytes(16, "little"))
    return (a0 * b0 & 0xFFFF | (a1 * b1 & 0xFFFF) << 16
            | (a2 * b2 & 0xFFFF) << 32 | (a3 * b3 & 0xFFFF) << 48)


def pmulhw(dst: int, src: int) -> int:
    """High 16 bits of each signed word product (0x8000 * 0x8000 gives 0x4000).

    Bits 16..31 of the products of lanes 1 and 3 are already where their result belongs, so
    those are masked in place rather than shifted down and up again.
    """
    a0, a1, a2, a3, b0, b1, b2, b3 = _S16X8.unpack((dst | src << 64).to_bytes(16, "little"))
    return ((a0 * b0 >> 16 & 0xFFFF) | (a1 * b1 & 0xFFFF0000)
            | ((a2 * b2 >> 16 & 0xFFFF) | (a3 * b3 & 0xFFFF0000)) << 32)


def pmaddwd(dst: int, src: int) -> int:
    """Multiply signed words, add adjacent pairs into two dwords.

    The only sum that does not fit is 2 * (-0x8000 * -0x8000) = 2**31, which wraps to
    0x80000000 (there is no saturation).
    """
    a0, a1, a2, a3, b0, b1, b2, b3 = _S16X8.unpack((dst | src << 64).to_bytes(16, "little"))
    return (a0 * b0 + a1 * b1 & M32) | (a2 * b2 + a3 * b3 & M32) << 32


# --- packs --------------------------------------------------------------------------------


def _saturation_table(lo: int, hi: int) -> bytes:
    """Byte for each 16-bit pattern (indexed unsigned): the signed word clamped to lo..hi."""
    return bytes(min(max((u ^ 0x8000) - 0x8000, lo), hi) & 0xFF for u in range(1 << 16))


_WORD_TO_SIGNED_BYTE = _saturation_table(-0x80, 0x7F)
_WORD_TO_UNSIGNED_BYTE = _saturation_table(0, 0xFF)


def _pack_words(table: bytes, dst: int, src: int) -> int:
    w0, w1, w2, w3, w4, w5, w6, w7 = _U16X8.unpack((dst | src << 64).to_bytes(16, "little"))
    return int.from_bytes(bytes((table[w0], table[w1], table[w2], table[w3],
                                 table[w4], table[w5], table[w6], table[w7])), "little")


def packsswb(dst: int, src: int) -> int:
    """Signed words to signed bytes with saturation; dst's 4 words fill the low 4 bytes."""
    return _pack_words(_WORD_TO_SIGNED_BYTE, dst, src)


def packuswb(dst: int, src: int) -> int:
    """Signed words to unsigned bytes with saturation (negative words give 0, not 0xff);
    dst's 4 words fill the low 4 bytes."""
    return _pack_words(_WORD_TO_UNSIGNED_BYTE, dst, src)


def _clamp16(value: int) -> int:
    return -0x8000 if value < -0x8000 else 0x7FFF if value > 0x7FFF else value


def packssdw(dst: int, src: int) -> int:
    """Signed dwords to signed words with saturation; dst's 2 dwords fill the low 2 words."""
    d0, d1, s0, s1 = _S32X4.unpack((dst | src << 64).to_bytes(16, "little"))
    return int.from_bytes(_S16X4.pack(_clamp16(d0), _clamp16(d1), _clamp16(s0), _clamp16(s1)),
                          "little")


# --- unpacks ------------------------------------------------------------------------------
#
# The byte and word unpacks put the dst half they take (low or high dword) at bits 0..31 and
# the src half at bits 64..95 of one 128-bit int, spread both at once so that each 64-bit
# half holds its lanes in the even lane positions, then fold src's half down by one lane
# onto the odd positions.
# The low-half unpacks read only m32 from memory (PUNPCKLBW mm, mm/m32 in the Intel manual;
# iced-x86 agrees) and use only src's low dword, so a zero-extended dword is a valid src.

_SPREAD_WORDS = 0x0000FFFF0000FFFF_0000FFFF0000FFFF  # words 0, 1 of each half to 0, 2
_SPREAD_BYTES = 0x00FF00FF00FF00FF_00FF00FF00FF00FF  # bytes 0..3 of each half to 0, 2, 4, 6
_HIGH_DWORD = M64 ^ M32


def punpcklbw(dst: int, src: int) -> int:
    """Interleave the low 4 bytes, dst first: d0 s0 d1 s1 d2 s2 d3 s3 (byte 0 first)."""
    both = (dst & M32) | (src & M32) << 64
    both = (both | both << 16) & _SPREAD_WORDS
    both = (both | both << 8) & _SPREAD_BYTES
    return (both | both >> 56) & M64


def punpckhbw(dst: int, src: int) -> int:
    """Interleave the high 4 bytes, dst first: d4 s4 d5 s5 d6 s6 d7 s7 (byte 0 first)."""
    both = dst >> 32 | (src & _HIGH_DWORD) << 32
    both = (both | both << 16) & _SPREAD_WORDS
    both = (both | both << 8) & _SPREAD_BYTES
    return (both | both >> 56) & M64


def punpcklwd(dst: int, src: int) -> int:
    """Interleave the low 2 words, dst first: d0 s0 d1 s1 (word 0 first)."""
    both = (dst & M32) | (src & M32) << 64
    both = (both | both << 16) & _SPREAD_WORDS
    return (both | both >> 48) & M64


def punpckhwd(dst: int, src: int) -> int:
    """Interleave the high 2 words, dst first: d2 s2 d3 s3 (word 0 first)."""
    both = dst >> 32 | (src & _HIGH_DWORD) << 32
    both = (both | both << 16) & _SPREAD_WORDS
    return (both | both >> 48) & M64


def punpckldq(dst: int, src: int) -> int:
    """dst's low dword, then src's low dword."""
    return (dst & M32) | (src & M32) << 32


def punpckhdq(dst: int, src: int) -> int:
    """dst's high dword, then src's high dword."""
    return dst >> 32 | (src & _HIGH_DWORD)


# --- shifts -------------------------------------------------------------------------------
#
# A whole-register shift moves bits across lane borders; a per-count mask, precomputed for
# every count below the lane width, clears the bits that crossed.


def _make_psll(width: int, name: str) -> MmxOp:
    ones, _, _, lane_max = _lane_constants(width)
    keep = tuple(((lane_max << n) & lane_max) * ones for n in range(width))

    def op(dst: int, count: int) -> int:
        if count >= width:
            return 0
        return (dst << count) & keep[count]

    return _named(op, name, f"Shift {width}-bit lanes left; counts >= {width} give 0.")


def _make_psrl(width: int, name: str) -> MmxOp:
    ones, _, _, lane_max = _lane_constants(width)
    keep = tuple((lane_max >> n) * ones for n in range(width))

    def op(dst: int, count: int) -> int:
        if count >= width:
            return 0
        return (dst >> count) & keep[count]

    return _named(op, name, f"Shift {width}-bit lanes right, filling with 0; counts >= {width} "
                            "give 0.")


def _make_psra(width: int, name: str) -> MmxOp:
    ones, _, _, lane_max = _lane_constants(width)
    keep = tuple((lane_max >> n) * ones for n in range(width))
    fill = tuple(lane_max ^ (lane_max >> n) for n in range(width))  # a lane's top n bits

    def op(dst: int, count: int) -> int:
        if count >= width:
            count = width - 1
        negative = (dst >> (width - 1)) & ones
        return ((dst >> count) & keep[count]) | negative * fill[count]

    return _named(op, name, f"Shift signed {width}-bit lanes right, filling with the sign bit; "
                            f"counts >= {width} act as {width - 1} (every bit becomes the sign).")


psllw = _make_psll(16, "psllw")
pslld = _make_psll(32, "pslld")
psllq = _make_psll(64, "psllq")
psrlw = _make_psrl(16, "psrlw")
psrld = _make_psrl(32, "psrld")
psrlq = _make_psrl(64, "psrlq")
psraw = _make_psra(16, "psraw")
psrad = _make_psra(32, "psrad")


# --- moves --------------------------------------------------------------------------------


def movd(dst: int, src: int) -> int:
    """The low dword of src, zero-extended: MOVD mm, r32/m32 clears the high dword, and
    MOVD r32/m32, mm takes mm's low dword. (A MOVD to m32 writes only 4 bytes.)"""
    return src & M32


def movq(dst: int, src: int) -> int:
    """src unchanged."""
    return src


# --- tables -------------------------------------------------------------------------------

MMX_SHIFTS = frozenset({"psllw", "pslld", "psllq", "psrlw", "psrld", "psrlq", "psraw", "psrad"})

MMX_OPS: dict[str, MmxOp] = {
    op.__name__: op
    for op in (
        packsswb, packssdw, packuswb,
        paddb, paddw, paddd, paddsb, paddsw, paddusb, paddusw,
        psubb, psubw, psubd, psubsb, psubsw, psubusb, psubusw,
        pand, pandn, por, pxor,
        pcmpeqb, pcmpeqw, pcmpeqd, pcmpgtb, pcmpgtw, pcmpgtd,
        pmaddwd, pmulhw, pmullw,
        punpckhbw, punpckhwd, punpckhdq, punpcklbw, punpcklwd, punpckldq,
        psllw, pslld, psllq, psrlw, psrld, psrlq, psraw, psrad,
    )
}
