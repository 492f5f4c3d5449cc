"""Twins of the quadratic perspective set-up (`asm/kernels/perspective_setup.asm`), Tables 1-3.

The article's quadratic approximation steps the texel coordinate U along a scanline with a
step DU that itself steps by DDU (and V likewise). Table 1: with u, du, ddu at pixel 0,

    U_n  = u + n*du + n(n-1)/2 * ddu,      DU_n = du + n*ddu.

Four pixels are drawn per iteration and only pixels 1 and 3 are tracked (Table 2), so
iteration k holds pixels 4k+1 and 4k+3; per iteration U += DU, DU += DDU (PADDD), where
the set-up is U = [u+du, u+3du+3ddu], DU = [4du+10ddu, 4du+18ddu] (Table 3) and
DDU = [16ddu, 16ddu].

Fixed point: 10.22 in 32-bit dwords (`ONE` = 2**22 is 1.0 texel). The asm's ADD/SHL set-up
and its PADDD updates wrap mod 2**32, and so do the functions here (they compute in uint32
and return int32). `*_exact` functions give the float64 values of the same formulas for
measuring the fixed-point error.

Pairs are returned as columns [pixel 4k+1, pixel 4k+3]. In the MMX registers (and so in
each QWORD of `uv_out`) pixel 4k+1 is the HIGH dword and pixel 4k+3 the LOW dword, as the
article's diagrams draw them; `register_qword` and `uv_out` give that layout.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

FRAC_BITS = 22
ONE = 1 << FRAC_BITS  # 1.0 in 10.22
MASK32 = 0xFFFFFFFF


def to_fixed(x) -> np.ndarray:
    """Float texels -> 10.22 (round to nearest), wrapped to int32."""
    r = np.rint(np.asarray(x, dtype=np.float64) * ONE).astype(np.int64)
    return (r & MASK32).astype(np.uint32).view(np.int32)


def from_fixed(a) -> np.ndarray:
    """10.22 (int32) -> float texels."""
    return np.asarray(a, dtype=np.int32).astype(np.float64) / ONE


def _u32(x) -> np.uint32:
    return np.uint32(int(x) & MASK32)


def per_pixel(u: int, du: int, ddu: int, n_pixels: int) -> tuple[np.ndarray, np.ndarray]:
    """Table 1 by its rule, pixel after pixel: (U_n, DU_n) for n = 0 .. n_pixels-1.

    "For each U update, you add the current U value to the previous DU value. For each DU
    update, add DDU to the previous DU value." 10.22, wrapping; int32 arrays.
    """
    uu = np.zeros(n_pixels, dtype=np.uint32)
    dd = np.zeros(n_pixels, dtype=np.uint32)
    cur_u = np.array([_u32(u)], dtype=np.uint32)  # 1-element arrays wrap silently
    cur_du = np.array([_u32(du)], dtype=np.uint32)
    step = np.array([_u32(ddu)], dtype=np.uint32)
    for n in range(n_pixels):
        uu[n], dd[n] = cur_u[0], cur_du[0]
        cur_u = cur_u + cur_du
        cur_du = cur_du + step
    return uu.view(np.int32), dd.view(np.int32)


def per_pixel_exact(u: float, du: float, ddu: float, n_pixels: int) -> tuple[np.ndarray, ...]:
    """Table 1's closed forms in float64: (U_n, DU_n) for n = 0 .. n_pixels-1."""
    n = np.arange(n_pixels, dtype=np.float64)
    return u + n * du + n * (n - 1) / 2 * ddu, du + n * ddu


class PairSetup(NamedTuple):
    """The set-up registers, each an int32 pair [pixel 1, pixel 3]."""

    u: np.ndarray  # [u + du, u + 3du + 3ddu]
    du: np.ndarray  # [4du + 10ddu, 4du + 18ddu]
    ddu: np.ndarray  # [16ddu, 16ddu]


def pair_setup(u: int, du: int, ddu: int) -> PairSetup:
    """The set-up of `perspective_setup.asm` for one axis (its ADD/SHL steps, wrapping)."""
    a, d, dd = (int(x) for x in (u, du, ddu))
    u1 = a + d
    u3 = u1 + 2 * d + 3 * dd
    du1 = 4 * d + 10 * dd
    du3 = du1 + 8 * dd

    def pair(x: int, y: int) -> np.ndarray:
        return np.array([x & MASK32, y & MASK32], dtype=np.uint32).view(np.int32)

    return PairSetup(u=pair(u1, u3), du=pair(du1, du3), ddu=pair(16 * dd, 16 * dd))


def register_qword(pair: np.ndarray) -> int:
    """The 64-bit MMX register holding `pair` = [pixel 1, pixel 3]: pixel 1 high, 3 low."""
    p = np.asarray(pair, dtype=np.int32).view(np.uint32)
    return int(p[1]) | (int(p[0]) << 32)


def pair_pixels(n_iter: int) -> np.ndarray:
    """The pixel numbers iteration k tracks: [[4k+1, 4k+3] for k < n_iter]."""
    k = np.arange(n_iter)[:, None]
    return 4 * k + np.array([1, 3])


def pair_sequence(u: int, du: int, ddu: int, n_iter: int) -> tuple[np.ndarray, np.ndarray]:
    """(U, DU) of each loop iteration before its update, int32 arrays (n_iter, 2).

    Row k is what iteration k stores: columns [pixel 4k+1, pixel 4k+3]. Mirrors the loop:
    store; U += DU (PADDD); DU += DDU (PADDD); 10.22, wrapping.
    """
    s = pair_setup(u, du, ddu)
    cur_u, cur_du, step = (x.view(np.uint32).copy() for x in (s.u, s.du, s.ddu))
    out_u = np.zeros((n_iter, 2), dtype=np.uint32)
    out_du = np.zeros((n_iter, 2), dtype=np.uint32)
    for k in range(n_iter):
        out_u[k], out_du[k] = cur_u, cur_du
        cur_u = cur_u + cur_du
        cur_du = cur_du + step
    return out_u.view(np.int32), out_du.view(np.int32)


def pair_sequence_exact(u: float, du: float, ddu: float, n_iter: int) -> np.ndarray:
    """Float64 U of pixels 4k+1 and 4k+3 from Table 1's closed form, shape (n_iter, 2)."""
    n = pair_pixels(n_iter).astype(np.float64)
    return u + n * du + n * (n - 1) / 2 * ddu


def uv_out(u: int, v: int, du: int, dv: int, ddu: int, ddv: int, n_iter: int) -> np.ndarray:
    """The `uv_out DQ` buffer `perspective_setup.asm` writes: uint64, 2 per iteration.

    uv_out[2k] = U and uv_out[2k+1] = V of iteration k, pixel 4k+1 in the high dword.
    """
    us, _ = pair_sequence(u, du, ddu, n_iter)
    vs, _ = pair_sequence(v, dv, ddv, n_iter)
    out = np.zeros(2 * n_iter, dtype=np.uint64)
    for k in range(n_iter):
        out[2 * k] = register_qword(us[k])
        out[2 * k + 1] = register_qword(vs[k])
    return out
