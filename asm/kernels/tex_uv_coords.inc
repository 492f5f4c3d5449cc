; tex_uv_coords.inc -- U and V of pixels 4k..4k+3 from the perspective coordinate table,
; which holds only the odd pixels (perspective_setup.asm's uv_out): the even pixels are
; averaged from their odd neighbours, as the article's perspective section says ("as
; the even pixels are averaged from the odd pixels, only ... pixels number one and three"
; are tracked): U(4k) = U(4k-1)/2 + U(4k+1)/2, U(4k+2) = U(4k+1)/2 + U(4k+3)/2 (PSRAD 1:
; signed, floored), the same for V. All in registers: the halves of U(4k-1), V(4k-1)
; are carried from group to group in MM6, MM7.
; Expects EBP -> row k: DWORD U(4k+3), U(4k+1), V(4k+3), V(4k+1);
;         MM6 = | ? | U(4k-1)/2 |, MM7 = | ? | V(4k-1)/2 | (for k = 0 the caller sets
;         U(1)/2, V(1)/2: pixel 0 takes pixel 1's coordinates, to the lowest bit).
; Sets    MM0 = | U(4k+1) | U(4k) |, MM1 = | U(4k+3) | U(4k+2) |, MM2, MM3 the same for
;         V; MM6, MM7 = the halves of U(4k+3), V(4k+3) for the next row. Clobbers MM4, MM5.
; The U and V chains are independent and interleaved so that they pair.

        movq  mm0, [ebp]                ; | U(4k+1) | U(4k+3) |
        movq  mm1, mm0
        movq  mm2, [ebp+8]              ; | V(4k+1) | V(4k+3) |
        psrlq mm1, 32                   ; | 0 | U1 |
        movq  mm3, mm2
        punpckldq mm1, mm0              ; | U3 | U1 |
        psrlq mm3, 32
        movq  mm4, mm1
        punpckldq mm3, mm2              ; | V3 | V1 |
        psrad mm4, 1                    ; | U3/2 | U1/2 |
        movq  mm5, mm3
        punpckldq mm6, mm4              ; | U1/2 | U(4k-1)/2 |
        psrad mm5, 1
        paddd mm6, mm4                  ; | U2 | U0 |
        punpckldq mm7, mm5
        movq  mm0, mm6
        paddd mm7, mm5                  ; | V2 | V0 |
        punpckldq mm0, mm1              ; MM0 = | U1 | U0 |
        movq  mm2, mm7
        punpckhdq mm6, mm1              ; | U3 | U2 |
        movq  mm1, mm6                  ; MM1
        punpckldq mm2, mm3              ; MM2 = | V1 | V0 |
        psrlq mm4, 32                   ; | 0 | U3/2 |
        punpckhdq mm7, mm3              ; | V3 | V2 |
        movq  mm3, mm7                  ; MM3
        psrlq mm5, 32
        movq  mm6, mm4                  ; the halves for row k+1
        movq  mm7, mm5
