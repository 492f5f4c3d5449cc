"""The tables the texture kernels read: one function makes each, for the asm and its twins.

The harness writes these arrays into the asm's data symbols (`sqrtTable`, `woodTable`,
`MarbleTable`, `grayTable`, `perm`, `gradTable`) and the numpy twins index the very same
arrays, so a table can never differ between the two. The colour tables are each a colour
*function* sampled at the integers (`wood_table(f) = wood_color(arange(6000), f)`); the
float ideal evaluates the same function at a real-valued index, so the palette and its
quantisation are shared and only the index computation is measured.

The article prints the table set-ups in C that its web page has garbled. Reconstructions
(every one is an operator the page dropped or mangled; no constant was changed):

* sqrtTable: ``for (i = 0; i ((2048; i++)``        -> ``i < 2048``
* woodTable: ``for (i = 0; i (6000; i++)``         -> ``i < 6000``
* woodTable 565: ``... wood_green * 255)) &; 0xF8`` -> ``& 0xF8``
* woodTable 565: ``(red (( 8)``                   -> ``(red << 8)``
* woodTable 565: ``(green ((3 )``                 -> ``(green << 3)``
* woodTable 565/555: ``(blue ) 3)``               -> ``(blue >> 3)``
* woodTable 555: ``... wood_green * 255)) 0xF8``  -> ``& 0xF8``
* woodTable 555: ``(red (( 7)``, ``(green (( 2 )`` -> ``(red << 7)``, ``(green << 2)``
* woodTable: ``blue`` is used but never assigned in the printed code; the evident line
  ``blue = ((long)(wood_blue * 255)) & 0xF8`` (as for red, and as MarbleTable does) is
  supplied.
* MarbleTable 565/555: ``(blue > 3)``             -> ``(blue >> 3)``

Kept as printed: the 565 branch of woodTable masks green with 0xF8, not 0xFC (the line
before the `if` computes an 0xFC green that both branches overwrite), so bit 5 of a 565
wood colour is always 0. The C mixes float and double; this module evaluates in float64.

`grayTable` is pentsim's own (the `noise`/`fbm` renders): grey level min(255, 2t) for a
turbulence t in its Q8 units, encoded like the other tables.

The lattice: `perm` is a permutation of 0..255 and `gradients` 256 unit vectors in Q14,
both drawn from numpy's PCG64 with a fixed seed (tables are data the harness ships; no
C library `rand()` is reproduced). `perm_table` and `grad_table` are the layouts the asm
indexes without masking (see `asm/kernels/simd_octave.asm`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from pentsim.masm.program import Program

FORMATS = ("565", "555")
SQRT_ENTRIES = 2048
WOOD_ENTRIES = 6000
MARBLE_ENTRIES = 5000
GRAY_ENTRIES = 512
LATTICE = 256  # the lattice wraps every 256 cells on each axis
PERM_ENTRIES = 1032  # perm[X], perm[X+1] for X = U >> 22 in 0..1023; padded to 8 bytes
GRAD_ENTRIES = 1280  # gradTable[i + Y + 1] for i <= 255, Y <= 1023
GRAD_ONE = 1 << 14  # gradients are Q14: 16384 is 1.0
SEED = 19980501  # the article's publication date


def _check_format(fmt: str) -> None:
    if fmt not in FORMATS:
        raise ValueError(f"pixel format {fmt!r}: expected one of {', '.join(FORMATS)}")


def pack_rgb(red, green, blue, fmt: str) -> np.ndarray:
    """The article's packing of 8-bit components (already masked) into 565 or 555."""
    _check_format(fmt)
    r, g, b = (np.asarray(c, dtype=np.int64) for c in (red, green, blue))
    if fmt == "565":
        word = (r << 8) | (g << 3) | (b >> 3)
    else:
        word = (r << 7) | (g << 2) | (b >> 3)
    return word.astype(np.uint16)


def sqrt_table() -> np.ndarray:
    """sqrtTable[i] = floor(sqrt(i << 10)) = floor(32 sqrt(i)), i < 2048 (uint16)."""
    i = np.arange(SQRT_ENTRIES, dtype=np.float64)
    return np.floor(np.sqrt(i * 1024.0)).astype(np.uint16)


def sqrt10_table(sqrt: np.ndarray) -> np.ndarray:
    """sqrt10Table[q] = 10 (sqrtTable[q] mod 1024): the tuned SIMD_Wood_Sqrt's radius
    term of the wood index, 10 R with R wrapped (asm/kernels/simd_wood.asm), folded into
    the table it reads anyway (uint16: at most 10230)."""
    return (10 * (sqrt.astype(np.int64) & 0x3FF)).astype(np.uint16)


def smoothstep(a: float, b: float, x: np.ndarray) -> np.ndarray:
    """RenderMan's smoothstep: 0 below a, 1 from b on, 3t^2 - 2t^3 between."""
    t = np.clip((x - a) / (b - a), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def wood_color(index, fmt: str) -> np.ndarray:
    """The article's woodTable formula at a (real-valued) index; one ring is 128 entries."""
    r = 4.0 * np.asarray(index, dtype=np.float64)
    r *= 1.0 / 512.0
    r -= np.floor(r)
    r = smoothstep(0.0, 0.83, r) - smoothstep(0.83, 1.0, r)
    comp_r = 1.0 - r
    wood_red = r * 0.30 * 2.0 + comp_r * 0.050 * 2.0
    wood_green = r * 0.12 * 2.0 + comp_r * 0.010 * 2.0
    wood_blue = r * 0.03 * 2.0 + comp_r * 0.005 * 2.0
    red = (wood_red * 255).astype(np.int64) & 0xF8
    green = (wood_green * 255).astype(np.int64) & 0xF8  # both branches, as printed
    blue = (wood_blue * 255).astype(np.int64) & 0xF8  # supplied: `blue` is never set
    return pack_rgb(red, green, blue, fmt)


def wood_table(fmt: str) -> np.ndarray:
    return wood_color(np.arange(WOOD_ENTRIES), fmt)


def marble_color(index, fmt: str) -> np.ndarray:
    """The article's MarbleTable formula at a (real-valued) index; 512 entries per period."""
    val = np.asarray(index, dtype=np.float64) / 256.0
    sin_val = (np.sin(val * np.pi) + 1.0) * 0.5
    red = ((0.33 + 0.66 * sin_val) * 256).astype(np.int64) & 0xF8
    blue = ((0.60 + 0.39 * sin_val) * 256).astype(np.int64) & 0xF8
    green = ((0.27 + 0.72 * sin_val) * 256).astype(np.int64) & (0xFC if fmt == "565" else 0xF8)
    return pack_rgb(red, green, blue, fmt)


def marble_table(fmt: str) -> np.ndarray:
    return marble_color(np.arange(MARBLE_ENTRIES), fmt)


def gray_color(turbulence, fmt: str) -> np.ndarray:
    """Grey level min(255, floor(2t)) for turbulence t (Q8 units), packed like the tables."""
    level = np.minimum(np.floor(2.0 * np.asarray(turbulence, dtype=np.float64)), 255.0)
    g = np.maximum(level, 0.0).astype(np.int64)
    green = g & (0xFC if fmt == "565" else 0xF8)
    return pack_rgb(g & 0xF8, green, g & 0xF8, fmt)


def gray_table(fmt: str) -> np.ndarray:
    return gray_color(np.arange(GRAY_ENTRIES), fmt)


@dataclass(frozen=True)
class Lattice:
    """Perlin's lattice data: a permutation of 0..255 and 256 Q14 unit gradients (gx, gy)."""

    perm: np.ndarray  # uint8[256]
    gradients: np.ndarray  # int16[256, 2]


def lattice(seed: int = SEED) -> Lattice:
    rng = np.random.default_rng(seed)
    perm = rng.permutation(LATTICE).astype(np.uint8)
    angle = rng.uniform(0.0, 2.0 * np.pi, LATTICE)
    grads = np.rint(GRAD_ONE * np.stack([np.cos(angle), np.sin(angle)], axis=1))
    return Lattice(perm, grads.astype(np.int16))


def perm_table(lat: Lattice) -> np.ndarray:
    """`perm` as the asm reads it: perm[k] = P[k mod 256] for k < PERM_ENTRIES (uint8)."""
    return lat.perm[np.arange(PERM_ENTRIES) % LATTICE]


def grad_table(lat: Lattice) -> np.ndarray:
    """`gradTable[k]` = the gradient of P[k mod 256] as a dword: gx low word, gy high word."""
    g = lat.gradients[lat.perm[np.arange(GRAD_ENTRIES) % LATTICE]].astype(np.int64) & 0xFFFF
    return (g[:, 0] | (g[:, 1] << 16)).astype(np.uint32)


def grad_pairs(grad: np.ndarray) -> np.ndarray:
    """`gradPairs[k]` = gradTable[k] | gradTable[k+1] << 32: the two corners the tuned
    SIMD_Octave reads with one MOVQ, 8-aligned whatever the parity of k (gradTable's pair
    at an odd k straddles a qword: a misaligned access). The last entry's upper half
    repeats the lattice (k + 1 mod 256), as gradTable does."""
    nxt = np.concatenate([grad[1:], grad[:1]]).astype(np.uint64)
    return (grad.astype(np.uint64) | (nxt << np.uint64(32))).astype(np.uint64)


@dataclass(frozen=True)
class Tables:
    """Everything the kernels read, for one pixel format."""

    fmt: str
    sqrt: np.ndarray
    wood: np.ndarray
    marble: np.ndarray
    gray: np.ndarray
    lattice: Lattice
    perm: np.ndarray
    grad: np.ndarray

    def symbols(self) -> dict[str, np.ndarray]:
        """Data symbol of the asm -> the array the harness writes there (its values; the
        layout in memory is the listing's, see `images`)."""
        return {"sqrtTable": self.sqrt, "sqrt10Table": sqrt10_table(self.sqrt),
                "woodTable": self.wood, "MarbleTable": self.marble,
                "grayTable": self.gray, "perm": self.perm, "octPerm": self.perm,
                "gradTable": self.grad, "gradPairs": grad_pairs(self.grad)}

    def images(self, program: Program) -> dict[str, np.ndarray]:
        """The tables as `program` declares them: each symbol it defines, its entries
        zero-extended to the element size of its declaration (the first kernels declare
        `MarbleTable DW`, the tuned ones `MarbleTable DD`: one colour per DWORD, so a
        lookup is a plain 32-bit MOV). The values are the same either way; only the
        layout is the listing's choice. A declaration too small for its table, or an
        element narrower than the values, is an error here rather than a wrong image."""
        out = {}
        declared = {k.lower(): s for k, s in program.symbols.items()}
        for name, values in self.symbols().items():
            symbol = declared.get(name.lower())
            if symbol is None or symbol.kind != "data":
                continue
            width = symbol.size
            if width not in _WIDTHS or width < values.dtype.itemsize:
                raise ValueError(f"{name} is declared with {width}-byte entries; "
                                 f"its values need {values.dtype.itemsize}")
            image = values.astype(_WIDTHS[width])
            if image.nbytes > symbol.length:
                raise ValueError(f"{name} holds {symbol.length} bytes; its table needs "
                                 f"{image.nbytes}")
            out[name] = image
        return out


_WIDTHS = {1: np.uint8, 2: np.uint16, 4: np.uint32, 8: np.uint64}


@cache
def tables(fmt: str, seed: int = SEED) -> Tables:
    _check_format(fmt)
    lat = lattice(seed)
    return Tables(fmt, sqrt_table(), wood_table(fmt), marble_table(fmt), gray_table(fmt),
                  lat, perm_table(lat), grad_table(lat))
