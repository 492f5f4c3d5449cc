; octave_quad.inc -- one iteration of SIMD_Octave: one octave of 2-D gradient noise for
; four pixels 4k..4k+3 of a scanline, added into their turbulence words. A fragment:
; INCLUDEd by both loops of simd_octave.asm (SIMD_Octave and SIMD_Octave_UV); it has no
; labels, so it can be included twice. Formats and the scheme: see simd_octave.asm.
;
; Expects MM6 = | U(4k+3) | U(4k+1) |   10.22 texel coordinates of this octave (already
;         MM7 = | V(4k+3) | V(4k+1) |   scaled by 2^octave), pixel 4k+1 in the LOW dword
;         EDI -> the four turbulence words of pixels 4k..4k+3
;         octPrevH  DQ  word 0 = |noise(4k-1)| / 2 (0 at the start of each octave)
;         octShift  DQ  5 + octave: Q13 noise -> Q8 turbulence at amplitude 2^-octave
; Does    computes n(4k+1), n(4k+3) (Q13) from the lattice, averages the even pixels
;         from their odd neighbours, adds (|n| or the average) >> octShift to [EDI]
;         (PADDW, wrapping; the sum over all octaves is below 2*181, so it never wraps),
;         sets octPrevH for the next iteration.
; Keeps   MM6, MM7, ESI, EBP. Clobbers MM0-MM5, EAX-EDX, octTmpU, octTmpV.

        movq  octTmpU, mm6              ; the integer pipe reads the lattice cells there
        movq  octTmpV, mm7
; ---- fractions: fx = (U >> 7) & 7FFFh, fy likewise, Q15 in 0..32767
        movq  mm0, mm6
        psrld mm0, 7
        pand  mm0, octMaskLo            ; MM0 = | 0 | fx3 | 0 | fx1 |
        movq  mm1, mm7
        pslld mm1, 9
        pand  mm1, octMaskHi            ; MM1 = | fy3 | 0 | fy1 | 0 |
        por   mm0, mm1                  ; MM0 = XY = | fy3 | fx3 | fy1 | fx1 |
; ---- pixel 4k+1: cell X = U >> 22, Y = V >> 22 (0..1023; the tables repeat every 256)
        mov   eax, DWORD PTR octTmpU
        mov   ebx, DWORD PTR octTmpV
        shr   eax, 22
        shr   ebx, 22
        movzx ecx, BYTE PTR perm[eax]   ; i = P[X]
        movzx edx, BYTE PTR perm[eax+1] ; j = P[X+1]
        add   ecx, ebx                  ; i + Y
        add   edx, ebx                  ; j + Y
        movq  mm2, QWORD PTR gradTable[ecx*4]   ; MM2 = | g01 | g00 |  (corners Y+1, Y)
        movq  mm3, QWORD PTR gradTable[edx*4]   ; MM3 = | g11 | g10 |  (corners of X+1)
        movq  mm1, mm0
        punpckldq mm1, mm1              ; MM1 = | fy | fx | fy | fx |
        movq  mm4, mm1
        paddw mm1, octOffR              ; MM1 = | fy-1 | fx | fy | fx |
        paddw mm4, octOffS              ; MM4 = | fy-1 | fx-1 | fy | fx-1 |
        pmaddwd mm2, mm1                ; MM2 = | n01 | n00 |  g . (offset to corner), Q29
        pmaddwd mm3, mm4                ; MM3 = | n11 | n10 |
        psrad mm2, 16                   ; Q13
        psrad mm3, 16
; ---- pixel 4k+3
        mov   eax, DWORD PTR octTmpU+4
        mov   ebx, DWORD PTR octTmpV+4
        shr   eax, 22
        shr   ebx, 22
        movzx ecx, BYTE PTR perm[eax]
        movzx edx, BYTE PTR perm[eax+1]
        add   ecx, ebx
        add   edx, ebx
        movq  mm4, QWORD PTR gradTable[ecx*4]
        movq  mm5, QWORD PTR gradTable[edx*4]
        movq  mm1, mm0
        punpckhdq mm1, mm1
        paddw mm1, octOffR
        pmaddwd mm4, mm1
        movq  mm1, mm0
        punpckhdq mm1, mm1
        paddw mm1, octOffS
        pmaddwd mm5, mm1
        psrad mm4, 16
        psrad mm5, 16
        packssdw mm2, mm4               ; MM2 = P0 = | n01' | n00' | n01 | n00 |  (' = 4k+3)
        packssdw mm3, mm5               ; MM3 = P1 = | n11' | n10' | n11 | n10 |
; ---- fade s(t) = 3t^2 - 2t^3 = t^2 * (3 - 2t), all four fractions at once
        movq  mm1, mm0
        pmulhw mm1, mm0                 ; t^2, Q14
        psllw mm1, 1                    ; t^2, Q15
        psrlw mm0, 1                    ; t, Q14
        movq  mm4, octFade
        psubw mm4, mm0                  ; 1.5 - t, Q14
        pmulhw mm1, mm4                 ; t^2 (1.5 - t) = s/2, Q13 -> s, Q12
        psllw mm1, 2                    ; MM1 = S = | sy3 | sx3 | sy1 | sx1 |, Q14
        movq  mm0, mm1
        pslld mm0, 16                   ; | sx3 | 0 | sx1 | 0 |
        movq  mm4, mm0
        psrld mm4, 16                   ; | 0 | sx3 | 0 | sx1 |
        por   mm0, mm4                  ; MM0 = SX = | sx3 | sx3 | sx1 | sx1 |
        psrld mm1, 16                   ; MM1 = SY = | 0 | sy3 | 0 | sy1 |
; ---- lerp along x: L = P0 + sx (P1 - P0)
        psubw mm3, mm2
        pmulhw mm3, mm0                 ; Q13 x Q14 >> 16 = Q11
        psllw mm3, 2
        paddw mm2, mm3                  ; MM2 = L = | b' | a' | b | a |  (a: row Y, b: Y+1)
; ---- lerp along y: n = a + sy (b - a)
        movq  mm3, mm2
        psrld mm3, 16                   ; | 0 | b' | 0 | b |
        psubw mm3, mm2                  ; words 0, 2 = b - a (words 1, 3 unused)
        pmulhw mm3, mm1                 ; words 1, 3 become 0 (SY is 0 there)
        psllw mm3, 2
        paddw mm2, mm3                  ; words 0, 2 = n(4k+1), n(4k+3), Q13
        pslld mm2, 16                   ; MM2 = | n(4k+3) | 0 | n(4k+1) | 0 |
; ---- turbulence: |n|
        movq  mm3, mm2
        psraw mm3, 15
        pxor  mm2, mm3
        psubw mm2, mm3                  ; MM2 = | |n3| | 0 | |n1| | 0 |
; ---- even pixels: n(4k) = (|n(4k-1)| >> 1) + (|n(4k+1)| >> 1), n(4k+2) likewise
        movq  mm3, mm2
        psrlw mm3, 1                    ; MM3 = H = | h3 | 0 | h1 | 0 |
        movq  mm4, mm3
        psrlq mm4, 16                   ; | 0 | h3 | 0 | h1 |
        paddw mm2, mm4
        movq  mm4, mm3
        psllq mm4, 16                   ; | 0 | h1 | 0 | 0 |
        paddw mm2, mm4
        paddw mm2, octPrevH             ; MM2 = | |n3| | h1+h3 | |n1| | h(-1)+h1 |
        psrlq mm3, 48                   ; | 0 | 0 | 0 | h3 |
        movq  octPrevH, mm3
; ---- scale to this octave's amplitude and add into the turbulence buffer
        psrlw mm2, octShift             ; Q13 >> (5 + octave) = Q8 / 2^octave
        paddw mm2, [edi]
        movq  [edi], mm2
