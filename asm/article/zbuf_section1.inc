; zbuf_section1.inc -- Z-Buffer integration template, Section #1: initialization.
;
; Source: "Real-Time Procedural Texturing Techniques Using MMX", Barad, Atkins,
; Gerlitz & Goehring, Gamasutra, 1 May 1998, Z-Buffer integration (technique #1);
; /work/shared/article/procedural-texturing-mmx.txt lines 669-684.
; The code is the article's, verbatim. A fragment, not a program: it is INCLUDEd by
; zbuf_part1.asm and zbuf_scanline.asm, which declare the variables it uses.
;
; Reads   z_start, dz   DD  16.16 fixed point: Z of the first pixel, Z step per pixel
; Writes  low_z         DQ  | z_start + 1dz | z_start       |   (high dword | low dword)
;         high_z        DQ  | z_start + 3dz | z_start + 2dz |
;         z_inc         DQ  | 4dz           | 4dz           |
; Leaves  MM0 = high_z, MM2 = z_inc. Uses no other register. All sums wrap mod 2^32.
;
; Errata (every change from the printed text): none; the code and blank lines below
; are exactly as printed.
;
; Noted, left as printed: the register diagram printed after this code labels
; "MM1 = low_z", but the code never touches MM1; low_z exists only in memory.

MOVD        MM0, z_start
MOVD        MM2, dz
PUNPCKLDQ   MM0, MM0
PSLLQ       MM2, 32
PADDD       MM0, MM2
MOVQ        low_z, MM0


PUNPCKHDQ   MM2, MM2
PSLLD       MM2, 1
PADDD       MM0, MM2
MOVQ        high_z, MM0


PSLLD       MM2, 1
MOVQ        z_inc, MM2
