"""Twins of SIMD_Octave (`asm/kernels/simd_octave.asm`, `octave_quad.inc`) and the float
ideal of the noise and turbulence it approximates.

Exact twin: `octave_noise` is the noise of one odd pixel, step for step as
`octave_quad.inc` computes it (the line comments name the instructions); `simd_octave`
and `simd_octave_uv` add the octaves into a turbulence buffer with the asm's even-pixel
averaging, its "pixel 0 counts its left neighbour as 0", its flooring shifts and its
wrapping PADDW. Coordinates are 10.22 in unsigned 32-bit lanes (int64 arrays).

Ideal: `noise` is the same gradient noise in float64 (same lattice, the Q14 gradients as
reals, the exact fade 3t^2 - 2t^3, no rounding), evaluated at every pixel; `turbulence`
sums |noise| / 2^o at frequency 2^o in the same Q8 units (256 = 1.0) as the buffer, with
no averaging. The difference between the two is the method's own error: fixed point,
floors, even pixels averaged, pixel 0 copied.
"""

from __future__ import annotations

import numpy as np

from pentsim.kernels.tables import GRAD_ONE, LATTICE, Tables
from pentsim.reference import lanes
from pentsim.reference.lanes import pmulhw, s16, u32

FRAC_SHIFT = 7  # 10.22 -> Q15 fraction: (U >> 7) & 7FFFh
CELL_SHIFT = 22
HALF = 0x8000  # fx - 1.0 in Q15, added with PADDW
FADE_ONE_AND_HALF = 0x6000  # 1.5 in Q14
TURB_SHIFT = 5  # Q13 noise -> Q8 turbulence at octave 0
TURB_ONE = 256


def _gradient(word: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """gradTable dword -> (gx, gy) signed words."""
    return s16(word & 0xFFFF), s16(word >> 16)


def _corner(t: Tables, k: np.ndarray, ox: np.ndarray, oy: np.ndarray) -> np.ndarray:
    """PMADDWD of gradTable[k] with the offset (ox, oy), PSRAD 16, then PACKSSDW: Q13."""
    gx, gy = _gradient(t.grad[k].astype(np.int64))
    return lanes.packssdw(lanes.pmaddwd(gx, ox, gy, oy) >> 16)


def _fade(f: np.ndarray) -> np.ndarray:
    """s = t^2 (3 - 2t) in Q14 from t in Q15, as the fade block of octave_quad.inc."""
    t2 = s16(pmulhw(f, f) << 1)  # PMULHW, PSLLW 1: t^2 in Q15
    w = s16(FADE_ONE_AND_HALF - (f >> 1))  # PSRLW 1, PSUBW: 1.5 - t in Q14
    return s16(pmulhw(t2, w) << 2)  # PMULHW, PSLLW 2


def _lerp(a: np.ndarray, b: np.ndarray, s: np.ndarray) -> np.ndarray:
    """a + (PMULHW(b - a, s) << 2), every step in 16-bit lanes."""
    return s16(a + s16(pmulhw(s16(b - a), s) << 2))


def octave_noise(t: Tables, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The Q13 noise octave_quad.inc computes at 10.22 coordinates (u, v), any shape."""
    u, v = u32(u), u32(v)
    fx = (u >> FRAC_SHIFT) & 0x7FFF  # PSRLD 7, PAND
    fy = (v >> FRAC_SHIFT) & 0x7FFF  # PSLLD 9, PAND: the same bits in the high word
    cx, cy = u >> CELL_SHIFT, v >> CELL_SHIFT  # SHR 22
    i = t.perm[cx].astype(np.int64) + cy  # MOVZX perm[X]; ADD Y
    j = t.perm[cx + 1].astype(np.int64) + cy  # MOVZX perm[X+1]; ADD Y
    fx1, fy1 = s16(fx + HALF), s16(fy + HALF)  # PADDW octOffR / octOffS
    n00 = _corner(t, i, fx, fy)
    n01 = _corner(t, i + 1, fx, fy1)
    n10 = _corner(t, j, fx1, fy)
    n11 = _corner(t, j + 1, fx1, fy1)
    sx, sy = _fade(fx), _fade(fy)
    a = _lerp(n00, n10, sx)
    b = _lerp(n01, n11, sx)
    return _lerp(a, b, sy)


def _add_octave(buf: np.ndarray, n_a: np.ndarray, n_b: np.ndarray, octave: int) -> None:
    """The tail of octave_quad.inc for all groups: |n|, the even averages, the shift, PADDW.

    `buf` has shape (..., 4 * groups); n_a, n_b the noise of pixels 4k+1, 4k+3.
    """
    abs_a, abs_b = lanes.abs16(n_a), lanes.abs16(n_b)
    h_a, h_b = lanes.psrlw(abs_a, 1), lanes.psrlw(abs_b, 1)
    h_prev = np.concatenate([np.zeros_like(h_b[..., :1]), h_b[..., :-1]], axis=-1)
    words = np.stack([h_prev + h_a, abs_a, h_a + h_b, abs_b], axis=-1)  # PADDW
    shifted = lanes.psrlw(words, TURB_SHIFT + octave)
    flat = shifted.reshape(*shifted.shape[:-2], -1)
    buf[...] = lanes.u16(buf + flat)


def simd_octave(t: Tables, u: int, v: int, du: int, dv: int, quads: int, octaves: int,
                buf: np.ndarray | None = None) -> np.ndarray:
    """SIMD_Octave(u_init, v_init, du, dv, quads, buf, num_octaves): the buffer after.

    `buf` (uint16, 4*quads words) is added to, like the asm's; None means zeros.
    """
    out = _start(buf, (4 * quads,))
    k = np.arange(quads, dtype=np.int64)
    for o in range(octaves):
        uo, vo, duo, dvo = (u32(int(x) << o) for x in (u, v, du, dv))
        u_a = u32(uo + duo + k * u32(4 * duo))
        v_a = u32(vo + dvo + k * u32(4 * dvo))
        u_b = u32(uo + 3 * duo + k * u32(4 * duo))
        v_b = u32(vo + 3 * dvo + k * u32(4 * dvo))
        _add_octave(out, octave_noise(t, u_a, v_a), octave_noise(t, u_b, v_b), o)
    return out.astype(np.uint16)


def simd_octave_uv(t: Tables, pairs_u: np.ndarray, pairs_v: np.ndarray, octaves: int,
                   buf: np.ndarray | None = None) -> np.ndarray:
    """SIMD_Octave_UV: the coordinates of pixels 4k+1, 4k+3 given as pairs (quads, 2).
    Leading axes are separate calls, each with its own buffer (spans, quads, 2) -> (spans,
    4 quads): the scene's twin computes a frame's spans in one call."""
    pu, pv = u32(pairs_u), u32(pairs_v)
    out = _start(buf, (*pu.shape[:-2], 4 * pu.shape[-2]))
    for o in range(octaves):
        n_a = octave_noise(t, u32(pu[..., 0] << o), u32(pv[..., 0] << o))
        n_b = octave_noise(t, u32(pu[..., 1] << o), u32(pv[..., 1] << o))
        _add_octave(out, n_a, n_b, o)
    return out.astype(np.uint16)


def _start(buf: np.ndarray | None, shape: tuple[int, ...]) -> np.ndarray:
    if buf is None:
        return np.zeros(shape, dtype=np.int64)
    return np.asarray(buf, dtype=np.int64).copy()


# ---- the float ideal ---------------------------------------------------------------------
def _smooth(x: np.ndarray) -> np.ndarray:
    return x * x * (3.0 - 2.0 * x)


def noise(t: Tables, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Float64 gradient noise on the same lattice, at real texel coordinates."""
    u, v = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)
    cx, cy = np.floor(u), np.floor(v)
    fx, fy = u - cx, v - cy
    ix, iy = cx.astype(np.int64) % LATTICE, cy.astype(np.int64) % LATTICE
    perm = t.lattice.perm.astype(np.int64)
    grads = t.lattice.gradients.astype(np.float64) / GRAD_ONE

    def dot(ax: np.ndarray, by: int, ox: np.ndarray, oy: np.ndarray) -> np.ndarray:
        g = grads[perm[(perm[ax % LATTICE] + iy + by) % LATTICE]]
        return g[..., 0] * ox + g[..., 1] * oy

    n00, n01 = dot(ix, 0, fx, fy), dot(ix, 1, fx, fy - 1)
    n10, n11 = dot(ix + 1, 0, fx - 1, fy), dot(ix + 1, 1, fx - 1, fy - 1)
    sx, sy = _smooth(fx), _smooth(fy)
    a = n00 + sx * (n10 - n00)
    b = n01 + sx * (n11 - n01)
    return a + sy * (b - a)


def turbulence(t: Tables, u: np.ndarray, v: np.ndarray, octaves: int) -> np.ndarray:
    """256 * sum over octaves of |noise(2^o u, 2^o v)| / 2^o: the buffer's Q8, exactly."""
    u, v = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)
    return sum(TURB_ONE * np.abs(noise(t, u * 2.0**o, v * 2.0**o)) / 2.0**o
               for o in range(octaves))
