"""Frames to files: an animated GIF, an animated PNG (APNG), or a PNG contact sheet.

The frames are the RGB888 expansion of the asm's RGB565 pixels (`pentsim.render.image`).
An APNG and the contact sheet keep them exactly; a GIF has 256 colours, so its frames
share one palette made from all of them (median cut, no dithering: the same colour maps
to the same index in every frame, so nothing flickers).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from pentsim.masm.errors import PentsimError

FRAME_MS = 80  # display time of a frame: 24 frames make a two-second turn
SHEET_GAP = 2
SHEET_BACKGROUND = (24, 24, 24)
FORMATS = (".gif", ".png")


def check_path(path: str, sheet: bool) -> None:
    """A user error unless `path` ends in .gif or .png (.png only with a sheet)."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise PentsimError(f"--out {path}: write FILE.gif (animated GIF) or FILE.png "
                           "(animated PNG, or with --sheet a contact sheet)")
    if sheet and suffix != ".png":
        raise PentsimError(f"--sheet writes a PNG, not {path}", "use --out FILE.png")


def write(path: str, frames: Sequence[np.ndarray], sheet: bool = False) -> None:
    """Write `frames` ((H, W, 3) uint8 each) as the suffix of `path` says."""
    check_path(path, sheet)
    if not frames:
        raise PentsimError("no frames to write")
    if sheet:
        Image.fromarray(contact_sheet(frames)).save(path)
    elif Path(path).suffix.lower() == ".gif":
        _gif(path, frames)
    else:
        images = [Image.fromarray(f) for f in frames]
        images[0].save(path, save_all=True, append_images=images[1:], duration=FRAME_MS,
                       loop=0)


def _gif(path: str, frames: Sequence[np.ndarray]) -> None:
    strip = Image.fromarray(np.concatenate(list(frames), axis=0))
    palette = strip.quantize(colors=256, method=Image.Quantize.MEDIANCUT,
                             dither=Image.Dither.NONE)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE)
              for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=FRAME_MS,
                   loop=0, optimize=False)


def contact_sheet(frames: Sequence[np.ndarray]) -> np.ndarray:
    """The frames in a grid (about square), left to right, top to bottom."""
    h, w, _ = frames[0].shape
    cols = int(np.ceil(np.sqrt(len(frames))))
    rows = -(-len(frames) // cols)
    sheet = np.empty((rows * (h + SHEET_GAP) + SHEET_GAP, cols * (w + SHEET_GAP) + SHEET_GAP,
                      3), dtype=np.uint8)
    sheet[:] = SHEET_BACKGROUND
    for k, f in enumerate(frames):
        r, c = divmod(k, cols)
        y, x = SHEET_GAP + r * (h + SHEET_GAP), SHEET_GAP + c * (w + SHEET_GAP)
        sheet[y:y + h, x:x + w] = f
    return sheet
