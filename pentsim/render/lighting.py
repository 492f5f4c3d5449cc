"""The article's simplified lighting (section 7) applied to rendered texture pixels.

    output = (Ka + Kds * effected) * Texture_Color,    effected = Specular * frac

with frac from the colour (effect #1: colour / 512) or from the turbulence (effect #2:
turbulence / 64), and Specular the per-vertex (N_i . L)^n interpolated over the polygon
(`pentsim.reference.lighting` defines the geometry and the float reference).

This step runs in numpy on the 16-bit output of the asm passes (the issue allows it; no
lighting listing exists), in the 8.8 fixed point a 16-bit MMX version would use:
Specular in Q8 (floor(256 s), 0..256), frac in Q9 (colour & 511) or Q6 (turbulence & 63),
effected = (Specular * frac) >> 9 or >> 6 (Q8), factor = Ka + (Kds * effected) >> 8 with
Ka = 154/256 and Kds = 307/256, then each channel code becomes min((code * factor + 128)
>> 8, its maximum): the last product is rounded (one PADDW of 128 before the PSRLW, as
the float reference rounds to the nearest code), the other shifts floor. The exact
twin's pixels go through this same function, so the asm-vs-twin comparison is unaffected;
against the ideal it adds the fixed point's error to the texture's.
"""

from __future__ import annotations

import numpy as np

from pentsim.reference import lighting as ref
from pentsim.render.image import channel_max, channels, from_channels

ONE = 256  # Q8
KA_Q8 = round(ref.KA * ONE)
KDS_Q8 = round(ref.KDS * ONE)
FRAC_BITS = {1: 9, 2: 6}  # effect -> bits of frac (colour / 512, turbulence / 64)


def specular_q8(width: int, height: int) -> np.ndarray:
    return np.floor(ONE * ref.specular(width, height)).astype(np.int64)


def fraction_fixed(effect: int, colour: np.ndarray, turbulence: np.ndarray) -> np.ndarray:
    """frac in Q9 (effect #1) or Q6 (effect #2): the low bits of the colour or turbulence."""
    source = colour if effect == 1 else turbulence
    return np.asarray(source, dtype=np.int64) & ((1 << FRAC_BITS[effect]) - 1)


def apply(pixels: np.ndarray, fmt: str, effect: int, turbulence: np.ndarray | None = None,
          drawn: np.ndarray | None = None) -> np.ndarray:
    """Light the 16-bit `pixels` (height, width) with effect 1 or 2; pixels where `drawn`
    is False (the Z-buffer's background) are left alone."""
    if effect not in ref.EFFECTS:
        raise ValueError(f"lighting effect {effect}: expected 1 or 2")
    if effect == 2 and turbulence is None:
        raise ValueError("lighting effect #2 needs the turbulence of every pixel")
    h, w = pixels.shape
    frac = fraction_fixed(effect, pixels, turbulence)
    effected = (specular_q8(w, h) * frac) >> FRAC_BITS[effect]
    factor = KA_Q8 + ((KDS_Q8 * effected) >> 8)
    lit = np.minimum((channels(pixels, fmt) * factor[..., None] + ONE // 2) >> 8,
                     channel_max(fmt))
    out = from_channels(lit, fmt)
    return out if drawn is None else np.where(drawn, out, pixels).astype(np.uint16)


def apply_ideal(pixels: np.ndarray, fmt: str, effect: int, turbulence: np.ndarray,
                drawn: np.ndarray | None = None) -> np.ndarray:
    """The float reference on ideal pixels and float turbulence (rounded to codes)."""
    h, w = pixels.shape
    frac = ref.fraction(effect, pixels, turbulence)
    lit = ref.light(channels(pixels, fmt), frac, ref.specular(w, h), channel_max(fmt))
    out = from_channels(lit, fmt)
    return out if drawn is None else np.where(drawn, out, pixels).astype(np.uint16)
