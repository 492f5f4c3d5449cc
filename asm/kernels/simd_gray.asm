; simd_gray.asm -- SIMD_Gray: grey pixels from the turbulence of a scanline, for the
; `noise` and `fbm` renders (the article shows these as Figures 3.1/3.2 without giving a
; routine; this one is pentsim's, built like SIMD_Marble so the same passes serve it).
; TUNED like SIMD_Marble (asm/kernels/first/simd_gray.asm is the first version): grayTable
; one colour per DWORD, the lookups of group k overlapped with the clamp of group k+1.
;
; Computes  turbulenceBuf[p] = grayTable[min(t, 511)] for the alignPixNum words, where t
;           is the turbulence (Q8) and grayTable[t] the grey min(255, 2t) in 565 or 555
;           (pentsim/kernels/tables.py: gray_table). The clamp never acts for sums of
;           |noise| (< 2 * 181).
; Entry     SIMD_Gray (NEAR, cdecl): SIMD_Gray(alignPixNum), a multiple of 4, 0 allowed.
; Tables    grayTable DD 512 (zero-extended), written by the harness. turbulenceBuf is
;           passes.asm's.
; Registers preserves EBX, ESI, EDI, EBP; clobbers EAX, ECX, EDX, MM2, MM4-MM6; ends with
;           EMMS.
; Module    INCLUDEd by passes.asm; no END here (see simd_wood.asm about EXTERN).
; Report    region gray_loop (one group of four pixels).

.586
.MMX
.MODEL FLAT

PUBLIC SIMD_Gray
EXTERN turbulenceBuf:WORD


.DATA
gray511     DQ  01FF01FF01FF01FFh   ; the last grayTable entry
grayIdx     DQ  ?                   ; the next group's four indices, for the integer pipe
grayTable   DD  512 DUP(0)

.CODE
_gray_n$ = 16                       ; above the three pushes and the return address

SIMD_Gray PROC NEAR
        push  ebx
        push  esi
        push  edi
        mov   eax, _gray_n$[esp]
        movq  mm2, gray511
        test  eax, eax
        jz    gr_done
        mov   edi, OFFSET turbulenceBuf
        lea   esi, [edi+eax*2]          ; ESI = end of the words
        sub   edi, esi                  ; EDI = -2 alignPixNum: [ESI+EDI] = this group
        movq  mm4, [esi+edi]            ; group 0: t
        movq  mm5, mm4
        psubusw mm5, mm2
        psubw mm4, mm5                  ; min(t, 511)
        movq  grayIdx, mm4
        add   edi, 8
        jz    gr_last
gr_quad:
; PMMX-BEGIN gray_loop
        mov   eax, DWORD PTR grayIdx    ; group k: i0 | i1 << 16
        mov   ecx, DWORD PTR grayIdx+4
        movq  mm4, [esi+edi]            ; group k+1: t
        mov   ebx, eax
        movq  mm5, mm4
        mov   edx, ecx
        psubusw mm5, mm2
        shr   ebx, 16
        psubw mm4, mm5                  ; min(t, 511)
        shr   edx, 16
        and   eax, 0FFFFh
        and   ecx, 0FFFFh
        mov   eax, grayTable[eax*4]
        mov   ebx, grayTable[ebx*4]
        mov   ecx, grayTable[ecx*4]
        mov   edx, grayTable[edx*4]
        shl   ebx, 16
        shl   edx, 16
        or    eax, ebx
        or    ecx, edx
        mov   [esi+edi-8], eax          ; colours of group k
        mov   [esi+edi-4], ecx
        movq  grayIdx, mm4
        add   edi, 8
        jnz   gr_quad
; PMMX-END
gr_last:
        mov   eax, DWORD PTR grayIdx    ; the last group
        mov   ecx, DWORD PTR grayIdx+4
        mov   ebx, eax
        mov   edx, ecx
        shr   ebx, 16
        and   eax, 0FFFFh
        shr   edx, 16
        and   ecx, 0FFFFh
        mov   eax, grayTable[eax*4]
        mov   ebx, grayTable[ebx*4]
        mov   ecx, grayTable[ecx*4]
        mov   edx, grayTable[edx*4]
        shl   ebx, 16
        shl   edx, 16
        or    eax, ebx
        or    ecx, edx
        mov   [esi-8], eax
        mov   [esi-4], ecx
gr_done:
        emms
        pop   edi
        pop   esi
        pop   ebx
        ret
SIMD_Gray ENDP
