"""Twins of the texture routines and passes (`asm/kernels/simd_*.asm`, `passes.asm`), and
the float ideal of the textures they approximate.

Exact twins compute the asm's bits: `wood`, `marble`, `gray` colour a turbulence buffer
from per-pixel 10.22 coordinates as the routines' INCLUDEd fragments do; `linear_coords`
and `table_coords` give those coordinates the way SIMD_Wood_Linear steps them and the way
the _UV routines average them from perspective_setup.asm's table; `scanline` is one pass
call (Listing 1 or 2, or a perspective pass) and `render` a whole `Scene`, Z-buffer
included (through `pentsim.reference.zbuffer.scanline`, the template's twin).

The ideal (`ideal_render`) takes the exact per-pixel coordinates of the scene (perspective
divided exactly), float turbulence at every pixel, R = 512 sqrt(u^2 + v^2) (or 512 |u - v|
for the linear variant, whose own formula it is), u in table entries for marble, the
same clamps of the turbulence, and the colour formulas of `pentsim.kernels.tables` at
the real-valued index; with a Z-buffer, each pixel compares its exact depth (the C
`z_buffer()` rule). So its difference from the exact twin is the method's own error.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from pentsim.kernels import tables as tab
from pentsim.reference import lanes, noise, perspective, zbuffer
from pentsim.reference.lanes import s32, u16, u32

if TYPE_CHECKING:  # annotations only: the scene module imports the texture registry,
    from pentsim.kernels.scene import Scene, Span  # which imports this module

TURB_CLAMP = 255  # min(t, 255) before the wood and marble index
R_WRAP = 0x3FF  # R mod 1024
SQRT_LAST = 2047
GRAY_LAST = 511
MARBLE_U_SHIFT, MARBLE_U_WRAP = 13, 0xFFF
R_PER_TEXEL = 512  # R is Q9
MARBLE_PER_TEXEL = 512  # u >> 13: table entries per texel

# The forms the texture registry (pentsim.kernels.registry) holds a texture's twin and
# ideal in. twin(u, v, turb, variant, tables): the colours the asm computes from per-pixel
# 10.22 coordinates and integer turbulence; ideal(u, v, turb, variant, fmt): the float
# method's colours at real coordinates (texels) and float turbulence (Q8 units).
Twin = Callable[[np.ndarray, np.ndarray, np.ndarray, str, tab.Tables], np.ndarray]
Ideal = Callable[[np.ndarray, np.ndarray, np.ndarray, str, str], np.ndarray]


# ---- coordinates --------------------------------------------------------------------------
def linear_coords(start: int, step: int, n: int) -> np.ndarray:
    """U of pixels 0..n-1 as SIMD_Wood_*/SIMD_Marble step them: start + p*step mod 2**32."""
    return u32(int(start) + np.arange(n, dtype=np.int64) * int(step))


def table_coords(pairs: np.ndarray) -> np.ndarray:
    """U of pixels 0..4q-1 from the table's (q, 2) pairs [U(4k+1), U(4k+3)] (tex_uv_u.inc).

    Even pixels: U(4k) = U(4k-1)/2 + U(4k+1)/2 and U(4k+2) = U(4k+1)/2 + U(4k+3)/2 with
    PSRAD 1 (signed, floored) and PADDD; U(-1) is taken as U(1).
    """
    odd = s32(pairs)
    a, b = odd[:, 0], odd[:, 1]
    prev = np.concatenate([a[:1], b[:-1]])
    out = np.stack([s32((prev >> 1) + (a >> 1)), a, s32((a >> 1) + (b >> 1)), b], axis=1)
    return u32(out.reshape(-1))


# ---- the colour routines ---------------------------------------------------------------------
def wood_radius(u: np.ndarray, v: np.ndarray, variant: str, t: tab.Tables) -> np.ndarray:
    """R (Q9, 0..1023) of wood_r_linear.inc or wood_r_sqrt.inc."""
    if variant == "linear":
        return (lanes.abs32(s32(u) - s32(v)) >> 13) & R_WRAP
    uq = lanes.packssdw(s32(u) >> 14)  # PSRAD 14, PACKSSDW
    vq = lanes.packssdw(s32(v) >> 14)
    q = lanes.packssdw(u32(uq * uq + vq * vq) >> 8)  # PMADDWD (wraps), PSRLD 8, PACKSSDW
    q = lanes.umin16(q, SQRT_LAST)
    return t.sqrt[q].astype(np.int64) & R_WRAP


def wood_index(r: np.ndarray, turb: np.ndarray) -> np.ndarray:
    """wood_index.inc: (10 R + 15 min(T, 255)) >> 2."""
    tc = lanes.umin16(turb, TURB_CLAMP)
    return lanes.psrlw(u16(r * 10 + tc * 15), 2)


def wood(u: np.ndarray, v: np.ndarray, turb: np.ndarray, variant: str,
         t: tab.Tables) -> np.ndarray:
    """SIMD_Wood_Linear / SIMD_Wood_Sqrt on per-pixel coordinates: the colours."""
    return t.wood[wood_index(wood_radius(u, v, variant, t), turb)]


def marble_index(u: np.ndarray, turb: np.ndarray) -> np.ndarray:
    """marble_index.inc: (2 ((U >> 13) mod 4096) + 5 min(t, 255)) >> 1."""
    uu = (u32(u) >> MARBLE_U_SHIFT) & MARBLE_U_WRAP
    tc = lanes.umin16(turb, TURB_CLAMP)
    return lanes.psrlw(u16(2 * uu + 5 * tc), 1)


def marble(u: np.ndarray, turb: np.ndarray, t: tab.Tables) -> np.ndarray:
    return t.marble[marble_index(u, turb)]


def gray(turb: np.ndarray, t: tab.Tables) -> np.ndarray:
    return t.gray[lanes.umin16(turb, GRAY_LAST)]


# The twins in the registry's form (Twin), `wood` being one already.
def marble_twin(u: np.ndarray, v: np.ndarray, turb: np.ndarray, variant: str,
                t: tab.Tables) -> np.ndarray:
    return marble(u, turb, t)


def gray_twin(u: np.ndarray, v: np.ndarray, turb: np.ndarray, variant: str,
              t: tab.Tables) -> np.ndarray:
    return gray(turb, t)


# ---- one pass call -------------------------------------------------------------------------
def align(n: int) -> int:
    """alignPixNum = (Num_Pix + 3) & 0xFFFFFFFC as an unsigned __int16."""
    return (n + 3) & 0xFFFC


def scanline_turbulence(scene: Scene, span: Span, t: tab.Tables) -> np.ndarray:
    """turbulenceBuf after SIMD_Octave[_UV] and `turbulenceBuf[0] = turbulenceBuf[1]`."""
    n = align(span.n)
    if scene.perspective:
        pu, pv = _pairs(span, n // 4)
        buf = noise.simd_octave_uv(t, pu, pv, scene.pass_octaves)
    else:
        buf = noise.simd_octave(t, span.u, span.v, span.du, span.dv, n // 4,
                                scene.pass_octaves)
    if n:
        buf[0] = buf[1]
    return buf


def _pairs(span: Span, quads: int) -> tuple[np.ndarray, np.ndarray]:
    """perspective_setup.asm's uv_out as [U(4k+1), U(4k+3)] and [V(...)] pairs."""
    pu, _ = perspective.pair_sequence(span.u, span.du, span.ddu, quads)
    pv, _ = perspective.pair_sequence(span.v, span.dv, span.ddv, quads)
    return pu.astype(np.int64), pv.astype(np.int64)


def span_coords(scene: Scene, span: Span) -> tuple[np.ndarray, np.ndarray]:
    """The per-pixel U, V the texture routine of the pass uses (alignPixNum pixels)."""
    n = align(span.n)
    if scene.perspective:
        pu, pv = _pairs(span, n // 4)
        return table_coords(pu), table_coords(pv)
    return linear_coords(span.u, span.du, n), linear_coords(span.v, span.dv, n)


def scanline(scene: Scene, span: Span, t: tab.Tables) -> np.ndarray:
    """The Num_Pix words a pass writes to the screen (before any Z-buffer merge)."""
    if align(span.n) == 0:
        return np.zeros(0, dtype=np.uint16)
    turb = scanline_turbulence(scene, span, t).astype(np.int64)
    u, v = span_coords(scene, span)
    colours = scene.kind.twin(u, v, turb, scene.variant, t)
    return colours[:span.n].astype(np.uint16)


def render(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """The whole image the asm draws for `scene`: (height, width) uint16 pixels, and the
    Z-buffer after it (the scene's initial one when there is no Z-buffer)."""
    t = tab.tables(scene.fmt)
    screen = scene.background() if scene.zbuffer else np.zeros(
        (scene.height, scene.width), dtype=np.uint16)
    zbuf = scene.initial_zbuf()
    for span in scene.spans():
        colours = scanline(scene, span, t)
        at = slice(span.x0, span.x0 + span.n)
        if scene.zbuffer:
            merged = zbuffer.scanline(span.z_start, span.dz, colours, screen[span.y, at],
                                      zbuf[span.y, at])
            screen[span.y, at], zbuf[span.y, at] = merged.screen, merged.zbuf
        else:
            screen[span.y, at] = colours
    return screen, zbuf


def render_turbulence(scene: Scene) -> np.ndarray:
    """The turbulence words (after the pixel-0 copy) of every pixel, (height, width)."""
    t = tab.tables(scene.fmt)
    out = np.zeros((scene.height, scene.width), dtype=np.uint16)
    for span in scene.spans():
        out[span.y, span.x0:span.x0 + span.n] = scanline_turbulence(scene, span, t)[:span.n]
    return out


# ---- the float ideal ---------------------------------------------------------------------
def ideal_turbulence(scene: Scene) -> np.ndarray:
    """Float turbulence (Q8 units) at every pixel's exact coordinates."""
    u, v = scene.exact_uv()
    return noise.turbulence(tab.tables(scene.fmt), u, v, scene.pass_octaves)


def ideal_texture(scene: Scene, turb: np.ndarray) -> np.ndarray:
    """The colours of the float method at the exact coordinates, given float turbulence."""
    u, v = scene.exact_uv()
    return scene.kind.ideal(u, v, turb, scene.variant, scene.fmt)


# The ideals in the registry's form (Ideal).
def wood_ideal(u: np.ndarray, v: np.ndarray, turb: np.ndarray, variant: str,
               fmt: str) -> np.ndarray:
    tc = np.minimum(turb, TURB_CLAMP)
    if variant == "linear":
        r = R_PER_TEXEL * np.abs(u - v)
    else:
        r = R_PER_TEXEL * np.hypot(u, v)
    return tab.wood_color((10.0 * r + 15.0 * tc) / 4.0, fmt)


def marble_ideal(u: np.ndarray, v: np.ndarray, turb: np.ndarray, variant: str,
                 fmt: str) -> np.ndarray:
    tc = np.minimum(turb, TURB_CLAMP)
    return tab.marble_color(MARBLE_PER_TEXEL * u + 10.0 * tc / 4.0, fmt)


def gray_ideal(u: np.ndarray, v: np.ndarray, turb: np.ndarray, variant: str,
               fmt: str) -> np.ndarray:
    return tab.gray_color(turb, fmt)


def ideal_composite(scene: Scene, colours: np.ndarray) -> np.ndarray:
    """`colours` where the exact per-pixel Z test draws them, the background elsewhere
    (all of `colours` without a Z-buffer)."""
    if not scene.zbuffer:
        return colours
    drawn = np.floor(scene.exact_z()) < scene.initial_zbuf()
    return np.where(drawn, colours, scene.background()).astype(np.uint16)


def ideal_render(scene: Scene) -> np.ndarray:
    """The ideal image: float method, exact perspective, exact per-pixel Z test."""
    return ideal_composite(scene, ideal_texture(scene, ideal_turbulence(scene)))
