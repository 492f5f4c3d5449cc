"""16-bit pixels to pictures: RGB565/555 decoding, PNG files, amplified difference images.

Decoding widens each channel by bit replication (a 5-bit 31 becomes 255), the usual
expansion, so the PNG shows the 16-bit codes the asm wrote and nothing else.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from pentsim.masm.errors import PentsimError

# (shift, bits) of red, green, blue in a 16-bit pixel
LAYOUT = {"565": ((11, 5), (5, 6), (0, 5)), "555": ((10, 5), (5, 5), (0, 5))}
DIFF_GAIN = 16  # the difference image shows |a - b| * 16 in 8-bit units, clipped


def channels(pixels: np.ndarray, fmt: str) -> np.ndarray:
    """Channel codes (..., 3) of 16-bit pixels: 0..31 or 0..63, as int64."""
    p = np.asarray(pixels, dtype=np.int64)
    return np.stack([(p >> shift) & ((1 << bits) - 1) for shift, bits in LAYOUT[fmt]],
                    axis=-1)


def channel_max(fmt: str) -> np.ndarray:
    return np.array([(1 << bits) - 1 for _, bits in LAYOUT[fmt]], dtype=np.int64)


def to_rgb888(pixels: np.ndarray, fmt: str) -> np.ndarray:
    """(..., 3) uint8 RGB by bit replication of each channel."""
    codes = channels(pixels, fmt)
    out = np.empty_like(codes)
    for c, (_, bits) in enumerate(LAYOUT[fmt]):
        x = codes[..., c]
        out[..., c] = (x << (8 - bits)) | (x >> (2 * bits - 8))
    return out.astype(np.uint8)


def difference(a: np.ndarray, b: np.ndarray, fmt: str, gain: int = DIFF_GAIN) -> np.ndarray:
    """|a - b| per channel in 8-bit units, times `gain`, clipped: black where equal."""
    d = np.abs(to_rgb888(a, fmt).astype(np.int64) - to_rgb888(b, fmt).astype(np.int64))
    return np.minimum(d * gain, 255).astype(np.uint8)


def write_png(path: str | Path, rgb: np.ndarray) -> None:
    """Save (H, W, 3) uint8 as PNG; an unwritable path is the user's error."""
    try:
        Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8)).save(Path(path), format="PNG")
    except OSError as e:
        raise PentsimError(f"cannot write {path}: {e.strerror or e}") from None


def from_channels(codes: np.ndarray, fmt: str) -> np.ndarray:
    """16-bit pixels from channel codes (..., 3), the inverse of `channels`."""
    c = np.asarray(codes, dtype=np.int64)
    word = sum(c[..., i] << shift for i, (shift, _) in enumerate(LAYOUT[fmt]))
    return np.asarray(word, dtype=np.uint16)
