; octave_every_noise.inc -- the noise block of octave_quad.inc, alone: one octave of 2-D
; gradient noise at two pixels, in Q13. A fragment INCLUDEd twice per iteration by
; SIMD_Octave_Every's loop in variants.asm (once for the even pair of a group, once for
; the odd pair); it has no labels, so it can be. Copied line for line from
; asm/kernels/octave_quad.inc, from its first instruction to the lerp along y; the
; averaging and the buffer update that follow there are not here (variants.asm does its
; own). Formats: see asm/kernels/simd_octave.asm.
;
; Expects MM6 = | U(b) | U(a) |   10.22 coordinates of the two pixels a, b of this octave
;         MM7 = | V(b) | V(a) |   (pixel a in the LOW dword)
; Sets    MM2 words 0, 2 = n(a), n(b), Q13 (words 1, 3 hold the unused b row of the lerp)
; Keeps   MM6, MM7, ESI, EDI, EBP. Clobbers MM0, MM1, MM3-MM5, EAX-EDX, octTmpU, octTmpV.

        movq  octTmpU, mm6              ; the integer pipe reads the lattice cells there
        movq  octTmpV, mm7
; ---- fractions: fx = (U >> 7) & 7FFFh, fy likewise, Q15 in 0..32767
        movq  mm0, mm6
        psrld mm0, 7
        pand  mm0, octMaskLo            ; MM0 = | 0 | fx(b) | 0 | fx(a) |
        movq  mm1, mm7
        pslld mm1, 9
        pand  mm1, octMaskHi            ; MM1 = | fy(b) | 0 | fy(a) | 0 |
        por   mm0, mm1                  ; MM0 = XY = | fy(b) | fx(b) | fy(a) | fx(a) |
; ---- pixel a: cell X = U >> 22, Y = V >> 22 (0..1023; the tables repeat every 256)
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
; ---- pixel b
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
        packssdw mm2, mm4               ; MM2 = P0 = | n01' | n00' | n01 | n00 |  (' = b)
        packssdw mm3, mm5               ; MM3 = P1 = | n11' | n10' | n11 | n10 |
; ---- fade s(t) = 3t^2 - 2t^3 = t^2 * (3 - 2t), all four fractions at once
        movq  mm1, mm0
        pmulhw mm1, mm0                 ; t^2, Q14
        psllw mm1, 1                    ; t^2, Q15
        psrlw mm0, 1                    ; t, Q14
        movq  mm4, octFade
        psubw mm4, mm0                  ; 1.5 - t, Q14
        pmulhw mm1, mm4                 ; t^2 (1.5 - t) = s/2, Q13 -> s, Q12
        psllw mm1, 2                    ; MM1 = S = | sy(b) | sx(b) | sy(a) | sx(a) |, Q14
        movq  mm0, mm1
        pslld mm0, 16                   ; | sx(b) | 0 | sx(a) | 0 |
        movq  mm4, mm0
        psrld mm4, 16                   ; | 0 | sx(b) | 0 | sx(a) |
        por   mm0, mm4                  ; MM0 = SX = | sx(b) | sx(b) | sx(a) | sx(a) |
        psrld mm1, 16                   ; MM1 = SY = | 0 | sy(b) | 0 | sy(a) |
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
        paddw mm2, mm3                  ; words 0, 2 = n(a), n(b), Q13
