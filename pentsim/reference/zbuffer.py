"""Twins of the article's Z-buffer integration template and of its C `z_buffer()`.

The template is `asm/article/zbuf_section1.inc` .. `zbuf_section4.inc`; the docstrings
below cite the lines of those files that each step mirrors. The article's plain C
`z_buffer()` (its technique #2, "not optimized ... provided to help explain") is here as
`c_z_buffer`, the semantic ideal the template is measured against.

Numbers, as the listings hold them:

* Z is 16.16 fixed point in a 32-bit dword (integer part in the high word). All Z
  arithmetic wraps mod 2**32, as PADDD/PSLLD do.
* A Z-buffer word is a signed 16-bit integer (`signed __int16` in the C); smaller is
  nearer: a pixel is drawn when its new Z is strictly less than the old one, signed.
* A screen pixel is a 16-bit colour, never interpreted.
* The 64-bit variables `low_z`, `high_z`, `z_inc` are Python ints in [0, 2**64): the
  value of the little-endian QWORD in memory, low dword = bits 0-31.

Reconstruction of the printed C: `(z_start  16)` (twice) is `(z_start >> 16)`; the `>>`
was lost from the printed text. `long` is 32 bits and `>>` of a negative long is an
arithmetic shift (MSVC), and `z_start += dz` wraps like two's complement (signed overflow is
undefined in C; this is what the hardware and the template do).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

MASK32 = 0xFFFFFFFF


def qword(low: int, high: int) -> int:
    """The QWORD whose low dword is `low` and high dword is `high` (each taken mod 2**32)."""
    return (int(low) & MASK32) | ((int(high) & MASK32) << 32)


def dwords(q: int) -> np.ndarray:
    """The two dwords of QWORD `q` as uint32 lanes [low, high]."""
    q = int(q)
    return np.array([q & MASK32, (q >> 32) & MASK32], dtype=np.uint32)


def _qword_of(lanes: np.ndarray) -> int:
    return qword(int(lanes[0]), int(lanes[1]))


def _s32(x: int) -> int:
    x &= MASK32
    return x - (1 << 32) if x & 0x80000000 else x


class Section1(NamedTuple):
    high_z: int  # | z_start + 3dz | z_start + 2dz |
    low_z: int  # | z_start + 1dz | z_start       |
    z_inc: int  # | 4dz           | 4dz           |


def section1(z_start: int, dz: int) -> Section1:
    """Section #1 (`zbuf_section1.inc` lines 21-36): the QWORDs it stores.

    Instruction by instruction, lanes written [low, high]:
      21 MOVD MM0, z_start   -> MM0 = [z, 0]
      22 MOVD MM2, dz        -> MM2 = [d, 0]
      23 PUNPCKLDQ MM0, MM0  -> MM0 = [z, z]
      24 PSLLQ MM2, 32       -> MM2 = [0, d]
      25 PADDD MM0, MM2      -> MM0 = [z, z+d]           26: low_z
      29 PUNPCKHDQ MM2, MM2  -> MM2 = [d, d]
      30 PSLLD MM2, 1        -> MM2 = [2d, 2d]
      31 PADDD MM0, MM2      -> MM0 = [z+2d, z+3d]       32: high_z
      35 PSLLD MM2, 1        -> MM2 = [4d, 4d]           36: z_inc
    """
    z = np.uint32(int(z_start) & MASK32)
    d = np.uint32(int(dz) & MASK32)
    mm0 = np.array([z, z], dtype=np.uint32)  # 21, 23
    mm2 = np.array([0, d], dtype=np.uint32)  # 22, 24
    mm0 = mm0 + mm2  # 25
    low_z = _qword_of(mm0)  # 26
    mm2 = np.array([mm2[1], mm2[1]], dtype=np.uint32)  # 29
    mm2 = mm2 << np.uint32(1)  # 30
    mm0 = mm0 + mm2  # 31
    high_z = _qword_of(mm0)  # 32
    mm2 = mm2 << np.uint32(1)  # 35
    return Section1(high_z=high_z, low_z=low_z, z_inc=_qword_of(mm2))  # 36


def packssdw(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """PACKSSDW: two int32 lanes of each operand -> four int16, saturating, `low` first."""
    both = np.concatenate([np.asarray(low, np.int32), np.asarray(high, np.int32)])
    return np.clip(both.astype(np.int64), -32768, 32767).astype(np.int16)


def new_z(low_z: int, high_z: int) -> np.ndarray:
    """The four new Z-buffer words of a group (`zbuf_section2.inc` lines 40-44).

    PSRAD 16 of low_z and of high_z (arithmetic: the integer part, floored), then PACKSSDW
    MM4, MM2, so pixel 0 is low_z's low dword and pixel 3 high_z's high dword. After the
    shift every value is in int16 range already, so the saturation never acts.
    """
    lo = dwords(low_z).view(np.int32) >> 16  # 40-41
    hi = dwords(high_z).view(np.int32) >> 16  # 42-43
    return packssdw(lo, hi)  # 44


class Group(NamedTuple):
    new_z: np.ndarray  # int16[4], MM4 after line 44
    mask: np.ndarray  # uint16[4], MM2 after line 49: 0xFFFF where old > new (drawn)
    screen: np.ndarray  # uint16[4] written to [EDI], line 54
    zbuf: np.ndarray  # int16[4] written to [ESI], line 62
    high_z: int  # after line 68
    low_z: int  # after line 74


def section2(
    low_z: int,
    high_z: int,
    z_inc: int,
    old_z: np.ndarray,
    screen: np.ndarray,
    colors: np.ndarray,
) -> Group:
    """One pass of Section #2 (`zbuf_section2.inc` lines 35-82) over four pixels.

    `old_z` (int16[4]) is the Z-buffer at [ESI], `screen` (uint16[4]) the pixels at [EDI],
    `colors` (uint16[4]) the new colours in MM1, pixel 0 first.
      40-44  new Z = PACKSSDW(PSRAD(low_z, 16), PSRAD(high_z, 16))        (`new_z`)
      48-49  mask = PCMPGTW(old, new): 0xFFFF where old > new, signed
      50-54  screen = (colors AND mask) OR (screen AND NOT mask)
      58-62  zbuf = (new AND mask) OR (old AND NOT mask)
      66-74  high_z += z_inc, low_z += z_inc, PADDD per dword (16.16, wrapping)
      78     z_buffer += 8 (not returned; the scanline function tracks positions)
    """
    old = np.asarray(old_z).astype(np.int16)
    scr = np.asarray(screen).astype(np.uint16)
    col = np.asarray(colors).astype(np.uint16)
    nz = new_z(low_z, high_z)
    mask = np.where(old > nz, 0xFFFF, 0).astype(np.uint16)  # 48-49
    out_screen = (col & mask) | (scr & ~mask)  # 50-54
    out_z = ((nz.view(np.uint16) & mask) | (old.view(np.uint16) & ~mask)).view(np.int16)
    inc = dwords(z_inc)
    return Group(
        new_z=nz,
        mask=mask,
        screen=out_screen,
        zbuf=out_z,
        high_z=_qword_of(dwords(high_z) + inc),  # 66-68
        low_z=_qword_of(dwords(low_z) + inc),  # 72-74
    )


class EndSetup(NamedTuple):
    ecx: int  # ECX after line 24, as an unsigned 32-bit value
    cx: int  # CX, the signed 16-bit Z the end pixels are compared with


def section3(low_z: int) -> EndSetup:
    """Section #3 (`zbuf_section3.inc` lines 22-25): the Z of the end pixels.

    22-24  ECX = (low dword of low_z) >> 16, a LOGICAL shift (PSRLD), so for a negative Z
           the upper half of ECX is 0 where section #2's PSRAD would give FFFFh; CX, the
           only part section #4 uses, is the same 16 bits either way.
    25     ESI = z_buffer (the caller's position; not modelled here).
    """
    ecx = int(dwords(low_z)[0]) >> 16
    return EndSetup(ecx=ecx, cx=int(np.array(ecx & 0xFFFF, np.uint16).view(np.int16)))


def section4(
    cx: int, colors: np.ndarray, screen: np.ndarray, zbuf: np.ndarray, count: int
) -> tuple[np.ndarray, np.ndarray]:
    """Section #4 (`zbuf_section4.inc` lines 27-48): `count` end pixels at constant Z `cx`.

    `colors` is MM3 as uint16 words, first pixel first (line 44 shifts the next into the low
    word; words past the fourth are 0). For each pixel i < count:
      28-29  CMP CX, [ESI] / JGE skip_pix: skip unless cx < zbuf[i], signed
      32-36  screen[i] = colour (AX from MOVD EAX, MM3), zbuf[i] = cx
      40-41  EDI += 2, ESI += 2; 44 MM3 >>= 16; 45-48 DEC EDX / JNZ
    `count` must be >= 1, as for the listing (0 would loop 2**32 times); returns copies of
    (screen, zbuf) with the first `count` entries updated.
    """
    if count < 1:
        raise ValueError("section #4 needs a count of at least 1 (EDX = 0 loops 2**32 times)")
    words = np.zeros(max(count, 4), dtype=np.uint16)
    given = np.asarray(colors).astype(np.uint16)[:4]
    words[: len(given)] = given
    scr = np.array(screen, dtype=np.uint16)
    zb = np.array(zbuf, dtype=np.int16)
    z = np.int16(np.array(int(cx) & 0xFFFF, np.uint16).view(np.int16))
    for i in range(count):
        if z < zb[i]:  # JGE skip_pix skips when z >= zb[i]
            scr[i] = words[i]
            zb[i] = z
    return scr, zb


class Scanline(NamedTuple):
    screen: np.ndarray  # uint16[n]
    zbuf: np.ndarray  # int16[n]
    high_z: int  # as the template leaves it
    low_z: int
    z_inc: int


def scanline(
    z_start: int, dz: int, colors: np.ndarray, screen: np.ndarray, zbuf: np.ndarray
) -> Scanline:
    """A whole scanline as `asm/article/zbuf_scanline.asm` runs the template.

    n = len(colors) pixels; `screen` and `zbuf` hold (at least) the n pixels of the span.
    Section #1 once; section #2 for each of the n // 4 groups; then, if n % 4 > 0,
    section #3 and section #4 for the end pixels, all at the Z of the first end pixel
    (z_start + 4 * (n // 4) * dz). Returns copies.
    """
    col = np.asarray(colors).astype(np.uint16)
    n = len(col)
    scr = np.array(screen, dtype=np.uint16)[:n].copy()
    zb = np.array(zbuf, dtype=np.int16)[:n].copy()
    s1 = section1(z_start, dz)
    high_z, low_z = s1.high_z, s1.low_z
    for g in range(n // 4):
        at = slice(4 * g, 4 * g + 4)
        grp = section2(low_z, high_z, s1.z_inc, zb[at], scr[at], col[at])
        scr[at], zb[at] = grp.screen, grp.zbuf
        high_z, low_z = grp.high_z, grp.low_z
    tail = n % 4
    if tail:
        at = slice(n - tail, n)
        scr[at], zb[at] = section4(section3(low_z).cx, col[at], scr[at], zb[at], tail)
    return Scanline(screen=scr, zbuf=zb, high_z=high_z, low_z=low_z, z_inc=s1.z_inc)


def template_depths(z_start: int, dz: int, n: int) -> np.ndarray:
    """The int16 Z the template compares pixel i of an n-pixel scanline with.

    Per pixel in the groups, (z_start + i*dz) >> 16; constant over the end pixels.
    """
    z = np.array([_s32(int(z_start) + i * int(dz)) >> 16 for i in range(n)], dtype=np.int64)
    tail = n % 4
    if tail:
        z[n - tail :] = z[n - tail]
    return z.astype(np.int16)


def c_z_buffer(
    screen: np.ndarray,
    temp_buffer: np.ndarray,
    zbuf: np.ndarray,
    z_start: int,
    dz: int,
    num_pixels: int,
) -> tuple[np.ndarray, np.ndarray]:
    """The article's C `z_buffer()`, pixel by pixel; returns copies of (screen, zbuf).

        if ((z_start >> 16) < *z_pointer) {
            *z_pointer = (signed __int16)(z_start >> 16);
            *screen_pointer = temp_buffer[index];
        }
        z_pointer++; screen_pointer++; z_start += dz;

    Z is stepped for every pixel, including the last one to three (unlike the template).
    """
    scr = np.array(screen, dtype=np.uint16)
    zb = np.array(zbuf, dtype=np.int16)
    temp = np.asarray(temp_buffer).astype(np.uint16)
    z = _s32(int(z_start))
    for i in range(num_pixels):
        if (z >> 16) < int(zb[i]):
            zb[i] = z >> 16
            scr[i] = temp[i]
        z = _s32(z + int(dz))
    return scr, zb
