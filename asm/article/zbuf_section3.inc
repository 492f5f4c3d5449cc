; zbuf_section3.inc -- Z-Buffer integration template, Section #3: set-up for the
; three or fewer pixels at the end of the scanline (run once, outside the loop).
;
; Source: "Real-Time Procedural Texturing Techniques Using MMX", Barad, Atkins,
; Gerlitz & Goehring, Gamasutra, 1 May 1998, Z-Buffer integration (technique #1);
; /work/shared/article/procedural-texturing-mmx.txt lines 770-773.
; The code is the article's, verbatim. A fragment: INCLUDEd by zbuf_part34.asm and
; zbuf_scanline.asm just before section #4.
;
; Reads   low_z     DQ  its low dword is the 16.16 Z of the first end pixel (after
;                       section #2's last pass, z_start + 4*groups*dz)
;         z_buffer  DD  pointer to the first end pixel's Z-buffer word
; Sets    CX  = that Z's integer part (ECX = low dword >> 16, logical), ESI = z_buffer.
; Clobbers MM2.
;
; Errata (every change from the printed text): none.
;
; Noted, left as printed: PSRLD (logical), where section #2 uses PSRAD (arithmetic).
; For a negative Z the upper half of ECX is 0000h instead of FFFFh, but section #4
; uses only CX, whose 16 bits are the same either way, so the result is unaffected.

MOVQ        MM2, low_z     ;We want the starting Z-Buffer value
PSRLD       MM2, 16        ;Truncate the 16 bit fractional part.
MOVD        ECX, MM2       ;Copy the Z-value to CX
MOV         ESI, z_buffer  ;ESI points to the Z-Buffer
