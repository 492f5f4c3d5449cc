"""Where the repository's listings are: `asm/` of a checkout, found from the package or cwd.

The texture harness and the charts run listings that ship with pentsim's repository (the
article's code and the kernels written from it), not with an installed wheel. In a checkout
(or an editable install) they sit beside the package; otherwise `pentsim` must be run from
the repository root, or `PENTSIM_ASM` must name the `asm` folder.
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

from pentsim.masm.errors import PentsimError


@cache
def asm_root() -> Path:
    candidates = [Path(os.environ["PENTSIM_ASM"])] if os.environ.get("PENTSIM_ASM") else []
    candidates += [Path(__file__).resolve().parents[1] / "asm", Path.cwd() / "asm"]
    for folder in candidates:
        if (folder / "kernels" / "passes.asm").is_file():
            return folder
    raise PentsimError("cannot find the listings folder asm/ (looked in "
                       + ", ".join(str(c) for c in candidates) + ")",
                       "run pentsim from the repository root, or set PENTSIM_ASM=/path/to/asm")


def listing(relative: str) -> Path:
    """`asm/<relative>`, e.g. listing('article/zbuf_scanline.asm')."""
    return asm_root() / relative
