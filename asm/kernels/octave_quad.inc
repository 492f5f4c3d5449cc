; octave_quad.inc -- one iteration of SIMD_Octave: one octave of 2-D gradient noise for
; four pixels 4k..4k+3 of a scanline, added into their turbulence words. A fragment:
; INCLUDEd by both loops of simd_octave.asm (SIMD_Octave and SIMD_Octave_UV); it has no
; labels, so it can be included twice. Formats and the scheme: see simd_octave.asm.
; TUNED (asm/kernels/first/octave_quad.inc is the block as first written; the same bits).
; Two steps: the lattice tables in the layouts of simd_octave.asm (octPerm, gradPairs), then
; the order of this block chosen by `pentsim schedule` (a beam search over its legal
; orders, each timed on the P55C model; renaming MM1 to MM5 where that broke a false
; dependence), run on a bench listing that calls SIMD_Octave for eight groups:
;     pentsim schedule BENCH.asm --region octave_loop --warm --rename --beam 32
; 93 -> 71 clocks per group alone. Each moved line says where it was in the listing order
; before (git show e50c534:asm/kernels/octave_quad.inc); the "; ----" section comments
; stayed where they were, so they mark places, not the instructions below them. What is
; left is the serial tail (fade -> lerps -> |n| -> averaging -> the buffer): about 40
; dependent instructions, each waiting for the one before (PMULHW: 3 clocks).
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
        movq  mm0, mm6  ; moved from line 21
; ---- fractions: fx = (U >> 7) & 7FFFh, fy likewise, Q15 in 0..32767
        movq  octTmpV, mm7  ; moved from line 19
        psrld mm0, 7
        movq  mm1, mm7  ; moved from line 24
        mov   eax, DWORD PTR octTmpU  ; moved from line 29
        pand  mm0, octMaskLo            ; MM0 = | 0 | fx3 | 0 | fx1 |  ; moved from line 23
        pslld mm1, 9  ; moved from line 25
        pand  mm1, octMaskHi            ; MM1 = | fy3 | 0 | fy1 | 0 |  ; moved from line 26
; ---- pixel 4k+1: cell X = U >> 22, Y = V >> 22 (0..1023; the tables repeat every 256)
        shr   eax, 22  ; moved from line 31
        mov   ebx, DWORD PTR octTmpV
        shr   ebx, 22  ; moved from line 32
        por   mm0, mm1                  ; MM0 = XY = | fy3 | fx3 | fy1 | fx1 |  ; moved from line 27
        mov   ecx, octPerm[eax*4]       ; i = P[X]
        mov   edx, octPerm[eax*4+4]     ; j = P[X+1]
        add   ecx, ebx                  ; i + Y
        add   edx, ebx                  ; j + Y
        movq  mm5, mm0  ; moved from line 39, renamed MM1 to MM5
        mov   eax, DWORD PTR octTmpU+4  ; moved from line 49
        punpckldq mm5, mm5              ; MM1 = | fy | fx | fy | fx |  ; moved from line 40, renamed MM1 to MM5
        movq  mm2, QWORD PTR gradPairs[ecx*8]   ; MM2 = | g01 | g00 |  (corners Y+1, Y)  ; moved from line 37
        movq  mm4, mm5  ; renamed MM1 to MM5
        paddw mm5, octOffR              ; MM1 = | fy-1 | fx | fy | fx |  ; renamed MM1 to MM5
        movq  mm1, mm0  ; moved from line 59
        pmaddwd mm2, mm5                ; MM2 = | n01 | n00 |  g . (offset to corner), Q29  ; renamed MM1 to MM5
        mov   ebx, DWORD PTR octTmpV+4  ; moved from line 50
        shr   eax, 22  ; moved from line 51
        punpckhdq mm1, mm1  ; moved from line 60
; ---- pixel 4k+3
        paddw mm4, octOffS              ; MM4 = | fy-1 | fx-1 | fy | fx-1 |  ; moved from line 43
        shr   ebx, 22  ; moved from line 52
        mov   ecx, octPerm[eax*4]  ; moved from line 53
        movq  mm3, QWORD PTR gradPairs[edx*8]   ; MM3 = | g11 | g10 |  (corners of X+1)  ; moved from line 38
        psrad mm2, 16                   ; Q13  ; moved from line 46
        mov   edx, octPerm[eax*4+4]
        add   ecx, ebx
        paddw mm1, octOffR  ; moved from line 61
        pmaddwd mm3, mm4                ; MM3 = | n11 | n10 |  ; moved from line 45
        movq  mm4, QWORD PTR gradPairs[ecx*8]  ; moved from line 57
        pmaddwd mm4, mm1  ; moved from line 62
        movq  mm1, mm0  ; moved from line 63
        add   edx, ebx  ; moved from line 56
        punpckhdq mm1, mm1  ; moved from line 64
        paddw mm1, octOffS  ; moved from line 65
        psrad mm3, 16  ; moved from line 47
        movq  mm5, QWORD PTR gradPairs[edx*8]  ; moved from line 58
        pmaddwd mm5, mm1
        psrad mm4, 16
        movq  mm1, mm0  ; moved from line 72
        packssdw mm2, mm4               ; MM2 = P0 = | n01' | n00' | n01 | n00 |  (' = 4k+3)
        pmulhw mm1, mm0                 ; t^2, Q14  ; moved from line 73
; ---- fade s(t) = 3t^2 - 2t^3 = t^2 * (3 - 2t), all four fractions at once
        psrlw mm0, 1                    ; t, Q14  ; moved from line 75
        psrad mm5, 16  ; moved from line 68
        movq  mm4, octFade  ; moved from line 76
        packssdw mm3, mm5               ; MM3 = P1 = | n11' | n10' | n11 | n10 |  ; moved from line 70
        psubw mm4, mm0                  ; 1.5 - t, Q14  ; moved from line 77
        psllw mm1, 1                    ; t^2, Q15  ; moved from line 74
        pmulhw mm1, mm4                 ; t^2 (1.5 - t) = s/2, Q13 -> s, Q12
        psllw mm1, 2                    ; MM1 = S = | sy3 | sx3 | sy1 | sx1 |, Q14
        movq  mm0, mm1
        pslld mm0, 16                   ; | sx3 | 0 | sx1 | 0 |
        movq  mm4, mm0
        psrld mm4, 16                   ; | 0 | sx3 | 0 | sx1 |
        psubw mm3, mm2  ; moved from line 87
        psrld mm1, 16                   ; MM1 = SY = | 0 | sy3 | 0 | sy1 |
; ---- lerp along x: L = P0 + sx (P1 - P0)
        por   mm0, mm4                  ; MM0 = SX = | sx3 | sx3 | sx1 | sx1 |  ; moved from line 84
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
        psrlw mm2, octShift             ; Q13 >> (5 + octave) = Q8 / 2^octave  ; moved from line 117
; ---- scale to this octave's amplitude and add into the turbulence buffer
        movq  octPrevH, mm3  ; moved from line 115
        paddw mm2, [edi]
        movq  [edi], mm2
