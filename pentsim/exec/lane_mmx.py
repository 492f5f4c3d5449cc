"""MMX data operations on every lane at once: numpy forms of `isa/mmx_ops.py`.

Why a second form: `mmx_ops` computes one 64-bit register as a Python int (SWAR), which is
what the scalar interpreter needs. A batch holds MMi of all N lanes as one uint64 array, and
numpy's own lane types are the MMX lane types: int16 addition wraps exactly as PADDW does,
a uint8 maximum minus the source is PSUBUSB, an int32 product shifted right by 16 is PMULHW.
So each operation here is one to four numpy calls on views of the register (`MmxRow`),
in place. Every entry is tested against its `mmx_ops` function on random and edge-case
values (tests/exec/test_lane_mmx.py), so the scalar functions stay the definition and
these are checked to agree with them bit for bit.

Conventions: `LANE_OPS[name](d, s)` binds the operation to two rows once, at decode, and
returns a closure that writes the result into d (Intel order: `psubw mm0, mm1` binds
`psubw(R[0], R[1])`). d and s are never the same row: the builder copies an aliased source
to a scratch row first, so no operation has to think about overlap. `LANE_SHIFTS[name](d)`
returns `shift(count)` where count is a Python int (an immediate) or a uint64 array, one
count per lane (from a register or memory); as in `mmx_ops`, a count of at least the lane
width gives 0 (logical) or the sign in every bit (arithmetic).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

LaneOp = Callable[["MmxRow", "MmxRow"], Callable[[], None]]


class MmxRow:
    """One MMX register of every lane, and the lane-typed views the operations use.

    `u64` is the register itself (N,), contiguous; the flat views (`i16`: 4N words, lane
    0's word 0 first) serve the element-wise operations, the 2-D ones (`w4`: (N, 4)) the
    packs and unpacks that move elements between positions.
    """

    __slots__ = ("u64", "u32", "i32", "u16", "i16", "u8", "i8", "b8", "s8", "w4", "d2",
                 "d2u", "lo32")

    def __init__(self, row: np.ndarray):
        n = len(row)
        self.u64 = row
        self.u32, self.i32 = row.view(np.uint32), row.view(np.int32)
        self.u16, self.i16 = row.view(np.uint16), row.view(np.int16)
        self.u8, self.i8 = row.view(np.uint8), row.view(np.int8)
        self.b8, self.s8 = self.u8.reshape(n, 8), self.i8.reshape(n, 8)
        self.w4 = self.i16.reshape(n, 4)
        self.d2 = self.i32.reshape(n, 2)
        self.d2u = self.u32.reshape(n, 2)
        self.lo32 = self.d2u[:, 0]  # the low dword (MOVD's), a strided view


# --- add and subtract ---------------------------------------------------------------------

def _wrapping(ufunc, field: str) -> LaneOp:
    def make(d: MmxRow, s: MmxRow) -> Callable[[], None]:
        a, b = getattr(d, field), getattr(s, field)
        return lambda: ufunc(a, b, out=a)
    return make


def _signed_saturating(ufunc, field: str, lo: int, hi: int) -> LaneOp:
    """In int32, then clamped: no int8/int16 sum or difference overflows int32."""
    def make(d: MmxRow, s: MmxRow) -> Callable[[], None]:
        a, b = getattr(d, field), getattr(s, field)

        def op() -> None:
            wide = ufunc(a, b, dtype=np.int32)
            np.maximum(wide, lo, out=wide)
            np.minimum(wide, hi, out=wide)
            np.copyto(a, wide, casting="unsafe")
        return op
    return make


def _unsigned_saturating_add(field: str) -> LaneOp:
    """d + min(s, ~d): ~d is how far d is from the lane maximum, so the sum never wraps."""
    def make(d: MmxRow, s: MmxRow) -> Callable[[], None]:
        a, b = getattr(d, field), getattr(s, field)

        def op() -> None:
            room = np.bitwise_not(a)
            np.minimum(room, b, out=room)
            np.add(a, room, out=a)
        return op
    return make


def _unsigned_saturating_sub(field: str) -> LaneOp:
    """max(d, s) - s: d - s where d >= s, else 0."""
    def make(d: MmxRow, s: MmxRow) -> Callable[[], None]:
        a, b = getattr(d, field), getattr(s, field)

        def op() -> None:
            np.maximum(a, b, out=a)
            np.subtract(a, b, out=a)
        return op
    return make


# --- compares -------------------------------------------------------------------------------

def _compare(ufunc, field: str) -> LaneOp:
    """All ones in each lane where the comparison holds: 0/1, then negated."""
    def make(d: MmxRow, s: MmxRow) -> Callable[[], None]:
        a, b = getattr(d, field), getattr(s, field)

        def op() -> None:
            np.copyto(a, ufunc(a, b))
            np.negative(a, out=a)
        return op
    return make


# --- logic ----------------------------------------------------------------------------------

def pandn(d: MmxRow, s: MmxRow) -> Callable[[], None]:
    a, b = d.u64, s.u64

    def op() -> None:
        np.bitwise_not(a, out=a)
        np.bitwise_and(a, b, out=a)
    return op


# --- multiplies -----------------------------------------------------------------------------

def pmulhw(d: MmxRow, s: MmxRow) -> Callable[[], None]:
    a, b = d.i16, s.i16

    def op() -> None:
        wide = np.multiply(a, b, dtype=np.int32)
        np.right_shift(wide, 16, out=wide)
        np.copyto(a, wide, casting="unsafe")
    return op


def pmaddwd(d: MmxRow, s: MmxRow) -> Callable[[], None]:
    """int32 products, adjacent pairs added in int32: 2 * (-0x8000)^2 wraps to 0x80000000,
    as on the CPU."""
    a, b, out = d.i16, s.i16, d.i32

    def op() -> None:
        wide = np.multiply(a, b, dtype=np.int32)
        np.add(wide[0::2], wide[1::2], out=out)
    return op


# --- packs ----------------------------------------------------------------------------------

def _pack(field: str, lo: int, hi: int, out: str) -> LaneOp:
    """d's elements into the low half of the narrower `out` lanes, s's into the high half,
    each clamped to lo..hi (d's are read before the result overwrites them)."""
    def make(d: MmxRow, s: MmxRow) -> Callable[[], None]:
        a, b, grid = getattr(d, field), getattr(s, field), getattr(d, out)
        per = grid.shape[1] // 2
        low_half, high_half = grid[:, :per], grid[:, per:]

        def op() -> None:
            low = np.maximum(a, lo)
            np.minimum(low, hi, out=low)
            high = np.maximum(b, lo)
            np.minimum(high, hi, out=high)
            low_half[...] = low.reshape(-1, per)
            high_half[...] = high.reshape(-1, per)
        return op
    return make


# --- unpacks --------------------------------------------------------------------------------

def _unpack(grid: str, half: slice) -> LaneOp:
    """Interleave one half of d's elements (first) with the same half of s's; `grid` is
    the (N, elements) view."""
    def make(d: MmxRow, s: MmxRow) -> Callable[[], None]:
        a, b = getattr(d, grid), getattr(s, grid)
        even, odd, mine, theirs = a[:, 0::2], a[:, 1::2], a[:, half], b[:, half]

        def op() -> None:
            even[...] = mine  # numpy copies through a buffer when the two overlap
            odd[...] = theirs
        return op
    return make


# --- shifts ---------------------------------------------------------------------------------

_LANES = {16: (4, "u16", "i16"), 32: (2, "u32", "i32"), 64: (1, "u64", None)}
Shift = Callable[[int | np.ndarray], None]


def _counts(count: np.ndarray, per: int, width: int, dtype) -> np.ndarray:
    """Per-lane counts, clamped to the lane width (numpy gives 0, or the sign, at the
    width), repeated for the lane's elements."""
    c = np.minimum(count, width).astype(dtype)
    return np.repeat(c, per) if per > 1 else c


def uniform(count: int | np.ndarray) -> int | np.ndarray:
    """The count as one int when every lane has the same (the usual case: a shift by a
    memory variable), else the per-lane counts."""
    if isinstance(count, int):
        return count
    first = count[0]
    return count if (count != first).any() else int(first)


def _logical_shift(ufunc, width: int) -> Callable[[MmxRow], Shift]:
    per, field, _ = _LANES[width]
    dtype = np.dtype(f"u{width // 8}")

    def make(d: MmxRow) -> Shift:
        a = getattr(d, field)

        def op(count: int | np.ndarray) -> None:
            count = uniform(count)
            if isinstance(count, int):
                if count >= width:
                    a[...] = 0
                else:
                    ufunc(a, dtype.type(count), out=a)
            else:
                ufunc(a, _counts(count, per, width, dtype), out=a)
        return op
    return make


def _arithmetic_shift(width: int) -> Callable[[MmxRow], Shift]:
    per, _, field = _LANES[width]
    dtype = np.dtype(f"i{width // 8}")

    def make(d: MmxRow) -> Shift:
        a = getattr(d, field)

        def op(count: int | np.ndarray) -> None:
            count = uniform(count)
            if isinstance(count, int):
                np.right_shift(a, dtype.type(min(count, width - 1)), out=a)
            else:
                np.right_shift(a, _counts(count, per, width - 1, dtype), out=a)
        return op
    return make


def _bitwise(ufunc) -> LaneOp:
    return _wrapping(ufunc, "u64")


LANE_OPS: dict[str, LaneOp] = {
    "paddb": _wrapping(np.add, "i8"), "paddw": _wrapping(np.add, "i16"),
    "paddd": _wrapping(np.add, "i32"),
    "psubb": _wrapping(np.subtract, "i8"), "psubw": _wrapping(np.subtract, "i16"),
    "psubd": _wrapping(np.subtract, "i32"),
    "paddsb": _signed_saturating(np.add, "i8", -0x80, 0x7F),
    "paddsw": _signed_saturating(np.add, "i16", -0x8000, 0x7FFF),
    "psubsb": _signed_saturating(np.subtract, "i8", -0x80, 0x7F),
    "psubsw": _signed_saturating(np.subtract, "i16", -0x8000, 0x7FFF),
    "paddusb": _unsigned_saturating_add("u8"), "paddusw": _unsigned_saturating_add("u16"),
    "psubusb": _unsigned_saturating_sub("u8"), "psubusw": _unsigned_saturating_sub("u16"),
    "pcmpeqb": _compare(np.equal, "i8"), "pcmpeqw": _compare(np.equal, "i16"),
    "pcmpeqd": _compare(np.equal, "i32"),
    "pcmpgtb": _compare(np.greater, "i8"), "pcmpgtw": _compare(np.greater, "i16"),
    "pcmpgtd": _compare(np.greater, "i32"),
    "pand": _bitwise(np.bitwise_and), "por": _bitwise(np.bitwise_or),
    "pxor": _bitwise(np.bitwise_xor), "pandn": pandn,
    "pmullw": _wrapping(np.multiply, "i16"), "pmulhw": pmulhw, "pmaddwd": pmaddwd,
    "packsswb": _pack("i16", -0x80, 0x7F, "s8"), "packuswb": _pack("i16", 0, 0xFF, "b8"),
    "packssdw": _pack("i32", -0x8000, 0x7FFF, "w4"),
    "punpcklbw": _unpack("b8", slice(0, 4)), "punpckhbw": _unpack("b8", slice(4, 8)),
    "punpcklwd": _unpack("w4", slice(0, 2)), "punpckhwd": _unpack("w4", slice(2, 4)),
    "punpckldq": _unpack("d2u", slice(0, 1)), "punpckhdq": _unpack("d2u", slice(1, 2)),
}

LANE_SHIFTS: dict[str, Callable[[MmxRow], Shift]] = {
    "psllw": _logical_shift(np.left_shift, 16), "pslld": _logical_shift(np.left_shift, 32),
    "psllq": _logical_shift(np.left_shift, 64),
    "psrlw": _logical_shift(np.right_shift, 16), "psrld": _logical_shift(np.right_shift, 32),
    "psrlq": _logical_shift(np.right_shift, 64),
    "psraw": _arithmetic_shift(16), "psrad": _arithmetic_shift(32),
}
