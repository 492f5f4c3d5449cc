"""16-bit pixels to pictures: RGB565/555 decoding, PNG files, amplified difference images.

Decoding widens each channel by bit replication (a 5-bit 31 becomes 255), the usual
expansion, so the PNG shows the 16-bit codes the asm wrote and nothing else.
"""

from __future__ import annotations

import os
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


def image_format(path: str | Path) -> str:
    """The Pillow format that the file's extension names (PNG for .png, JPEG for .jpg …);
    an extension Pillow cannot write is the user's error, not a PNG under another name."""
    suffix = Path(path).suffix.lower()
    format_ = Image.registered_extensions().get(suffix)
    if format_ is None or format_ not in Image.SAVE:
        what = f"extension {suffix!r}" if suffix else "no extension"
        raise PentsimError(f"{path}: {what} names no image format pentsim can write",
                           "use .png (or .bmp, .tif, .jpg, .webp …)")
    return format_


def check_writable(path: str | Path) -> None:
    """Fail before the work, not after it: the file's folder must exist and take files,
    the file must not be a folder, and its extension must name an image format."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise PentsimError(f"cannot write {path}: it is a directory")
    if not folder.is_dir():
        raise PentsimError(f"cannot write {path}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise PentsimError(f"cannot write {path}: the folder {folder} is not writable")
    image_format(p)


def write_image(path: str | Path, rgb: np.ndarray) -> None:
    """Save (H, W, 3) uint8 in the format of the file's extension (PNG for .png); an
    unwritable path is the user's error."""
    format_ = image_format(path)
    try:
        Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8)).save(Path(path),
                                                                        format=format_)
    except OSError as e:
        raise PentsimError(f"cannot write {path}: {e.strerror or e}") from None


def from_channels(codes: np.ndarray, fmt: str) -> np.ndarray:
    """16-bit pixels from channel codes (..., 3), the inverse of `channels`."""
    c = np.asarray(codes, dtype=np.int64)
    word = sum(c[..., i] << shift for i, (shift, _) in enumerate(LAYOUT[fmt]))
    return np.asarray(word, dtype=np.uint16)
