; zbuf_part34.asm -- runs the article's Z-buffer Sections #3 and #4: the one to three
; pixels left at the end of a scanline, drawn one at a time at a constant Z.
;
; Computes  CX = the integer part of the low dword of low_z (section #3: PSRLD 16), then
;           for each of the n_end pixels (section #4): if CX < its Z-buffer word (signed,
;           CMP/JGE) the pixel's colour goes to the screen and CX to the Z-buffer. Z is
;           not stepped between these pixels (article, "Programmer dilemmas" #2).
; Entry     zbuf_part34 (NEAR, no arguments; returns with RET)
; Inputs    low_z   DQ  its low dword is the 16.16 Z of the first end pixel; the high
;                 dword is not used (default | 16.5 | 16.0 |: section #1's output for
;                 z_start = 16.0, dz = 0.5)
;           n_end   DD  number of end pixels, 0 .. 3 (0: sections #3 and #4 are skipped,
;                 as section #4's DEC/JNZ loop would otherwise run 2^32 times)
;           x0      DD  first end pixel within screen and zbuf, 0 .. 4
;           colors  DW  the end pixels' colours, colors[0] first (loaded as one qword)
;           screen  DW  the screen row, end pixel i at screen[2*(x0+i)]
;           zbuf    DW  the Z-buffer row, laid out like screen (default 7FFFh = far)
; Outputs   screen, zbuf  updated in place
;           z_buffer DD  OFFSET zbuf + 2*x0 (set here, read by section #3, not advanced)
; Registers the caller sets none: the wrapper sets what section #4 needs, EDX = n_end
;           (the end pixel count, 1..3), EDI = screen pointer, MM3 = the packed colours
;           (first pixel in the low word), and z_buffer, which section #3 loads into ESI.
;           Preserves EBX, ESI, EDI; clobbers EAX, ECX, EDX, MM2, MM3; ends with EMMS.
; Report    regions zbuf_section3 and zbuf_section4 = the article's code alone.

.586
.MMX
.MODEL FLAT

PUBLIC zbuf_part34

.DATA
; The qwords and word buffers come first and are multiples of 8 bytes long, so each
; starts 8-byte aligned (no ALIGN 8: FLAT's _DATA is only DWORD-aligned in MASM 6.11).
low_z       DQ  0010800000100000h   ; | 16.5 | 16.0 |
colors      DW  4 DUP(0)
screen      DW  8 DUP(0)
zbuf        DW  8 DUP(7FFFh)
z_buffer    DD  ?                   ; sections #3/#4's Z-buffer pointer (set here)
n_end       DD  3
x0          DD  0

.CODE
zbuf_part34 PROC NEAR
        push  esi
        push  edi
        mov   edx, n_end            ; EDX = end pixel count (section #4's counter)
        test  edx, edx
        jz    part34_done
        mov   eax, x0
        add   eax, eax              ; EAX = 2*x0, byte offset of the first end pixel
        mov   edi, OFFSET screen
        add   edi, eax              ; EDI = screen pointer of the first end pixel
        mov   ecx, OFFSET zbuf
        add   ecx, eax
        mov   z_buffer, ecx         ; z_buffer = its Z-buffer word
        movq  mm3, QWORD PTR colors ; MM3 = colours, first end pixel in the low word
; PMMX-BEGIN zbuf_section3
INCLUDE zbuf_section3.inc
; PMMX-END
; PMMX-BEGIN zbuf_section4
INCLUDE zbuf_section4.inc
; PMMX-END
part34_done:
        pop   edi
        pop   esi
        emms
        ret
zbuf_part34 ENDP

END
