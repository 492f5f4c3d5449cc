"""Twins of the article's `fast_ftol` (`asm/article/fast_ftol.asm`) and of C's cast.

`fast_ftol` is `FLD DWORD PTR [esp+4]` then `FISTP DWORD PTR result`: the float32 argument
is loaded exactly (no rounding: every float32 is an 80-bit value), then rounded to an
integer under the control word's rounding control. With the default control word (RC =
00, round to nearest, ties to even; the precision control does not affect FISTP) that is
`np.rint`. A result outside the int32 range, an infinity or a NaN stores the "integer
indefinite" 80000000h (the invalid-operation exception is masked by default).

`c_ftol` is what a C cast `(long)f` must give: truncation toward zero (MSVC's `_ftol`
switches RC to chop around a FISTP, which is the cost `fast_ftol` avoids), with the same
integer indefinite for values whose truncation is out of range.

Both take a scalar or an array; the input is converted to float32 first, as passing a
`float` does. They return int32 (a 0-d array for a scalar input).
"""

from __future__ import annotations

import numpy as np

INDEFINITE = np.int32(-(2**31))  # 80000000h


def _store_int32(r: np.ndarray) -> np.ndarray:
    """FISTP m32 of the already-rounded values `r` (float64): out of range -> indefinite."""
    ok = np.isfinite(r) & (r >= -(2.0**31)) & (r <= 2.0**31 - 1)
    out = np.full(r.shape, INDEFINITE, dtype=np.int32)
    out[ok] = r[ok].astype(np.int32)
    return out


def fast_ftol(x) -> np.ndarray:
    """FLD m32 + FISTP m32 with the default control word: round to nearest even."""
    f = np.asarray(x, dtype=np.float32).astype(np.float64)  # exact
    with np.errstate(invalid="ignore"):
        return _store_int32(np.rint(f))


def c_ftol(x) -> np.ndarray:
    """C's float -> long conversion: truncation toward zero, indefinite if out of range."""
    f = np.asarray(x, dtype=np.float32).astype(np.float64)
    with np.errstate(invalid="ignore"):
        return _store_int32(np.trunc(f))


def fast_ftol_bits(bits) -> np.ndarray:
    """`fast_ftol` of the float32 whose bit pattern is `bits` (what the caller pushes)."""
    return fast_ftol(np.asarray(bits, dtype=np.uint32).view(np.float32))
