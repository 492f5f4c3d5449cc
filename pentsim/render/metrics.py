"""How far one 16-bit image is from another: differing pixels, max error, PSNR.

Max error is per channel in the format's own code units (a 565 red or blue step is one
unit of 0..31, a green step one unit of 0..63), the gate that catches rare large errors
(seams, wraps, off-by-one indices) that PSNR averages away. PSNR is taken on the codes
widened to 8 bits by bit replication (`image.to_rgb888`), with data range 255, over all
three channels (reference/procedural-textures.md section 5.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pentsim.render.image import channels, to_rgb888

CHANNEL_NAMES = ("R", "G", "B")


@dataclass(frozen=True)
class Comparison:
    pixels: int
    differing: int  # pixels whose 16-bit value differs
    max_error: tuple[int, int, int]  # per channel, code units
    psnr: float  # dB; inf when the images are equal

    @property
    def differing_fraction(self) -> float:
        return self.differing / self.pixels if self.pixels else 0.0

    def summary(self) -> str:
        errors = " ".join(f"{n} {e}" for n, e in zip(CHANNEL_NAMES, self.max_error))
        psnr = "inf" if math.isinf(self.psnr) else f"{self.psnr:.2f}"
        return (f"PSNR {psnr} dB, max error {errors} (code units), "
                f"{self.differing} of {self.pixels} pixels differ "
                f"({100 * self.differing_fraction:.1f}%)")


def compare(a: np.ndarray, b: np.ndarray, fmt: str) -> Comparison:
    """Compare two images of 16-bit pixels in format `fmt` (same shape)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        raise ValueError(f"images of shapes {a.shape} and {b.shape} cannot be compared")
    codes = np.abs(channels(a, fmt) - channels(b, fmt)).reshape(-1, 3)
    max_error = tuple(int(m) for m in codes.max(axis=0)) if codes.size else (0, 0, 0)
    wide = to_rgb888(a, fmt).astype(np.float64) - to_rgb888(b, fmt).astype(np.float64)
    mse = float(np.mean(wide**2)) if wide.size else 0.0
    psnr = math.inf if mse == 0 else 10 * math.log10(255.0**2 / mse)
    return Comparison(int(a.size), int(np.count_nonzero(a != b)), max_error, psnr)
