; zbuf_part1.asm -- runs the article's Z-buffer Section #1 (initialization) as a PROC.
;
; Computes  the three 64-bit variables the four-pixel loop steps with, from the 16.16
;           fixed-point Z of the first pixel and the Z step per pixel:
;             low_z  = | z_start + 1dz | z_start       |   (high dword | low dword)
;             high_z = | z_start + 3dz | z_start + 2dz |
;             z_inc  = | 4dz           | 4dz           |   (all sums wrap mod 2^32)
; Entry     zbuf_part1 (NEAR, no arguments; returns with RET)
; Inputs    z_start  DD  16.16 Z of the first pixel     (default 16.0)
;           dz       DD  16.16 Z step per pixel         (default 0.5)
; Outputs   low_z, high_z, z_inc  DQ
; Registers the caller sets none. Clobbers MM0 and MM2; ends with EMMS.
; Report    region zbuf_section1 = the article's code alone.

.586
.MMX
.MODEL FLAT

PUBLIC zbuf_part1

.DATA
; The qwords come first so they are 8-byte aligned at the start of the data (no
; ALIGN 8: FLAT's _DATA segment is only DWORD-aligned in MASM 6.11).
high_z      DQ  ?
low_z       DQ  ?
z_inc       DQ  ?
z_start     DD  00100000h
dz          DD  00008000h

.CODE
zbuf_part1 PROC NEAR
; PMMX-BEGIN zbuf_section1
INCLUDE zbuf_section1.inc
; PMMX-END
        emms
        ret
zbuf_part1 ENDP

END
