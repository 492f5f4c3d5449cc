"""MMX lane arithmetic on numpy arrays, for twins that must compute the asm's exact bits.

Values are carried as int64 arrays holding what a lane holds, interpreted as the listing
interprets it at that point (a signed word, an unsigned word, a signed or unsigned dword).
Each function is one instruction's rule on one lane: wrapping adds, flooring shifts and
multiplies, saturating packs. These are written from the Intel definitions, not taken
from the simulator (`pentsim.reference` never imports it), so a twin and the asm agree
only if both are right.
"""

from __future__ import annotations

import numpy as np

M16 = 0xFFFF
M32 = 0xFFFFFFFF


def s16(x) -> np.ndarray:
    """A 16-bit lane as signed: wraps (PADDW, PSUBW, PSLLW keep the low 16 bits)."""
    return ((np.asarray(x, dtype=np.int64) + 0x8000) & M16) - 0x8000


def u16(x) -> np.ndarray:
    """A 16-bit lane as unsigned."""
    return np.asarray(x, dtype=np.int64) & M16


def s32(x) -> np.ndarray:
    """A 32-bit lane as signed (PADDD, PSUBD and PMADDWD wrap mod 2**32)."""
    return ((np.asarray(x, dtype=np.int64) + 0x80000000) & M32) - 0x80000000


def u32(x) -> np.ndarray:
    return np.asarray(x, dtype=np.int64) & M32


def pmulhw(a, b) -> np.ndarray:
    """PMULHW: the high word of the signed 32-bit product (floor of a*b / 2**16)."""
    return (s16(a) * s16(b)) >> 16


def psrlw(x, count: int) -> np.ndarray:
    """PSRLW: logical shift of the unsigned word; counts above 15 give 0."""
    return u16(x) >> count if count < 16 else np.zeros_like(u16(x))


def psubusw(a, b) -> np.ndarray:
    """PSUBUSW: unsigned subtraction saturating at 0."""
    return np.maximum(u16(a) - u16(b), 0)


def umin16(x, limit: int) -> np.ndarray:
    """min(x, limit) on unsigned words the MMX way: x - PSUBUSW(x, limit)."""
    return u16(x) - psubusw(x, limit)


def packssdw(x) -> np.ndarray:
    """PACKSSDW on one lane: the signed dword saturated to a signed word."""
    return np.clip(s32(x), -0x8000, 0x7FFF)


def pmaddwd(a0, b0, a1, b1) -> np.ndarray:
    """PMADDWD on one dword lane: a0*b0 + a1*b1 of signed words, wrapping to 32 bits."""
    return s32(s16(a0) * s16(b0) + s16(a1) * s16(b1))


def abs16(x) -> np.ndarray:
    """|x| by PSRAW 15 / PXOR / PSUBW (|-32768| stays -32768)."""
    return s16(np.abs(s16(x)))


def abs32(x) -> np.ndarray:
    """|x| of a signed dword by PSRAD 31 / PXOR / PSUBD, as an unsigned dword (|-2**31| =
    2**31)."""
    return u32(np.abs(s32(x)))
