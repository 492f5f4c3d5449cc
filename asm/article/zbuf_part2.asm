; zbuf_part2.asm -- runs the article's Z-buffer Section #2 (four pixels per pass) over a
; span of n_groups groups of four pixels.
;
; Computes  for each group g = 0 .. n_groups-1 (pixels 4g .. 4g+3 of the span): the new
;           Z of each pixel is the integer part of its 16.16 Z (PSRAD 16, PACKSSDW),
;           taken from low_z/high_z, which step by z_inc after every group; where the old
;           Z-buffer word is greater (signed), the pixel's colour is written to the screen
;           and its new Z to the Z-buffer, as 64-bit merges of four pixels.
; Entry     zbuf_part2 (NEAR, no arguments; returns with RET)
; Inputs    low_z, high_z, z_inc  DQ  as section #1 leaves them (zbuf_part1.asm computes
;                 them); the defaults are section #1's output for z_start = 16.0, dz = 0.5
;           n_groups  DD  number of groups of four, 0 .. MAXPIX/4 (0 does nothing)
;           x0        DD  first pixel of the span within screen and zbuf, 0 .. 3; x0 <> 0
;                 makes every 64-bit access unaligned (article, "Programmer dilemmas" #1)
;           colors    DW  the span's new colours, pixel i at colors[2*i] (the
;                 "temporary scanline"); read as qwords, four per group
;           screen    DW  the screen row, pixel i of the span at screen[2*(x0+i)]
;           zbuf      DW  the Z-buffer row, laid out like screen (default 7FFFh = far)
; Outputs   screen, zbuf  updated in place
;           low_z, high_z  advanced by n_groups * z_inc
;           z_buffer  DD  OFFSET zbuf + 2*x0 + 8*n_groups (section #2's pointer)
; Registers the caller sets none: the wrapper points EDI at the group's screen pixels and
;           loads MM1 with its four colours before each pass, as section #2 expects.
;           Preserves EBX, ESI, EDI; clobbers EAX, ECX, MM0-MM4; ends with EMMS.
; Report    region zbuf_section2 = the article's code alone, once per group.

.586
.MMX
.MODEL FLAT

PUBLIC zbuf_part2

MAXPIX = 256                    ; pixels per buffer

.DATA
; The qwords and word buffers come first and are multiples of 8 bytes long, so each
; starts 8-byte aligned (no ALIGN 8: FLAT's _DATA is only DWORD-aligned in MASM 6.11).
high_z      DQ  0011800000110000h   ; | 17.5 | 17.0 |
low_z       DQ  0010800000100000h   ; | 16.5 | 16.0 |
z_inc       DQ  0002000000020000h   ; |  2.0 |  2.0 |
colors      DW  MAXPIX DUP(0)
screen      DW  (MAXPIX + 4) DUP(0)   ; + 4: room for x0 <= 3
zbuf        DW  (MAXPIX + 4) DUP(7FFFh)
z_buffer    DD  ?                   ; section #2's Z-buffer pointer (set here)
n_groups    DD  4
x0          DD  0

.CODE
zbuf_part2 PROC NEAR
        push  ebx
        push  edi
        mov   eax, x0
        add   eax, eax              ; EAX = 2*x0, byte offset of the span
        mov   edi, OFFSET screen
        add   edi, eax              ; EDI = first screen pixel of the span
        mov   ecx, OFFSET zbuf
        add   ecx, eax
        mov   z_buffer, ecx         ; z_buffer = first Z-buffer word of the span
        mov   ebx, OFFSET colors    ; EBX = colours of the current group
        mov   ecx, n_groups         ; ECX = groups left (section #2 leaves ECX alone)
        test  ecx, ecx
        jz    part2_done
part2_group:
        movq  mm1, [ebx]            ; MM1 = the group's four colours
; PMMX-BEGIN zbuf_section2
INCLUDE zbuf_section2.inc
; PMMX-END
        add   edi, 8                ; next four screen pixels
        add   ebx, 8                ; next four colours
        dec   ecx
        jnz   part2_group
part2_done:
        pop   edi
        pop   ebx
        emms
        ret
zbuf_part2 ENDP

END
