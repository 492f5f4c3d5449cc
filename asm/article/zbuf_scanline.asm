; zbuf_scanline.asm -- one Z-buffered scanline with the article's Z-buffer integration
; template, as the article lays it out: Section #1 once, Section #2 once per group of
; four pixels, then Sections #3 and #4 for the one to three pixels left over.
;
; Computes  for the n_pixels pixels of a span (pixel i at Z = z_start + i*dz, 16.16,
;           wrapping mod 2^32): where the integer part of the new Z is less (signed)
;           than the old Z-buffer word, screen = colour and Z-buffer = new Z.
;           Groups of four take their Z per pixel; the n_pixels mod 4 end pixels all take
;           the Z of the first end pixel, z_start + 4*(n_pixels/4)*dz (section #4
;           does not step Z; article, "Programmer dilemmas" #2).
; Entry     zbuf_scanline (NEAR, no arguments; returns with RET)
; Inputs    z_start   DD  16.16 Z of the first pixel        (default 16.0)
;           dz        DD  16.16 Z step per pixel            (default 0.5)
;           n_pixels  DD  span length, 0 .. MAXPIX          (default 15: 3 groups + 3)
;           x0        DD  first pixel of the span within screen and zbuf, 0 .. 3; x0 <> 0
;                 makes every 64-bit access unaligned (article, "Programmer dilemmas" #1)
;           colors    DW  the span's new colours, pixel i at colors[2*i] (the
;                 "temporary scanline"); read as qwords, so up to 3 words past the
;                 last pixel are read (the buffer has room)
;           screen    DW  the screen row, pixel i of the span at screen[2*(x0+i)]
;           zbuf      DW  the Z-buffer row, laid out like screen (default 7FFFh = far)
; Outputs   screen, zbuf  updated in place
;           high_z, low_z, z_inc, z_buffer  as the sections leave them
; Registers the caller sets none: the wrapper sets EDI (screen pointer) and MM1 (four
;           colours) before each section #2 pass, and EDX (end pixel count), MM3 (end
;           colours) before section #3/#4. Preserves EBX, ESI, EDI; clobbers EAX, ECX,
;           EDX, MM0-MM4; ends with EMMS.
; Report    regions zbuf_section1, zbuf_section2 (once per group), zbuf_section3 and
;           zbuf_section4 = the article's code alone.

.586
.MMX
.MODEL FLAT

PUBLIC zbuf_scanline

MAXPIX = 256                    ; pixels per buffer

.DATA
; The qwords and word buffers come first and are multiples of 8 bytes long, so each
; starts 8-byte aligned (no ALIGN 8: FLAT's _DATA is only DWORD-aligned in MASM 6.11).
high_z      DQ  ?
low_z       DQ  ?
z_inc       DQ  ?
colors      DW  (MAXPIX + 4) DUP(0)     ; + 4: the last qword read may pass the span
screen      DW  (MAXPIX + 4) DUP(0)     ; + 4: room for x0 <= 3
zbuf        DW  (MAXPIX + 4) DUP(7FFFh)
z_buffer    DD  ?                       ; the sections' Z-buffer pointer (set here)
z_start     DD  00100000h
dz          DD  00008000h
n_pixels    DD  15
x0          DD  0

.CODE
zbuf_scanline PROC NEAR
        push  ebx
        push  esi
        push  edi
; PMMX-BEGIN zbuf_section1
INCLUDE zbuf_section1.inc
; PMMX-END
        mov   eax, x0
        add   eax, eax              ; EAX = 2*x0, byte offset of the span
        mov   edi, OFFSET screen
        add   edi, eax              ; EDI = first screen pixel of the span
        mov   ecx, OFFSET zbuf
        add   ecx, eax
        mov   z_buffer, ecx         ; z_buffer = first Z-buffer word of the span
        mov   ebx, OFFSET colors    ; EBX = colours of the current group
        mov   ecx, n_pixels
        shr   ecx, 2                ; ECX = groups of four (section #2 leaves ECX alone)
        jz    scan_end_pixels
scan_group:
        movq  mm1, [ebx]            ; MM1 = the group's four colours
; PMMX-BEGIN zbuf_section2
INCLUDE zbuf_section2.inc
; PMMX-END
        add   edi, 8                ; next four screen pixels
        add   ebx, 8                ; next four colours
        dec   ecx
        jnz   scan_group
scan_end_pixels:
        mov   edx, n_pixels
        and   edx, 3                ; EDX = end pixels, 0..3 (section #4's counter)
        jz    scan_done             ; none: section #4's DEC/JNZ must not start at 0
        movq  mm3, [ebx]            ; MM3 = the end pixels' colours, first in the low word
; PMMX-BEGIN zbuf_section3
INCLUDE zbuf_section3.inc
; PMMX-END
; PMMX-BEGIN zbuf_section4
INCLUDE zbuf_section4.inc
; PMMX-END
scan_done:
        pop   edi
        pop   esi
        pop   ebx
        emms
        ret
zbuf_scanline ENDP

END
