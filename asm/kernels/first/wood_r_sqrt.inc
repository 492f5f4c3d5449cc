; wood_r_sqrt.inc -- the wood's radius r = sqrt(u^2 + v^2) for four pixels, from
; sqrtTable (article section 4, step 1: "since MMX technology lacks a fast, parallel
; square root evaluation, step 1 reads the square root values from a table").
; Expects MM0-MM3 as wood_r_linear.inc.
; Does    u, v = U >> 14, V >> 14 (Q8, signed; PACKSSDW saturates beyond +-128 texels);
;         q = (u^2 + v^2) >> 8 by PMADDWD (Q16 >> 8: Q8 of r^2, q = 256 r^2 for r in
;         texels), clamped to 0..2047 (PACKSSDW saturates at 32767, PSUBUSW clamps):
;         within the domain u^2 + v^2 < 8 texels^2 no clamp acts. Then
;         R = sqrtTable[q] = floor(32 sqrt(q)) = floor(512 r): Q9 texels like the linear
;         radius, wrapped mod 1024 (seamless, see wood_r_linear.inc).
;         The four table reads are serial, through TEX_IDX[ESP].
; Sets    MM4 = | R3 | R2 | R1 | R0 |. Keeps MM0-MM3. Clobbers MM5, MM6, EAX-EDX.

        movq  mm4, mm0
        psrad mm4, 14
        movq  mm5, mm1
        psrad mm5, 14
        packssdw mm4, mm5               ; MM4 = | u3 | u2 | u1 | u0 |
        movq  mm5, mm2
        psrad mm5, 14
        movq  mm6, mm3
        psrad mm6, 14
        packssdw mm5, mm6               ; MM5 = | v3 | v2 | v1 | v0 |
        movq  mm6, mm4
        punpcklwd mm4, mm5              ; MM4 = | v1 | u1 | v0 | u0 |
        punpckhwd mm6, mm5              ; MM6 = | v3 | u3 | v2 | u2 |
        pmaddwd mm4, mm4                ; | u1^2 + v1^2 | u0^2 + v0^2 |
        pmaddwd mm6, mm6
        psrld mm4, 8
        psrld mm6, 8
        packssdw mm4, mm6               ; q, saturated at 32767
        movq  mm5, mm4
        psubusw mm5, woodQMax
        psubw mm4, mm5                  ; min(q, 2047)
        movq  QWORD PTR TEX_IDX[esp], mm4
        movzx eax, WORD PTR TEX_IDX[esp]
        movzx ebx, WORD PTR TEX_IDX[esp+2]
        movzx ecx, WORD PTR TEX_IDX[esp+4]
        movzx edx, WORD PTR TEX_IDX[esp+6]
        mov   ax, sqrtTable[eax*2]
        mov   bx, sqrtTable[ebx*2]
        mov   cx, sqrtTable[ecx*2]
        mov   dx, sqrtTable[edx*2]
        mov   WORD PTR TEX_IDX[esp], ax
        mov   WORD PTR TEX_IDX[esp+2], bx
        mov   WORD PTR TEX_IDX[esp+4], cx
        mov   WORD PTR TEX_IDX[esp+6], dx
        movq  mm4, QWORD PTR TEX_IDX[esp]
        pand  mm4, woodRWrapW           ; MM4 = | R3 | R2 | R1 | R0 |
