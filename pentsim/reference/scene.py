"""Twin of the software thread (`asm/kernels/scene.asm`): a frame's spans, one by one.

The caller (`pentsim.scene.twin`) hands it the same hardware frame and the same spans
with the same float set-up the asm gets (`pentsim.scene.geometry`: arrays with fields y,
x0, n and the ten REAL4 `floats`), and the texture's colour twin from the registry row
(`pentsim.reference.textures.Twin`); each span is computed as the asm does, with the
reference functions of the routines the scene pass calls:

  sceneSetup      `ftol.fast_ftol` of each REAL4 (FLD / FISTP, round to nearest even)
  perspSetup      `perspective.pair_sequence` (uv_out)
  SIMD_Octave_UV  `noise.simd_octave_uv`, then pixel 0 = pixel 1
  SIMD_*_UV       `textures.table_coords`, then the colour twin (`textures.marble_twin`,
                  `textures.wood`)
  SIMD_Light      `light` below
  scanlineOut     `zbuffer.scanline` (the article's Z-buffer sections #1-#4)

`light` repeats SIMD_Light's fixed point step by step (see scene.asm's header): Q14
specular lanes stepped with wrapping 16-bit adds, frac from the colour (effect #1) or the
turbulence (#2), two PMULHWs, then each channel code times the factor, rounded, shifted
and clamped. Ka and Kds are `pentsim.reference.lighting`'s, in Q8; the harness writes
`KA_Q8` and `KDS_Q8 << 4` into the asm's lightKa and lightKds.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from pentsim.kernels import tables as tab
from pentsim.reference import ftol, lighting, noise, perspective, textures, zbuffer
from pentsim.reference.lanes import pmulhw, psrlw, s16, u16
from pentsim.reference.textures import Twin

KA_Q8 = round(lighting.KA * 256)
KDS_Q8 = round(lighting.KDS * 256)
FRAC = {1: (0x1FF, 1), 2: (0x3F, 4)}  # effect -> (mask, left shift) of frac
ROUND = 128
RED_MAX, GREEN_MAX = 31, 63


def light(colours: np.ndarray, source: np.ndarray, spec: int, dspec: int,
          effect: int) -> np.ndarray:
    """SIMD_Light on len(colours) pixels (a multiple of 4): the lit RGB565 words.

    `source` is what frac is taken from: the colours themselves (effect #1) or the
    turbulence before the texture routine (effect #2); spec, dspec are the record's
    fast_ftol'd Q14 values (signed 32-bit)."""
    mask, shift = FRAC[effect]
    c = u16(colours)
    p = np.arange(len(c), dtype=np.int64)
    spec_p = s16(int(spec) + p * int(dspec))  # LEA/SHL set-up and PADDW: mod 2^16
    frac = u16((u16(source) & mask) << shift)  # PAND, PSLLW
    effected = pmulhw(frac, spec_p)
    factor = s16(pmulhw(s16(effected << 4), KDS_Q8 << 4) + KA_Q8)  # PSLLW, PMULHW, PADDW
    out = np.zeros_like(c)
    for shift_out, bits, top in ((11, 5, RED_MAX), (5, 6, GREEN_MAX), (0, 5, RED_MAX)):
        code = psrlw(u16(c << (16 - shift_out - bits)), 16 - bits)  # PSLLW, PSRLW
        x = psrlw(u16(u16(code * factor) + ROUND), 8)  # PMULLW, PADDW, PSRLW
        x = np.where(s16(x) > top, top, x)  # PCMPGTW, POR, PAND
        out |= u16(x << shift_out)
    return out.astype(np.uint16)


def span_ints(span: np.void) -> np.ndarray:
    """sceneSetup's conversion of one span's floats: int64 values of the ten DDs."""
    return ftol.fast_ftol(span["floats"]).astype(np.int64)


def span_colours(span: np.void, colour: Twin, variant: str, octaves: int, effect: int,
                 t: tab.Tables) -> np.ndarray:
    """The Num_Pix colours a scene pass hands to scanlineOut."""
    n = int(span["n"])
    aligned = textures.align(n)
    if aligned == 0:
        return np.zeros(0, dtype=np.uint16)
    u, v, du, dv, ddu, ddv, _, _, spec, dspec = (int(x) for x in span_ints(span))
    pu, _ = perspective.pair_sequence(u, du, ddu, aligned // 4)
    pv, _ = perspective.pair_sequence(v, dv, ddv, aligned // 4)
    pu, pv = pu.astype(np.int64), pv.astype(np.int64)
    turb = noise.simd_octave_uv(t, pu, pv, octaves).astype(np.int64)
    turb[0] = turb[1]
    colours = colour(textures.table_coords(pu), textures.table_coords(pv), turb, variant, t)
    if effect:
        colours = light(colours, colours if effect == 1 else turb, spec, dspec, effect)
    return np.asarray(colours, dtype=np.uint16)[:n]


def draw_spans(spans: Iterable[np.ndarray], colour: Twin, variant: str, octaves: int,
               effect: int, screen: np.ndarray, zbuf: np.ndarray, t: tab.Tables) -> None:
    """Merge every span (one array per triangle, in drawing order) into `screen` and
    `zbuf`, in place."""
    for triangle in spans:
        for span in triangle:
            n = int(span["n"])
            colours = span_colours(span, colour, variant, octaves, effect, t)
            y, x0 = int(span["y"]), int(span["x0"])
            at = (y, slice(x0, x0 + n))
            z, dz = (int(x) for x in span_ints(span)[6:8])
            merged = zbuffer.scanline(z, dz, colours, screen[at], zbuf[at])
            screen[at], zbuf[at] = merged.screen, merged.zbuf
