; simd_gray.asm -- SIMD_Gray: grey pixels from the turbulence of a scanline, for the
; `noise` and `fbm` renders (the article shows these as Figures 3.1/3.2 without giving a
; routine; this one is pentsim's, built like SIMD_Marble so the same passes serve it).
;
; Computes  turbulenceBuf[p] = grayTable[min(t, 511)] for the alignPixNum words, where t
;           is the turbulence (Q8) and grayTable[t] the grey min(255, 2t) in 565 or 555
;           (pentsim/kernels/tables.py: gray_table). The clamp never acts for sums of
;           |noise| (< 2 * 181).
; Entry     SIMD_Gray (NEAR, cdecl): SIMD_Gray(alignPixNum), a multiple of 4, 0 allowed.
; Tables    grayTable DW 512, written by the harness. turbulenceBuf is passes.asm's.
; Registers preserves EBX, ESI, EDI, EBP; clobbers EAX, ECX, EDX, MM4-MM6; ends with EMMS.
; Module    INCLUDEd by passes.asm; no END here (see simd_wood.asm about EXTERN).
; Report    region gray_loop (one group of four pixels).

.586
.MMX
.MODEL FLAT

PUBLIC SIMD_Gray
EXTERN turbulenceBuf:WORD


.DATA
gray511     DQ  01FF01FF01FF01FFh   ; the last grayTable entry
grayTable   DW  512 DUP(0)

.CODE
; Arguments, from EAX after tex_enter.inc (above its four pushes and the return address).
TEX_ARGS = 20
_gray_n$ = TEX_ARGS

SIMD_Gray PROC NEAR
INCLUDE tex_enter.inc
        mov   esi, OFFSET grayTable
        mov   ecx, _gray_n$[eax]
INCLUDE tex_buffer.inc
        jz    gr_done
gr_quad:
; PMMX-BEGIN gray_loop
        movq  mm4, [edi]                ; t
        movq  mm5, mm4
        psubusw mm5, gray511
        psubw mm4, mm5                  ; min(t, 511)
INCLUDE tex_lookup.inc
        add   edi, 8
        cmp   edi, TEX_END[esp]
        jb    gr_quad
; PMMX-END
gr_done:
INCLUDE tex_leave.inc
SIMD_Gray ENDP
